import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from creator_nb.algorithms.motion.paths import (
    arc_length,
    arc_length_times,
    check_path,
    clean_path,
    facing_quaternions,
    midpoint_smooth,
    point_at,
    resample,
    tangent_at,
)
from creator_nb.errors import AnimationError


def wobbly(n=60, amp=0.05, seed=0):
    rng = np.random.default_rng(seed)
    x = np.linspace(0, 3, n)
    clean = np.column_stack([x, np.zeros(n), np.sin(x)])
    return clean, clean + rng.normal(scale=amp, size=clean.shape) * [1, 0, 1]


def roughness(P):
    return np.abs(np.diff(P, 2, axis=0)).sum()


def test_midpoint_smoothing_keeps_ends_and_reduces_jitter():
    clean, raw = wobbly()
    sm = midpoint_smooth(raw, iterations=4)
    assert len(sm) == len(raw) + 4
    assert np.allclose(sm[0], raw[0]) and np.allclose(sm[-1], raw[-1])
    assert roughness(sm) < 0.5 * roughness(raw)
    # smoothing does not drift away from the drawn curve
    d = np.min(np.linalg.norm(sm[:, None] - resample(clean, 400)[None], axis=2), axis=1)
    assert d.max() < 0.1


def test_midpoint_zero_iterations_and_bad_iterations():
    P = [[0, 0, 0], [1, 0, 0], [1, 0, 1]]
    assert np.allclose(midpoint_smooth(P, 0), P)
    with pytest.raises(AnimationError):
        midpoint_smooth(P, -1)


@settings(max_examples=50, deadline=None)
@given(st.integers(2, 40), st.integers(0, 1000))
def test_arc_length_resampling_is_even(k, seed):
    rng = np.random.default_rng(seed)
    P = np.cumsum(rng.uniform(0.1, 1, (k, 3)), axis=0)
    R = resample(P, 25)
    steps = np.linalg.norm(np.diff(R, axis=0), axis=1)
    # chords on a polyline are at most the arc; they sum to at most the length
    assert steps.sum() <= arc_length(P)[-1] + 1e-9
    assert np.allclose(R[0], P[0]) and np.allclose(R[-1], P[-1])
    t = arc_length_times(P, 4.0)
    assert t[0] == 0 and np.isclose(t[-1], 4.0) and np.all(np.diff(t) > 0)


def test_point_at_constant_speed_on_line():
    P = [[0, 0, 0], [1, 0, 0], [3, 0, 0]]
    assert np.allclose(point_at(P, [0, 0.5, 1]), [[0, 0, 0], [1.5, 0, 0], [3, 0, 0]])


def test_tangent_facing_turns_forward_onto_path():
    theta = np.linspace(0, np.pi, 50)
    P = np.column_stack([np.cos(theta), np.zeros(50), np.sin(theta)])
    u = np.linspace(0, 1, 11)
    T = tangent_at(P, u)
    assert np.allclose(np.linalg.norm(T, axis=1), 1)
    q = facing_quaternions(T)
    fwd = Rotation.from_quat(q).apply([0, 0, 1])
    assert np.all(np.sum(fwd * T, axis=1) > 0.99)
    # only yaw: the model stays upright
    assert np.allclose(Rotation.from_quat(q).apply([0, 1, 0]), [0, 1, 0])


def test_vertical_tangent_keeps_heading():
    q = facing_quaternions([[1, 0, 0], [0, 1, 0], [1, 0, 0]])
    assert np.allclose(q[1], q[0])


def test_one_point_and_duplicates():
    with pytest.raises(AnimationError, match="single point") as e:
        check_path([[1, 2, 3], [1, 2, 3]])
    assert e.value.where == (1.0, 2.0, 3.0)
    with pytest.raises(AnimationError):
        check_path(np.zeros((0, 3)))
    assert len(clean_path([[0, 0, 0], [0, 0, 0], [1, 0, 0]])) == 2


def test_loops_and_crossings_rejected_with_place():
    fig8 = [[0, 0, 0], [2, 0, 2], [2, 0, 0], [0, 0, 2]]      # segments 0 and 2 cross at (1, 1)
    with pytest.raises(AnimationError, match="crosses itself") as e:
        check_path(fig8)
    assert np.allclose(e.value.where, (1, 0, 1))
    square = [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1], [0, 0, 0]]
    with pytest.raises(AnimationError, match="closed"):
        check_path(square)
    assert len(check_path(fig8, allow_loops=True)) == 4
    # a crossing that does not exist is not reported (an S curve)
    s_curve = np.column_stack([np.linspace(0, 3, 40), np.zeros(40), np.sin(np.linspace(0, 6, 40))])
    assert len(check_path(s_curve)) == 40


def test_jitter_loops_are_not_loops():
    # a straight walk with one tiny zig-zag that crosses itself (hand shake)
    P = np.array([[0, 0, 0], [1, 0, 0], [1.02, 0, 0.02], [0.99, 0, 0.02], [1.01, 0, -0.01], [3, 0, 0]], float)
    assert len(check_path(P)) == 6
    with pytest.raises(AnimationError, match="crosses itself"):
        check_path(P, min_loop=0.0)


def test_non_finite_and_bad_shape():
    with pytest.raises(AnimationError, match="finite"):
        check_path([[0, 0, 0], [np.nan, 0, 0]])
    with pytest.raises(AnimationError, match="shape"):
        check_path(np.zeros((3, 4)))
    # 2-D ground points are accepted
    assert check_path([[0, 0], [1, 1]]).shape == (2, 3)


def test_inputs_not_mutated():
    _, raw = wobbly()
    before = raw.copy()
    midpoint_smooth(raw, 3); resample(raw, 10); tangent_at(raw, 0.5); check_path(raw, allow_loops=True)
    assert np.array_equal(raw, before)
