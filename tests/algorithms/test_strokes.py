import numpy as np
import pytest

from creator_nb.algorithms.sketch.strokes import dedupe, polyline_length, resample, smooth


def test_resample_even_spacing_open():
    P = np.array([[0, 0], [10, 0], [10, 10]], float)
    Q = resample(P, 1.0)
    step = np.linalg.norm(np.diff(Q, axis=0), axis=1)
    assert np.allclose(step[step > 0.9], 1.0, atol=0.3)
    assert np.allclose(Q[0], P[0]) and np.allclose(Q[-1], P[-1])
    assert polyline_length(Q) == pytest.approx(20.0, rel=0.05)


def test_resample_closed_does_not_repeat_first_point():
    t = np.linspace(0, 2 * np.pi, 7, endpoint=False)
    P = np.column_stack([np.cos(t), np.sin(t)]) * 50
    Q = resample(P, 2.0, closed=True)
    assert not np.allclose(Q[0], Q[-1])
    gaps = np.linalg.norm(np.diff(np.vstack([Q, Q[:1]]), axis=0), axis=1)
    assert gaps.std() / gaps.mean() < 0.05


def test_dedupe_drops_repeated_mouse_samples():
    P = np.array([[0, 0], [0, 0], [1, 1], [1, 1], [2, 2]], float)
    assert len(dedupe(P)) == 3


def test_smooth_keeps_open_ends_and_reduces_noise():
    rng = np.random.default_rng(0)
    x = np.linspace(0, 100, 201)
    P = np.column_stack([x, rng.normal(0, 1, len(x))])
    S = smooth(P, 2.0)
    assert np.allclose(S[0], P[0]) and np.allclose(S[-1], P[-1])
    assert S[:, 1].std() < 0.6 * P[:, 1].std()


def test_smooth_closed_circle_barely_moves():
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    P = np.column_stack([np.cos(t), np.sin(t)]) * 100
    S = smooth(P, 1.0, closed=True)
    assert np.abs(np.linalg.norm(S, axis=1) - 100).max() < 0.05


def test_simplify_bounds_points_and_keeps_the_shape():
    from creator_nb.algorithms.sketch.strokes import simplify
    t = np.linspace(0, 2 * np.pi, 100_000)
    clean = np.column_stack([300 + 150 * np.cos(t), 300 + 150 * np.sin(t)])
    S = simplify(clean, 0.05, 4096)
    assert len(S) < 2000 and np.array_equal(S[0], clean[0]) and np.array_equal(S[-1], clean[-1])
    assert np.abs(np.hypot(S[:, 0] - 300, S[:, 1] - 300) - 150).max() < 0.06
    noisy = clean + np.random.default_rng(0).normal(0, 1.0, clean.shape)
    N = simplify(noisy, 0.05, 4096)
    assert len(N) <= 4096
    assert np.abs(np.hypot(N[1:-1, 0] - 300, N[1:-1, 1] - 300) - 150).std() < 0.5  # jitter averaged away
    before = noisy.copy()
    simplify(noisy, 0.05, 100)
    assert np.array_equal(noisy, before)
