"""Hostile and careless input to the modeling pipeline: sizes, coordinates, options, types.

Every call ends in a valid closed model or in a CreatorError naming what is wrong;
never a numpy/PIL traceback, a memory blow-up or a silently wrong model.
"""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from shapely.geometry import Polygon
from shapely.ops import unary_union

from creator_nb.errors import CreatorError, ImageError, InvalidStrokeError, OpenStrokeError, OptionError
from creator_nb.pipelines.sketch.modeling import LIMITS, MAX_TEXTURE, Frame, from_strokes, model_from_loops
from creator_nb.model.scene import Stroke
from tests.conftest import circle
from tests.test_modeling import check_closed_manifold


def rim_pixels(model):
    frame = Frame(tuple(model.meta["origin_px"]), model.meta["px_per_unit"])
    return frame.to_pixels(model.V[model.meta["boundary"]])


@pytest.mark.parametrize("cx, cy", [(1e5, 1e5), (-300.0, -250.0), (0.0, 0.0), (-1e6, 3e6)])
def test_texture_is_sized_from_the_strokes_box(cx, cy):
    outline = circle(cx, cy, 50.0)
    m = from_strokes([outline], target_vertices=800)
    check_closed_manifold(m)
    assert max(m.texture.shape[:2]) <= 2 * 50 + 2 * 16 + 2   # the box, not the largest coordinate
    assert m.UV.min() >= 0.0 and m.UV.max() <= 1.0
    rim = rim_pixels(m)   # the model maps back to the drawing's own pixels
    assert np.abs(np.hypot(rim[:, 0] - cx, rim[:, 1] - cy) - 50.0).max() < 2.0


def test_a_huge_drawing_is_scaled_not_allocated():
    outline = circle(2e5, 1e5, 1e5)
    m = from_strokes([outline], target_vertices=800)
    check_closed_manifold(m)
    assert max(m.texture.shape[:2]) <= MAX_TEXTURE
    assert m.meta["work_frame"]["scale"] < 1 and any("scaled" in w for w in m.meta["warnings"])
    rim = rim_pixels(m)
    assert np.abs(np.hypot(rim[:, 0] - 2e5, rim[:, 1] - 1e5) / 1e5 - 1.0).max() < 0.01


def test_canvas_size_is_used_when_the_strokes_lie_on_it():
    m = from_strokes([circle()], canvas_size=(640, 480), target_vertices=800)
    assert "work_frame" not in m.meta
    m2 = from_strokes([circle(-50, 0, 40)], canvas_size=(640, 480), target_vertices=800)  # off the canvas
    assert m2.UV.min() >= 0 and m2.UV.max() <= 1


def test_many_overlapping_strokes_give_their_union():
    rng = np.random.default_rng(3)
    strokes = [circle(300 + rng.uniform(-100, 100), 300 + rng.uniform(-100, 100), 60, n=80) for _ in range(200)]
    stages = {}
    m = from_strokes(strokes, target_vertices=1500, stages=stages)
    check_closed_manifold(m)
    union = unary_union([Polygon(s) for s in strokes])
    got = sum(abs(Polygon(L).area) for L in stages["contour"].outer) - \
        sum(abs(Polygon(L).area) for L in stages["contour"].holes)
    assert got == pytest.approx(union.area, rel=0.02)


def test_repeated_and_retraced_strokes_add_nothing():
    one = from_strokes([circle()], target_vertices=800)
    many = from_strokes([circle()] * 1000, target_vertices=800)
    assert len(many.V) == len(one.V)
    rng = np.random.default_rng(0)
    traced = [circle() + rng.normal(0, 0.2, (120, 2)) for _ in range(300)]  # traced again and again
    m = from_strokes(traced, target_vertices=800)
    check_closed_manifold(m)


def test_a_noisy_stroke_of_100k_points():
    rng = np.random.default_rng(1)
    P = circle(300, 300, 150, n=100_000) + rng.normal(0, 1.0, (100_000, 2))
    stages = {}
    m = from_strokes([P], target_vertices=1500, stages=stages)
    check_closed_manifold(m)
    (L,) = stages["contour"].outer
    assert sum(len(x) for x in stages["contour"].loops) < 5000
    assert abs(Polygon(L).area) == pytest.approx(np.pi * 150 ** 2, rel=0.03)


BAD_OPTIONS = [("target_vertices", -5), ("target_vertices", 10 ** 9), ("target_vertices", 2.5),
               ("target_vertices", "3000"), ("thickness", 0), ("thickness", float("nan")), ("thickness", -1),
               ("thickness", 1e6), ("min_angle", 40), ("min_angle", -1), ("smooth_iterations", -1),
               ("smooth_iterations", 10 ** 6), ("close_tolerance", float("inf")), ("holes", "abc"),
               ("allow_parts", "yes"), ("inflation", "balloon"), ("inflation", None), ("canvas_size", (0, 10)),
               ("canvas_size", 5), ("canvas_size", (1e9, 10)), ("progress", 3), ("target_vertices", True),
               ("name", 3), ("stages", [])]


