"""MagicToon's segmentation of a photographed cartoon drawing (Sec. 4.1, Fig. 3 a-d).

From "MagicToon: A 2D-to-3D Creative Cartoon Modeling System with Mobile AR" (Feng et al.,
IEEE VR 2017). The maps follow the paper's Fig. 3:

====  ==========================================================================
a     saturation channel of the HSV picture
b     adaptive threshold of (a), kept where darker than the neighbourhood
c     final outline map: (b) without outliers, closed, opened, dilated, plus the
      enclosed regions smaller than 50 px (:mod:`.outline`)
d     region maps: flood fill of the complement of (c); each region closed with
      the outline-width kernel to remove internal lines (:mod:`.enclosed`)
e-h   merge (Sec. 4.3, :mod:`.merge`)
====  ==========================================================================

Children also draw with pencil or black ink on white paper, where the saturation carries
nothing: ``mode="auto"`` (the default) runs the paper's saturation route and falls back to
the darkness route (:func:`.outline.outline_map`) when the saturation route finds no closed
region or needs a wider gap bridge. Failures raise :class:`.masks.SegmentationFailure`.

Pure numpy / scipy.ndimage / scikit-image.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage as ndi

from creator_nb.algorithms.photo.enclosed import (
    bridged_regions,
    close_regions as _close_regions,
    cover_outline as _cover_outline,
)
from creator_nb.algorithms.photo.enclosed import fill_regions
from creator_nb.algorithms.photo.masks import SegmentationFailure, bbox, dilate, label_map
from creator_nb.algorithms.photo.masks import bbox as _bbox  # noqa: F401  (names the figures notebook uses)
from creator_nb.algorithms.photo.masks import grow_box as _grow  # noqa: F401
from creator_nb.algorithms.photo.merge import MergeMaps, merge_regions
from creator_nb.algorithms.photo.outline import (
    gap_location,
    gap_points,
    hsv_channels,
    odd,
    outline_map,
    outline_width,
)

__all__ = ["SegmentationFailure", "Segmentation", "MergeMaps", "MODES", "segment", "merge_regions",
           "label_map", "fill_regions", "outline_map", "outline_width", "gap_location"]

MODES = ("auto", "saturation", "darkness")


@dataclass
class Segmentation:
    """Every intermediate map of the segmentation (paper Fig. 3 a-d).

    Attributes
    ----------
    saturation : (H, W) float32
        Fig. 3a, HSV saturation in [0, 1].
    value : (H, W) float32
        HSV value (brightness), used by the darkness route.
    threshold : (H, W) bool
        Fig. 3b, the adaptive-threshold map (before outlier removal and morphology).
    outline_raw : (H, W) bool
        Outline after outlier removal, close, open and dilation (before small regions join).
    outline : (H, W) bool
        Fig. 3c, the final outline map.
    fill : (H, W) int32
        Flood-fill labels of the complement of ``outline_raw`` (0 on outline pixels).
    background : (H, W) bool
        The paper around the drawing: fill components touching the image border.
    masks : list of (H, W) bool
        Fig. 3d, one closed mask per region, sorted by decreasing area.
    width : int
        Average outline width in thinning iterations (px; the close/erode kernel size).
    mode : str
        The route actually used: ``"saturation"`` or ``"darkness"`` (saturation + darkness).
    small_regions : int
        Enclosed regions under ``min_area`` that joined the outline map.
    bridge : int
        Radius (px) of the gap bridging that was needed (0: the outline was closed).
    gaps : list of (x, y)
        Where gaps of the outline were bridged (empty when ``bridge == 0``).
    boxes : list of (slice, slice)
        Each mask's tight bounding box (rows, columns), or None for an empty mask.
    params : dict
        The parameters used.
    kinds : list of str
        Per mask, ``"region"`` (enclosed) or ``"part"`` (an open stroke or an unoutlined
        fill, from :func:`.character_regions.segment_character`); empty means all regions.
    character : (H, W) bool or None
        The whole character's silhouette when the segmentation made one.
    paper : Segmentation or None
        MagicToon's own segmentation, when this one was built on it.
    outline_gaps : list of Gap
        ``"character"``: the outline's gaps wider than the silhouette's bridge
        (:func:`.gaps.outline_gaps`): those closed, then those too wide to close.
    """

    saturation: np.ndarray
    value: np.ndarray
    threshold: np.ndarray
    outline_raw: np.ndarray
    outline: np.ndarray
    fill: np.ndarray
    background: np.ndarray
    masks: list
    width: int
    mode: str
    small_regions: int = 0
    params: dict = field(default_factory=dict)
    bridge: int = 0
    gaps: list = field(default_factory=list)
    boxes: list = field(default_factory=list)
    kinds: list = field(default_factory=list)
    character: np.ndarray = None
    paper: object = None
    outline_gaps: list = field(default_factory=list)

    @property
    def regions(self):
        """Fig. 3d as an (H, W) int32 label map (0 = none; smaller regions drawn on top)."""
        return label_map(self.masks, self.saturation.shape)

    @property
    def foreground(self):
        """(H, W) bool: the character's silhouette, or the union of the region masks."""
        if self.character is not None:
            return self.character
        return label_map(self.masks, self.saturation.shape) > 0

    def maps(self):
        """The named maps of Fig. 3 a-d, for display: dict of name -> (H, W) array."""
        return {"a_saturation": self.saturation, "b_threshold": self.threshold,
                "c_outline": self.outline, "d_regions": self.regions}


