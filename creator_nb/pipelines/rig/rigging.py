"""Rigging pipelines: skeletons from spheres, from MagicToon's template, and weights on a model.

* :func:`chains_to_skeleton` turns chains of sphere-mesh spheres the user
  linked (CREATOR's auto-rig) into a :class:`~creator_nb.model.skeleton.Skeleton`.
* :func:`human_skeleton` makes MagicToon's 18-joint human skeleton from the
  nine joints a person places, optionally snapping elbows, knees and hips onto
  the limbs' medial axis in the drawing's mask or the model's silhouette.
* :func:`rig_model` computes bone-heat weights and attaches skeleton, weights
  and the rest pose to a model.
"""
from __future__ import annotations

import warnings

import numpy as np

from creator_nb.algorithms.rig import human_template as _ht
from creator_nb.algorithms.rig.bone_heat import bone_heat
from creator_nb.errors import RigError, RigWarning
from creator_nb.model.skeleton import Pose, Skeleton, check_rig

__all__ = ["chains_to_skeleton", "human_skeleton", "rig_model", "auto_spheres", "skeleton_to_world",
           "joints_outside", "drawing_depth_axis", "vertex_parts", "silhouette_mask", "HUMAN_JOINTS",
           "PLACED_JOINTS", "DRAWING_DEPTH_AXIS", "RIG_STAGES"]

HUMAN_JOINTS = _ht.JOINTS
PLACED_JOINTS = _ht.PLACED


# ------------------------------------------------------------------ CREATOR


def auto_spheres(model, n_spheres=12, progress=None):
    """The sphere mesh CREATOR proposes bones from (Thiery et al. 2013) for a model.

    Spheres whose centres coincide are merged, and every sphere is moved
    inside the model (:func:`creator_nb.algorithms.rig.sqem.inside_spheres`): a
    sphere becomes a joint, and a joint off the model puts a bone outside it.
    A model in parts (or islands) gets links between the spheres of parts that
    overlap (:func:`~creator_nb.algorithms.rig.sqem.sphere_links`), so chains
    can be dragged from the body into an arm drawn over it.
    """
    import dataclasses

    from creator_nb.algorithms.rig.sqem import inside_spheres, merge_coincident, sphere_links, sphere_mesh

    V, F = _mesh_of(model)
    sm = inside_spheres(V, F, merge_coincident(sphere_mesh(V, F, n_spheres, progress=progress)))
    return dataclasses.replace(sm, edges=sphere_links(sm))


