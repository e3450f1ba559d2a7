"""A model placed in a photo faces the camera (standing, or lying on a plane the camera looks down on)
and starts at a size that reads in the photo."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.plane import PlaneFit
from creator_nb.io.rgbd import ARPhoto
from creator_nb.model.placement import LYING, READING_FRACTION, ARPlane, ARScene, Placement, model_base

W, H = 320, 240
K = cam.intrinsic_matrix(300.0, 300.0, (W - 1) / 2, (H - 1) / 2)


def plane_seen(pitch_deg, height=1.5, turn_deg=0.0, reach=3.0):
    """A camera ``height`` above a floor, pitched down by ``pitch_deg`` and turned by ``turn_deg``,
    with a rectangle of side ``reach`` around where its optical axis meets the floor."""
    p, t = np.radians(pitch_deg), np.radians(turn_deg)
    ahead = np.array([-np.sin(t), 0.0, -np.cos(t)])
    up = (0.0, 1.0, 0.0) if pitch_deg < 89.9 else tuple(ahead)
    T = cam.look_at_pose([0, height, 0], np.array([0, height, 0]) + np.cos(p) * ahead - [0, np.sin(p), 0], up=up)
    hit = height / np.tan(p) * ahead if pitch_deg < 89.9 else np.zeros(3)
    side = np.cross(ahead, [0, 1, 0])
    r = reach / 2
    corners = np.array([hit - r * ahead - r * side, hit - r * ahead + r * side, hit + r * ahead + r * side,
                        hit + r * ahead - r * side])
    Ti = np.linalg.inv(T)
    cc = (np.column_stack([corners, np.ones(4)]) @ Ti.T)[:, :3]
    fit = PlaneFit(normal=T[:3, :3].T @ [0, 1, 0], offset=height, point=cc.mean(axis=0), corners=cc,
                   area=reach ** 2, source="clicks")
    return ARScene(plane=ARPlane.from_fit(ARPhoto(rgb=np.full((H, W, 3), 128, np.uint8), K=K), fit))


def drawing_model():
    """A flat, drawing-like slab: the drawing in x (right) and y (up), its front towards +z."""
    m = trimesh.creation.box(extents=(1.0, 1.6, 0.2))
    return np.asarray(m.vertices) + [2.0, 1.0, 0.3]


def _front_and_up(ar, p, V):
    plane = ar.plane
    R = p.rotation()
    centre = p.world_vertices(V).mean(axis=0)
    to_camera = plane.camera_pose[:3, 3] - centre
    uv, _ = plane.project(np.array([centre, centre + 0.01 * (R @ [0, 1, 0])]))
    return float(np.dot(R @ [0, 0, 1], to_camera) / np.linalg.norm(to_camera)), uv[1] - uv[0]


@pytest.mark.parametrize("pitch, turn", [(10, 0), (25, 40), (45, -70), (55, 120)])
def test_a_model_seen_from_the_side_stands_facing_the_camera(pitch, turn):
    ar = plane_seen(pitch, turn_deg=turn)
    V = drawing_model()
    p = ar.add(0, V, ar.plane.corners.mean(axis=0))
    front, up = _front_and_up(ar, p, V)
    assert p.tilt == 0.0 and np.allclose(p.rotation() @ [0, 1, 0], [0, 1, 0])
    assert front > 0.5                      # the front texture faces the camera, not its mirrored back
    assert up[1] < 0                        # its head is up in the photo
    assert p.world_vertices(V)[:, 1].min() == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("pitch, turn", [(65, 0), (80, 30), (90, 0), (75, -150)])
def test_a_model_seen_from_above_lies_on_the_plane_front_up_head_up_in_the_photo(pitch, turn):
    ar = plane_seen(pitch, height=0.4, turn_deg=turn, reach=0.3)
    V = drawing_model()
    p = ar.add(0, V, ar.plane.corners.mean(axis=0))
    front, up = _front_and_up(ar, p, V)
    assert p.tilt == pytest.approx(LYING)
    assert front > 0.8                      # it reads as the drawing: front towards the camera
    assert up[1] < 0 and abs(up[1]) > abs(up[0])   # the drawing's up is the photo's up
    Vw = p.world_vertices(V)
    assert Vw[:, 1].min() == pytest.approx(0.0, abs=1e-12)   # on the sheet, not through it
    assert np.ptp(Vw[:, 1]) == pytest.approx(0.2 * p.scale)  # lying: only its thickness stands up
    assert np.allclose(model_base(Vw)[[0, 2]], p.position[[0, 2]])


def test_copies_keep_the_orientation_and_a_lying_model_keeps_lying_when_moved():
    ar = plane_seen(80, height=0.4, reach=0.3)
    V = drawing_model()
    c = ar.plane.corners.mean(axis=0)
    ar.click(ar.plane.project(c[None])[0][0], 0, V)
    q = ar.click(ar.plane.project(c[None] + [0.03, 0, 0])[0][0], 0, V, copy=True)
    assert q.tilt == pytest.approx(LYING) and len(ar.placements) == 2
    ar.update(0, V, position=c + [0.0, 0.0, 0.02])
    assert ar.placements[0].tilt == pytest.approx(LYING)
    M = ar.placements[0].matrix(V)
    Q = Placement(yaw=ar.placements[0].yaw, tilt=ar.placements[0].tilt).quaternion()
    from scipy.spatial.transform import Rotation
    assert np.allclose(Rotation.from_quat(Q).as_matrix() * ar.placements[0].scale, M[:3, :3])


@pytest.mark.parametrize("pitch", [20, 35, 50, 80])
def test_a_new_model_spans_about_a_third_of_the_photo_at_any_distance(pitch):
    fractions = []
    for k in (0.25, 1.0, 6.0):              # the same view at a quarter, once and six times the size
        ar = plane_seen(pitch, height=1.5 * k, reach=3.0 * k)
        V = drawing_model()
        p = ar.add(0, V, ar.plane.corners.mean(axis=0))
        uv, _ = ar.plane.project(p.world_vertices(V))
        fractions.append(np.ptp(uv[:, 1]) / H)
    assert np.ptp(fractions) < 1e-6          # it depends on what the photo shows, not on metres
    assert 0.6 * READING_FRACTION < fractions[0] < 1.4 * READING_FRACTION
