"""One call from a photographed drawing to a rigged, animated scene.

MagicToon (Feng et al., *MagicToon: A 2D-to-3D creative cartoon modeling
system with mobile AR*, Sec. 4.4) rigs a cartoon model with a human template
from a few placed joints and plays predefined character motions on it;
AnimatedDrawings (Smith et al., *A method for animating children's drawings of
the human figure*) does the same with a joint file and BVH motion capture.
:func:`animate_drawing` chains the pieces: :func:`creator_nb.from_drawing`,
the human template (:func:`creator_nb.human_skeleton`) or an AnimatedDrawings
``char_cfg.yaml``, the regions as the parts of one model
(:mod:`creator_nb.pipelines.photo.parts`), bone-heat rigging that keeps each
bone's weight on its parts, and a built-in motion or a retargeted BVH file.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from creator_nb.model.clip import Clip
from creator_nb.errors import AnimationError, RigError
from creator_nb.model.motion import Motion

__all__ = ["animate_drawing", "clip_for"]


def _skeleton_in_pixels(joints, image_path, mask):
    """The rig in the input image's pixels, from a char_cfg path, a dict of 9 joints, or beside the image."""
    from creator_nb.io.rig_files import read_char_cfg
    from creator_nb.pipelines.rig.rigging import human_skeleton

    if joints is None and image_path is not None:
        cfg = Path(image_path).with_name("char_cfg.yaml")
        if cfg.exists():
            joints = cfg
    if joints is None:
        raise AnimationError("animate_drawing needs the character's joints.",
                             "Pass joints=path/to/char_cfg.yaml, or a dict of the nine template joints "
                             "(head, neck, pelvis, left/right_shoulder, left/right_hand, left/right_foot) "
                             "in image pixels.")
    if isinstance(joints, (str, Path)):
        skel, _ = read_char_cfg(joints)
        return skel
    if isinstance(joints, dict):
        try:
            return human_skeleton(joints, mask=mask)
        except RigError:
            if mask is None:
                raise
            # snapping onto the silhouette's medial axis failed (not a human shape): use the template
            return human_skeleton(joints)
    if hasattr(joints, "J") and hasattr(joints, "P"):
        return joints
    raise AnimationError(f"joints must be a char_cfg.yaml path or a dict of joints, not "
                         f"{type(joints).__name__}.")


def _fit_on_parts(skel, model):
    """The human template refitted on a model in parts from its nine placed joints (world frame).

    :func:`creator_nb.pipelines.rig.rigging.human_skeleton` with the model puts an
    elbow or knee onto the medial axis of the part its hand or foot lies in (an arm
    drawn over the body), not onto the silhouette's; ``skel`` when that fails.
    """
    from creator_nb.pipelines.rig.rigging import PLACED_JOINTS, human_skeleton

    names = list(skel.names)
    if not set(PLACED_JOINTS) <= set(names):
        return skel
    placed = {n: np.asarray(skel.J[names.index(n)], float) for n in PLACED_JOINTS}
    try:
        return human_skeleton(placed, model=model)
    except RigError:
        return skel


def _scaled(joints, scale):
    """Placed joints ``{name: (x, y)}`` in input pixels -> working pixels (``scale`` per input pixel).

    Joints that are not points are passed on as they are, for :func:`human_skeleton` to name.
    """
    try:
        out = {}
        for k, v in joints.items():
            p = np.array(v, dtype=float)
            p[:2] *= scale
            out[k] = p
        return out
    except (TypeError, ValueError, IndexError):
        return joints


