"""CREATOR's motion path in the air: path clicks at a height, a recorded trajectory file, the
smoothing as a control; shown as a line in the photo, kept in the scene file, in every export."""
from __future__ import annotations

import datetime

import numpy as np
import pytest

from creator_nb.errors import PhotoARError
from creator_nb.model.scene import Scene
from creator_nb.pipelines.ar.export import WALK_ANIMATION
from creator_nb.widgets.ar import ARView
from tests.widgets.ar.test_view import make_scene


def _placed(depth=False):
    sc = make_scene(depth=depth)
    view = ARView(sc, width=320)
    view.handle_event({"type": "click", "pixel": (160, 200)})
    return sc, view


def _line(view, name):
    c = next(c for c in view.root.children if getattr(c, "name", "") == name)
    return np.asarray(c.geometry.attributes["position"].array, float)


@pytest.mark.parametrize("h", [0.05, 0.4, 1.2])
def test_a_point_at_a_height_is_seen_at_the_clicked_pixel(h):
    sc = make_scene(depth=False)
    plane = sc.ar.plane
    for uv in [(160, 200), (60, 150), (300, 230)]:
        X = plane.hit_at_height(uv, h, on_grid=False)
        assert X[1] == pytest.approx(h)
        assert np.allclose(plane.project(X[None])[0][0], uv, atol=1e-6)
    with pytest.raises(PhotoARError):
        plane.hit_at_height((160, 200), 2.0)          # the camera is 1.5 m up
    with pytest.raises(PhotoARError):
        plane.hit_at_height((160, 200), -0.1)


def test_clicks_at_a_height_make_a_walk_in_the_air_shown_and_exported(tmp_path):
    sc, view = _placed()
    view.path_mode.value = True
    view.path_height.value = 0.4
    for uv in [(150, 170), (190, 165), (230, 172), (260, 180)]:
        view._on_dom({"type": "click", "relativeX": uv[0], "relativeY": uv[1], "timeStamp": 100.0 + uv[0]})
    assert [len(q) for q in sc.ar.path] == [3] * 4 and "4 in the air" in view.status.value
    drawn = _line(view, "path")
    assert drawn[:, 1].max() == pytest.approx(0.4, abs=0.01) and drawn[:, 1].min() < 0.01   # with drop lines
    clip = view.start_walk()
    P = np.asarray(clip.model_position)
    assert np.allclose(P[:, 1], 0.4, atol=1e-6)
    assert _line(view, "walk path 0")[:, 1].max() == pytest.approx(0.4, abs=0.01)
    # the walking model is in the air in every export: the PNG, the GIF's frames and the GLB
    from creator_nb.pipelines.ar.walk import walking_at
    lifted = walking_at(sc.ar, 1.0).placements[0]
    assert lifted.lift == pytest.approx(0.4, abs=1e-6)
    assert lifted.world_vertices(sc.models[0].V)[:, 1].min() == pytest.approx(0.4, abs=1e-6)
    from creator_nb.io.gltf import read_glb
    doc = read_glb(view.export_glb(tmp_path / "air.glb"))
    values = next(v for _, path, _, v in doc["animations"][WALK_ANIMATION] if path == "translation")
    assert np.allclose(np.asarray(values).reshape(-1, 3)[:, 1], 0.4, atol=1e-4)


def test_the_smoothing_control_is_the_scene_s_and_remakes_the_drawn_walk():
    sc, view = _placed()
    view.path_mode.value = True
    for uv in [(120, 200), (160, 170), (200, 200), (240, 170)]:
        view.handle_event({"type": "click", "pixel": uv})
    sharp = np.asarray(view.start_walk().model_position)
    view.smoothing.value = 0
    assert sc.ar.path_smoothing == 0
    raw = np.asarray(sc.ar.placements[0].walk.model_position)
    view.smoothing.value = 6
    smooth = np.asarray(sc.ar.placements[0].walk.model_position)
    bend = lambda P: np.abs(np.diff(P[:, [0, 2]], 2, axis=0)).sum()   # noqa: E731
    assert bend(smooth) < bend(raw) and not np.allclose(sharp[:3], raw[:3])
    assert ARView(sc, width=320).smoothing.value == 6


def _upload(text):
    data = text.encode()
    return ({"name": "phone.csv", "type": "text/csv", "size": len(data), "content": memoryview(data),
             "last_modified": datetime.datetime.now(datetime.timezone.utc)},)


def test_a_recorded_trajectory_file_flies_the_selected_model_from_where_it_stands(tmp_path):
    sc, view = _placed()
    t = np.linspace(0, 3, 31)
    xyz = np.column_stack([0.3 * np.sin(t), 1.2 + 0.25 * t, -0.3 * (1 - np.cos(t))])   # rises 0.75 m
    view.path_file.value = _upload("t,x,y,z\n" + "".join(f"{a},{x},{y},{z}\n" for a, (x, y, z) in zip(t, xyz)))
    p = sc.ar.placements[0]
    assert p.walk is not None and sc.ar.walking
    assert p.walk.end_time == pytest.approx(3.0)
    P = np.asarray(p.walk.model_position)
    assert np.allclose(P[0, [0, 2]], p.position[[0, 2]], atol=0.05) and P[0, 1] == pytest.approx(0.0, abs=0.02)
    assert P[:, 1].max() == pytest.approx(0.75, abs=0.05)
    assert "up to 0.7" in view.status.value
    sc.save(tmp_path / "air.creator.zip")
    back = Scene.load(tmp_path / "air.creator.zip")
    assert np.allclose(back.ar.placements[0].walk.model_position, P)
    view.path_file.value = _upload("t,x,y\n0,1,2\n")
    assert "expected t, x, y, z" in view.status.value or "not four numbers" in view.status.value


