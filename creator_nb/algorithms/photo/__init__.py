"""Photo stage: saturation outlines, enclosed regions, the character's foreground, merging (MagicToon)."""
