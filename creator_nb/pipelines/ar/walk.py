"""A placed model walking a motion path drawn by clicking on the photo's plane, and its GIF.

CREATOR's motion path ("AR System 1", Fig. 8) records the phone's positions; here the path is a
few clicks on the plane of the photo: each pixel's ray meets the plane, the points are smoothed
by mid-point smoothing and timed at constant speed by :func:`creator_nb.model.clip.path_clip`,
and the model turns about the plane's normal to face along the path.
"""
from __future__ import annotations

import numpy as np

from creator_nb.constants import PREVIEW_FPS
from creator_nb.errors import CreatorError, PhotoARError
from creator_nb.model.placement import Placement

__all__ = ["path_on_plane", "walk_clip", "trajectory_walk", "placement_at", "walking_at", "walk_frames", "export_gif"]


def path_on_plane(ar, pixels) -> np.ndarray:
    """World points ``(k, 3)`` of a clicked path: ``pixels`` holds ``[u, v]`` (where the ray meets
    the plane, ``y = 0``) or ``[u, v, height]`` (the point ``height`` metres above the plane seen
    there, :meth:`~creator_nb.model.placement.ARPlane.hit_at_height`: a path in the air)."""
    rows = [list(map(float, uv)) for uv in pixels]
    if len(rows) < 2:
        raise PhotoARError("A motion path needs at least two clicks on the plane.",
                           hint="Click two or more points on the grid, then press Walk.")
    if any(len(r) not in (2, 3) for r in rows):
        raise PhotoARError("A path point is a pixel [u, v] or [u, v, height].", hint="Draw the path again.")
    plane = ar.require_plane()
    return np.array([plane.hit_at_height(r[:2], r[2]) if len(r) == 3 else plane.hit(r) for r in rows])


def walk_clip(ar, pixels, *, duration=4.0, smooth=None, name="walk"):
    """An :class:`creator_nb.model.clip.Clip` moving a model along the clicked path (whole-model
    keys in the plane's world frame; the model's forward is +z); ``smooth`` mid-point smoothing
    passes (default the scene's ``ar.path_smoothing``). A path on the plane may not cross itself;
    one in the air may cross its own shadow (drawn on an upright plane facing the camera, as
    :meth:`~creator_nb.model.placement.ARPlane.hit_upright`, it goes up and down over one line)."""
    from creator_nb.pipelines.animate.clips import path_clip

    P = path_on_plane(ar, pixels)
    smooth = ar.path_smoothing if smooth is None else int(smooth)
    try:
        return path_clip(P, duration=duration, smooth=smooth, name=name, allow_loops=bool(np.any(P[:, 1] > 0)))
    except CreatorError as exc:
        raise PhotoARError(f"That motion path cannot be walked: {exc.message}", hint=exc.hint or
                           "Click points further apart, without going back over the path.") from None


def placement_at(p: Placement, clip, t) -> Placement:
    """A copy of placement ``p`` where the clip puts it at time ``t`` (over the plane at the path's
    height, facing along the path)."""
    pos, rot, _ = clip.sample_transform(t)
    yaw = 2.0 * np.arctan2(rot[1], rot[3])
    return Placement(model=p.model, position=np.array([pos[0], 0.0, pos[2]]), yaw=float(yaw),
                     scale=p.scale, base=p.base, tilt=p.tilt, clip=p.clip, group=p.group, lift=max(float(pos[1]), 0.0))


def trajectory_walk(ar, index, times, P, *, smooth=None, name="recorded path"):
    """A walk for placement ``index`` from a recorded trajectory (CREATOR records the phone's
    positions; :func:`creator_nb.io.trajectory.read_trajectory_csv`): ``times (k,)`` seconds and
    ``P (k, 3)`` metres, y up. The path starts where the placement stands: it is moved so that its
    first point is the placement's position, heights measured from the first sample (never below
    the plane); the recording's timing is kept. Returns the clip (not yet set as the walk)."""
    from creator_nb.pipelines.animate.clips import path_clip

    if not 0 <= index < len(ar.placements):
        raise PhotoARError("No placed model is selected to follow the recorded path.",
                           hint="Place a model and select it, then load the path file.")
    P = np.asarray(P, float).reshape(-1, 3)
    Q = P - P[0] + ar.placements[index].position
    Q[:, 1] = np.maximum(P[:, 1] - P[0, 1], 0.0) + ar.placements[index].lift
    smooth = ar.path_smoothing if smooth is None else int(smooth)
    try:
        return path_clip(Q, smooth=smooth, name=name, times=times)
    except CreatorError as exc:
        raise PhotoARError(f"That recorded path cannot be walked: {exc.message}",
                           hint=exc.hint or "Record a path that moves, with increasing times.") from None


def walking_at(ar, t, walks=None, *, loop=True):
    """A copy of ``ar`` (an :class:`~creator_nb.model.placement.ARScene` sharing its plane) with the
    placements in ``walks`` (``{placement index: clip}``, default the scene's ``ar.walks``) where
    their walks put them at time ``t`` (seconds; with ``loop``, wrapped as the browser loops them)."""
    from creator_nb.model.placement import ARScene

    walks = ar.walks if walks is None else walks

    def at(p, clip):
        end = float(clip.end_time)
        return placement_at(p, clip, float(np.mod(t, end)) if loop and end > 0 else float(t))
    return ARScene(plane=ar.plane, placements=[at(p, walks[i]) if i in walks else p
                                               for i, p in enumerate(ar.placements)])


def walk_frames(ar, models, walks=None, *, fps=PREVIEW_FPS, duration=None, progress=None, **compose_options):
    """Composited frames ``(H, W, 3)`` uint8 of the placed models, those in ``walks`` (``{placement
    index: clip}``, default the scene's ``ar.walks``) walking their paths; ``duration`` defaults to the longest clip. A ``shapes``
    option (see :func:`creator_nb.pictures.ar_render.compose`) may be a function of the time."""
    from creator_nb.pictures.ar_render import compose

    walks = ar.walks if walks is None else walks
    if not walks:
        raise PhotoARError("No placed model has a motion path.", hint="Draw a path with clicks and press Walk first.")
    for i in walks:
        if not 0 <= i < len(ar.placements):
            raise PhotoARError(f"There is no placed model {i} to walk.", hint="")
    T = max(c.end_time for c in walks.values()) if duration is None else float(duration)
    n = max(2, int(round(T * fps)) + 1)
    shapes = compose_options.pop("shapes", None)
    own = compose_options.pop("instance_shapes", None)
    frames = []
    for k, t in enumerate(np.linspace(0.0, T, n)):
        frame = walking_at(ar, t, walks, loop=False)
        # shapes: one per model, or a function of the time giving them (the models' own clips playing);
        # instance_shapes: the same per placement (copies playing clips of their own)
        frames.append(compose(frame, models, shapes=shapes(t) if callable(shapes) else shapes,
                              instance_shapes=own(t) if callable(own) else own, **compose_options))
        if progress is not None:
            progress((k + 1) / n)
    return frames


def export_gif(ar, models, walks, path, *, fps=PREVIEW_FPS, duration=None, **compose_options):
    """Write the walk as an animated GIF (looping) and return its path (``walks``: see
    :func:`walk_frames`; None: the scene's)."""
    from pathlib import Path

    from PIL import Image

    frames = walk_frames(ar, models, walks, fps=fps, duration=duration, **compose_options)
    ims = [Image.fromarray(f) for f in frames]
    path = Path(path)
    ims[0].save(path, save_all=True, append_images=ims[1:], duration=int(round(1000 / fps)), loop=0,
                optimize=False)
    return path
