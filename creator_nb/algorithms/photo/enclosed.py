"""MagicToon's region maps (Fig. 3d, Fig. 4): the areas an outline map encloses.

The complement of the outline is flood filled (4-connected); components touching the
picture's border are the paper, enclosed components smaller than ``min_area`` join the
outline, the others are the regions. Each region is then closed with a kernel of the outline
width, growing only over outline pixels, which removes internal lines (Fig. 4).

Not in the paper: :func:`bridged_regions` closes small gaps in the outline by dilating it
before the fill and giving the regions back the added halo; :func:`cover_outline` grows the
regions over the outline pixels.

Pure numpy / scipy.ndimage / scikit-image.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi
from skimage.segmentation import expand_labels

from creator_nb.algorithms.photo.masks import bbox, close, dilate, grow_box, label_map

__all__ = ["fill_regions", "bridged_regions", "close_regions", "cover_outline"]

_CROSS = ndi.generate_binary_structure(2, 1)


def fill_regions(outline, min_area=50):
    """Flood-fill enclosed regions of the complement of an outline map.

    Parameters
    ----------
    outline : (H, W) bool
    min_area : int
        Enclosed regions smaller than this (px) join the outline (paper: 50).

    Returns
    -------
    fill : (H, W) int32
        4-connected labels of ``~outline`` (0 on the outline).
    background : (H, W) bool
        Components touching the image border.
    regions : list of (H, W) bool
        The enclosed regions of at least ``min_area`` px, by decreasing area.
    small : (H, W) bool
        The enclosed regions under ``min_area``.
    """
    lab, n = ndi.label(~np.asarray(outline, bool), structure=_CROSS)
    areas = np.bincount(lab.ravel(), minlength=n + 1)
    border = np.zeros(n + 1, bool)
    border[np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]])] = True
    border[0] = False
    enclosed = ~border
    enclosed[0] = False
    big = np.flatnonzero(enclosed & (areas >= min_area))
    big = big[np.argsort(-areas[big], kind="stable")]
    small = enclosed & (areas < min_area)
    return lab.astype(np.int32), border[lab], [lab == i for i in big], small[lab]


def bridged_regions(outline, bridge, min_area=50):
    """:func:`fill_regions` with gaps up to ``2 * bridge`` px closed, the regions grown back over the halo.

    Returns
    -------
    fill, background, regions, small
        As :func:`fill_regions`; ``background``, ``regions`` and ``small`` exclude ``outline``.
    """
    if bridge <= 0:
        return fill_regions(outline, min_area)
    fill, background, regions, small = fill_regions(dilate(outline, bridge), min_area)
    if regions:
        lab = label_map(regions, outline.shape)
        grown = ndi.maximum_filter(lab, size=2 * bridge + 1, mode="constant")
        lab = np.where(lab > 0, lab, grown)
        lab[outline] = 0
        regions = [lab == i + 1 for i in range(len(regions))]
    return fill, background & ~outline, regions, small & ~outline


def close_regions(regions, outline, width):
    """Close each region with a ``width``-px square to remove internal outlines (Fig. 4).

    A region may only grow over outline pixels, never over the paper or other regions.

    Parameters
    ----------
    regions : list of (H, W) bool
    outline : (H, W) bool
        The final outline map (Fig. 3c).
    width : int
        Kernel size (the average outline width); the square's radius is ``ceil(width / 2)``.

    Returns
    -------
    list of (H, W) bool
    """
    r = (int(width) + 1) // 2
    out = []
    for m in regions:
        box = bbox(m)
        if box is None or r <= 0:
            out.append(m.copy())
            continue
        sl = grow_box(box, r + 1, m.shape)
        res = np.zeros(m.shape, bool)
        res[sl] = m[sl] | (close(m[sl], r) & outline[sl])
        out.append(res)
    return out


def cover_outline(masks, outline, width):
    """Grow regions over the outline pixels within ``2 * width + 1`` px (``skimage.segmentation.expand_labels``).

    Not in the paper (its regions stop at the outline and the meshes are enlarged by 1.08
    instead); with it the models also cover the drawn lines.

    Parameters
    ----------
    masks : list of (H, W) bool
    outline : (H, W) bool
    width : int

    Returns
    -------
    list of (H, W) bool
    """
    lab = label_map(masks, outline.shape)
    grown = expand_labels(lab, distance=2 * int(width) + 1)
    lab = np.where((lab == 0) & outline, grown, lab)
    return [lab == i + 1 for i in range(len(masks))]
