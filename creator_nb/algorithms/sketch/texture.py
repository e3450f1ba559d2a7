"""Texture coordinates from the bounding rectangle, and the texture crop.

CREATOR (creator_report.txt, "Texture Mapping"): each vertex's UV is its
position relative to the bounding rectangle, and the texture is the smallest
area of the drawing that contains all the colouring pixels. Here the rectangle
is the union of the colour crop and the outline's bounding box, so the
texture is registered exactly even where a thick pen stroke reaches beyond the
outline's centre line.
"""
from __future__ import annotations

import numpy as np

__all__ = ["content_box", "rect_uv"]


def content_box(image: np.ndarray, background=(255, 255, 255), tol: int = 8):
    """Smallest pixel box holding every coloured pixel.

    Parameters
    ----------
    image : (h, w, 3|4) uint8 array
        RGBA pixels with alpha 0 count as background, as do pixels within
        ``tol`` of ``background``.

    Returns
    -------
    (x0, y0, x1, y1) ints, half-open, or None when the image is blank.
    """
    img = np.asarray(image)
    colored = np.zeros(img.shape[:2], dtype=bool)
    for c in range(3):  # per-channel uint8 compares: no full-image int16 copy
        ch = img[..., c]
        lo, hi = max(int(background[c]) - tol, 0), min(int(background[c]) + tol, 255)
        colored |= (ch < lo) | (ch > hi)
    if img.shape[-1] == 4:
        colored &= img[..., 3] > 0
    ys = np.flatnonzero(colored.any(axis=1))
    xs = np.flatnonzero(colored.any(axis=0))
    if len(xs) == 0:
        return None
    return int(xs[0]), int(ys[0]), int(xs[-1]) + 1, int(ys[-1]) + 1


def rect_uv(P: np.ndarray, rect) -> np.ndarray:
    """UVs of pixel positions relative to a rectangle.

    Parameters
    ----------
    P : (n, 2) float array
        Pixel positions (x right, y down).
    rect : (x0, y0, x1, y1)
        The texture's rectangle in the same pixels.

    Returns
    -------
    (n, 2) float array
        OpenGL convention: u to the right, v = 0 at the rectangle's bottom.
    """
    x0, y0, x1, y1 = (float(r) for r in rect)
    u = (P[:, 0] - x0) / max(x1 - x0, 1e-12)
    v = 1.0 - (P[:, 1] - y0) / max(y1 - y0, 1e-12)
    return np.column_stack([u, v])
