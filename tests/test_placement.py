"""Models placed on a photo's plane: instances, click rays, refusals, scene files."""
from __future__ import annotations

import numpy as np
import pytest

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.plane import PlaneFit
from creator_nb.errors import PhotoARError
from creator_nb.io.rgbd import ARPhoto
from creator_nb.model.placement import ARPlane, ARScene, Placement, model_base
from creator_nb.pipelines.ar.plane import plane_from_photo
from creator_nb.model.scene import Model, Scene

W, H = 320, 240
K = cam.intrinsic_matrix(300.0, 300.0, (W - 1) / 2, (H - 1) / 2)


def floor_photo(pitch_deg=15.0, height=1.5):
    """A camera ``height`` above a floor, pitched down; returns (photo, fit, camera-to-world)."""
    T = cam.look_at_pose([0, height, 0], [0, height - np.tan(np.radians(pitch_deg)), -1.0])
    n_cam = T[:3, :3].T @ [0, 1, 0]
    offset = height
    point = np.linalg.inv(T)[:3, :3] @ [0, 0, -3.0] + np.linalg.inv(T)[:3, 3]
    corners = np.array([[-2, 0, -5], [2, 0, -5], [2, 0, -1], [-2, 0, -1]], float)
    corners_cam = (np.column_stack([corners, np.ones(4)]) @ np.linalg.inv(T).T)[:, :3]
    fit = PlaneFit(normal=n_cam, offset=offset, point=point, corners=corners_cam, area=16.0, source="clicks")
    rgb = np.full((H, W, 3), 128, np.uint8)
    return ARPhoto(rgb=rgb, K=K), fit, T


def box_model():
    import trimesh

    m = trimesh.creation.box(extents=(1.0, 2.0, 0.5))
    V = np.asarray(m.vertices) + [3.0, 5.0, 0.0]  # anywhere: placing puts its base on the plane
    return Model(V=V, F=np.asarray(m.faces), UV=np.zeros((len(V), 2)))


@pytest.fixture
def ar():
    photo, fit, T = floor_photo()
    return ARScene(plane=ARPlane.from_fit(photo, fit)), T


def test_click_places_the_model_where_the_ray_meets_the_plane(ar):
    ars, T = ar
    model = box_model()
    uv = np.array([200.0, 180.0])
    p = ars.click(uv, 0, model.V)
    # ground truth: intersect the pixel's ray with the floor y = 0 in the original world
    d = T[:3, :3] @ cam.pixel_ray(uv, K)
    o = T[:3, 3]
    X_true = o - o[1] / d[1] * d
    Xc_true = (np.linalg.inv(T) @ np.append(X_true, 1))[:3]
    assert np.allclose(ars.plane.to_camera(p.position)[0], Xc_true, atol=1e-9)
    # the model's lowest point is on the plane, its footprint centred there, scale per plane
    Vw = p.world_vertices(model.V)
    assert Vw[:, 1].min() == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(model_base(Vw)[[0, 2]], p.position[[0, 2]])
    assert np.ptp(Vw[:, 1]) == pytest.approx(ars.plane.model_height)
    # and it projects back to the clicked pixel
    assert np.allclose(ars.plane.project(p.position[None])[0], [uv], atol=1e-6)


def test_double_click_adds_instances_not_meshes(ar):
    ars, _ = ar
    model = box_model()
    sc = Scene()
    sc.add_model(model)
    sc.ar = ars
    ars.click((160, 200), 0, model.V)
    ars.update(0, model.V, yaw=0.7, scale=0.2)
    for u in (60, 110, 250):
        ars.click((u, 190), 0, model.V, copy=True)
    assert len(ars.placements) == 4 and len(sc.models) == 1
    assert all(p.model == 0 for p in ars.placements)
    assert ars.placements[-1].scale == pytest.approx(0.2) and ars.placements[-1].yaw == pytest.approx(0.7)
    # a plain click moves the selected instance, it does not add one
    before = ars.placements[-1].position.copy()
    ars.click((100, 210), 0, model.V)
    assert len(ars.placements) == 4 and not np.allclose(ars.placements[-1].position, before)