def _rig_rigidly(model, skel):
    """Weights 1 for the joint carrying the bone nearest to the model's centre."""
    from creator_nb.model.skeleton import Pose

    c = np.asarray(model.V, float).mean(axis=0)
    J = np.asarray(skel.J, float)
    bones = skel.bones()
    a, b = J[bones[:, 0]], J[bones[:, 1]]
    ab = b - a
    u = np.clip(np.einsum("ij,ij->i", c - a, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
    d = np.linalg.norm(c - (a + u[:, None] * ab), axis=1)
    W = np.zeros((model.n_vertices, skel.k))
    W[:, bones[int(np.argmin(d)), 0]] = 1.0
    with model.hold_trait_notifications():
        model.skeleton = skel
        model.W = W
        model.pose = Pose.identity(skel)


def clip_for(motion, skeleton, joint_map=None, name=None) -> Clip:
    """A clip for ``skeleton`` from a built-in name, a BVH path, a Motion or a Clip."""
    from creator_nb.io.bvh import read_bvh
    from creator_nb.pipelines.animate.motions import MOTIONS, builtin_motion
    from creator_nb.pipelines.animate.retarget import retarget

    if isinstance(motion, Clip):
        if list(motion.joint_names) != list(skeleton.names):
            raise AnimationError(f"clip {motion.name!r} is for other joints.",
                                 "Retarget it, or pass a BVH file or a built-in motion name.")
        return motion.copy()
    if isinstance(motion, str) and motion in MOTIONS:
        return builtin_motion(motion, skeleton)
    if isinstance(motion, (str, Path)):
        p = Path(motion)
        if p.suffix.lower() != ".bvh":
            raise AnimationError(f"motion {str(motion)!r} is neither a built-in motion nor a .bvh file.",
                                 f"Built-in motions: {', '.join(MOTIONS)}.")
        motion = read_bvh(p)
        name = name or p.stem
    if isinstance(motion, Motion):
        return retarget(motion, skeleton, joint_map, name=name or "motion")
    raise AnimationError(f"cannot animate with a {type(motion).__name__}.",
                         "Pass 'jump', 'run', 'walk', 'wave', a .bvh path, a Motion or a Clip.")


def animate_drawing(image, motion="jump", joints=None, *, joint_map=None, progress=None,
                    **drawing_options):
    """A scene with a photographed drawing rigged and animated.

    Parameters
    ----------
    image : path or (H, W[, 3|4]) array
        A photo of a drawing (see :func:`creator_nb.from_drawing`).
    motion : str, path, Motion or Clip
        A built-in motion (``'jump'``, ``'run'``, ``'walk'``, ``'wave'``), a BVH
        file, a :class:`~creator_nb.model.motion.Motion` or a clip of the rig's joints.
    joints : path, dict or callable, optional
        An AnimatedDrawings ``char_cfg.yaml`` (joints in the image's pixels),
        or the nine template joints ``{name: (x, y)}`` in image pixels, or a
        callable taking the :class:`~creator_nb.model.drawing.DrawingResult` and
        returning one of those (e.g. :func:`creator_nb.batch.joints.auto_joints`
        on its foreground). By default a ``char_cfg.yaml`` beside the image.
    joint_map : dict or path, optional
        How a BVH's joints drive the rig (see :func:`creator_nb.pipelines.animate.retarget.retarget`);
        e.g. AnimatedDrawings' retarget config.
    progress : callable(fraction, step), optional
    **drawing_options
        Passed to :func:`creator_nb.from_drawing`.

    Returns
    -------
    Scene
        One model per character on the sheet, its regions as parts
        (:func:`creator_nb.pipelines.photo.parts.character_model`: the body
        and the parts drawn over it or behind it), rigged with the same
        skeleton, its weights kept on the parts each bone's chain runs through;
        one clip (``scene.clips[0]``) that animates them all; ``scene.drawing``
        the :class:`~creator_nb.model.drawing.DrawingResult` with the
        per-region models (to merge regions).
    """
    from creator_nb.pipelines.photo.drawing import from_drawing, working_foreground
    from creator_nb.pipelines.photo.parts import character_models, split_limbs
    from creator_nb.pipelines.rig.rigging import rig_model, skeleton_to_world
    from creator_nb.model.scene import Scene
    from creator_nb.model.skeleton import Skeleton

    def say(f, step):
        if progress is not None:
            progress(f, step)

    image_path = image if isinstance(image, (str, Path)) else None
    say(0.0, "modeling")
    result = from_drawing(image, **drawing_options)
    say(0.4, "skeleton")
    scale = result.image.scale
    if callable(joints):                           # joints found from the drawing itself
        joints = joints(result)
    mask, to_work = None, scale
    if isinstance(joints, dict):
        # placed and refined at the working resolution, whatever the photo's size: the cost
        # stays that of a 600-px photo (the silhouette there is the models' own)
        mask = working_foreground(result)
        joints, to_work = _scaled(joints, scale), 1.0
    skel_px = _skeleton_in_pixels(joints, image_path, mask)
    J = np.asarray(skel_px.J, float).copy()
    J[:, :2] *= to_work                            # input pixels -> working pixels
    skel_work = Skeleton(J, skel_px.P.copy(), list(skel_px.names), list(skel_px.kinds))
    skel = skeleton_to_world(skel_work, result.frame)
    # joints in the drawing's plane sit half-way through the models' depth
    zs = np.concatenate([m.V[:, 2] for m in result.models])
    skel = Skeleton(skel.J + [0.0, 0.0, 0.5 * (zs.min() + zs.max())], skel.P.copy(), list(skel.names),
                    list(skel.kinds))
    # the regions are the parts of one model per character (a limb drawn over the body keeps
    # its bones' weights to itself), as the sketch's parts are
    models = character_models(result)
    if isinstance(joints, dict):
        skel = _fit_on_parts(skel, models[0])
    for model in models:
        split_limbs(model, skel)          # an arm drawn in one line with the torso: a part of its own
    warnings = []
    for i, model in enumerate(models):
        say(0.4 + 0.5 * i / max(len(models), 1), f"rigging {model.name}")
        try:
            warnings += rig_model(model, skel.copy(), allow_outside=True)
        except RigError:
            # a small detached character (a doodle beside the figure) far from every bone: it
            # moves rigidly with the nearest bone
            _rig_rigidly(model, skel.copy())
            warnings.append(f"{model.name} follows its nearest bone rigidly.")
    say(0.9, "motion")
    clip = clip_for(motion, skel, joint_map)
    scene = Scene()
    scene.models = models
    scene.selection = 0
    scene.clips = [clip]
    scene.drawing = result
    say(1.0, "done")
    return scene
