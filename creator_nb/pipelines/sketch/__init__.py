"""Sketch stage: strokes (or outline loops) to a closed, textured model; the built-in drawings."""