def test_the_selected_walk_is_drawn_around_its_model_in_the_3d_view():
    from creator_nb.widgets.view.viewport import Viewport
    sc = make_scene(depth=False)
    vp = Viewport(sc)
    view = ARView(sc, width=320, viewport=vp)
    view.handle_event({"type": "click", "pixel": (160, 200)})
    view.path_mode.value = True
    view.path_height.value = 0.3
    for uv in [(150, 170), (190, 165), (230, 172)]:
        view.handle_event({"type": "click", "pixel": uv})
    view.start_walk()
    groups = [c for c in vp.three.children if getattr(c, "name", "") == "ar walk path"]
    assert len(groups) == 1
    seg = np.asarray(groups[0].children[0].geometry.attributes["position"].array, float)
    p = sc.ar.placements[0]
    world = seg @ p.matrix(sc.models[0].V)[:3, :3].T + p.matrix(sc.models[0].V)[:3, 3]
    walked = np.asarray(p.walk.model_position)
    assert np.allclose(world[0], walked[0], atol=1e-5) and np.allclose(world[-1], walked[-1], atol=1e-5)
    view.stop_walks(clear=True)
    assert not [c for c in vp.three.children if getattr(c, "name", "") == "ar walk path"]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_path_drawn_in_the_air_lands_on_the_upright_plane_through_the_model(tmp_path, seed):
    """Draw in the air: each click's point is on the upright plane through the placed model facing the
    camera, seen at the clicked pixel; higher clicks fly higher; below its feet is the ground."""
    sc, view = _placed()
    p = sc.ar.placements[0]
    plane = sc.ar.plane
    feet = plane.project(p.position[None])[0][0]
    view.path_air.value = True
    assert view.path_mode.value, "drawing in the air draws a path"
    rng = np.random.default_rng(seed)
    ups = np.sort(rng.uniform(10, 80, 4))[::-1]          # pixels above the feet, rising then
    clicks = [(feet[0] - 60 + 40 * k + rng.uniform(-5, 5), feet[1] - up) for k, up in enumerate(ups)]
    clicks.append((feet[0] + 110, feet[1] + 10))         # below the feet: back on the ground
    for uv in clicks:
        view.handle_event({"type": "click", "pixel": uv})
    path = sc.ar.path
    assert [len(q) for q in path] == [3, 3, 3, 3, 2], view.status.value
    heights = [q[2] for q in path[:4]]
    assert all(np.diff(heights) < 0) and min(heights) > 0       # higher on the photo, higher in the air
    n = plane.upright_normal()
    for q in path[:4]:
        X = plane.hit_at_height(q[:2], q[2])
        assert abs((X - p.position) @ n) < 1e-3                  # on the upright plane through the model
        assert np.allclose(plane.project(X[None])[0][0], q[:2], atol=1e-6)
    clip = view.start_walk()
    assert not view.path_air.value and not view.path_mode.value
    P = np.asarray(clip.model_position)
    assert P[:, 1].max() > 0.5 * max(heights) and P[-1, 1] == pytest.approx(0.0, abs=1e-6)
    # kept in the saved scene (the drawn path and its walk) and in the GLB's walk
    sc.save(tmp_path / "air.creator.zip")
    back = Scene.load(tmp_path / "air.creator.zip").ar.placements[0]
    assert [list(q) for q in back.walk_path] == [list(q) for q in path]
    assert np.allclose(back.walk.model_position, P)
    from creator_nb.io.gltf import read_glb
    doc = read_glb(view.export_glb(tmp_path / "air.glb"))
    values = next(v for _, path_, _, v in doc["animations"][WALK_ANIMATION] if path_ == "translation")
    assert np.asarray(values).reshape(-1, 3)[:, 1].max() == pytest.approx(P[:, 1].max(), abs=1e-3)


def test_drawing_in_the_air_needs_a_placed_model_and_a_camera_not_looking_straight_down():
    sc = make_scene(depth=False)
    view = ARView(sc, width=320)
    view.path_air.value = True
    view.handle_event({"type": "click", "pixel": (160, 150)})
    assert sc.ar.path == [] and "No placed model" in view.status.value
    from creator_nb.algorithms.camera import pinhole as cam
    T = cam.look_at_pose([0, 1.5, 0], [0.0, 0.0, -0.05])        # nearly straight down
    sc.ar.plane.camera_pose = T
    with pytest.raises(PhotoARError, match="looks down"):
        sc.ar.plane.upright_normal()
