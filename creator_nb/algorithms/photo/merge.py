"""MagicToon's Merge (Sec. 4.3, Fig. 3 e-h): regions and the outlines between them become one region.

(e) the regions being merged, (f) combined with the outline map near them, holes filled,
(g) eroded with the outline-width kernel, (h) the components of (g) that hold a merged
region, plus the merged regions themselves. Regions that do not touch stay separate pieces
of the one merged region.

Pure numpy / scipy.ndimage.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage as ndi

from creator_nb.algorithms.photo.masks import SegmentationFailure, bbox, dilate, erode, fill_holes, grow_box

__all__ = ["MergeMaps", "merge_regions"]


@dataclass
class MergeMaps:
    """Maps of one merge (paper Fig. 3 e-h), each (H, W) bool."""

    merged: np.ndarray      # e
    combined: np.ndarray    # f
    eroded: np.ndarray      # g
    region: np.ndarray      # h


def merge_regions(masks, outline, width):
    """Merge regions into one (paper Sec. 4.3, Fig. 3 e-h).

    Parameters
    ----------
    masks : list of (H, W) bool
        The regions being merged (at least one).
    outline : (H, W) bool
        The final outline map (Fig. 3c).
    width : int
        Erosion kernel size (the average outline width); radius ``ceil(width / 2)``.

    Returns
    -------
    MergeMaps
        ``region`` (Fig. 3h) is the merged region, also containing the outlines that separated
        the merged regions, and at least the union of the input masks (pieces that do not
        touch stay separate pieces).
    """
    if len(masks) == 0:
        raise SegmentationFailure("Nothing to merge.", hint="Drag across at least two regions.")
    e = np.zeros(np.shape(masks[0]), bool)
    for m in masks:
        e |= m
    if not e.any():
        raise SegmentationFailure("The regions to merge are empty.", hint="Pick regions that have a model.")
    w = max((int(width) + 1) // 2, 1)
    sl = grow_box(bbox(e), 3 * w + 2, e.shape)
    p = w + 1
    e_s = np.pad(e[sl], p)
    o_s = np.pad(np.asarray(outline, bool)[sl], p)
    f_s = fill_holes(e_s | (o_s & dilate(e_s, w)))
    g_s = erode(f_s, w)
    lab, _ = ndi.label(g_s | e_s)
    ids = np.unique(lab[e_s])
    # erosion removed the outline shell; give back what the merged regions themselves covered
    h_s = fill_holes(np.isin(lab, ids[ids > 0]) | e_s)

    def full(a):
        out = np.zeros(e.shape, bool)
        out[sl] = a[p:-p, p:-p]
        return out

    return MergeMaps(merged=e, combined=full(f_s), eroded=full(g_s), region=full(h_s))