class _Route:
    """One outline route (saturation or darkness) and its choice of gap bridge."""

    def __init__(self, sat, val, mode, p, min_px):
        self.mode, self.p = mode, p
        self.thr, self.outline_raw = outline_map(
            sat, val, mode=mode, block_size=p["block_size"], sat_offset=p["sat_offset"],
            dark_offset=p["dark_offset"], dark_margin=p["dark_margin"],
            outlier_saturation=p["outlier_saturation"], close_size=p["close_size"],
            open_size=p["open_size"], dilate_size=p["dilate_size"])
        self.count = int(np.count_nonzero(self.outline_raw))
        bridges = p["bridge"]
        bridges = sorted({int(bridges)} if np.isscalar(bridges) else {int(v) for v in bridges})
        self.bridge, self.n_regions = bridges[0], 0
        if self.count < min_px:
            return
        areas = {}

        def area(b):   # the area the outline encloses with gaps up to 2 b closed
            if b not in areas:
                regions = fill_regions(dilate(self.outline_raw, b), p["min_area"])[2]
                areas[b] = (sum(int(m.sum()) for m in regions), len(regions))
            return areas[b][0]

        chosen, a0 = bridges[0], area(bridges[0])
        if len(bridges) > 1:
            a_wide = area(bridges[-1])
            if a_wide > max(1.25 * a0, a0 + 0.002 * sat.size):   # a gap was really open
                chosen = bridges[-1]
                for b in bridges[1:-1]:    # the narrowest bridge that does (almost) as well
                    if area(b) >= 0.9 * a_wide:
                        chosen = b
                        break
        self.bridge, self.n_regions = chosen, areas[chosen][1]

    def usable(self, min_px):
        return self.count >= min_px and self.n_regions > 0

    def finish(self, sat, val):
        """The Segmentation of this route (Fig. 3 c-d)."""
        p, bridge, outline_raw = self.p, self.bridge, self.outline_raw
        fill, background, regions, small = bridged_regions(outline_raw, bridge, p["min_area"])
        outline = outline_raw | small
        width = outline_width(outline, p["max_width_iterations"], p["width_method"])
        masks = _close_regions(regions, outline, width) if p["close_regions"] else regions
        if p["cover_outline"] and masks:
            masks = _cover_outline(masks, outline, width)
        n_small = int(ndi.label(small, structure=ndi.generate_binary_structure(2, 1))[1])
        return Segmentation(saturation=sat, value=val, threshold=self.thr, outline_raw=outline_raw,
                            outline=outline, fill=fill, background=background, masks=masks,
                            width=int(width), mode=self.mode, small_regions=n_small, params=dict(p),
                            bridge=bridge, gaps=gap_points(outline_raw, bridge) if bridge else [],
                            boxes=[bbox(m) for m in masks])


