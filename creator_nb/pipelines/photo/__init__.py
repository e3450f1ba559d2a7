"""Photo stage: a photo of a paper drawing to one textured model per region (MagicToon), and a
character's regions as the parts of one model (:mod:`~creator_nb.pipelines.photo.parts`)."""
