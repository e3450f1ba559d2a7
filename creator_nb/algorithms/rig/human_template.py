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

Beyond the paper, :func:`refine_on_mask` moves the inferred
elbows and knees onto the limb's medial axis in the drawing's mask (the skeleton of the
mask, skimage's ``skeletonize``): the elbow goes where the shoulder-to-hand
path along the medial axis bends most, so a bent arm's elbow sits on the bend
rather than on the straight line from shoulder to hand.

The rules can put an inferred joint outside the figure (the head's top above a
round head, a hip beside a narrow body): :func:`pull_inside` moves such a joint
back along its bone to just inside the outline (or, when the bone leaves the
figure at once, to the nearest point well inside it), unless the joint is
outside because a placed joint it follows is (MagicToon lets joints be placed
outside the model, the feet of a tree); then it is left and reported.

"left" is the character's own left: for a figure facing the viewer it is on
the viewer's right.
"""
from __future__ import annotations

import numpy as np

from creator_nb.errors import RigError

__all__ = ["PLACED", "JOINTS", "PARENTS", "RULES", "template_joints", "refine_on_mask",
           "limb_path", "limb_router", "LIMB_JOINTS", "BEND_TOLERANCE", "pull_inside", "rule_sources", "INSIDE_MARGIN"]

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

#: How far inside the outline (pixels) a joint pulled back into the figure lands.
INSIDE_MARGIN = 2.0
#: The inferred joints :func:`refine_on_mask` puts on the limbs' medial axis.
LIMB_JOINTS = ("left_knee", "left_elbow", "right_knee", "right_elbow")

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
    missing = [n for n in PLACED if n not in placed]
    if missing:
        raise RigError(f"The template needs all nine joints; {', '.join(missing)} missing.",
                       "Place every joint of the list on the model.")
    pos = {}
    for k, v in placed.items():
        try:
            p = np.asarray(v, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            p = np.array([np.nan])
        if p.size not in (2, 3) or not np.isfinite(p).all():
            raise RigError(f"Joint {k!r} is at {str(v)[:40]}: not a finite point.", "Place it on the model.")
        pos[k] = np.r_[p, 0.0] if p.size == 2 else p
    spine = float(np.linalg.norm(pos["neck"] - pos["pelvis"]))
    spread = float(np.ptp(np.stack([pos[n] for n in PLACED]), axis=0).max())
    if spread == 0.0:
        raise RigError("All nine joints are at one point.", "Place each joint where that part of the body is.")
    if spine <= 1e-6 * spread:
        raise RigError("The neck and the pelvis are at the same point, so the body has no up.",
                       "Place the neck at the top of the torso and the pelvis at its bottom.")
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


def limb_path(cost, start_xy, end_xy, mcp=None):
    """Cheapest 8-connected pixel path (x, y) between two points over a cost image.

    Parameters
    ----------
    cost : (h, w) float64
        Positive cost per pixel.
    start_xy, end_xy : (2,) float64
        Pixel points ``(x, y)``; rounded and clipped into the image.
    mcp : skimage.graph.MCP_Geometric, optional
        Made for ``cost`` (:func:`limb_router`): several paths over one image
        then share its setup (the same paths as without it).

    Returns
    -------
    path : (p, 2) float64
        Pixel centres ``(x, y)`` from the start to the end.
    """
    h, w = cost.shape

    def rc(p):
        return (int(np.clip(round(p[1]), 0, h - 1)), int(np.clip(round(p[0]), 0, w - 1)))

    if mcp is None:
        mcp = limb_router(cost)
    start, end = rc(start_xy), rc(end_xy)
    mcp.find_costs([start], [end])   # stops once the end is reached (as route_through_array)
    path = np.asarray(mcp.traceback(end), dtype=float)
    return path[:, ::-1]  # (x, y)


def limb_router(cost):
    """The minimum-cost-path solver of :func:`limb_path` for one cost image (8-connected, geometric)."""
    from skimage.graph import MCP_Geometric

    return MCP_Geometric(cost, fully_connected=True)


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


def refine_on_mask(J, mask, joints=None):
    """Move the inferred elbows and knees onto the limbs' medial axis.

    Parameters
    ----------
    J : (18, 3) float64
        Template joints in image pixels (x right, y down; z ignored).
    mask : (h, w) bool
        The figure's silhouette.
    joints : iterable of str, optional
        Only these of ``{left,right}_{elbow,knee}`` (default all four): each
        is one minimum-cost path over the image, and a caller that wants one
        limb's joint need not pay for the others.

    Returns
    -------
    J : (18, 3) float64
        A copy with ``*_elbow`` and ``*_knee`` moved (the hips stay at the
        pelvis' height, see :func:`template_joints`; :func:`pull_inside` moves
        one that falls outside the figure towards the pelvis).
    bent : dict of str -> bool
        Whether each elbow/knee was put on a bend (True) or at the template's
        ratio along a straight medial path (False).
    """
    J = np.array(J, dtype=float)
    mask = np.asarray(mask)
    if mask.ndim != 2 or not (mask > 0).any():
        raise RigError("The mask must be a non-empty 2-D image of the figure.",
                       "Pass the drawing's (h, w) silhouette, nonzero inside the figure.")
    want = set(LIMB_JOINTS if joints is None else joints)
    if not want:
        return J, {}
    cost, skel = _skeleton_cost(mask)
    router = limb_router(cost)   # one solver setup for every limb's path
    ix = {n: i for i, n in enumerate(JOINTS)}
    bent = {}

    def on_axis(path):
        xi = np.clip(path[:, 0].astype(int), 0, skel.shape[1] - 1)
        yi = np.clip(path[:, 1].astype(int), 0, skel.shape[0] - 1)
        return skel[yi, xi]

    for side in ("left", "right"):
        # the hip stays where the template puts it, at the pelvis' height beside it (as the annotated
        # drawings of AnimatedDrawings have it): following the foot-to-pelvis medial path instead put
        # it far below the pelvis on a figure in a skirt, where that path runs down the skirt's middle
        thigh = limb_path(cost, J[ix[f"{side}_foot"], :2], J[ix[f"{side}_hip"], :2], router) \
            if f"{side}_knee" in want else ()   # foot ... hip
        if len(thigh) >= 3:
            p, bent[f"{side}_knee"] = _bend_point(thigh[::-1], on_axis(thigh[::-1]), RULES[f"{side}_knee"][2])
            J[ix[f"{side}_knee"], :2] = p
        arm = limb_path(cost, J[ix[f"{side}_shoulder"], :2], J[ix[f"{side}_hand"], :2], router) \
            if f"{side}_elbow" in want else ()
        if len(arm) >= 3:
            p, bent[f"{side}_elbow"] = _bend_point(arm, on_axis(arm), RULES[f"{side}_elbow"][2])
            J[ix[f"{side}_elbow"], :2] = p
    return J, bent


# ---------------------------------------------------------------- inside the figure


def rule_sources(name):
    """The placed joints an inferred joint follows from (through RULES, recursively), in PLACED order."""
    if name in PLACED:
        return (name,)
    s, e = RULES[name][:2]
    found = set(rule_sources(s)) | set(rule_sources(e))
    return tuple(n for n in PLACED if n in found)


def pull_inside(J, mask, margin=INSIDE_MARGIN):
    """Move inferred joints that fall outside the figure back inside it.

    Parameters
    ----------
    J : (18, 3) float64
        Template joints in image pixels (x right, y down; z ignored), rows following ``JOINTS``.
    mask : (h, w) bool
        The figure's silhouette.
    margin : float
        Pulled joints land this many pixels inside the outline (less where the figure is thinner).

    Returns
    -------
    J : (18, 3) float64
        A copy; placed joints never move.
    report : dict of str -> tuple
        For each inferred joint that was outside: ``("pulled", pixels moved)``,
        or ``("outside", placed joints outside that it follows from)`` when it
        was left where it is (MagicToon's joints outside the model), or
        ``("outside", ())`` when there was no room inside; and for each placed
        joint outside the figure ``("placed", ())``.
    """
    from scipy.ndimage import distance_transform_edt

    J = np.array(J, dtype=float)
    mask = np.asarray(mask) > 0
    if mask.ndim != 2 or not mask.any():
        raise RigError("The mask must be a non-empty 2-D image of the figure.",
                       "Pass the drawing's (h, w) silhouette, nonzero inside the figure.")
    h, w = mask.shape
    depth = distance_transform_edt(mask)        # pixels to the outline, inside the figure

    def inside(p):
        x, y = int(round(p[0])), int(round(p[1]))
        return 0 <= x < w and 0 <= y < h and bool(mask[y, x])

    ix = {n: i for i, n in enumerate(JOINTS)}
    placed_out = {n for n in PLACED if not inside(J[ix[n]])}
    report = {n: ("placed", ()) for n in PLACED if n in placed_out}
    deep_idx = None
    for name in JOINTS:   # parents come first, so a pulled parent anchors its child
        j = ix[name]
        if name in PLACED or inside(J[j]):
            continue
        blame = tuple(n for n in rule_sources(name) if n in placed_out)
        if blame:
            report[name] = ("outside", blame)
            continue
        p = J[j, :2].copy()
        new = None
        parent = PARENTS[j]
        a = J[parent, :2] if parent >= 0 else None
        if a is not None and inside(a):
            length = float(np.linalg.norm(p - a))
            t = np.linspace(0.0, 1.0, max(int(np.ceil(2 * length)), 2) + 1)
            pts = a + t[:, None] * (p - a)
            ok = np.array([inside(q) for q in pts])
            exit_i = int(np.argmin(ok)) if not ok.all() else len(ok)
            reach = t[exit_i - 1] * length       # how far the bone stays inside from its parent
            land = max(reach - margin, 0.5 * reach)
            if land >= max(1.0, 0.25 * length):
                new = a + (p - a) * (land / length)
        if new is None:   # the bone leaves the figure at once: the nearest point well inside
            if deep_idx is None:
                room = depth >= min(margin + 1.0, float(depth.max()))
                deep_idx = distance_transform_edt(~room, return_distances=False, return_indices=True)
            x = int(np.clip(round(p[0]), 0, w - 1))
            y = int(np.clip(round(p[1]), 0, h - 1))
            yy, xx = deep_idx[0][y, x], deep_idx[1][y, x]
            new = np.array([float(xx), float(yy)])
            if a is not None and np.linalg.norm(new - a) < 1.0:
                report[name] = ("outside", ())
                continue
        report[name] = ("pulled", float(np.linalg.norm(new - p)))
        J[j, :2] = new
    return J, report
