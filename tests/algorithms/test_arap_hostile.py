"""ARAP given values at the boundary: each ends in a DeformationError that says what is wrong."""
import numpy as np
import pytest
import trimesh

from creator_nb.algorithms.deform import arap
from creator_nb.errors import DeformationError


@pytest.fixture(scope="module")
def mesh():
    m = trimesh.creation.box(extents=(1, 3, 1)).subdivide().subdivide()
    V, F = np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)
    b = np.flatnonzero(V[:, 1] < -1.4)
    return V, F, b


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite_vertices_are_named_not_a_singular_system(mesh, value):
    V, F, b = mesh
    V = V.copy()
    V[7, 1] = value
    with pytest.raises(DeformationError, match="NaN or infinite coordinates \\(vertex 7 first\\)"):
        arap.precompute(V, F, b)


@pytest.mark.parametrize("face", [lambda n: n, lambda n: n + 10**6, lambda n: -1])
def test_faces_past_the_vertices_are_named(mesh, face):
    V, F, b = mesh
    F = F.copy()
    F[3, 2] = face(len(V))
    with pytest.raises(DeformationError, match="A face refers to vertex"):
        arap.precompute(V, F, b)


def test_huge_coordinates_are_refused(mesh):
    V, F, b = mesh
    with pytest.raises(DeformationError, match="coordinates reach"):
        arap.precompute(V * 1e300, F, b)


@pytest.mark.parametrize("scale", [1e300, 1e12, -1e9])
@pytest.mark.parametrize("mode", ["iterative", "linear"])
def test_handles_absurdly_far_away_are_refused(mesh, scale, mode):
    V, F, b = mesh
    data = arap.precompute(V, F, b)
    with pytest.raises(DeformationError, match="times its size"):
        arap.solve(data, V[b] + scale, mode=mode)


def test_a_long_but_sane_drag_still_solves(mesh):
    V, F, b = mesh
    data = arap.precompute(V, F, b)
    U = arap.solve(data, V[b] + (0, 0, 30.0), mode="linear")
    assert np.isfinite(U).all() and np.allclose(U[b], V[b] + (0, 0, 30.0))
