"""Clips made by a gesture: MagicToon's two endpoints and CREATOR's motion path.

:func:`two_endpoint_clip` interpolates a whole model between two ends (Feng et al., *MagicToon:
A 2D-to-3D creative cartoon modeling system with mobile AR*, Sec. 4.3); :func:`path_clip` moves a
model along a drawn path at constant speed, facing along it (Zhou et al., *CREATOR: sketch-based
3D modeling and animation in augmented reality*, "Motion Path").
"""
from __future__ import annotations

import numpy as np

from creator_nb.algorithms.motion import paths
from creator_nb.constants import FPS, KEY_TIME_TOLERANCE
from creator_nb.errors import AnimationError
from creator_nb.model.clip import Clip, model_uid

__all__ = ["two_endpoint_clip", "path_clip"]


def two_endpoint_clip(end_position=(1.0, 0.0, 0.0), end_rotation=(0, 0, 0, 1), end_scale=1.0,
                      duration=2.0, start_position=(0, 0, 0), start_rotation=(0, 0, 0, 1),
                      start_scale=1.0, name="two endpoints", target="", loop=True, fps=FPS,
                      model=None, pivot=None) -> Clip:
    """MagicToon's default animation: interpolate position, rotation and scale between two ends.

    The end point is a dummy copy of the model placed at an offset; the user
    moves, rotates and scales it (Feng et al., MagicToon Fig. 6d). Update the
    end later with ``clip.set_transform_key(clip.end_time, ...)``.

    Parameters
    ----------
    end_position, end_rotation, end_scale
        The dummy end copy's offset, rotation (quaternion) and scale.
    model : Model, optional
        The model animated: sets ``target`` and turns and scales it about its
        bounding-box centre (``pivot``).

    Returns
    -------
    Clip
        Two whole-model keys at 0 and ``duration``.
    """
    if not (np.isfinite(duration) and duration > 0):
        raise AnimationError(f"duration must be a positive number of seconds, got {duration!r}.")
    if model is not None:
        target = target or model.name
        if pivot is None and model.V is not None and len(model.V):
            V = np.asarray(model.V, float)
            pivot = 0.5 * (V.min(axis=0) + V.max(axis=0))
    c = Clip(name=name, target=target, loop=loop, fps=fps, duration=float(duration),
             pivot=np.zeros(3) if pivot is None else np.asarray(pivot, float))
    if model is not None and target == model.name:
        c.target_uid = model_uid(model)
    c.set_transform_key(0.0, start_position, start_rotation, start_scale)
    c.set_transform_key(duration, end_position, end_rotation, end_scale, snap=False)
    return c


def path_clip(path, duration=4.0, base=None, smooth=3, allow_loops=False, forward=(0, 0, 1),
              n_keys=None, name="motion path", target="", times=None) -> Clip:
    """A clip that moves a model along a motion path at constant speed, facing along it.

    CREATOR's motion path: the drawn path is smoothed by mid-point smoothing,
    traversed at constant speed (arc-length timing), and the model turns about
    the vertical to face along the tangent. When ``base`` (a clip of joint
    keys, e.g. a run cycle) is given, its bone keys are copied so the motion
    plays, looping, while the model follows the path.

    Parameters
    ----------
    path : (k, 3) array_like
        World points; ``(k, 2)`` are ground-plane ``(x, z)``.
    duration : float
        Seconds from start to end.
    base : Clip, optional
    smooth : int
        Mid-point smoothing passes.
    n_keys : int, optional
        Whole-model keys along the path (default: one per frame, at most 240).
    times : (k,) array_like, optional
        When each point of ``path`` was recorded (a CSV trajectory): the model
        keeps that timing (how far along the path it is at each time) instead
        of constant speed, and ``duration`` is the recording's.

    Returns
    -------
    Clip
    """
    recorded = None
    if times is not None:
        raw = np.asarray(path, dtype=float)
        times = np.asarray(times, dtype=float).reshape(-1)
        if len(times) != len(raw) or np.any(np.diff(times) <= 0) or not np.all(np.isfinite(times)):
            raise AnimationError("a recorded path needs one increasing time per point.")
        s_raw = paths.arc_length(raw)
        if s_raw[-1] <= 0:
            raise AnimationError("the motion path is a single point: the model would not move.")
        recorded = (times - times[0], s_raw / s_raw[-1])
        duration = float(times[-1] - times[0])
    # smoothing first: the hand's jitter makes tiny loops that are not the user's intent
    P = paths.midpoint_smooth(path, smooth)
    P = paths.check_path(P, allow_loops=allow_loops)
    if not (np.isfinite(duration) and duration > 0):
        raise AnimationError(f"duration must be a positive number of seconds, got {duration!r}.")
    fps = base.fps if base is not None else FPS
    n = n_keys or int(min(240, max(2, round(duration * fps) + 1)))
    if recorded is None:
        u = np.linspace(0.0, 1.0, n)
    else:  # the fraction of the path reached at each key time, as recorded
        u = np.interp(np.linspace(0.0, duration, n), *recorded)
    pos = paths.point_at(P, u)
    rot = paths.facing_quaternions(paths.tangent_at(P, u), forward=forward)
    c = Clip(name=name, target=target, fps=fps, duration=float(duration), loop=False)
    with c.hold_trait_notifications():
        c.model_times = np.linspace(0.0, duration, n)
        c.model_position = pos
        c.model_rotation = rot
        c.model_scale = np.ones((n, 3))
    if base is not None and base.n_keys:
        # repeat the base cycle over the path's duration
        reps = int(np.ceil(duration / max(base.end_time, 1e-9)))
        T, Q, Rt = [], [], []
        for r in range(reps):
            sel = slice(None) if r == 0 else slice(1, None) if base.times[0] == 0 else slice(None)
            T.append(base.times[sel] + r * base.end_time)
            Q.append(base.rotations[sel])
            Rt.append(base.root_translation[sel] * [0, 1, 0])  # the path moves the model on the ground
        T, Q, Rt = np.concatenate(T), np.concatenate(Q), np.concatenate(Rt)
        keep = np.concatenate([[True], np.diff(T) > KEY_TIME_TOLERANCE])
        c.set_keys(T[keep], Q[keep], Rt[keep], base.joint_names)
    return c