def chains_to_skeleton(sphere_mesh, chains, root=None, names=None, hang=True):
    """A skeleton from chains of sphere indices the user linked.

    Sphere centres become joints. Within a chain each sphere is the child of
    the one before it. Every chain after the first must share a sphere with
    the chains before it: it branches there, outwards in both directions, and
    may retrace bones that already exist (dragging again from the root along
    an arm and on into a hand is fine); linking two joined spheres another way
    would make a loop and is refused.

    A pose turns a joint's whole subtree, so a sphere where chains branch (a
    chest with a head and two arms) would carry every branch in one frame:
    turning it to bend one arm swings the other arm and the head too. With
    ``hang`` (the default) every branch hangs from a joint of its own: each
    child ``c`` of a branching sphere ``b`` gets a joint on the bone ``b -> c``
    where the limb leaves ``b``'s sphere (at ``min(radius of b, |c - b| / 2)``
    from ``b``), named ``"<b's name>><c's name>"``, of kind ``"root"`` (fixed:
    it is part of the body at ``b``; it turns, when a drag of its limb asks,
    about its own place, so the limb moves and nothing else does). These
    joints come after the spheres' joints, which keep their order.

    Parameters
    ----------
    sphere_mesh : SphereMesh or (s, 3) array of centres
    chains : list of list of int
        Sphere indices, e.g. ``[[0, 1, 2], [1, 5, 6]]``.
    root : int, optional
        The sphere that becomes the root (default: the first chain's first).
    names : list of str, optional
        One name per joint in the returned order (default ``sphere<i>``, and
        ``sphere<b>>sphere<c>`` for a branch's own joint).
    hang : bool
        Give every branch of a branching sphere its own first joint (above).

    Returns
    -------
    Skeleton
        The spheres' joints in order of first appearance in the chains, then
        (``hang``) the branches' own joints.
    """
    centers = np.asarray(getattr(sphere_mesh, "centers", sphere_mesh), dtype=float)
    s = len(centers)
    chains = [list(map(int, c)) for c in chains]
    if not chains or all(len(c) < 2 for c in chains):
        raise RigError("No bones: link at least two spheres into a chain.",
                       "Click or drag across two or more spheres.")
    for ci, c in enumerate(chains):
        bad = [x for x in c if not 0 <= x < s]
        if bad:
            raise RigError(f"Chain {ci + 1} names sphere {bad[0]}, but there are only {s} spheres.")
        if len(set(c)) != len(c):
            raise RigError(f"Chain {ci + 1} passes through a sphere twice.",
                           "Drag across each sphere once; start a new chain to branch.")
    joint_of = {}
    order, parent = [], []

    def add(x, p):
        joint_of[x] = len(order)
        order.append(x)
        parent.append(p)

    def linked(a, b):
        return parent[joint_of[b]] == joint_of[a] or parent[joint_of[a]] == joint_of[b]

    for ci, c in enumerate(chains):
        if len(c) < 2:
            continue
        if not order:
            add(c[0], -1)
        touching = [i for i, x in enumerate(c) if x in joint_of]
        if not touching:
            raise RigError(f"Chain {ci + 1} does not touch the skeleton made so far.",
                           "Start it on a sphere that is already in an earlier chain.")
        i0 = touching[0]
        # walk outwards from where the chain meets the skeleton, both ways
        for walk in (c[i0:], c[i0::-1]):
            for a, b in zip(walk[:-1], walk[1:]):
                if b in joint_of:
                    if not linked(a, b):
                        raise RigError(f"Chain {ci + 1} links spheres {a} and {b}, which are already joined "
                                       "another way: that would make a loop.",
                                       "Stop the chain before it reaches a sphere already in the skeleton.")
                else:
                    add(b, joint_of[a])
    P = np.asarray(parent, dtype=np.int64)
    if root is not None and int(root) != order[0]:
        if int(root) not in joint_of:
            raise RigError(f"Sphere {root} is not in any chain, so it cannot be the root.")
        P = _reroot(P, joint_of[int(root)])
    J = centers[order]
    auto = [f"sphere{x}" for x in order]
    kinds = None
    if hang:
        radii = getattr(sphere_mesh, "radii", None)
        radii = None if radii is None else np.asarray(radii, dtype=float)[order]
        J, P, auto, kinds = _hang_branches(J, P, auto, radii)
    names = auto if names is None else list(names)
    if len(names) != len(J):
        raise RigError(f"{len(names)} names for {len(J)} joints.",
                       "Give one name per joint, in the skeleton's order.")
    return Skeleton(J, P, names=names, kinds=kinds)


def _hang_branches(J, P, names, radii=None):
    """Give each child of a branching joint a joint of its own on the bone to it.

    Parameters
    ----------
    J : (k, 3) float64
    P : (k,) int64
    names : list of k str
    radii : (k,) float64, optional
        The spheres' radii: a branch's joint sits where its bone leaves the
        branching sphere (at most half way along the bone).

    Returns
    -------
    J : (k + a, 3) float64
    P : (k + a,) int64
    names : list of k + a str
    kinds : list of k + a str
        CREATOR kinds; the ``a`` new joints are ``"root"`` (fixed).
    """
    from creator_nb.model.skeleton import default_kinds

    J, P, names = np.array(J, float), np.array(P, np.int64), list(names)
    k = len(J)
    n_children = np.bincount(P[P >= 0], minlength=k)
    newJ, newP, newN = [], [], []
    for c in range(k):
        b = int(P[c])
        if b < 0 or n_children[b] < 2:
            continue
        bone = J[c] - J[b]
        length = float(np.linalg.norm(bone))
        at = 0.5 * length if radii is None else min(float(radii[b]), 0.5 * length)
        at = max(at, 0.25 * length)     # a branch's joint never sits on the branching joint
        newJ.append(J[b] + bone * (at / length))
        newP.append(b)
        newN.append(f"{names[b]}>{names[c]}")
        P[c] = k + len(newP) - 1
    if newJ:
        J = np.vstack([J, newJ])
        P = np.concatenate([P, np.asarray(newP, np.int64)])
        names = names + newN
    kinds = default_kinds(P)
    kinds[k:] = ["root"] * len(newJ)
    return J, P, names, kinds


