import numpy as np
import pytest

from creator_nb.algorithms.sketch.triangulate import (
    area_for_target,
    boundary_edges,
    edge_length_for_area,
    triangulate_loops,
)
from creator_nb.algorithms.sketch.winding import signed_area
from tests.conftest import circle


def tri_area(V, F):
    a, b = V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]
    return 0.5 * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])


def min_angles(V, F):
    out = []
    for k in range(3):
        a, b, c = V[F[:, k]], V[F[:, (k + 1) % 3]], V[F[:, (k + 2) % 3]]
        u, v = b - a, c - a
        cos = (u * v).sum(1) / np.linalg.norm(u, axis=1) / np.linalg.norm(v, axis=1)
        out.append(np.degrees(np.arccos(np.clip(cos, -1, 1))))
    return np.min(out, axis=0)


def test_quality_area_and_orientation():
    L = circle(0, 0, 100, 200)
    V, F = triangulate_loops([L], max_area=20.0, min_angle=30)
    A = tri_area(V, F)
    assert (A > 0).all()
    assert A.max() <= 20.0 * 1.0001
    assert min_angles(V, F).min() >= 29.9
    assert A.sum() == pytest.approx(signed_area(L), rel=1e-9)
    # the input boundary is kept (conforming: it may be split, never moved)
    assert np.allclose(V[:len(L)], L)


def test_hole_is_left_empty():
    outer, hole = circle(0, 0, 100, 200), circle(0, 0, 40, 100)[::-1]
    V, F = triangulate_loops([outer, hole], max_area=30.0)
    assert tri_area(V, F).sum() == pytest.approx(signed_area(outer) + signed_area(hole), rel=1e-9)
    assert len(boundary_edges(F)) >= 300


def test_concave_star_is_not_filled_in():
    ang = -np.pi / 2 + np.arange(10) * np.pi / 5
    rad = np.where(np.arange(10) % 2 == 0, 100, 40)
    star = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    V, F = triangulate_loops([star], max_area=50.0)
    assert tri_area(V, F).sum() == pytest.approx(abs(signed_area(star)), rel=1e-9)


def test_target_helpers_are_consistent():
    a = area_for_target(10_000.0, 1000)
    assert a > 0
    assert edge_length_for_area(a) ** 2 * np.sqrt(3) / 4 == pytest.approx(a)


def test_boundary_edges_of_two_triangles():
    F = np.array([[0, 1, 2], [0, 2, 3]])
    E = boundary_edges(F)
    assert sorted(map(tuple, np.sort(E, axis=1))) == [(0, 1), (0, 3), (1, 2), (2, 3)]


def test_steiner_budget_bounds_the_work_and_min_angle_is_checked():
    from creator_nb.algorithms.sketch.triangulate import triangulate_loops
    from creator_nb.errors import ModelingError
    t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    L = np.column_stack([np.cos(t), np.sin(t)]) * 100
    V, F = triangulate_loops([L], 1.0, 30.0, max_steiner=500)
    assert len(V) <= 64 + 500 and len(F) > 0
    free, _ = triangulate_loops([L], 1.0, 30.0)
    assert len(free) > len(V)
    with pytest.raises(ModelingError):
        triangulate_loops([L], 10.0, 40.0)


@pytest.mark.parametrize("seed", range(4))
def test_boundary_from_neighbours_is_the_counted_boundary(seed):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2 * np.pi, 90, endpoint=False)
    r = 60 * (1 + 0.4 * np.sin(rng.integers(2, 7) * t))
    outer = np.column_stack([r * np.cos(t), r * np.sin(t)])
    hole = circle(0, 0, 8, 20)[::-1]
    V, F, Eb = triangulate_loops([outer, hole], rng.uniform(5, 40), return_boundary=True)
    ref = boundary_edges(F)
    assert sorted(map(tuple, Eb)) == sorted(map(tuple, ref))   # same edges, same orientation
