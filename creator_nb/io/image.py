"""Loading a photo of a paper drawing (MagicToon, Sec. 4.1: "scales the picture with a fixed height of 600 pixels").

:func:`load_drawing` takes a path, raw bytes, a numpy array, a PIL image or the value of an
``ipywidgets.FileUpload`` and returns a :class:`DrawingImage`: an ``(H, W, 3)`` uint8 RGB
picture ``H = height`` pixels tall (600 by default), plus the size of the input in its own,
upright pixel frame and the scale between the two, so results can be mapped back.

* The format is sniffed from the content, never from the file name (a JPEG named ``.png``
  loads as the JPEG it is).
* EXIF orientation is honoured (``PIL.ImageOps.exif_transpose``); the "input frame" is the
  upright picture a viewer shows.
* Grayscale, grayscale+alpha, palette, RGB, RGBA, CMYK and 16-bit images all become 8-bit
  RGB; transparent pixels are composited over white paper.
* Large photos never get decoded at full size when avoidable: JPEGs are decoded at 1/2, 1/4
  or 1/8 scale with ``Image.draft``, and everything is shrunk with ``Image.reduce`` /
  ``resize`` before it becomes a numpy array, so an 8000-px photo stays well within 1 GB.

Every failure (missing file, not an image, truncated data, zero-size array, absurd size)
is an :class:`~creator_nb.errors.ImageError` with a hint.
"""
from __future__ import annotations

import io
import os
import warnings
from pathlib import Path

import numpy as np
from PIL import Image, ImageOps, UnidentifiedImageError

from creator_nb.errors import ImageError
from creator_nb.model.frame import DrawingImage

__all__ = ["load_drawing", "read_image_bytes", "to_rgb8", "from_upload", "WORKING_HEIGHT"]

#: MagicToon scales every drawing to this height (paper, Sec. 4.1).
WORKING_HEIGHT = 600
#: Largest width/height ratio kept at the working height; wider pictures are shrunk further.
MAX_ASPECT = 4.0
#: Refuse inputs with more pixels than this (a decompression bomb, not a photo).
MAX_INPUT_PIXELS = 120_000_000
#: Smallest usable input side, in pixels.
MIN_SIDE = 16


def _target_size(w, h, height, max_aspect=MAX_ASPECT):
    """Working ``(width, height)`` and scale for an upright input of size ``w`` x ``h``."""
    scale = height / h
    if w * scale > max_aspect * height:
        scale = max_aspect * height / w
    tw, th = max(1, round(w * scale)), max(1, round(h * scale))
    return tw, th, scale


def from_upload(value):
    """Bytes and name from an ``ipywidgets.FileUpload`` value (v8 tuple of dicts, v7 dict) or one entry.

    Returns
    -------
    (bytes, str) or None
        The last uploaded file's content and name; None when ``value`` is no upload.

    Raises
    ------
    ImageError
        When the upload holds no file.
    """
    if hasattr(value, "value") and not isinstance(value, (bytes, bytearray, memoryview, np.ndarray)):
        value = value.value  # the widget itself
    if isinstance(value, dict) and "content" not in value:
        value = list(value.values())  # ipywidgets 7: {name: {"content": ...}}
    if isinstance(value, (list, tuple)):
        if len(value) == 0:
            raise ImageError("No file was uploaded.", hint="Choose a photo of your drawing first.")
        value = value[-1]
    if isinstance(value, dict) and "content" in value:
        return bytes(value["content"]), str(value.get("name", "upload"))
    return None




def read_image_bytes(data, name="bytes"):
    """Open encoded image bytes lazily as a PIL image (format sniffed from the content).

    Raises
    ------
    ImageError
        If the bytes are empty or not an image PIL can read.
    """
    if not data:
        raise ImageError(f"{name} is empty.", hint="Choose a PNG or JPEG photo of the drawing.")
    try:
        im = Image.open(io.BytesIO(bytes(data)))
    except UnidentifiedImageError:
        head = bytes(data[:8])
        raise ImageError(
            f"{name} is not an image (it starts with {head!r}).",
            hint="Choose a PNG or JPEG photo of the drawing; the file name's extension does not matter.",
        ) from None
    except Exception as exc:  # PIL raises many kinds of errors on broken headers
        raise ImageError(f"{name} could not be read as an image: {exc}.",
                         hint="The file may be corrupted; take or export the photo again.") from None
    return im


