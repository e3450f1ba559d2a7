"""Facts declared once: the frame rate, key and geometry tolerances, and limits.

Every layer may import this module (it imports nothing of the package). A number that means
the same thing in two modules lives here; a number owned by one concept lives in that
concept's module (:data:`creator_nb.algorithms.rig.skinning.INFLUENCES`,
:data:`creator_nb.algorithms.mesh.check.DEGENERATE_AREA`, ...).
"""
from __future__ import annotations

__all__ = ["FPS", "MIN_FPS", "MAX_FPS", "PREVIEW_FPS", "KEY_TIME_TOLERANCE", "TINY", "ZERO_NORM",
           "ROUNDING", "SAME_POINT", "MAX_IMAGE_SIDE", "MAX_IMAGE_PIXELS"]

# -- time -----------------------------------------------------------------------------------
#: Frames per second of a new scene and of a new clip (Zhou et al., *CREATOR*: six key slots
#: at 24 fps).
FPS = 24.0
#: The frame rates a clip or scene may take (frames per second, inclusive).
MIN_FPS, MAX_FPS = 1, 240
#: Frames per second of the GIF previews (an animation's and an AR walk's): half of :data:`FPS`
#: keeps a GIF small and still reads as motion.
PREVIEW_FPS = 12.0
#: Two keys closer in time than this (seconds) are the same key (clips and handle keys).
KEY_TIME_TOLERANCE = 1e-6

# -- numbers near zero ----------------------------------------------------------------------
#: The floor of a divisor that is only kept from being exactly zero (``x / max(d, TINY)``):
#: far below any length or weight the package meets, far above the smallest normal float.
TINY = 1e-300
#: A vector or quaternion whose norm is below this has no direction: it is refused, or not
#: normalised (and the floor of a norm before dividing by it).
ZERO_NORM = 1e-12
#: A quantity below this fraction of its own scale is zero up to float64 rounding (parallel
#: directions, a rigid fit's residual energy, a degenerate Hessian, a step that loses nothing).
ROUNDING = 1e-12
#: Two points closer than this fraction of their object's size (bounding-box diagonal or
#: extent) are one point: duplicate vertices, repeated path points, zero-length bones.
SAME_POINT = 1e-9

# -- limits ---------------------------------------------------------------------------------
#: Largest side (pixels) of a picture the package renders.
MAX_IMAGE_SIDE = 8192
#: Largest image (width x height pixels) the package takes in: a texture source, a raster of
#: strokes, an image in a scene file.
MAX_IMAGE_PIXELS = MAX_IMAGE_SIDE * MAX_IMAGE_SIDE