def _reroot(P, r):
    """Parents of the same tree hanging from joint ``r``."""
    P = P.copy()
    prev, cur = -1, r
    while cur != -1:
        nxt = P[cur]
        P[cur] = prev
        prev, cur = cur, nxt
    return P


# ------------------------------------------------------------------ MagicToon


def _placed_array(placed):
    if not hasattr(placed, "keys"):
        raise RigError("The placed joints must map joint names to points.",
                       f"Give a dict with {', '.join(PLACED_JOINTS)}.")
    unknown = sorted(set(placed) - set(PLACED_JOINTS))
    if unknown:
        raise RigError(f"Unknown template joint {unknown[0]!r}.",
                       f"Place exactly these nine: {', '.join(PLACED_JOINTS)}.")
    missing = [n for n in PLACED_JOINTS if n not in placed]
    if missing:
        raise RigError(f"The joint{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                       f"{'are' if len(missing) > 1 else 'is'} not placed yet ({9 - len(missing)} of 9 placed).",
                       f"Click the model where the {missing[0].replace('_', ' ')} is"
                       + (", then the others in turn." if len(missing) > 1 else "."))
    pts = {}
    dim = None
    for n in PLACED_JOINTS:
        try:
            p = np.asarray(placed[n], dtype=float).ravel()
        except (TypeError, ValueError):
            raise RigError(f"Joint {n!r} must be an (x, y) or (x, y, z) point, got {placed[n]!r}.") from None
        if p.size not in (2, 3) or not np.isfinite(p).all():
            raise RigError(f"Joint {n!r} must be an (x, y) or (x, y, z) point of finite numbers.")
        if dim is None:
            dim = p.size
        elif p.size != dim:
            raise RigError(f"Joint {n!r} has {p.size} coordinates but the others have {dim}.",
                           "Place every joint in the same frame: all pixels or all model points.")
        pts[n] = np.concatenate([p, [0.0]]) if p.size == 2 else p
    return pts, dim


def human_skeleton(placed, mask=None, model=None):
    """MagicToon's 18-joint human skeleton from the nine joints a person places.

    Parameters
    ----------
    placed : dict of str -> point
        ``head, neck, pelvis, left_shoulder, right_shoulder, left_hand,
        right_hand, left_foot, right_foot`` as ``(x, y)`` image pixels or
        ``(x, y, z)`` model points. "left" is the character's own left.
    mask : (h, w) bool, optional
        The drawing's silhouette in the same pixels: inferred elbows, knees
        and hips then go onto the limbs' medial axis (a bent arm's elbow on
        the bend). Only with pixel joints.
    model : Model or (V, F), optional
        With model points: the same snapping on the model's front silhouette,
        the snapped joints then placed half-way through the model's depth.

    Returns
    -------
    Skeleton
        In the frame of ``placed`` (z = 0 for pixels); ``names`` are
        :data:`HUMAN_JOINTS` and ``J`` rows follow them. Joints may lie
        outside the model (MagicToon Fig. 7).

    Warns
    -----
    RigWarning
        With a mask or model: naming each placed joint outside it, and each
        inferred joint left outside (because a placed joint it follows is, or
        there is no room inside). Inferred joints the rules put outside
        otherwise (a head's top above a round head) are moved just inside
        (:func:`creator_nb.algorithms.rig.human_template.pull_inside`).
    """
    pts, dim = _placed_array(placed)
    if dim == 2 and abs(pts["left_shoulder"][0] - pts["right_shoulder"][0]) > 0 \
            and pts["left_shoulder"][0] < pts["right_shoulder"][0] \
            and pts["left_hand"][0] < pts["right_hand"][0]:
        warnings.warn("left_shoulder and left_hand are on the picture's left: for a character facing you, "
                      "its own left is on your right. Swap left and right unless it faces away.",
                      RigWarning, stacklevel=2)
    J = _ht.template_joints(pts)
    report = None
    if mask is not None:
        if dim != 2:
            raise RigError("A mask works with (x, y) pixel joints only.",
                           "Pass the model instead (model=...) for (x, y, z) joints.")
        J, _ = _ht.refine_on_mask(J, mask)
        J, report = _ht.pull_inside(J, mask)
    elif model is not None:
        J, report = _refine_on_model(J, model)
    if report is not None:
        for text in _outside_messages(report, "drawing" if mask is not None else "model"):
            warnings.warn(text, RigWarning, stacklevel=2)
    try:
        return Skeleton(J, _ht.PARENTS.copy(), names=list(HUMAN_JOINTS))
    except RigError as exc:
        raise RigError(f"The placed joints do not make a skeleton: {exc.message}",
                       "Place the joints apart from each other.") from None