def test_refusals_leave_everything_as_it_was(ar):
    ars, _ = ar
    model = box_model()
    p = ars.click((160, 200), 0, model.V)
    state = (p.position.copy(), p.yaw, p.scale)
    with pytest.raises(PhotoARError, match="horizon") as e:
        ars.click((160, 2), 0, model.V)  # the sky
    assert e.value.where is not None
    with pytest.raises(PhotoARError, match="outside"):
        ars.click((-50, 200), 0, model.V)
    with pytest.raises(PhotoARError, match="off the plane"):
        ars.update(0, model.V, position=[100.0, 0.0, 0.0])
    with pytest.raises(PhotoARError, match="behind the camera"):
        # on the grid (3x the rectangle) but behind the camera
        ars.update(0, model.V, position=ars.plane.camera_pose[:3, 3] * [1, 0, 1] + ars.plane.camera_pose[:3, 2] * 0.5 * [1, 0, 1])
    with pytest.raises(PhotoARError):
        ars.update(0, model.V, scale=-1.0)
    with pytest.raises(PhotoARError):
        p.position = np.array([0.0, 0.5, 0.0])
    assert np.array_equal(p.position, state[0]) and (p.yaw, p.scale) == state[1:]
    assert len(ars.placements) == 1


def test_placements_go_to_scene_files(ar, tmp_path):
    ars, _ = ar
    model = box_model()
    sc = Scene()
    sc.add_model(model)
    sc.ar = ars
    ars.click((160, 200), 0, model.V)
    ars.click((90, 200), 0, model.V, copy=True)
    sc.save(tmp_path / "ar.creator.zip")
    back = Scene.load(tmp_path / "ar.creator.zip")
    assert len(back.ar.placements) == 2
    for a, b in zip(sc.ar.placements, back.ar.placements):
        assert np.array_equal(a.position, b.position) and a.scale == b.scale and a.model == b.model
    assert np.array_equal(back.ar.plane.photo, sc.ar.plane.photo)
    assert np.allclose(back.ar.plane.camera_pose, sc.ar.plane.camera_pose)


def test_no_depth_no_clicks_no_sheet_is_a_clear_error():
    rng = np.random.default_rng(0)
    photo = ARPhoto(rgb=(rng.uniform(0, 80, (H, W, 3))).astype(np.uint8), K=K)
    with pytest.raises(PhotoARError) as e:
        plane_from_photo(photo)
    assert "no depth map" in str(e.value) and "four corners" in e.value.hint
    # four clicks work on the same photo
    fit = plane_from_photo(photo, clicks=[[100, 150], [220, 150], [260, 220], [60, 220]])
    assert fit.source == "clicks" and fit.offset == pytest.approx(1.5)


def test_depth_map_of_another_size_on_the_plane():
    photo, fit, _ = floor_photo()
    pl = ARPlane.from_fit(photo, fit)
    with pytest.raises(PhotoARError):
        pl.depth = np.ones((10, 10), np.float32)
    assert pl.depth is None


def test_placement_matrix_rotates_about_the_normal():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 2, 0], [0, 0, 1]], float)
    p = Placement(position=np.array([1.0, 0, 2.0]), yaw=np.pi / 2, scale=2.0)
    M = p.matrix(V)
    assert np.allclose(M[:3, :3] @ [1, 0, 0], [0, 0, -2])  # x turns to -z, counter-clockwise from above
    assert np.allclose(np.linalg.det(M[:3, :3]), 8.0)
    assert np.allclose(p.quaternion(), [0, np.sin(np.pi / 4), 0, np.cos(np.pi / 4)])


def test_pieces_of_a_drawing_stand_together(ar):
    ars, _ = ar
    a, b = box_model(), box_model()
    b.V = b.V + [0.0, 1.5, 0.0]  # a piece floating above the other, as a head above a body
    group = ars.add_group([0, 1], [a.V, b.V], ars.plane.hit((160, 200)))
    Va, Vb = group[0].world_vertices(a.V), group[1].world_vertices(b.V)
    assert Va[:, 1].min() == pytest.approx(0.0, abs=1e-12)
    assert Vb[:, 1].min() == pytest.approx(1.5 * group[0].scale)  # still above the body
    assert ars.update(1, b.V, yaw=0.3).base is not None


