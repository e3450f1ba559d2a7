"""MagicToon's model creator: a photo of a paper drawing -> one textured model per region.

Sec. 4.1 (segmentation), 4.2 (mesh generation) and the Merge of 4.3 of Feng et al.,
"MagicToon: A 2D-to-3D Creative Cartoon Modeling System with Mobile AR". The steps:

1. :func:`creator_nb.io.image.load_drawing`: any image input, EXIF upright, 600 px high.
2. segmentation, by one of :data:`METHODS`:

   * ``"character"`` (default): :func:`creator_nb.algorithms.photo.character_regions.segment_character`,
     the whole character as a person sees it (every enclosed area, the lines, open strokes
     such as stick limbs as parts of their own, attached to the body), MagicToon's regions
     inside it. Gaps in an outline that are narrow next to the area they open onto are closed
     (:func:`creator_nb.algorithms.photo.gaps.outline_gaps`); one too wide to close is said
     (``_gap_notes``): an :class:`~creator_nb.errors.OpenOutlineError` when the open
     outline is most of the drawing, a warning otherwise, never a silent thin line;
   * ``"magictoon"``: :func:`creator_nb.algorithms.photo.segment.segment`, the paper's pipeline
     (the maps of Fig. 3 a-d; regions stop at the outline, meshes enlarged by 1.08).
3. per region: :func:`creator_nb.algorithms.photo.regions.piece_loops` (outer boundaries only by
   default), enlarged about its centroid (paper: 1.08), then the foundation's
   :func:`creator_nb.pipelines.sketch.modeling.model_from_loops` (conforming CDT with an area-dependent
   maximum-area constraint, circular inflation with a local radius, Laplacian smoothing,
   the drawing as front and back texture), all regions in one shared :class:`Frame`.

:func:`from_drawing` returns a :class:`DrawingResult`; :func:`merge` merges regions a drag
crossed into one region and one model (Fig. 3 e-h) and returns a new result.
"""
from __future__ import annotations

import time
import warnings

import numpy as np
from PIL import Image, ImageDraw

from creator_nb.algorithms.photo import character_regions as _character
from creator_nb.algorithms.photo.characters import group_characters
from creator_nb.algorithms.photo import foreground as _fgmod
from creator_nb.algorithms.photo import regions as _regions
from creator_nb.algorithms.photo import segment as _segment
from creator_nb.algorithms.photo.merge import merge_regions as _merge_regions
from creator_nb.errors import CreatorError, ModelingError, OpenOutlineError, SegmentationError
from creator_nb.io.image import DrawingImage, load_drawing
from creator_nb.pipelines.sketch.modeling import SIDES, Frame, model_from_loops
from creator_nb.model.drawing import TABLE2_STEPS, DrawingResult

__all__ = ["from_drawing", "merge", "max_area_for_region", "synthetic_drawing", "characters_of", "METHODS",
           "working_foreground"]

#: The columns of the paper's Table 2.

#: Segmentation methods of :func:`from_drawing`.
METHODS = ("character", "magictoon")

#: MagicToon's segmentation options (both methods) and their checks: (kind, low, high).
_SEGMENT_OPTIONS = {
    "mode": ("choice", _segment.MODES), "block_size": ("int", 3, 1001), "sat_offset": ("float", 0, 1),
    "dark_offset": ("float", 0, 1), "dark_margin": ("float", 0, 1), "outlier_saturation": ("float", 0, 1),
    "close_size": ("int", 0, 51), "open_size": ("int", 0, 51), "dilate_size": ("int", 0, 51),
    "min_area": ("int", 1, 100000), "max_width_iterations": ("int", 1, 100), "close_regions": ("bool",),
    "min_outline_fraction": ("float", 0, 1), "bridge": ("ints", 0, 20),
    "width_method": ("choice", ("distance", "thinning")), "cover_outline": ("bool",),
}
#: Options of the ``"character"`` method only.
_CHARACTER_OPTIONS = {"part_min_area": ("int", 1, 100000), "contrast": ("float", 0.5, 128),
                      "gap_fraction": ("float", 0, 0.5)}


