"""What a model looks like at a time: the pose and whole-model motion every view shows.

The scene plays one of its clips at a time (``scene.clip_index``, the clip the
timeline shows) at ``scene.current_time``. A view that is not the 3-D viewport
(the AR photo, a composited PNG or GIF) asks this module for the model's shape
at that time, so it shows what the 3-D view shows: the clip's bone pose (or
the model's own pose when the clip has no bone keys, or no clip plays on the
model), skinned by linear blend skinning as three.js skins it, then moved by
the clip's whole-model transform (MagicToon's two-endpoint animation,
CREATOR's motion path).
"""
from __future__ import annotations

import time

import numpy as np

__all__ = ["active_clip", "clip_for", "pose_at", "shown_vertices", "vertices_at", "play_position"]


def active_clip(scene):
    """The clip the scene plays (``scene.clip_index`` among its Clip objects), or None."""
    from creator_nb.model.clip import Clip
    clips = [c for c in scene.clips if isinstance(c, Clip)]
    if not clips:
        return None
    return clips[min(max(int(scene.clip_index), 0), len(clips) - 1)]


def clip_for(scene, model):
    """The playing clip when it has keys and moves ``model`` (else None)."""
    clip = active_clip(scene)
    if clip is None or clip.is_empty or not clip.animates(model):
        return None
    return clip


def pose_at(scene, model, t=None):
    """The pose ``model`` shows at time ``t`` (default: ``scene.current_time``).

    The playing clip's bone pose when it has bone keys for the model, else
    ``model.pose`` (None for a model without a rig).
    """
    t = scene.current_time if t is None else float(t)
    clip = clip_for(scene, model)
    if clip is not None and clip.n_keys and model.is_rigged:
        return clip.sample(t)
    return model.pose


def vertices_at(model, clip, t, pose=None) -> np.ndarray:
    """The vertices ``(n, 3) float64`` of ``model`` at time ``t`` of ``clip``.

    Parameters
    ----------
    model : Model
    clip : Clip or None
        Its per-vertex frames (a DeformClip), its bone pose (when it has bone keys for the model's joints) and its
        whole-model transform; None: the model as posed.
    t : float
        Seconds.
    pose : Pose, optional
        This pose instead of the clip's or the model's own.

    Returns
    -------
    U : (n, 3) float64
        In the model's own coordinates (as ``model.V``), skinned by linear
        blend skinning (as three.js skins), then moved by the whole-model transform.
    """
    from creator_nb.algorithms.rig.skinning import forward_kinematics, lbs
    if pose is None:
        fits = clip is not None and clip.n_keys and model.is_rigged \
            and list(model.skeleton.names) == list(clip.joint_names)
        pose = clip.sample(t) if fits else model.pose
    V = np.array(model.V, dtype=np.float64)
    if clip is not None and getattr(clip, "n_vertex_frames", 0) and clip.animates(model):
        V = clip.vertices_at(t)          # solved per-vertex frames (ANIMA), before any skinning
    if model.is_rigged and pose is not None and pose.rotations is not None \
            and len(pose.rotations) == model.skeleton.k:
        R, tr = forward_kinematics(model.skeleton.J, model.skeleton.P, pose.rotations,
                                   pose.root_translation)
        V = lbs(model.V, model.W, R, tr)
    if clip is not None and len(clip.model_times):
        V = clip.transform_points(V, t)
    return V


def shown_vertices(scene, model, t=None, pose=None) -> np.ndarray:
    """The vertices ``(n, 3) float64`` of ``model`` as every view shows it at time ``t``.

    Parameters
    ----------
    scene : Scene
    model : Model
        One of ``scene.models``.
    t : float, optional
        Seconds (default ``scene.current_time``).
    pose : Pose, optional
        Use this pose instead of :func:`pose_at` (a pose the user is editing).

    Returns
    -------
    U : (n, 3) float64
        See :func:`vertices_at`, for the scene's playing clip.
    """
    t = scene.current_time if t is None else float(t)
    return vertices_at(model, clip_for(scene, model), t, pose=pose)


def play_position(scene) -> float:
    """Where playback has got to now: ``scene.current_time`` when paused, else the time since
    ``scene.play_start`` (seconds, wrapped by a looping clip, else held at its end)."""
    clip = active_clip(scene)
    if not scene.playing or clip is None:
        return scene.current_time
    wall0, t0 = scene.play_start
    t = t0 + (time.monotonic() - wall0)
    t = float(clip.local_time(t)) if clip.loop else float(min(t, clip.end_time))
    return float(np.clip(t, 0.0, max(clip.end_time, 0.0)))
