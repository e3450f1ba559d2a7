"""Checks of user input at the boundary of the pipelines.

Every public pipeline function (:func:`creator_nb.pipelines.sketch.modeling.from_strokes`,
:func:`creator_nb.pipelines.sketch.modeling.model_from_loops`) passes its arguments through
these helpers before doing any work, so a wrong type or an out-of-range
value ends in a :class:`~creator_nb.errors.OptionError` (or, for strokes, an
:class:`~creator_nb.errors.InvalidStrokeError`) that names the argument and
its allowed range, never in a numpy traceback, a hang or a silently wrong
model.
"""
from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from creator_nb.constants import MAX_IMAGE_PIXELS
from creator_nb.errors import ImageError, InvalidStrokeError, OptionError

__all__ = ["Range", "check_number", "check_choice", "check_flag", "check_points", "as_rgba_image",
           "MAX_COORDINATE"]

#: Largest magnitude of a stroke coordinate, in pixels (beyond it sizes overflow).
MAX_COORDINATE = 1e12


@dataclass(frozen=True)
class Range:
    """Allowed values of a numeric option: ``lo <= value <= hi`` (``lo < value`` when ``lo_open``)."""

    lo: float
    hi: float
    integer: bool = False
    lo_open: bool = False
    why: str = ""

    def describe(self) -> str:
        kind = "a whole number" if self.integer else "a number"
        left = "greater than" if self.lo_open else "from"
        return f"{kind} {left} {self.lo:g} {'up ' if self.lo_open else ''}to {self.hi:g}"


def check_number(value, name: str, allowed: Range):
    """``value`` as a float (or int), or an OptionError naming ``name`` and ``allowed``.

    Parameters
    ----------
    value : object
        Python or numpy number; bools and strings are refused.
    name : str
        The argument's name, as the caller wrote it.
    allowed : Range

    Returns
    -------
    float, or int when ``allowed.integer``
    """
    hint = f"Use {allowed.describe()}." + (f" {allowed.why}" if allowed.why else "")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise OptionError(f"{name} must be {allowed.describe()}, not {type(value).__name__} {value!r:.40}.",
                          hint, argument=name)
    v = float(value)
    if not np.isfinite(v):
        raise OptionError(f"{name} is {v}, not a finite number.", hint, argument=name)
    if allowed.integer and v != int(v):
        raise OptionError(f"{name} must be a whole number, not {v:g}.", hint, argument=name)
    low = v <= allowed.lo if allowed.lo_open else v < allowed.lo
    if low or v > allowed.hi:
        raise OptionError(f"{name}={v:g} is out of range.", hint, argument=name)
    return int(v) if allowed.integer else v


def check_choice(value, name: str, options):
    """``value`` if it is one of ``options``, else an OptionError naming ``name``."""
    if not isinstance(value, str) or value not in options:
        raise OptionError(f"Unknown {name} {value!r:.40}.", f"Use one of {', '.join(map(repr, options))}.",
                          argument=name)
    return value


