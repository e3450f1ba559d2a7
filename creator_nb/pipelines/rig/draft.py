"""The Rig step's draft at work: placed joints given a depth, checked against the surface, and
carried to a model made again (:class:`creator_nb.model.rig_draft.RigDraft` is the data).
"""
from __future__ import annotations

import numpy as np

from creator_nb.model.rig_draft import RigDraft
from creator_nb.pipelines.sketch.modeling import Frame

__all__ = ["mid_depth", "over_surface", "carry_placed", "DEPTH_RADII"]


#: Radii (fractions of the model's size) of the vertex neighbourhood whose depth a placed joint takes.
DEPTH_RADII = (0.02, 0.05, 0.1)


def mid_depth(V, xy, parts=None):
    """The depth half-way through the model at ``xy``: the Rig step puts a joint clicked on the
    surface there (the middle of the nearest vertices' depths, searched within growing radii).

    Parameters
    ----------
    V : (n, 3) float64
        The model's vertices (the drawing plane is x, y; depth z).
    xy : (2,) float
    parts : (n,) int64, optional
        Each vertex's drawn part (``Model.parts``): where a part lies over the
        body, the joint goes half-way through the front-most part there (the
        one clicked), not through the body and the part together.

    Returns
    -------
    float or None
        None when no vertex is within the largest radius.
    """
    V = np.asarray(V, float)
    size = float(np.ptp(V, axis=0).max()) or 1.0
    d = np.linalg.norm(V[:, :2] - np.asarray(xy, float)[:2], axis=1)
    for r in DEPTH_RADII:
        near = d < r * size
        if near.any():
            if parts is not None and len(parts) == len(V):
                labels = np.asarray(parts)
                front = labels[np.flatnonzero(near)[np.argmax(V[near, 2])]]
                near &= labels == front
            return float(0.5 * (V[near, 2].min() + V[near, 2].max()))
    return None


def over_surface(V, F, xy) -> np.ndarray:
    """Which points of the drawing plane the model covers (seen along the depth axis).

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    xy : (k, 2) float

    Returns
    -------
    (k,) bool
        True where the point lies in some triangle's projection onto the plane (edges included).
    """
    V = np.asarray(V, float)[:, :2]
    F = np.asarray(F, np.int64)
    P = np.asarray(xy, float).reshape(-1, 2)
    out = np.zeros(len(P), bool)
    if not len(F):
        return out
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    e1, e2 = b - a, c - a
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    ok = np.abs(det) > 1e-14
    a, e1, e2, det = a[ok], e1[ok], e2[ok], det[ok]
    eps = 1e-9
    for i, q in enumerate(P):
        d = q - a
        u = (d[:, 0] * e2[:, 1] - d[:, 1] * e2[:, 0]) / det
        v = (e1[:, 0] * d[:, 1] - e1[:, 1] * d[:, 0]) / det
        out[i] = bool(np.any((u >= -eps) & (v >= -eps) & (u + v <= 1 + eps)))
    return out


def _frame(model):
    meta = getattr(model, "meta", None) or {}
    if "origin_px" not in meta or "px_per_unit" not in meta:
        return None
    return Frame(tuple(float(v) for v in meta["origin_px"]), float(meta["px_per_unit"]))


def carry_placed(draft, old, new, same_drawing=True):
    """The template joints placed on ``old`` (not rigged yet), moved onto ``new`` where they still fall on it.

    Parameters
    ----------
    draft : RigDraft
        ``old``'s draft (left as it is).
    old, new : Model
    same_drawing : bool
        ``new`` was made from the drawing ``old`` was made from (Make 3D again, regions of one
        photo merged): a joint keeps its place in the drawing (its pixel, through each model's
        ``meta`` frame), so redrawing one part leaves the joints elsewhere where they were.
        Otherwise the joint keeps its place in the world frame (both are centred on their outline).

    Returns
    -------
    carried : RigDraft or None
        The joints that fall on ``new`` (a joint on the model gets ``new``'s depth half-way through
        it there); None when none does. Joints placed on a photo stay on it for a model of the same
        photo.
    dropped : list of str
        Names of the joints that do not fall on ``new`` (placed in the Rig step again).
    """
    placed = dict(draft.placed) if draft is not None else {}
    if not placed or new.V is None or new.F is None or not len(new.F):
        return None, list(placed)
    if draft.placed_on == "photo" and same_drawing:
        carried = RigDraft()
        carried.set_placed(placed, "photo")
        return carried, []
    fo, fn = _frame(old), _frame(new)
    names = list(placed)
    P = np.array([placed[n] for n in names], float)
    if draft.placed_on == "photo":        # photo pixels to the old model's world (a sketch model next)
        if fo is None:
            return None, names
        P = fo.to_world(np.column_stack([P[:, :2], np.zeros(len(P))]))
    if same_drawing and fo is not None and fn is not None:
        px = fo.to_pixels(P)
        xy = fn.to_world(np.column_stack([px, np.zeros(len(px))]))[:, :2]
    else:
        xy = P[:, :2]
    on = over_surface(new.V, new.F, xy)
    out, dropped = {}, []
    for name, q, ok in zip(names, xy, on):
        z = mid_depth(new.V, q, getattr(new, "parts", None)) if ok else None
        if z is None:
            dropped.append(name)
        else:
            out[name] = (float(q[0]), float(q[1]), z)
    if not out:
        return None, dropped
    carried = RigDraft()
    carried.set_placed(out, "model")
    return carried, dropped
