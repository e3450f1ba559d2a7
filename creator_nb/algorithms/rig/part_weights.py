"""Skinning weights that follow the drawn parts: a bone moves only the parts its chain is in.

Where a limb is a part of its own (Dvorožňák et al., "Monster Mash: a
single-view approach to casual 3D modeling and animation": parts drawn over the
body, inflated apart and joined in depth order), its surface is separate from
the body's, but Baran and Popovic's bone heat ("Automatic rigging and animation
of 3D characters") still lets the nearest bone heat a vertex whatever part it
is in: an arm bone lying over the belly heats the belly. Here each joint is
given the part its bones run through (in the drawing's plane, the part drawn
over another winning where they overlap), and a vertex may take weight only
from the joints of its own part plus, for a blend at the join, the joint its
part's chain hangs from (the chest for an arm, the pelvis for a leg).

:func:`joint_parts` assigns the joints, :func:`allowed_joints` gives the
``(n, k)`` mask bone heat takes (``allowed=``), and :func:`confine` applies the
same mask to weights made another way (renormalised rows).

A drawing may also leave a limb without an outline of its own: a
photographed child's drawing often draws the arms in one line with the torso,
so one region holds the trunk's bones and an arm's. :func:`limb_chains` names
each joint's limb (the chain a side's joints form) and :func:`split_chains`
gives such a region's vertices nearest a limb's bones (in the drawing's
plane) a part of their own, so the limb's weights stay on it.
"""
from __future__ import annotations

import numpy as np

from creator_nb.algorithms.rig.segments import bone_segments, point_segment_distances
from creator_nb.algorithms.sketch.parts import footprint_contains

__all__ = ["joint_parts", "part_joint_mask", "allowed_joints", "confine", "limb_chains", "split_chains",
           "SAMPLES", "CHAIN_SHARE", "MIN_SPLIT"]

#: Points sampled along each bone to find the part it runs through.
SAMPLES = 9

#: Share of a limb's bone samples that must lie on a part for the part to be split at that limb.
CHAIN_SHARE = 0.3

#: Smallest share of a part's vertices split off as a limb of their own (fewer stay in the part).
MIN_SPLIT = 0.02

#: Words that make a joint's name one side's.
_SIDES = (("left", "l_", "_l", ".l"), ("right", "r_", "_r", ".r"))


