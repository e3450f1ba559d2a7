"""Retargeting motions (BVH) onto other skeletons: the human template, AnimatedDrawings rigs, any rig.

A target joint ``c`` with parent ``p`` is *driven* by a pair of source joints
``(a, b)``: the bone ``p -> c`` points, in every frame, the way ``a -> b`` points
in the source. This is AnimatedDrawings' retarget format (Smith et al., *A
method for animating children's drawings of the human figure*), whose
``char_joint_bvh_joints_mapping`` lists exactly these pairs; a plain name map
``{target joint: source joint}`` becomes pairs through the target's parents.
Built-in maps cover CMU names (Hips, LeftHip, LeftKnee, LeftAnkle, LeftShoulder,
LeftElbow, LeftWrist...) and Mixamo / Rokoko names (Hips, Spine, LeftArm,
LeftForeArm, LeftHand, LeftUpLeg, LeftLeg, LeftFoot...).

Each driving joint's world rotation is the source joint's world rotation
corrected once for the difference between the two rest poses, then turned
(shortest arc) so its bones point exactly where the source's do; only rotations
are transferred, so the target keeps its own bone lengths. The root's
translation is the source root's motion from the first frame, scaled by the
ratio of the skeletons' sizes.

Skeletons are in world axes: y up, the character facing +z (its left at +x).
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from creator_nb.constants import TINY, ZERO_NORM
from creator_nb.model.clip import Clip
from creator_nb.errors import AnimationError, MotionFileError
from creator_nb.model.motion import Motion

__all__ = ["retarget", "bone_map", "read_retarget_config", "parse_retarget_config", "detect_family",
           "FAMILIES", "FAMILY_LABELS", "TARGET_ALIASES", "missing_joints", "family_names"]

#: Built-in source skeleton families: canonical joint -> candidate source names.
FAMILIES = {
    "cmu": {
        "pelvis": ["Hips"], "spine": ["lowerback", "LowerBack"], "chest": ["Chest2", "Chest", "Spine1"],
        "neck": ["Neck", "lowerneck"], "head": ["Head"],
        "left_shoulder": ["LeftShoulder"], "left_elbow": ["LeftElbow"], "left_hand": ["LeftWrist"],
        "right_shoulder": ["RightShoulder"], "right_elbow": ["RightElbow"], "right_hand": ["RightWrist"],
        "left_hip": ["LeftHip"], "left_knee": ["LeftKnee"], "left_foot": ["LeftAnkle"],
        "left_toe": ["LeftToe"],
        "right_hip": ["RightHip"], "right_knee": ["RightKnee"], "right_foot": ["RightAnkle"],
        "right_toe": ["RightToe"],
    },
    "mixamo": {  # Mixamo and Rokoko share these names (Mixamo prefixes them with "mixamorig:")
        "pelvis": ["Hips"], "spine": ["Spine"], "chest": ["Spine2", "Spine1", "Chest"],
        "neck": ["Neck"], "head": ["Head"],
        "left_shoulder": ["LeftArm"], "left_elbow": ["LeftForeArm"], "left_hand": ["LeftHand"],
        "right_shoulder": ["RightArm"], "right_elbow": ["RightForeArm"], "right_hand": ["RightHand"],
        "left_hip": ["LeftUpLeg", "LeftThigh"], "left_knee": ["LeftLeg", "LeftShin"],
        "left_foot": ["LeftFoot"], "left_toe": ["LeftToeBase", "LeftToe"],
        "right_hip": ["RightUpLeg", "RightThigh"], "right_knee": ["RightLeg", "RightShin"],
        "right_foot": ["RightFoot"], "right_toe": ["RightToeBase", "RightToe"],
    },
    # AnimatedDrawings' character joint names (char_cfg.yaml), which a BVH made from such a rig (or
    # from the human template) uses
    "animated_drawings": {
        "pelvis": ["hip", "pelvis"], "spine": ["spine"], "chest": ["torso", "chest"], "neck": ["neck"],
        "head": ["head"],
        "left_shoulder": ["left_shoulder"], "left_elbow": ["left_elbow"], "left_hand": ["left_hand"],
        "right_shoulder": ["right_shoulder"], "right_elbow": ["right_elbow"], "right_hand": ["right_hand"],
        "left_hip": ["left_hip"], "left_knee": ["left_knee"], "left_foot": ["left_foot"],
        "right_hip": ["right_hip"], "right_knee": ["right_knee"], "right_foot": ["right_foot"],
    },
}

#: What the status line calls each family.
FAMILY_LABELS = {"cmu": "CMU", "mixamo": "Mixamo/Rokoko", "animated_drawings": "AnimatedDrawings"}

#: Target joint names that mean a canonical joint (AnimatedDrawings' char_cfg names and common variants).
TARGET_ALIASES = {
    "hip": "pelvis", "hips": "pelvis", "root": "pelvis", "torso": "chest", "spine1": "chest",
    "spine2": "chest", "upper_spine": "chest", "lower_spine": "spine", "waist": "spine",
    "left_wrist": "left_hand", "right_wrist": "right_hand",
    "left_ankle": "left_foot", "right_ankle": "right_foot",
    "left_thigh": "left_hip", "right_thigh": "right_hip",
}


def _strip(name: str) -> str:
    return name.split(":")[-1].split("|")[-1]


def detect_family(names):
    """The built-in family whose names a source skeleton uses best (None if none fits)."""
    have = {_strip(n).lower() for n in names}
    best, score = None, 0
    for fam, canon in FAMILIES.items():
        s = sum(any(c.lower() in have for c in cands) for cands in canon.values())
        if s > score:
            best, score = fam, s
    return best if score >= 6 else None


def family_names(family) -> dict:
    """``{human template joint: the family's name for it}`` (the first of the family's candidates)."""
    if family not in FAMILIES:
        raise AnimationError(f"there is no joint naming {family!r}.", f"Use one of: {', '.join(FAMILIES)}.")
    return {canon: cands[0] for canon, cands in FAMILIES[family].items()}


def missing_joints(names) -> str:
    """What the nearest built-in family misses among a motion's joint ``names`` (for a message)."""
    have = {_strip(n).lower() for n in names}
    best, lacks = None, None
    for fam, canon in FAMILIES.items():
        miss = [cands[0] for cands in canon.values() if not any(c.lower() in have for c in cands)]
        if lacks is None or len(miss) < len(lacks):
            best, lacks = fam, miss
    return (f"nearest is {FAMILY_LABELS[best]} naming, but the motion has no joint "
            + ", ".join(lacks) + ".")


