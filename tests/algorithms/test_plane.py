"""Planes: RANSAC on depth (synthetic and ICL-NUIM ground truth), and from four clicks."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.plane import (
    CLICK_HINT,
    angle_deg,
    check_convex_quad,
    plane_from_quad,
    ransac_plane,
    ray_plane,
)
from creator_nb.errors import PhotoARError

W, H = 320, 240
K = cam.intrinsic_matrix(262.5, 262.5, (W - 1) / 2, (H - 1) / 2)


def room_depth(pitch_deg, roll_deg, height, seed, noise=0.004):
    """Depth of a room seen by a camera ``height`` m above its floor: floor, a back wall, a box.

    Returns the depth map and the floor's normal in the camera frame."""
    rng = np.random.default_rng(seed)
    R = Rotation.from_euler("xz", [-pitch_deg, roll_deg], degrees=True).as_matrix()  # camera-to-world
    rays = cam.pixel_rays(K, W, H).reshape(-1, 3) @ R.T  # world directions, camera at (0, height, 0)
    o = np.array([0.0, height, 0.0])
    t = np.full(len(rays), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        tf = -o[1] / rays[:, 1]                      # floor y = 0
        tw = (-4.0 - o[2]) / rays[:, 2]              # wall z = -4
        tb = (1.0 - o[1]) / rays[:, 1]               # box top y = 1 over x in [0.3, 1], z in [-2.5, -1.8]
    t = np.where(tf > 0, tf, t)
    t = np.where((tw > 0) & (tw < t), tw, t)
    hit = o + tb[:, None] * rays
    box = (tb > 0) & (hit[:, 0] > 0.3) & (hit[:, 0] < 1.0) & (hit[:, 2] > -2.5) & (hit[:, 2] < -1.8)
    t = np.where(box & (tb < t), tb, t)
    depth = (t * 1.0).reshape(H, W)  # pixel_rays have z = -1 in the camera frame: t is the depth
    depth = depth + rng.normal(scale=noise, size=depth.shape) * depth
    depth[rng.uniform(size=depth.shape) < 0.05] = 0  # holes
    depth[~np.isfinite(depth)] = 0
    return depth, R.T @ [0, 1, 0]


@settings(max_examples=10, deadline=None)
@given(pitch=st.floats(15, 65), roll=st.floats(-15, 15), height=st.floats(0.8, 2.0), seed=st.integers(0, 99))
def test_ransac_recovers_a_synthetic_floor_within_1_degree(pitch, roll, height, seed):
    depth, n_true = room_depth(pitch, roll, height, seed)
    # a camera looking steeply down needs "up" from gravity; a level one finds it from the picture
    up = None if np.hypot(pitch, roll) < 30 else n_true + np.radians(3) * np.array([1.0, 0, 0])
    fit = ransac_plane(cam.back_project(depth, K), up=up, seed=seed)
    assert angle_deg(fit.normal, n_true) < 1.0
    assert fit.offset == pytest.approx(height, rel=0.02)
    assert fit.mask.shape == depth.shape and fit.area > 0.5
    # most of the floor the camera sees is found (a steep, low camera sees only about a square metre)
    P_all = cam.back_project(depth, K)
    on_floor = (depth > 0) & (np.abs(P_all @ n_true + height) < 0.03)
    assert (fit.mask & on_floor).sum() >= 0.9 * on_floor.sum()
    # the inliers are on the plane, and the corners too
    P = cam.back_project(depth, K)[fit.mask]
    assert np.median(np.abs(fit.distance(P))) < 0.02
    assert np.allclose(fit.distance(fit.corners), 0, atol=1e-9)


def test_prefer_the_table_top_or_the_floor():
    depth, n_true = room_depth(30, 0, 1.6, 0)
    P = cam.back_project(depth, K)
    floor = ransac_plane(P, prefer="lowest")
    assert floor.offset == pytest.approx(1.6, rel=0.02)
    top = ransac_plane(P, prefer="highest", min_area=0.05, min_inlier_fraction=0.01, trials=600)
    assert top.offset == pytest.approx(0.6, rel=0.05)
    assert angle_deg(top.normal, n_true) < 2


def test_a_wall_is_no_floor_and_noise_has_no_plane():
    # looking straight at a wall: nothing faces up
    depth = np.full((H, W), 2.0)
    with pytest.raises(PhotoARError) as e:
        ransac_plane(cam.back_project(depth, K))
    assert e.value.hint == CLICK_HINT or CLICK_HINT in e.value.hint
    rng = np.random.default_rng(0)
    with pytest.raises(PhotoARError) as e:
        ransac_plane(cam.back_project(rng.uniform(0.5, 5, (H, W)), K))
    assert "four corners" in e.value.hint
    with pytest.raises(PhotoARError):
        ransac_plane(cam.back_project(np.zeros((H, W)), K))


def test_icl_nuim_floor_within_2_degrees_of_ground_truth(shared_data):
    """Ground truth: ICL-NUIM's living room is modelled with a horizontal floor in a world whose
    y axis is up, and trajectory.log gives the camera-to-world pose of frame 0, so the floor's
    normal in the camera frame is the pose's rotation transposed times world up."""
    from creator_nb.io.rgbd import load_photo, read_trajectory_log

    d = shared_data / "rgbd" / "icl_livingroom1"
    pose = read_trajectory_log(d / "trajectory.log")[0]
    ph = load_photo(d / "color_00000.jpg", d / "depth_00000.png", d / "camera_primesense.json",
                    depth_scale="icl", pose=pose)
    n_true = ph.up
    for up in (None, n_true):  # the image's vertical, or gravity from the trajectory
        fit = ransac_plane(ph.points(), up=up)
        assert angle_deg(fit.normal, n_true) < 2.0
        assert fit.area > 0.5


def test_tum_floor_below_the_desk(shared_data):
    from creator_nb.io.rgbd import load_photo

    d = shared_data / "rgbd" / "tum"
    ph = load_photo(d / "TUM_color.png", d / "TUM_depth.png", "primesense", depth_scale="tum")
    fit = ransac_plane(ph.points(), prefer="lowest")
    # a Kinect on a person's head height: the floor is well over a metre below
    assert 1.2 < fit.offset < 2.2 and fit.area > 1.0


def _project_rect(T, a, b):
    local = np.array([[-a, 0, -b], [a, 0, -b], [a, 0, b], [-a, 0, b]])
    X = local @ T[:3, :3].T + T[:3, 3]
    return cam.project(X, K)[0], X


def _floor_pose(pitch, yaw, height, fwd):
    R = Rotation.from_euler("xz", [-pitch, 0], degrees=True).as_matrix()  # camera-to-world
    T = np.eye(4)
    T[:3, :3] = R.T @ Rotation.from_euler("y", yaw, degrees=True).as_matrix()
    T[:3, 3] = R.T @ np.array([0, -height, -fwd])
    return T


@pytest.mark.parametrize("pitch,yaw", [(30, 0), (45, 20), (60, -35)])
def test_plane_from_four_clicks_exact(pitch, yaw):
    T = _floor_pose(pitch, yaw, 1.5, 2.5)
    uv, X = _project_rect(T, 0.6, 0.4)
    fit = plane_from_quad(uv, K, known_length=1.2)
    assert angle_deg(fit.normal, T[:3, 1]) < 1e-6
    assert fit.offset == pytest.approx(abs(T[:3, 1] @ T[:3, 3]), rel=1e-6)
    assert fit.info["orthogonality_deg"] < 1e-6
    assert np.allclose(sorted(fit.info["sides"]), [0.8, 1.2])
    # scale from the camera height instead, and from the rectangle's size
    assert plane_from_quad(uv, K, camera_height=2.0).offset == pytest.approx(2.0)
    assert plane_from_quad(uv, K, rectangle=(1.2, 0.8)).offset == pytest.approx(fit.offset, rel=1e-6)


def test_plane_from_clicks_with_click_noise():
    T = _floor_pose(40, 10, 1.5, 2.5)
    uv, _ = _project_rect(T, 1.0, 0.8)  # a large rug (a couple of hundred pixels)
    rng = np.random.default_rng(0)
    errs = [angle_deg(plane_from_quad(uv + rng.normal(scale=1.0, size=uv.shape), K).normal, T[:3, 1])
            for _ in range(20)]
    assert np.median(errs) < 3.0


def test_clicks_that_are_not_a_convex_quad():
    sq = np.array([[100, 100], [200, 100], [200, 200], [100, 200]], float)
    check_convex_quad(sq)
    with pytest.raises(PhotoARError) as e:
        plane_from_quad(sq[[0, 2, 1, 3]], K)  # criss-cross
    assert e.value.where is not None and "convex" in str(e.value)
    dent = sq.copy()
    dent[2] = [130, 130]
    with pytest.raises(PhotoARError):
        plane_from_quad(dent, K)
    with pytest.raises(PhotoARError):
        plane_from_quad([[0, 0], [10, 10], [20, 20], [30, 30]], K)
    with pytest.raises(PhotoARError):
        plane_from_quad(sq[:3], K)


def test_ray_plane():
    t, X = ray_plane(np.zeros((2, 3)), [[0, -1, -1], [0, 1, 0]], np.array([0, 1.0, 0]), 1.5)
    assert t[0] == pytest.approx(1.5) and np.allclose(X[0], [0, -1.5, -1.5])
    assert t[1] < 0  # the plane is behind that ray
