"""Forward kinematics, linear blend skinning and dual-quaternion skinning.

Joint transforms are rigid maps ``x -> R[j] @ x + t[j]`` taking a rest-pose
point to its posed position when it follows joint ``j`` entirely. The skinned
position of vertex ``i`` blends them with the weights ``W[i]``:

* linear blend skinning (Magnenat-Thalmann et al., "Joint-dependent local
  deformations for hand animation and object grasping"): blend the matrices;
* dual-quaternion skinning (Kavan, Collins, Zara, O'Sullivan, "Skinning with
  dual quaternions"): blend unit dual quaternions, after flipping each one into
  the hemisphere of the vertex's strongest joint (antipodality), and normalise;
  this keeps volume at twisted joints where LBS collapses ("candy wrapper").

Both are computed as ``V + displacement`` so the rest pose returns ``V``
bit for bit.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from creator_nb.errors import RigError

__all__ = ["forward_kinematics", "lbs", "dqs", "topological_order", "strongest_influences", "INFLUENCES"]

#: Joint influences per vertex that GPUs (three.js) and glTF skins take.
INFLUENCES = 4


def topological_order(P):
    """Joint indices with every parent before its children.

    Parameters
    ----------
    P : (k,) int
        Parent of each joint, ``-1`` for the root(s).
    """
    P = np.asarray(P, dtype=np.int64)
    k = len(P)
    children = [[] for _ in range(k)]
    for j, p in enumerate(P):
        if p >= 0:
            children[p].append(j)
    order = [j for j in range(k) if P[j] < 0]
    i = 0
    while i < len(order):
        order.extend(children[order[i]])
        i += 1
    if len(order) != k:
        raise ValueError("the parents P do not form a forest (cycle)")
    return np.asarray(order, dtype=np.int64)


def forward_kinematics(J, P, rotations, root_translation=None):
    """Global skinning transforms of a posed skeleton.

    Joint ``j`` rotates by its local rotation about its rest position ``J[j]``,
    in its parent's (posed) frame; the root is then translated.

    Parameters
    ----------
    J : (k, 3) float64
        Rest joint positions.
    P : (k,) int64
        Parents, ``-1`` for the root.
    rotations : (k, 4) float64 or (k, 3, 3) float64
        Local rotations, quaternions ``(x, y, z, w)`` or matrices.
    root_translation : (3,) float64, optional

    Returns
    -------
    R : (k, 3, 3) float64
    t : (k, 3) float64
        Joint ``j`` maps a rest point ``x`` to ``R[j] @ x + t[j]``; identity
        rotations and no translation give ``R = I``, ``t = 0`` exactly.
    """
    J = np.asarray(J, dtype=float)
    P = np.asarray(P, dtype=np.int64)
    rot = np.asarray(rotations, dtype=float)
    k = len(J)
    if rot.shape == (k, 4):
        Rl = Rotation.from_quat(rot).as_matrix()
        ident = (rot[:, :3] == 0).all(axis=1) & (rot[:, 3] > 0)
        Rl[ident] = np.eye(3)  # exact identity for joints at rest
    elif rot.shape == (k, 3, 3):
        Rl = rot.copy()
    else:
        raise ValueError(f"rotations must be (k, 4) quaternions or (k, 3, 3) matrices, got {rot.shape}")
    tr = np.zeros(3) if root_translation is None else np.asarray(root_translation, dtype=float)
    R = np.empty((k, 3, 3))
    t = np.empty((k, 3))
    for j in topological_order(P):
        local_t = J[j] - Rl[j] @ J[j]
        p = P[j]
        if p < 0:
            R[j] = Rl[j]
            t[j] = local_t + tr
        else:
            R[j] = R[p] @ Rl[j]
            t[j] = R[p] @ local_t + t[p]
    return R, t


def strongest_influences(W, k: int = INFLUENCES, dtype=np.float64):
    """The ``k`` largest weights of each vertex, renormalised, and their joints (ties: lower index).

    The one home of "the four strongest weights" a GPU skin (three.js ``skinIndex`` /
    ``skinWeight``) and a glTF skin (``JOINTS_0`` / ``WEIGHTS_0``) take.

    Parameters
    ----------
    W : (n, j) float64
        Skinning weights.
    k : int
    dtype : numpy dtype
        Of the weights returned; each row is renormalised in it, so rows sum to 1 within that
        type's rounding (float32 for a GPU or a glTF file, whose validator checks the sum).

    Returns
    -------
    index : (n, k) int64
        Joint indices; slots beyond ``j`` joints, or with no weight, name joint 0.
    weight : (n, k) dtype
        Rows summing to 1 (a row without weight goes wholly to joint 0).
    """
    W = np.asarray(W, dtype=np.float64)
    n, j = W.shape
    kk = min(k, j)
    idx = np.argsort(-W, axis=1, kind="stable")[:, :kk]
    w = np.take_along_axis(W, idx, axis=1)
    s = w.sum(axis=1, keepdims=True)
    w = np.where(s > 0, w / np.where(s > 0, s, 1.0), 0.0)
    w[s[:, 0] <= 0, 0] = 1.0
    index = np.zeros((n, k), np.int64)
    weight = np.zeros((n, k), np.float64)
    index[:, :kk] = idx
    weight[:, :kk] = w
    index[weight == 0] = 0
    if np.dtype(dtype) != weight.dtype:
        weight = weight.astype(dtype)
        weight /= weight.sum(axis=1, keepdims=True, dtype=weight.dtype)
    return index, weight


def _dense(W):
    return W.toarray() if hasattr(W, "toarray") else np.asarray(W, dtype=float)


def _skinning_inputs(V, W, R, t):
    """The arrays of a skinning call, shapes checked (O(1): this runs every frame)."""
    V, W = np.asarray(V, dtype=float), _dense(W)
    R, t = np.asarray(R, dtype=float), np.asarray(t, dtype=float)
    if V.ndim != 2 or V.shape[1] != 3:
        raise RigError(f"V must be (n, 3) rest vertices, got shape {V.shape}.")
    if R.ndim != 3 or R.shape[1:] != (3, 3) or t.shape != (len(R), 3):
        raise RigError(f"R must be (k, 3, 3) and t (k, 3) joint transforms, got {R.shape} and {t.shape}.",
                       "Use the output of forward_kinematics.")
    if W.shape != (len(V), len(R)):
        raise RigError(f"W must be (n, k) = {(len(V), len(R))} weights (a row per vertex, a column per "
                       f"joint), got {W.shape}.", "Rig the model again after changing its mesh or skeleton.")
    return V, W, R, t


def lbs(V, W, R, t):
    """Linear blend skinning.

    Parameters
    ----------
    V : (n, 3) float64
        Rest vertices.
    W : (n, k) float64
        Weights (rows summing to one); dense or scipy sparse.
    R : (k, 3, 3) float64
    t : (k, 3) float64
        Joint transforms from :func:`forward_kinematics`.

    Returns
    -------
    U : (n, 3) float64
        Posed vertices; ``V`` exactly when every ``R`` is the identity and ``t = 0``.
    """
    V, W, R, t = _skinning_inputs(V, W, R, t)
    k = len(R)
    A = (W @ (R - np.eye(3)).reshape(k, 9)).reshape(-1, 3, 3)
    return V + np.einsum("nij,nj->ni", A, V) + W @ t


def _quat_mul(a, b):
    av, aw = a[..., :3], a[..., 3:]
    bv, bw = b[..., :3], b[..., 3:]
    return np.concatenate([aw * bv + bw * av + np.cross(av, bv),
                           aw * bw - np.sum(av * bv, axis=-1, keepdims=True)], axis=-1)


def dual_quaternions(R, t):
    """Unit dual quaternions ``(real, dual)``, each (k, 4) ``(x, y, z, w)``, of rigid maps."""
    R = np.asarray(R, dtype=float)
    k = len(R)
    qr = Rotation.from_matrix(R).as_quat()
    ident = np.all(R == np.eye(3), axis=(1, 2))
    qr[ident] = (0.0, 0.0, 0.0, 1.0)
    tq = np.concatenate([np.asarray(t, dtype=float), np.zeros((k, 1))], axis=1)
    qd = 0.5 * _quat_mul(tq, qr)
    return qr, qd


def dqs(V, W, R, t):
    """Dual-quaternion skinning (Kavan et al., "Skinning with dual quaternions").

    Each joint's dual quaternion is flipped, per vertex, to the hemisphere of
    the vertex's most influential joint before blending (antipodality: ``q``
    and ``-q`` are the same rotation, and blending across them would take the
    long way round).

    Parameters
    ----------
    V : (n, 3) float64
    W : (n, k) float64
    R : (k, 3, 3) float64
    t : (k, 3) float64

    Returns
    -------
    U : (n, 3) float64
        Posed vertices; ``V`` exactly in the rest pose.
    """
    V, W, R, t = _skinning_inputs(V, W, R, t)
    qr, qd = dual_quaternions(R, t)
    pivot = np.argmax(W, axis=1)
    signs = np.where(qr @ qr.T >= 0, 1.0, -1.0)[pivot]  # (n, k)
    Ws = W * signs
    br = Ws @ qr
    bd = Ws @ qd
    norm = np.linalg.norm(br, axis=1, keepdims=True)
    norm[norm == 0] = 1.0  # a vertex without weights stays where it is
    br = br / norm
    bd = bd / norm
    r, w = br[:, :3], br[:, 3:]
    dv, dw = bd[:, :3], bd[:, 3:]
    rot_disp = 2.0 * np.cross(r, np.cross(r, V) + w * V)
    trans = 2.0 * (w * dv - dw * r + np.cross(r, dv))
    return V + rot_disp + trans
