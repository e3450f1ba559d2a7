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


# -- spheres inside the model, coincident spheres merged, chains along shortest paths ----------------

def _figure_model(seed):
    import creator_nb
    from creator_nb.model.scene import Stroke
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2 * np.pi, 70, endpoint=False)

    def ell(cx, cy, rx, ry):
        P = np.column_stack([cx + rx * np.cos(t), cy + ry * np.sin(t)])
        return np.vstack([P, P[:1]])

    bw, bh = rng.uniform(70, 110), rng.uniform(90, 130)
    strokes = [Stroke(ell(300, 250, bw, bh)), Stroke(ell(300, 250 - bh - 35, 45, 40))]
    for k, s in enumerate((1, -1), start=1):
        strokes.append(Stroke(ell(300 + s * bw * 0.7, 250 + rng.uniform(-20, 20), 18, rng.uniform(50, 80)),
                              part=k if seed % 2 else 0))
    return creator_nb.from_strokes(strokes, target_vertices=1500)


@settings(max_examples=4, deadline=None)
@given(seed=st.integers(0, 1000), n=st.integers(6, 16))
def test_auto_spheres_lie_inside_the_model_apart_and_linked(seed, n):
    from creator_nb.algorithms.rig.sqem import sphere_chains
    from creator_nb.pipelines.rig.rigging import auto_spheres, chains_to_skeleton, joints_outside

    model = _figure_model(seed)
    sm = auto_spheres(model, n)
    assert not joints_outside(model.V, model.F, sm.centers).any()
    assert (sm.radii > 0).all()
    D = np.linalg.norm(sm.centers[:, None] - sm.centers[None], axis=2) + np.eye(len(sm)) * 1e9
    assert (D >= 0.25 * np.minimum(sm.radii[:, None], sm.radii[None])).all()      # none coincide
    root = int(np.argmin(np.linalg.norm(sm.centers - model.V.mean(0), axis=1)))
    chains = sphere_chains(sm, root)
    links = {tuple(e) for e in sm.edges.tolist()}
    assert sorted({x for c in chains for x in c}) == list(range(len(sm)))         # every sphere reached
    for c in chains:
        assert c[0] == root and all(tuple(sorted(p)) in links for p in zip(c[:-1], c[1:]))
    leaves = {c[-1] for c in chains}
    assert not any(x in leaves for c in chains for x in c[:-1])                 # no chain runs through a tip
    chains_to_skeleton(sm, chains)


def test_inside_spheres_moves_an_outside_sphere_into_the_middle_of_the_model():
    import trimesh
    from creator_nb.algorithms.rig.sqem import SphereMesh, inside_spheres
    from creator_nb.pipelines.rig.rigging import joints_outside

    box = trimesh.creation.box((2.0, 1.0, 0.5))
    V, F = np.asarray(box.vertices, float), np.asarray(box.faces, np.int64)
    vs = (V[:, 0] > 0).astype(np.int64)
    sm = SphereMesh(centers=np.array([[-0.5, 0, 0.0], [1.5, 0.8, 0.0]]), radii=np.array([0.2, 0.0]),
                    edges=np.array([[0, 1]]), vertex_sphere=vs)
    out = inside_spheres(V, F, sm)
    assert not joints_outside(V, F, out.centers).any() and (out.radii > 0).all()
    assert abs(out.centers[1, 2]) < 0.05                                    # half-way through the thickness
    assert np.array_equal(out.centers[0], sm.centers[0])                    # an inside sphere stays