def silhouette_mask(P, F, shape):
    """Pixels whose centres lie in (or on the edge of) a projected triangle, all triangles at once.

    The same pixels as ``skimage.draw.polygon`` filled triangle by triangle (a pixel
    on a shared edge or on the outline counts), without a Python call per triangle.

    Parameters
    ----------
    P : (n, 2) float64
        Projected vertices in pixels, ``(column, row)``.
    F : (m, 3) int64
    shape : (h, w)

    Returns
    -------
    mask : (h, w) bool
    """
    h, w = shape
    T = np.asarray(P, float)[np.asarray(F, np.int64)]                   # (m, 3, 2)
    a, b, c = T[:, 0], T[:, 1], T[:, 2]
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    T = T[np.abs(area) > 1e-12]
    span = np.zeros((h, w + 1), np.int32)       # +1 at a run's first pixel, -1 after its last
    if len(T):
        y0 = np.maximum(np.ceil(T[:, :, 1].min(axis=1) - 1e-9), 0).astype(np.int64)
        y1 = np.minimum(np.floor(T[:, :, 1].max(axis=1) + 1e-9), h - 1).astype(np.int64)
        rows = np.maximum(y1 - y0 + 1, 0)
        tri = np.repeat(np.arange(len(T)), rows)                       # one (triangle, pixel row) pair each
        y = (y0[tri] + np.arange(int(rows.sum())) - np.repeat(np.cumsum(rows) - rows, rows)).astype(float)
        lo = np.full(len(tri), np.inf)
        hi = np.full(len(tri), -np.inf)
        for i, j in ((0, 1), (1, 2), (2, 0)):   # where the row crosses each edge
            p, q = T[tri, i], T[tri, j]
            dy = q[:, 1] - p[:, 1]
            flat = dy == 0
            on = np.minimum(p[:, 1], q[:, 1]) - 1e-9 <= y
            on &= y <= np.maximum(p[:, 1], q[:, 1]) + 1e-9
            t = np.clip((y - p[:, 1]) / np.where(flat, 1.0, dy), 0.0, 1.0)
            x = p[:, 0] + t * (q[:, 0] - p[:, 0])
            lo = np.where(on, np.minimum(lo, np.where(flat, np.minimum(p[:, 0], q[:, 0]), x)), lo)
            hi = np.where(on, np.maximum(hi, np.where(flat, np.maximum(p[:, 0], q[:, 0]), x)), hi)
        x0 = np.maximum(np.ceil(lo - 1e-9), 0)
        x1 = np.minimum(np.floor(hi + 1e-9), w - 1)
        keep = np.isfinite(lo) & (x0 <= x1)
        yi, x0, x1 = y[keep].astype(np.int64), x0[keep].astype(np.int64), x1[keep].astype(np.int64)
        np.add.at(span, (yi, x0), 1)
        np.add.at(span, (yi, x1 + 1), -1)
    return np.cumsum(span, axis=1)[:, :w] > 0


#: The joints a limb's medial path runs between, by the joint placed on it.
_LIMB_ENDS = {"elbow": ("shoulder", "hand"), "knee": ("foot", "hip")}