def _open_any(image):
    """PIL image (lazy when possible) or numpy array, and a source name, from any supported input."""
    if isinstance(image, Image.Image):
        return image, "PIL image"
    if isinstance(image, np.ndarray):
        return image, "array"
    if isinstance(image, (bytes, bytearray, memoryview)):
        return read_image_bytes(image, "the uploaded data"), "bytes"
    if isinstance(image, (str, os.PathLike)):
        path = Path(image)
        if not path.exists():
            raise ImageError(f"There is no file {str(path)!r}.", hint="Check the path of the photo.")
        if path.is_dir():
            raise ImageError(f"{str(path)!r} is a folder, not an image file.", hint="Give the path of a photo.")
        if path.stat().st_size == 0:
            raise ImageError(f"{path.name} is empty.", hint="Choose a PNG or JPEG photo of the drawing.")
        try:
            im = Image.open(path)
        except UnidentifiedImageError:
            with open(path, "rb") as fh:
                head = fh.read(8)
            raise ImageError(
                f"{path.name} is not an image (it starts with {head!r}).",
                hint="Choose a PNG or JPEG photo of the drawing; the extension does not matter, the content does.",
            ) from None
        except Exception as exc:
            raise ImageError(f"{path.name} could not be opened: {exc}.",
                             hint="The file may be corrupted; export the photo again.") from None
        return im, path.name
    upload = from_upload(image)
    if upload is not None:
        data, name = upload
        return read_image_bytes(data, name), name
    raise ImageError(
        f"Cannot use a {type(image).__name__} as a drawing.",
        hint="Give a file path, image bytes, a numpy array (H, W[, 3|4]) or a FileUpload widget.",
    )


def to_rgb8(arr):
    """Normalise an image array to ``(H, W, 3)`` uint8 RGB.

    Parameters
    ----------
    arr : (H, W), (H, W, 1), (H, W, 2), (H, W, 3) or (H, W, 4) array
        uint8, uint16 (16-bit), other integers (scaled by their maximum), bool, or float in
        [0, 1]. Alpha (2 or 4 channels) is composited over white.

    Returns
    -------
    (H, W, 3) uint8
    """
    a = np.asarray(arr)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] not in (2, 3, 4)):
        raise ImageError(f"An image array must be (H, W), (H, W, 3) or (H, W, 4); got shape {a.shape}.",
                         hint="Pass a grayscale, RGB or RGBA picture.")
    if a.shape[0] < MIN_SIDE or a.shape[1] < MIN_SIDE:
        raise ImageError(f"The image is only {a.shape[1]}x{a.shape[0]} pixels.",
                         hint=f"Use a photo at least {MIN_SIDE} pixels on each side (a few hundred is better).")
    if a.dtype == bool:
        f = a.astype(np.float32)
    elif a.dtype == np.uint8:
        f = None
    elif a.dtype == np.uint16:
        f = a.astype(np.float32) / 65535.0
    elif np.issubdtype(a.dtype, np.integer):
        top = max(int(a.max()), 1)
        f = a.astype(np.float32) / (255.0 if top <= 255 else 65535.0 if top <= 65535 else float(top))
    elif np.issubdtype(a.dtype, np.floating):
        if not np.all(np.isfinite(a)):
            raise ImageError("The image array contains NaN or infinite values.", hint="Pass finite pixel values.")
        f = a.astype(np.float32)
        if f.max() > 1.0 + 1e-6:  # float data given in 0..255
            f = f / 255.0
    else:
        raise ImageError(f"Image arrays of dtype {a.dtype} are not supported.", hint="Use uint8, uint16 or float.")
    u8 = a if f is None else np.clip(f * 255.0 + 0.5, 0, 255).astype(np.uint8)
    if u8.ndim == 2:
        return np.repeat(u8[..., None], 3, axis=2)
    if u8.shape[2] == 2:
        u8 = np.concatenate([np.repeat(u8[..., :1], 3, axis=2), u8[..., 1:]], axis=2)
    if u8.shape[2] == 4:
        alpha = u8[..., 3:4].astype(np.float32) / 255.0
        if np.all(alpha >= 1.0):
            return np.ascontiguousarray(u8[..., :3])
        rgb = u8[..., :3].astype(np.float32) * alpha + 255.0 * (1.0 - alpha)
        return (rgb + 0.5).astype(np.uint8)
    return np.ascontiguousarray(u8)


def _pil_to_rgb8(im):
    """Convert a loaded PIL image of any mode to (H, W, 3) uint8 (alpha over white)."""
    if im.mode in ("I;16", "I;16B", "I;16L", "I;16N", "I"):
        a = np.asarray(im)
        return to_rgb8(a.astype(np.uint16) if a.max() <= 65535 else a)
    if im.mode == "F":
        a = np.asarray(im, dtype=np.float32)
        return to_rgb8(a / max(float(a.max()), 1.0) if a.max() > 1 else a)
    if im.mode in ("RGBA", "LA", "PA") or (im.mode == "P" and "transparency" in im.info):
        return to_rgb8(np.asarray(im.convert("RGBA")))
    return to_rgb8(np.asarray(im.convert("RGB")))


