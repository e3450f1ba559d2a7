"""MagicToon's outline map (Fig. 3 b-c): adaptive threshold of the saturation, darker pixels only.

From Sec. 4.1 of "MagicToon: A 2D-to-3D Creative Cartoon Modeling System with Mobile AR"
(Feng et al., IEEE VR 2017): outline pixels differ in saturation from their neighbourhood
and "are darker than their neighboring pixels"; saturation outliers are removed, the map
is closed, opened and dilated with 3-px kernels. The outline width (thinning iterations,
capped at 20) sizes the later closing and erosion kernels.

``mode="darkness"`` adds an adaptive threshold on the value (brightness) channel, for
pencil or black ink on white paper, where the saturation carries nothing.

Pure numpy / scipy.ndimage / scikit-image.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi
from skimage.color import rgb2hsv
from skimage.filters import threshold_local
from skimage.morphology import skeletonize, thin

from creator_nb.algorithms.photo.masks import SegmentationFailure, bbox, close, dilate, open_

__all__ = ["OUTLINE_MODES", "hsv_channels", "outline_map", "outline_width", "skeleton_ends",
           "gap_location", "gap_points"]

OUTLINE_MODES = ("saturation", "darkness")


def odd(n, least=3):
    """The odd integer nearest ``n`` (at least ``least``)."""
    n = max(least, int(round(n)))
    return n if n % 2 else n + 1


def hsv_channels(rgb):
    """HSV saturation and value of an RGB picture: two (H, W) float arrays in [0, 1]."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] < 3 or min(rgb.shape[:2]) < 8:
        raise SegmentationFailure(f"segment needs an (H, W, 3) RGB picture, got shape {rgb.shape}.",
                                  hint="Load the picture with creator_nb.io.image.load_drawing first.")
    if rgb.dtype != np.uint8:
        hsv = rgb2hsv(rgb[..., :3])
        return hsv[..., 1], hsv[..., 2]
    # HSV's definition (as skimage.color.rgb2hsv): V = max, S = (max - min) / max
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    mx = np.maximum(np.maximum(r, g), b)
    mn = np.minimum(np.minimum(r, g), b)
    v = mx * np.float32(1 / 255)
    s = (mx - mn) / np.maximum(mx, 1).astype(np.float32)     # 0 where max is 0 (then max - min is 0)
    return s, v


