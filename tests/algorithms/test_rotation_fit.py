"""Closest rotations by Newton's method on SO(3), warm started: exact against the signed SVD."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from creator_nb.algorithms.deform.rotation_fit import closest_rotations, closest_rotations_svd


def soa(M):
    """(n, 3, 3) -> component-first (3, 3, n)."""
    return np.ascontiguousarray(np.moveaxis(M, 0, -1))


def svd_reference(M):
    """scipy's polar decomposition per matrix, with the reflection case by a signed SVD."""
    import scipy.linalg
    out = []
    for A in M:
        Q, _ = scipy.linalg.polar(A)
        if np.linalg.det(Q) < 0:
            u, s, vt = np.linalg.svd(A)
            u[:, 2] *= -1
            Q = u @ vt
        out.append(Q)
    return np.array(out)


def stretches(rng, n, spread):
    """Random symmetric positive stretches with condition numbers up to ``spread``."""
    Q = Rotation.random(n, random_state=rng).as_matrix()
    s = np.exp(rng.uniform(-np.log(spread), 0.0, (n, 3)))
    return Q @ (s[:, :, None] * np.transpose(Q, (0, 2, 1)))


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), spread=st.sampled_from([1.0, 10.0, 1e3, 1e6]),
       turn=st.floats(0.0, 0.8))
def test_newton_matches_svd_from_a_nearby_start(seed, spread, turn):
    rng = np.random.default_rng(seed)
    n = 200
    R_true = Rotation.random(n, random_state=rng).as_matrix()
    A = R_true @ stretches(rng, n, spread)                        # polar factor R_true
    start = Rotation.from_rotvec(rng.normal(size=(n, 3)) * turn / np.sqrt(3)).as_matrix() @ R_true
    R, stats = closest_rotations(soa(A), soa(start), return_stats=True)
    R = np.moveaxis(R, -1, 0)
    np.testing.assert_allclose(R, R_true, atol=1e-7)
    np.testing.assert_allclose(R @ np.transpose(R, (0, 2, 1)), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    assert np.all(np.linalg.det(R) > 0)
    assert stats["steps"] <= 4


def test_reflections_rank_deficient_and_far_starts_fall_back_to_the_svd():
    rng = np.random.default_rng(3)
    n = 300
    A = rng.normal(size=(n, 3, 3))
    A[:50] = A[:50] @ np.diag([1.0, 1.0, -1.0])                   # reflections (det < 0)
    A[50:100, :, 2] = A[50:100, :, 0] + A[50:100, :, 1]              # rank 2, as a flat vertex star
    A[100:110] = 0.0                                               # nothing to fit: any rotation is best
    start = Rotation.random(n, random_state=rng).as_matrix()       # far from the optimum
    R, stats = closest_rotations(soa(A), soa(start), return_stats=True)
    R = np.moveaxis(R, -1, 0)
    ref = svd_reference(A)
    # the objective tr(R^T A) is what must be optimal (the rotation is not unique for rank < 2)
    got = np.einsum("nij,nij->n", R, A)
    best = np.einsum("nij,nij->n", ref, A)
    np.testing.assert_allclose(got, best, rtol=1e-10, atol=1e-12)
    assert np.all(np.linalg.det(R) > 0.999999) and stats["svd"] > 0
    np.testing.assert_allclose(np.moveaxis(closest_rotations_svd(soa(A)), -1, 0)[110:], ref[110:], atol=1e-9)


def test_no_start_is_the_svd_and_inputs_are_not_mutated():
    rng = np.random.default_rng(0)
    A = soa(rng.normal(size=(40, 3, 3)))
    R0 = soa(Rotation.random(40, random_state=1).as_matrix())
    A0, R00 = A.copy(), R0.copy()
    np.testing.assert_allclose(closest_rotations(A), closest_rotations_svd(A))
    closest_rotations(A, R0)
    assert np.array_equal(A, A0) and np.array_equal(R0, R00)


@pytest.mark.parametrize("turn", [1e-3, 0.05])
def test_a_warm_start_converges_in_few_steps(turn):
    rng = np.random.default_rng(7)
    n = 1000
    R_true = Rotation.random(n, random_state=rng).as_matrix()
    A = R_true @ stretches(rng, n, 50.0)
    start = Rotation.from_rotvec(rng.normal(size=(n, 3)) * turn).as_matrix() @ R_true
    _, stats = closest_rotations(soa(A), soa(start), return_stats=True)
    assert stats["svd"] == 0 and stats["steps"] <= (2 if turn < 0.01 else 3)


def test_bad_arguments_are_refused():
    from creator_nb.errors import DeformationError
    A = soa(np.random.default_rng(1).normal(size=(5, 3, 3)))
    with pytest.raises(DeformationError, match="component-first"):
        closest_rotations(np.zeros((5, 3, 3)))
    bad = A.copy()
    bad[0, 0, 2] = np.nan
    with pytest.raises(DeformationError, match="NaN"):
        closest_rotations(bad)
    with pytest.raises(DeformationError, match="R0"):
        closest_rotations(A, A[:, :, :4])