def joint_parts(V, F, labels, J, P, body=None, chains=None):
    """The part each joint's bones run through.

    Parameters
    ----------
    V : (n, 3) float64
        Vertices, the drawing in the x-y plane.
    F : (m, 3) int64
    labels : (n,) int64
        Each vertex's part.
    J : (k, 3) float64
    P : (k,) int64
        Parents (-1 for the root).
    body : int, optional
        The part the others are joined to (default: the part with the most
        vertices).
    chains : (k,) int64, optional
        Each joint's limb (:func:`limb_chains`, -1 for the trunk). With it, a
        trunk joint never goes to a part a limb's joint went to (a spine
        running under arms drawn across the belly stays the body's).

    Returns
    -------
    (k,) int64
        For each joint with bones (children), the part whose footprint (its
        triangles projected on x-y) holds most samples of its bones, a part
        other than ``body`` winning where footprints overlap (it is drawn over
        the body); a leaf joint gets its parent's part.
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    labels = np.asarray(labels, dtype=np.int64)
    J = np.asarray(J, dtype=float)
    P = np.asarray(P, dtype=np.int64)
    parts = np.unique(labels)
    body = _body(labels, body)
    k = len(J)
    t = np.linspace(0.0, 1.0, SAMPLES)[1:]          # not the bone's start: that is the join
    face_part = labels[F[:, 0]]
    out = np.full(k, body, dtype=np.int64)
    has_bone = np.array([bool((P == j).any()) for j in range(k)])

    def samples(js):
        S = [J[j][None, :] + t[:, None] * (J[c] - J[j])[None, :] for j in js for c in np.flatnonzero(P == j)]
        return np.vstack(S) if S else np.zeros((0, 3))

    def best_part(S, skip=()):
        best, best_count = body, 0
        for p in parts:
            if p == body or int(p) in skip:
                continue
            count = int(footprint_contains(V, F[face_part == p], S).sum())
            if count > best_count:
                best, best_count = int(p), count
        # a bone mostly off every drawn-over part belongs to the body
        return best if len(S) and best_count * 2 >= len(S) else body

    limb = np.zeros(k, bool) if chains is None else np.asarray(chains, dtype=np.int64) >= 0
    for j in np.flatnonzero(has_bone & limb):
        out[j] = best_part(samples([j]))
    claimed = {int(p) for p in out[has_bone & limb] if p != body}     # the limbs' parts
    for j in np.flatnonzero(has_bone & ~limb):
        out[j] = best_part(samples([j]), skip=claimed)
    order = _topological(P)
    for j in order:     # leaves (no bones of their own) follow their parent
        if not has_bone[j] and P[j] >= 0:
            out[j] = out[P[j]]
    return out


def _body(labels, body):
    """The given body part, else the part with the most vertices."""
    if body is not None:
        return int(body)
    parts, counts = np.unique(labels, return_counts=True)
    return int(parts[np.argmax(counts)])


def _topological(P):
    order, seen = [], np.zeros(len(P), bool)
    for j in range(len(P)):
        chain = []
        while j >= 0 and not seen[j]:
            chain.append(j)
            j = P[j]
        for c in reversed(chain):
            seen[c] = True
            order.append(c)
    return order


def part_joint_mask(parts, joint_part, P, body=None):
    """Which joints may weight each part: its own, plus the joint each of its chains hangs from.

    Parameters
    ----------
    parts : (p,) int64
        The part numbers.
    joint_part : (k,) int64
        From :func:`joint_parts`.
    P : (k,) int64
    body : int, optional
        The part the others are joined to (default: the part most joints
        belong to).

    Returns
    -------
    (p, k) bool
        Row ``i`` for ``parts[i]``. A part no bone belongs to (an ear drawn
        as a part, a boneless tail) follows the body: it gets the body's row
        (:func:`allowed_joints` then gives it the row of the part whose bones
        are nearest it).
    """
    parts = np.asarray(parts, dtype=np.int64)
    joint_part = np.asarray(joint_part, dtype=np.int64)
    P = np.asarray(P, dtype=np.int64)
    k = len(joint_part)
    mask = np.zeros((len(parts), k), bool)
    has_bone = np.isin(np.arange(k), P[P >= 0])
    for i, p in enumerate(parts):
        own = joint_part == p
        mask[i] = own
        roots = np.flatnonzero(own & (P >= 0))
        roots = roots[joint_part[P[roots]] != p]
        mask[i, P[roots]] = True          # the blend at the join
    counts = np.array([(joint_part == p).sum() for p in parts])
    main = int(np.argmax(counts)) if len(parts) else 0
    if body is not None and (parts == body).any():
        main = int(np.flatnonzero(parts == body)[0])
    for i in range(len(parts)):
        if not (mask[i] & has_bone).any():
            mask[i] = mask[main] if (mask[main] & has_bone).any() else has_bone
    return mask


def allowed_joints(V, F, labels, J, P, body=None, chains=None):
    """The ``(n, k)`` mask of joints each vertex may take weight from (bone heat's ``allowed``).

    Parameters
    ----------
    V, F, labels, J, P, body, chains
        As for :func:`joint_parts`.

    Returns
    -------
    allowed : (n, k) bool
    joint_part : (k,) int64
    """
    labels = np.asarray(labels, dtype=np.int64)
    body = _body(labels, body)
    joint_part = joint_parts(V, F, labels, J, P, body=body, chains=chains)
    parts, inverse = np.unique(labels, return_inverse=True)
    mask = part_joint_mask(parts, joint_part, P, body=body)
    _follow_nearest(mask, parts, labels, joint_part, V, J, P)
    return mask[inverse], joint_part


def _follow_nearest(mask, parts, labels, joint_part, V, J, P):
    """A part no bone belongs to takes the row of the part whose bones are nearest it (in place).

    Most of its vertices' nearest bones (in the drawing's plane) decide: a hand
    drawn as a region of its own, at the end of the forearm's bone, moves with
    the arm; an ear beside the head moves with the head's part.
    """
    V = np.asarray(V, dtype=float)
    P = np.asarray(P, dtype=np.int64)
    has_bone = np.isin(np.arange(len(P)), P[P >= 0])
    own = (joint_part[None, :] == parts[:, None]) & has_bone[None, :]
    boneless = ~own.any(axis=1)
    if not boneless.any() or boneless.all():
        return
    A, B, owner = bone_segments(J, P)
    flat = np.array([1.0, 1.0, 0.0])
    row = {int(p): i for i, p in enumerate(parts)}
    rows = mask.copy()
    for i in np.flatnonzero(boneless):
        X = V[labels == parts[i]]
        D = point_segment_distances(X * flat, np.asarray(A) * flat, np.asarray(B) * flat)
        votes = np.bincount(np.argmin(D, axis=1), minlength=len(A))
        target = row.get(int(joint_part[owner[int(np.argmax(votes))]]))
        if target is not None and not boneless[target]:
            mask[i] = rows[target]


def confine(W, allowed):
    """Zero the weights a vertex may not take and renormalise its row.

    Parameters
    ----------
    W : (n, k) float64
        Rows summing to one.
    allowed : (n, k) bool

    Returns
    -------
    (n, k) float64
        Rows summing to one; a row left with nothing keeps its allowed
        joints' weights equal (it had no weight on any of them).
    """
    W = np.where(np.asarray(allowed, bool), np.asarray(W, dtype=float), 0.0)
    s = W.sum(axis=1, keepdims=True)
    empty = s[:, 0] <= 0
    if empty.any():
        W[empty] = np.asarray(allowed, float)[empty]
        s = W.sum(axis=1, keepdims=True)
    return W / np.maximum(s, 1e-300)


def _side(name):
    low = str(name).lower()
    for k, words in enumerate(_SIDES):
        if words[0] in low or low.startswith(words[1]) or low.endswith(words[2]) or low.endswith(words[3]):
            return k
    return -1


def limb_chains(names, P):
    """Each joint's limb: the chain of one side's joints it is in (-1 for the trunk).

    Parameters
    ----------
    names : list of str
        Joint names (``left_elbow``, ``r_knee``, ``Hand.L``, ...).
    P : (k,) int64
        Parents.

    Returns
    -------
    (k,) int64
        For a joint whose name names a side, the index of its topmost
        ancestor (itself included) that names the same side (a shoulder for
        the arm, a hip for the leg); -1 for the others (spine, neck, head).
    """
    P = np.asarray(P, dtype=np.int64)
    side = np.array([_side(n) for n in names], dtype=np.int64)
    out = np.full(len(P), -1, dtype=np.int64)
    for j in range(len(P)):
        if side[j] < 0:
            continue
        top = j
        while P[top] >= 0 and side[P[top]] == side[j]:
            top = P[top]
        out[j] = top
    return out


def split_chains(V, F, labels, J, P, chains, *, body=None, share=CHAIN_SHARE, min_split=MIN_SPLIT,
                 max_parts=None):
    """Split each part that holds several limbs' bones: a limb's nearest vertices become a part.

    Parameters
    ----------
    V : (n, 3) float64
        The drawing in the x-y plane.
    F : (m, 3) int64
    labels : (n,) int64
        Each vertex's part.
    J : (k, 3) float64
    P : (k,) int64
    chains : (k,) int64
        From :func:`limb_chains` (a bone belongs to its parent joint's limb).
    body : int, optional
        As for :func:`joint_parts`.
    share : float
        A limb is in a part when at least this share of its bones' samples
        lie on the part's footprint and no part drawn over it holds the limb
        (most of its samples): an arm drawn over the body is the arm's part's,
        even where the body's surface runs on under it.
    min_split : float
        A limb taking fewer than this share of the part's vertices leaves
        them in the part.
    max_parts : int, optional
        Part numbers stay below it (no split once it is reached).

    Returns
    -------
    labels : (n,) int64
        New part numbers (after the largest given) for the split-off limbs;
        the rest of a split part keeps its number.
    split : dict
        ``{new part: (part split, limb)}``.
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    labels = np.asarray(labels, dtype=np.int64).copy()
    J = np.asarray(J, dtype=float)
    P = np.asarray(P, dtype=np.int64)
    chains = np.asarray(chains, dtype=np.int64)
    A, B, owner = bone_segments(J, P)
    if not len(A):
        return labels, {}
    bone_chain = chains[owner]
    t = np.linspace(0.0, 1.0, SAMPLES)[1:]
    face_part = labels[F[:, 0]]
    flat = np.array([1.0, 1.0, 0.0])
    nxt = int(labels.max()) + 1
    split = {}
    parts = np.unique(labels)
    body = _body(labels, body)
    on_part = {}                    # (limb, part) -> share of the limb's bone samples on the part
    for c in np.unique(bone_chain):
        sel = bone_chain == c
        S = (A[sel][:, None, :] + t[None, :, None] * (B[sel] - A[sel])[:, None, :]).reshape(-1, 3)
        for p in parts:
            on_part[int(c), int(p)] = float(footprint_contains(V, F[face_part == p], S).mean())
    home = {}                       # each limb's part, as joint_parts gives it (a part drawn over wins)
    for c in np.unique(bone_chain[bone_chain >= 0]):
        over = [(on_part[int(c), int(p)], int(p)) for p in parts if p != body]
        best = max(over) if over else (0.0, body)
        home[int(c)] = best[1] if best[0] >= 0.5 else max((on_part[int(c), int(p)], int(p)) for p in parts)[1]
    for p in parts:
        present = [int(c) for c in np.unique(bone_chain)
                   if on_part[int(c), int(p)] >= share and (c < 0 or home[int(c)] == p)]
        limbs = [c for c in present if c >= 0]
        if not limbs or len(present) < 2:
            continue          # the part is one limb's, or the trunk's alone
        on = np.flatnonzero(labels == p)
        sel = np.isin(bone_chain, present)
        D = point_segment_distances(V[on] * flat, A[sel] * flat, B[sel] * flat)
        nearest = bone_chain[sel][np.argmin(D, axis=1)]
        keep = int(present[0]) if -1 not in present else -1     # the trunk keeps the part's number
        for c in limbs:
            if c == keep:
                continue
            mine = on[nearest == c]
            if len(mine) < max(min_split * len(on), 3) or (max_parts is not None and nxt >= max_parts):
                continue
            labels[mine] = nxt
            split[nxt] = (int(p), int(c))
            nxt += 1
    return labels, split