def outline_map(saturation, value, *, mode="saturation", block_size=31, sat_offset=0.04,
                dark_offset=0.05, dark_margin=0.01, outlier_saturation=0.9,
                close_size=3, open_size=3, dilate_size=3):
    """Outline pixels of a drawing (Fig. 3b and the outline part of 3c).

    Parameters
    ----------
    saturation, value : (H, W) float arrays in [0, 1]
        HSV saturation (S) and value (V) channels.
    mode : {"saturation", "darkness"}
        ``"saturation"``: the paper's route, adaptive threshold on S, kept where the pixel is
        darker than its neighbourhood. ``"darkness"``: the union of that and an adaptive
        threshold on V (pencil, black ink, low-saturation photos).
    block_size : int
        Side of the adaptive threshold's neighbourhood, px (odd).
    sat_offset, dark_offset : float
        How much a pixel's S must differ from (V must be below) its neighbourhood mean.
    dark_margin : float
        A saturation-route pixel must be at least this much darker than its neighbourhood.
    outlier_saturation : float
        Saturation-route pixels more saturated than this are outliers (removed).
    close_size, open_size, dilate_size : int
        Square kernels of the close, open and final dilation (paper: dilation 3).

    Returns
    -------
    threshold : (H, W) bool
        The adaptive-threshold map (Fig. 3b).
    outline : (H, W) bool
        After outlier removal, close, open and dilation.
    """
    if mode not in OUTLINE_MODES:
        raise SegmentationFailure(f"Unknown outline mode {mode!r}.", hint=f"Use one of {OUTLINE_MODES}.")
    block = odd(block_size)
    s_loc = threshold_local(saturation, block, method="mean")
    v_loc = threshold_local(value, block, method="mean")
    darker = value < v_loc - dark_margin
    b = (np.abs(saturation - s_loc) > sat_offset) & darker
    keep = b & (saturation <= outlier_saturation)          # outliers removed
    if mode == "darkness":
        dark = value < v_loc - dark_offset
        b = b | dark
        keep = keep | dark
    out = dilate(open_(close(keep, close_size // 2), open_size // 2), dilate_size // 2)
    return b, out


def outline_width(outline, max_iterations=20, method="distance"):
    """Average outline width as the number of thinning iterations (paper: capped at 20).

    Parameters
    ----------
    outline : (H, W) bool
    max_iterations : int
        The paper's cap (20).
    method : {"distance", "thinning"}
        ``"thinning"`` counts ``skimage.morphology.thin`` iterations until nothing changes
        (the paper's count, ~25 ms per iteration at 600 px). ``"distance"`` (default)
        estimates it from one chessboard distance transform: ``2 d - 1`` for the depth ``d``
        of the deepest pixel, the width of the thickest line.

    Returns
    -------
    int, in [1, max_iterations]
    """
    outline = np.asarray(outline, bool)
    box = bbox(outline)
    if box is None:
        return 1
    cur = np.pad(outline[box], 1)
    if method == "distance":
        depth = int(ndi.distance_transform_cdt(cur, metric="chessboard").max())
        return int(min(max(2 * depth - 1, 1), max_iterations))
    if method != "thinning":
        raise SegmentationFailure(f"Unknown outline width method {method!r}.",
                                  hint='Use "distance" or "thinning".')
    for k in range(1, max_iterations + 1):
        nxt = thin(cur, max_num_iter=1)
        if np.array_equal(nxt, cur):
            return max(1, k - 1)
        cur = nxt
    return max_iterations


def skeleton_ends(outline):
    """(k, 2) ``(x, y)`` end points of the outline's skeleton: skeleton pixels with one 8-neighbour."""
    outline = np.asarray(outline, bool)
    box = bbox(outline)
    if box is None:
        return np.zeros((0, 2))
    sk = skeletonize(np.pad(outline[box], 1))
    nb = ndi.convolve(sk.astype(np.uint8), np.ones((3, 3), np.uint8), mode="constant")
    ey, ex = np.nonzero(sk & (nb == 2))
    return np.column_stack([ex + box[1].start - 1, ey + box[0].start - 1]).astype(float)


def gap_location(outline):
    """Where an outline is probably open: ``(x, y)`` midpoint of the two closest skeleton ends, or None."""
    outline = np.asarray(outline, bool)
    if not outline.any():
        return None
    P = skeleton_ends(outline)
    if len(P) == 0:
        ys, xs = np.nonzero(outline)
        return float(xs.mean()), float(ys.mean())
    if len(P) == 1:
        return float(P[0, 0]), float(P[0, 1])
    if len(P) > 400:
        P = P[np.linspace(0, len(P) - 1, 400).astype(int)]
    D = np.linalg.norm(P[:, None] - P[None], axis=2)
    np.fill_diagonal(D, np.inf)
    i, j = np.unravel_index(np.argmin(D), D.shape)
    mid = (P[i] + P[j]) / 2
    return float(mid[0]), float(mid[1])


def gap_points(outline, bridge, k=5):
    """Midpoints ``(x, y)`` of skeleton-end pairs closer than a bridge of radius ``bridge`` closes."""
    P = skeleton_ends(outline)
    if len(P) < 2:
        return []
    if len(P) > 400:
        P = P[np.linspace(0, len(P) - 1, 400).astype(int)]
    D = np.linalg.norm(P[:, None] - P[None], axis=2)
    np.fill_diagonal(D, np.inf)
    i, j = np.nonzero(np.triu(D <= 2 * bridge + 4))
    pts = []
    for a, b in sorted(zip(i, j), key=lambda ab: D[ab]):
        m = (P[a] + P[b]) / 2
        if all(np.hypot(*(m - q)) > 10 for q in pts):
            pts.append(m)
        if len(pts) == k:
            break
    return [(float(x), float(y)) for x, y in pts]
