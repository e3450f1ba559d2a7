"""Sphere-mesh simplification (SQEM)."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st

from creator_nb.algorithms.rig.sqem import barycentric_cell_areas, sphere_mesh, vertex_quadrics
from creator_nb.errors import RigError, RigWarning


def ball(radius=1.0, center=(0, 0, 0), sub=3):
    m = trimesh.creation.icosphere(subdivisions=sub, radius=radius)
    return np.asarray(m.vertices) + center, np.asarray(m.faces, np.int64)


def test_barycentric_cells_share_the_area_exactly():
    V, F = ball()
    a = barycentric_cell_areas(V, F)
    assert (a > 0).all()
    assert np.isclose(a.sum(), trimesh.Trimesh(V, F).area)


def test_quadric_of_a_vertex_is_zero_for_the_inscribed_tangent_sphere():
    # a flat square: a sphere under it touching the plane has zero SQEM (bar the regulariser)
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.0]])
    F = np.array([[0, 1, 2], [0, 2, 3]])
    A, b, c = vertex_quadrics(V, F, regularization=0.0)
    s = np.array([0.3, 0.4, -0.25, 0.25])  # centre 0.25 below, radius 0.25
    q = 0.5 * s @ A[0] @ s - b[0] @ s + c[0]
    assert abs(q) < 1e-12
    s_bad = np.array([0.3, 0.4, -0.25, 0.5])
    assert 0.5 * s_bad @ A[0] @ s_bad - b[0] @ s_bad + c[0] > 1e-3


@settings(max_examples=6, deadline=None)
@given(radius=st.floats(0.01, 100), cx=st.floats(-50, 50))
def test_a_ball_collapses_to_its_own_sphere(radius, cx):
    V, F = ball(radius, (cx, 1.0, -2.0))
    sm = sphere_mesh(V, F, 1)
    assert len(sm) == 1
    np.testing.assert_allclose(sm.centers[0], [cx, 1.0, -2.0], atol=1e-3 * radius + 1e-9)
    assert abs(sm.radii[0] / radius - 1) < 0.02
    assert (sm.vertex_sphere == 0).all()


def test_a_capsule_gives_spheres_on_its_axis_and_a_chain():
    m = trimesh.creation.capsule(height=4.0, radius=0.5, count=[24, 24])
    V, F = trimesh.remesh.subdivide_to_size(m.vertices, m.faces, max_edge=0.2)
    m = trimesh.Trimesh(V, F)
    V, F = np.asarray(m.vertices), np.asarray(m.faces, np.int64)
    calls = []
    sm = sphere_mesh(V, F, 4, progress=calls.append)
    assert len(sm) == 4 and calls[-1] == 1.0 and all(0 <= x <= 1 for x in calls)
    assert np.linalg.norm(sm.centers[:, :2], axis=1).max() < 0.1  # on the axis
    assert np.allclose(sm.radii, 0.5, atol=0.08)
    # connectivity: a path of spheres along z
    order = np.argsort(sm.centers[:, 2])
    for a, b in zip(order[:-1], order[1:]):
        assert [min(a, b), max(a, b)] in sm.edges.tolist()
    assert set(np.unique(sm.vertex_sphere)) == set(range(4))
    # each sphere replaces a connected patch of the surface (merges follow edges)
    from creator_nb.algorithms.rig.bone_heat import mesh_islands
    for s in range(4):
        keep = sm.vertex_sphere == s
        E = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
        E = E[keep[E].all(axis=1)]
        count, labels = mesh_islands(len(V), np.column_stack([E, E[:, 0]]))
        assert len(np.unique(labels[keep])) == 1


def test_separate_parts_never_merge():
    V1, F1 = ball(1.0, (0, 0, 0), 2)
    V2, F2 = ball(1.0, (5, 0, 0), 2)
    V, F = np.vstack([V1, V2]), np.vstack([F1, F2 + len(V1)])
    with pytest.warns(RigWarning, match="2 separate parts"):
        sm = sphere_mesh(V, F, 1)
    assert len(sm) == 2 and len(sm.edges) == 0
    assert sm.vertex_sphere[0] != sm.vertex_sphere[-1]


def test_bad_sphere_counts():
    V, F = ball(sub=1)
    for n in (0, len(V) + 1):
        with pytest.raises(RigError, match="spheres"):
            sphere_mesh(V, F, n)
    sm = sphere_mesh(V, F, len(V))
    assert len(sm) == len(V) and (sm.radii == 0).all()
