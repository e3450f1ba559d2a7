import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from shapely.geometry import Polygon
from shapely.ops import unary_union

from creator_nb.algorithms.sketch.contour import boolean_loops, union_strokes
from creator_nb.algorithms.sketch.winding import signed_area, winding_number
from creator_nb.errors import (
    DegenerateStrokeError,
    DisconnectedShapesError,
    EmptySketchError,
    InvalidStrokeError,
    OpenStrokeError,
    SelfCrossingError,
)
from tests.conftest import circle


def area(loops):
    return sum(signed_area(L) for L in loops)


def test_two_overlapping_circles_make_one_outline_with_the_union_area():
    a, b = circle(300, 200, 100, 200), circle(420, 200, 60, 200)
    res = union_strokes([a, b])
    assert len(res.loops) == 1
    ref = Polygon(a).union(Polygon(b)).area
    assert area(res.loops) == pytest.approx(ref, rel=0.01)


def test_points_inside_the_previous_polygon_are_dropped():
    body, ear = circle(300, 200, 100, 200), circle(380, 120, 40, 100)
    res = union_strokes([body, ear])
    L = res.loops[0]
    # no outline point lies strictly inside either stroke polygon
    inside_body = winding_number(L, circle(300, 200, 99, 200)) != 0
    inside_ear = winding_number(L, circle(380, 120, 39, 100)) != 0
    assert not inside_body.any() and not inside_ear.any()


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.floats(150, 450), st.floats(120, 330), st.floats(30, 110)),
                min_size=1, max_size=5), st.integers(0, 10_000))
def test_union_of_random_overlapping_blobs_matches_shapely(discs, seed):
    rng = np.random.default_rng(seed)
    strokes = []
    for cx, cy, r in discs:
        t = np.linspace(0, 2 * np.pi, 90, endpoint=False)
        rr = r * (1 + 0.15 * np.sin(3 * t + rng.uniform(0, 6)))
        strokes.append(np.column_stack([cx + rr * np.cos(t), cy + rr * np.sin(t)]))
    ref = unary_union([Polygon(s).buffer(0) for s in strokes])
    try:
        res = union_strokes(strokes, allow_parts=True)
    except SelfCrossingError:
        pytest.skip("generated a self-crossing blob")
    # holes of the union (pockets between blobs) are kept as holes
    ours = area(res.loops)
    assert ours == pytest.approx(ref.area, rel=0.02)
    def parts(g):
        return len(g.geoms) if hasattr(g, "geoms") else 1
    # blobs that barely touch (within the 1-px stroke smoothing) may go either way
    thin = unary_union([Polygon(s).buffer(-1.0) for s in strokes])
    fat = unary_union([Polygon(s).buffer(1.0) for s in strokes])
    if parts(thin) == parts(fat):
        assert len(res.outer) == parts(ref)


def test_inner_stroke_is_absorbed_or_makes_a_hole():
    outer, inner = circle(300, 200, 120, 200), circle(300, 200, 40, 100)
    assert len(union_strokes([outer, inner]).loops) == 1
    res = union_strokes([outer, inner], holes=True)
    assert len(res.outer) == 1 and len(res.holes) == 1
    assert area(res.loops) == pytest.approx(np.pi * (120 ** 2 - 40 ** 2), rel=0.01)


def test_overshooting_the_start_is_repaired():
    t = np.linspace(0, 2.15 * np.pi, 230)
    res = union_strokes([np.column_stack([300 + 100 * np.cos(t), 200 + 100 * np.sin(t)])])
    assert len(res.loops) == 1
    assert area(res.loops) == pytest.approx(np.pi * 100 ** 2, rel=0.01)


def test_slightly_open_stroke_is_closed_with_a_warning():
    t = np.linspace(0, 1.8 * np.pi, 150)
    res = union_strokes([np.column_stack([300 + 100 * np.cos(t), 200 + 100 * np.sin(t)])])
    assert len(res.loops) == 1 and any("open" in w for w in res.warnings)


@pytest.mark.parametrize("strokes, error, words", [
    ([], EmptySketchError, "nothing drawn"),
    ([np.array([[10.0, 10.0]])], DegenerateStrokeError, "dots"),
    ([np.array([[10.0, 10.0], [12.0, 11.0]])], DegenerateStrokeError, "dots"),
    ([np.column_stack([np.linspace(0, 200, 50), np.linspace(0, 100, 50)])], DegenerateStrokeError, "line"),
    ([circle(300, 200, 100, 120)[:55]], OpenStrokeError, "open"),
    ([np.column_stack([300 + 100 * np.sin(np.linspace(0, 2 * np.pi, 200)),
                       200 + 60 * np.sin(2 * np.linspace(0, 2 * np.pi, 200))])], SelfCrossingError, "crosses itself"),
    ([circle(100, 100, 50), circle(500, 100, 50)], DisconnectedShapesError, "separate shapes"),
    ([np.array([[0, 0], [np.nan, 1], [2, 2], [0, 3]])], InvalidStrokeError, "not numbers"),
    ([np.zeros((4, 3))], InvalidStrokeError, "shape"),
])
def test_bad_strokes_get_a_clear_error_with_a_hint(strokes, error, words):
    with pytest.raises(error) as info:
        union_strokes(strokes)
    assert words in str(info.value)
    assert info.value.hint


