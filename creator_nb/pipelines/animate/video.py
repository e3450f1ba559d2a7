"""The 3-D view's animation as frames, for a video (:func:`creator_nb.pipelines.video.export_video`).

The frames are drawn by the numpy renderer
(:func:`creator_nb.pictures.render.render_models`) with the viewport's camera
direction, framed once on the whole motion (every frame's vertices), so the
model never leaves the picture and the camera does not jump.
"""
from __future__ import annotations


import numpy as np

from creator_nb.constants import FPS
from creator_nb.errors import ExportError

__all__ = ["frame_times", "view_frames", "DRAWN", "clip_to_film", "shapes_at"]

#: Progress fractions: frames are drawn up to this, the file is written after.
DRAWN = 0.9


def clip_to_film(scene, clip=None):
    """``clip``, or the clip the scene plays; an ExportError when there is none with keys."""
    from creator_nb.pipelines.animate.playback import active_clip
    clip = active_clip(scene) if clip is None else clip
    if clip is None or clip.is_empty:
        raise ExportError("there is no animation to film: the scene has no clip with keys.",
                          "Give the model a move (Animate, a motion, or keys on the timeline) first.")
    return clip


def frame_times(clip, fps=FPS) -> np.ndarray:
    """(N,) seconds of one playthrough of ``clip`` at ``fps`` (a looping clip's last frame is its first)."""
    end = float(clip.end_time)
    n = max(int(round(end * fps)), 1) + (0 if clip.loop else 1)
    return np.arange(n) / float(fps)


def shapes_at(scene, clip, t):
    """Each scene model's vertices ``(n, 3)`` at time ``t`` (those ``clip`` animates posed and moved by it)."""
    from creator_nb.pipelines.animate.playback import vertices_at
    out = []
    for m in scene.models:
        if m.V is None:
            out.append(None)
            continue
        out.append(vertices_at(m, clip if clip.animates(m) else None, float(t)))
    return out


def view_frames(scene, clip=None, *, fps=FPS, width=480, height=480, transparent=False, camera=None,
                progress=None) -> np.ndarray:
    """The 3-D view's animation, one rendered frame per time step.

    Parameters
    ----------
    scene : Scene
    clip : Clip, optional
        Default: the clip the scene plays (``scene.clip_index``).
    fps : float
    width, height : int
        Pixels.
    transparent : bool
        A transparent background (alpha 0) instead of the viewport's colour.
    camera : Camera, optional
        Its direction is kept; it is moved to frame the whole motion. Default: the viewport's.
    progress : callable(fraction), optional

    Returns
    -------
    frames : (N, H, W, 4) uint8
    """
    from creator_nb.model.scene import Model
    from creator_nb.pictures.render import BACKGROUND, render_models
    from creator_nb.pictures.view_setup import DEFAULT_CAMERA

    clip = clip_to_film(scene, clip)
    times = frame_times(clip, fps)
    models = [m for m in scene.models if m.V is not None and m.F is not None]
    if not models:
        raise ExportError("there is no model to film.", "Make a 3D model first.")
    shapes = [[U for U, m in zip(shapes_at(scene, clip, t), scene.models) if m in models] for t in times]
    everywhere = np.vstack([U for frame in shapes for U in frame])
    cam = (camera or DEFAULT_CAMERA).fit(everywhere, aspect=width / height)
    frames = np.empty((len(times), height, width, 4), np.uint8)
    for k, frame in enumerate(shapes):
        copies = []
        for m, U in zip(models, frame):
            c = Model(name=m.name, meta=dict(m.meta))
            c.set_geometry(U, np.asarray(m.F), None if m.UV is None else np.asarray(m.UV))
            if m.texture is not None:
                c.texture = m.texture
            copies.append(c)
        frames[k] = render_models(copies, width=width, height=height, camera=cam,
                                  background=None if transparent else BACKGROUND)
        if progress is not None:
            progress(DRAWN * (k + 1) / len(times))
    return frames
