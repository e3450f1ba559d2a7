"""Motions for a rigged model from the app: built-in ones, uploaded BVH files, uploaded retarget files.

MagicToon (Feng et al., *MagicToon*, Sec. 4.4) plays predefined motions on a
rigged drawing; AnimatedDrawings (Smith et al., *A method for animating
children's drawings of the human figure*) retargets BVH motion capture onto a
character through a retarget config that pairs each character joint with two
BVH joints, which also drives characters that are not people (four legs, more
arms). These functions take what an upload gives (bytes and a file name) and
say which joint map they used, so the app's status line can tell the user.
"""
from __future__ import annotations

from dataclasses import dataclass

from creator_nb.errors import AnimationError, MotionFileError

__all__ = ["MotionResult", "motion_from_bytes", "retarget_config_from_bytes", "motion_clip", "builtin_clip",
           "set_speed", "clip_speed", "clip_motion",
           "joint_file_skeleton", "JOINT_FILE_SUFFIXES"]

#: BVH and retarget uploads larger than this are refused before decoding (a BVH of an hour at 120 fps is ~60 MB).
MAX_MOTION_BYTES = 64 << 20


@dataclass
class MotionResult:
    """A clip made for a model, and how its joints were matched.

    Attributes
    ----------
    clip : Clip
    joint_map : str
        What matched the joints: ``'CMU'``, ``'Mixamo/Rokoko'``, ``'AnimatedDrawings'``,
        ``'retarget file <name>'`` or ``'built-in'``.
    driven : int
        Joints of the model the motion turns.
    """

    clip: object
    joint_map: str
    driven: int


def _text(data, name, what):
    data = bytes(data)
    if len(data) > MAX_MOTION_BYTES:
        raise MotionFileError(f"{name} is {len(data) / 1e6:.0f} MB, more than a {what} should be "
                              f"({MAX_MOTION_BYTES >> 20} MB).", "Cut the motion shorter, or upload a smaller file.")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        try:
            return data.decode("latin-1")
        except UnicodeDecodeError:     # pragma: no cover - latin-1 decodes every byte
            raise MotionFileError(f"{name} is not a text file.", f"Upload a {what}.") from None


def motion_from_bytes(data, name="motion.bvh"):
    """The :class:`~creator_nb.model.motion.Motion` of an uploaded BVH file's bytes."""
    from creator_nb.io.bvh import parse_bvh
    return parse_bvh(_text(data, name, "BVH file"), source=name)


def retarget_config_from_bytes(data, name="retarget.yaml") -> dict:
    """The ``{char joint: (bvh joint, bvh joint)}`` pairs of an uploaded AnimatedDrawings retarget file."""
    from creator_nb.pipelines.animate.retarget import parse_retarget_config
    return parse_retarget_config(_text(data, name, "retarget file (YAML)"), name)


def _check_config_targets(skeleton, config, name):
    missing = [t for t in config if t not in skeleton.names]
    if missing:
        raise AnimationError(f"the retarget file {name} names joints the rig does not have: "
                             f"{', '.join(missing)}.",
                             "Name the rig's joints as the file does (Rig tab, sphere rig: the names box), "
                             f"or edit the file. The rig's joints are: {', '.join(skeleton.names)}.")


def motion_clip(model, motion, *, config=None, config_name="retarget file", name=None) -> MotionResult:
    """Retarget ``motion`` onto ``model``'s rig, with the joint map its names show or an uploaded one.

    Parameters
    ----------
    model : Model
        Rigged.
    motion : Motion
    config : dict, optional
        An AnimatedDrawings retarget config (:func:`retarget_config_from_bytes`); without it the map is
        detected from the motion's joint names (CMU, Mixamo/Rokoko or AnimatedDrawings naming).
    config_name : str
        What messages call the config.
    name : str, optional
        The clip's name.

    Returns
    -------
    MotionResult

    Raises
    ------
    AnimationError
        No rig; no built-in naming fits the motion (the message names the joints missing); the
        config names joints the rig or the motion lacks.
    """
    from creator_nb.pipelines.animate.retarget import FAMILY_LABELS, bone_map, detect_family, retarget

    if model is None or model.skeleton is None:
        raise AnimationError("the model has no rig for the motion to move.",
                             "Rig it first in the Rig tab (template or spheres).")
    sk = model.skeleton
    if config is not None:
        _check_config_targets(sk, config, config_name)
        label = f"retarget file {config_name}"
    else:
        from creator_nb.pipelines.animate.retarget import missing_joints
        fam = detect_family(motion.names)
        if fam is None:
            raise AnimationError("the motion's joint names fit no naming known here (CMU, Mixamo/Rokoko, "
                                 "AnimatedDrawings): " + missing_joints(motion.names),
                                 "Upload a joint map (AnimatedDrawings' retarget file) that pairs the rig's "
                                 "joints with the motion's.")
        label = FAMILY_LABELS[fam]
    try:
        pairs = bone_map(sk, motion.names, config)
    except AnimationError as exc:
        if config is None and label:
            raise AnimationError(f"the motion uses {label} names, but {exc.message[0].lower()}{exc.message[1:]}",
                                 "This rig's joints have other names: upload a retarget file that pairs them "
                                 "with the motion's joints, or name the rig's joints (Rig tab).") from None
        raise
    clip = retarget(motion, sk, config, model=model, name=name or "motion")
    return MotionResult(clip=clip, joint_map=label, driven=len(pairs))