def _refine_on_model(J, model, resolution=400):
    V, F = _mesh_of(model)
    lo, hi = V[:, :2].min(axis=0), V[:, :2].max(axis=0)
    lo = np.minimum(lo, J[:, :2].min(axis=0))
    hi = np.maximum(hi, J[:, :2].max(axis=0))
    s = resolution / max(float((hi - lo).max()), 1e-12)
    pad = 4

    def to_px(X):  # image x right, y down
        return np.column_stack([(X[:, 0] - lo[0]) * s + pad, (hi[1] - X[:, 1]) * s + pad])

    h = int(np.ceil((hi[1] - lo[1]) * s)) + 2 * pad + 1
    w = int(np.ceil((hi[0] - lo[0]) * s)) + 2 * pad + 1
    Vp = to_px(V)
    mask = silhouette_mask(Vp, F, (h, w))
    Jp = np.column_stack([to_px(J), np.zeros(len(J))])
    Jr = Jp.copy()
    on_body = list(_ht.LIMB_JOINTS)          # the elbows and knees the whole silhouette places
    labels = getattr(model, "parts", None)
    if labels is not None and len(labels) == len(V) and len(np.unique(labels)) > 1:
        # a limb drawn as a part of its own (Monster Mash): its elbow or knee goes onto that part's
        # medial axis, not onto the body's it is drawn over
        from creator_nb.algorithms.sketch.parts import footprint_contains
        ix = {n: i for i, n in enumerate(HUMAN_JOINTS)}
        face_part = np.asarray(labels)[F[:, 0]]
        for end, mid in (("hand", "elbow"), ("foot", "knee")):
            for side in ("left", "right"):
                e = J[ix[f"{side}_{end}"]]
                holding = [p for p in np.unique(face_part) if p != 0
                           and footprint_contains(V, F[face_part == p], e[None])[0]]
                if holding:
                    # the part's own silhouette, cropped to it and the limb's ends (with a margin
                    # of background: the medial axis and the cheapest path are the same there)
                    Fh = F[np.isin(face_part, holding)]
                    ends = Jp[[ix[f"{side}_{a}"] for a in _LIMB_ENDS[mid]], :2]
                    pts = np.vstack([Vp[np.unique(Fh)], ends])
                    o = np.maximum(np.floor(pts.min(axis=0)) - pad, 0)
                    e = np.minimum(np.ceil(pts.max(axis=0)) + pad + 1, [w, h])
                    sub = silhouette_mask(Vp - o, Fh, (int(e[1] - o[1]), int(e[0] - o[0])))
                    shift = np.r_[o, 0.0]
                    Jl, _ = _ht.refine_on_mask(Jp - shift, sub, joints=[f"{side}_{mid}"])   # the one joint used
                    Jr[ix[f"{side}_{mid}"]] = Jl[ix[f"{side}_{mid}"]] + shift
                    on_body.remove(f"{side}_{mid}")
    if on_body:   # each limb's joint depends on its own path only: the parts' ones are not made again
        Jb, _ = _ht.refine_on_mask(Jp, mask, joints=on_body)
        ib = [HUMAN_JOINTS.index(n) for n in on_body]
        Jr[ib] = Jb[ib]
    Jr, report = _ht.pull_inside(Jr, mask)
    out = J.copy()
    moved = np.flatnonzero(np.any(Jr[:, :2] != Jp[:, :2], axis=1))
    for j in moved:
        x = Jr[j, 0] - pad
        y = Jr[j, 1] - pad
        out[j, 0] = x / s + lo[0]
        out[j, 1] = hi[1] - y / s
        near = np.linalg.norm(V[:, :2] - out[j, :2], axis=1) < 3.0 / s
        if near.any():  # half-way through the model's depth
            out[j, 2] = 0.5 * (V[near, 2].min() + V[near, 2].max())
    return out, report


def _outside_messages(report, what):
    """RigWarning texts for the joints :func:`human_template.pull_inside` found outside the figure."""
    out = []
    placed_out = [n for n in PLACED_JOINTS if report.get(n, ("",))[0] == "placed"]
    for name, (kind, why) in report.items():
        if kind != "outside":
            continue
        if why:
            out.append(f"The inferred joint {name!r} lies outside the {what} because "
                       + " and ".join(repr(n) for n in why) + f" {'is' if len(why) == 1 else 'are'} placed outside it; "
                       "its bone still moves the nearest part (as for a tree's roots). Place "
                       + " and ".join(repr(n) for n in why) + f" on the {what} if the limb should bend inside it.")
        else:
            out.append(f"The inferred joint {name!r} lies outside the {what} and there is no room inside "
                       f"to move it to. Place {', '.join(repr(n) for n in _ht.rule_sources(name))} "
                       f"further inside the {what}.")
    if placed_out:
        out.insert(0, f"{', '.join(repr(n) for n in placed_out)} {'is' if len(placed_out) == 1 else 'are'} "
                      f"placed outside the {what}: {'its bone moves' if len(placed_out) == 1 else 'their bones move'} "
                      "the nearest part. Fine for limbs drawn as a trunk (a tree's roots); "
                      f"otherwise place {'it' if len(placed_out) == 1 else 'them'} on the {what}.")
    return out