def check_flag(value, name: str) -> bool:
    """A bool (Python or numpy), else an OptionError: ``"abc"`` is not silently true."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral) and value in (0, 1):
        return bool(value)
    raise OptionError(f"{name} must be True or False, not {value!r:.40}.", f"Pass {name}=True or {name}=False.",
                      argument=name)


def check_points(raw, label: str) -> np.ndarray:
    """One stroke's points as a finite ``(k, 2)`` float64 array.

    Parameters
    ----------
    raw : array_like
        Nested sequence or array of numbers.
    label : str
        How to name the stroke in a message ("stroke 3").

    Returns
    -------
    (k, 2) float64 array (a new array; the input is not modified)

    Raises
    ------
    InvalidStrokeError
        Strings, dicts, ragged lists, other shapes, NaN or infinite values.
    """
    hint = "Pass each stroke as a (k, 2) array or a list of (x, y) pairs of canvas pixels."
    if isinstance(raw, (str, bytes, dict)) or raw is None:
        raise InvalidStrokeError(f"{label.capitalize()} is a {type(raw).__name__}, not a list of (x, y) points.",
                                 hint)
    try:
        P = np.array(raw, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidStrokeError(f"{label.capitalize()} is not a list of (x, y) numbers "
                                 "(some points are not pairs of numbers).", hint) from None
    if P.ndim == 1 and P.size == 2:
        P = P.reshape(1, 2)
    if P.ndim != 2 or P.shape[1] != 2:
        raise InvalidStrokeError(f"{label.capitalize()} has shape {P.shape}, not (k, 2).", hint)
    bad = ~np.isfinite(P).all(axis=1)
    if bad.any():
        raise InvalidStrokeError(
            f"{label.capitalize()} has {int(bad.sum())} point(s) that are not numbers (NaN or infinite), "
            f"first at point {int(np.flatnonzero(bad)[0])}.", "Remove those points or redraw the stroke.")
    if len(P) and np.abs(P).max() > MAX_COORDINATE:
        raise InvalidStrokeError(f"{label.capitalize()} has coordinates beyond {MAX_COORDINATE:g} px.",
                                 "Scale the drawing to canvas pixels first.")
    return P


def as_rgba_image(image, name: str = "image") -> np.ndarray:
    """An image in any common numeric form as ``(h, w, 4)`` uint8 RGBA.

    Parameters
    ----------
    image : array_like
        ``(h, w)`` grey, ``(h, w, 1)``, ``(h, w, 2)`` grey + alpha, ``(h, w, 3)``
        RGB or ``(h, w, 4)`` RGBA, of dtype uint8, bool (white where True),
        uint16 (0-65535, scaled by 255/65535), a wider integer (0-255, or
        0-65535 when any value exceeds 255), or float: values in [0, 1] are scaled by 255, values
        up to 255 are taken as 0-255.

    Returns
    -------
    (h, w, 4) uint8 array (a copy)

    Raises
    ------
    ImageError
        Wrong shape, empty, too large, NaN, negative or out-of-range values,
        or not numbers at all; the message names ``name``.
    """
    try:
        img = np.asarray(image)
    except Exception:  # noqa: BLE001 - anything that is not array-like
        img = None
    if img is None or img.dtype == object or not (np.issubdtype(img.dtype, np.number) or img.dtype == bool):
        raise ImageError(f"{name} must be an array of pixel values, not {type(image).__name__}.",
                         "Pass an (h, w, 3) or (h, w, 4) uint8 array.")
    if img.ndim == 2:
        img = img[..., None]
    if img.ndim != 3 or img.shape[2] not in (1, 2, 3, 4) or img.shape[0] == 0 or img.shape[1] == 0:
        raise ImageError(f"{name} has shape {np.shape(image)}; expected (h, w), (h, w, 3) or (h, w, 4).",
                         "Pass an RGB or RGBA image array.")
    if img.shape[0] * img.shape[1] > MAX_IMAGE_PIXELS:
        raise ImageError(f"{name} is {img.shape[1]} x {img.shape[0]} pixels, larger than the "
                         f"{MAX_IMAGE_PIXELS} pixels allowed.", "Scale the image down first.")
    if np.iscomplexobj(img):
        raise ImageError(f"{name} has complex values.", "Pass real pixel values.")
    if img.dtype == bool:
        out = img.astype(np.uint8) * 255
    elif img.dtype == np.uint8:
        out = img
    else:
        f = img.astype(np.float64)
        if not np.isfinite(f).all():
            raise ImageError(f"{name} has NaN or infinite pixel values.", "Replace them before passing the image.")
        lo, hi = float(f.min()), float(f.max())
        if lo < 0:
            raise ImageError(f"{name} has negative pixel values (down to {lo:g}).",
                             "Pass values from 0 to 1 (float) or 0 to 255.")
        if np.issubdtype(img.dtype, np.floating):
            if hi <= 1.0:
                f = f * 255.0
            elif hi > 255.0:
                raise ImageError(f"{name} has float values up to {hi:g}; expected 0-1 or 0-255.",
                                 "Divide by the image's maximum first.")
        elif img.dtype == np.uint16 or hi > 255:
            if hi > 65535:
                raise ImageError(f"{name} has values up to {hi:g}, more than 16 bits.",
                                 "Pass 8-bit or 16-bit pixel values.")
            f = f * (255.0 / 65535.0)
        out = np.clip(np.rint(f), 0, 255).astype(np.uint8)
    c = out.shape[2]
    rgba = np.empty(out.shape[:2] + (4,), dtype=np.uint8)
    if c in (1, 2):
        rgba[..., :3] = out[..., :1]
    else:
        rgba[..., :3] = out[..., :3]
    rgba[..., 3] = out[..., -1] if c in (2, 4) else 255
    return rgba
