"""Videos of the scene's animation: the 3-D view's or the AR photo's, written as MP4 or GIF.

The 3-D view's frames come from :func:`creator_nb.pipelines.animate.video.view_frames`
(the numpy renderer, framed on the whole motion). The AR photo's frames are
:func:`creator_nb.pictures.ar_render.compose` at each time step, the models posed as every
view shows them and the walking copies where their walks put them
(:func:`creator_nb.pipelines.ar.walk.walking_at`). :func:`creator_nb.io.video.write_video`
writes the file. (A module of its own: it joins the animate and AR pipelines.)
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from creator_nb.constants import FPS
from creator_nb.errors import ExportError
from creator_nb.pipelines.animate.video import DRAWN, clip_to_film, frame_times, shapes_at, view_frames

__all__ = ["photo_frames", "export_video", "VIDEO_SOURCES"]

#: What a video shows: the 3-D view's animation, or the AR photo's.
VIDEO_SOURCES = ("view", "photo")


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
        clip = clip_to_film(scene, clip)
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
        shapes = shapes_at(scene, clip, t) if clip is not None else None
        shown = walking_at(ar, float(t)) if ar.walks else ar
        img = np.asarray(compose(shown, scene.models, shapes=shapes, **compose_options))
        if frames is None:
            frames = np.empty((len(times),) + img.shape[:2] + (4,), np.uint8)
        frames[k, ..., :3] = img[..., :3]
        frames[k, ..., 3] = 255
        if progress is not None:
            progress(DRAWN * (k + 1) / len(times))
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
