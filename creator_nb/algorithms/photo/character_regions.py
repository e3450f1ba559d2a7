"""The whole character cut into MagicToon's regions, the lines and the open strokes included.

The silhouette comes from :func:`.foreground.character_mask` (every enclosed area, the
lines, open strokes). MagicToon's regions (Feng et al., "MagicToon", IEEE VR 2017, Sec. 4.1)
are kept inside it, plus the areas the ink encloses that the paper's saturation route
missed. Then:

* outline pixels join the region they bound (``skimage.segmentation.expand_labels`` within
  the silhouette, up to two line widths and two pixels);
* what is left, open strokes (stick arms and legs, hair, antennae) and unoutlined fills,
  becomes parts of its own, each grown by one line width into the silhouette so that it
  overlaps the region it touches: its model is attached to the body;
* crumbs smaller than ``part_min_area`` go to the nearest region;
* neighbours with no visible line between them (a crayon fill cut up by its grain) are joined.

Pure numpy / scipy.ndimage / scikit-image.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi
from skimage.segmentation import expand_labels

from creator_nb.algorithms.photo.foreground import character_mask
from creator_nb.algorithms.photo.gaps import CLOSE_FRACTION
from creator_nb.algorithms.photo.masks import SegmentationFailure, bbox, dilate, grow_box, label_map, line_width
from creator_nb.algorithms.photo.segment import Segmentation, segment

__all__ = ["line_width", "split_character", "merge_same_colour", "segment_character", "REGION", "PART"]

REGION, PART = "region", "part"
_CROSS = ndi.generate_binary_structure(2, 1)


def split_character(foreground, ink, regions, *, min_area=50, part_min_area=None, region_fraction=0.002,
                    rgb=None, colour_tolerance=12.0):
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
    rgb : (H, W, 3) uint8, optional
        The picture: neighbours with no visible line between them are joined
        (:func:`merge_same_colour`, ``colour_tolerance``); not done without it.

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
    full = fg.shape
    box = bbox(fg)
    if box is None:
        return [], [], 1.0
    min_area = max(int(min_area), int(region_fraction * fg.size))
    # everything below runs on the character's box
    box = grow_box(box, 2, full)
    kept = []
    for m in regions:
        m = np.asarray(m, bool)
        inside = m[box] & fg[box]
        a = int(inside.sum())
        if a >= min_area and a >= 0.5 * int(m.sum()):
            kept.append(inside)
    fg = fg[box]
    ink = np.asarray(ink, bool)[box] & fg
    if rgb is not None:
        rgb = np.asarray(rgb)[box]
    shape = fg.shape
    w = line_width(ink)
    reach = int(np.ceil(2 * w)) + 2
    if part_min_area is None:
        part_min_area = max(30, int(10 * w * w))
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
    if rgb is not None and L.max() > 1:
        L, n_reg, n_parts = merge_same_colour(L, rgb, ink, n_reg, colour_tolerance)
    else:
        n_parts = len(parts)
    masks = [L == i + 1 for i in range(n_reg)]
    grow = max(int(np.ceil(w)), 2)
    for k in range(n_parts):
        own = L == n_reg + k + 1
        if n_reg:   # overlap the body it touches
            sl = grow_box(bbox(own), grow + 1, shape)
            own[sl] = dilate(own[sl], grow) & fg[sl]
        masks.append(own)
    kinds = [REGION] * n_reg + [PART] * n_parts
    out = []
    for m in masks:
        f = np.zeros(full, bool)
        f[box] = m
        out.append(f)
    return out, kinds, w


def merge_same_colour(L, rgb, ink, n_regions, tolerance=12.0, line_depth=6.0):
    """Join neighbouring labels with no visible line between them (one crayon fill cut by its grain).

    Two labels that touch merge when their mean colours are alike (CIELAB distance below
    ``tolerance``, taken off the ink where they have any) and the picture where they meet is
    not darker than both (L*, 3x3 minimum) by ``line_depth`` or 2.5 times their own spread of
    L*, whichever is more: a drawn line between them, or a different fill, keeps them apart.

    Parameters
    ----------
    L : (H, W) int
        Labels ``1..n_regions`` (regions), then parts; 0 = none.
    rgb : (H, W, 3) uint8
    ink : (H, W) bool
    n_regions : int
    tolerance : float
        CIELAB distance (about 2.3 is "just noticeable").
    line_depth : float
        How much darker (L*, 0-100) the meeting must be to count as a drawn line.

    Returns
    -------
    L : (H, W) int32
        Relabelled: regions first (a merge with a region is a region), each group by decreasing area.
    n_regions, n_parts : int
    """
    from skimage.color import rgb2lab
    n = int(L.max())
    lab = rgb2lab(np.asarray(rgb)[..., :3].astype(np.float32) / np.float32(255)).reshape(-1, 3)
    flat = L.ravel()
    off = ~np.asarray(ink, bool).ravel()
    cnt = np.bincount(flat, minlength=n + 1).astype(float)
    cnt_off = np.bincount(flat, weights=off, minlength=n + 1)
    mean = np.zeros((n + 1, 3))
    use_off = cnt_off > 0.2 * cnt
    for c in range(3):
        all_ = np.bincount(flat, weights=lab[:, c], minlength=n + 1)
        some = np.bincount(flat, weights=lab[:, c] * off, minlength=n + 1)
        mean[:, c] = np.where(use_off, some / np.maximum(cnt_off, 1), all_ / np.maximum(cnt, 1))
    # how much each label's lightness varies by itself at a small scale (crayon grain, paper
    # texture; not the slow change of light and shadow)
    L0 = lab[:, 0].reshape(L.shape)
    grain = (L0 - ndi.uniform_filter(L0, 9)).ravel() ** 2
    sq = np.where(use_off, np.bincount(flat, weights=grain * off, minlength=n + 1) / np.maximum(cnt_off, 1),
                  np.bincount(flat, weights=grain, minlength=n + 1) / np.maximum(cnt, 1))
    spread = np.sqrt(sq)
    # where two labels meet (4-neighbours): how dark the picture gets there (3x3 minimum of L*)
    dark = ndi.minimum_filter(lab[:, 0].reshape(L.shape), size=3).ravel()
    idx = np.arange(L.size).reshape(L.shape)
    pa, pb = [], []
    for a, b in ((idx[:, :-1], idx[:, 1:]), (idx[:-1], idx[1:])):
        a, b = a.ravel(), b.ravel()
        ok = (flat[a] > 0) & (flat[b] > 0) & (flat[a] != flat[b])
        pa.append(a[ok])
        pb.append(b[ok])
    a, b = np.concatenate(pa), np.concatenate(pb)
    parent = np.arange(n + 1)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    if len(a):
        lo, hi = np.minimum(flat[a], flat[b]), np.maximum(flat[a], flat[b])
        keys, inv = np.unique(lo.astype(np.int64) * (n + 1) + hi, return_inverse=True)
        k = len(keys)
        m = np.bincount(inv, minlength=k).astype(float)
        line = np.bincount(inv, weights=0.5 * (dark[a] + dark[b]), minlength=k) / m
        i, j = keys // (n + 1), keys % (n + 1)
        same = np.linalg.norm(mean[i] - mean[j], axis=1) < tolerance
        depth = np.maximum(line_depth, 2.5 * np.maximum(spread[i], spread[j]))
        no_line = line > np.minimum(mean[i, 0], mean[j, 0]) - depth
        ok = np.flatnonzero(same & no_line & (m >= 3))
        # regions with regions first; then parts join a group, but never bridge two regions
        for q in sorted(ok, key=lambda q: (j[q] > n_regions, -m[q])):
            ri, rj = find(int(i[q])), find(int(j[q]))
            if ri == rj or (j[q] > n_regions and ri <= n_regions and rj <= n_regions):
                continue
            parent[max(ri, rj)] = min(ri, rj)   # the smaller number: a region wins over a part
    roots = np.array([find(v) for v in range(n + 1)])
    merged = roots[L]
    ids = [int(v) for v in np.unique(merged) if v > 0]
    area = np.bincount(merged.ravel(), minlength=n + 1)
    regs = sorted((v for v in ids if v <= n_regions), key=lambda v: -area[v])
    parts = sorted((v for v in ids if v > n_regions), key=lambda v: -area[v])
    lut = np.zeros(n + 1, np.int32)
    for k, v in enumerate(regs + parts, start=1):
        lut[v] = k
    return lut[merged], len(regs), len(parts)


def segment_character(rgb, *, min_area=50, part_min_area=None, region_fraction=0.002, block_size=None,
                      contrast=None, bridge=4, gap_fraction=CLOSE_FRACTION, **paper_options):
    """Segment a drawing into the whole character's regions and parts.

    Parameters
    ----------
    rgb : (H, W, 3) uint8
        The drawing at the working height (600 px).
    min_area, part_min_area, region_fraction
        See :func:`split_character`.
    block_size, contrast, bridge, gap_fraction
        See :func:`.foreground.character_mask`.
    **paper_options
        Passed to :func:`.segment.segment` (MagicToon's regions; ``bridge`` defaults to 0 and
        ``mode`` to ``"saturation"``, the paper's route).

    Returns
    -------
    Segmentation
        ``mode == "character"``; ``masks`` and ``kinds`` as :func:`split_character`,
        ``character`` the silhouette, ``outline`` the ink, ``width`` the line width,
        ``outline_gaps`` the gaps closed and those too wide to close (:func:`.gaps.outline_gaps`); the
        saturation and threshold maps are MagicToon's when its route found regions.

    Raises
    ------
    SegmentationFailure
        No drawing, noise, a blurred photo.
    """
    fg, ink, gaps = character_mask(rgb, block_size=block_size, contrast=contrast, bridge=bridge,
                                   gap_fraction=gap_fraction, return_gaps=True)
    # gaps are the silhouette's business here: the paper's regions are found without bridging
    # unless asked (areas behind a gap come in as enclosed areas of the ink)
    paper_options.setdefault("bridge", 0)
    # and on the saturation route only: areas a pencil or ink line encloses come in from the ink
    paper_options.setdefault("mode", "saturation")
    try:
        paper = segment(rgb, min_area=min_area, **paper_options)
    except SegmentationFailure:
        paper = None
    masks, kinds, w = split_character(fg, ink, paper.masks if paper is not None else [],
                                      min_area=min_area, part_min_area=part_min_area,
                                      region_fraction=region_fraction, rgb=rgb)
    if not masks:
        raise SegmentationFailure("No part of the drawing is large enough to make a model.",
                                  hint="Draw bigger shapes, or photograph the drawing closer.")
    if paper is not None:
        sat, val, thr = paper.saturation, paper.value, paper.threshold
    else:
        from creator_nb.algorithms.photo.outline import hsv_channels
        sat, val = hsv_channels(rgb)
        thr = ink
    params = dict(paper.params if paper is not None else {}, min_area=min_area, silhouette_bridge=bridge,
                  part_min_area=part_min_area, gap_fraction=gap_fraction)
    width = max(int(round(w)), 1)
    return Segmentation(saturation=sat, value=val, threshold=thr, outline_raw=ink, outline=ink,
                        fill=label_map(masks, fg.shape), background=~fg, masks=masks, width=width,
                        mode="character", params=params, boxes=[bbox(m) for m in masks],
                        kinds=kinds, character=fg, paper=paper, outline_gaps=gaps)
