"""A prompt animation is a clip in the scene that plays in the browser (morph targets), moves the
time label while it plays, leaves the markers on the shown frame, saves with the scene and exports:
fake front-end events into the app's Open mesh tab and timeline."""
from __future__ import annotations

import time

import numpy as np
import pytest

from creator_nb.io.gltf import glb_bytes, pose_glb, read_glb
from creator_nb.io.meshes import view_transform
from creator_nb.model.archive import load_scene, save_scene
from creator_nb.model.deform_clip import DeformClip
from creator_nb.pipelines.anima.examples import label_person, person_model
from creator_nb.widgets.timeline import TICK_MS


@pytest.fixture(scope="module")
def person():
    model = person_model(target_vertices=600)
    label_person(model)
    return model


@pytest.fixture
def app(person):
    from creator_nb.widgets.app import CreatorApp
    app = CreatorApp()
    app.scene.set_models([person.copy() if hasattr(person, "copy") else person])
    return app


def _nod(app):
    app.anima.prompt.value = "nod the head"
    assert app.anima.animate()
    return app.scene.clips[-1]


def test_the_prompt_makes_a_clip_the_timeline_plays(app):
    clip = _nod(app)
    m = app.anima.model
    assert isinstance(clip, DeformClip) and clip.animates(m)
    assert "offline plan: 5 keys, 49 frames" in app.anima.status_text
    assert app.timeline.clip is clip and app.timeline.targets() == [m]
    assert f"{clip.name}" in app.timeline.clip_menu.options[app.timeline.clip_menu.value][0]
    np.testing.assert_allclose(clip.handle_times, m.handles.key_times)


def test_play_runs_in_the_browser_as_morph_targets(app):
    clip = _nod(app)
    app.timeline.play_button.value = True               # the browser's toggle
    assert app.scene.playing and "in the browser" in app.timeline.status.value
    mesh = app.viewport.mesh_of(app.anima.model)
    frames = mesh.geometry.morphAttributes["position"]
    assert len(frames) == clip.n_vertex_frames == 49
    np.testing.assert_allclose(frames[10].array, clip.vertex_frames[10])
    assert mesh.material.morphTargets and mesh.morphTargetInfluences == [0.0] * 49
    (_, action, _, _), = app.timeline._actions.values()
    (track,) = action.clip.tracks                         # all the weights, one key per frame
    assert track.name == ".morphTargetInfluences"
    np.testing.assert_allclose(track.times, clip.frame_times, atol=1e-6)
    W = np.asarray(track.values).reshape(49, 49)
    np.testing.assert_allclose(W, np.eye(49))
    assert action.timeScale == 1.0 and app.timeline.ticker.playing


def test_the_time_label_moves_while_playing_and_pause_keeps_the_time(app):
    _nod(app)
    tl = app.timeline
    tl.play_button.value = True
    wall, t0 = app.scene.play_start
    app.scene.play_start = (wall - 0.75, t0)         # as if the browser had played for 0.75 s
    before = tl.messages
    tl.ticker.set_state({"value": 700})               # the browser's ticker (every TICK_MS ms)
    assert tl.ticks == 1 and tl.messages - before == 2      # slider and label: 2 messages a tick
    now = tl.play_position()
    assert now > 0.7 and tl.slider.value == pytest.approx(now, abs=0.1)
    assert f"{tl.slider.value:.2f} s / 2.00 s" in tl.time_label.value
    assert app.scene.current_time == 0.0               # the views do no work per tick
    tl.play_button.value = False
    assert not tl.ticker.playing
    assert app.scene.current_time == pytest.approx(tl.slider.value, abs=0.15)
    assert app.scene.current_time == pytest.approx(now, abs=0.15)
    assert TICK_MS == 100


def test_markers_and_gizmo_follow_the_frame_on_pause_and_scrub(app):
    clip = _nod(app)
    p = app.anima
    m = p.model
    h = m.handles
    s, off = view_transform(m)
    p.handle_list.value = "head"
    for when in ("scrub", "pause"):
        if when == "scrub":
            app.timeline.handle({"type": "scrub", "value": 0.5})
        else:
            app.timeline.play_button.value = True
            wall, t0 = app.scene.play_start
            app.scene.play_start = (wall - 0.3, t0)
            app.timeline.play_button.value = False
        t = app.scene.current_time
        U = clip.vertices_at(t)
        head = U[h.vertices("head")].mean(0) * s + off
        np.testing.assert_allclose(p.drag.handles["head"].position, head, atol=1e-6)
        np.testing.assert_allclose(p.gizmo.group.position, head, atol=1e-6)
        np.testing.assert_allclose(p.shown_vertices(), U, atol=1e-5)
        if when == "scrub":   # half a second in, the head is nodded: its marker left the rest position
            rest = h.centroid("head", rest=True) * s + off
            assert np.linalg.norm(np.asarray(p.drag.handles["head"].position) - rest) > 1e-3


