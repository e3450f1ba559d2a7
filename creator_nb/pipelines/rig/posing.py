"""Posing a skeleton by dragging its joints (CREATOR's joint kinds).

CREATOR (Zhang, "CREATOR: an AR sketch-to-animation system", Deformation) lets a
person move the joints of a rigged model directly: the root joint is fixed, a
*parent* joint rotates, a *child* joint translates and rotates. A :class:`Pose`
holds only local rotations and the root's translation, so the bones keep their
lengths; these functions turn "put joint ``j`` at this point" into rotations:

* the **root** stays (or, with ``move_root=True``, translates the whole model);
* a **parent** joint (one with children) swings about its parent joint: the
  parent's frame turns so the bone points at the target;
* a **child** joint (a leaf: a hand, a foot, a head) follows the target as far
  as its chain reaches, by cyclic coordinate descent (Wang and Chen, "A
  combined optimization method for solving the inverse kinematics problem of
  mechanical manipulators") over the bones up to the nearest branching joint,
  so dragging a hand bends the elbow and turns the shoulder.

Everything returns new :class:`Pose` objects; inputs are never changed.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from creator_nb.constants import ROUNDING, TINY
from creator_nb.errors import RigError
from creator_nb.algorithms.rig.skinning import forward_kinematics
from creator_nb.model.skeleton import Pose, Skeleton

__all__ = ["joint_positions", "aim_bone", "drag_joint", "fixed_joints", "DEFAULT_CHAIN"]

#: How many bones a child joint's drag may bend (CCD), at most.
DEFAULT_CHAIN = 3
#: Most CCD sweeps per drag step. Near full extension (a target almost at the chain's reach, off its
#: line) CCD converges slowly: 60 sweeps left a straight two-bone chain 2 % of its length short of a
#: reachable target; it stops early as soon as it is within the tolerance, so easy drags cost no more.
_CCD_ITERATIONS = 200
#: CCD stops once the joint is this close to the target (a fraction of the skeleton's size).
_CCD_TOLERANCE = 1e-4


def _pose_arrays(skeleton: Skeleton, pose: Pose | None):
    k = skeleton.k
    if pose is None or pose.rotations is None:
        q = np.zeros((k, 4))
        q[:, 3] = 1.0
        return q, np.zeros(3)
    return np.array(pose.rotations, dtype=float), np.array(pose.root_translation, dtype=float)


def joint_positions(skeleton: Skeleton, pose: Pose | None = None) -> np.ndarray:
    """Posed joint positions.

    Returns
    -------
    X : (k, 3) float64
        Where each joint is in the posed skeleton (``skeleton.J`` at rest).
    """
    q, tr = _pose_arrays(skeleton, pose)
    R, t = forward_kinematics(skeleton.J, skeleton.P, q, tr)
    return np.einsum("kij,kj->ki", R, skeleton.J) + t


def fixed_joints(skeleton: Skeleton) -> np.ndarray:
    """Which joints a drag does not move: the root, and joints of kind ``"root"`` (where a branch
    hangs from the body, :func:`creator_nb.pipelines.rig.rigging.chains_to_skeleton`).

    Returns
    -------
    (k,) bool
    """
    P = np.asarray(skeleton.P)
    kinds = list(skeleton.kinds) or ["parent"] * len(P)
    return (P < 0) | np.array([kd == "root" for kd in kinds], bool)


def _turn(d, e):
    """The smallest rotation taking direction ``d`` to direction ``e`` (identity if either is 0)."""
    cr = np.cross(d, e)
    s, c = np.linalg.norm(cr), float(np.dot(d, e))
    if s < ROUNDING * max(np.linalg.norm(d) * np.linalg.norm(e), TINY):
        return Rotation.identity()
    return Rotation.from_rotvec(cr / s * np.arctan2(s, c))


def _apply_world_turn(skeleton, q, tr, joint, turn):
    """Rotate joint ``joint``'s frame by the world rotation ``turn`` about its posed position."""
    p = int(skeleton.P[joint])
    R, _ = forward_kinematics(skeleton.J, skeleton.P, q, tr)
    Rp = np.eye(3) if p < 0 else R[p]
    local = Rotation.from_matrix(Rp.T) * turn * Rotation.from_matrix(Rp) * Rotation.from_quat(q[joint])
    q = q.copy()
    q[joint] = local.as_quat()
    return q


