"""Animated GIF and MP4 files from rendered RGBA frames, written atomically.

GIF keeps the frames' alpha as transparency (one palette entry is reserved for it); MP4
(H.264 through imageio with the ffmpeg binary that the ``imageio-ffmpeg`` wheel ships) has
no alpha, so frames are composited on white first.
"""
from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

import numpy as np

from creator_nb.errors import ExportError
from creator_nb.io.atomic import write_atomic

__all__ = ["write_video", "VIDEO_FORMATS"]

#: File suffixes :func:`write_video` writes.
VIDEO_FORMATS = (".gif", ".mp4")

_TRANSPARENT = 255   # the GIF palette index kept for transparent pixels


def _check_frames(frames) -> np.ndarray:
    F = np.asarray(frames)
    if F.ndim != 4 or F.shape[-1] != 4 or F.dtype != np.uint8 or not len(F):
        raise ExportError(f"video frames must be an (N, H, W, 4) uint8 array, not {F.dtype} {F.shape}.",
                          "Render the frames as RGBA, e.g. with creator_nb.pipelines.animate.preview.clip_frames.")
    return F


def _on_white(F):
    a = F[..., 3:4].astype(np.float32) / 255.0
    return np.round(F[..., :3] * a + 255.0 * (1.0 - a)).astype(np.uint8)


def _gif_bytes(F, fps, transparent):
    from PIL import Image

    ims = []
    for f in F:
        if transparent:
            rgb = Image.fromarray(np.ascontiguousarray(f[..., :3]))
            p = rgb.quantize(colors=255, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
            idx = np.array(p)
            idx[f[..., 3] < 128] = _TRANSPARENT
            pal = (p.getpalette() or [])[:255 * 3]
            pal += [0] * (256 * 3 - len(pal))
            im = Image.fromarray(idx, mode="P")
            im.putpalette(pal)
            im.info["transparency"] = _TRANSPARENT
        else:
            im = Image.fromarray(_on_white(f))
        ims.append(im)
    buf = io.BytesIO()
    extra = {"transparency": _TRANSPARENT} if transparent else {}
    ims[0].save(buf, format="GIF", save_all=True, append_images=ims[1:], duration=int(round(1000 / fps)),
                loop=0, disposal=2, optimize=False, **extra)
    return buf.getvalue()


def _mp4(path, F, fps):
    import imageio.v2 as imageio

    rgb = _on_white(F)
    h, w = rgb.shape[1:3]
    if h % 2 or w % 2:                      # yuv420p needs even sides: repeat the last row/column
        rgb = np.pad(rgb, ((0, 0), (0, h % 2), (0, w % 2), (0, 0)), mode="edge")
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".mp4")
    os.close(fd)
    try:
        writer = imageio.get_writer(tmp, format="FFMPEG", mode="I", fps=float(fps), codec="libx264",
                                    pixelformat="yuv420p", macro_block_size=1, ffmpeg_log_level="error",
                                    output_params=["-map_metadata", "-1", "-fflags", "+bitexact"])
        try:
            for f in rgb:
                writer.append_data(f)
        finally:
            writer.close()
        os.replace(tmp, path)
        tmp = None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)


def write_video(path, frames, fps, transparent=False):
    """Write frames as an animated GIF or an MP4 video (from the suffix), atomically.

    Parameters
    ----------
    path : str or os.PathLike
        ``.gif`` or ``.mp4``.
    frames : (N, H, W, 4) uint8
        RGBA frames.
    fps : float
        Frames per second.
    transparent : bool
        GIF only: pixels with alpha below 128 become transparent (else every frame is
        composited on white). MP4 is always composited on white.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ExportError
        Frames of the wrong shape or type, an unknown suffix, or an unwritable place (nothing
        is left at ``path`` then; an existing file there stays as it was).
    """
    path = Path(path)
    F = _check_frames(frames)
    if not np.isfinite(fps) or fps <= 0:
        raise ExportError(f"fps must be a positive number, not {fps!r}.", "Use e.g. 12 frames per second.")
    kind = path.suffix.lower()
    if kind == ".gif":
        return write_atomic(path, _gif_bytes(F, fps, transparent), ExportError)
    if kind != ".mp4":
        raise ExportError(f"cannot write video as {path.suffix or 'a file without a suffix'}.",
                          f"Use a name ending in {' or '.join(VIDEO_FORMATS)}.")
    try:
        import imageio_ffmpeg  # noqa: F401  (the ffmpeg binary)
    except ImportError:
        raise ExportError("MP4 needs the imageio-ffmpeg package.",
                          "pip install imageio-ffmpeg (its wheel ships ffmpeg), or write a .gif.") from None
    if path.is_dir():
        raise ExportError(f"{path} is a folder, not a file name.", "Give a file name such as 'clip.mp4'.")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        _mp4(path, F, fps)
    except OSError as exc:
        raise ExportError(f"could not write {path}: {exc.strerror or exc}.",
                          "Check that the folder exists and that you may write there.") from None
    return path
