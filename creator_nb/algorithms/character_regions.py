"""The whole character cut into MagicToon's regions, the lines and the open strokes included.

The silhouette comes from :func:`.foreground.character_mask` (every enclosed area, the
lines, open strokes). MagicToon's regions (Feng et al., "MagicToon", IEEE VR 2017, Sec. 4.1)
are kept inside it, plus the areas the ink encloses that the paper's saturation route
missed. Then:

* outline pixels join the region they bound (``skimage.segmentation.expand_labels`` within
  the silhouette, up to 1.5 line widths);
* what is left, open strokes (stick arms and legs, hair, antennae) and unoutlined fills,
  becomes parts of its own, each grown by one line width into the silhouette so that it
  overlaps the region it touches: its model is attached to the body;
* crumbs smaller than ``part_min_area`` go to the nearest region.

Pure numpy / scipy.ndimage / scikit-image.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi
from skimage.morphology import skeletonize
from skimage.segmentation import expand_labels

from .foreground import character_mask
from .masks import SegmentationFailure, bbox, dilate, grow_box, label_map
from .segment import Segmentation, segment

__all__ = ["line_width", "split_character", "segment_character", "REGION", "PART"]

REGION, PART = "region", "part"
_CROSS = ndi.generate_binary_structure(2, 1)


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


def split_character(foreground, ink, regions, *, min_area=50, part_min_area=None, region_fraction=0.002):
    """Cut a character silhouette into regions (with their outlines) and parts (open strokes).

    Parameters
    ----------
    foreground : (H, W) bool
        The character.
    ink : (H, W) bool
        Its drawn lines and fills.
    regions : list of (H, W) bool
        Enclosed regions (MagicToon's), any of them may reach outside ``foreground``.
    min_area : int
        Smallest region, px.
    region_fraction : float
        Regions smaller than this fraction of the picture join their neighbours (crayon grain
        and pupils make dozens of specks in MagicToon's saturation map).
    part_min_area : int, optional
        Smallest part, px (default: ten squared line widths, at least 30).

    Returns
    -------
    masks : list of (H, W) bool
        Regions first (by decreasing area), then parts; parts overlap the regions they touch.
    kinds : list of str
        ``"region"`` or ``"part"`` per mask.
    width : float
        The line width used.
    """
    fg = np.asarray(foreground, bool)
    ink = np.asarray(ink, bool) & fg
    shape = fg.shape
    w = line_width(ink)
    reach = int(np.ceil(1.5 * w)) + 1
    if part_min_area is None:
        part_min_area = max(30, int(10 * w * w))
    min_area = max(int(min_area), int(region_fraction * fg.size))
    kept = []
    for m in regions:
        inside = m & fg
        a = int(inside.sum())
        if a >= min_area and a >= 0.5 * int(m.sum()):
            kept.append(inside)
    # areas the ink encloses that no region holds (the saturation route missed them)
    taken = label_map(kept, shape) > 0
    lab, n = ndi.label(fg & ~dilate(ink, 1), structure=_CROSS)
    if n:
        areas = np.bincount(lab.ravel(), minlength=n + 1)
        covered = np.bincount(lab.ravel(), weights=taken.ravel(), minlength=n + 1)
        for i, sl in enumerate(ndi.find_objects(lab), start=1):
            if sl is None or areas[i] < min_area or covered[i] > 0.3 * areas[i]:
                continue
            m = np.zeros(shape, bool)
            m[sl] = (lab[sl] == i) & ~taken[sl]
            kept.append(m)
    kept.sort(key=lambda m: -int(m.sum()))
    L = label_map(kept, shape)
    L = np.where(fg, expand_labels(L, reach), 0)       # outline pixels join the region they bound
    rest = fg & (L == 0)
    plab, pn = ndi.label(rest, structure=np.ones((3, 3), bool))
    parts = []
    if pn:
        areas = np.bincount(plab.ravel(), minlength=pn + 1)
        for i, sl in enumerate(ndi.find_objects(plab), start=1):
            if sl is not None and areas[i] >= part_min_area:
                m = np.zeros(shape, bool)
                m[sl] = plab[sl] == i
                parts.append(m)
    parts.sort(key=lambda m: -int(m.sum()))
    n_reg = len(kept)
    for k, m in enumerate(parts):
        L[m] = n_reg + k + 1
    # crumbs go to the nearest region or part
    if (fg & (L == 0)).any() and L.max() > 0:
        L = np.where(fg, expand_labels(L, distance=max(shape)), 0)
    masks = [L == i + 1 for i in range(n_reg)]
    grow = max(int(np.ceil(w)), 2)
    for k in range(len(parts)):
        own = L == n_reg + k + 1
        if n_reg:   # overlap the body it touches
            sl = grow_box(bbox(own), grow + 1, shape)
            own[sl] = dilate(own[sl], grow) & fg[sl]
        masks.append(own)
    kinds = [REGION] * n_reg + [PART] * len(parts)
    return masks, kinds, w


def segment_character(rgb, *, min_area=50, part_min_area=None, region_fraction=0.002, block_size=None,
                      contrast=None, bridge=4, **paper_options):
    """Segment a drawing into the whole character's regions and parts.

    Parameters
    ----------
    rgb : (H, W, 3) uint8
        The drawing at the working height (600 px).
    min_area, part_min_area, region_fraction
        See :func:`split_character`.
    block_size, contrast, bridge
        See :func:`.foreground.character_mask`.
    **paper_options
        Passed to :func:`.segment.segment` (MagicToon's regions; ``bridge`` defaults to 0).

    Returns
    -------
    Segmentation
        ``mode == "character"``; ``masks`` and ``kinds`` as :func:`split_character`,
        ``character`` the silhouette, ``outline`` the ink, ``width`` the line width; the
        saturation and threshold maps are MagicToon's when its route found regions.

    Raises
    ------
    SegmentationFailure
        No drawing, noise, a blurred photo.
    """
    fg, ink = character_mask(rgb, block_size=block_size, contrast=contrast, bridge=bridge)
    # gaps are the silhouette's business here: the paper's regions are found without bridging
    # unless asked (areas behind a gap come in as enclosed areas of the ink)
    paper_options.setdefault("bridge", 0)
    try:
        paper = segment(rgb, min_area=min_area, **paper_options)
    except SegmentationFailure:
        paper = None
    masks, kinds, w = split_character(fg, ink, paper.masks if paper is not None else [],
                                      min_area=min_area, part_min_area=part_min_area,
                                      region_fraction=region_fraction)
    if not masks:
        raise SegmentationFailure("No part of the drawing is large enough to make a model.",
                                  hint="Draw bigger shapes, or photograph the drawing closer.")
    if paper is not None:
        sat, val, thr = paper.saturation, paper.value, paper.threshold
    else:
        from .outline import hsv_channels
        sat, val = hsv_channels(rgb)
        thr = ink
    params = dict(paper.params if paper is not None else {}, min_area=min_area, silhouette_bridge=bridge,
                  part_min_area=part_min_area)
    width = max(int(round(w)), 1)
    return Segmentation(saturation=sat, value=val, threshold=thr, outline_raw=ink, outline=ink,
                        fill=label_map(masks, fg.shape), background=~fg, masks=masks, width=width,
                        mode="character", params=params, boxes=[bbox(m) for m in masks],
                        kinds=kinds, character=fg, paper=paper)
