"""What the photo pipeline made from a drawing: its regions' models, masks and maps (MagicToon).

Scene files store it (``Scene.drawing``), so a reopened photo scene can still merge regions.
"""
from __future__ import annotations

import numpy as np
from traitlets import Any, Dict, Float, Instance, Int, List, Unicode

from creator_nb.algorithms.photo import segment as _segment
from creator_nb.algorithms.photo.masks import label_map as _label_map
from creator_nb.model.frame import DrawingImage, Frame
from creator_nb.model.scene import Model
from creator_nb.model.stored import Stored
from creator_nb.model.traits import Array

__all__ = ["DrawingResult", "TABLE2_STEPS"]

#: MagicToon's Table 2 columns (milliseconds per step).
TABLE2_STEPS = ("segmentation", "triangulation", "inflation", "total")


class DrawingResult(Stored):
    """What :func:`from_drawing` made; scene files store it (``Scene.drawing``), so a reopened
    photo scene can still merge.

    Attributes
    ----------
    models : list of Model
        One closed, textured model per region, in one world frame.
    masks : list of (H, W) bool
        Each model's region mask at the working resolution (``image.rgb``'s pixels).
    foreground : (H0, W0) bool
        The pixels the models cover together (their enlarged outer boundaries, minus holes
        when holes are on), in the input image's upright pixel frame.
    loops : list of list of (k, 2) float
        Each model's outer loops, one per piece (working pixels, after enlargement).
    holes : list of list of (j, 2) float
        Each model's hole loops (empty unless ``holes=True``).
    image : DrawingImage
        The working picture and its mapping to the input frame.
    segmentation : Segmentation
        Every segmentation map (Fig. 3 a-d), the outline width, the route used (after a scene
        file is opened: the outline, its width and the regions; the other maps are remade).
    frame : Frame
        Pixel-to-world map shared by all models.
    timings : dict
        Milliseconds: ``load``, ``segmentation``, ``boundaries``, ``triangulation``,
        ``inflation`` (inflation + smoothing), ``texture``, ``total`` (all but ``load``).
    merge_maps : MergeMaps or None
        Fig. 3 e-h of the last merge (not stored).
    warnings : list of str
    options : dict
    kinds : list of str
        Per model, ``"region"`` (an enclosed area and its outline) or ``"part"`` (an open
        stroke or an unoutlined fill, attached to the region it touches).
    """

    models = List(Instance(Model), help="One closed, textured model per region.").tag(stored=True)
    masks = List(help="Each model's region mask, (H, W) bool at the working resolution.").tag(stored=True)
    # an Array trait: assigning never compares the (H0, W0) mask element by element (seconds at 4000 px)
    foreground = Array(dtype=bool, shape=(None, None), finite=False,
                       help="(H0, W0) bool: the pixels the models cover, input frame.").tag(stored=True)
    loops = List(help="Each model's outer loops (working pixels).").tag(stored=True)
    holes = List(help="Each model's hole loops (working pixels).").tag(stored=True)
    picture = Array(dtype=np.uint8, shape=(None, None, 3), help="The working picture, (H, W, 3) uint8.").tag(stored=True)
    input_size = List(help="(width, height) of the input photo, upright.").tag(stored=True)
    scale = Float(1.0, help="Working pixels per input pixel.").tag(stored=True)
    source = Unicode("", help="Where the photo came from.").tag(stored=True)
    outline = Any(None, help="(H, W) bool outline map the merge uses.").tag(stored=True)
    width = Int(1, help="Outline width, px (the merge's erosion kernel).").tag(stored=True)
    mode = Unicode("", help="The segmentation route used.").tag(stored=True)
    origin_px = List(help="The world frame's origin in working pixels.").tag(stored=True)
    px_per_unit = Float(1.0, help="Working pixels per world unit.").tag(stored=True)
    timings = Dict(help="Milliseconds per step.").tag(stored=True)
    warnings = List(help="Notes for the user (bridged gaps, the route used).").tag(stored=True)
    options = Dict(help="The options used.").tag(stored=True)
    kinds = List(help='Per model, "region" or "part".').tag(stored=True)
    merge_maps = Any(None, help="Fig. 3 e-h of the last merge (not stored).")

    def __init__(self, *, image=None, segmentation=None, frame=None, **traits):
        if image is not None:
            traits.update(picture=image.rgb, input_size=[int(v) for v in image.input_size],
                          scale=float(image.scale), source=str(image.source))
        if segmentation is not None:
            traits.update(outline=np.asarray(segmentation.outline, bool), width=int(segmentation.width),
                          mode=str(segmentation.mode))
        if frame is not None:
            traits.update(origin_px=[float(v) for v in frame.origin_px], px_per_unit=float(frame.px_per_unit))
        super().__init__(**traits)
        self._segmentation = segmentation

    @property
    def image(self) -> DrawingImage:
        """The working picture and its mapping to the input frame."""
        return DrawingImage(rgb=self.picture, input_size=tuple(self.input_size), scale=self.scale,
                            source=self.source)

    @property
    def frame(self) -> Frame:
        """Pixel-to-world map shared by all models."""
        return Frame(tuple(self.origin_px), self.px_per_unit)

    @property
    def segmentation(self):
        """The Segmentation (remade from the stored outline and masks after a file is opened)."""
        if getattr(self, "_segmentation", None) is None:
            from creator_nb.algorithms.photo.outline import hsv_channels
            sat, val = hsv_channels(self.picture)
            outline = np.zeros(self.picture.shape[:2], bool) if self.outline is None else np.asarray(self.outline, bool)
            lab = self.labels
            self._segmentation = _segment.Segmentation(
                saturation=sat, value=val, threshold=outline, outline_raw=outline, outline=outline,
                fill=lab, background=lab == 0, masks=list(self.masks), width=int(self.width), mode=self.mode,
                kinds=list(self.kinds))
        return self._segmentation

    def replaced(self, **changes) -> "DrawingResult":
        """A new result with ``changes`` (trait values) and everything else shared with this one."""
        state = {name: getattr(self, name) for name in self.trait_names() if not name.startswith("_")}
        state.update(changes)
        out = DrawingResult(**state)
        out._segmentation = self._segmentation
        return out

    @property
    def labels(self):
        """(H, W) int32 region map of ``masks`` (label i + 1 for model i; smaller masks on top)."""
        return _label_map(self.masks, self.image.shape)

    @property
    def maps(self):
        """Named maps of Fig. 3 (a-d, and e-h after a merge), for display."""
        seg = self.segmentation
        out = {"a_saturation": seg.saturation, "b_threshold": seg.threshold,
               "c_outline": seg.outline, "d_regions": self.labels}
        if self.merge_maps is not None:
            mm = self.merge_maps
            out.update({"e_merged": mm.merged, "f_combined": mm.combined,
                        "g_eroded": mm.eroded, "h_region": mm.region})
        return out

    def table1(self):
        """Table 1's row: regions, vertices, triangles (summed over the models)."""
        return {"regions": len(self.models),
                "vertices": int(sum(m.n_vertices for m in self.models)),
                "triangles": int(sum(m.n_faces for m in self.models))}

    def table2(self):
        """Table 2's row (ms): segmentation, triangulation, inflation, total."""
        return {k: float(self.timings.get(k, 0.0)) for k in TABLE2_STEPS}
