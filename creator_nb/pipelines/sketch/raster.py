"""Rendering a drawing's strokes into an RGBA image (the texture source).

Pen strokes are drawn with round joints and caps at their width and colour;
a fill paints the connected area of one colour under its point (a paint
bucket), bounded by the pen lines drawn before it, in drawing order. Lines
are not anti-aliased, so a fill's edge is exact.
"""
from __future__ import annotations

import numpy as np
from PIL import Image, ImageDraw
from skimage.segmentation import flood

from creator_nb.constants import MAX_IMAGE_PIXELS
from creator_nb.pipelines.checks import Range, check_number
from creator_nb.errors import ImageError

__all__ = ["render_strokes", "DrawingCache", "BACKGROUND", "PEN_WIDTH"]

#: Width in pixels of a stroke given as a bare (k, 2) array.
PEN_WIDTH = 4.0

#: Paper colour of an empty drawing, RGBA.
BACKGROUND = (255, 255, 255, 255)

_SIDE = Range(1, 16384, integer=True)


def _hex(color: str):
    c = color.lstrip("#")
    return tuple(int(c[i:i + 2], 16) for i in (0, 2, 4)) + (255,)


def render_strokes(strokes, width: int, height: int, base=None) -> np.ndarray:
    """Rasterise strokes.

    Parameters
    ----------
    strokes : list of :class:`creator_nb.model.scene.Stroke`
        Or (k, 2) arrays, drawn as default dark pen strokes.
    width, height : int
        Image size in pixels (the canvas size).
    base : (height, width, 4) uint8 array, optional
        Draw on top of this image instead of blank paper.

    Returns
    -------
    (height, width, 4) uint8 array, top row first.

    Raises
    ------
    OptionError
        ``width`` or ``height`` is not a whole number from 1 to 16384.
    ImageError
        The image would exceed :data:`creator_nb.constants.MAX_IMAGE_PIXELS`, or
        ``base`` is not a (height, width, 4) image.
    """
    width = check_number(width, "width", _SIDE)
    height = check_number(height, "height", _SIDE)
    if width * height > MAX_IMAGE_PIXELS:
        raise ImageError(f"A {width} x {height} image is larger than the {MAX_IMAGE_PIXELS} pixels allowed.",
                         "Render a smaller canvas.")
    if base is not None and np.shape(base) != (height, width, 4):
        raise ImageError(f"base has shape {np.shape(base)}, not ({height}, {width}, 4).")
    if base is None:
        img = Image.new("RGBA", (int(width), int(height)), BACKGROUND)
    else:
        img = Image.fromarray(np.ascontiguousarray(base, dtype=np.uint8), "RGBA")
    draw = ImageDraw.Draw(img)
    for s in strokes:
        if isinstance(s, (np.ndarray, list, tuple)):
            pts, color, w, tool = np.asarray(s, float), "#222222", PEN_WIDTH, "pen"
        else:
            pts, color, w, tool = s.points, s.color, s.width, s.tool
        if len(pts) == 0 or not np.isfinite(pts).all():
            continue
        rgba = _hex(color)
        if tool == "fill":
            x, y = (int(round(v)) for v in pts[0])
            if 0 <= x < width and 0 <= y < height and img.getpixel((x, y)) != rgba:  # else nothing changes
                arr = np.array(img)
                packed = arr.view(np.uint32)[..., 0]  # RGBA bytes as one number
                mask = flood(packed, (y, x), tolerance=0)
                arr[mask] = rgba
                img = Image.fromarray(arr, "RGBA")
                draw = ImageDraw.Draw(img)
            continue
        xy = [tuple(p) for p in pts.tolist()]
        r = w / 2.0
        if len(xy) > 1:
            draw.line(xy, fill=rgba, width=max(int(round(w)), 1), joint="curve")
        for p in (xy[0], xy[-1]):
            draw.ellipse([p[0] - r, p[1] - r, p[0] + r, p[1] + r], fill=rgba)
    return np.asarray(img, dtype=np.uint8).copy()


class DrawingCache:
    """Renders a scene's strokes, reusing the last image when strokes were only appended.

    Drawing adds one stroke at a time; re-rendering every fill of a long
    drawing on each stroke would make the pen lag. Undo, clear and load
    render from scratch.
    """

    def __init__(self, width: int, height: int):
        self.width, self.height = int(width), int(height)
        self._strokes: tuple = ()
        self._image = render_strokes([], self.width, self.height)

    def render(self, strokes) -> np.ndarray:
        """The (height, width, 4) uint8 image of ``strokes`` (read-only; do not modify)."""
        strokes = tuple(strokes)
        n = len(self._strokes)
        if len(strokes) >= n and all(a is b for a, b in zip(strokes[:n], self._strokes)):
            new = strokes[n:]
            if new:
                base = self._image
                img = render_strokes(new, self.width, self.height, base=base)
                self._image = img
        else:
            self._image = render_strokes(strokes, self.width, self.height)
        self._strokes = strokes
        self._image.flags.writeable = False
        return self._image
