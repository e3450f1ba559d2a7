"""The modeling pipeline: strokes (or outline loops) to a textured, closed model.

CREATOR's 2D-to-3D modeling system (creator_report.txt, section "2D-to-3D
Modeling System", Fig. 3): contour analysis -> Delaunay + Ruppert -> inflation
by distance, mirrored back -> Laplacian smoothing -> bounding-box UVs. The
pieces live in :mod:`creator_nb.algorithms`; this module runs them in order,
times each step, reports progress, and returns a :class:`~creator_nb.model.scene.Model`.

:func:`model_from_loops` is the shared back half (from outline loops on), used
by :func:`from_strokes` and by the photo pipeline (MagicToon regions).
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw
from scipy import ndimage as ndi

from creator_nb.algorithms.sketch import contour as _contour
from creator_nb.algorithms.sketch import texture as _texture
from creator_nb.algorithms.sketch.inflate import (
    HEIGHT_MODES,
    boundary_distance,
    height_field,
    medial_balls,
    mirror_surface,
    split_chords,
)
from creator_nb.algorithms.sketch.smooth import hc_smooth
from creator_nb.algorithms.sketch.strokes import resample
from creator_nb.algorithms.sketch.texture import (
    SIDES,
    content_box,
    extend_colours,
    mask_core,
    nearest_inside,
    rect_uv,
)
from creator_nb.algorithms.sketch.triangulate import (
    area_for_target,
    edge_length_for_area,
    triangulate_loops,
)
from creator_nb.algorithms.sketch.winding import signed_area
from creator_nb.pipelines.checks import (
    Range,
    as_rgba_image,
    check_choice,
    check_flag,
    check_number,
    check_points,
)
from creator_nb.errors import CreatorError, ModelingError, OptionError, SketchError
from creator_nb.pipelines.sketch import parts as _parts
from creator_nb.pipelines.sketch.raster import PEN_WIDTH, render_strokes
from creator_nb.model.frame import Frame
from creator_nb.model.scene import Model, Stroke

__all__ = ["Frame", "contour_spacing", "from_strokes", "model_from_loops", "STEPS", "LIMITS",
           "MAX_TEXTURE", "MAX_STROKES", "MAX_FRONT_VERTICES", "SIDES", "kept_pixels", "MASK_FRINGE"]

#: The pipeline's steps, in order, as named in timings and progress reports.
STEPS = ("contour", "triangulate", "inflate", "smooth", "texture")

#: Allowed values of the numeric options, checked before any work is done.
LIMITS = {
    "target_vertices": Range(50, 200_000, integer=True),
    "max_area": Range(0.0, 1e12, lo_open=True),
    "thickness": Range(0.0, 10.0, lo_open=True, why="1 gives round cross-sections."),
    "smooth_iterations": Range(0, 200, integer=True),
    "min_angle": Range(0.0, 34.0, why="Ruppert's refinement (Triangle) is only sure to finish "
                                      "for minimum angles up to about 34 degrees."),
    "close_tolerance": Range(0.0, 10.0),
    "canvas_size": Range(1, 16384, integer=True),
    "outline_width": Range(0.0, 500.0),
}

#: Longest side, in pixels, of the canvas a drawing is rendered on and of a
#: model's texture: a bigger drawing is scaled down to it, never allocated whole.
MAX_TEXTURE = 2048

#: Depth in pixels below the edge of a segmented mask (``texture_mask``) from which a texture's
#: colours are taken: segmentations of photos carry a fringe of paper about two pixels wide
#: (measured by ``benchmarks/bench_texture_paper.py`` against the exact masks of the test set).
MASK_FRINGE = 3.5

#: Most strokes one call accepts.
MAX_STROKES = 10_000

#: Most front-face vertices a ``max_area`` may ask for (the model has about twice as many).
MAX_FRONT_VERTICES = 250_000

#: Margin, in pixels, around the strokes' box when they are rendered without an image.
_MARGIN = 16


class _Clock:
    def __init__(self, progress, steps):
        self.timings = {}
        self.progress = progress
        self.steps = steps
        self._t = time.perf_counter()

    def done(self, step, report=True):
        now = time.perf_counter()
        self.timings[step] = self.timings.get(step, 0.0) + (now - self._t)
        self._t = now
        if report and self.progress is not None:
            k = self.steps.index(step) + 1 if step in self.steps else len(self.steps)
            self.progress(k / len(self.steps), step)


def _front_vertices(area: float, max_area: float) -> float:
    """Vertices of the front face for a maximum-area constraint (inverse of ``area_for_target``)."""
    return 0.78 * float(area) / float(max_area)


def _mirrored_volume(Vf: np.ndarray, F: np.ndarray) -> float:
    """Signed volume of a front surface ``Vf (n, 3)``, ``F (m, 3)`` closed by its mirror in z = 0.

    The mirrored back (reversed faces) encloses as much as the front, so the
    volume is twice the prism volume under the front: ``2 * sum(area_xy * mean z)``
    (the same as :func:`creator_nb.algorithms.mesh.normals.signed_volume` of the
    closed mesh, from half the faces and no cross products).
    """
    x, y, z = Vf[:, 0], Vf[:, 1], Vf[:, 2]
    a, b, c = F[:, 0], F[:, 1], F[:, 2]
    area = 0.5 * ((x[b] - x[a]) * (y[c] - y[a]) - (x[c] - x[a]) * (y[b] - y[a]))
    return float(2.0 * np.dot(area, z[a] + z[b] + z[c]) / 3.0)


def _as_list(items, name: str) -> list:
    """A list of strokes/loops; a lone (k, 2) array or a string is refused with a hint."""
    if items is None:
        return []
    if isinstance(items, (str, bytes, dict)):
        raise OptionError(f"{name} must be a list of point arrays, not a {type(items).__name__}.",
                          f"Pass {name}=[points, ...].", argument=name)
    if isinstance(items, np.ndarray) and items.ndim == 2 and items.shape[1] == 2 \
            and np.issubdtype(items.dtype, np.number):
        raise OptionError(f"{name} is one (k, 2) array, not a list of them.",
                          f"Wrap it in a list: {name}=[points].", argument=name)
    try:
        return list(items)
    except TypeError:
        raise OptionError(f"{name} must be a list, not {type(items).__name__}.",
                          f"Pass {name}=[points, ...].", argument=name) from None


def _check_hooks(name, progress, stages):
    if not isinstance(name, str):
        raise OptionError(f"name must be text, not {type(name).__name__}.", argument="name")
    if progress is not None and not callable(progress):
        raise OptionError("progress must be a function(fraction, step) or None.", argument="progress")
    if stages is not None and not isinstance(stages, dict):
        raise OptionError(f"stages must be a dict to fill, or None, not {type(stages).__name__}.",
                          argument="stages")


def _check_shape_options(inflation, thickness, smooth_iterations, min_angle):
    inflation = check_choice(inflation, "inflation", HEIGHT_MODES)
    thickness = check_number(thickness, "thickness", LIMITS["thickness"])
    smooth_iterations = check_number(smooth_iterations, "smooth_iterations", LIMITS["smooth_iterations"])
    min_angle = check_number(min_angle, "min_angle", LIMITS["min_angle"])
    return inflation, thickness, smooth_iterations, min_angle


def _check_rect(rect, image):
    try:
        r = np.asarray(rect, dtype=float).reshape(4)
    except (TypeError, ValueError):
        raise OptionError(f"texture_rect must be four numbers (x0, y0, x1, y1), not {rect!r:.40}.",
                          argument="texture_rect") from None
    if not np.isfinite(r).all() or r[2] <= r[0] or r[3] <= r[1]:
        raise OptionError(f"texture_rect {tuple(r.tolist())} is not a rectangle (x0 < x1, y0 < y1).",
                          argument="texture_rect")
    if image is not None and (r[2] <= 0 or r[3] <= 0 or r[0] >= image.shape[1] or r[1] >= image.shape[0]):
        raise OptionError(f"texture_rect {tuple(r.tolist())} lies outside the {image.shape[1]} x "
                          f"{image.shape[0]} image.", argument="texture_rect")
    return tuple(r.tolist())


def _image_source(image) -> np.ndarray:
    """A (h, w, 3|4) uint8 image as it is (no copy: regions crop it), anything else converted."""
    if isinstance(image, np.ndarray) and image.dtype == np.uint8 and image.ndim == 3 \
            and image.shape[2] in (3, 4) and image.shape[0] and image.shape[1]:
        return image
    return as_rgba_image(image, "image")


def _cap_texture(crop: np.ndarray) -> np.ndarray:
    """The crop as an RGBA texture, scaled down to at most :data:`MAX_TEXTURE` px a side.

    UVs are relative to the texture's rectangle, so scaling keeps them valid.
    """
    h, w = crop.shape[:2]
    k = MAX_TEXTURE / max(h, w)
    if k < 1.0:
        size = (max(int(round(w * k)), 1), max(int(round(h * k)), 1))
        return np.asarray(Image.fromarray(np.ascontiguousarray(crop), "RGBA").resize(size, Image.LANCZOS)).copy()
    return np.ascontiguousarray(crop).copy()


def kept_pixels(outer, inner, rect, sides, outline_width, texture_mask):
    """(h, w) bool in the texture crop ``rect`` (x0, y0, x1, y1): the pixels whose colours a texture keeps.

    Every other texel is painted the colour of the nearest kept one
    (:func:`creator_nb.algorithms.sketch.texture.extend_colours`).

    The loops filled (holes cleared), or ``texture_mask`` cropped and cut to its core
    (:func:`creator_nb.algorithms.sketch.texture.mask_core`, :data:`MASK_FRINGE` deep, or the
    outline's width for ``'fill'``). The loops are the outline's
    centre line, so the inner half of the outline's ink is inside: kept for ``sides='outline'``
    (the nearest colour beyond the rim is the ink's), taken away with a pixel more for ``'fill'``
    (the pixels within ``outline_width / 2 + 1.5`` px of the loops, an exact distance, so the
    round joints :func:`creator_nb.pipelines.sketch.raster.render_strokes` draws are covered too).
    """
    x0, y0, x1, y1 = rect
    w, h = x1 - x0, y1 - y0
    shift = lambda L: [tuple(p) for p in (np.asarray(L, float) - [x0, y0]).tolist()]  # noqa: E731
    if texture_mask is None:
        img = Image.new("1", (w, h), 0)
        draw = ImageDraw.Draw(img)
        for group, value in ((outer, 1), (inner, 0)):
            for L in group:
                draw.polygon(shift(L), fill=value)
    else:   # a segmentation: its edge holds a fringe of paper; colours come from its core
        depth = max(float(outline_width), MASK_FRINGE) if sides == "fill" else MASK_FRINGE / 2
        return mask_core(texture_mask[y0:y1, x0:x1], depth)
    keep = np.asarray(img, dtype=bool)
    if outline_width > 0 and sides == "fill":   # the ink band: within half the width (and a pixel) of the loops
        lines = Image.new("1", (w, h), 0)
        draw = ImageDraw.Draw(lines)
        for L in outer + inner:
            P = shift(L)
            draw.line(P + P[:1], fill=1, width=1)
        near = ndi.distance_transform_edt(~np.asarray(lines, dtype=bool)) <= 0.5 * outline_width + 1.5
        keep = keep & ~near
    return keep


def _orient(loops, holes):
    outer = [L if signed_area(L) > 0 else L[::-1] for L in loops]
    inner = [L if signed_area(L) < 0 else L[::-1] for L in holes]
    return outer, inner


def model_from_loops(loops, image=None, *, holes=(), name="model", target_vertices=None,
                     max_area=None, inflation="circular", thickness=1.0, smooth_iterations=6,
                     min_angle=30.0, frame=None, texture_rect=None, sides="fill",
                     texture_mask=None, outline_width=0.0, progress=None, stages=None, _clock=None):
    """Inflate outline loops into a closed, textured model.

    Parameters
    ----------
    loops : list of (k, 2) float arrays
        Outer boundaries in drawing pixels (x right, y down), any orientation,
        not crossing each other.
    image : (H, W, 3|4) array, optional
        The drawing (uint8; float 0-1, uint16, grey and bool images are
        converted, see :func:`creator_nb.pipelines.checks.as_rgba_image`): its content
        is cropped into the texture (at most :data:`MAX_TEXTURE` px a side,
        scaled down beyond) and the UVs index
        it. Without one the model gets a plain paper-coloured texture.
    holes : list of (k, 2) float arrays
        Hole loops inside the outer ones.
    name : str
    target_vertices : int, optional
        Approximate number of vertices of the model (default 3000), used to
        choose ``max_area`` when that is not given.
    max_area : float, optional
        Triangle's maximum-area constraint in px^2 (the front face's triangles).
    inflation : {'circular', 'circular-global', 'linear'}
        See :func:`creator_nb.algorithms.sketch.inflate.height_field`.
    thickness : float
        Multiplies the height (1 = round cross-sections).
    smooth_iterations : int
        HC Laplacian smoothing iterations (0 to skip).
    min_angle : float
        Ruppert's minimum angle in degrees.
    frame : Frame, optional
        Pixel-to-world map; default fits the loops. Pass one frame for all the
        regions of a drawing so they keep their places.
    texture_rect : (x0, y0, x1, y1), optional
        The texture's rectangle in drawing pixels (default: the drawing's
        coloured content together with the loops' bounding box).
    sides : {'fill', 'outline', 'drawing'}
        What the model's sides show (:data:`SIDES`). Every texel outside the
        character is painted the colour of the nearest texel inside it, so no
        paper shows on the model: with ``'fill'`` the outline's ink band is
        painted over too (the sides show the nearest fill colour), with
        ``'outline'`` it is kept (a rim of the outline's colour); ``'drawing'``
        keeps the drawing as it is (paper included, the first release).
    texture_mask : (H, W) bool array, optional
        The character's pixels in ``image`` (default: the loops filled, holes
        cleared).
    outline_width : float
        Width in pixels of the outline's ink, centred on the loops (0: no band).
    progress : callable(fraction, step), optional
    stages : dict, optional
        Filled with the intermediate arrays, in drawing pixels (for figures and
        benchmarks): ``rings`` (resampled loops), ``spacing``, ``V2 (n, 2)``
        and ``F2 (m, 3)`` (the flat triangulation), ``Eb`` (its boundary
        edges), ``is_b``; after chord splitting ``V2s``, ``F2s``, ``is_bs``;
        ``D`` (distance to the outline), ``balls`` (``(C, R)`` or None),
        ``h`` (heights), ``X (N, 3)`` and ``G (M, 3)`` (the inflated mesh
        before smoothing), ``fixed`` (the rim), ``Xs`` (after smoothing);
        ``texture_mask`` (the character's pixels in the texture crop, before
        any scaling) and ``texture_source`` (for each of its pixels the flat
        index of the crop pixel its colour comes from), or None for both.

    Returns
    -------
    Model
        ``V (n, 3)`` world units, ``F (m, 3)``, ``UV (n, 2)``, ``texture
        (h, w, 4)``; ``meta`` holds ``px_per_unit``, ``origin_px``,
        ``timings`` (seconds per step) and ``boundary`` (indices of the
        silhouette vertices).
    """
    inflation, thickness, smooth_iterations, min_angle = _check_shape_options(
        inflation, thickness, smooth_iterations, min_angle)
    _check_hooks(name, progress, stages)
    if target_vertices is not None:
        target_vertices = check_number(target_vertices, "target_vertices", LIMITS["target_vertices"])
    if max_area is not None:
        max_area = check_number(max_area, "max_area", LIMITS["max_area"])
    if frame is not None and not isinstance(frame, Frame):
        raise OptionError(f"frame must be a Frame, not {type(frame).__name__}.", argument="frame")
    if image is not None:
        image = _image_source(image)
    if texture_rect is not None:
        texture_rect = _check_rect(texture_rect, image)
    sides = check_choice(sides, "sides", SIDES)
    outline_width = check_number(outline_width, "outline_width", LIMITS["outline_width"])
    if texture_mask is not None:
        texture_mask = np.asarray(texture_mask)
        if image is None or texture_mask.shape != image.shape[:2] or texture_mask.dtype != bool:
            raise OptionError(f"texture_mask must be an (H, W) bool array the size of the image"
                              f"{'' if image is None else ' ' + str(image.shape[:2])}, not {texture_mask.dtype} "
                              f"{texture_mask.shape}.", argument="texture_mask")
    clock = _clock or _Clock(progress, STEPS[1:])
    loops = [check_points(L, f"loop {i + 1}") for i, L in enumerate(_as_list(loops, "loops"))]
    loops = [L for L in loops if len(L) >= 3]
    if not loops:
        raise SketchError("There is no outline to inflate.", "Draw a closed outline first.")
    holes = [check_points(H, f"hole {i + 1}") for i, H in enumerate(_as_list(holes, "holes"))]
    outer, inner = _orient(loops, [H for H in holes if len(H) >= 3])
    area = sum(signed_area(L) for L in outer) + sum(signed_area(L) for L in inner)
    if not area > 0:
        raise SketchError("The outline encloses no area.", "Draw a bigger closed outline.")
    if max_area is None:
        max_area = area_for_target(area, (target_vertices or 3000) // 2)
    max_area = float(max_area)
    if _front_vertices(area, max_area) > MAX_FRONT_VERTICES:
        smallest = area_for_target(area, MAX_FRONT_VERTICES)
        raise OptionError(
            f"max_area={max_area:g} px^2 would make about {_front_vertices(area, max_area):,.0f} vertices "
            f"on this outline, more than the {MAX_FRONT_VERTICES:,} allowed.",
            f"Use max_area of at least {smallest:.3g} px^2 (or a smaller target_vertices).",
            argument="max_area")
    spacing = 0.85 * edge_length_for_area(max_area)
    # a wiggly outline cannot ask for more boundary samples than the mesh can hold
    perimeter = sum(_contour.polyline_length(L, closed=True) for L in outer + inner)
    spacing = max(spacing, perimeter / MAX_FRONT_VERTICES)
    rings = []
    for L in outer + inner:
        R = resample(L, spacing, closed=True)
        if len(R) < 8:
            R = resample(L, _contour.polyline_length(L, closed=True) / 8.0, closed=True)
        rings.append(R)

    budget = 4 * _front_vertices(area, max_area) + 2 * sum(len(R) for R in rings) + 1000
    V2, F2, Eb = triangulate_loops(rings, max_area, min_angle=min_angle, max_steiner=budget,
                                   return_boundary=True)
    if len(F2) == 0:
        raise ModelingError("The outline could not be triangulated.",
                            "Redraw the shape with a simpler outline.")
    is_b = np.zeros(len(V2), dtype=bool)
    is_b[Eb.ravel()] = True
    clock.done("triangulate")
    if stages is not None:
        stages.update(rings=rings, spacing=spacing, max_area=max_area, V2=V2, F2=F2, Eb=Eb, is_b=is_b)

    V2, F2, is_b = split_chords(V2, F2, is_b)
    D = boundary_distance(V2, V2, Eb)
    D[is_b] = 0.0
    C = R = None
    if inflation == "circular":
        C, R = medial_balls(V2[is_b], rings, cell=spacing / 2.0)
    h = height_field(V2, D, inflation, C, R) * float(thickness)
    front = np.column_stack([V2, np.where(is_b, 0.0, h)])
    clock.done("inflate")

    # the closed model is the front and its mirror image; smoothing with the rim held commutes
    # with the mirror, so the front is smoothed alone (half the work) and then mirrored
    Xf = hc_smooth(front, F2, iterations=smooth_iterations, fixed=is_b) if smooth_iterations else front
    X, G, src = mirror_surface(Xf, F2, is_b)
    fixed = np.zeros(len(X), dtype=bool)
    fixed[:len(V2)][is_b] = True
    clock.done("smooth")
    if stages is not None:
        stages.update(V2s=V2, F2s=F2, is_bs=is_b, D=D, balls=None if C is None else (C, R), h=h,
                      X=mirror_surface(front, F2, is_b)[0], G=G, fixed=fixed, Xs=X)

    frame = frame or Frame.fit(np.vstack(rings))
    Vw = frame.to_world(X)
    if _mirrored_volume(Vw[:len(V2)], F2) < 0:   # the pixel-to-world map may be a reflection
        G = G[:, ::-1].copy()
    P_uv = V2[src]
    lo = np.vstack(rings).min(axis=0)
    hi = np.vstack(rings).max(axis=0)
    if image is not None:
        img = image
        H, W = img.shape[:2]
        if texture_rect is None:
            texture_rect = _texture.texture_rect(img, lo, hi)
        x0, y0, x1, y1 = (int(v) for v in texture_rect)
        x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, W), min(y1, H)
        texture_rect = (x0, y0, x1, y1)
        texture = img[y0:y1, x0:x1]  # crop first: regions of a big drawing copy only their own pixels
        if texture.size == 0:
            raise ModelingError("The drawing's texture area is empty.",
                                "Check that the outline lies inside the image.")
        if texture.shape[2] == 3:
            texture = np.concatenate([texture, np.full(texture.shape[:2] + (1,), 255, np.uint8)], axis=2)
        mask = source = None
        if sides != "drawing":
            mask = kept_pixels(outer, inner, texture_rect, sides, outline_width, texture_mask)
            if not mask.any() and sides == "fill":   # a part thinner than its outline: keep the ink
                mask = kept_pixels(outer, inner, texture_rect, "outline", outline_width, texture_mask)
            source = nearest_inside(mask)
            texture = extend_colours(texture, mask, source)
        if stages is not None:
            stages.update(texture_mask=mask, texture_source=source)
        texture = _cap_texture(texture)
    else:
        texture_rect = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
        texture = np.full((4, 4, 4), 245, dtype=np.uint8)
        texture[..., 3] = 255
    UV = rect_uv(P_uv, texture_rect)
    clock.done("texture")
    meta = {
        "px_per_unit": frame.px_per_unit,
        "origin_px": list(frame.origin_px),
        "texture_rect": [float(v) for v in texture_rect],
        "timings": dict(clock.timings),
        "boundary": np.flatnonzero(fixed).tolist(),
        "options": {"inflation": inflation, "thickness": float(thickness),
                    "max_area": max_area, "smooth_iterations": int(smooth_iterations),
                    "min_angle": float(min_angle), "sides": sides,
                    "outline_width": float(outline_width)},
    }
    return Model(name=name, V=Vw, F=G, UV=UV, texture=texture, meta=meta)


def _split_strokes(strokes):
    """Checked pen outlines (k, 2) and all drawable items (Stroke or (k, 2) arrays)."""
    items = _as_list(strokes, "strokes")
    if len(items) > MAX_STROKES:
        raise OptionError(f"There are {len(items)} strokes, more than the {MAX_STROKES} allowed.",
                          "Draw fewer strokes, or merge them.", argument="strokes")
    pen, all_items = [], []
    for i, s in enumerate(items):
        if isinstance(s, Stroke):
            all_items.append(s)
            if s.tool == "pen":
                pen.append(check_points(s.points, f"stroke {i + 1}"))
        else:
            P = check_points(s, f"stroke {i + 1}")
            all_items.append(P)
            pen.append(P)
    return pen, all_items


@dataclass(frozen=True)
class _Work:
    """Map from drawing pixels into the strokes' own box: ``work = (x - offset) * scale``."""

    offset: tuple
    scale: float

    @classmethod
    def fit(cls, points, margin=_MARGIN, limit=MAX_TEXTURE):
        lo, hi = points.min(axis=0), points.max(axis=0)
        ext = float((hi - lo).max())
        k = min(1.0, (limit - 2 * margin) / max(ext, 1e-9))
        return cls((float(lo[0]) - margin / k, float(lo[1]) - margin / k), k)

    def size(self, points):
        """Canvas (width, height) holding working-box ``points`` and the margin, capped."""
        hi = points.max(axis=0) + _MARGIN
        return int(min(np.ceil(hi[0]) + 1, MAX_TEXTURE)), int(min(np.ceil(hi[1]) + 1, MAX_TEXTURE))

    def points(self, P):
        return (np.asarray(P, dtype=float) - np.asarray(self.offset)) * self.scale

    def item(self, s):
        if isinstance(s, Stroke):
            return dataclasses.replace(s, points=self.points(s.points), width=max(s.width * self.scale, 1.0))
        return self.points(s)

    def unmap_frame(self, meta):
        """Rewrite a model's ``origin_px``/``px_per_unit`` from the working box to drawing pixels."""
        ox, oy = meta["origin_px"]
        meta["origin_px"] = [ox / self.scale + self.offset[0], oy / self.scale + self.offset[1]]
        meta["px_per_unit"] = meta["px_per_unit"] / self.scale
        meta["work_frame"] = {"offset": list(self.offset), "scale": self.scale}


def contour_spacing(pen_strokes, target_vertices: int) -> float:
    """Resampling distance (px) for the contour step: finer for a bigger target.

    About two thirds of the mesh's edge length, estimated from the strokes'
    bounding box; between 0.25 and 2 px.
    """
    pts = [np.asarray(p, dtype=float).reshape(-1, 2) for p in pen_strokes if np.size(p)]
    if not pts:
        return 2.0
    allp = np.vstack(pts)
    fin = allp[np.isfinite(allp).all(axis=1)]
    if not len(fin):
        return 2.0
    ext = fin.max(axis=0) - fin.min(axis=0)
    est = max(float(ext[0] * ext[1]) * 0.6, 1.0)
    return float(np.clip(edge_length_for_area(area_for_target(est, target_vertices // 2)) / 1.5, 0.25, 2.0))


def from_strokes(strokes, *, image=None, canvas_size=None, name="sketch", target_vertices=3000,
                 holes=False, allow_parts=False, close_tolerance=0.5, inflation="circular",
                 thickness=1.0, smooth_iterations=6, min_angle=30.0, sides="fill", progress=None,
                 stages=None):
    """Make a textured 3-D model from sketch strokes (CREATOR's modeling system).

    Parameters
    ----------
    strokes : list
        Each a (k, 2) array of canvas pixels (x right, y down), or a
        :class:`~creator_nb.model.scene.Stroke` (pen strokes make the outline; pen
        strokes and fills make the texture).
    image : (H, W, 3|4) array, optional
        The texture source (converted as in :func:`model_from_loops`); default:
        the strokes rendered on white paper, in their own bounding box (plus a
        margin), scaled down when it is more than :data:`MAX_TEXTURE` px across.
    canvas_size : (width, height), optional
        Size of the drawing surface for rendering. Used when every stroke lies
        on it and it is at most :data:`MAX_TEXTURE` px a side; otherwise the
        strokes' own box is used.
    target_vertices : int
        Approximate vertex count of the model.
    holes : bool
        Closed strokes inside the shape cut holes (beyond CREATOR).
    allow_parts : bool
        Accept strokes that make several separate shapes (one model, several parts).
    close_tolerance : float
        See :func:`creator_nb.algorithms.sketch.contour.union_strokes`.
    inflation, thickness, smooth_iterations, min_angle
        See :func:`model_from_loops`.
    sides : {'fill', 'outline', 'drawing'}
        What the model's sides show, see :func:`model_from_loops`: the nearest
        fill colour (default), the outline's colour as a rim, or the drawing
        with its paper. The outline's width is the widest pen stroke's.
    progress : callable(fraction, step), optional
        Called after each of :data:`STEPS`.
    stages : dict, optional
        Filled with the intermediates: ``pen`` (the pen strokes), ``contour``
        (the :class:`~creator_nb.algorithms.sketch.contour.ContourResult`), ``image``
        (the texture source), ``work_frame`` (None, or the map into the
        strokes' own box the other stages are then in), and those of
        :func:`model_from_loops`.

    Returns
    -------
    Model
        With attributes ``V``, ``F``, ``UV``, ``texture``; ``meta['timings']``
        has the seconds spent in each step and ``meta['warnings']`` what was
        repaired or skipped in the strokes.

    Raises
    ------
    creator_nb.errors.SketchError
        (and subclasses) when the strokes do not describe a shape; the message
        says what is wrong and what to do.
    creator_nb.errors.OptionError
        An option has the wrong type or is outside :data:`LIMITS` (names it).
    creator_nb.errors.ImageError
        ``image`` is not a usable picture.
    """
    target_vertices = check_number(target_vertices, "target_vertices", LIMITS["target_vertices"])
    close_tolerance = check_number(close_tolerance, "close_tolerance", LIMITS["close_tolerance"])
    holes, allow_parts = check_flag(holes, "holes"), check_flag(allow_parts, "allow_parts")
    inflation, thickness, smooth_iterations, min_angle = _check_shape_options(
        inflation, thickness, smooth_iterations, min_angle)
    sides = check_choice(sides, "sides", SIDES)
    if canvas_size is not None:
        try:
            canvas_size = tuple(canvas_size)
        except TypeError:
            canvas_size = (canvas_size,)
        if len(canvas_size) != 2:
            raise OptionError(f"canvas_size must be (width, height), not {canvas_size!r:.40}.",
                              argument="canvas_size")
        canvas_size = tuple(check_number(v, "canvas_size", LIMITS["canvas_size"]) for v in canvas_size)
    if image is not None:
        image = _image_source(image)
    _check_hooks(name, progress, stages)
    clock = _Clock(progress, STEPS)
    pen, items = _split_strokes(strokes)
    work = None
    warnings = []
    if image is None and pen:
        allp = np.vstack(pen)
        fits = canvas_size is not None and (allp >= 0).all() and (allp[:, 0] < canvas_size[0]).all() \
            and (allp[:, 1] < canvas_size[1]).all() and max(canvas_size) <= MAX_TEXTURE
        if not fits:  # render in the strokes' own box, scaled down if it is huge
            work = _Work.fit(allp)
            pen = [work.points(P) for P in pen]
            items = [work.item(s) for s in items]
            canvas_size = work.size(np.vstack(pen))
            if work.scale < 1.0:
                warnings.append(f"the drawing is {float((allp.max(0) - allp.min(0)).max()):.0f} px across; "
                                f"it was scaled by {work.scale:.3g} to fit a {MAX_TEXTURE} px texture")
    spacing = contour_spacing(pen, target_vertices)
    widths = [s.width * (work.scale if work is not None else 1.0) if isinstance(s, Stroke) else PEN_WIDTH
              for s in items if not isinstance(s, Stroke) or s.tool == "pen"]
    outline_width = min(max(widths, default=0.0), LIMITS["outline_width"].hi)
    if _parts.has_parts(items):   # Monster Mash's parts: each inflated on its own, joined in depth order
        if image is None:
            image = render_strokes(_parts.depth_order(items), int(canvas_size[0]), int(canvas_size[1]))
        model, result = _guarded(lambda: _parts.model_from_parts(
            pen, [s for s in items if not isinstance(s, Stroke) or s.tool == "pen"], image,
            inflate=model_from_loops, spacing=spacing, close_tolerance=close_tolerance, holes=holes,
            allow_parts=allow_parts, name=name, target_vertices=target_vertices, inflation=inflation, thickness=thickness,
            smooth_iterations=smooth_iterations, min_angle=min_angle, sides=sides,
            outline_width=outline_width, progress=progress, stages=stages))
        return _with_meta(model, work, warnings + list(result.warnings))
    result = _contour.union_strokes(pen, spacing=spacing, close_tolerance=close_tolerance,
                                    holes=holes, allow_parts=allow_parts)
    clock.done("contour")
    outer, inner = result.outer, result.holes
    if image is None:
        image = render_strokes(items, int(canvas_size[0]), int(canvas_size[1]))
        clock.done("texture", report=False)
    if stages is not None:
        stages.update(pen=pen, contour=result, image=image, work_frame=work)
    model = _guarded(lambda: model_from_loops(
        outer, image, holes=inner, name=name, target_vertices=target_vertices, inflation=inflation,
        thickness=thickness, smooth_iterations=smooth_iterations, min_angle=min_angle, sides=sides,
        outline_width=outline_width, progress=progress, stages=stages, _clock=clock))
    return _with_meta(model, work, warnings + list(result.warnings), timings=dict(clock.timings))


def _guarded(build):
    """``build()``; a failure nobody foresaw becomes a :class:`ModelingError` that keeps the drawing."""
    try:
        return build()
    except CreatorError:
        raise
    except Exception as exc:  # a bug or an unforeseen degenerate case: say so plainly
        raise ModelingError(f"Building the model failed ({type(exc).__name__}: {exc}).",
                            "Try redrawing the outline more simply; your drawing is kept.") from exc


def _with_meta(model, work, warnings, timings=None):
    """Put the drawing's frame (undoing the working box), the warnings and the timings into ``model.meta``."""
    meta = dict(model.meta)
    if work is not None:
        work.unmap_frame(meta)
    meta["warnings"] = warnings
    if timings is not None:
        meta["timings"] = timings
    model.meta = meta
    return model
