"""The bone-heat solve: every backend against SciPy's LU, a failing backend handing over, and bone heat
with the new solve and the nearest-first visibility walk against the previous pipeline."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
import trimesh
from hypothesis import given, settings, strategies as st

from creator_nb.algorithms.rig import bone_heat as bh
from creator_nb.algorithms.rig.heat_solver import BACKENDS, _available, solve_spd
from creator_nb.algorithms.rig.visibility import bone_visibility


def heat_system(seed, n_sub=1):
    """-L + diag(h) on a random blob: L the cotangent Laplacian, h > 0 spread over six orders of magnitude."""
    import igl

    rng = np.random.default_rng(seed)
    m = trimesh.creation.icosphere(subdivisions=n_sub + 1)
    V = np.asarray(m.vertices) * rng.uniform(0.5, 2.0, 3)
    F = np.asarray(m.faces, np.int64)
    L = igl.cotmatrix(V, F)
    h = 10.0 ** rng.uniform(-4, 2, len(V))
    return sp.csc_matrix(-L + sp.diags(h)), rng.normal(size=(len(V), 5))


@pytest.mark.parametrize("backend", [b for b in BACKENDS if _available(b)])
@settings(max_examples=5, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_every_backend_solves_the_heat_system_as_lu_does(backend, seed):
    A, B = heat_system(seed)
    ref = spla.splu(A).solve(B)
    X, used = solve_spd(A, B, backend=backend, return_backend=True)
    assert used == backend
    np.testing.assert_allclose(X, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())
    x = solve_spd(A, B[:, 0], backend=backend)          # one right-hand side as a vector
    assert x.shape == (len(B),)
    np.testing.assert_allclose(x, ref[:, 0], rtol=1e-8, atol=1e-10 * np.abs(ref).max())


def test_a_matrix_cholesky_refuses_hands_over_to_lu():
    A, B = heat_system(3)
    A = sp.csc_matrix(A - sp.diags(np.r_[np.zeros(len(B) - 1), 10.0 * A.diagonal().max()]))  # indefinite
    X, used = solve_spd(A, B, return_backend=True)
    assert used not in ("cholmod", "eigen-llt")
    np.testing.assert_allclose(A @ X, B, atol=1e-8 * np.abs(B).max())


def previous_pipeline(monkeypatch):
    """bone heat as it was: SciPy's LU and every vertex-bone pair tested (in double precision)."""
    monkeypatch.setattr(bh, "solve_spd", lambda A, B: spla.splu(sp.csc_matrix(A)).solve(B))
    monkeypatch.setattr(bh, "bone_visibility", lambda V, F, A, B, **_: bone_visibility(V, F, A, B, backend="brute"))


@settings(max_examples=5, deadline=None)
@given(seed=st.integers(0, 10_000), in_plane=st.booleans())
def test_bone_heat_weights_are_those_of_the_previous_pipeline(seed, in_plane):
    rng = np.random.default_rng(seed)
    arm = trimesh.creation.capsule(height=1.6, radius=0.25, count=[10, 10])
    body = trimesh.creation.capsule(height=1.6, radius=0.35, count=[10, 10])
    arm.apply_translation([0.75, 0, 0])    # an arm beside the body, a gap between them
    m = trimesh.util.concatenate([body, arm])
    V, F = np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)
    J = np.array([[0, 0, -0.7], [0, 0, 0.7], [0.75, 0, 0.7], [0.75, 0, -0.7]]) + rng.normal(scale=0.02, size=(4, 3))
    P = np.array([-1, 0, 1, 2])
    normal = (0, 0, 1.0) if in_plane else None
    W = bh.bone_heat(V, F, J, P, plane_normal=normal)
    with pytest.MonkeyPatch.context() as mp:
        previous_pipeline(mp)
        W_ref = bh.bone_heat(V, F, J, P, plane_normal=normal)
    np.testing.assert_allclose(W, W_ref, atol=1e-9)
