"""Holes in a depth map filled from their neighbourhood, so an occluder has no gaps.

A structured-light depth camera (Kinect, PrimeSense) returns no depth on dark, shiny or
thin surfaces and along the shadow its projector casts beside every edge: the TUM RGB-D
frames have holes in a chair's seat and stem. CREATOR's AR occlusion (ARCore's Depth API
fills them before it hides virtual content) would let a model behind the chair show through
each hole. Here every hole enclosed by measured pixels takes the depth of the nearest
measured pixel (``scipy.ndimage.distance_transform_edt`` with its indices): depth edges stay
sharp (no ramp between a chair and the wall behind it, which
:func:`creator_nb.algorithms.camera.occluder.depth_mesh` would keep as a curtain), and a small
median over the filled pixels removes the streaks of the nearest-pixel split. Holes that run
off the picture (the camera's unmeasured border) and very large ones are left empty: nothing
in their neighbourhood says what is there.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi

from creator_nb.errors import PhotoARError

__all__ = ["fill_depth_holes", "MAX_HOLE_FRACTION"]

#: Largest hole filled, as a fraction of the picture's pixels.
MAX_HOLE_FRACTION = 0.05


def fill_depth_holes(depth, *, max_fraction=MAX_HOLE_FRACTION, median=5):
    """Fill the enclosed holes of a depth map from the nearest measured pixels.

    Parameters
    ----------
    depth : (H, W) float
        Metres, 0 or non-finite where missing.
    max_fraction : float
        Holes larger than this fraction of the picture stay empty.
    median : int
        Side of the median filter applied to the filled pixels only (1: none).

    Returns
    -------
    filled : (H, W) float64
        The depth map with its enclosed holes filled (measured pixels unchanged).
    mask : (H, W) bool
        The pixels that were filled.
    """
    d = np.asarray(depth, dtype=np.float64)
    if d.ndim != 2 or d.size == 0:
        raise PhotoARError(f"A depth map has one value per pixel, not shape {d.shape}.", hint="Pass an (H, W) array.")
    if not (0 <= float(max_fraction) <= 1):
        raise PhotoARError(f"max_fraction must be between 0 and 1, not {max_fraction}.", hint="For example 0.05.")
    valid = np.isfinite(d) & (d > 0)
    out = np.where(valid, d, 0.0)
    missing = ~valid
    if not missing.any() or not valid.any():
        return out, np.zeros(d.shape, bool)
    lab, n = ndi.label(missing)
    sizes = np.bincount(lab.ravel(), minlength=n + 1)
    fill = np.zeros(n + 1, bool)
    fill[1:] = sizes[1:] <= max_fraction * d.size
    border = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
    fill[border] = False
    fill[0] = False
    mask = fill[lab]
    if not mask.any():
        return out, mask
    _, (iy, ix) = ndi.distance_transform_edt(missing, return_indices=True)
    out[mask] = d[iy[mask], ix[mask]]
    if median and median > 1:
        med = ndi.median_filter(out, size=int(median), mode="nearest")
        out[mask] = np.where(med[mask] > 0, med[mask], out[mask])
    return out, mask
