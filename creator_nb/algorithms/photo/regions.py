"""Region boundaries and region picking for MagicToon (Sec. 4.2 "finds boundaries for each region map", 4.3 Merge).

* :func:`region_loops` traces a region mask's extreme outer boundary (and, optionally, its
  holes) with ``skimage.measure.find_contours``, in pixel coordinates (x right, y down).
* :func:`piece_loops` traces every piece of a mask (a merged region whose parts do not touch).
* :func:`enlarge_loop` scales a loop about its area centroid (the paper's 1.08 against gaps).
* :func:`regions_on_path` lists the regions a drag path crosses, in the order it meets them.

Pure numpy / scikit-image: nothing from the package above.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi
from skimage.measure import find_contours

from creator_nb.errors import CreatorError
from creator_nb.algorithms.photo.masks import bbox as _bbox
from creator_nb.algorithms.photo.masks import fill_holes as _fill_holes

__all__ = ["region_loops", "piece_loops", "loop_area", "enlarge_loop", "regions_on_path"]


def loop_area(L):
    """Signed shoelace area of a closed (k, 2) loop (positive counter-clockwise in x-right, y-up)."""
    L = np.asarray(L, float)
    x, y = L[:, 0], L[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _trace(mask):
    """Longest closed contour of a bool mask at level 0.5, as (k, 2) (x, y); None if empty."""
    box = _bbox(mask)
    if box is None:
        return None
    y0, x0 = box[0].start - 1, box[1].start - 1
    sub = np.pad(mask[box], 1).astype(np.float32)
    cs = find_contours(sub, 0.5)
    if not cs:
        return None
    c = max(cs, key=len)
    if np.allclose(c[0], c[-1]):
        c = c[:-1]
    return np.column_stack([c[:, 1] + x0, c[:, 0] + y0])


def region_loops(mask, holes=False, min_hole_area=50, box=None):
    """Outer boundary (and optionally holes) of a region mask.

    Parameters
    ----------
    mask : (H, W) bool
        One region; if it has several pieces, the largest is traced.
    holes : bool
        Also trace holes of at least ``min_hole_area`` px (the paper keeps only the outer
        boundary, "to avoid too many holes and tiny parts").
    min_hole_area : int
    box : (slice, slice), optional
        The mask's tight bounding box (rows, columns) when known (saves a pass over the picture).

    Returns
    -------
    outer : (k, 2) float array or None
        The extreme outer boundary in pixels (x right, y down); None for an empty mask.
    hole_loops : list of (j, 2) float arrays
    """
    mask = np.asarray(mask, bool)
    if box is None:
        box = _bbox(mask)
    if box is None:
        return None, []
    y0, x0 = int(box[0].start), int(box[1].start)
    sub = mask[box]
    lab, n = ndi.label(sub)
    if n > 1:
        sizes = np.bincount(lab.ravel())
        sizes[0] = 0
        sub = lab == int(np.argmax(sizes))
    solid = _fill_holes(sub)
    shift = np.array([x0, y0], float)
    outer = _trace(solid) + shift
    hole_loops = []
    if holes:
        hl, m = ndi.label(solid & ~sub)
        if m:
            sizes = np.bincount(hl.ravel())
            objects = ndi.find_objects(hl)
            for i in np.flatnonzero(sizes >= min_hole_area):
                if i == 0:
                    continue
                sl = objects[i - 1]
                L = _trace(hl[sl] == i)
                if L is not None and len(L) >= 4:
                    hole_loops.append(L + shift + np.array([sl[1].start, sl[0].start], float))
    return outer, hole_loops


def piece_loops(mask, holes=False, min_area=50, min_hole_area=50):
    """Outer boundary (and optionally holes) of every piece of a mask of at least ``min_area`` px.

    Parameters
    ----------
    mask : (H, W) bool
    holes : bool
    min_area, min_hole_area : int
        Smaller pieces (8-connected) and holes are left out; the largest piece is always kept.

    Returns
    -------
    outers : list of (k, 2) float arrays
        Pixels (x right, y down), largest piece first; empty for an empty mask.
    hole_loops : list of (j, 2) float arrays
    """
    mask = np.asarray(mask, bool)
    box = _bbox(mask)
    if box is None:
        return [], []
    lab, n = ndi.label(mask[box], structure=np.ones((3, 3), bool))
    sizes = np.bincount(lab.ravel())
    sizes[0] = 0
    order = [int(i) for i in np.argsort(-sizes) if sizes[i] > 0]
    objects = ndi.find_objects(lab)
    outers, hole_loops = [], []
    for rank, i in enumerate(order):
        if rank and sizes[i] < min_area:
            break
        sl = objects[i - 1]
        sub = np.zeros(mask.shape, bool)
        sub[box][sl] = (lab[sl] == i)
        full_box = (slice(box[0].start + sl[0].start, box[0].start + sl[0].stop),
                    slice(box[1].start + sl[1].start, box[1].start + sl[1].stop))
        outer, hl = region_loops(sub, holes=holes, min_hole_area=min_hole_area, box=full_box)
        if outer is not None:
            outers.append(outer)
            hole_loops += hl
    return outers, hole_loops


def enlarge_loop(L, factor, center=None):
    """Scale a (k, 2) loop by ``factor`` about ``center`` (default: its area centroid)."""
    L = np.asarray(L, float)
    if center is None:
        x, y = L[:, 0], L[:, 1]
        xn, yn = np.roll(x, -1), np.roll(y, -1)
        cr = x * yn - xn * y
        a = cr.sum() / 2.0
        if abs(a) < 1e-12:
            center = L.mean(axis=0)
        else:
            center = np.array([((x + xn) * cr).sum(), ((y + yn) * cr).sum()]) / (6.0 * a)
    return (L - center) * float(factor) + center


def _clip_segment(a, b, lo, hi):
    """The part of segment ``a``-``b`` inside the box ``lo``-``hi`` (Liang and Barsky), or None."""
    d = b - a
    t0, t1 = 0.0, 1.0
    for k in range(2):
        for p, q in ((-d[k], a[k] - lo[k]), (d[k], hi[k] - a[k])):
            if p == 0:
                if q < 0:
                    return None
                continue
            t = q / p
            if p < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
            if t0 > t1:
                return None
    return a + t0 * d, a + t1 * d


def regions_on_path(labels, path, step=1.0):
    """Labels a drag path crosses, in the order it first meets them.

    Parameters
    ----------
    labels : (H, W) int array
        Region map (0 = no region).
    path : (k, 2) float array
        Pointer positions (x, y) in the map's pixels.
    step : float
        Sampling step along the path, px.

    Returns
    -------
    list of int
        Distinct positive labels.
    """
    if not (np.isfinite(step) and step > 0):
        raise CreatorError(f"regions_on_path: step must be a positive number of pixels, got {step!r}.",
                           "Sample the path every pixel (step=1.0) or a few.")
    P = np.asarray(path, float).reshape(-1, 2)
    if len(P) == 0:
        return []
    h, w = labels.shape
    if len(P) > 1:
        # only the parts of the path over the map are sampled: a point far outside the picture
        # (a drag that left the page) costs nothing
        pieces = []
        for a, b in zip(P[:-1], P[1:]):
            cut = _clip_segment(a, b, (-0.5, -0.5), (w - 0.5, h - 0.5))
            if cut is None:
                continue
            a, b = cut
            n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
            pieces.append(a + np.linspace(0.0, 1.0, n + 1)[:, None] * (b - a))
        if not pieces:
            return []
        P = np.concatenate(pieces)
    xi = np.clip(np.round(P[:, 0]).astype(int), 0, w - 1)
    yi = np.clip(np.round(P[:, 1]).astype(int), 0, h - 1)
    seen = []
    for v in labels[yi, xi]:
        v = int(v)
        if v > 0 and v not in seen:
            seen.append(v)
    return seen