def read_retarget_config(path) -> dict:
    """AnimatedDrawings' retarget config: ``{char joint: (bvh joint from, bvh joint to)}``.

    Reads ``char_joint_bvh_joints_mapping`` (tuples tagged ``!!python/tuple``
    are read as pairs, without executing anything). See :func:`parse_retarget_config`.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise MotionFileError(f"cannot read {path}: {exc.strerror or exc}.") from None
    except UnicodeDecodeError:
        raise MotionFileError(f"{path.name} is not a text file.",
                              "Use an AnimatedDrawings retarget config (e.g. cmu1_pfp.yaml).") from None
    return parse_retarget_config(text, path.name)


def parse_retarget_config(text: str, name: str = "retarget file") -> dict:
    """The ``{char joint: (bvh joint from, bvh joint to)}`` pairs of an AnimatedDrawings retarget config's text.

    Parameters
    ----------
    text : str
        YAML with a ``char_joint_bvh_joints_mapping`` (e.g. an upload's content).
    name : str
        What messages call the file.
    """
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    Loader.add_constructor("tag:yaml.org,2002:python/tuple",
                           lambda loader, node: tuple(loader.construct_sequence(node)))
    try:
        doc = yaml.load(text, Loader=Loader)
    except yaml.YAMLError as exc:
        line = getattr(getattr(exc, "problem_mark", None), "line", None)
        raise MotionFileError(f"{name}" + (f", line {line + 1}" if line is not None else "")
                              + f": not valid YAML ({getattr(exc, 'problem', exc)}).") from None
    mapping = (doc or {}).get("char_joint_bvh_joints_mapping") if isinstance(doc, dict) else None
    if not isinstance(mapping, dict) or not mapping:
        raise MotionFileError(f"{name} has no 'char_joint_bvh_joints_mapping'.",
                              "Use an AnimatedDrawings retarget config (e.g. cmu1_pfp.yaml).")
    out = {}
    for k, v in mapping.items():
        if not isinstance(v, (list, tuple)) or len(v) != 2 or not all(isinstance(x, str) for x in v):
            raise MotionFileError(f"{name}: joint {k!r} maps to {v!r}, not a pair of BVH joints.")
        out[str(k)] = (v[0], v[1])
    return out


def _resolve(source_names, name):
    exact = {n: n for n in source_names}
    if name in exact:
        return name
    low = {_strip(n).lower(): n for n in source_names}
    return low.get(_strip(name).lower())


def bone_map(skeleton, source_names, joint_map=None):
    """Driving pairs ``{target joint index: (source index a, source index b)}``.

    Parameters
    ----------
    skeleton : Skeleton
        The target.
    source_names : list of str
    joint_map : None, dict, str or Path
        None: the built-in family the source names fit. A dict of
        ``{target: source}`` names, or of ``{target: (source a, source b)}``
        pairs. A path: an AnimatedDrawings retarget config.
    """
    names = list(skeleton.names)
    src = list(source_names)
    if isinstance(joint_map, (str, Path)):
        joint_map = read_retarget_config(joint_map)
    pairs = {}
    if joint_map is None:
        fam = detect_family(src)
        if fam is None:
            raise AnimationError("the motion's joint names are not a known skeleton (CMU, Mixamo/Rokoko, "
                                 "AnimatedDrawings): " + missing_joints(src),
                                 "Pass joint_map={target joint: source joint}, or a retarget file.")
        table = FAMILIES[fam]
        joint_map = {}
        for t in names:
            canon = TARGET_ALIASES.get(t.lower(), t.lower())
            for cand in table.get(canon, []) if canon else []:
                if _resolve(src, cand):
                    joint_map[t] = cand
                    break
    unknown = [t for t in joint_map if t not in names]
    if unknown:
        raise AnimationError(f"the joint map names target joints the skeleton lacks: "
                             f"{', '.join(map(str, unknown[:5]))}.",
                             f"The skeleton's joints are: {', '.join(names)}.")
    for t, s in joint_map.items():
        ss = [s] if isinstance(s, str) else list(s)
        missing = [x for x in ss if _resolve(src, x) is None]
        if missing:
            raise AnimationError(f"the motion has no joint {missing[0]!r} (mapped from {t!r}).",
                                 f"The motion's joints are: {', '.join(src)}.")
    P = np.asarray(skeleton.P)
    for t, s in joint_map.items():
        c = names.index(t)
        if not isinstance(s, str):
            pairs[c] = (src.index(_resolve(src, s[0])), src.index(_resolve(src, s[1])))
            continue
        # a name map: the bone from the nearest mapped ancestor
        a = P[c]
        while a >= 0 and names[a] not in joint_map:
            a = P[a]
        if a < 0 or not isinstance(joint_map[names[a]], str):
            continue
        if P[c] < 0:
            continue
        pairs[c] = (src.index(_resolve(src, joint_map[names[a]])), src.index(_resolve(src, s)))
    if not pairs:
        raise AnimationError("no bone of the target is driven by the motion.",
                             "Map at least one target joint and its parent to motion joints.")
    return pairs


def _shortest_arc(a, b):
    """(f, 3, 3) rotations turning unit vectors a (f, 3) onto b (f, 3) the shortest way."""
    a = a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), TINY)
    b = b / np.maximum(np.linalg.norm(b, axis=-1, keepdims=True), TINY)
    axis = np.cross(a, b)
    s = np.linalg.norm(axis, axis=-1)
    c = np.sum(a * b, axis=-1)
    ang = np.arctan2(s, c)
    # opposite vectors: any perpendicular axis
    perp = np.cross(a, [1.0, 0, 0])
    perp = np.where(np.linalg.norm(perp, axis=-1, keepdims=True) < 1e-6, np.cross(a, [0, 1.0, 0]), perp)
    axis = np.where(s[..., None] > ZERO_NORM, axis / np.maximum(s[..., None], TINY),
                    perp / np.linalg.norm(perp, axis=-1, keepdims=True))
    return Rotation.from_rotvec(axis * ang[..., None]).as_matrix()


def _align(r, d, w=None):
    """(f, 3, 3) rotations best turning rest directions r (f, n, 3) onto d (f, n, 3)."""
    f, n = r.shape[:2]
    if n == 1:
        return _shortest_arc(r[:, 0], d[:, 0])
    out = np.empty((f, 3, 3))
    for i in range(f):
        rr = r[i] / np.linalg.norm(r[i], axis=1, keepdims=True)
        dd = d[i] / np.linalg.norm(d[i], axis=1, keepdims=True)
        with warnings.catch_warnings():   # collinear bones leave a twist free: any solution is fine
            warnings.simplefilter("ignore", UserWarning)
            rot, _ = Rotation.align_vectors(dd, rr)
        out[i] = rot.as_matrix()
    return out


_UP = {"+y": np.eye(3), "-y": Rotation.from_euler("x", 180, degrees=True).as_matrix(),
       "+z": Rotation.from_euler("x", -90, degrees=True).as_matrix(),
       "-z": Rotation.from_euler("x", 90, degrees=True).as_matrix()}


def _left_right(names, X):
    """Mean vector from right_* to left_* joints (or None)."""
    vs = []
    for i, n in enumerate(names):
        low = _strip(n).lower()
        for lpre, rpre in (("left_", "right_"), ("left", "right"), ("l_", "r_")):
            if low.startswith(lpre):
                partner = rpre + low[len(lpre):]
                for j, m in enumerate(names):
                    if _strip(m).lower() == partner:
                        vs.append(X[i] - X[j])
                break
    return np.mean(vs, axis=0) if vs else None


def retarget(motion: Motion, skeleton=None, joint_map=None, *, up="+y", start=0, stop=None, step=1,
             name=None, target="", model=None) -> Clip:
    """Transfer a motion onto a skeleton as a :class:`~creator_nb.model.clip.Clip`.

    Parameters
    ----------
    motion : Motion
        E.g. from :func:`creator_nb.read_bvh`.
    skeleton : Skeleton
        The target, in world axes (y up, facing +z); its rest pose has
        identity joint rotations.
    joint_map : None, dict, str or Path
        See :func:`bone_map`.
    up : {'+y', '-y', '+z', '-z'}
        The source's up axis.
    start, stop, step : int
        Frames of the motion to use.
    name, target : str
        The clip's name and the name of the model it animates (bound to that
        model when the clip is added to a scene, see :mod:`creator_nb.model.binding`).
    model : Model, optional
        The rigged model to animate: its skeleton (unless ``skeleton`` is
        given), and the clip is bound to it by id (:meth:`Clip.aim_at`).

    Returns
    -------
    Clip
        One key per frame: local rotations of every target joint (identity
        where nothing drives it) and the root's translation.
    """
    if skeleton is None:
        if model is None or model.skeleton is None:
            raise AnimationError("there is no skeleton to retarget the motion onto.",
                                 "Pass a Skeleton, or model= a rigged model.")
        skeleton = model.skeleton
    if up not in _UP:
        raise AnimationError(f"up axis {up!r} is unknown.", f"Use one of {list(_UP)}.")
    motion = motion.subset(start, stop, step)
    if motion.n_frames == 0:
        raise AnimationError("the chosen frame range of the motion is empty.")
    pairs = bone_map(skeleton, motion.names, joint_map)
    J = np.asarray(skeleton.J, float)
    P = np.asarray(skeleton.P)
    k = len(J)
    Gs, Xs = motion.world_transforms()
    _, Xr = motion.world_transforms(rest=True)
    Xr = Xr[0]
    # a source pair of coincident joints (e.g. CMU's zero-offset joints) gives no direction
    size = max(float(np.ptp(Xr, axis=0).max()), TINY)
    pairs = {c: ab for c, ab in pairs.items() if np.linalg.norm(Xr[ab[1]] - Xr[ab[0]]) > 1e-6 * size
             and np.all(np.linalg.norm(Xs[:, ab[1]] - Xs[:, ab[0]], axis=1) > 1e-6 * size)}
    if not pairs:
        raise AnimationError("every mapped bone of the motion has zero length.",
                             "Map target joints to motion joints that are apart.")
    # source axes -> target axes: up axis, then the yaw that turns the source's left onto the target's
    A = _UP[up]
    lr_s = _left_right(motion.names, Xr @ A.T)
    lr_t = _left_right(skeleton.names, J)
    if lr_s is not None and lr_t is not None:
        yaw = np.arctan2(lr_t[0], lr_t[2]) - np.arctan2(lr_s[0], lr_s[2])
        if np.hypot(lr_s[0], lr_s[2]) > 1e-9 and np.hypot(lr_t[0], lr_t[2]) > 1e-9:
            A = Rotation.from_euler("y", yaw).as_matrix() @ A
    Xs = Xs @ A.T
    Xr = Xr @ A.T
    Gs = A @ Gs @ A.T
    n = motion.n_frames
    G = np.empty((n, k, 3, 3))
    order = skeleton.order()
    for p in order:
        kids = [c for c in np.flatnonzero(P == p) if int(c) in pairs]
        parent_G = G[:, P[p]] if P[p] >= 0 else np.broadcast_to(np.eye(3), (n, 3, 3))
        if not kids:
            G[:, p] = parent_G
            continue
        r = np.stack([J[c] - J[p] for c in kids])                               # (n_c, 3)
        s_rest = np.stack([Xr[pairs[c][1]] - Xr[pairs[c][0]] for c in kids])    # (n_c, 3)
        d = np.stack([Xs[:, pairs[c][1]] - Xs[:, pairs[c][0]] for c in kids], axis=1)  # (n, n_c, 3)
        C = _align(r[None], s_rest[None])[0]
        G0 = Gs[:, pairs[kids[0]][0]] @ C
        cur = np.einsum("fab,cb->fca", G0, r)
        G[:, p] = _align(cur, d) @ G0
    L = np.empty((n, k, 3, 3))
    for j in range(k):
        L[:, j] = G[:, j] if P[j] < 0 else np.swapaxes(G[:, P[j]], 1, 2) @ G[:, j]
    quats = Rotation.from_matrix(L.reshape(-1, 3, 3)).as_quat().reshape(n, k, 4)
    quats = np.where(quats[..., 3:4] < 0, -quats, quats)
    # root motion, scaled by the ratio of the driven bones' lengths
    lt = sum(np.linalg.norm(J[c] - J[P[c]]) for c in pairs)
    ls = sum(np.linalg.norm(Xr[b] - Xr[a]) for a, b in pairs.values())
    scale = lt / ls if ls > 0 else 1.0
    sroot = int(np.flatnonzero(motion.parents < 0)[0])
    root_t = (Xs[:, sroot] - Xs[:1, sroot]) * scale
    clip = Clip(name=name or "retargeted", target=target, fps=motion.fps, loop=True)
    clip.set_keys(motion.times, quats, root_t, list(skeleton.names))
    return clip if model is None else clip.aim_at(model)
