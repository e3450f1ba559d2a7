"""A drawing in parts to one model: each part inflated on its own, placed in depth, joined.

Dvorožňák et al., "Monster Mash: a single-view approach to casual 3D modeling
and animation": strokes carry a part number (:attr:`creator_nb.model.scene.Stroke.part`,
0 the body) and a side (in front of the body or behind it). The body's strokes
make one outline as in CREATOR; every other part's strokes make their own, and
the part is inflated from it (:func:`creator_nb.pipelines.sketch.modeling.model_from_loops`
with the body's pixel frame and texture rectangle, so all parts share one
texture) and moved in depth onto the body's front or back surface
(:func:`creator_nb.algorithms.sketch.parts.join_parts`). The model records the
part of every vertex in :attr:`~creator_nb.model.scene.Model.parts` and each
part's side in ``part_sides``; rigging keeps each bone's weight on the parts
its chain belongs to.
"""
from __future__ import annotations

import numpy as np

from creator_nb.algorithms.sketch import contour as _contour
from creator_nb.algorithms.sketch.parts import join_parts
from creator_nb.algorithms.sketch.triangulate import area_for_target
from creator_nb.errors import SketchError
from creator_nb.model.frame import Frame
from creator_nb.model.scene import BODY_PART, Model, Stroke

__all__ = ["has_parts", "part_groups", "depth_order", "model_from_parts"]


def has_parts(strokes) -> bool:
    """True when some pen stroke belongs to a part other than the body."""
    return any(isinstance(s, Stroke) and s.tool == "pen" and s.part != BODY_PART for s in strokes)


def part_groups(strokes):
    """``{part: (side, [indices of its pen strokes])}``, parts in increasing order."""
    groups = {}
    for i, s in enumerate(strokes):
        if isinstance(s, Stroke):
            if s.tool != "pen":
                continue
            part, side = s.part, s.side
        else:
            part, side = BODY_PART, "front"
        groups.setdefault(part, (side, []))[1].append(i)
    return dict(sorted(groups.items()))


def depth_order(strokes):
    """The strokes in drawing order by depth: back parts, then the body, then front parts.

    What the drawing looks like seen from the front (and what the texture is
    made from): a part drawn behind the body is hidden by it even when it was
    drawn after it. Within a layer the drawing order is kept.
    """
    def layer(s):
        if not isinstance(s, Stroke) or s.part == BODY_PART:
            return 1
        return 0 if s.side == "back" else 2

    return [s for _, s in sorted(enumerate(strokes), key=lambda t: (layer(t[1]), t[0]))]


def model_from_parts(pen, strokes, image, *, inflate, spacing, close_tolerance, holes, allow_parts, name,
                     target_vertices, progress=None, stages=None, **shape):
    """Inflate each part's strokes on its own and join them (called by ``from_strokes``).

    Parameters
    ----------
    pen : list of (k, 2) float arrays
        The pen strokes' points (already in the working box), in order.
    strokes : list
        The pen strokes themselves (:class:`Stroke` or arrays), aligned with
        ``pen``; their ``part`` and ``side`` group them.
    image : (H, W, 4) uint8
        The texture source.
    inflate : callable
        :func:`creator_nb.pipelines.sketch.modeling.model_from_loops` (passed in,
        so this module does not import the one that calls it).
    spacing, close_tolerance, holes, allow_parts
        As for :func:`creator_nb.algorithms.sketch.contour.union_strokes`.
    name, target_vertices, progress, stages, **shape
        As for :func:`creator_nb.pipelines.sketch.modeling.model_from_loops`.

    Returns
    -------
    model : Model
        ``parts`` (n,) holds each vertex's part number, ``part_sides`` each
        part's side; ``meta['parts']`` the vertex ranges and depth offsets.
    result : ContourResult
        The body's outline (its warnings those of every part).
    """
    groups = part_groups(strokes)
    numbers = list(groups)
    results = {}
    warnings = []
    for part in numbers:
        side, idx = groups[part]
        try:
            results[part] = _contour.union_strokes([pen[i] for i in idx], spacing=spacing,
                                                   close_tolerance=close_tolerance, holes=holes,
                                                   allow_parts=allow_parts)
        except SketchError as exc:      # say which part (the error keeps its kind, hint and place)
            exc.message = f"In {'the body' if part == BODY_PART else f'part {part}'}: {exc.message}"
            exc.args = (exc.message if not exc.hint else f"{exc.message} {exc.hint}",)
            raise
        warnings += [(f"part {part}: " if part != BODY_PART else "") + w for w in results[part].warnings]
    rings = np.vstack([L for r in results.values() for L in r.outer])
    frame = Frame.fit(rings)
    lo, hi = rings.min(axis=0), rings.max(axis=0)
    rect = _texture_rect(image, lo, hi)
    total = sum(float(abs(_area(L))) for r in results.values() for L in r.outer) or 1.0
    max_area = area_for_target(total, target_vertices // 2)   # one triangle size for every part
    meshes, models = [], []
    for k, part in enumerate(numbers):
        r = results[part]
        sub = {} if stages is not None else None
        m = inflate(r.outer, image, holes=r.holes, name=name, frame=frame, texture_rect=rect,
                    max_area=max_area, stages=sub,
                    progress=None if progress is None else
                    (lambda f, step, k=k: progress((k + f) / len(numbers), step)), **shape)
        if stages is not None:
            stages.setdefault("parts", {})[part] = sub
        meshes.append((m.V, m.F))
        models.append(m)
    sides = [groups[p][0] for p in numbers]
    V, F, labels, offsets = join_parts(meshes, sides)
    part_of = np.asarray(numbers, dtype=np.int64)[labels]
    UV = np.vstack([m.UV for m in models])
    n = np.cumsum([0] + [len(m.V) for m in models])
    meta = dict(models[0].meta)
    meta["boundary"] = [int(b) + int(n[k]) for k, m in enumerate(models) for b in m.meta["boundary"]]
    timings = {}
    for m in models:
        for step, t in m.meta.get("timings", {}).items():
            timings[step] = timings.get(step, 0.0) + t
    meta["timings"] = timings
    meta["parts"] = [{"part": int(p), "side": s, "start": int(n[k]), "stop": int(n[k + 1]),
                      "depth_offset": float(offsets[k])} for k, (p, s) in enumerate(zip(numbers, sides))]
    model = Model(name=name, V=V, F=F, UV=UV, texture=models[0].texture, meta=meta, parts=part_of,
                  part_sides={str(p): s for p, s in zip(numbers, sides) if p != BODY_PART})
    body = results[numbers[0]]
    body.warnings[:] = warnings
    return model, body


def _area(L):
    x, y = L[:, 0], L[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _texture_rect(image, lo, hi):
    """The texture rectangle every part shares: the drawing's content and all outlines."""
    from creator_nb.algorithms.sketch.texture import texture_rect

    return texture_rect(image, lo, hi)
