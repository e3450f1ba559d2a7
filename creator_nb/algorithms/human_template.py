"""MagicToon's human skeleton template: 18 joints from 9 placed ones.

Feng, Xu, Bao, Shen, Wang, Chen, "MagicToon: A 2D-to-3D creative cartoon
modeling system with mobile AR" (section 4.4): the user places nine joints;
every other joint follows from two joints it depends on,

    J = J_start + r1 (J_end - J_start) + r2 |J_end - J_start| D,

evaluated recursively when those are themselves inferred. The paper gives
neither the ratios nor the directions; the values here are ours, chosen on
children's drawings (hips a quarter of the torso's length either side of the
pelvis, elbows and knees half-way along the limb, spine and chest at thirds of
the torso, the head's top as far above the head as the neck is below it).

Beyond the paper, :func:`refine_on_mask` moves the inferred elbows, knees and
hips onto the limb's medial axis in the drawing's mask (the skeleton of the
mask, skimage's ``skeletonize``): the elbow goes where the shoulder-to-hand
path along the medial axis bends most, so a bent arm's elbow sits on the bend
rather than on the straight line from shoulder to hand.

"left" is the character's own left: for a figure facing the viewer it is on
the viewer's right.
"""
from __future__ import annotations

import numpy as np

from ..errors import RigError

__all__ = ["PLACED", "JOINTS", "PARENTS", "RULES", "template_joints", "refine_on_mask",
           "limb_path", "BEND_TOLERANCE"]

#: The nine joints the user places.
PLACED = ("head", "neck", "pelvis", "left_shoulder", "right_shoulder",
          "left_hand", "right_hand", "left_foot", "right_foot")

#: The 18 joints in order, with their parents (17 bones).
_TREE = (
    ("pelvis", None), ("spine", "pelvis"), ("chest", "spine"), ("neck", "chest"),
    ("head", "neck"), ("head_top", "head"),
    ("left_shoulder", "chest"), ("left_elbow", "left_shoulder"), ("left_hand", "left_elbow"),
    ("right_shoulder", "chest"), ("right_elbow", "right_shoulder"), ("right_hand", "right_elbow"),
    ("left_hip", "pelvis"), ("left_knee", "left_hip"), ("left_foot", "left_knee"),
    ("right_hip", "pelvis"), ("right_knee", "right_hip"), ("right_foot", "right_knee"),
)
JOINTS = tuple(n for n, _ in _TREE)
PARENTS = np.array([-1 if p is None else JOINTS.index(p) for _, p in _TREE], dtype=np.int64)

#: (J_start, J_end, r1, r2, D) for each inferred joint; D names a body direction.
RULES = {
    "spine": ("pelvis", "neck", 1 / 3, 0.0, None),
    "chest": ("pelvis", "neck", 2 / 3, 0.0, None),
    "head_top": ("neck", "head", 2.0, 0.0, None),
    "left_elbow": ("left_shoulder", "left_hand", 0.5, 0.0, None),
    "right_elbow": ("right_shoulder", "right_hand", 0.5, 0.0, None),
    "left_hip": ("pelvis", "neck", 0.0, 0.25, "left"),
    "right_hip": ("pelvis", "neck", 0.0, 0.25, "right"),
    "left_knee": ("left_hip", "left_foot", 0.5, 0.0, None),
    "right_knee": ("right_hip", "right_foot", 0.5, 0.0, None),
}

#: A limb counts as bent when its medial path strays further than this fraction
#: of the start-to-end distance from the straight line.
BEND_TOLERANCE = 0.06


def _body_left(pos):
    """Unit vector towards the character's left, perpendicular to the spine."""
    up = pos["neck"] - pos["pelvis"]
    up_n = up / (np.linalg.norm(up) or 1.0)
    lat = pos["left_shoulder"] - pos["right_shoulder"]
    lat = lat - (lat @ up_n) * up_n
    if np.linalg.norm(lat) < 1e-9 * (np.linalg.norm(up) or 1.0):
        lat = np.array([up_n[1], -up_n[0], 0.0]) if abs(up_n[2]) < 0.9 else np.array([1.0, 0, 0])
    return lat / np.linalg.norm(lat)


def template_joints(placed):
    """All 18 joint positions from the 9 placed ones by MagicToon's rule.

    Parameters
    ----------
    placed : dict of str -> (3,) float64
        The nine ``PLACED`` joints.

    Returns
    -------
    J : (18, 3) float64
        Rows follow ``JOINTS``.
    """
    pos = {k: np.asarray(v, dtype=float) for k, v in placed.items()}
    left = _body_left(pos)
    dirs = {"left": left, "right": -left, None: np.zeros(3)}

    def get(name, stack=()):
        if name in pos:
            return pos[name]
        if name in stack:  # pragma: no cover - the table has no cycles
            raise RigError(f"The template's rule for {name!r} depends on itself.")
        s, e, r1, r2, d = RULES[name]
        Js, Je = get(s, stack + (name,)), get(e, stack + (name,))
        pos[name] = Js + r1 * (Je - Js) + r2 * np.linalg.norm(Je - Js) * dirs[d]
        return pos[name]

    return np.stack([get(n) for n in JOINTS])


