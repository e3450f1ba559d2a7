"""Reading photos with depth, intrinsics, EXIF focal lengths and trajectories."""
from __future__ import annotations

import io
import json

import numpy as np
import pytest
from PIL import Image

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.errors import PhotoARError
from creator_nb.io.rgbd import (
    DEFAULT_FOV_X,
    KNOWN_CAMERAS,
    load_photo,
    read_depth,
    read_intrinsics,
    read_trajectory_log,
)


def _png(arr):
    b = io.BytesIO()
    Image.fromarray(arr).save(b, format="PNG")
    return b.getvalue()


def _photo(w=64, h=48):
    rng = np.random.default_rng(0)
    return (rng.uniform(0, 255, (h, w, 3))).astype(np.uint8)


def test_depth_png_in_dataset_units(tmp_path):
    raw = np.full((48, 64), 5000, np.uint16)
    raw[0, 0] = 0
    p = tmp_path / "d.png"
    p.write_bytes(_png(raw))
    ph = load_photo(_photo(), p, "primesense", depth_scale="tum")
    assert ph.depth[1, 1] == pytest.approx(1.0) and ph.depth[0, 0] == 0
    # ICL / Kinect millimetres
    assert read_depth(raw, 1000.0)[1, 1] == pytest.approx(5.0)


def test_depth_of_another_size_is_a_clear_error():
    with pytest.raises(PhotoARError) as e:
        load_photo(_photo(64, 48), np.ones((40, 64), np.float32), "primesense")
    assert "64x40" in str(e.value) and "64x48" in str(e.value)
    assert e.value.hint


def test_an_8bit_picture_is_not_a_depth_map():
    with pytest.raises(PhotoARError):
        read_depth(_png(_photo()))
    with pytest.raises(PhotoARError):
        read_depth(np.zeros((8, 8)))  # no pixel has a depth


def test_intrinsics_sources(tmp_path):
    o3d = {"width": 640, "height": 480, "intrinsic_matrix": [525.0, 0, 0, 0, 525.0, 0, 319.5, 239.5, 1]}
    p = tmp_path / "cam.json"
    p.write_text(json.dumps(o3d))
    assert np.allclose(read_intrinsics(p), cam.intrinsic_matrix(525, 525, 319.5, 239.5))
    assert np.allclose(read_intrinsics({"fx": 500, "fy": 501, "cx": 300, "cy": 200}),
                       cam.intrinsic_matrix(500, 501, 300, 200))
    # rescaled to a half-size photo: pixel centres stay consistent
    K2 = read_intrinsics("primesense", 320, 240)
    assert K2[0, 0] == pytest.approx(262.5) and K2[0, 2] == pytest.approx(159.5)
    for name in KNOWN_CAMERAS:
        read_intrinsics(name)
    with pytest.raises(PhotoARError):
        read_intrinsics("primesense", 640, 640)  # another aspect ratio
    with pytest.raises(PhotoARError):
        read_intrinsics("no such camera")


def test_exif_focal_length_and_default_fov():
    im = Image.fromarray(_photo(400, 300))
    exif = Image.Exif()
    exif.get_ifd(0x8769)[41989] = 26  # 35 mm equivalent focal length
    b = io.BytesIO()
    im.save(b, format="JPEG", exif=exif)
    ph = load_photo(b.getvalue())
    assert ph.focal_source == "exif"
    assert ph.K[0, 0] == pytest.approx(26 * np.hypot(400, 300) / np.hypot(36, 24))
    ph2 = load_photo(_photo(400, 300))
    assert ph2.focal_source == "default fov" and ph2.notes
    fov = 2 * np.degrees(np.arctan(200 / ph2.K[0, 0]))
    assert fov == pytest.approx(DEFAULT_FOV_X)


def test_shrinking_keeps_intrinsics_and_depth_consistent():
    rng = np.random.default_rng(2)
    depth = rng.uniform(1, 3, (480, 640))
    ph = load_photo(_photo(640, 480), depth, "primesense", max_side=320)
    assert ph.size == (320, 240) and ph.depth.shape == (240, 320)
    X = cam.back_project(ph.depth, ph.K)[100, 50]
    uv, _ = cam.project(X[None], read_intrinsics("primesense"))
    # the shrunk pixel (50, 100) covers input pixels 100..101, 200..201
    assert 99.5 <= uv[0, 0] <= 101.5 and 199.5 <= uv[0, 1] <= 201.5


def test_missing_files_are_clear_errors(tmp_path):
    with pytest.raises(PhotoARError):
        load_photo(tmp_path / "nope.png")
    with pytest.raises(PhotoARError):
        load_photo(_photo(), tmp_path / "nope.png")


def test_icl_frame_and_trajectory(shared_data):
    d = shared_data / "rgbd" / "icl_livingroom1"
    poses = read_trajectory_log(d / "trajectory.log")
    ph = load_photo(d / "color_00000.jpg", d / "depth_00000.png", d / "camera_primesense.json",
                    depth_scale="icl", pose=poses[0])
    assert ph.size == (640, 480) and 0 < ph.depth.max() < 10
    for T in poses:
        assert np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-6) and np.linalg.det(T[:3, :3]) > 0
    # the camera's up is the world's up, nearly (a level hand-held camera)
    assert ph.up @ [0, 1, 0] > 0.99
