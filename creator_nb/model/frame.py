"""Where a drawing's pixels are in the world: the pixel-to-world map and the working picture."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Frame", "DrawingImage"]


@dataclass(frozen=True)
class Frame:
    """Map between drawing pixels (x right, y down) and world units (y up).

    ``world = ((x - ox) / s, (oy - y) / s, z / s)`` with ``origin_px = (ox, oy)``
    and ``px_per_unit = s``.
    """

    origin_px: tuple
    px_per_unit: float

    @classmethod
    def fit(cls, points_px) -> "Frame":
        """A frame centred on the points' bounding box, the larger half-extent one unit."""
        P = np.asarray(points_px, dtype=float).reshape(-1, 2)
        lo, hi = P.min(axis=0), P.max(axis=0)
        s = max(float((hi - lo).max()) / 2.0, 1e-9)
        c = 0.5 * (lo + hi)
        return cls((float(c[0]), float(c[1])), s)

    def to_world(self, X_px: np.ndarray) -> np.ndarray:
        """(n, 3) pixel-frame points (x, y, z in px) to world units."""
        ox, oy = self.origin_px
        s = self.px_per_unit
        return np.column_stack([(X_px[:, 0] - ox) / s, (oy - X_px[:, 1]) / s, X_px[:, 2] / s])

    def to_pixels(self, V: np.ndarray) -> np.ndarray:
        """(n, 3) world points to (n, 2) drawing pixels (their projection)."""
        ox, oy = self.origin_px
        s = self.px_per_unit
        return np.column_stack([V[:, 0] * s + ox, oy - V[:, 1] * s])


@dataclass(frozen=True)
class DrawingImage:
    """A drawing resampled to the working height.

    Attributes
    ----------
    rgb : (H, W, 3) uint8
        The picture at the working resolution.
    input_size : tuple of int
        ``(width, height)`` of the input in its upright (EXIF-corrected) pixel frame.
    scale : float
        Working pixels per input pixel (``H / input_height``, or smaller for very wide inputs).
    source : str
        Short description of where the picture came from (file name, "array", "bytes").
    """

    rgb: np.ndarray
    input_size: tuple
    scale: float
    source: str = ""

    @property
    def shape(self):
        """``(H, W)`` of the working picture."""
        return self.rgb.shape[:2]

    def to_input(self, xy):
        """Map ``(k, 2)`` working-frame points ``(x, y)`` to the input frame."""
        return np.asarray(xy, dtype=float) / self.scale
