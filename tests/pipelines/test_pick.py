"""Pointing in a 3-D view: rays, drag planes, hits, lasso selections (creator_nb.pipelines.pick)."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from creator_nb.errors import SelectionError
from creator_nb.pictures.view_setup import Camera
from creator_nb.pipelines.anima.selection import ScreenView
from creator_nb.pipelines.pick import (
    Cylinder,
    DragConstraint,
    Rectangle,
    Sphere,
    drag_plane_quaternion,
    facing_quaternion,
    lasso_selection,
    pointer_ray,
    ray_hits,
    ray_on_plane,
    ray_passes_near,
    sphere_aimed_at,
    view_direction,
)

rng = np.random.default_rng(7)


def _normal(q):
    return Rotation.from_quat(q).apply([0.0, 0.0, 1.0])


def test_facing_quaternion_turns_z_to_any_direction():
    for d in rng.normal(size=(20, 3)):
        np.testing.assert_allclose(_normal(facing_quaternion(d)), d / np.linalg.norm(d), atol=1e-9)
    np.testing.assert_allclose(facing_quaternion([0, 0, 0]), [0, 0, 0, 1])


def test_an_unturned_camera_gets_a_plane_facing_it_from_its_target():
    q = drag_plane_quaternion((0.3, 0.2, 0), camera_position=(0, 0, 5), camera_quaternion=(0, 0, 0, 1),
                              target=(0, 0, 1))
    np.testing.assert_allclose(_normal(q), [0, 0, 1], atol=1e-9)
    turned = Rotation.from_euler("y", 30, degrees=True).as_quat()
    np.testing.assert_allclose(drag_plane_quaternion((0, 0, 0), (1, 2, 3), turned), turned)


def test_an_axis_drag_plane_contains_its_axis_and_the_handle_moves_on_it():
    c = DragConstraint(kind="axis", direction=(1.0, 0.0, 0.0), origin=(0.0, 1.0, 0.0), grab=(0.1, 1.0, 0.0))
    q = drag_plane_quaternion(c.origin, camera_position=(2, 3, 6), camera_quaternion=(0.1, 0.2, 0, 0.97),
                              constraint=c)
    assert abs(_normal(q) @ [1, 0, 0]) < 1e-9
    moved = c((1.1, 1.7, -0.4))
    np.testing.assert_allclose(moved[1:], [1.0, 0.0], atol=1e-12)   # only x changes
    np.testing.assert_allclose(moved[0], 1.0, atol=1e-12)            # by the grab's motion along x


def test_ray_on_plane_lands_on_the_plane_and_misses_behind():
    q = facing_quaternion([0, 1, 1])
    for _ in range(10):
        o = rng.normal(size=3) + [0, 5, 5]
        hit = ray_on_plane(o, -o, (0, 0, 0), q)
        assert hit is not None and abs(np.dot(hit, _normal(q))) < 1e-9
    assert ray_on_plane((0, 5, 5), (0, 1, 1), (0, 0, 0), q) is None


def test_ray_hits_measure_distance_keep_order_and_drop_misses():
    shapes = {"far": Sphere((0, 0, -10), 1.0), "miss": Sphere((5, 5, 0), 0.5),
              "rod": Cylinder((-1, 0, -4), (1, 0, -4), 0.25),
              "card": Rectangle((0, 0, -2), (0.5, 0, 0), (0, 0.5, 0))}
    hits = ray_hits((0, 0, 0), (0, 0, -1), shapes)
    assert [k for _, k in hits] == ["far", "rod", "card"]
    np.testing.assert_allclose([t for t, _ in hits], [9.0, 3.75, 2.0])
    assert ray_hits((0, 0, 0), (0, 0, -1), {}) == []


def test_the_aimed_at_sphere_is_the_one_whose_centre_is_nearest_the_ray():
    centres = np.array([[0.0, 0.0, -5.0], [0.3, 0.0, -4.0], [0.0, 0.0, 5.0]])
    radii = np.array([1.0, 1.0, 1.0])
    assert sphere_aimed_at((0, 0, 0), (0.29, 0, -4), centres, radii) == 1
    assert sphere_aimed_at((0, 0, 0), (0, 0, -1), centres, radii) == 0   # the one behind the eye never
    assert sphere_aimed_at((0, 0, 0), (9, 0, -1), centres, radii) is None


def test_view_direction_and_passing_near():
    np.testing.assert_allclose(view_direction((1, 1, 1), (1, 1, 3)), [0, 0, 1])
    assert view_direction((1, 1, 1), (1, 1, 1)) is None
    assert ray_passes_near((0, 0, 0), (0, 0, -1), (0.05, 0, -3), 0.1)
    assert not ray_passes_near((0, 0, 0), (0, 0, -1), (0.5, 0, -3), 0.1)
    assert not ray_passes_near((0, 0, 0), (0, 0, 0), (0, 0, 0), 1.0)


def _square_view():
    cam = Camera(position=(0.0, 0.0, 4.0), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0), fov=40.0, near=0.1, far=50.0)
    view = ScreenView(camera=cam, width=200, height=200)
    g = np.linspace(-0.5, 0.5, 5)
    X, Y = np.meshgrid(g, g)
    V = np.stack([X.ravel(), Y.ravel(), np.zeros(25)], axis=1)
    F = np.array([[i * 5 + j, i * 5 + j + 1, (i + 1) * 5 + j + 1] for i in range(4) for j in range(4)]
                 + [[i * 5 + j, (i + 1) * 5 + j + 1, (i + 1) * 5 + j] for i in range(4) for j in range(4)])
    return view, V, F


def test_pointer_ray_through_the_centre_looks_at_the_target():
    view, _, _ = _square_view()
    origin, d = pointer_ray(view, 100.0, 100.0)
    np.testing.assert_allclose(origin, [0, 0, 4])
    np.testing.assert_allclose(d, [0, 0, -1], atol=1e-2)


def test_lasso_selection_combines_with_the_current_selection():
    view, V, F = _square_view()
    xy, _ = view.project(V)
    left = np.flatnonzero(V[:, 0] < 0)
    lo, hi = xy[left].min(axis=0) - 3, xy[left].max(axis=0) + 3
    box = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
    out = lasso_selection(V, F, view, box, current=[24], mode="replace", through=True)
    np.testing.assert_array_equal(out.picked, left)
    assert out.selection == sorted(left.tolist())
    assert lasso_selection(V, F, view, box, [24], "add", through=True).selection == [24] + sorted(left.tolist())
    assert lasso_selection(V, F, view, box, list(left) + [24], "subtract", through=True).selection == [24]
    with pytest.raises(SelectionError):
        lasso_selection(V, F, view, box[:2], [], "replace")