# -- where the pixels' rays meet the plane, and what the depth map sees there ----------------
def test_pixel_hits_agree_with_a_click_ray_and_give_the_depth(ar):
    ars, _ = ar
    plane = ars.plane
    hits = plane.pixel_hits()
    w, h = plane.size
    assert hits.X.shape == (h, w, 3) and hits.t.shape == (h, w)
    for u, v in ((160, 200), (10, 230), (300, 130)):
        assert np.allclose(hits.X[v, u], plane.hit((u, v), on_grid=False), atol=1e-9)
        assert hits.t[v, u] == pytest.approx(-plane.to_camera(hits.X[v, u])[0, 2])
    assert np.isnan(hits.t[0]).all()              # the top row looks above the horizon (15 degrees down)
    assert not hits.on_plane.any() and not hits.in_front.any()   # no depth map: it sees nothing


def test_on_the_plane_or_in_front_is_decided_by_one_tolerance():
    from creator_nb.model.placement import PLANE_DEPTH_TOLERANCE as tol

    photo, fit, _ = floor_photo()
    plane = ARPlane.from_fit(photo, fit)
    t = plane.pixel_hits().t
    ok = np.isfinite(t)
    factor = np.ones((H, W))
    factor[:, : W // 3] = 1.0 - 0.5 * tol          # the floor, seen a little near
    factor[:, W // 3: 2 * W // 3] = 1.0 - 2.0 * tol  # something in front of it
    factor[:, 2 * W // 3:] = 1.0 + 2.0 * tol         # behind it (a hole)
    depth = np.where(ok, np.nan_to_num(t) * factor, 0.0)
    photo.depth = depth
    hits = ARPlane.from_fit(photo, fit).pixel_hits()
    left, mid, right = (slice(None, W // 3), slice(W // 3, 2 * W // 3), slice(2 * W // 3, None))
    assert hits.on_plane[:, left][ok[:, left]].all() and not hits.in_front[:, left].any()
    assert hits.in_front[:, mid][ok[:, mid]].all() and not hits.on_plane[:, mid].any()
    assert not hits.on_plane[:, right].any() and not hits.in_front[:, right].any()
    assert not (hits.on_plane | hits.in_front)[~ok].any()   # above the horizon: neither


def test_a_walk_belongs_to_its_placement_and_goes_to_scene_files(ar, tmp_path):
    from creator_nb.model.clip import Clip
    from creator_nb.pipelines.ar.walk import walk_clip

    ars, _ = ar
    model = box_model()
    sc = Scene()
    sc.add_model(model)
    sc.ar = ars
    ars.click((160, 200), 0, model.V)
    ars.click((90, 200), 0, model.V, copy=True)
    walk = walk_clip(ars, [(90, 200), (160, 190), (230, 200)], duration=2.0)
    ars.set_walk(1, walk)
    ars.path = [[100.0, 210.0], [120.0, 205.0]]
    assert ars.walks == {1: walk} and sc.clips == []       # not a clip of the scene's models
    with pytest.raises(PhotoARError, match="no path"):
        ars.set_walk(0, Clip(name="empty"))
    assert ars.placements[0].walk is None
    with pytest.raises(PhotoARError, match="no placed model 5"):
        ars.set_walk(5, walk)
    sc.save(tmp_path / "walk.creator.zip")
    back = Scene.load(tmp_path / "walk.creator.zip")
    (i, got), = back.ar.walks.items()
    assert i == 1 and np.allclose(got.model_position, walk.model_position)
    assert np.allclose(got.model_times, walk.model_times) and back.ar.path == ars.path
    assert not back.ar.walking                             # a scene opens with its models standing
    back.ar.remove(1)                                      # the walk leaves with its placement
    assert back.ar.walks == {}
    ars.clear_walks()
    assert ars.walks == {}