def builtin_clip(model, motion_name) -> MotionResult:
    """A built-in motion (jump, run, walk, wave) for ``model``'s rig."""
    from creator_nb.pipelines.animate.motions import builtin_motion
    clip = builtin_motion(motion_name, model=model)
    clip.name = f"{model.name} {motion_name}"
    moved = int((abs(clip.rotations[..., :3]).max(axis=0) > 1e-9).any(axis=-1).sum()) if clip.n_keys else 0
    return MotionResult(clip=clip, joint_map="built-in", driven=moved)


def clip_speed(clip) -> float:
    """How fast ``clip`` plays compared with how it was made (``clip.speed``, 1 when unset)."""
    return float(getattr(clip, "speed", 1.0) or 1.0)


def set_speed(clip, speed) -> None:
    """Play ``clip`` ``speed`` times as fast as it was made: its keys (bone and whole-model) and its
    duration are retimed, so every view, the scene file and the GLB play it so.

    Parameters
    ----------
    clip : Clip
    speed : float
        > 0; 2 plays in half the time.
    """
    import numpy as np

    speed = float(speed)
    if not np.isfinite(speed) or speed <= 0:
        raise AnimationError(f"speed must be a positive number, got {speed!r}.", "Use e.g. 0.5, 1 or 2.")
    f = clip_speed(clip) / speed          # new length over old
    if abs(f - 1.0) < 1e-12:
        return
    with clip.hold_trait_notifications():
        if clip.n_keys:
            clip.times = clip.times * f
        if len(clip.model_times):
            clip.model_times = clip.model_times * f
        if getattr(clip, "n_vertex_frames", 0):
            clip.frame_step = clip.frame_step * f      # ANIMA's solved frames
        if clip.duration > 0:
            clip.duration = clip.duration * f
        clip.speed = speed


def clip_motion(clip, skeleton, rename=None):
    """A clip's bone keys as a :class:`~creator_nb.model.motion.Motion` (what a BVH file holds).

    Parameters
    ----------
    clip : Clip
        With bone keys for ``skeleton``'s joints.
    skeleton : Skeleton
        Its rest pose has identity local rotations (as every rig here).
    rename : dict, optional
        ``{joint name: name in the motion}`` (e.g. the human template's names to CMU's).

    Returns
    -------
    Motion
        One frame per key (keys are expected on the clip's frame grid), the root's translation
        in its position channels.
    """
    import numpy as np

    from creator_nb.model.motion import Motion

    if not clip.n_keys or list(clip.joint_names) != list(skeleton.names):
        raise AnimationError(f"clip {clip.name!r} has no bone keys for this skeleton.",
                             "Use a clip made for the skeleton.")
    J, P = np.asarray(skeleton.J, float), np.asarray(skeleton.P)
    order = [int(j) for j in skeleton.order()]
    where = {j: i for i, j in enumerate(order)}
    offsets = np.array([J[j] if P[j] < 0 else J[j] - J[P[j]] for j in order])
    parents = np.array([-1 if P[j] < 0 else where[int(P[j])] for j in order])
    rename = rename or {}
    names = [rename.get(skeleton.names[j], skeleton.names[j]) for j in order]
    return Motion(names=names, parents=parents, offsets=offsets, frame_time=1.0 / clip.fps,
                  rotations=np.asarray(clip.rotations)[:, order], root_translation=np.asarray(clip.root_translation))


#: Joint files the app rigs a model from: AnimatedDrawings' character file, libigl's TGF skeleton.
JOINT_FILE_SUFFIXES = (".yaml", ".yml", ".tgf")


def joint_file_skeleton(model, data, name="char_cfg.yaml", scale=1.0):
    """The skeleton of an uploaded joint file, in ``model``'s coordinates.

    Parameters
    ----------
    model : Model
        The model to rig; a ``char_cfg.yaml`` needs its drawing's pixel frame (``meta['origin_px']``,
        ``meta['px_per_unit']``: models made from a sketch or a photo have them).
    data : bytes
        The file's content.
    name : str
        Its name: ``*.yaml`` / ``*.yml`` is AnimatedDrawings' ``char_cfg.yaml`` (joints in the drawing's
        pixels, named), ``*.tgf`` a libigl TGF skeleton (joints in the model's units).
    scale : float
        Working pixels per file pixel (a photo the app shrank: ``scene.drawing.image.scale``).

    Returns
    -------
    Skeleton
    """
    import os
    import tempfile

    import numpy as np

    from creator_nb.io.rig_files import read_char_cfg, read_tgf
    from creator_nb.model.skeleton import Skeleton
    from creator_nb.pipelines.rig.rigging import skeleton_to_world

    suffix = os.path.splitext(name)[1].lower()
    if suffix not in JOINT_FILE_SUFFIXES:
        raise MotionFileError(f"{name} is not a joint file.",
                              "Upload AnimatedDrawings' char_cfg.yaml or a TGF skeleton (.tgf).")
    _text(data, name, "joint file")          # size and text checks before it is parsed
    fd, tmp = tempfile.mkstemp(suffix=suffix)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(bytes(data))
        if suffix == ".tgf":
            return read_tgf(tmp)
        px, _ = read_char_cfg(tmp)
    finally:
        os.unlink(tmp)
    J = np.asarray(px.J, float).copy()
    J[:, :2] *= float(scale)
    sk = skeleton_to_world(Skeleton(J, px.P.copy(), list(px.names), list(px.kinds)), model)
    V = np.asarray(model.V, float)
    z = 0.5 * (V[:, 2].min() + V[:, 2].max())          # joints in the drawing's plane: half-way through
    return Skeleton(sk.J + [0.0, 0.0, z], sk.P.copy(), list(sk.names), list(sk.kinds))
