"""Still frames and animated GIF previews of a clip, drawn by the numpy renderer.

For notebooks, reports and sharing where WebGL is not available: each frame
poses the clip's models (skinning and the whole-model transform, on copies: the
scene is not changed) and renders them as the viewport shows them.
"""
from __future__ import annotations

import io

import numpy as np
from PIL import Image

from creator_nb.constants import PREVIEW_FPS
from creator_nb.errors import ExportError
from creator_nb.io.atomic import write_atomic

__all__ = ["posed_copy", "clip_frames", "write_gif"]


def posed_copy(model, clip, t):
    """A plain copy of ``model`` as it looks at time ``t`` of ``clip`` (the model is unchanged)."""
    from creator_nb.pipelines.animate.playback import vertices_at
    from creator_nb.model.scene import Model

    V = vertices_at(model, clip, t)
    out = Model(name=model.name, meta=dict(model.meta))
    out.set_geometry(V, np.asarray(model.F), None if model.UV is None else np.asarray(model.UV))
    if model.texture is not None:
        out.texture = model.texture
    return out


def _targets(scene, clip):
    models = list(getattr(scene, "models", [scene]))
    out = []
    for m in models:
        if not clip.drives(m):
            continue
        out.append(m)
    return out


def clip_frames(scene, clip=None, times=None, fps=PREVIEW_FPS, others=True, **render_options):
    """RGBA frames of a clip.

    Parameters
    ----------
    scene : Scene or Model
    clip : Clip, optional
        Default ``scene.clips[0]``.
    times : (f,) array_like, optional
        Seconds; default one playthrough at ``fps``.
    fps : float
    others : bool
        Also draw the scene's models the clip does not animate.
    **render_options
        Passed to :func:`creator_nb.pictures.render.render_models` (width, height, camera...).

    Returns
    -------
    list of (h, w, 4) uint8
    """
    from creator_nb.pictures.render import render_models

    if clip is None:
        clips = [c for c in getattr(scene, "clips", []) if hasattr(c, "joint_names")]
        if not clips:
            raise ExportError("the scene has no clip to preview.", "Add or make a clip first.")
        clip = clips[0]
    if clip.is_empty:
        raise ExportError(f"clip {clip.name!r} has no keys.", "Set a key first.")
    if times is None:
        n = max(int(round(clip.end_time * fps)), 1) + (0 if clip.loop else 1)
        times = np.arange(n) / fps
    animated = _targets(scene, clip)
    still = [m for m in getattr(scene, "models", []) if m not in animated] if others else []
    return [render_models([posed_copy(m, clip, float(t)) for m in animated] + still, **render_options)
            for t in np.atleast_1d(times)]


def write_gif(scene, path, clip=None, fps=PREVIEW_FPS, size=240, progress=None, **render_options):
    """Write an animated GIF preview of a clip, atomically.

    Parameters
    ----------
    scene : Scene or Model
    path : str or os.PathLike
    clip : Clip, optional
    fps : float
        Frames per second of the preview.
    size : int
        Width and height in pixels (unless ``width``/``height`` are given).

    Returns
    -------
    pathlib.Path
    """
    render_options.setdefault("width", size)
    render_options.setdefault("height", size)
    frames = clip_frames(scene, clip, fps=fps, **render_options)
    ims = [Image.fromarray(f).convert("RGB") for f in frames]
    buf = io.BytesIO()
    loop = clip.loop if clip is not None else True
    ims[0].save(buf, format="GIF", save_all=True, append_images=ims[1:], duration=int(round(1000 / fps)),
                loop=0 if loop else 1, disposal=2)
    return write_atomic(path, buf.getvalue(), ExportError)
