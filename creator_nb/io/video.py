"""Video files of rendered frames: MP4 (H.264 through the ffmpeg that the imageio-ffmpeg wheel ships) and
animated GIF, optionally with a transparent background.

:func:`write_video` takes the frames as one ``(N, H, W, 4)`` uint8 array (RGBA, as
:func:`creator_nb.pictures.render.render_models` draws them with ``background=None``) and picks the
format from the file's suffix. Files appear atomically: a temporary file in the same folder is
renamed when complete, so a failed write leaves nothing half written.
"""
from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

import numpy as np

from creator_nb.constants import MAX_FPS, MIN_FPS
from creator_nb.errors import ExportError
from creator_nb.io.atomic import write_atomic

__all__ = ["write_video", "VIDEO_FORMATS", "ALPHA_CUTOFF"]

#: File suffixes :func:`write_video` writes.
VIDEO_FORMATS = (".mp4", ".gif")

#: A pixel whose alpha is below this is transparent in a GIF (GIF has one transparent colour, no blending).
ALPHA_CUTOFF = 128

#: MP4 has no alpha: its frames are drawn over this colour (white, as a page).
_MATTE = np.array([255, 255, 255], np.float64)

#: The GIF palette index kept for the transparent colour.
_CLEAR = 255


def _check_frames(frames) -> np.ndarray:
    F = np.asarray(frames)
    if F.ndim != 4 or F.shape[-1] != 4 or F.shape[0] < 1 or F.shape[1] < 2 or F.shape[2] < 2:
        raise ExportError(f"video frames must be an (N, H, W, 4) RGBA array with N >= 1, got shape {F.shape}.",
                          "Render the frames with creator_nb.pictures.render.render_models (RGBA).")
    if F.dtype != np.uint8:
        raise ExportError(f"video frames must be uint8 (0-255), got {F.dtype}.",
                          "Convert with np.clip(frames, 0, 255).astype(np.uint8).")
    return F


def _over_matte(F) -> np.ndarray:
    """(N, H, W, 3) uint8: the frames drawn over :data:`_MATTE` by their alpha."""
    a = F[..., 3:4].astype(np.float64) / 255.0
    return np.round(F[..., :3] * a + _MATTE * (1.0 - a)).astype(np.uint8)


def _gif_bytes(F, fps, transparent) -> bytes:
    from PIL import Image

    frames = []
    for f in F:
        rgb = _over_matte(f[None])[0] if not transparent else f[..., :3]
        # one palette per frame; index 255 stays free for the transparent colour
        im = Image.fromarray(np.ascontiguousarray(rgb)).quantize(colors=255 if transparent else 256,
                                                                  method=Image.Quantize.MEDIANCUT, dither=0)
        if transparent:
            idx = np.asarray(im).copy()
            idx[f[..., 3] < ALPHA_CUTOFF] = _CLEAR
            pal = im.getpalette()[: 3 * 255]
            pal += [0] * (3 * 255 - len(pal)) + [0, 0, 0]
            im = Image.fromarray(idx, mode="P")
            im.putpalette(pal)
            im.info["transparency"] = _CLEAR
        frames.append(im)
    buf = io.BytesIO()
    extra = {"transparency": _CLEAR, "disposal": 2} if transparent else {}
    frames[0].save(buf, format="GIF", save_all=True, append_images=frames[1:], loop=0, optimize=False,
                   duration=max(int(round(1000.0 / fps)), 10), **extra)
    return buf.getvalue()


def _write_mp4(path: Path, F, fps) -> None:
    import imageio_ffmpeg

    rgb = _over_matte(F)
    n, h, w, _ = rgb.shape
    # H.264 in yuv420p needs even sides: repeat the last row / column
    ph, pw = h % 2, w % 2
    if ph or pw:
        rgb = np.pad(rgb, ((0, 0), (0, ph), (0, pw), (0, 0)), mode="edge")
    if path.is_dir():
        raise ExportError(f"{path} is a folder, not a file name.", "Give a file name such as 'motion.mp4'.")
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".mp4")
        os.close(fd)
        writer = imageio_ffmpeg.write_frames(tmp, (w + pw, h + ph), fps=float(fps), codec="libx264",
                                             pix_fmt_in="rgb24", pix_fmt_out="yuv420p", quality=7,
                                             macro_block_size=1, ffmpeg_log_level="error")
        writer.send(None)
        for f in rgb:
            writer.send(np.ascontiguousarray(f))
        writer.close()
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise ExportError(f"could not write {path}: {exc.strerror or exc}.",
                          "Check that the folder exists and that you may write there.") from None
    except RuntimeError as exc:          # ffmpeg failed (a full disk, a broken pipe)
        raise ExportError(f"ffmpeg could not write {path}: {str(exc).strip().splitlines()[-1:]}.",
                          "Try another folder, or write a GIF instead.") from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)


def write_video(path, frames, fps, transparent=False) -> Path:
    """Write frames as an MP4 or GIF video (chosen by ``path``'s suffix), atomically.

    Parameters
    ----------
    path : str or os.PathLike
        Ends in ``.mp4`` or ``.gif``.
    frames : (N, H, W, 4) uint8
        RGBA frames, top row first. For MP4 (which has no alpha) they are drawn over white.
    fps : float
        Frames per second.
    transparent : bool
        GIF only: pixels whose alpha is below :data:`ALPHA_CUTOFF` are transparent; the others opaque.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ExportError
        Frames of the wrong shape or type, an unknown suffix, a transparent MP4, a bad frame rate,
        or a file that cannot be written (an existing file stays as it was).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in VIDEO_FORMATS:
        raise ExportError(f"cannot write a video as {path.name!r}: the name must end in "
                          f"{' or '.join(VIDEO_FORMATS)}.", "Name the file e.g. 'motion.mp4' or 'motion.gif'.")
    try:
        fps = float(fps)
    except (TypeError, ValueError):
        fps = float("nan")
    if not (np.isfinite(fps) and MIN_FPS <= fps <= MAX_FPS):
        raise ExportError(f"a video's frame rate must be between {MIN_FPS:g} and {MAX_FPS:g} fps, got {fps!r}.",
                          "Use the scene's frame rate (24).")
    F = _check_frames(frames)
    if suffix == ".gif":
        return write_atomic(path, _gif_bytes(F, fps, bool(transparent)), ExportError)
    if transparent:
        raise ExportError("an MP4 video cannot have a transparent background.",
                          "Write a GIF for a transparent background, or leave transparent off.")
    _write_mp4(path, F, fps)
    return path
