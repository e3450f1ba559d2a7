"""Boundary checks: numbers, flags, points and images in every common form."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from creator_nb.pipelines.checks import Range, as_rgba_image, check_flag, check_number, check_points
from creator_nb.errors import ImageError, InvalidStrokeError, OptionError

R = Range(1, 10, integer=True)


@pytest.mark.parametrize("value, want", [(3, 3), (np.int64(4), 4), (np.float32(5.0), 5), (10.0, 10), (1, 1)])
def test_numbers_in_range(value, want):
    got = check_number(value, "n", R)
    assert got == want and type(got) is int


@pytest.mark.parametrize("value", [0, 11, 2.5, True, np.bool_(False), "3", None, [3], float("nan"), float("inf"),
                                   complex(3, 0)])
def test_numbers_refused(value):
    with pytest.raises(OptionError) as err:
        check_number(value, "n", R)
    assert err.value.argument == "n" and "n" in str(err.value)


def test_open_lower_bound():
    r = Range(0, 1, lo_open=True)
    assert check_number(1e-9, "x", r) == 1e-9
    with pytest.raises(OptionError):
        check_number(0.0, "x", r)


@pytest.mark.parametrize("value, want", [(True, True), (np.bool_(False), False), (1, True), (0, False)])
def test_flags(value, want):
    assert check_flag(value, "f") is want


@pytest.mark.parametrize("value", ["abc", "False", 2, None, 0.5])
def test_flags_refused(value):
    with pytest.raises(OptionError):
        check_flag(value, "f")


def test_points_are_copied_and_shaped():
    src = [[1, 2], [3, 4], [5, 6]]
    P = check_points(src, "stroke 1")
    assert P.dtype == np.float64 and P.shape == (3, 2)
    A = np.array(src, dtype=np.int32)
    Q = check_points(A, "stroke 1")
    Q[0, 0] = 99
    assert A[0, 0] == 1
    assert check_points([7, 8], "s").shape == (1, 2)


@pytest.mark.parametrize("raw", ["ab", b"ab", {"a": 1}, None, [[1, 2], [3]], [[1, 2, 3]], [["x", "y"]],
                                 np.zeros((2, 2, 2)), [[1, np.inf]]])
def test_points_refused(raw):
    with pytest.raises(InvalidStrokeError):
        check_points(raw, "stroke 2")


@settings(max_examples=30, deadline=None)
@given(arrays(np.uint8, st.tuples(st.integers(1, 6), st.integers(1, 6), st.sampled_from([3, 4]))))
def test_uint8_images_are_kept_exactly(img):
    out = as_rgba_image(img)
    assert np.array_equal(out[..., :3], img[..., :3])
    assert (out[..., 3] == (img[..., 3] if img.shape[2] == 4 else 255)).all()


@settings(max_examples=30, deadline=None)
@given(arrays(np.uint8, st.tuples(st.integers(1, 6), st.integers(1, 6), st.just(3))))
def test_other_encodings_of_the_same_image_agree(img):
    ref = as_rgba_image(img)
    others = [img / 255.0, img.astype(np.uint16) * 257, img.astype(np.int64)]
    if img.max() > 1:  # floats of at most 1 are read as 0-1 values: a 0-255 float image must exceed 1
        others.append(img.astype(np.float32))
    for other in others:
        assert np.abs(as_rgba_image(other).astype(int) - ref).max() <= 1


def test_grey_bool_and_grey_alpha():
    g = np.array([[0, 128], [255, 7]], dtype=np.uint8)
    out = as_rgba_image(g)
    assert (out[..., 0] == g).all() and (out[..., 1] == g).all() and (out[..., 3] == 255).all()
    b = as_rgba_image(np.array([[True, False]]))
    assert b[0, 0, 0] == 255 and b[0, 1, 0] == 0
    ga = as_rgba_image(np.dstack([g, 255 - g]))
    assert (ga[..., 3] == 255 - g).all()


@pytest.mark.parametrize("img", [np.zeros((3, 3), dtype=object), np.zeros((3, 3, 3), dtype=complex),
                                 np.full((3, 3, 3), 2.0e3), np.full((3, 3), 70000, dtype=np.int64), "x"])
def test_images_refused(img):
    with pytest.raises(ImageError):
        as_rgba_image(img)