@pytest.mark.parametrize("name, value", BAD_OPTIONS)
def test_bad_options_name_the_argument(name, value):
    with pytest.raises(OptionError) as err:
        from_strokes([circle()], **{name: value})
    assert err.value.argument == name and name in str(err.value)


@pytest.mark.parametrize("name, value", [("max_area", 0), ("max_area", 1e-6), ("max_area", float("nan")),
                                         ("min_angle", 35), ("thickness", 0), ("target_vertices", -5)])
def test_model_from_loops_options_are_bounded(name, value):
    with pytest.raises(OptionError) as err:
        model_from_loops([circle()], **{name: value})
    assert err.value.argument == name


def test_limits_are_the_documented_ranges():
    for name, r in LIMITS.items():
        assert r.lo < r.hi, name
    assert LIMITS["min_angle"].hi <= 34


@pytest.mark.parametrize("strokes", [["abc"], [{"x": 1}], [[[1, 2], [3]]], "abc", [None], circle(),
                                     [[["a", "b"], [1, 2], [3, 4]]], 5, [np.array([[1, np.nan]] * 5)]])
def test_strokes_of_the_wrong_type(strokes):
    with pytest.raises(CreatorError) as err:
        from_strokes(strokes)
    assert isinstance(err.value, (InvalidStrokeError, OptionError))


@pytest.mark.parametrize("points", ["abc", {"x": 1}, [[1, 2], [3]], None, [["a", "b"]]])
def test_stroke_class_refuses_junk(points):
    with pytest.raises(InvalidStrokeError):
        Stroke(points)
    with pytest.raises(InvalidStrokeError):
        Stroke([[0, 0], [1, 1]], width="wide")


def drawing(dtype):
    img = np.full((480, 640, 3), 255, dtype=np.uint8)
    img[150:290, 230:370] = (200, 40, 40)
    if dtype == "float":
        return img / 255.0
    if dtype == "float255":
        return img.astype(np.float32)
    if dtype == "uint16":
        return img.astype(np.uint16) * 257
    if dtype == "grey":
        return img[..., 0]
    return img


@pytest.mark.parametrize("dtype", ["float", "float255", "uint16", "grey"])
def test_image_types_are_converted_not_black(dtype):
    ref = from_strokes([circle()], image=drawing("uint8"), target_vertices=800)
    m = from_strokes([circle()], image=drawing(dtype), target_vertices=800)
    if dtype == "grey":
        assert np.array_equal(m.texture[..., 0], ref.texture[..., 0])
    else:
        assert np.array_equal(m.texture, ref.texture)


@pytest.mark.parametrize("image", [np.full((10, 10, 3), np.nan), np.full((10, 10, 3), -1.0), "pic.png",
                                   np.zeros((10, 10, 5)), np.zeros((0, 10, 3)), np.full((4, 4, 3), 1e4)])
def test_unusable_images(image):
    with pytest.raises(ImageError):
        from_strokes([circle()], image=image)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.one_of(
    st.lists(st.tuples(st.floats(-1e7, 1e7), st.floats(-1e7, 1e7)), max_size=40),
    st.lists(st.tuples(st.integers(-5, 600), st.integers(-5, 600)), min_size=3, max_size=60),
    st.just("x"), st.none(), st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
    st.lists(st.lists(st.integers(0, 300), max_size=3), max_size=5)), max_size=6),
    st.sampled_from([1, -5, 3000, 0.5, float("nan"), "a"]))
def test_junk_gives_a_creator_error_or_a_closed_model(strokes, tv):
    try:
        m = from_strokes(strokes, target_vertices=tv if tv != 1 else 300)
    except CreatorError:
        return
    check_closed_manifold(m)
    assert m.UV.min() >= -1e-9 and m.UV.max() <= 1 + 1e-9


@pytest.mark.parametrize("scale", [1e300, 1e13])
def test_absurd_coordinates_are_refused(scale):
    with pytest.raises(InvalidStrokeError, match="beyond"):
        from_strokes([circle() * scale, -circle() * scale])


def test_stroke_objects_with_nan_points_are_refused():
    P = circle()
    P[5] = np.nan
    with pytest.raises(InvalidStrokeError, match="not numbers"):
        from_strokes([Stroke(P)])


JUNK = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 12, 10 ** 12), st.floats(allow_nan=True),
                 st.text(max_size=3), st.lists(st.integers(), max_size=2))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(st.sampled_from(["target_vertices", "thickness", "min_angle", "smooth_iterations",
                                        "close_tolerance", "holes", "allow_parts", "inflation", "canvas_size",
                                        "name"]), JUNK, min_size=1, max_size=3))
def test_junk_options_give_an_option_error_or_a_closed_model(options):
    try:
        m = from_strokes([circle(n=60)], **options)
    except OptionError as err:
        assert err.argument in options
        return
    except OpenStrokeError:
        # the circle's samples stop 10 px short of closing: without a closing tolerance it is open
        assert options.get("close_tolerance", 1) < 0.1
        return
    check_closed_manifold(m)