# ---------------------------------------------------------------- medial axis


def _skeleton_cost(mask):
    from skimage.morphology import skeletonize

    mask = np.asarray(mask) > 0
    skel = skeletonize(mask)
    # cheap along the medial axis, dearer across the shape, dearest outside it
    return np.where(skel, 1.0, np.where(mask, 25.0, 400.0)), skel


def limb_path(cost, start_xy, end_xy):
    """Cheapest 8-connected pixel path (x, y) between two points over a cost image."""
    from skimage.graph import route_through_array

    h, w = cost.shape

    def rc(p):
        return (int(np.clip(round(p[1]), 0, h - 1)), int(np.clip(round(p[0]), 0, w - 1)))

    path, _ = route_through_array(cost, rc(start_xy), rc(end_xy), fully_connected=True, geometric=True)
    path = np.asarray(path, dtype=float)
    return path[:, ::-1]  # (x, y)


def _bend_point(path, on_axis, ratio, tol=BEND_TOLERANCE, window=0.2):
    """The point of a limb path where it bends most, or at ``ratio`` of its length if straight.

    Only the medial-axis pixels within ``window`` (a fraction of the path's
    length) of the template's ratio are candidates, so the short hops from a
    placed joint onto the medial axis never count as the bend.
    """
    a, b = path[0], path[-1]
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = s[-1] if s[-1] > 0 else 1.0
    axis_idx = np.flatnonzero(on_axis)
    if axis_idx.size >= 2:  # measure the bend against the limb's medial ends
        a, b = path[axis_idx[0]], path[axis_idx[-1]]
    chord = b - a
    L = np.linalg.norm(chord)
    inner = (np.abs(s / total - ratio) <= window) & on_axis
    if L > 0 and inner.any():
        nrm = np.array([-chord[1], chord[0]]) / L
        dev = np.abs((path - a) @ nrm)
        dev[~inner] = -1.0
        i = int(np.argmax(dev))
        if dev[i] > tol * L:
            return path[i], True
    t = ratio * total
    i = int(np.clip(np.searchsorted(s, t), 1, len(s) - 1))
    f = (t - s[i - 1]) / max(s[i] - s[i - 1], 1e-12)
    return path[i - 1] + f * (path[i] - path[i - 1]), False


def refine_on_mask(J, mask):
    """Move the inferred elbows, knees and hips onto the limbs' medial axis.

    Parameters
    ----------
    J : (18, 3) float64
        Template joints in image pixels (x right, y down; z ignored).
    mask : (h, w) bool
        The figure's silhouette.

    Returns
    -------
    J : (18, 3) float64
        A copy with ``*_elbow``, ``*_knee`` and ``*_hip`` moved.
    bent : dict of str -> bool
        Whether each elbow/knee was put on a bend (True) or at the template's
        ratio along a straight medial path (False).
    """
    J = np.array(J, dtype=float)
    mask = np.asarray(mask)
    if mask.ndim != 2 or not (mask > 0).any():
        raise RigError("The mask must be a non-empty 2-D image of the figure.",
                       "Pass the drawing's (h, w) silhouette, nonzero inside the figure.")
    cost, skel = _skeleton_cost(mask)
    ix = {n: i for i, n in enumerate(JOINTS)}
    bent = {}

    def on_axis(path):
        xi = np.clip(path[:, 0].astype(int), 0, skel.shape[1] - 1)
        yi = np.clip(path[:, 1].astype(int), 0, skel.shape[0] - 1)
        return skel[yi, xi]

    for side in ("left", "right"):
        # hip: where the foot-to-pelvis medial path passes closest to the template's hip
        leg = limb_path(cost, J[ix[f"{side}_foot"], :2], J[ix["pelvis"], :2])
        hip_guess = J[ix[f"{side}_hip"], :2]
        near = np.argmin(np.linalg.norm(leg - hip_guess, axis=1))
        J[ix[f"{side}_hip"], :2] = leg[near]
        thigh = leg[: near + 1]  # foot ... hip
        if len(thigh) >= 3:
            p, bent[f"{side}_knee"] = _bend_point(thigh[::-1], on_axis(thigh[::-1]), RULES[f"{side}_knee"][2])
            J[ix[f"{side}_knee"], :2] = p
        arm = limb_path(cost, J[ix[f"{side}_shoulder"], :2], J[ix[f"{side}_hand"], :2])
        if len(arm) >= 3:
            p, bent[f"{side}_elbow"] = _bend_point(arm, on_axis(arm), RULES[f"{side}_elbow"][2])
            J[ix[f"{side}_elbow"], :2] = p
    return J, bent
