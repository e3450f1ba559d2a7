"""Pipelines by stage: they take user input, run algorithms and fill the scene model.

- :mod:`~creator_nb.pipelines.sketch`: strokes to a textured model (CREATOR), the built-in drawings.
- :mod:`~creator_nb.pipelines.photo`: a photo of a drawing to per-region models (MagicToon).
- :mod:`~creator_nb.pipelines.rig`: skeletons, weights and posing.
- :mod:`~creator_nb.pipelines.animate`: clips, built-in and BVH motions, playback, previews.
- :mod:`~creator_nb.pipelines.anima`: handles, ARAP deformation, prompts to animation (ANIMA).
- :mod:`~creator_nb.pipelines.ar`: models placed in a photo, walks, AR exports.
"""