def segment(rgb, *, mode="auto", block_size=None, sat_offset=0.04, dark_offset=0.05,
            dark_margin=0.01, outlier_saturation=0.9, close_size=3, open_size=3, dilate_size=3,
            min_area=50, max_width_iterations=20, close_regions=True, min_outline_fraction=0.002,
            bridge=(0, 2, 4, 6), width_method="distance", cover_outline=False):
    """Segment a drawing into region maps (MagicToon Sec. 4.1, Fig. 3 a-d).

    Parameters
    ----------
    rgb : (H, W, 3) uint8
        The drawing at the working height (600 px in the paper).
    mode : {"auto", "saturation", "darkness"}
        Outline detector. ``"auto"`` uses the paper's saturation route and switches to
        ``"darkness"`` (saturation + darkness contrast) when it finds no outline or no closed
        region, or when darkness closes the outline with less gap bridging.
    block_size : int, optional
        Adaptive-threshold neighbourhood (default: H / 20, odd, at least 15).
    sat_offset, dark_offset, dark_margin, outlier_saturation : float
        See :func:`outline_map`.
    close_size, open_size, dilate_size : int
        Noise close / open and the final dilation kernel (paper: 3).
    min_area : int
        Regions smaller than this join the outline map (paper: 50 px).
    max_width_iterations : int
        Cap of the thinning iterations that measure the outline width (paper: 20).
    close_regions : bool
        Close each region with the outline-width kernel (paper: yes; Fig. 4 shows both).
    min_outline_fraction : float
        Fewer outline pixels than this fraction of the picture means "no outline".
    bridge : int or sequence of int
        Gap bridging radii to try (px; 0 is the paper's behaviour). Before the flood fill the
        outline is dilated by the radius so gaps up to twice as wide close; regions then grow
        back over the added halo. The smallest radius is kept unless a larger one encloses
        clearly more area (then ``Segmentation.gaps`` says where the gaps were).
    width_method : {"distance", "thinning"}
        How :func:`outline_width` counts the thinning iterations.
    cover_outline : bool
        Grow the regions over the outline (see :func:`cover_outline`; not in the paper).

    Returns
    -------
    Segmentation

    Raises
    ------
    SegmentationFailure
        No outline (blank page, too little contrast), or outlines that enclose nothing
        (``where`` is then the likely gap).
    """
    if mode not in MODES:
        raise SegmentationFailure(f"Unknown segmentation mode {mode!r}.", hint=f"Use one of {MODES}.")
    sat, val = hsv_channels(rgb)
    h = sat.shape[0]
    p = dict(block_size=odd(block_size if block_size else max(15, h / 20)), sat_offset=sat_offset,
             dark_offset=dark_offset, dark_margin=dark_margin, outlier_saturation=outlier_saturation,
             close_size=close_size, open_size=open_size, dilate_size=dilate_size, min_area=min_area,
             max_width_iterations=max_width_iterations, close_regions=close_regions,
             bridge=bridge, width_method=width_method, cover_outline=cover_outline)
    min_px = min_outline_fraction * sat.size
    route = _Route(sat, val, "darkness" if mode == "darkness" else "saturation", p, min_px)
    if mode == "auto" and (not route.usable(min_px) or route.bridge > 0):
        # no outline, nothing closed, or only closed after bridging gaps: try darkness too
        alt = _Route(sat, val, "darkness", p, min_px)
        if not route.usable(min_px):
            if alt.usable(min_px) or alt.count > route.count:
                route = alt
        elif alt.usable(min_px) and alt.bridge < route.bridge:
            route = alt
    if route.count < min_px:
        raise SegmentationFailure(
            "No outline was found: the page looks blank or the lines are too faint.",
            hint="Draw the outlines with a dark or coloured pen, press harder, and photograph "
                 "the drawing in even light.")
    seg = route.finish(sat, val)
    if not seg.masks:
        where = gap_location(seg.outline)
        at = f" near ({where[0]:.0f}, {where[1]:.0f})" if where else ""
        raise SegmentationFailure(
            f"The outline is not closed{at}: no enclosed region was found.",
            hint="Close the outline (draw over the gap) or make the lines thicker, then take the photo again.",
            where=where)
    return seg