def _resize_pil(im, tw, th):
    """Shrink or enlarge a PIL image to ``(tw, th)``, reducing by an integer factor first (cheap, low memory)."""
    if im.mode in ("I;16", "I;16B", "I;16L", "I;16N"):
        im = im.convert("I")
    factor = int(min(im.width / tw, im.height / th))
    if factor >= 2:
        im = im.reduce(factor)
    if im.size != (tw, th):
        im = im.resize((tw, th), Image.Resampling.LANCZOS if im.width > tw else Image.Resampling.BICUBIC)
    return im


def load_drawing(image, *, height=WORKING_HEIGHT, max_aspect=MAX_ASPECT) -> DrawingImage:
    """Load a drawing and scale it to a fixed working height (paper: 600 px).

    Parameters
    ----------
    image : str, Path, bytes, numpy array, PIL.Image.Image, or FileUpload widget / value
        The photo. Arrays are (H, W), (H, W, 3) or (H, W, 4), uint8, uint16 or float in [0, 1],
        already upright. Files and bytes may be any format PIL reads (PNG, JPEG, ...).
    height : int, optional
        Working height in pixels (600, as in MagicToon).
    max_aspect : float, optional
        Pictures wider than ``max_aspect * height`` are shrunk further so the working width
        stays at most ``max_aspect * height`` (a warning says so).

    Returns
    -------
    DrawingImage

    Raises
    ------
    ImageError
        Missing, empty, corrupted or non-image input; too small or too large images.
    """
    if isinstance(image, DrawingImage):
        return image
    src, name = _open_any(image)
    if isinstance(src, np.ndarray):
        rgb_full = to_rgb8(src)
        h0, w0 = rgb_full.shape[:2]
        tw, th, scale = _target_size(w0, h0, height, max_aspect)
        rgb = rgb_full if (tw, th) == (w0, h0) else np.asarray(
            _resize_pil(Image.fromarray(rgb_full), tw, th))
        return _finish(rgb, (w0, h0), scale, name, height, max_aspect)

    im = src
    try:
        w_raw, h_raw = im.size
        if w_raw * h_raw > MAX_INPUT_PIXELS:
            raise ImageError(
                f"{name} is {w_raw}x{h_raw} pixels, too large to be a photo of a drawing.",
                hint=f"Use a picture of at most {MAX_INPUT_PIXELS // 1_000_000} megapixels.")
        if min(w_raw, h_raw) < MIN_SIDE:
            raise ImageError(f"{name} is only {w_raw}x{h_raw} pixels.",
                             hint=f"Use a photo at least {MIN_SIDE} pixels on each side.")
        try:
            orientation = int(im.getexif().get(0x0112, 1))
        except Exception:
            orientation = 1
        swapped = orientation in (5, 6, 7, 8)
        w0, h0 = (h_raw, w_raw) if swapped else (w_raw, h_raw)
        tw, th, scale = _target_size(w0, h0, height, max_aspect)
        if im.format == "JPEG":
            # Decode at 1/2, 1/4 or 1/8 scale straight from the DCT: far less memory and time.
            req = (th, tw) if swapped else (tw, th)
            im.draft("RGB", req)
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            im.load()
        im = ImageOps.exif_transpose(im)
        im = _resize_pil(im, tw, th)
        rgb = _pil_to_rgb8(im)
    except ImageError:
        raise
    except (Image.DecompressionBombError, Image.DecompressionBombWarning):
        raise ImageError(f"{name} is too large to be a photo of a drawing.",
                         hint="Use a picture of a few megapixels.") from None
    except (OSError, SyntaxError, ValueError, EOFError) as exc:
        raise ImageError(f"{name} is damaged and cannot be decoded ({exc}).",
                         hint="The file is probably truncated or corrupted; take or export the photo again.") from None
    return _finish(rgb, (w0, h0), scale, name, height, max_aspect)


def _finish(rgb, input_size, scale, name, height, max_aspect):
    if rgb.shape[1] >= max_aspect * height - 1 and input_size[0] * height / input_size[1] > max_aspect * height:
        warnings.warn(f"{name} is very wide ({input_size[0]}x{input_size[1]}); it was shrunk to "
                      f"{rgb.shape[1]}x{rgb.shape[0]} instead of {height} px high.", stacklevel=3)
    return DrawingImage(rgb=np.ascontiguousarray(rgb), input_size=tuple(int(v) for v in input_size),
                        scale=float(scale), source=name)
