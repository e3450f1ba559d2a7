"""Videos of the scene's animation: the 3-D view's frames and the AR photo's, written as MP4 or GIF.

The 3-D view's frames are drawn by the numpy renderer
(:func:`creator_nb.pictures.render.render_models`) with the viewport's camera
direction, framed once on the whole motion (every frame's vertices), so the
model never leaves the picture and the camera does not jump. The AR photo's
frames are :func:`creator_nb.pictures.ar_render.compose` at each time, the
models posed as every view shows them (:func:`~creator_nb.pipelines.animate.playback.shown_vertices`)
and the walking copies where their walks put them. :func:`creator_nb.io.video.write_video`
writes the file.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from creator_nb.constants import FPS
from creator_nb.errors import ExportError

__all__ = ["frame_times", "view_frames", "photo_frames", "export_video", "VIDEO_SOURCES"]

#: What a video shows: the 3-D view's animation, or the AR photo's.
VIDEO_SOURCES = ("view", "photo")

#: Progress fractions: frames are drawn up to this, the file is written after.
_DRAWN = 0.9


def _clip(scene, clip):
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


def _shapes(scene, clip, t):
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

    clip = _clip(scene, clip)
    times = frame_times(clip, fps)
    models = [m for m in scene.models if m.V is not None and m.F is not None]
    if not models:
        raise ExportError("there is no model to film.", "Make a 3D model first.")
    shapes = [[U for U, m in zip(_shapes(scene, clip, t), scene.models) if m in models] for t in times]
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
            progress(_DRAWN * (k + 1) / len(times))
    return frames


def photo_frames(scene, clip=None, *, fps=FPS, progress=None, **compose_options) -> np.ndarray:
    """The AR photo's animation: the photo with the placed models at each time step.

    Parameters
    ----------
    scene : Scene
        With ``scene.ar`` holding a photo, a plane and placements.
    clip : Clip, optional
        The models' clip (default: the one the scene plays); walking copies also follow their walks.
    fps : float
    progress : callable(fraction), optional
    **compose_options
        Passed to :func:`creator_nb.pictures.ar_render.compose` (occlusion, shadows...).

    Returns
    -------
    frames : (N, H, W, 4) uint8
        Opaque (the photo is the background).
    """
    from creator_nb.pictures.ar_render import compose
    from creator_nb.pipelines.ar.walk import walking_at

    ar = scene.ar
    if ar is None or ar.plane is None or not ar.placements:
        raise ExportError("there is no model placed in a photo to film.",
                          "Open the In a photo tab, add a photo and click to place the model.")
    try:
        clip = _clip(scene, clip)
    except ExportError:
        if not ar.walks:
            raise
        clip = None
    if clip is not None:
        times = frame_times(clip, fps)
    else:
        times = np.arange(max(int(round(max(c.end_time for c in ar.walks.values()) * fps)), 1)) / float(fps)
    frames = None
    for k, t in enumerate(times):
        shapes = _shapes(scene, clip, t) if clip is not None else None
        shown = walking_at(ar, float(t)) if ar.walks else ar
        img = np.asarray(compose(shown, scene.models, shapes=shapes, **compose_options))
        if frames is None:
            frames = np.empty((len(times),) + img.shape[:2] + (4,), np.uint8)
        frames[k, ..., :3] = img[..., :3]
        frames[k, ..., 3] = 255
        if progress is not None:
            progress(_DRAWN * (k + 1) / len(times))
    return frames


def export_video(scene, path, *, source="view", fps=None, width=480, height=480, transparent=False,
                 progress=None, **options) -> Path:
    """Film the scene's animation and write it as MP4 or GIF (by ``path``'s suffix).

    Parameters
    ----------
    scene : Scene
    path : str or os.PathLike
    source : {'view', 'photo'}
        The 3-D view's animation (:func:`view_frames`) or the AR photo's (:func:`photo_frames`).
    fps : float, optional
        Default: the scene's frame rate.
    width, height : int
        The 3-D view's frame size (the photo keeps its own).
    transparent : bool
        A transparent background (GIF of the 3-D view only).
    progress : callable(fraction), optional
    **options
        Passed to :func:`view_frames` or :func:`photo_frames`.

    Returns
    -------
    pathlib.Path
    """
    from creator_nb.io.video import write_video

    if source not in VIDEO_SOURCES:
        raise ExportError(f"a video shows {' or '.join(VIDEO_SOURCES)}, not {source!r}.")
    if transparent and source == "photo":
        raise ExportError("the photo's video cannot be transparent: the photo is its background.",
                          "Turn transparent off, or film the 3-D view.")
    fps = float(scene.fps if fps is None else fps)
    if source == "view":
        frames = view_frames(scene, fps=fps, width=width, height=height, transparent=transparent,
                             progress=progress, **options)
    else:
        frames = photo_frames(scene, fps=fps, progress=progress, **options)
    out = write_video(path, frames, fps, transparent=transparent)
    if progress is not None:
        progress(1.0)
    return out
