"""What the AR view draws, as arrays: the camera, the occluder without the plane, shadows, walk keys."""
from __future__ import annotations


import numpy as np
import pytest

from creator_nb.model.placement import ARPlane
from creator_nb.pipelines.ar import view as drawn

from tests.widgets.ar.test_view import H, W, make_scene  # noqa: E402


def test_the_camera_and_the_photo_rectangle_come_from_the_intrinsics():
    sc = make_scene(depth=False)
    c = drawn.camera_setup(sc.ar.plane, 640)
    K = sc.ar.plane.K
    assert c["fov"] == pytest.approx(np.degrees(2 * np.arctan(H / (2 * K[1, 1]))))
    assert c["aspect"] == pytest.approx(W / H) and c["height"] == 480 and c["exact"]
    D = np.linalg.norm(c["photo_position"] - c["position"])
    assert D == pytest.approx(drawn.PHOTO_DISTANCE * c["far"])
    assert c["photo_size"] == pytest.approx((D * W / K[0, 0], D * H / K[1, 1]))
    # straight ahead of the camera (a centred principal point)
    ahead = sc.ar.plane.camera_pose[:3, :3] @ [0, 0, -1.0]
    assert np.allclose((c["photo_position"] - c["position"]) / D, ahead)


def _floor_depth(plane, wall_from_row=None, wall_depth=2.0):
    t = plane.pixel_hits().t
    depth = np.where(np.isfinite(t), np.nan_to_num(t), 0.0)
    if wall_from_row is not None:
        depth[wall_from_row:wall_from_row + 40, 100:220] = wall_depth   # a box standing on the floor
    return depth.astype(np.float32)


def test_the_occluder_leaves_the_plane_out_and_keeps_what_stands_on_it():
    sc = make_scene(depth=True)
    plane = sc.ar.plane
    plane.depth = _floor_depth(plane)
    V, F = drawn.occluder_mesh(plane)
    assert len(F) == 0                           # only floor: nothing to hide behind
    plane.depth = _floor_depth(plane, wall_from_row=150)
    V, F = drawn.occluder_mesh(plane)
    assert len(F) > 100 and V.dtype == np.float32 and F.dtype == np.uint32
    # the box's points, back in the photo: where the box is
    uv, d = plane.project(V[np.unique(F)])
    assert np.all((uv[:, 0] > 95) & (uv[:, 0] < 225) & (uv[:, 1] > 145) & (uv[:, 1] < 195))
    assert np.allclose(d, 2.0, atol=1e-3)
    assert drawn.occluder_mesh(make_scene(depth=False).ar.plane) is None


def test_the_view_and_the_pictures_ask_the_plane_for_its_hits(monkeypatch):
    """One computation of the plane's pixel hits (and its tolerance) for the view and the pictures."""
    from creator_nb.pictures.ar_render import compose, plane_overlay

    sc = make_scene(depth=True)
    sc.ar.plane.depth = _floor_depth(sc.ar.plane, wall_from_row=150)
    sc.ar.click((160, 220), 0, sc.models[0].V)
    calls = []
    real = ARPlane.pixel_hits

    def counted(self):
        calls.append(self)
        return real(self)
    monkeypatch.setattr(ARPlane, "pixel_hits", counted)
    drawn.occluder_mesh(sc.ar.plane)
    plane_overlay(sc.ar.plane)
    compose(sc.ar, sc.models, shadows=True, grid=True, occlusion=True, supersample=1)
    assert len(calls) >= 4 and all(p is sc.ar.plane for p in calls)


def test_a_shadow_covers_the_footprint_of_the_shape_shown():
    sc = make_scene(depth=False)
    p = sc.ar.click((160, 200), 0, sc.models[0].V)
    V = sc.models[0].V
    c0, r0 = drawn.shadow_footprint(p, V)
    assert np.allclose(c0, p.position[[0, 2]]) and np.all(r0 > 0)
    c1, r1 = drawn.shadow_footprint(p, V, V + [1.0, 0.0, 0.0])   # moved a unit by its clip
    assert np.allclose(c1 - c0, (p.scale * p.rotation() @ [1.0, 0.0, 0.0])[[0, 2]]) and np.allclose(r1, r0)


def test_walk_keys_move_the_mesh_along_the_walk():
    from creator_nb.pipelines.ar.walk import placement_at, walk_clip

    sc = make_scene(depth=False)
    p = sc.ar.click((60, 200), 0, sc.models[0].V)
    p.walk = walk_clip(sc.ar, [(60, 200), (160, 190), (260, 200)], duration=2.0)
    times, pos, quat = drawn.walk_keys(p, sc.models[0].V)
    assert len(times) == len(p.walk.model_times) == len(pos) == len(quat)
    for k in (0, len(times) // 2, -1):
        q = placement_at(p, p.walk, float(times[k]))
        assert np.allclose(pos[k], q.matrix(sc.models[0].V)[:3, 3], atol=1e-5)
        assert np.allclose(quat[k], q.quaternion(), atol=1e-6)
    assert np.allclose(pos[0][[0, 2]], sc.ar.plane.hit((60, 200))[[0, 2]], atol=1e-3)


def test_the_path_and_the_grid_lie_just_above_the_plane():
    sc = make_scene(depth=False)
    seg = drawn.path_segments(sc.ar.plane, [(60, 200), (160, 190), (260, 200)])
    assert seg.shape == (4, 3) and np.allclose(seg[:, 1], drawn.LIFT["path"])
    assert drawn.path_segments(sc.ar.plane, []) is None
    one = drawn.path_segments(sc.ar.plane, [(60, 200)])    # a single click: a point
    assert one.shape == (2, 3) and np.allclose(one[0], one[1])
    g = drawn.grid_segments(sc.ar.plane)
    assert len(g) % 2 == 0 and np.allclose(g[:, 1], drawn.LIFT["grid"])