def _check_option(name, value, rule):
    """The option's value, checked; a CreatorError naming the argument otherwise."""
    kind = rule[0]

    def bad(what):
        return CreatorError(f"from_drawing: {name}={value!r} is not valid: {what}.",
                            hint=f"Give {name} as {what}.")

    if kind == "choice":
        if not isinstance(value, str) or value not in rule[1]:
            raise bad(f"one of {list(rule[1])}")
        return value
    if kind == "bool":
        if not isinstance(value, (bool, np.bool_)):
            raise bad("True or False")
        return bool(value)
    lo, hi = rule[1], rule[2]
    if kind == "ints":   # one radius or a sequence of radii
        vals = [value] if np.isscalar(value) and not isinstance(value, str) else value
        if isinstance(vals, (str, bytes, dict)) or not hasattr(vals, "__iter__"):
            raise bad(f"an integer from {lo} to {hi} or a list of them")
        out = [_check_option(name, v, ("int", lo, hi)) for v in vals]
        if not out:
            raise bad(f"an integer from {lo} to {hi} or a list of them")
        return out[0] if np.isscalar(value) else tuple(out)
    if isinstance(value, (bool, np.bool_, str)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise bad(f"a number from {lo} to {hi}")
    if not (np.isfinite(float(value)) and lo <= float(value) <= hi):
        raise bad(f"a number from {lo} to {hi}")
    if kind == "int" and float(value) != int(value):
        raise bad(f"an integer from {lo} to {hi}")
    return int(value) if kind == "int" else float(value)


def max_area_for_region(area, density=3.0, minimum=2.0):
    """Triangle's maximum-area constraint (px^2) for a region of ``area`` px^2.

    ``sqrt(area) / density``: the constraint grows with the region, but more slowly than the
    region, so a small region gets relatively more triangles than a large one ("the smaller a
    region is, the more triangles will be generated", Sec. 4.2) while a large one stays cheap.
    A 600-px drawing of about 10 regions gets a few thousand vertices, as in Table 1.
    """
    return max(float(minimum), float(np.sqrt(max(area, 1.0))) / float(density))


def _fail(exc: _segment.SegmentationFailure, image: DrawingImage):
    where = None
    if exc.where is not None:
        where = tuple(float(v) for v in image.to_input(np.array([exc.where]))[0])
        msg = exc.message
        if "near (" in msg:  # report the place in the input's own pixels
            head = msg.split(" near (")[0]
            tail = msg.split(")", 1)[1] if ")" in msg else ""
            msg = f"{head} near ({where[0]:.0f}, {where[1]:.0f}){tail}"
    else:
        msg = exc.message
    return SegmentationError(msg, hint=exc.hint, where=where)


def _build_models(masks, rgb, opts, frame=None, name="drawing", start=0, kinds=None):
    """Loops and models for masks; every piece of a mask goes into its model.

    ``kinds[i] == "part"`` (an open stroke) is modelled with the local-radius circular
    inflation and not enlarged. Returns (kept indices, loops, holes, models, frame, timings in s).
    """
    t = {"boundaries": 0.0, "triangulate": 0.0, "inflate": 0.0, "smooth": 0.0, "texture": 0.0}
    t0 = time.perf_counter()
    loops, holes, keep = [], [], []
    for i, m in enumerate(masks):
        part = kinds is not None and i < len(kinds) and kinds[i] == _character.PART
        outers, hl = _regions.piece_loops(m, holes=opts["holes"], min_area=opts["min_area"],
                                          min_hole_area=opts["min_area"])
        outers = [L for L in outers if len(L) >= 8 and abs(_regions.loop_area(L)) >= 4]
        if not outers:
            continue
        f = 1.0 if part else opts["enlarge"]
        if len(outers) == 1:
            outers = [_regions.enlarge_loop(outers[0], f)]
        else:   # pieces that do not touch: each about its own centroid, so they keep their places
            outers = [_regions.enlarge_loop(L, f) for L in outers]
        loops.append(outers)
        holes.append(hl)
        keep.append(i)
    t["boundaries"] = time.perf_counter() - t0
    if frame is None and loops:
        frame = Frame.fit(np.vstack([L for Ls in loops for L in Ls]))
    h, w = rgb.shape[:2]
    models = []
    for j, (i, Ls, hl) in enumerate(zip(keep, loops, holes)):
        part = kinds is not None and i < len(kinds) and kinds[i] == _character.PART
        area = sum(abs(_regions.loop_area(L)) for L in Ls)
        P = np.vstack(Ls)
        lo = np.floor(P.min(axis=0)).astype(int) - 2
        hi = np.ceil(P.max(axis=0)).astype(int) + 3
        rect = (max(lo[0], 0), max(lo[1], 0), min(hi[0], w), min(hi[1], h))
        region = start + j + 1
        try:
            model = model_from_loops(
                Ls, rgb, holes=hl, name=f"{name}-region{region}",
                max_area=max_area_for_region(area, opts["density"]),
                inflation="circular" if part else opts["inflation"], thickness=opts["thickness"],
                smooth_iterations=opts["smooth_iterations"], frame=frame, texture_rect=rect,
                sides=opts.get("sides", "fill"),
                texture_mask=masks[i])   # the sides take the region's own colours, never the paper
        except CreatorError as exc:
            raise ModelingError(f"Region {region} could not be meshed: {exc.message}",
                                hint=exc.hint or "Merge it with a neighbour or redraw its outline.",
                                where=tuple(P.mean(axis=0))) from None
        for k, v in model.meta.get("timings", {}).items():
            t[k] = t.get(k, 0.0) + v
        meta = dict(model.meta)
        meta.update({"source": "drawing", "region": region, "shading": "toon",
                     "kind": _character.PART if part else _character.REGION,
                     "region_area_px": float(masks[i].sum()), "enlarge": 1.0 if part else opts["enlarge"]})
        model.meta = meta
        models.append(model)
    return keep, loops, holes, models, frame, t


def _inset(P, d):
    """A closed (k, 2) loop moved ``d`` px inwards along its vertex normals (holes: outwards)."""
    T = np.roll(P, -1, axis=0) - np.roll(P, 1, axis=0)
    N = np.column_stack([T[:, 1], -T[:, 0]]) / np.maximum(np.linalg.norm(T, axis=1), 1e-9)[:, None]
    side = 1.0 if _regions.loop_area(P) > 0 else -1.0   # normals point out of a positive (y-up) loop
    return P - side * d * N


def _fill_loops(loops, holes, size, scale):
    """(H, W) bool, ``size = (W, H)``: the working-pixel loops filled (holes cleared) at ``scale``
    pixels per working pixel.

    PIL's scanline fill also sets the pixels the boundary crosses, about half a pixel more on
    every side than "pixel centre inside"; the loops are moved in by that half pixel first, so
    a 3-px stroke stays 3 px wide.
    """
    w0, h0 = size
    canvas = Image.new("1", (int(w0), int(h0)), 0)
    draw = ImageDraw.Draw(canvas)
    outers = [L for Ls in loops for L in Ls]
    for group, value, d in ((outers, 1, 0.5), ([h for hl in holes for h in hl], 0, -0.5)):
        for L in group:
            P = _inset((np.asarray(L, float) + 0.5) * scale - 0.5, d)  # pixel centres stay centres
            draw.polygon([tuple(p) for p in P.tolist()], fill=value)
    return np.asarray(canvas, dtype=bool)


def _foreground(loops, holes, image: DrawingImage):
    """(H0, W0) bool: the loops filled (holes cleared) in the input's pixel frame."""
    return _fill_loops(loops, holes, image.input_size, 1.0 / image.scale)


def working_foreground(result: DrawingResult):
    """(H, W) bool: the pixels the models cover (``result.foreground``) at the working resolution.

    The same as ``result.foreground`` for a photo at the working height; for a larger photo its
    cost does not grow with the photo (joints are placed and refined on it).
    """
    h, w = result.image.shape
    return _fill_loops(result.loops, result.holes, (w, h), 1.0)


def _gap_notes(seg, image: DrawingImage):
    """What to say about the outline's gaps (``seg.outline_gaps``), in the input's pixels.

    Raises :class:`~creator_nb.errors.OpenOutlineError` when the areas behind the gaps too wide
    to close outweigh the whole silhouette (the model would be the line, not the shape).
    """
    def at(g):
        x, y = image.to_input(np.array([g.where]))[0]
        return f"({x:.0f}, {y:.0f})"

    closed = [g for g in seg.outline_gaps if g.closed]
    wide = [g for g in seg.outline_gaps if not g.closed]
    notes = []
    if closed:
        widest = max(g.width for g in closed) / image.scale
        notes.append(f"{'A gap' if len(closed) == 1 else f'{len(closed)} gaps'} in the outline "
                     f"(up to {widest:.0f} px) near {', '.join(at(g) for g in closed[:3])} "
                     f"{'was' if len(closed) == 1 else 'were'} closed.")
    if not wide:
        return notes
    g = max(wide, key=lambda g: g.room_area)
    where = tuple(float(v) for v in image.to_input(np.array([g.where]))[0])
    gap = g.width / image.scale
    if sum(o.room_area for o in wide) > int(seg.foreground.sum()):
        raise OpenOutlineError(
            f"The outline is not closed near {at(g)}: a {gap:.0f}-px gap, too wide to close safely, so only "
            "the line would be modelled, not the shape it outlines.",
            hint=f"Close the outline near {at(g)} (draw over the gap) and photograph the drawing again.",
            where=where)
    notes.append(f"An outline is not closed near {', '.join(at(o) for o in wide[:3])} (a {gap:.0f}-px gap, "
                 "too wide to close safely): that part is modelled as a thin line. Close the outline there "
                 "for a filled shape.")
    return notes


def _timings_ms(seg_s, t, load_s):
    ms = {
        "load": 1000 * load_s,
        "segmentation": 1000 * seg_s,
        "boundaries": 1000 * t["boundaries"],
        "triangulation": 1000 * t["triangulate"],
        "inflation": 1000 * (t["inflate"] + t["smooth"]),
        "texture": 1000 * t["texture"],
    }
    ms["total"] = ms["segmentation"] + ms["boundaries"] + ms["triangulation"] + ms["inflation"] + ms["texture"]
    return ms


def _check_args(method, holes, enlarge, density, inflation, thickness, smooth_iterations, height,
                name, progress, segment_options, sides="fill"):
    """The checked pipeline options; a CreatorError naming the argument otherwise."""
    if not isinstance(method, str) or method not in METHODS:
        raise CreatorError(f"from_drawing: method={method!r} is not valid.", hint=f"Use one of {list(METHODS)}.")
    allowed = dict(_SEGMENT_OPTIONS, **(_CHARACTER_OPTIONS if method == "character" else {}))
    bad = set(segment_options) - set(allowed)
    if bad:
        raise CreatorError(f"Unknown option(s) {sorted(bad)} for from_drawing (method={method!r}).",
                           hint=f"Segmentation options are {sorted(allowed)}.")
    seg = {k: _check_option(k, v, allowed[k]) for k, v in segment_options.items()}
    if enlarge is None:
        enlarge = 1.08 if method == "magictoon" else 1.0
    opts = dict(
        holes=_check_option("holes", holes, ("bool",)),
        enlarge=_check_option("enlarge", enlarge, ("float", 1.0, 1.5)),
        density=_check_option("density", density, ("float", 0.1, 20.0)),
        inflation=_check_option("inflation", inflation, ("choice", ("circular", "circular-global", "linear"))),
        thickness=_check_option("thickness", thickness, ("float", 0.05, 10.0)),
        smooth_iterations=_check_option("smooth_iterations", smooth_iterations, ("int", 0, 100)),
        height=_check_option("height", height, ("int", 64, 4000)),
        sides=_check_option("sides", sides, ("choice", SIDES)),
        name=name if isinstance(name, str) else None)
    if opts["name"] is None:
        raise CreatorError(f"from_drawing: name={name!r} is not valid.", hint="Give the models' name as text.")
    if progress is not None and not callable(progress):
        raise CreatorError("from_drawing: progress must be a function progress(fraction, step).",
                           hint="Pass a callable or None.")
    return opts, seg


def _too_many_specks(masks, shape):
    """True when the regions look like noise: dozens of regions, nearly all speck-sized."""
    if len(masks) < 25:
        return False
    areas = np.array([int(m.sum()) for m in masks])
    return bool(np.median(areas) < 1e-3 * shape[0] * shape[1] and areas.max() < 0.02 * shape[0] * shape[1])


def from_drawing(image, *, method="character", holes=False, enlarge=None, density=3.0, inflation="circular",
                 thickness=1.0, smooth_iterations=6, height=600, name="drawing", sides="fill",
                 progress=None, **segment_options) -> DrawingResult:
    """Textured 3D models of a paper drawing's regions (MagicToon Sec. 4.1-4.2).

    Parameters
    ----------
    image : path, bytes, (H, W[, 3|4]) array, PIL image or FileUpload widget/value
        A photo of the drawing (PNG, JPEG, ...; EXIF orientation honoured; uint8, uint16 or
        float arrays in [0, 1]).
    method : {"character", "magictoon"}
        ``"character"`` (default): the whole character as a person sees it: every enclosed
        region with its outline, and open strokes (stick limbs, hair, antennae) as thin parts
        of their own, attached to the region they touch. ``"magictoon"``: the paper's pipeline
        (regions stop at the outline; Fig. 3).
    holes : bool
        Keep regions' holes (default: outer boundaries only, as the paper).
    enlarge : float, optional
        Scale each region's boundary about its centroid (paper: 1.08, the default of
        ``"magictoon"``, closing the gaps outline removal leaves; ``"character"``: 1.0, since
        its regions already cover the outline).
    density : float
        Mesh density: the maximum-area constraint is ``sqrt(region area) / density`` px^2.
    inflation : {"circular", "circular-global", "linear"}
        Circular mapping (Eq. 1-2) with a local radius, the paper's global-radius version,
        or the linear distance of Fig. 5b. Parts (open strokes) always use the local radius.
    thickness : float
        Multiplies the inflation height.
    smooth_iterations : int
        Laplacian smoothing iterations.
    height : int
        Working height (paper: 600 px).
    name : str
        Models are named ``f"{name}-region{i}"``.
    sides : {"fill", "outline", "drawing"}
        What the models' sides show beyond the drawing, as for the sketch
        (:data:`creator_nb.pipelines.sketch.modeling.SIDES`): the region's
        nearest fill colour, a rim of the outline's colour, or the photo as it
        is (paper too). Kept in each model's ``meta["options"]`` and in the
        result's ``options`` (a merge uses it).
    progress : callable(fraction, step), optional
    **segment_options
        MagicToon's segmentation options, passed to :func:`creator_nb.algorithms.photo.segment.segment`
        (``mode="auto" | "saturation" | "darkness"``, ``min_area=50``, ``bridge=(0, 2, 4, 6)``,
        ...); with ``method="character"`` also ``part_min_area``, ``contrast`` and
        ``gap_fraction`` (the widest outline gap closed, as a fraction of the shape's size;
        0 closes none and says nothing; see
        :func:`creator_nb.algorithms.photo.character_regions.segment_character`).

    Returns
    -------
    DrawingResult

    Raises
    ------
    CreatorError
        An option is not valid (the message names it).
    ImageError
        The input is not a usable image.
    SegmentationError
        Blank page, no drawing, noise, too little contrast, or (``"magictoon"``) no closed
        outline (``where`` points at the gap, in the input's pixels).
    OpenOutlineError
        (``"character"``) an outline with a gap too wide to close that is most of the drawing
        (``where`` is the gap); when it is a smaller part, a warning says where it is instead.
    """
    opts, seg_opts = _check_args(method, holes, enlarge, density, inflation, thickness, smooth_iterations,
                                 height, name, progress, segment_options, sides)
    t0 = time.perf_counter()
    img = load_drawing(image, height=opts["height"])
    t1 = time.perf_counter()
    if progress:
        progress(0.1, "load")
    try:
        _fgmod.check_sharp(img.rgb)
        if method == "character":
            paper = {k: v for k, v in seg_opts.items() if k not in _CHARACTER_OPTIONS}
            extra = {k: v for k, v in seg_opts.items() if k in _CHARACTER_OPTIONS}
            seg = _character.segment_character(img.rgb, **extra, **paper)
        else:
            seg = _segment.segment(img.rgb, **seg_opts)
    except _segment.SegmentationFailure as exc:
        raise _fail(exc, img) from None
    if _too_many_specks(seg.masks, img.rgb.shape[:2]):
        raise SegmentationError(
            f"The picture looks like noise or texture ({len(seg.masks)} speck-sized regions), not a drawing.",
            hint="Photograph a drawing on plain paper, filling most of the picture, in even light.")
    t2 = time.perf_counter()
    if progress:
        progress(0.3, "segmentation")
    notes = []
    if seg.bridge and method == "magictoon":
        pts = ", ".join(f"({x / img.scale:.0f}, {y / img.scale:.0f})" for x, y in seg.gaps[:3])
        notes.append(f"The outline has gaps (up to {2 * seg.bridge} px at 600 px high)"
                     + (f" near {pts}" if pts else "") + "; they were bridged. "
                     "Close them on paper for cleaner regions.")
    if method == "character":
        notes += _gap_notes(seg, img)
    if seg.mode == "darkness" and seg_opts.get("mode", "auto") == "auto":
        notes.append("The saturation route found no closed outline; darkness contrast was used "
                     "(pencil or plain ink).")
    opts["min_area"] = int(seg.params.get("min_area", 50))
    kinds = list(seg.kinds) if seg.kinds else [_character.REGION] * len(seg.masks)
    keep, loops, hole_loops, models, frame, t = _build_models(seg.masks, img.rgb, opts, name=opts["name"],
                                                              kinds=kinds)
    if not models:
        raise SegmentationError("No region is large enough to make a model.",
                                hint="Draw bigger closed shapes, or photograph the drawing closer.")
    _tag_characters(models, [seg.masks[i] for i in keep], seg.foreground)
    n_chars = len(characters_of(models))
    if n_chars > 1:
        notes.append(f"{n_chars} characters were found on the sheet; each is its own set of models.")
    if progress:
        progress(0.9, "models")
    fg = _foreground(loops, hole_loops, img)
    for n in notes:
        warnings.warn(n, stacklevel=2)
    timings = _timings_ms(t2 - t1, t, t1 - t0)
    if progress:
        progress(1.0, "done")
    return DrawingResult(models=models, masks=[seg.masks[i] for i in keep], foreground=fg, loops=loops,
                         holes=hole_loops, image=img, segmentation=seg, frame=frame, timings=timings,
                         warnings=notes, options={**opts, **seg_opts, "method": method},
                         kinds=[kinds[i] for i in keep])


def _tag_characters(models, masks, silhouette):
    """Number each model's character (``meta["character"]``, 1 the largest): the drawn parts close
    together on the sheet (:func:`creator_nb.algorithms.photo.characters.group_characters`)."""
    labels, _ = group_characters(silhouette)
    for model, mask in zip(models, masks):
        ids = labels[mask & (labels > 0)]
        model.meta = {**model.meta, "character": int(np.bincount(ids).argmax()) if len(ids) else 1}


def characters_of(models) -> dict:
    """``{character number: [model indices]}`` of a drawing's models (``meta["character"]``; a model
    without one is character 1)."""
    out: dict = {}
    for i, m in enumerate(models):
        out.setdefault(int((getattr(m, "meta", None) or {}).get("character", 1)), []).append(i)
    return dict(sorted(out.items()))


def _with_region(model, region):
    """``model`` itself when it already has region number ``region``, else a copy that has it."""
    if model.meta.get("region") == region:
        return model
    kw = {k: getattr(model, k) for k in model.trait_names()
          if not k.startswith("_") and getattr(model, k) is not None}
    kw["meta"] = {**model.meta, "region": region}
    return type(model)(**kw)


def _region_ids(regions, n):
    """Checked, distinct 1-based region numbers; a CreatorError naming ``regions`` otherwise."""
    if isinstance(regions, (str, bytes, dict)) or not hasattr(regions, "__iter__"):
        raise CreatorError(f"merge: regions={regions!r} is not a list of region numbers.",
                           hint=f"Give region numbers from 1 to {n}, e.g. merge(result, [1, 2]).")
    ids = []
    for r in regions:
        if isinstance(r, (bool, np.bool_)) or not isinstance(r, (int, np.integer, float, np.floating)) \
                or not float(r).is_integer():
            raise CreatorError(f"merge: regions contains {r!r}, which is not a region number.",
                               hint=f"Give region numbers from 1 to {n}.")
        r = int(r)
        if not 1 <= r <= n:
            raise SegmentationError(f"There is no region {r}.", hint=f"Regions are numbered 1 to {n}.")
        if r not in ids:
            ids.append(r)
    return ids


def merge(result: DrawingResult, regions=None, *, path=None, sides=None) -> DrawingResult:
    """Merge regions into one region and one model (MagicToon Sec. 4.3, Fig. 3 e-h).

    Regions that do not touch become one model with several pieces.

    Parameters
    ----------
    result : DrawingResult
        Left unchanged (its models, masks and region numbers).
    regions : sequence of int, optional
        1-based region numbers (``result.labels`` values; model ``i`` is region ``i + 1``).
    path : (k, 2) float array, optional
        A drag path in the working picture's pixels; the regions it crosses are merged.
    sides : {"fill", "outline", "drawing"}, optional
        What the merged model's sides show (default: as the result was made, ``options["sides"]``).

    Returns
    -------
    DrawingResult
        A new result: the merged model replaces the first merged region's model, the other
        models are reused (renumbered copies where their number changes; same frame),
        ``merge_maps`` holds Fig. 3 e-h.

    Raises
    ------
    CreatorError
        ``regions`` or ``path`` is not valid.
    SegmentationError
        Fewer than two regions selected.
    """
    if not isinstance(result, DrawingResult):
        raise CreatorError(f"merge: result must be what from_drawing returned, not {type(result).__name__}.",
                           hint="Call merge(from_drawing(photo), [1, 2]).")
    if (regions is None) == (path is None):
        raise CreatorError("Give either the regions to merge or a drag path.",
                           hint="For example merge(result, [1, 2]) or merge(result, path=[(x0, y0), (x1, y1)]).")
    n = len(result.models)
    if path is not None:
        try:
            P = np.asarray(path, dtype=float).reshape(-1, 2)
        except (TypeError, ValueError):
            raise CreatorError("merge: path must be a list of (x, y) points.",
                               hint="For example path=[(10, 20), (200, 240)].") from None
        if not np.all(np.isfinite(P)):
            raise CreatorError("merge: path contains NaN or infinite points.", hint="Give finite (x, y) points.")
        ids = _regions.regions_on_path(result.labels, P)
    else:
        ids = _region_ids(regions, n)
    if len(ids) < 2:
        where = None
        if path is not None and len(P):
            where = tuple(result.image.to_input(P[:1])[0])
        raise SegmentationError("Select at least two regions to merge.",
                                hint="Drag across two or more regions of the drawing.", where=where)
    seg = result.segmentation
    t0 = time.perf_counter()
    mm = _merge_regions([result.masks[i - 1] for i in ids], seg.outline, seg.width)
    t1 = time.perf_counter()
    opts = dict(result.options)
    opts.setdefault("min_area", 50)
    if sides is not None:
        opts["sides"] = _check_option("sides", sides, ("choice", SIDES))
    first = min(ids) - 1
    _, loops, hl, models, _, t = _build_models([mm.region], result.image.rgb, opts,
                                               frame=result.frame, name=opts.get("name", "drawing"),
                                               start=first)
    if not models:
        raise SegmentationError("The merged region could not be traced.", hint="Try merging other regions.")
    models[0].meta = {**models[0].meta, "character": int(result.models[first].meta.get("character", 1))}
    drop = {i - 1 for i in ids}
    kinds = result.kinds or [_character.REGION] * n
    new_models, new_masks, new_loops, new_holes, new_kinds = [], [], [], [], []
    for i in range(n):
        if i == first:
            new_models.append(models[0])
            new_masks.append(mm.region)
            new_loops.append(loops[0])
            new_holes.append(hl[0])
            new_kinds.append(_character.REGION)
        elif i not in drop:
            new_models.append(result.models[i])
            new_masks.append(result.masks[i])
            new_loops.append(result.loops[i])
            new_holes.append(result.holes[i])
            new_kinds.append(kinds[i])
    new_models = [_with_region(m, k + 1) for k, m in enumerate(new_models)]   # model k is region k + 1
    fg = _foreground(new_loops, new_holes, result.image)
    timings = dict(result.timings)
    timings["merge"] = 1000 * (t1 - t0) + 1000 * sum(t.values())
    return result.replaced(models=new_models, masks=new_masks, loops=new_loops, holes=new_holes,
                           foreground=fg, merge_maps=mm, timings=timings, kinds=new_kinds)


def synthetic_drawing(seed=0, *, style="colour", size=(600, 520), line=7, gap=0, noise=6.0):
    """A procedural test drawing: a coloured cartoon with dark outlines, like a child's.

    A body (ellipse), a head (disc) overlapping it, two ears and a belly patch, outlined
    with ``line``-px strokes, plus one dangling internal line inside the body (the case of
    Fig. 4), on slightly noisy off-white paper.

    Parameters
    ----------
    seed : int
        Noise seed.
    style : {"colour", "pencil", "ink-colour"}
        ``"colour"``: saturated fills with black outlines (the paper's case); ``"pencil"``:
        grey lines, no fill (saturation carries nothing); ``"ink-colour"``: purple lines
        on paper, no fill (like AnimatedDrawings' char1).
    size : (H, W)
    line : int
        Outline thickness, px.
    gap : int
        Width (px) of a gap cut into the body's outline at its left end (0: closed).
    noise : float
        Standard deviation of the paper noise, in 8-bit levels.

    Returns
    -------
    rgb : (H, W, 3) uint8
    truth : (H, W) int32
        The true regions (1 body, 2 head, 3 left ear, 4 right ear, 5 belly; 0 outline/paper).
    """
    from skimage.draw import disk, ellipse, line_aa  # local: only tests and notebooks need it

    rng = np.random.default_rng(seed)
    H, W = size
    truth = np.zeros((H, W), np.int32)
    cx, cy = W / 2, H * 0.62
    shapes = [
        ("ellipse", (cy, cx, H * 0.24, W * 0.36), (230, 120, 40)),     # body
        ("disk", (H * 0.30, cx, H * 0.17), (250, 210, 60)),            # head
        ("disk", (H * 0.10, cx - W * 0.21, H * 0.06), (90, 170, 230)),  # left ear
        ("disk", (H * 0.10, cx + W * 0.21, H * 0.06), (90, 170, 230)),  # right ear
        ("ellipse", (cy + H * 0.05, cx, H * 0.09, W * 0.14), (240, 140, 170)),  # belly
    ]

    def pix(kind, p, grow=0.0):
        if kind == "disk":
            return disk(p[:2], p[2] + grow, shape=(H, W))
        return ellipse(p[0], p[1], p[2] + grow, p[3] + grow, shape=(H, W))

    for i, (kind, p, _) in enumerate(shapes):
        truth[pix(kind, p)] = i + 1
    outline = np.zeros((H, W), bool)
    for kind, p, _ in shapes:
        outer = np.zeros((H, W), bool)
        inner = np.zeros((H, W), bool)
        outer[pix(kind, p, line / 2)] = True
        inner[pix(kind, p, -line / 2)] = True
        outline |= outer & ~inner
    # a dangling internal line in the body (closed away by the per-region close, Fig. 4)
    for t in range(-line // 2, line // 2 + 1):
        rr, cc, _ = line_aa(int(cy - H * 0.02) + t, int(cx - W * 0.30), int(cy - H * 0.10) + t, int(cx - W * 0.20))
        ok = (rr >= 0) & (rr < H) & (cc >= 0) & (cc < W)
        outline[rr[ok], cc[ok]] = True
    if gap:
        x0 = int(cx - W * 0.36 - line)
        outline[int(cy - gap / 2):int(cy + gap / 2) + 1, max(x0 - 2, 0):x0 + 2 * line + 2] = False
    truth[outline] = 0
    paper = np.array([246, 243, 236], float)
    img = np.broadcast_to(paper, (H, W, 3)).copy()
    if style == "colour":
        for i, (_, _, col) in enumerate(shapes):
            img[truth == i + 1] = col
        img[outline] = (25, 22, 20)
    elif style == "pencil":
        img[outline] = (95, 95, 98)
    elif style == "ink-colour":
        img[outline] = (95, 55, 170)
    else:
        raise CreatorError(f"synthetic_drawing: unknown style {style!r}.", hint='Use "colour", "pencil" or "ink-colour".')
    img += rng.normal(0.0, noise, img.shape)
    return np.clip(img + 0.5, 0, 255).astype(np.uint8), truth
