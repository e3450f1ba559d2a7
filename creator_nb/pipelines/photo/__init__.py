"""Photo stage: a photo of a paper drawing to one textured model per region (MagicToon)."""
