"""A drawn motion path: smoothed, measured, timed (creator_nb.pipelines.animate.drawn_path)."""
import numpy as np
import pytest

from creator_nb.errors import AnimationError
from creator_nb.pipelines.animate.drawn_path import MIN_DURATION, PATH_SPEED, drawn_path


def _line(n=40, length=3.0):
    x = np.linspace(0.0, length, n)
    return np.stack([x, np.zeros(n), 0.01 * np.sin(9 * x)], axis=1)


def test_a_longer_path_or_a_smaller_model_takes_longer():
    short, long_ = drawn_path(_line(length=2.0)), drawn_path(_line(length=4.0))
    assert long_.length > short.length > 0
    assert long_.duration > short.duration
    np.testing.assert_allclose(short.duration, short.length / PATH_SPEED)
    assert drawn_path(_line(), height=0.5).duration > drawn_path(_line(), height=2.0).duration


def test_the_path_is_smoothed_but_keeps_its_ends_near():
    P = _line()
    path = drawn_path(P)
    assert path.smooth.shape[1] == 3 and path.length <= np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1))
    assert np.linalg.norm(path.smooth[0] - P[0]) < 0.2 and np.linalg.norm(path.smooth[-1] - P[-1]) < 0.2


def test_a_tiny_path_takes_the_minimum_time():
    assert drawn_path(_line(length=3.0), height=10.0).duration == MIN_DURATION   # 3 / (0.9 * 10) s < 0.5 s


def test_a_single_point_is_refused_clearly():
    with pytest.raises(AnimationError):
        drawn_path(np.zeros((5, 3)))
