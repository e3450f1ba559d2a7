"""Built-in character motions: jump, run, walk and wave, made procedurally.

MagicToon (Feng et al., *MagicToon: A 2D-to-3D creative cartoon modeling
system with mobile AR*, Sec. 4.4, Fig. 9) rigs a drawing with its human
template and plays predefined motions such as jumping and running. These are
generated here from a few sinusoids per joint (no captured data is shipped),
as local joint rotations in the rest pose's axes (x right, y up, z towards the
viewer, the character facing +z), so they fit any skeleton that uses the human
template's joint names (or AnimatedDrawings' ``hip``/``torso`` names); joints a
motion does not move stay at rest. Root motion is scaled by the skeleton's leg
length, so a small drawing jumps as high, relative to its size, as a large one.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from creator_nb.constants import FPS
from creator_nb.model.clip import Clip
from creator_nb.errors import AnimationError
from creator_nb.pipelines.animate.retarget import TARGET_ALIASES
from creator_nb.model.skeleton import Skeleton

__all__ = ["MOTIONS", "builtin_motion", "default_human", "stick_figure", "tube_model", "four_legged",
           "FOUR_LEGGED_CMU", "retarget_yaml"]

#: Where :func:`default_human` places the template's nine joints (a 2-unit figure, feet at y=0).
_PLACED = {"head": (0, 1.85, 0), "neck": (0, 1.62, 0), "pelvis": (0, 1.0, 0),
           "left_shoulder": (0.22, 1.55, 0), "right_shoulder": (-0.22, 1.55, 0),
           "left_hand": (0.46, 1.02, 0), "right_hand": (-0.46, 1.02, 0),
           "left_foot": (0.16, 0.04, 0), "right_foot": (-0.16, 0.04, 0)}


def default_human(height=2.0) -> Skeleton:
    """MagicToon's human template standing ``height`` tall, feet at y=0.

    Built by :func:`creator_nb.human_skeleton` from nine placed joints; arms
    hang slightly away from the body; the character faces +z, its left at +x.
    """
    from creator_nb.pipelines.rig.rigging import human_skeleton
    placed = {k: tuple(np.asarray(v, float) * height / 2.0) for k, v in _PLACED.items()}
    return human_skeleton(placed)


def _canon(name):
    low = name.lower()
    return TARGET_ALIASES.get(low, low)


def _leg_length(skel, idx):
    for side in ("left", "right"):
        try:
            a, b, c = idx[f"{side}_hip"], idx[f"{side}_knee"], idx[f"{side}_foot"]
        except KeyError:
            continue
        J = skel.J
        return float(np.linalg.norm(J[b] - J[a]) + np.linalg.norm(J[c] - J[b]))
    return float(np.ptp(skel.J[:, 1])) * 0.5 or 1.0


def _eul(x=0.0, y=0.0, z=0.0):
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


def _jump(ph):
    """ph in [0, 1): crouch, push off, fly, land, recover (MagicToon Fig. 9, top)."""
    crouch = np.exp(-((ph - 0.18) / 0.09) ** 2) + 0.8 * np.exp(-((ph - 0.8) / 0.08) ** 2)
    air = np.clip(np.sin(np.pi * (ph - 0.3) / 0.42), 0, None) * ((ph > 0.3) & (ph < 0.72))
    arms = np.clip(np.sin(np.pi * (ph - 0.22) / 0.55), 0, None) * ((ph > 0.22) & (ph < 0.77))
    d = np.deg2rad
    rot = {
        "left_hip": _eul(x=-d(70) * crouch), "right_hip": _eul(x=-d(70) * crouch),
        "left_knee": _eul(x=d(120) * crouch), "right_knee": _eul(x=d(120) * crouch),
        "left_foot": _eul(x=-d(45) * crouch), "right_foot": _eul(x=-d(45) * crouch),
        "spine": _eul(x=d(20) * crouch), "chest": _eul(x=d(10) * crouch),
        "left_shoulder": _eul(x=-d(40) * crouch, z=d(150) * arms),
        "right_shoulder": _eul(x=-d(40) * crouch, z=-d(150) * arms),
    }
    root_y = 0.6 * air - 0.35 * crouch
    return rot, _eul(y=root_y)


def _cycle(ph, stride_deg, knee_deg, arm_deg, elbow_deg, bounce, lean_deg):
    s = np.sin(2 * np.pi * ph)
    d = np.deg2rad
    knee_l = np.clip(np.sin(2 * np.pi * ph + np.pi / 2), 0, None)
    knee_r = np.clip(np.sin(2 * np.pi * ph - np.pi / 2), 0, None)
    rot = {
        "left_hip": _eul(x=-d(stride_deg) * s), "right_hip": _eul(x=d(stride_deg) * s),
        "left_knee": _eul(x=d(knee_deg) * knee_l), "right_knee": _eul(x=d(knee_deg) * knee_r),
        "left_shoulder": _eul(x=d(arm_deg) * s), "right_shoulder": _eul(x=-d(arm_deg) * s),
        "left_elbow": _eul(x=-d(elbow_deg) * np.ones_like(ph)),
        "right_elbow": _eul(x=-d(elbow_deg) * np.ones_like(ph)),
        "spine": _eul(x=d(lean_deg) * np.ones_like(ph), y=d(6) * s),
        "chest": _eul(y=-d(8) * s),
    }
    root = _eul(y=bounce * np.abs(np.cos(2 * np.pi * ph)) - bounce)
    return rot, root


def _run(ph):
    return _cycle(ph, 45, 100, 50, 80, 0.08, 12)


def _walk(ph):
    return _cycle(ph, 25, 45, 25, 15, 0.03, 3)


def _wave(ph):
    d = np.deg2rad
    w = np.sin(2 * np.pi * 2 * ph)
    rot = {"right_shoulder": _eul(z=-d(130) * np.ones_like(ph)),
           "right_elbow": _eul(z=-d(25) - d(30) * w),
           "head": _eul(z=d(8) * np.sin(2 * np.pi * ph)),
           "chest": _eul(z=d(4) * np.sin(2 * np.pi * ph))}
    return rot, _eul(y=np.zeros_like(ph))


#: name -> (generator, duration in seconds, loop)
MOTIONS = {"jump": (_jump, 1.5, True), "run": (_run, 0.7, True), "walk": (_walk, 1.1, True),
           "wave": (_wave, 2.0, True)}


def builtin_motion(name, skeleton=None, fps=FPS, duration=None, model=None) -> Clip:
    """A built-in motion as a clip for ``skeleton`` (default: :func:`default_human`).

    Parameters
    ----------
    name : {'jump', 'run', 'walk', 'wave'}
    skeleton : Skeleton, optional
        Joints named as the human template (``left_knee``...) or as
        AnimatedDrawings (``hip``, ``torso``...); others stay still.
    fps : float
    duration : float, optional
        Seconds of one cycle (each motion has its own default).
    model : Model, optional
        The rigged model the clip is for: its skeleton (unless ``skeleton`` is
        given), and the clip is bound to it (:meth:`Clip.aim_at`). Without it the
        clip is bound when it is added to a scene (see :mod:`creator_nb.model.binding`).

    Returns
    -------
    Clip
        One key per frame, looping.
    """
    if model is not None and skeleton is None:
        if model.skeleton is None:
            raise AnimationError(f"model {model.name!r} has no rig for {name!r} to move.",
                                 "Rig the model first (the Rig tab, or creator_nb.rig_model).")
        skeleton = model.skeleton
    if name not in MOTIONS:
        raise AnimationError(f"there is no built-in motion {name!r}.",
                             f"Choose one of: {', '.join(MOTIONS)}.")
    skel = default_human() if skeleton is None else skeleton
    gen, dur, loop = MOTIONS[name]
    dur = float(duration or dur)
    idx = {}
    for i, n in enumerate(skel.names):
        c = _canon(n)
        if c and c not in idx:
            idx[c] = i
    if not any(n in idx for n in ("left_hip", "right_hip", "left_shoulder", "right_shoulder")):
        raise AnimationError(f"the skeleton has none of the human template's limbs, so {name!r} "
                             "cannot move it.", "Rig the model with creator_nb.human_skeleton.")
    n = max(int(round(dur * fps)), 2) + 1
    dur = (n - 1) / fps                     # whole frames, so the loop closes on a key
    t = np.arange(n) / fps
    ph = t / dur
    rot, root = gen(ph)
    if loop:  # remove any drift so the last frame is the first (a seamless loop)
        rot = {j: e - (e[-1] - e[0]) * ph[:, None] for j, e in rot.items()}
        root = root - (root[-1] - root[0]) * ph[:, None]
    q = np.zeros((n, skel.k, 4))
    q[..., 3] = 1.0
    for joint, e in rot.items():
        if joint in idx:
            q[:, idx[joint]] = Rotation.from_euler("xyz", e).as_quat()
    root_t = root * _leg_length(skel, idx)
    clip = Clip(name=name, fps=fps, loop=loop, duration=dur)
    clip.set_keys(t, q, root_t, list(skel.names))
    return clip if model is None else clip.aim_at(model)


def stick_figure(height=2.0, detail=8, name="figure"):
    """A rigged model to try motions on: a tube around every bone of :func:`default_human`.

    Parameters
    ----------
    height : float
    detail : int
        Sections around and along each tube; the vertex count grows as
        ``17 * detail**2`` roughly (8 -> ~1k, 24 -> ~10k, 54 -> ~50k).
    name : str

    Returns
    -------
    Model
        With ``skeleton``, weights ``W`` (a smooth falloff from each vertex's
        bone to the bones it meets at a joint, carried by the bone's parent
        joint) and the rest pose.
    """
    return tube_model(default_human(height), radius=0.045 * height, detail=detail, name=name)


def tube_model(skel, radius, detail=8, name="figure"):
    """A rigged model of a tube around every bone of ``skel`` (see :func:`stick_figure`).

    Parameters
    ----------
    skel : Skeleton
    radius : float
        The tubes' radius.
    detail : int
    name : str

    Returns
    -------
    Model
        With ``skeleton``, smooth weights ``W (n, k)`` carried by each bone's parent joint (a vertex is
        weighted by its tube's bone and the bones that meet it at a joint), the rest pose.
    """
    from creator_nb.model.scene import Model
    from creator_nb.model.skeleton import Pose

    J = skel.J
    bones = skel.bones()
    r = float(radius)
    rings = around = max(int(detail), 3)
    Vs, Fs, off = [], [], 0
    ang = np.linspace(0, 2 * np.pi, around, endpoint=False)
    j = np.arange(around)
    for p, c in bones:
        a, b = J[p], J[c]
        axis = (b - a) / np.linalg.norm(b - a)
        helper = np.array([0, 0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0, 0])
        u = np.cross(axis, helper)
        u /= np.linalg.norm(u)
        v = np.cross(axis, u)
        s = np.linspace(0, 1, rings)
        ring = r * (np.cos(ang)[:, None] * u + np.sin(ang)[:, None] * v)
        pts = (a + s[:, None, None] * (b - a) + ring[None]).reshape(-1, 3)
        i = np.arange(rings - 1)[:, None] * around
        q00, q01 = i + j[None], i + (j[None] + 1) % around
        q10, q11 = q00 + around, q01 + around
        quads = np.stack([q00, q10, q11, q01], -1).reshape(-1, 4)
        tri = np.concatenate([quads[:, [0, 2, 1]], quads[:, [0, 3, 2]]])
        c0, c1 = len(pts), len(pts) + 1
        pts = np.vstack([pts, a, b])
        last = (rings - 1) * around
        fan0 = np.column_stack([np.full(around, c0), (j + 1) % around, j])
        fan1 = np.column_stack([np.full(around, c1), last + j, last + (j + 1) % around])
        Vs.append(pts)
        Fs.append(np.vstack([tri, fan0, fan1]) + off)
        off += len(pts)
    V, F = np.vstack(Vs), np.vstack(Fs).astype(np.int64)
    tube = np.repeat(np.arange(len(bones)), [len(x) for x in Vs])       # the bone each vertex's tube is around
    # weights: a Gaussian of the distance to the tube's own bone and the bones it meets at a joint, carried
    # by the bone's parent joint. Every bone's Gaussian on every vertex let a hand hanging beside a thigh
    # lend the thigh the forearm's weight (the thigh bulged when the arm moved); a limb's tubes now blend
    # only where the bones meet.
    a, b = J[bones[:, 0]], J[bones[:, 1]]
    ab = b - a
    t = np.clip(np.einsum("nbk,bk->nb", V[:, None] - a[None], ab) / np.einsum("bk,bk->b", ab, ab), 0, 1)
    d = np.linalg.norm(V[:, None] - (a[None] + t[..., None] * ab[None]), axis=2)
    meet = (bones[:, None, :, None] == bones[None, :, None, :]).any(axis=(2, 3))    # (b, b): share a joint
    wb = np.where(meet[tube], np.exp(-(d / (1.5 * r)) ** 2) + 1e-12, 0.0)
    W = np.zeros((len(V), skel.k))
    np.add.at(W.T, bones[:, 0], wb.T)
    W /= W.sum(axis=1, keepdims=True)
    m = Model(name=name)
    UV = (V[:, :2] - V[:, :2].min(0)) / np.ptp(V[:, :2], axis=0)
    m.set_geometry(V, F, UV, W)
    with m.hold_trait_notifications():
        m.skeleton = skel
        m.pose = Pose.identity(skel)
    return m


#: A four-legged figure's joints (x: its left, y: up, z: forward; 2 units nose to tail), AnimatedDrawings-style names.
_FOUR_LEGGED = [
    ("hip", -1, (0.0, 1.0, -0.6)), ("torso", 0, (0.0, 1.05, 0.5)), ("neck", 1, (0.0, 1.35, 0.8)),
    ("head", 2, (0.0, 1.5, 1.05)), ("tail", 0, (0.0, 1.15, -1.0)),
    ("left_front_shoulder", 1, (0.25, 1.0, 0.5)), ("left_front_knee", 5, (0.27, 0.55, 0.52)),
    ("left_front_paw", 6, (0.27, 0.05, 0.55)),
    ("right_front_shoulder", 1, (-0.25, 1.0, 0.5)), ("right_front_knee", 8, (-0.27, 0.55, 0.52)),
    ("right_front_paw", 9, (-0.27, 0.05, 0.55)),
    ("left_back_hip", 0, (0.25, 0.95, -0.6)), ("left_back_knee", 11, (0.27, 0.5, -0.55)),
    ("left_back_paw", 12, (0.27, 0.05, -0.62)),
    ("right_back_hip", 0, (-0.25, 0.95, -0.6)), ("right_back_knee", 14, (-0.27, 0.5, -0.55)),
    ("right_back_paw", 15, (-0.27, 0.05, -0.62)),
]

#: An AnimatedDrawings retarget mapping that lets a human (CMU-named) motion drive :func:`four_legged`:
#: the front legs follow the arms, the back legs the legs, the neck the head (the back stays level).
FOUR_LEGGED_CMU = {
    "left_front_knee": ("LeftShoulder", "LeftElbow"), "left_front_paw": ("LeftElbow", "LeftWrist"),
    "right_front_knee": ("RightShoulder", "RightElbow"), "right_front_paw": ("RightElbow", "RightWrist"),
    "left_back_knee": ("LeftHip", "LeftKnee"), "left_back_paw": ("LeftKnee", "LeftAnkle"),
    "right_back_knee": ("RightHip", "RightKnee"), "right_back_paw": ("RightKnee", "RightAnkle"),
}


def four_legged(length=2.0, detail=8, name="animal"):
    """A rigged four-legged figure (a character that is not a person), tubes around its bones.

    Parameters
    ----------
    length : float
        Nose to tail.
    detail : int
    name : str

    Returns
    -------
    Model
        Joints named as :data:`FOUR_LEGGED_CMU` expects (``hip``, ``torso``, ``left_front_knee``...).
    """
    names = [n for n, _, _ in _FOUR_LEGGED]
    P = np.array([p for _, p, _ in _FOUR_LEGGED])
    J = np.array([x for _, _, x in _FOUR_LEGGED], float) * (length / 2.0)
    return tube_model(Skeleton(J, P, names=names), radius=0.05 * length, detail=detail, name=name)


def retarget_yaml(mapping) -> str:
    """An AnimatedDrawings retarget file's text for ``{char joint: (bvh joint, bvh joint)}`` pairs."""
    lines = ["char_joint_bvh_joints_mapping:"]
    for k, (a, b) in mapping.items():
        lines += [f"  {k}: !!python/tuple", f"  - {a}", f"  - {b}"]
    return "\n".join(lines) + "\n"
