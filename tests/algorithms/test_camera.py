"""Pinhole camera: back-projection, projection and the three.js camera agree."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.errors import PhotoARError

K = cam.intrinsic_matrix(525.0, 525.0, 319.5, 239.5)


@settings(max_examples=30, deadline=None)
@given(fx=st.floats(200, 1500), ar=st.floats(0.8, 1.25), cx=st.floats(250, 390), cy=st.floats(180, 300),
       seed=st.integers(0, 1000))
def test_back_project_then_project_returns_the_pixels(fx, ar, cx, cy, seed):
    Kx = cam.intrinsic_matrix(fx, fx * ar, cx, cy)
    rng = np.random.default_rng(seed)
    depth = rng.uniform(0.3, 6.0, size=(48, 64))
    P = cam.back_project(depth, Kx)
    uv, d = cam.project(P.reshape(-1, 3), Kx)
    vv, uu = np.mgrid[0:48, 0:64]
    assert np.allclose(uv, np.column_stack([uu.ravel(), vv.ravel()]), atol=1e-8)
    assert np.allclose(d, depth.ravel())
    # the OpenGL projection matrix maps the same points to the same pixels
    Pm = cam.projection_matrix(Kx, 64, 48)
    Xh = np.column_stack([P.reshape(-1, 3), np.ones(P.size // 3)]) @ Pm.T
    ndc = Xh[:, :2] / Xh[:, 3:]
    u = (ndc[:, 0] + 1) * 64 / 2 - 0.5
    v = (1 - ndc[:, 1]) * 48 / 2 - 0.5
    assert np.allclose(np.column_stack([u, v]), uv, atol=1e-6)


def test_missing_depth_is_nan_and_points_face_the_camera():
    depth = np.ones((4, 5))
    depth[1, 2] = 0
    depth[2, 3] = np.nan
    P = cam.back_project(depth, K)
    assert np.isnan(P[1, 2]).all() and np.isnan(P[2, 3]).all()
    assert (P[0, 0, 2] == -1.0) and P[0, 0, 1] > 0  # top row is above the axis


def test_three_camera_from_intrinsics():
    c = cam.three_camera(K, 640, 480)
    assert c["fov"] == pytest.approx(np.degrees(2 * np.arctan(480 / 1050)))
    assert c["aspect"] == pytest.approx(640 / 480)
    assert c["exact"] and np.allclose(c["offset_px"], 0)
    # a principal point off the centre is reported, not silently dropped
    c2 = cam.three_camera(cam.intrinsic_matrix(500, 520, 330.0, 230.0), 640, 480)
    assert not c2["exact"]
    assert np.allclose(c2["offset_px"], [10.5, -9.5])
    assert c2["aspect"] == pytest.approx(640 / 480 * 520 / 500)
    # the photo moves left (by the offset) and up
    assert c2["photo_shift"][0] < 0 and c2["photo_shift"][1] < 0


def test_rays_and_poses():
    r = cam.pixel_ray([319.5, 239.5], K)
    assert np.allclose(r, [0, 0, -1])
    T = cam.look_at_pose([0, 1.5, 2], [0, 0, 0])
    # the target is straight ahead
    X = np.linalg.inv(T) @ [0, 0, 0, 1]
    uv, d = cam.project(X[:3][None], K)
    assert np.allclose(uv, [[319.5, 239.5]]) and d[0] == pytest.approx(np.hypot(1.5, 2))
    pos, q = cam.pose_to_position_quaternion(T)
    assert np.allclose(pos, [0, 1.5, 2]) and q.shape == (4,)
    cv = np.eye(4)
    gl = cam.opencv_to_gl_pose(cv)
    assert np.allclose(gl[:3, :3], np.diag([1, -1, -1]))


@pytest.mark.parametrize("bad", [np.eye(2), [[0, 0, 1], [0, 1, 1], [0, 0, 1]], [[1, 0.5, 1], [0, 1, 1], [0, 0, 1]]])
def test_bad_intrinsics_are_clear_errors(bad):
    with pytest.raises(PhotoARError):
        cam.check_intrinsics(bad)


def test_behind_the_camera_projects_to_nan():
    uv, d = cam.project([[0, 0, 1.0], [0, 0, -1.0]], K)
    assert np.isnan(uv[0]).all() and np.isfinite(uv[1]).all() and d[0] < 0
