"""Sketch stage: strokes, contours, winding numbers, triangulation, inflation, smoothing, UVs."""