def aim_bone(skeleton: Skeleton, pose: Pose | None, joint: int, target) -> Pose:
    """Turn the bone ending at ``joint`` about its start so it points at ``target``.

    Parameters
    ----------
    skeleton : Skeleton
    pose : Pose or None
        None is the rest pose.
    joint : int
        A non-root joint; its parent's frame (and so the parent's whole subtree) turns.
    target : (3,) array_like
        World point.

    Returns
    -------
    Pose
        A new pose; the bone lengths are unchanged.
    """
    q, tr = _pose_arrays(skeleton, pose)
    p = int(skeleton.P[joint])
    if p < 0:
        return Pose(rotations=q, root_translation=tr)
    X = joint_positions(skeleton, Pose(rotations=q, root_translation=tr))
    turn = _turn(X[joint] - X[p], np.asarray(target, float) - X[p])
    return Pose(rotations=_apply_world_turn(skeleton, q, tr, p, turn), root_translation=tr)


def _chain(skeleton: Skeleton, joint: int, length: int) -> list[int]:
    """Ancestors of ``joint`` that a drag may turn: its parent, then up to ``length`` in all,
    stopping before a branching joint (turning it would swing its other children too)."""
    P = skeleton.P
    n_children = np.bincount(P[P >= 0], minlength=len(P))
    chain, j = [], int(P[joint])
    while j >= 0 and len(chain) < length:
        if chain and n_children[j] > 1:
            break  # the joint's own parent always turns; higher up only unbranched joints
        chain.append(j)
        j = int(P[j])
    return chain


def _on_ray(origin, through, centre, r_min, r_max):
    """The point of the ray from ``origin`` through ``through`` nearest ``through`` whose distance to
    ``centre`` lies in ``[r_min, r_max]`` (the reach of a chain turning about ``centre``); the ray's
    point nearest ``centre`` when none is.

    Parameters
    ----------
    origin, through, centre : (3,) float64
    r_min, r_max : float
        ``0 <= r_min <= r_max``.

    Returns
    -------
    (3,) float64
    """
    d = through - origin
    n = float(np.linalg.norm(d))
    if n <= TINY:
        return through
    d = d / n
    s_t = n                                   # ``through`` is at s_t along the ray
    w = origin - centre
    b = float(w @ d)
    c0 = float(w @ w)

    def crossings(r):                         # where the ray is at distance r from the centre
        disc = b * b - (c0 - r * r)
        if disc < 0:
            return []
        root = np.sqrt(disc)
        return [s for s in (-b - root, -b + root) if s >= 0]

    dist = float(np.linalg.norm(through - centre))
    if r_min - ROUNDING * max(r_max, 1.0) <= dist <= r_max + ROUNDING * max(r_max, 1.0):
        return through
    cands = crossings(r_max if dist > r_max else r_min)
    if not cands:
        return origin + max(-b, 0.0) * d      # out of reach: the ray's point nearest the centre
    s = min(cands, key=lambda x: abs(x - s_t))
    return origin + s * d


def _reach(skeleton: Skeleton, joint: int, ancestors: list[int]):
    """Shortest and longest distance from the topmost of ``ancestors`` that ``joint`` can reach by turning them."""
    J, P = skeleton.J, skeleton.P
    lengths, j = [], int(joint)
    while j >= 0 and ancestors and j != ancestors[-1]:
        p = int(P[j])
        lengths.append(float(np.linalg.norm(J[j] - J[p])))
        j = p
    if not lengths:
        return 0.0, 0.0
    total, longest = sum(lengths), max(lengths)
    return max(0.0, 2 * longest - total), total


