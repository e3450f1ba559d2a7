"""Animate stage: clips (keys, two endpoints, paths), built-in and BVH motions, playback and previews."""
