"""Sheet-of-paper detection on synthetic photos (perspective, lighting), and the sheet's plane."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from skimage.draw import line_aa, polygon
from skimage.filters import gaussian
from skimage.transform import downscale_local_mean

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.plane import angle_deg
from creator_nb.algorithms.camera.sheet import PAPER_SIZES, detect_sheet, sheet_plane
from creator_nb.errors import PhotoARError

W, H, SS = 800, 600, 4
K = cam.intrinsic_matrix(700.0, 700.0, (W - 1) / 2, (H - 1) / 2)


def sheet_pose(tilt_deg, yaw_deg, dist, shift=(0.0, 0.0)):
    """Plane-to-camera transform of a sheet lying in its x-z plane, seen from above at ``tilt``."""
    # the sheet's normal (local y) turns towards the camera (+z) by `tilt` about x, after a yaw
    R = Rotation.from_euler("x", tilt_deg, degrees=True).as_matrix()
    Ryaw = Rotation.from_euler("y", yaw_deg, degrees=True).as_matrix()
    T = np.eye(4)
    T[:3, :3] = R @ Ryaw
    T[:3, 3] = [shift[0], shift[1], -dist]
    return T


def render_sheet(T, *, light=1.0, gradient=0.0, gamma=1.0, seed=0, size=PAPER_SIZES["A4"]):
    """A synthetic photo of an A4 sheet (with ink) on a textured table; returns (rgb, corners_px, n)."""
    rng = np.random.default_rng(seed)
    a, b = size[1] / 2, size[0] / 2
    local = np.array([[-a, 0, -b], [a, 0, -b], [a, 0, b], [-a, 0, b]])
    X = local @ T[:3, :3].T + T[:3, 3]
    uv, _ = cam.project(X, K)
    # table: brown wood-ish noise
    img = np.empty((H * SS, W * SS, 3))
    noise = gaussian(rng.normal(size=(H, W)), 3)
    noise = np.kron(noise / (np.abs(noise).max() + 1e-9), np.ones((SS, SS)))
    img[...] = np.array([0.42, 0.30, 0.20]) + 0.06 * noise[..., None]
    # sheet, supersampled; pixel centre u -> SS (u + 0.5) - 0.5
    up = SS * (uv + 0.5) - 0.5
    rr, cc = polygon(up[:, 1], up[:, 0], img.shape[:2])
    img[rr, cc] = [0.93, 0.92, 0.88]
    # ink strokes inside the sheet (a drawing)
    c = up.mean(axis=0)
    for k in range(12):
        p0 = c + rng.normal(scale=0.15, size=2) * np.ptp(up, axis=0)
        p1 = p0 + rng.normal(scale=0.1, size=2) * np.ptp(up, axis=0)
        for off in range(-3, 4):
            r_, c_, v_ = line_aa(int(p0[1]) + off, int(p0[0]), int(p1[1]) + off, int(p1[0]))
            ok = (r_ >= 0) & (r_ < img.shape[0]) & (c_ >= 0) & (c_ < img.shape[1])
            img[r_[ok], c_[ok]] = [0.2, 0.2, 0.6]
    img = downscale_local_mean(img, (SS, SS, 1))
    img = gaussian(img, 0.7, channel_axis=2)
    yy, xx = np.mgrid[0:H, 0:W]
    shade = light * (1.0 + gradient * (xx / W - 0.5) + 0.5 * gradient * (yy / H - 0.5))
    img = np.clip(img * shade[..., None], 0, 1) ** gamma
    img = img + rng.normal(scale=0.01, size=img.shape)
    rgb = (np.clip(img, 0, 1) * 255).round().astype(np.uint8)
    return rgb, uv, T[:3, 1]


def _match(found, truth):
    # same cyclic order, any start and either direction
    best = np.inf
    for rev in (False, True):
        f = found[::-1] if rev else found
        for s in range(4):
            best = min(best, np.max(np.linalg.norm(np.roll(f, s, axis=0) - truth, axis=1)))
    return best


CASES = [
    # tilt (degrees from looking straight down), yaw, distance, lighting
    dict(tilt=90, yaw=10, dist=0.55, light=1.0, gradient=0.0, gamma=1.0),
    dict(tilt=60, yaw=-25, dist=0.6, light=0.8, gradient=0.4, gamma=1.0),
    dict(tilt=45, yaw=35, dist=0.55, light=1.1, gradient=-0.3, gamma=1.6),
    dict(tilt=70, yaw=80, dist=0.7, light=0.6, gradient=0.6, gamma=0.7),
]


@pytest.mark.parametrize("case", CASES, ids=[f"tilt{c['tilt']}-yaw{c['yaw']}" for c in CASES])
def test_sheet_corners_within_2px_under_perspective_and_lighting(case):
    T = sheet_pose(case["tilt"], case["yaw"], case["dist"])
    rgb, truth, n_true = render_sheet(T, light=case["light"], gradient=case["gradient"],
                                      gamma=case["gamma"], seed=case["yaw"] % 7)
    det = detect_sheet(rgb)
    assert det.complete, f"only {len(det.lines)} edges found"
    assert _match(det.corners, truth) < 2.0
    fit = sheet_plane(det, K, "A4")
    assert angle_deg(fit.normal, n_true) < 3.0
    assert fit.offset == pytest.approx(abs(T[:3, 1] @ T[:3, 3]), rel=0.05)


def test_sheet_at_a_smaller_scale_maps_back_to_input_pixels():
    T = sheet_pose(65, 15, 0.6)
    rgb, truth, _ = render_sheet(T, seed=3)
    det = detect_sheet(rgb, max_side=500)  # works on a 500x375 copy
    assert det.complete
    assert _match(det.corners, truth) < 2.0


def test_no_sheet_is_a_clear_error():
    rng = np.random.default_rng(1)
    dark = (rng.uniform(0.05, 0.3, size=(300, 400, 3)) * 255).astype(np.uint8)
    with pytest.raises(PhotoARError) as e:
        detect_sheet(dark)
    assert "sheet" in str(e.value)
    white = np.full((300, 400, 3), 250, np.uint8)
    with pytest.raises(PhotoARError):
        detect_sheet(white)


def test_a_sheet_running_off_the_picture_gives_a_plane_from_two_edges():
    T = sheet_pose(90, 0, 0.25)  # close-up: the sheet is wider than the picture
    rgb, truth, n_true = render_sheet(T, seed=5)
    det = detect_sheet(rgb)
    assert not det.complete and len(det.lines) >= 2
    fit = sheet_plane(det, K, "A4")
    assert fit.info["assumed"] and fit.info["edges"] == len(det.lines)
    assert angle_deg(fit.normal, n_true) < 5.0
    assert fit.offset == pytest.approx(0.25, rel=0.1)
