"""A photographed drawing's regions as layers of one character: which is drawn over which, one texture.

A photo has no strokes to say which part was drawn over which, as the
sketch's parts have (Dvorožňák et al., "Monster Mash: a single-view approach
to casual 3D modeling and animation"), but the outlines do: a part drawn over
another hides that one's outline, so the region underneath is cut back around
it and wraps it (an arm drawn across the belly sits in a bay of the body's
region), while the one on top keeps its whole shape. :func:`drawn_over` reads
that from the region masks (a region lying mostly within the convex hull of
another, and not the other way round, is drawn over it); :func:`sides` turns it
into each region's side of the body, and :func:`pack_textures` /
:func:`atlas_uv` put the regions' textures into one image, so the regions can
be one model (MagicToon, Feng et al., makes one model per region).
"""
from __future__ import annotations

import numpy as np

__all__ = ["drawn_over", "sides", "pack_textures", "atlas_uv", "COVER", "PAD"]

#: Share of a region's pixels inside another's convex hull for it to count as drawn over it.
COVER = 0.5

#: Texels of edge colour around each texture in the atlas (no bleeding between regions).
PAD = 2


def _hull_share(masks):
    """(r, r) float: share of region i's pixels inside region j's convex hull (0 on the diagonal)."""
    from skimage.morphology import convex_hull_image

    r = len(masks)
    share = np.zeros((r, r))
    boxes, hulls = [], []
    for m in masks:
        ys, xs = np.nonzero(m)
        if not len(ys):
            boxes.append(None)
            hulls.append(None)
            continue
        y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
        boxes.append((y0, y1, x0, x1))
        hulls.append(convex_hull_image(m[y0:y1, x0:x1]))
    for i, mi in enumerate(masks):
        n = int(mi.sum())
        if not n:
            continue
        for j in range(r):
            if i == j or boxes[j] is None:
                continue
            y0, y1, x0, x1 = boxes[j]
            share[i, j] = float((mi[y0:y1, x0:x1] & hulls[j]).sum()) / n
    return share


def drawn_over(masks, cover=COVER):
    """Which region is drawn over which.

    Parameters
    ----------
    masks : list of (H, W) bool
        The regions (one character's), in one picture.
    cover : float
        Share of a region's pixels that must lie in the other's convex hull.

    Returns
    -------
    (r, r) bool
        ``over[i, j]``: region ``i`` is drawn over region ``j``: at least
        ``cover`` of ``i`` lies in ``j``'s convex hull (``j`` wraps it) while
        less than ``cover`` of ``j`` lies in ``i``'s. Never both ways.
    """
    masks = [np.asarray(m, bool) for m in masks]
    share = _hull_share(masks)
    inside = share >= cover
    return inside & ~inside.T


def sides(over, body):
    """Each region's side of the body: ``'back'`` where the body is drawn over it, else ``'front'``.

    Parameters
    ----------
    over : (r, r) bool
        From :func:`drawn_over`.
    body : int
        The body's index.

    Returns
    -------
    list of str
        ``r`` entries; a region neither over nor under the body (a leg joined
        at its edge) is ``'front'``, as the sketch's parts are by default.
    """
    over = np.asarray(over, bool)
    return ["back" if i != body and over[body, i] else "front" for i in range(len(over))]


def pack_textures(textures, pad=PAD):
    """Shelf-pack RGBA textures into one image.

    Parameters
    ----------
    textures : list of (h_i, w_i, 4) uint8
    pad : int
        Edge texels repeated around each one.

    Returns
    -------
    atlas : (H, W, 4) uint8
    places : (t, 4) int64
        Each texture's ``(x, y, w, h)`` in the atlas (top-left, rows from the top).
    """
    tex = [np.asarray(t, np.uint8) for t in textures]
    if not tex:
        return np.zeros((1, 1, 4), np.uint8), np.zeros((0, 4), np.int64)
    sizes = np.array([(t.shape[1] + 2 * pad, t.shape[0] + 2 * pad) for t in tex])
    width = int(max(sizes[:, 0].max(), np.ceil(np.sqrt((sizes[:, 0] * sizes[:, 1]).sum()))))
    order = np.argsort(-sizes[:, 1], kind="stable")       # tallest first: shelves waste little
    places = np.zeros((len(tex), 4), np.int64)
    x = y = shelf = 0
    for i in order:
        w, h = sizes[i]
        if x + w > width:
            x, y, shelf = 0, y + shelf, 0
        places[i] = (x + pad, y + pad, w - 2 * pad, h - 2 * pad)
        x += w
        shelf = max(shelf, h)
    atlas = np.zeros((int(y + shelf), width, 4), np.uint8)
    for i, t in enumerate(tex):
        px, py, w, h = places[i]
        atlas[py - pad:py + h + pad, px - pad:px + w + pad] = np.pad(t, ((pad, pad), (pad, pad), (0, 0)), mode="edge")
    return atlas, places


def atlas_uv(UV, place, atlas_shape):
    """Texture coordinates of one texture moved into the atlas.

    Parameters
    ----------
    UV : (n, 2) float64
        On the texture alone (OpenGL convention: v = 0 at the bottom).
    place : (4,) int
        Its ``(x, y, w, h)`` from :func:`pack_textures`.
    atlas_shape : tuple
        The atlas's ``(H, W, ...)``.

    Returns
    -------
    (n, 2) float64
        The same texels in the atlas.
    """
    UV = np.asarray(UV, dtype=float)
    x, y, w, h = (float(v) for v in place)
    H, Wd = float(atlas_shape[0]), float(atlas_shape[1])
    u = (x + UV[:, 0] * w) / Wd
    v = 1.0 - (y + (1.0 - UV[:, 1]) * h) / H
    return np.column_stack([u, v])
