"""Texture coordinates from the bounding rectangle, the texture crop, and no paper on the sides.

CREATOR (creator_report.txt, "Texture Mapping"): each vertex's UV is its
position relative to the bounding rectangle, and the texture is the smallest
area of the drawing that contains all the colouring pixels. Here the rectangle
is the union of the colour crop and the outline's bounding box, so the
texture is registered exactly even where a thick pen stroke reaches beyond the
outline's centre line.

An inflated model's flanks are steep over a thin band of the drawing along the
outline, so the few texels there are stretched down the whole side, and the
texture filter (bilinear in the viewport, mipmaps in a GLB viewer) reaches past
them into the paper around the drawing: white and outline-coloured bands on
the sides (visible in Feng et al., "MagicToon", Fig. 5 when a model is turned).
:func:`extend_colours` paints every texel outside the character's mask with
the colour of the nearest texel inside it (a nearest-neighbour inpainting by
the exact Euclidean distance transform), so no paper is left to sample;
which band counts as the character (:data:`SIDES`) decides whether a side
shows the outline's colour or the nearest fill. :func:`sampled_share`
measures what share of a model's surface samples a set of texels.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi

__all__ = ["content_box", "rect_uv", "nearest_inside", "extend_colours", "mask_core", "sampled_share",
           "SIDES"]

#: What a model's sides show: ``"fill"`` the nearest fill colour (the outline's band is
#: painted over from inside), ``"outline"`` the outline's colour as a rim, ``"drawing"``
#: the drawing as it is, paper around it included (the first release's texture).
SIDES = ("fill", "outline", "drawing")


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


def nearest_inside(mask: np.ndarray) -> np.ndarray | None:
    """For every pixel, the flat index of the nearest pixel inside ``mask``.

    Parameters
    ----------
    mask : (h, w) bool array

    Returns
    -------
    (h, w) int64 array or None
        Pixels inside the mask map to themselves; None when the mask is empty
        (there is no colour to extend).
    """
    mask = np.asarray(mask, dtype=bool)
    if not mask.any():
        return None
    h, w = mask.shape
    if mask.all():
        return np.arange(h * w, dtype=np.int64).reshape(h, w)
    iy, ix = ndi.distance_transform_edt(~mask, return_distances=False, return_indices=True)
    return iy.astype(np.int64) * w + ix


def extend_colours(texture: np.ndarray, mask: np.ndarray, source: np.ndarray | None = None) -> np.ndarray:
    """The texture with every pixel outside ``mask`` painted the colour of the nearest one inside.

    Parameters
    ----------
    texture : (h, w, c) array
    mask : (h, w) bool array
        The character's pixels (what the model is made of).
    source : (h, w) int array, optional
        :func:`nearest_inside` of ``mask``, when it is already known.

    Returns
    -------
    (h, w, c) array
        A new array (the input is not changed); a copy of ``texture`` when the
        mask is empty.
    """
    texture = np.asarray(texture)
    if source is None:
        source = nearest_inside(mask)
    if source is None:
        return texture.copy()
    h, w = texture.shape[:2]
    flat = texture.reshape(h * w, -1)
    return flat[source.ravel()].reshape(texture.shape)


def mask_core(mask: np.ndarray, depth: float) -> np.ndarray:
    """The pixels of ``mask`` deeper than ``depth`` px, and its ridge (so thin strokes keep a line).

    A mask found in a photo (a segmentation) has a fringe of paper a pixel or two
    wide along its edge, and it is those edge pixels a model's flanks stretch;
    colours taken from the core instead carry no paper. The ridge (pixels whose
    distance to the outside is a local maximum) keeps the centre line of a part
    thinner than ``2 * depth``.

    Parameters
    ----------
    mask : (h, w) bool array
    depth : float
        Pixels; 0 returns the mask.

    Returns
    -------
    (h, w) bool array
        A subset of ``mask``; the mask itself when the core would be empty.
    """
    mask = np.asarray(mask, dtype=bool)
    if depth <= 0 or not mask.any():
        return mask.copy()
    d = ndi.distance_transform_edt(np.pad(mask, 1))[1:-1, 1:-1]
    ridge = mask & (d >= ndi.maximum_filter(d, size=3))
    core = (d > depth) | ridge
    return core if core.any() else mask.copy()


#: Barycentric sample points of :func:`sampled_share` (a symmetric 12-point rule's points).
_BARY = np.array([[1 / 3, 1 / 3, 1 / 3],
                  [0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.2, 0.2, 0.6],
                  [0.05, 0.475, 0.475], [0.475, 0.05, 0.475], [0.475, 0.475, 0.05],
                  [0.85, 0.1, 0.05], [0.05, 0.85, 0.1], [0.1, 0.05, 0.85],
                  [0.85, 0.05, 0.1], [0.1, 0.85, 0.05]])


def sampled_share(V: np.ndarray, F: np.ndarray, UV: np.ndarray, flag: np.ndarray) -> float:
    """Area-weighted share of a surface whose texture samples fall on flagged texels.

    Each triangle is sampled at fixed barycentric points, each point weighted
    by the triangle's 3-D area; a point's colour is a bilinear blend of four
    texels (the viewport's ``LinearFilter``, OpenGL convention, clamped at the
    edges, texture row 0 at the top), and the flagged texels' share of that
    blend counts. Both sides of a model are its faces, so both count.

    Parameters
    ----------
    V : (n, 3) float array
    F : (m, 3) int array
    UV : (n, 2) float array
    flag : (h, w) bool or float array
        The texels to count (e.g. those whose colour came from the paper).

    Returns
    -------
    float
        0..1.
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    UV = np.asarray(UV, dtype=float)
    flag = np.asarray(flag, dtype=float)
    area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    total = float(area.sum())
    if total <= 0:
        return 0.0
    h, w = flag.shape
    got = 0.0
    for b in _BARY:
        uv = b[0] * UV[F[:, 0]] + b[1] * UV[F[:, 1]] + b[2] * UV[F[:, 2]]
        x = np.clip(uv[:, 0] * w - 0.5, 0.0, w - 1.0)
        y = np.clip((1.0 - uv[:, 1]) * h - 0.5, 0.0, h - 1.0)
        xi, yi = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
        fx, fy = x - xi, y - yi
        xj, yj = np.minimum(xi + 1, w - 1), np.minimum(yi + 1, h - 1)
        val = ((flag[yi, xi] * (1 - fx) + flag[yi, xj] * fx) * (1 - fy)
               + (flag[yj, xi] * (1 - fx) + flag[yj, xj] * fx) * fy)
        got += float(np.dot(area, val))
    return got / (total * len(_BARY))


def texture_rect(image, lo, hi):
    """The texture's rectangle ``(x0, y0, x1, y1)`` in ``image`` px: the drawing's content
    (:func:`content_box`) and the outlines' box ``lo``..``hi`` (2,) together, clipped to the image.

    Parameters
    ----------
    image : (H, W, 3 or 4) uint8
    lo, hi : (2,) float
        The outlines' bounding box, px.
    """
    H, W = image.shape[:2]
    box = content_box(image)
    x0, y0 = np.floor(lo).astype(int)
    x1, y1 = np.ceil(hi).astype(int) + 1
    if box is not None:
        x0, y0 = min(x0, box[0]), min(y0, box[1])
        x1, y1 = max(x1, box[2]), max(y1, box[3])
    return (max(int(x0), 0), max(int(y0), 0), min(int(x1), W), min(int(y1), H))
