"""ARAP (Sorkine and Alexa 2007): rigidity, exact handles, monotone energy, agreement with libigl, bad input."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from creator_nb.algorithms.deform import arap
from creator_nb.errors import CreatorError, DeformationError


def bar(n_seg=12):
    """A closed box-shaped bar along x, subdivided: vertex order fixed, 2 units long."""
    m = trimesh.creation.box(extents=(2.0, 0.4, 0.4))
    for _ in range(3):
        m = m.subdivide()
    return np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int64)


@pytest.fixture(scope="module")
def bar_mesh():
    return bar()


def ends(V, frac=0.05):
    left = np.flatnonzero(V[:, 0] < V[:, 0].min() + frac)
    right = np.flatnonzero(V[:, 0] > V[:, 0].max() - frac)
    return left, right


@settings(max_examples=8, deadline=None)
@given(angles=st.tuples(*[st.floats(-3.0, 3.0)] * 3), shift=st.tuples(*[st.floats(-5, 5)] * 3),
       mode=st.sampled_from(arap.MODES))
def test_rigid_motion_of_all_handles_stays_rigid(bar_mesh, angles, shift, mode):
    V, F = bar_mesh
    left, right = ends(V)
    b = np.concatenate([left, right[::3]])
    data = arap.precompute(V, F, b)
    R = Rotation.from_euler("xyz", angles).as_matrix()
    target = V @ R.T + np.asarray(shift)
    U = arap.solve(data, target[b], mode=mode)
    np.testing.assert_allclose(U, target, atol=1e-9)
    assert abs(arap.energy(data, U)) < 1e-9 * data.rest


def test_rest_shape_has_zero_energy(bar_mesh):
    V, F = bar_mesh
    data = arap.precompute(V, F, ends(V)[0])
    assert abs(arap.energy(data, V)) < 1e-12 * data.rest
    np.testing.assert_allclose(arap.vertex_energy(data, V), 0, atol=1e-12 * data.rest)


def _bend(V, F):
    left, right = ends(V)
    b = np.concatenate([left, right])
    bc = V[b].copy()
    bc[len(left):] += [-0.3, 0.6, 0.1]
    return b, bc


def test_handles_met_exactly_and_energy_never_rises(bar_mesh):
    V, F = bar_mesh
    b, bc = _bend(V, F)
    data = arap.precompute(V, F, b)
    U, info = arap.solve(data, bc, tol=1e-9, max_iter=400, return_info=True)
    assert np.array_equal(U[b], bc)
    E = np.asarray(info.energies)
    assert len(E) > 3 and E[0] > E[-1]
    assert np.all(np.diff(E) <= 1e-12 * data.rest)
    assert np.isclose(arap.energy(data, U), E[-1])
    assert np.isclose(arap.vertex_energy(data, U).sum(), E[-1])


def test_tolerance_not_a_fixed_count(bar_mesh):
    V, F = bar_mesh
    b, bc = _bend(V, F)
    data = arap.precompute(V, F, b)
    _, loose = arap.solve(data, bc, tol=1e-2, return_info=True)
    _, tight = arap.solve(data, bc, tol=1e-7, max_iter=2000, return_info=True)
    assert loose.converged and tight.converged
    assert loose.iterations < tight.iterations
    assert tight.energies[-1] <= loose.energies[-1]


def test_warm_start_needs_fewer_iterations(bar_mesh):
    V, F = bar_mesh
    b, bc = _bend(V, F)
    data = arap.precompute(V, F, b)
    U1 = arap.solve(data, bc, tol=1e-7, max_iter=2000)
    bc2 = bc.copy()
    bc2[-1] += [0.0, 0.01, 0.0]
    _, cold = arap.solve(data, bc2, tol=1e-6, max_iter=2000, return_info=True)
    _, warm = arap.solve(data, bc2, initial=U1, tol=1e-6, max_iter=2000, return_info=True)
    assert warm.iterations < cold.iterations


def test_linear_mode_is_one_global_solve(bar_mesh):
    V, F = bar_mesh
    b, bc = _bend(V, F)
    data = arap.precompute(V, F, b)
    U_lin, info = arap.solve(data, bc, mode="linear", return_info=True)
    U_it = arap.solve(data, bc, tol=1e-8, max_iter=1000)
    assert info.iterations == 1 and np.array_equal(U_lin[b], bc)
    assert arap.energy(data, U_it) < arap.energy(data, U_lin)


def test_agrees_with_libigl_after_convergence(bar_mesh):
    igl = pytest.importorskip("igl")
    V, F = bar_mesh
    b, bc = _bend(V, F)
    data = arap.precompute(V, F, b, weights="cotan")   # libigl's weights (this mesh has no negative ones)
    U = arap.solve(data, bc, initial=V, tol=1e-12, max_iter=3000)
    d = igl.ARAPData()
    d.energy = igl.ARAP_ENERGY_TYPE_SPOKES
    d.max_iter = 3000
    igl.arap_precomputation(V, F, 3, b, d)
    U_igl = igl.arap_solve(bc, d, V.copy())
    scale = np.linalg.norm(np.ptp(V, axis=0))
    assert np.abs(U - U_igl).max() < 2e-3 * scale
    E, E_igl = arap.energy(data, U), arap.energy(data, U_igl)
    assert abs(E - E_igl) <= 1e-3 * E_igl


def test_backend_is_named(bar_mesh):
    V, F = bar_mesh
    data = arap.precompute(V, F, ends(V)[0])
    assert data.backend == ("cholmod" if arap.cholmod_available() else "superlu")


def test_inputs_not_mutated(bar_mesh):
    V, F = bar_mesh
    V0, F0 = V.copy(), F.copy()
    b, bc = _bend(V, F)
    bc0 = bc.copy()
    data = arap.precompute(V, F, b)
    init = V.copy()
    arap.solve(data, bc, initial=init, max_iter=5)
    assert np.array_equal(V, V0) and np.array_equal(F, F0) and np.array_equal(bc, bc0)
    assert np.array_equal(init, V0)


@pytest.mark.parametrize("case, words", [
    ("none", "no handles"), ("all", "All"), ("twice", "two handles"), ("range", "does not exist"),
    ("float", "whole numbers"),
])
def test_bad_handles(bar_mesh, case, words):
    V, F = bar_mesh
    b = {"none": [], "all": np.arange(len(V)), "twice": [3, 5, 3], "range": [0, len(V)],
         "float": [0.5, 2]}[case]
    with pytest.raises(DeformationError, match=words) as info:
        arap.precompute(V, F, b)
    assert isinstance(info.value, CreatorError) and info.value.hint


def test_island_without_handle_floats(bar_mesh):
    V, F = bar_mesh
    V2 = np.vstack([V, V + [5.0, 0, 0]])
    F2 = np.vstack([F, F + len(V)])
    with pytest.raises(DeformationError, match="float") as info:
        arap.precompute(V2, F2, ends(V)[0])
    assert "1 of the mesh's 2 islands" in str(info.value)
    # one handle per island is fine
    data = arap.precompute(V2, F2, np.concatenate([ends(V)[0], ends(V)[0] + len(V)]))
    assert len(data.free) == len(V2) - 2 * len(ends(V)[0])


def test_bad_positions(bar_mesh):
    V, F = bar_mesh
    b, bc = _bend(V, F)
    data = arap.precompute(V, F, b)
    with pytest.raises(DeformationError, match="shape"):
        arap.solve(data, bc[:-1])
    bad = bc.copy()
    bad[0, 0] = np.nan
    with pytest.raises(DeformationError, match="NaN"):
        arap.solve(data, bad)
    with pytest.raises(DeformationError, match="initial"):
        arap.solve(data, bc, initial=V[:-1])
    with pytest.raises(DeformationError, match="mode"):
        arap.solve(data, bc, mode="fast")


def test_rigid_fit_recovers_motion():
    rng = np.random.default_rng(3)
    P = rng.normal(size=(10, 3))
    R = Rotation.from_rotvec([0.4, -1.2, 2.0]).as_matrix()
    Rf, t = arap.rigid_fit(P, P @ R.T + [1, 2, 3])
    np.testing.assert_allclose(Rf, R, atol=1e-12)
    np.testing.assert_allclose(t, [1, 2, 3], atol=1e-12)


def test_both_backends_agree(bar_mesh):
    V, F = bar_mesh
    b, bc = _bend(V, F)
    lu = arap.precompute(V, F, b, backend="superlu")
    assert lu.backend == "superlu"
    U_lu = arap.solve(lu, bc, max_iter=20)
    if not arap.cholmod_available():
        with pytest.raises(DeformationError, match="scikit-sparse"):
            arap.precompute(V, F, b, backend="cholmod")
        return
    ch = arap.precompute(V, F, b, backend="cholmod")
    assert ch.backend == "cholmod"
    np.testing.assert_allclose(arap.solve(ch, bc, max_iter=20), U_lu, atol=1e-9)


def test_clamped_weights_keep_the_rest_shape_of_an_obtuse_mesh():
    # a flat fan with very obtuse triangles: negative cotangent weights
    t = np.linspace(0, 2 * np.pi, 13)[:-1]
    ring = np.column_stack([np.cos(t), np.sin(t), np.zeros(12)])
    V = np.vstack([[0, 0, 0.0], ring, 0.25 * ring + [0, 0, 0.3]])
    F = [[0, 1 + k, 1 + (k + 1) % 12] for k in range(12)]
    F += [[13 + k, 1 + (k + 1) % 12, 1 + k] for k in range(12)]
    F += [[13 + k, 13 + (k + 1) % 12, 1 + (k + 1) % 12] for k in range(12)]
    F = np.asarray(F)
    b = np.arange(1, 13)
    for w in arap.WEIGHTS:
        data = arap.precompute(V, F, b, weights=w)
        assert data.L.diagonal().min() >= 0
    clamped = arap.precompute(V, F, b)
    assert arap.energy(clamped, V) == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(arap.solve(clamped, V[b], initial=V), V, atol=1e-12)
    with pytest.raises(DeformationError, match="weights"):
        arap.precompute(V, F, b, weights="uniform")


def _cylinder():
    """A closed cylinder along z, 3 units long, bent by its ends: a procedural test mesh."""
    m = trimesh.creation.cylinder(radius=0.3, height=3.0, sections=24)
    m = m.subdivide_to_size(0.2)
    return np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int64)


def _first_within(E, E_star, gap=1e-3):
    hit = np.flatnonzero(np.asarray(E) - E_star <= gap * abs(E_star))
    return int(hit[0]) if len(hit) else None


@pytest.mark.parametrize("mesh", ["bar", "cylinder"])
def test_anderson_monotone_exact_same_minimum_fewer_iterations(bar_mesh, mesh):
    if mesh == "bar":
        V, F = bar_mesh
        b, bc = _bend(V, F)
    else:
        V, F = _cylinder()
        z = V[:, 2]
        lo, hi = np.flatnonzero(z < z.min() + 0.05), np.flatnonzero(z > z.max() - 0.05)
        b = np.concatenate([lo, hi])
        R = Rotation.from_rotvec([1.2, 0.0, 0.0]).as_matrix()
        bc = V[b].copy()
        bc[len(lo):] = (V[hi] - [0, 0, 1.5]) @ R.T + [0, -1.2, 0.6]   # the top bent over by ~70 degrees
    data = arap.precompute(V, F, b)
    _, plain = arap.solve(data, bc, tol=-1.0, max_iter=800, accelerate=None, return_info=True)
    E_star = plain.energies[-1]
    U, acc = arap.solve(data, bc, tol=1e-10, max_iter=400, return_info=True)
    E = np.asarray(acc.energies)
    assert np.array_equal(U[b], bc)                                  # handles met exactly
    assert np.all(np.diff(E) <= 1e-12 * data.rest)                   # accepted iterates never rise
    assert np.isclose(arap.energy(data, U), E[-1])
    assert abs(E[-1] - E_star) <= 1e-4 * abs(E_star)                 # the plain method's minimum
    k_plain, k_acc = _first_within(plain.energies, E_star), _first_within(E, E_star)
    assert k_plain is not None and k_acc is not None
    assert k_acc < 0.6 * k_plain, (k_acc, k_plain)


def test_anderson_warm_started_drag(bar_mesh):
    # a short drag, each frame warm started from the last: acceleration never costs iterations overall
    V, F = bar_mesh
    b, bc = _bend(V, F)
    data = arap.precompute(V, F, b)
    counts = {}
    for acc in arap.ACCELERATIONS:
        U, total = V, 0
        for s in np.linspace(0.2, 1.0, 5):
            bcs = V[b] + s * (bc - V[b])
            U, info = arap.solve(data, bcs, initial=U, tol=1e-4, max_iter=500, accelerate=acc, return_info=True)
            assert np.array_equal(U[b], bcs) and np.all(np.diff(info.energies) <= 1e-12 * data.rest)
            total += info.iterations
        counts[acc] = total
    assert counts["anderson"] < counts[None]


def test_anderson_keeps_rigid_motions_and_rejects_bad_options(bar_mesh):
    V, F = bar_mesh
    left, right = ends(V)
    b = np.concatenate([left, right])
    data = arap.precompute(V, F, b)
    R = Rotation.from_rotvec([0.3, 0.2, -0.5]).as_matrix()
    target = V @ R.T + [1.0, 0.0, 2.0]
    # started from the rest shape (the handles' rigid fit is skipped with an initial guess)
    U = arap.solve(data, target[b], initial=V, tol=1e-12, max_iter=400)
    assert abs(arap.energy(data, U)) < 1e-9 * data.rest
    np.testing.assert_allclose(U, target, atol=1e-4)
    _, bc = _bend(V, F)
    with pytest.raises(DeformationError, match="acceleration"):
        arap.solve(data, bc, accelerate="nesterov")
    with pytest.raises(DeformationError, match="window"):
        arap.solve(data, bc, window=0)


def test_warm_started_rotations_equal_libigls_fit(bar_mesh):
    V, F = bar_mesh
    b, bc = _bend(V, F)
    data = arap.precompute(V, F, b)
    U0 = arap.solve(data, bc, tol=-1.0, max_iter=3)
    U1 = arap.solve(data, bc, initial=U0, tol=-1.0, max_iter=1)
    R0, _ = arap.rotations(data, U0)
    fresh, S = arap.rotations(data, U1)                    # libigl's SVDs
    warm, S2 = arap.rotations(data, U1, R0)                # Newton from the last iteration's
    np.testing.assert_allclose(warm, fresh, atol=1e-7)
    assert np.array_equal(S, S2)
    assert np.isclose(arap._energy(data, U1, warm, S), arap._energy(data, U1, fresh, S), rtol=1e-12)


def test_remaining_decrease_of_a_geometric_sequence():
    E_star, rho = 2.0, 0.9
    E = E_star + 3.0 * rho ** np.arange(12)
    est = arap.remaining_decrease(E, rate_floor=0.5)
    assert np.isclose(est, E[-1] - E_star, rtol=0.12)          # the mean of the last decreases: a little above
    assert arap.remaining_decrease(E[:1]) == np.inf
    assert arap.remaining_decrease([1.0, 1.0]) == 0.0
    assert arap.remaining_decrease([5.0, 4.9, 4.5, 3.0]) == np.inf       # decreases growing: no estimate
    # the floor: fast decreases alone do not claim convergence
    fast = E_star + 3.0 * 0.05 ** np.arange(5)
    assert arap.remaining_decrease(fast, rate_floor=0.8) >= 4.0 * (fast[-2] - fast[-1]) * 0.9


@pytest.mark.parametrize("acc", arap.ACCELERATIONS)
def test_default_tolerance_lands_near_the_converged_energy(bar_mesh, acc):
    V, F = bar_mesh
    b, bc = _bend(V, F)
    data = arap.precompute(V, F, b)
    _, ref = arap.solve(data, bc, tol=-1.0, max_iter=1500, return_info=True)
    E_star = ref.energies[-1]
    for tol in (1e-2, 1e-3):
        _, info = arap.solve(data, bc, tol=tol, max_iter=1500, accelerate=acc, return_info=True)
        assert info.converged
        assert info.energies[-1] - E_star <= 3 * tol * abs(E_star), (tol, info.energies[-1] / E_star - 1)


def test_extrapolate_predicts_a_steady_drag(bar_mesh):
    V, F = bar_mesh
    b, bc = _bend(V, F)
    data = arap.precompute(V, F, b)
    path = [V[b] + s * (bc - V[b]) for s in (0.6, 0.7, 0.8)]
    U = [arap.solve(data, p, tol=-1.0, max_iter=600) for p in path]
    guess = arap.extrapolate(U[0], U[1], path[0], path[1], path[2])
    err_pred = np.linalg.norm(guess - U[2], axis=1).max()
    err_prev = np.linalg.norm(U[1] - U[2], axis=1).max()
    assert err_pred < 0.2 * err_prev
    # a handle that did not move before gives no prediction; a reversal is not extrapolated
    assert np.array_equal(arap.extrapolate(U[0], U[1], path[1], path[1], path[2]), U[1])
    assert np.array_equal(arap.extrapolate(U[0], U[1], path[0], path[1], path[0]), U[1])
    assert arap.extrapolate(U[0], U[1], path[0], path[1], path[2]) is not U[1]


def test_initial_rotations_warm_start_and_bad_ones(bar_mesh):
    V, F = bar_mesh
    b, bc = _bend(V, F)
    data = arap.precompute(V, F, b)
    U0, info0 = arap.solve(data, bc, tol=1e-6, max_iter=400, return_info=True)
    bc2 = bc.copy()
    bc2[-1] += [0.0, 0.02, 0.0]
    U_cold = arap.solve(data, bc2, initial=U0, tol=-1.0, max_iter=50)
    U_warm = arap.solve(data, bc2, initial=U0, tol=-1.0, max_iter=50, initial_rotations=info0.rotations)
    np.testing.assert_allclose(U_warm, U_cold, atol=1e-6 * np.ptp(V))        # the result does not depend on them
    with pytest.raises(DeformationError, match="not rotations"):
        arap.solve(data, bc2, initial=U0, initial_rotations=2.0 * info0.rotations)
    with pytest.raises(DeformationError, match="initial_rotations"):
        arap.solve(data, bc2, initial=U0, initial_rotations=info0.rotations[:-1])


def test_extrapolate_refuses_mismatched_shapes_and_ignores_non_finite(bar_mesh):
    V, F = bar_mesh
    bc = V[:4]
    with pytest.raises(DeformationError, match="handle positions"):
        arap.extrapolate(V, V, bc, bc + 1, bc[:3])
    with pytest.raises(DeformationError, match="solutions"):
        arap.extrapolate(V, V[:-1], bc, bc + 1, bc + 2)
    U1 = V + 0.1
    bad = V.copy()
    bad[0, 0] = np.nan
    np.testing.assert_array_equal(arap.extrapolate(bad, U1, bc, bc + 1, bc + 2), U1)
