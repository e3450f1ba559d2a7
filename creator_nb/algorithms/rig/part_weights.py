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
"""
from __future__ import annotations

import numpy as np

from creator_nb.algorithms.sketch.parts import footprint_contains

__all__ = ["joint_parts", "part_joint_mask", "allowed_joints", "confine", "SAMPLES"]

#: Points sampled along each bone to find the part it runs through.
SAMPLES = 9


def joint_parts(V, F, labels, J, P, body=None):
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
    has_bone = np.zeros(k, bool)
    for j in range(k):
        kids = np.flatnonzero(P == j)
        if not len(kids):
            continue
        has_bone[j] = True
        S = (J[j][None, None, :] + t[None, :, None] * (J[kids] - J[j])[:, None, :]).reshape(-1, 3)
        best, best_count = body, 0
        for p in parts:
            if p == body:
                continue
            count = int(footprint_contains(V, F[face_part == p], S).sum())
            if count > best_count:
                best, best_count = int(p), count
        # a bone mostly off every drawn-over part belongs to the body
        out[j] = best if best_count * 2 >= len(S) else body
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
        as a part, a boneless tail) follows the body: it gets the body's row.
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


def allowed_joints(V, F, labels, J, P, body=None):
    """The ``(n, k)`` mask of joints each vertex may take weight from (bone heat's ``allowed``).

    Parameters
    ----------
    V, F, labels, J, P, body
        As for :func:`joint_parts`.

    Returns
    -------
    allowed : (n, k) bool
    joint_part : (k,) int64
    """
    labels = np.asarray(labels, dtype=np.int64)
    body = _body(labels, body)
    joint_part = joint_parts(V, F, labels, J, P, body=body)
    parts, inverse = np.unique(labels, return_inverse=True)
    mask = part_joint_mask(parts, joint_part, P, body=body)
    return mask[inverse], joint_part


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