def drag_joint(skeleton: Skeleton, pose: Pose | None, joint: int, target, *,
               move_root: bool = False, chain: int = DEFAULT_CHAIN, ray_origin=None) -> Pose:
    """The pose after dragging ``joint`` to ``target``, by CREATOR's joint kinds.

    With ``ray_origin`` (the camera of a perspective view), ``target`` stands for the
    pointer's ray from ``ray_origin`` through it: the joint goes to the point of that ray
    it can reach nearest ``target`` (a bone that only turns puts its end where the ray
    meets the sphere it sweeps), so it stays under the pointer wherever the ray passes
    within its reach. Without it, the joint goes as near ``target`` itself as it can.

    Parameters
    ----------
    skeleton : Skeleton
    pose : Pose or None
        The pose before this drag step (None: the rest pose).
    joint : int
    target : (3,) array_like
        Where the user put the joint (world units).
    move_root : bool
        Dragging the root translates the whole model (by default the root is
        fixed, as CREATOR has it).
    chain : int
        How many bones a child joint's drag may bend.
    ray_origin : (3,) array_like, optional
        Where the pointer's ray starts (world units).

    Returns
    -------
    Pose
        A new pose (the input is not changed).
    """
    joint = int(joint)
    target = np.asarray(target, dtype=float).reshape(3)
    if ray_origin is not None:
        ray_origin = np.asarray(ray_origin, dtype=float).reshape(3)
    if not np.isfinite(target).all() or (ray_origin is not None and not np.isfinite(ray_origin).all()):
        raise RigError("The drag's target is not a point (NaN or infinite).",
                       "Drag the joint inside the 3-D view.")
    q, tr = _pose_arrays(skeleton, pose)
    kinds = list(skeleton.kinds) or ["parent"] * skeleton.k
    kind = "root" if skeleton.P[joint] < 0 else kinds[joint]
    if kind == "root":
        if move_root:
            X = joint_positions(skeleton, pose)
            tr = tr + (target - X[joint])
        return Pose(rotations=q, root_translation=tr)
    ancestors = [int(skeleton.P[joint])] if kind != "child" else _chain(skeleton, joint, max(1, int(chain)))
    if ray_origin is not None:
        X = joint_positions(skeleton, Pose(rotations=q, root_translation=tr))
        r_min, r_max = _reach(skeleton, joint, ancestors)
        target = _on_ray(ray_origin, target, X[ancestors[-1]], r_min, r_max)
    if kind != "child":
        return aim_bone(skeleton, Pose(rotations=q, root_translation=tr), joint, target)
    return Pose(rotations=_ccd(skeleton, q, tr, joint, target, ancestors), root_translation=tr)


def _rodrigues(d, e):
    """(3, 3) matrix of the smallest rotation taking direction ``d`` to ``e``."""
    dx, dy, dz = d / (np.sqrt(d @ d) or 1.0)
    ex, ey, ez = e / (np.sqrt(e @ e) or 1.0)
    vx, vy, vz = dy * ez - dz * ey, dz * ex - dx * ez, dx * ey - dy * ex   # d x e (np.cross is slow on 3-vectors)
    s = (vx * vx + vy * vy + vz * vz) ** 0.5
    if s < 1e-12:
        return np.eye(3)
    c = dx * ex + dy * ey + dz * ez
    K = np.array([[0.0, -vz, vy], [vz, 0.0, -vx], [-vy, vx, 0.0]]) / s
    return np.eye(3) + s * K + (1 - c) * (K @ K)


def _ccd(skeleton, q, tr, joint, target, ancestors):
    """Cyclic coordinate descent on world positions and frames (numpy, no per-step kinematics).

    Turning ancestor ``a`` by a world rotation ``Q`` about its position turns the
    positions and world frames of its whole subtree; the local rotations are read
    back once at the end: ``Rl[a] = Rw[parent(a)]^T Rw[a]``.
    """
    J, P = skeleton.J, skeleton.P
    R, t = forward_kinematics(J, P, q, tr)
    X = np.einsum("kij,kj->ki", R, J) + t
    Rw = R.copy()
    subtree = {}
    for a in ancestors:
        inside = np.zeros(len(P), bool)
        inside[a] = True
        for j in skeleton.order():   # parents before children
            if P[j] >= 0 and inside[P[j]]:
                inside[j] = True
        subtree[a] = inside
    tol = _CCD_TOLERANCE * max(float(np.ptp(J, axis=0).max()), TINY)
    top = ancestors[-1]
    if len(ancestors) > 1 and np.linalg.norm(target - X[top]) >= _reach(skeleton, joint, ancestors)[1] - tol:
        # at (or beyond) full reach CCD creeps: straighten the chain at the target, top bone first
        for a, b in zip(ancestors[::-1], ancestors[-2::-1] + [joint]):
            Q = _rodrigues(X[b] - X[a], target - X[a])
            sub = subtree[a]
            X[sub] = X[a] + (X[sub] - X[a]) @ Q.T
            Rw[sub] = Q @ Rw[sub]
    for _ in range(_CCD_ITERATIONS if len(ancestors) > 1 else 1):
        for a in ancestors:  # from the joint's parent upwards
            Q = _rodrigues(X[joint] - X[a], target - X[a])
            sub = subtree[a]
            X[sub] = X[a] + (X[sub] - X[a]) @ Q.T
            Rw[sub] = Q @ Rw[sub]
        if np.linalg.norm(X[joint] - target) < tol:
            break
    q = q.copy()
    for a in ancestors:
        p = P[a]
        local = Rw[a] if p < 0 else Rw[p].T @ Rw[a]
        q[a] = Rotation.from_matrix(local).as_quat()
    return q