def test_a_drag_after_play_lets_go_of_the_morphs(app):
    _nod(app)
    app.timeline.play_button.value = True
    app.timeline.play_button.value = False
    assert app.timeline._actions
    p = app.anima
    p.drag_to("head", np.asarray(p.drag.handles["head"].position) + [0.0, 0.05, 0.0])
    assert not app.timeline._actions                      # the live shape shows, not the frames


def test_selection_and_frames_are_saved_with_the_scene(app, tmp_path):
    clip = _nod(app)
    p = app.anima
    p.handle_list.value = "head"
    p.selection = [1, 2, 3]
    path = save_scene(app.scene, tmp_path / "nod.creator")
    back = load_scene(path)
    h = back.models[0].handles
    assert list(h.picked) == [1, 2, 3] and h.active == "head"
    c = [x for x in back.clips if isinstance(x, DeformClip)][0]
    np.testing.assert_allclose(c.vertex_frames, clip.vertex_frames)


def test_export_holds_the_animation(app, tmp_path):
    clip = _nod(app)
    path = tmp_path / "nod.glb"
    path.write_bytes(glb_bytes(app.scene))
    doc = read_glb(path)
    assert [p for _, p, _, _ in doc["animations"][clip.name]] == ["weights"]
    assert len(doc["meshes"][0]["targets"]) == 49
    np.testing.assert_allclose(pose_glb(doc, clip.name, 0.5), clip.vertices_at(0.5), atol=1e-5)


def test_cancel_stops_waiting_for_the_llm_and_drops_its_answer(app):
    from tests.test_planner import _Server, _good, _join_llm_workers
    p = app.anima
    h = p.model.handles
    keys_before = len(h.key_times)
    with _Server(_good, delay=1.5) as srv:
        p.planner.value = "llm"
        p.llm_url.value = srv.url
        p.llm_model.value = "m"
        p.fallback.value = False
        p.prompt.value = "raise the left hand"
        p.animate_button.click()
        end = time.monotonic() + 10
        while not srv.requests and time.monotonic() < end:     # the request is out
            time.sleep(0.02)
        assert srv.requests and p.animate_button.disabled
        t0 = time.perf_counter()
        p.cancel_button.click()
        assert not p.animate_button.disabled and p.cancel_button.disabled
        p._worker.join(5)
        assert time.perf_counter() - t0 < 1.0 and not p._worker.is_alive()
        _join_llm_workers()
    assert len(h.key_times) == keys_before                   # the late answer was dropped
    assert not any(isinstance(c, DeformClip) for c in app.scene.clips)


def test_markers_ride_along_while_the_browser_plays(app):
    clip = _nod(app)
    p = app.anima
    h = p.model.handles
    app.timeline.play_button.value = True
    action = p._marker_action
    assert action is not None and action.localRoot is p.markers
    tracks = {t.name: t for t in action.clip.tracks}
    assert set(tracks) == {f"{lab}.position" for lab in h.labels}
    s, off = view_transform(p.model)
    head = tracks["head.position"].values.reshape(-1, 3)
    np.testing.assert_allclose(head[20], clip.vertex_frames[20][h.vertices("head")].mean(0) * s + off, atol=1e-5)
    app.timeline.play_button.value = False
    assert p._marker_action is None


def test_the_prompt_animation_plays_in_the_photo_too(app):
    """The In a photo tab: a placed copy of the animated mesh plays the same frames as morph targets."""
    from creator_nb.algorithms.camera import pinhole as cam
    from creator_nb.algorithms.camera.plane import PlaneFit
    from creator_nb.io.rgbd import ARPhoto
    from creator_nb.model.placement import ARPlane, ARScene

    clip = _nod(app)
    W_, H_ = 160, 120
    K = cam.intrinsics_from_fov(W_, H_, 60.0)
    T = cam.look_at_pose([0, 1.5, 0], [0, 1.2, -1.0])
    corners = np.array([[-2, 0, -5], [2, 0, -5], [2, 0, -1], [-2, 0, -1]], float)
    cc = (np.column_stack([corners, np.ones(4)]) @ np.linalg.inv(T).T)[:, :3]
    fit = PlaneFit(normal=T[:3, :3].T @ [0, 1, 0], offset=1.5, point=cc.mean(axis=0), corners=cc, area=16,
                   source="clicks")
    app.scene.ar = ARScene(plane=ARPlane.from_fit(ARPhoto(rgb=np.full((H_, W_, 3), 90, np.uint8), K=K), fit))
    view = app.ar_view
    model = app.anima.model
    app.scene.ar.click((80, 100), app.scene.models.index(model), model.V)
    app.timeline.play_button.value = True
    (i, mesh), = view.playing_meshes().items()
    frames = mesh.geometry.morphAttributes["position"]
    assert len(frames) == clip.n_vertex_frames
    np.testing.assert_allclose(frames[20].array, clip.vertex_frames[20])
    assert mesh.material.morphTargets
    app.timeline.play_button.value = False
    assert view.playing_meshes() == {}
