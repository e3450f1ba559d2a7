"""A motion path drawn with the mouse: smoothed, measured and timed (CREATOR's "Motion Path").

Zhou et al., *CREATOR: sketch-based 3D modeling and animation in augmented reality*, let
the user draw the path a model walks along; the hand's jitter makes tiny loops that are
not the user's intent, so the path is smoothed (mid-point smoothing) before it is checked
(no self-crossing) and the model walks it at a constant speed proportional to its height.
:func:`creator_nb.pipelines.animate.clips.path_clip` makes the clip from the same points.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from creator_nb.algorithms.motion import paths

__all__ = ["DrawnPath", "PATH_SPEED", "SMOOTHING", "drawn_path"]

#: Walking speed along a drawn path, in model heights per second.
PATH_SPEED = 0.9
#: Mid-point smoothing passes of a drawn path.
SMOOTHING = 4
#: A path never takes less than this (s).
MIN_DURATION = 0.5


@dataclass(frozen=True)
class DrawnPath:
    """A drawn path as the model will walk it.

    Attributes
    ----------
    smooth : (k, 3) float64
        The smoothed path (what is shown).
    length : float
        Its arc length (world units).
    duration : float
        Seconds the model takes to walk it.
    """

    smooth: np.ndarray
    length: float
    duration: float


def drawn_path(points, height: float = 1.0, speed: float = PATH_SPEED, smooth: int = SMOOTHING) -> DrawnPath:
    """Smooth, check and time the path ``points`` (k, 3) drawn for a model ``height`` tall.

    Raises
    ------
    creator_nb.errors.AnimationError
        The path is too short or crosses itself.
    """
    P = paths.check_path(paths.midpoint_smooth(np.asarray(points, float), smooth))
    length = float(paths.arc_length(P)[-1])
    return DrawnPath(smooth=P, length=length, duration=max(length / (speed * (height or 1.0)), MIN_DURATION))
