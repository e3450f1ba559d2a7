"""Constrained drags: an arrow drag moves along its axis only, whatever the camera; degenerate views stay finite."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from creator_nb.algorithms.pick.constrained_drag import (
    axis_drag_plane_normal,
    constrained_position,
    drag_plane_normal,
    project_onto_axis,
    project_onto_plane,
    ray_plane_intersection,
    unit,
)

coord = st.floats(-5, 5, allow_nan=False, allow_infinity=False)
vec = st.tuples(coord, coord, coord).map(np.array)
direction = vec.filter(lambda v: np.linalg.norm(v) > 1e-2)


def _rays_through(camera, target, rng, n=8, spread=0.3):
    """Mouse rays from ``camera`` through points around ``target`` (a small drag on screen)."""
    pts = target + spread * rng.normal(size=(n, 3))
    return [p - camera for p in pts]


@settings(max_examples=150, deadline=None)
@given(camera=vec, origin=vec, axis=direction, seed=st.integers(0, 2**31 - 1))
def test_an_arrow_drag_moves_along_the_axis_only(camera, origin, axis, seed):
    assume(np.linalg.norm(camera - origin) > 0.5)
    a = unit(axis)
    view = origin - camera
    normal = axis_drag_plane_normal(a, view)
    assert abs(normal @ a) < 1e-9 and np.isclose(np.linalg.norm(normal), 1.0)
    assert normal @ view <= 1e-9                      # it faces the camera
    rng = np.random.default_rng(seed)
    grab = ray_plane_intersection(camera, view, origin, normal)   # the gizmo grabbed under the mouse
    assume(grab is not None)
    for ray in _rays_through(camera, origin, rng):
        hit = ray_plane_intersection(camera, ray, origin, normal)
        if hit is None:
            continue
        assert abs((hit - origin) @ normal) < 1e-6 * (1 + np.linalg.norm(hit - origin))   # on the plane
        moved = constrained_position(origin, grab, hit, "axis", a) - origin
        off_axis = moved - (moved @ a) * a
        assert np.linalg.norm(off_axis) <= 1e-9 * (1 + np.linalg.norm(moved))


def test_the_drag_plane_faces_the_camera_as_much_as_possible():
    # among planes containing the axis, no other normal is closer to the view
    rng = np.random.default_rng(3)
    for _ in range(50):
        a, v = unit(rng.normal(size=3)), rng.normal(size=3)
        n = axis_drag_plane_normal(a, v)
        best = abs(n @ unit(v))
        for t in np.linspace(0, np.pi, 37):
            p = np.cross(a, n)
            other = np.cos(t) * n + np.sin(t) * p
            assert abs(other @ unit(v)) <= best + 1e-12


@pytest.mark.parametrize("axis", [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1)])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_view_along_the_axis_gives_a_finite_plane(axis, sign):
    a = unit(axis)
    for view in (sign * a, sign * a + 1e-12, np.zeros(3)):
        n = axis_drag_plane_normal(a, view)
        assert np.all(np.isfinite(n)) and np.isclose(np.linalg.norm(n), 1.0) and abs(n @ a) < 1e-9
    # a drag on that (edge-on) plane still moves along the axis, no NaN
    origin = np.array([0.3, -0.2, 0.1])
    n = axis_drag_plane_normal(a, a)
    p = origin + 0.7 * a + 0.2 * np.cross(a, n)
    moved = constrained_position(origin, origin, p, "axis", a)
    assert np.all(np.isfinite(moved))
    np.testing.assert_allclose(moved, origin + 0.7 * a, atol=1e-12)


def test_a_ray_parallel_to_the_plane_or_away_from_it_misses():
    assert ray_plane_intersection((0, 0, 5), (1, 0, 0), (0, 0, 0), (0, 0, 1)) is None
    assert ray_plane_intersection((0, 0, 5), (0, 0, 1), (0, 0, 0), (0, 0, 1)) is None   # behind
    np.testing.assert_allclose(ray_plane_intersection((0, 0, 5), (0, 0.5, -1), (0, 0, 0), (0, 0, 1)),
                               (0, 2.5, 0))


@settings(max_examples=100, deadline=None)
@given(origin=vec, grab=vec, point=vec, normal=direction)
def test_a_plane_drag_keeps_the_normal_coordinate(origin, grab, point, normal):
    n = unit(normal)
    moved = constrained_position(origin, grab, point, "plane", n)
    assert abs((moved - origin) @ n) < 1e-9 * (1 + np.abs(moved).max())
    # and follows the in-plane motion of the mouse exactly
    d = point - grab
    np.testing.assert_allclose(moved - origin, d - (d @ n) * n, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(origin=vec, point=vec, axis=direction)
def test_projections_are_idempotent_and_orthogonal(origin, point, axis):
    on_axis = project_onto_axis(point, origin, axis)
    np.testing.assert_allclose(project_onto_axis(on_axis, origin, axis), on_axis, atol=1e-9)
    assert abs((point - on_axis) @ unit(axis)) < 1e-9 * (1 + np.abs(point).max())
    on_plane = project_onto_plane(point, origin, axis)
    np.testing.assert_allclose(on_plane - origin, point - on_axis, atol=1e-9)   # the two parts add up


def test_grabbing_off_centre_does_not_jump():
    origin = np.array([1.0, 2.0, 3.0])
    grab = origin + [0.05, 0.4, -0.02]           # on the Y arrow, not at the centre
    np.testing.assert_allclose(constrained_position(origin, grab, grab, "axis", (0, 1, 0)), origin)
    np.testing.assert_allclose(constrained_position(origin, grab, grab + [0.3, 0.2, 0.1], "axis", (0, 1, 0)),
                               origin + [0, 0.2, 0])


def test_stacks_of_points_and_inputs_untouched():
    origin, grab = np.zeros(3), np.zeros(3)
    pts = np.random.default_rng(0).normal(size=(5, 4, 3))
    keep = pts.copy()
    out = constrained_position(origin, grab, pts, "axis", (0, 0, 2))
    assert out.shape == pts.shape and np.array_equal(pts, keep)
    np.testing.assert_allclose(out[..., :2], 0.0)
    np.testing.assert_allclose(constrained_position(origin, grab, pts, "free", (0, 0, 1)), pts)


def test_bad_arguments():
    with pytest.raises(ValueError, match="non-zero"):
        unit((0, 0, 0))
    with pytest.raises(ValueError, match="kind"):
        drag_plane_normal("spiral", (1, 0, 0), (0, 0, -1))
    with pytest.raises(ValueError, match="kind"):
        constrained_position((0, 0, 0), (0, 0, 0), (1, 1, 1), "spiral", (1, 0, 0))
    np.testing.assert_allclose(drag_plane_normal("free", (1, 0, 0), (0, 0, -2)), (0, 0, 1))
    np.testing.assert_allclose(drag_plane_normal("plane", (0, 3, 0), (0, 0, -2)), (0, 1, 0))


def test_ray_point_distance():
    from creator_nb.algorithms.pick.constrained_drag import ray_point_distance
    assert ray_point_distance((0, 0, 5), (0, 0, -1), (0.3, 0.4, 0)) == pytest.approx(0.5)
    assert ray_point_distance((0, 0, 5), (0, 0, -2), (0, 0, 9)) == pytest.approx(4.0)   # behind: to the origin