def skeleton_to_world(skeleton, frame):
    """A pixel-frame skeleton (x right, y down) in world units.

    Parameters
    ----------
    skeleton : Skeleton
    frame : creator_nb.pipelines.sketch.modeling.Frame, or a Model whose ``meta`` holds
        ``origin_px`` and ``px_per_unit`` (models made from strokes or drawings).
    """
    from creator_nb.pipelines.sketch.modeling import Frame

    if not isinstance(frame, Frame):
        meta = getattr(frame, "meta", None) or {}
        if "origin_px" not in meta or "px_per_unit" not in meta:
            raise RigError("This model does not record the drawing's pixel frame.",
                           "Place the joints on the model (3-D points) instead of on the picture.")
        frame = Frame(tuple(meta["origin_px"]), float(meta["px_per_unit"]))
    Jw = frame.to_world(np.asarray(skeleton.J, dtype=float))
    return Skeleton(Jw, skeleton.P.copy(), names=list(skeleton.names), kinds=list(skeleton.kinds))


# ------------------------------------------------------------------ weights


def _mesh_of(model):
    if isinstance(model, (tuple, list)):
        V, F = model
    else:
        V, F = getattr(model, "V", None), getattr(model, "F", None)
    if V is None or F is None or len(V) == 0 or len(F) == 0:
        raise RigError("The model has no mesh to rig.", "Make a 3-D model first.")
    return np.asarray(V, dtype=float), np.asarray(F, dtype=np.int64)


def joints_outside(V, F, J):
    """Which joints lie outside a (closed) mesh, by generalised winding number."""
    import igl

    return np.abs(igl.fast_winding_number(np.asarray(V, float), np.asarray(F, np.int64),
                                          np.asarray(J, float))) < 0.5


#: The depth axis of models inflated from a drawing (the drawing lies in the world x-y plane).
DRAWING_DEPTH_AXIS = (0.0, 0.0, 1.0)


def drawing_depth_axis(model):
    """The made-up depth axis of a model inflated from a drawing (None for other meshes).

    Models made from strokes or a photographed drawing record the drawing's
    pixel frame (``meta['px_per_unit']``); their depth is the inflation's.
    """
    meta = getattr(model, "meta", None) or {}
    return DRAWING_DEPTH_AXIS if "px_per_unit" in meta and "origin_px" in meta else None


def vertex_parts(model):
    """Each vertex's part: the drawn parts (``model.parts``), else the mesh's separate islands.

    Returns
    -------
    (n,) int64 or None
        None when the model is one surface (a bone may then weight any of it).
    """
    from creator_nb.algorithms.rig.bone_heat import mesh_islands
    from creator_nb.model.scene import MAX_PARTS

    labels = getattr(model, "parts", None)
    V, F = _mesh_of(model)
    if labels is None or len(labels) != len(V):
        count, labels = mesh_islands(len(V), F)
        if count < 2 or count > MAX_PARTS:
            return None
    labels = np.asarray(labels, dtype=np.int64)
    return labels if len(np.unique(labels)) > 1 else None


#: The named stages of :func:`rig_model` and where the progress bar stands at each.
RIG_STAGES = {"weights": 0.3, "drawing the rig": 0.8}