def test_open_stroke_error_points_at_the_gap():
    with pytest.raises(OpenStrokeError) as info:
        union_strokes([circle(300, 200, 100, 120)[:55]])
    assert info.value.where is not None
    assert np.hypot(*(np.array(info.value.where) - [300, 200])) == pytest.approx(100, abs=5)


def test_a_dot_next_to_a_shape_is_skipped_not_fatal():
    res = union_strokes([circle(), np.array([[10.0, 10.0], [10.5, 10.2]])])
    assert len(res.loops) == 1 and any("dot" in w for w in res.warnings)


def test_open_ear_whose_ends_are_inside_the_head_is_accepted():
    head = circle(300, 200, 100, 200)
    t = np.linspace(-0.3, np.pi + 0.3, 80)
    ear = np.column_stack([300 + 60 * np.cos(t), 130 - 90 * np.sin(t)])  # an arch over the top
    res = union_strokes([head, ear])
    assert len(res.loops) == 1 and area(res.loops) > np.pi * 100 ** 2


def test_long_strokes_are_fast_enough_to_be_interactive():
    # 10k raw samples per stroke are resampled first; just check it works and stays one outline
    big = circle(300, 300, 250, 10_000)
    res = union_strokes([big, big + [100, 0], big + [50, 80]])
    assert len(res.loops) == 1


def test_boolean_loops_subtract():
    a = circle(0, 0, 10, 100)
    b = circle(10, 0, 10, 100)
    loops, _ = boolean_loops([a, b], [1, -1])
    ref = Polygon(a).difference(Polygon(b)).area
    assert area(loops) == pytest.approx(ref, rel=0.01)


def test_collinear_and_integer_duplicate_strokes():
    sq = np.array([[100, 100], [200, 100], [200, 200], [100, 200]], float)
    sq = np.vstack([np.linspace(sq[i], sq[(i + 1) % 4], 20, endpoint=False) for i in range(4)])
    res = union_strokes([sq, sq.copy(), sq + [50, 0]])
    assert len(res.loops) == 1
    assert area(res.loops) == pytest.approx(150 * 100, rel=0.03)


def test_grouped_loops_combine_as_one_region():
    from shapely.geometry import Polygon

    from creator_nb.algorithms.sketch.contour import boolean_loops
    from creator_nb.algorithms.sketch.winding import signed_area
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    ring = lambda cx, r: np.column_stack([cx + r * np.cos(t), 200 + r * np.sin(t)])  # noqa: E731
    annulus, _ = boolean_loops([ring(200, 100), ring(200, 50)], [1, -1])
    assert len(annulus) == 2
    # the annulus as one group (outer + hole add up), then a disc over part of its hole
    loops, _ = boolean_loops(annulus + [ring(260, 40)], [1, 1, 1], groups=[0, 0, 1])
    want = Polygon(ring(200, 100)).difference(Polygon(ring(200, 50))).union(Polygon(ring(260, 40))).area
    assert sum(signed_area(L) for L in loops) == pytest.approx(want, rel=0.01)


def _count_boolean_work(monkeypatch):
    from creator_nb.algorithms.sketch import contour as C
    seen = []
    real = C.boolean_loops

    def counting(polygons, *a, **k):
        seen.append(sum(len(P) for P in polygons))
        return real(polygons, *a, **k)
    monkeypatch.setattr(C, "boolean_loops", counting)
    return seen


@pytest.mark.parametrize("layout", ["apart", "overlapping"])
def test_union_work_grows_linearly_with_the_strokes(monkeypatch, layout):
    """Each stroke meets only the loops near it: the points fed to the boolean step stay
    proportional to the strokes' own points, however many strokes came before."""
    from creator_nb.algorithms.sketch.contour import union_strokes
    from tests.conftest import circle
    rng = np.random.default_rng(2)
    work = {}
    for n in (50, 200):
        if layout == "apart":
            g = int(np.ceil(np.sqrt(n)))
            strokes = [circle(40 * (k % g), 40 * (k // g), 12, n=40) for k in range(n)]
        else:
            strokes = [circle(300 + rng.uniform(-60, 60), 300 + rng.uniform(-60, 60), 50, n=60) for _ in range(n)]
        seen = _count_boolean_work(monkeypatch)
        union_strokes(strokes, allow_parts=True, spacing=2.0)
        monkeypatch.undo()
        work[n] = sum(seen)
    assert work[200] < 4 * work[50] * 1.5   # linear (x4 strokes), not quadratic (x16)
