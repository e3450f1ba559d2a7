"""Small operations on binary masks and label maps, shared by the segmentation modules.

Square morphology (OpenCV's default rectangular kernel, outside the picture counted as
background), hole filling, bounding boxes, label maps, and the failure type of the
segmentation. Pure numpy / scipy.ndimage / scikit-image.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi
from skimage.morphology import skeletonize

__all__ = ["SegmentationFailure", "bbox", "grow_box", "fill_holes", "dilate", "erode", "close",
           "open_", "label_map", "masks_of", "line_width"]


class SegmentationFailure(ValueError):
    """The drawing cannot be segmented; carries ``hint`` and an ``(x, y)`` ``where`` (or None)."""

    def __init__(self, message, hint="", where=None):
        super().__init__(message)
        self.message, self.hint, self.where = message, hint, where


def bbox(mask):
    """Tight ``(rows, cols)`` slices of a bool mask's True pixels, or None when it is empty."""
    rows = np.flatnonzero(np.any(mask, axis=1))
    if len(rows) == 0:
        return None
    cols = np.flatnonzero(np.any(mask[rows[0]:rows[-1] + 1], axis=0))
    return slice(int(rows[0]), int(rows[-1]) + 1), slice(int(cols[0]), int(cols[-1]) + 1)


def grow_box(box, pad, shape):
    """A ``(rows, cols)`` box grown by ``pad`` px on every side, clipped to ``shape``."""
    (r, c), (h, w) = box, shape
    return (slice(max(r.start - pad, 0), min(r.stop + pad, h)),
            slice(max(c.start - pad, 0), min(c.stop + pad, w)))


def fill_holes(mask):
    """``scipy.ndimage.binary_fill_holes`` (holes: 4-connected background not reaching the border)."""
    return ndi.binary_fill_holes(np.asarray(mask, bool))


def dilate(mask, radius):
    """Binary dilation by a (2 radius + 1)-px square. (H, W) bool -> (H, W) bool.

    ``scipy.ndimage.maximum_filter`` (separable: the cost does not grow with the square).
    """
    radius = int(radius)
    mask = np.asarray(mask, bool)
    if radius <= 0:
        return mask.copy()
    return ndi.maximum_filter(mask, size=2 * radius + 1, mode="constant", cval=False)


def erode(mask, radius):
    """Binary erosion by a (2 radius + 1)-px square; outside the picture counts as background."""
    radius = int(radius)
    mask = np.asarray(mask, bool)
    if radius <= 0:
        return mask.copy()
    return ndi.minimum_filter(mask, size=2 * radius + 1, mode="constant", cval=False)


def close(mask, radius):
    """Binary closing by a (2 radius + 1)-px square on an unbounded plane, cut to the picture."""
    r = int(radius)
    mask = np.asarray(mask, bool)
    if r <= 0:
        return mask.copy()
    p = r + 1
    return erode(dilate(np.pad(mask, p), r), r)[p:-p, p:-p]


def open_(mask, radius):
    """Binary opening by a (2 radius + 1)-px square."""
    return dilate(erode(mask, radius), radius)


def label_map(masks, shape):
    """(H, W) int32 label map of masks (label ``i + 1`` for mask ``i``; smaller masks drawn on top)."""
    lab = np.zeros(shape, np.int32)
    order = sorted(range(len(masks)), key=lambda i: -int(np.count_nonzero(masks[i])))
    for i in order:
        lab[masks[i]] = i + 1
    return lab


def masks_of(labels, n=None):
    """The masks of labels ``1..n`` of a label map (``n``: its maximum by default)."""
    labels = np.asarray(labels)
    n = int(labels.max()) if n is None else int(n)
    return [labels == i for i in range(1, n + 1)]


def line_width(ink):
    """Typical drawn line width (px): twice the median distance to the paper along the ink's skeleton.

    Robust to filled areas (a crayon fill is a few skeleton pixels against the lines' many).
    """
    ink = np.asarray(ink, bool)
    box = bbox(ink)
    if box is None:
        return 1.0
    sub = np.pad(ink[box], 1)
    sk = skeletonize(sub)
    if not sk.any():
        return 1.0
    d = ndi.distance_transform_edt(sub)[sk]
    return float(max(2.0 * np.median(d) - 1.0, 1.0))