def rig_model(model, skeleton, *, top_k=4, visibility=True, allow_outside=None, laplacian="cotan",
              in_plane=None, by_part=True, progress=None):
    """Rig a model: bone-heat weights for ``skeleton``, attached with the rest pose.

    Parameters
    ----------
    model : Model
        Gets ``skeleton``, ``W`` (n, k) and ``pose`` (identity), all at once;
        on error the model is left as it was.
    skeleton : Skeleton or (J, P)
        In the model's world frame.
    top_k : int or None
        Influences kept per vertex (4, as GPU skinning uses); None keeps all.
    visibility : bool
        Baran and Popovic's visibility test (on; bones outside the model are
        then weighted by distance, see :func:`creator_nb.algorithms.rig.bone_heat.bone_heat`).
    allow_outside : bool, optional
        Joints outside the model are fine (MagicToon's template allows them);
        otherwise they get a warning. Default: allowed for the human template.
    laplacian : {"cotan", "intrinsic_delaunay"}
    in_plane : bool, optional
        Measure distances to bones in the drawing's plane (see ``plane_normal``
        of :func:`~creator_nb.algorithms.rig.bone_heat.bone_heat`). Default: for
        models inflated from a drawing (:func:`drawing_depth_axis`), whose
        depth is made up; 3-D distances for other meshes.
    by_part : bool
        Keep each bone's weight on the parts its chain runs through, with a
        blend at the joins (:mod:`creator_nb.algorithms.rig.part_weights`): the
        parts drawn over the body (``model.parts``, Dvorožňák et al.'s Monster
        Mash), or the mesh's separate islands; the trunk's joints (those not
        named by side, :func:`~creator_nb.algorithms.rig.part_weights.limb_chains`)
        never go to a limb's part. On by default; no effect on a model that
        is one surface.
    progress : callable(fraction, stage), optional
        Told each stage of :data:`RIG_STAGES` as it starts ("weights", then
        "drawing the rig": the views that follow the model redraw it when the
        rig is attached).

    Returns
    -------
    list of str
        Warnings about the rig (also issued as :class:`RigWarning`).
    """
    if not isinstance(skeleton, Skeleton):
        try:
            J, P = skeleton
        except (TypeError, ValueError):
            raise RigError("The skeleton must be a Skeleton or a (J, P) pair.") from None
        check_rig(J, P)
        skeleton = Skeleton(J, P)
    if skeleton.k == 0:
        raise RigError("The skeleton is empty.", "Add joints (at least two) before rigging.")
    V, F = _mesh_of(model)
    J = skeleton.J
    diag = float(np.linalg.norm(np.ptp(V, axis=0))) or 1.0
    lo, hi = V.min(axis=0) - diag, V.max(axis=0) + diag
    if ((J < lo) | (J > hi)).any(axis=1).all():
        raise RigError("Every joint is far from the model: the skeleton seems to be in another frame "
                       "(image pixels?).", "Convert it with creator_nb.pipelines.rig.rigging.skeleton_to_world(skeleton, model).")
    messages = []
    if allow_outside is None:
        allow_outside = set(skeleton.names) == set(HUMAN_JOINTS)
    if not allow_outside:
        out = np.flatnonzero(joints_outside(V, F, J))
        if out.size:
            messages.append(f"{out.size} joint(s) lie outside the model: "
                            + ", ".join(repr(skeleton.names[j]) for j in out[:6])
                            + (" ..." if out.size > 6 else "")
                            + ". Their bones still move the nearest parts; move them inside if that looks wrong.")
    if progress is not None:
        progress(RIG_STAGES["weights"], "weights")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RigWarning)
        axis = drawing_depth_axis(model)
        if in_plane and axis is None:
            axis = DRAWING_DEPTH_AXIS
        labels = vertex_parts(model) if by_part else None
        allowed = None
        if labels is not None:
            from creator_nb.algorithms.rig.part_weights import allowed_joints, limb_chains, split_chains
            body = 0 if getattr(model, "parts", None) is not None and (labels == 0).any() else None
            if (getattr(model, "meta", None) or {}).get("kind") == "character":
                # a photographed character in parts: a limb drawn in one line with the torso (one region)
                # keeps its weights as if it were a part (creator_nb.pipelines.photo.parts.split_limbs)
                labels, _ = split_chains(V, F, labels, J, skeleton.P, limb_chains(list(skeleton.names), skeleton.P),
                                         body=body)
            # the trunk's joints never go to a limb's part (a spine under arms drawn across the belly)
            allowed, _ = allowed_joints(V, F, labels, J, skeleton.P, body=body,
                                        chains=limb_chains(list(skeleton.names), skeleton.P))
        W = bone_heat(V, F, J, skeleton.P, visibility=visibility, top_k=top_k,
                      laplacian=laplacian, names=list(skeleton.names),
                      plane_normal=axis if in_plane or in_plane is None else None, allowed=allowed)
    messages.extend(str(w.message) for w in caught if issubclass(w.category, RigWarning))
    pose = Pose.identity(skeleton.k)
    if progress is not None:
        progress(RIG_STAGES["drawing the rig"], "drawing the rig")
    with model.hold_trait_notifications():
        model.skeleton = skeleton
        model.W = W
        model.pose = pose
    for m in messages:
        warnings.warn(m, RigWarning, stacklevel=2)
    return messages
