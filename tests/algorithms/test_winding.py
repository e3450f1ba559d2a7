import numpy as np
from hypothesis import given, settings, strategies as st
from matplotlib.path import Path as MplPath

from creator_nb.algorithms.sketch.winding import points_inside, signed_area, winding_number
from tests.conftest import circle


def test_square_inside_outside_and_orientation():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    w = winding_number([[0.5, 0.5], [2, 0.5], [-1, -1]], sq)
    assert w.tolist() == [1, 0, 0]
    assert winding_number([[0.5, 0.5]], sq[::-1]).tolist() == [-1]
    assert signed_area(sq) == 1.0 and signed_area(sq[::-1]) == -1.0


def test_double_loop_winds_twice():
    c = circle(0, 0, 1, 50)
    twice = np.vstack([c, c])
    assert winding_number([[0, 0]], twice).tolist() == [2]


def test_figure_eight_lobes_have_opposite_signs():
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    fe = np.column_stack([np.sin(t), 0.5 * np.sin(2 * t)])
    w = winding_number([[0.5, 0.0], [-0.5, 0.0]], fe)
    assert w[0] == -w[1] and abs(w[0]) == 1


@settings(max_examples=30, deadline=None)
@given(st.integers(5, 40), st.floats(0.2, 0.9), st.integers(0, 10_000))
def test_agrees_with_matplotlib_on_random_star_polygons(k, depth, seed):
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    rad = 1.0 - depth * rng.uniform(0, 1, k)
    P = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    Q = rng.uniform(-1.2, 1.2, (300, 2))
    ours = winding_number(Q, P) != 0
    ref = MplPath(P).contains_points(Q)
    # points within 1e-9 of an edge may go either way
    assert (ours != ref).sum() == 0


def test_points_inside_with_hole():
    outer = circle(0, 0, 2, 80)
    hole = circle(0, 0, 1, 60)[::-1]
    inside = points_inside([[0, 0], [1.5, 0], [3, 0]], [outer, hole])
    assert inside.tolist() == [False, True, False]


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 80), st.booleans())
def test_sweep_matches_every_pair_tested(seed, k, on_grid):
    # the y-sweep must give exactly the dense (query x edge) count, also for queries on vertices,
    # on edges and at the heights of horizontal edges (integer grids make those ties)
    from creator_nb.algorithms.sketch.winding import _winding_number_dense
    rng = np.random.default_rng(seed)
    P = rng.integers(0, 12, (k, 2)).astype(float) if on_grid else rng.normal(size=(k, 2))
    Q = np.vstack([rng.integers(-1, 13, (200, 2)).astype(float), P, 0.5 * (P + np.roll(P, 1, axis=0)),
                   rng.normal(size=(40, 2))])
    assert (winding_number(Q, P) == _winding_number_dense(Q, P)).all()
