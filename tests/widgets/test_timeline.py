import numpy as np
import pythreejs as p3
import pytest
from scipy.spatial.transform import Rotation

from creator_nb.model.clip import Clip
from creator_nb.pipelines.animate.clips import two_endpoint_clip
from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure
from creator_nb.model.scene import Scene
from creator_nb.model.skeleton import Pose
from creator_nb.widgets.timeline import Timeline
from creator_nb.widgets.view.viewport import Viewport



@pytest.fixture
def scene():
    s = Scene()
    m = stick_figure()
    s.models = [m]
    s.selection = 0
    c = builtin_motion("wave", m.skeleton)
    c.target = m.name
    s.clips = [c]
    return s


def test_two_timelines_stay_in_step(scene):
    a, b = Timeline(scene), Timeline(scene)
    a.handle({"type": "scrub", "value": 0.5})
    assert scene.current_time == 0.5 and b.slider.value == 0.5 and a.slider.value == 0.5
    b.slider.value = 1.25                       # the user drags the other timeline's slider
    assert scene.current_time == 1.25 and a.slider.value == 1.25
    assert "1.25 s" in a.time_label.value and "frame 30" in a.time_label.value
    a.handle({"type": "fps", "value": 12})
    assert scene.fps == 12 and b.fps.value == 12 and np.isclose(b.slider.step, 1 / 12)


def test_scrub_without_browser_poses_the_model(scene):
    t = Timeline(scene)
    m, clip = scene.models[0], scene.clips[0]
    t.handle({"type": "scrub", "value": 0.3})
    assert np.allclose(m.pose.rotations, clip.sample(0.3).rotations)
    t.handle({"type": "step", "value": 2})
    assert np.isclose(scene.current_time, 0.3 + 2 / 24)
    t.handle({"type": "scrub", "value": 99})
    assert scene.current_time == clip.end_time == t.length   # clamped to the clip


def test_set_move_delete_keys_and_markers(scene):
    s = Scene()
    m = stick_figure()
    s.models = [m]
    s.selection = 0
    t = Timeline(s)
    assert "no clip yet" in t.markers.value
    t.handle({"type": "set_key"})                          # makes a clip for the selected model
    assert len(s.clips) == 1 and s.clips[0].n_keys == 1
    m.pose = Pose(rotations=np.tile([0, 0, 0.3826834, 0.9238795], (m.skeleton.k, 1)))
    t.handle({"type": "scrub", "value": 1.0})
    m.pose = Pose(rotations=np.tile([0, 0, 0.3826834, 0.9238795], (m.skeleton.k, 1)))
    t.handle({"type": "set_key"})
    clip = s.clips[0]
    assert clip.n_keys == 2 and np.allclose(t.key_times(), [0, 1])
    assert t.markers.value.count("creator-key") == 2
    t.handle({"type": "scrub", "value": 0.5})
    assert np.isclose(Rotation.from_quat(m.pose.rotations[0]).magnitude(), np.pi / 8)
    t.handle({"type": "delete_key"})                       # nothing at 0.5 s: an error shown, no change
    assert clip.n_keys == 2 and "no key at" in t.status.value
    t.handle({"type": "scrub", "value": 1.0})
    t.handle({"type": "delete_key"})
    assert clip.n_keys == 1 and t.markers.value.count("creator-key") == 1


def test_record_by_dragging(scene):
    s = Scene()
    m = stick_figure()
    s.models = [m]
    s.selection = 0
    clip = Clip(name="rec", target=m.name, joint_names=list(m.skeleton.names))
    s.clips = [clip]
    t = Timeline(s)
    t.handle({"type": "record", "value": True})
    assert t.record_button.value
    for time, deg in [(0.0, 0), (0.5, 30), (1.0, 60)]:
        t.handle({"type": "scrub", "value": time}) if clip.n_keys else s.set_trait("current_time", time)
        s.current_time = time
        q = np.tile([0, 0, 0, 1.0], (m.skeleton.k, 1))
        q[1] = Rotation.from_euler("z", deg, degrees=True).as_quat()
        m.set_pose(Pose(rotations=q), undoable=False)        # what a joint drag does
    t.handle({"type": "record", "value": False})
    assert clip.n_keys == 3 and np.allclose(clip.times, [0, 0.5, 1.0])
    m.set_pose(Pose.identity(m.skeleton), undoable=False)
    assert clip.n_keys == 3                                   # not recording any more


def test_play_in_the_browser_uses_mixers_and_scrub_sends_numbers(scene):
    vp = Viewport(scene)
    t = Timeline(scene, vp)
    m, clip = scene.models[0], scene.clips[0]
    assert isinstance(vp.mesh_of(m), p3.SkinnedMesh)
    t.handle({"type": "play"})
    assert t.playing and t.play_button.value and t.play_button.description == "pause"
    (mixer, action, _, mesh), = t._actions.values()
    assert mixer.rootObject is mesh and action.timeScale == 1
    names = {tr.name for tr in action.clip.tracks}
    assert {f"{n}.quaternion" for n in m.skeleton.names} <= names
    q_track = next(tr for tr in action.clip.tracks if tr.name == f"{m.skeleton.names[5]}.quaternion")
    assert np.allclose(np.asarray(q_track.values).reshape(-1, 4), clip.rotations[:, 5], atol=1e-6)
    t.handle({"type": "pause"})
    assert not t.playing and action.timeScale == 0
    before = [tuple(b.quaternion) for b in vp.rig.bones_of(m)]
    sent = t.messages
    t.handle({"type": "scrub", "value": 0.75})
    # scrubbing moved the browser's action, not the bones from Python
    assert action.time == pytest.approx(0.75) and t.messages - sent <= 2
    assert [tuple(b.quaternion) for b in vp.rig.bones_of(m)] == before
    # the user drags a joint: the kernel drives the bones again
    m.set_pose(clip.sample(0.1), undoable=False)
    assert not t._actions
    t.handle({"type": "scrub", "value": 0.2})
    assert np.allclose(m.pose.rotations, clip.sample(0.2).rotations)


def test_two_endpoint_clip_plays_on_the_mesh_transform():
    import trimesh
    from creator_nb.model.scene import Model
    s = Scene()
    box = trimesh.creation.box()
    m = Model(name="cloud")
    m.set_geometry(np.asarray(box.vertices), np.asarray(box.faces, dtype=np.int64),
                   np.asarray(box.vertices)[:, :2] + 0.5)
    m.texture = np.full((4, 4, 4), 255, np.uint8)
    s.models = [m]
    s.clips = [two_endpoint_clip([2, 0, 0], Rotation.from_euler("z", 90, degrees=True).as_quat(),
                                 duration=2.0, model=m)]
    vp = Viewport(s)
    t = Timeline(s, vp)
    t.handle({"type": "scrub", "value": 1.0})
    mesh = vp.mesh_of(m)
    R = Rotation.from_quat(mesh.quaternion).as_matrix() * np.asarray(mesh.scale)[None]
    shown = m.V @ R.T + np.asarray(mesh.position)
    assert np.allclose(shown, s.clips[0].transform_points(m.V, 1.0))
    t.handle({"type": "play"})
    (mixer, action, _, mesh), = t._actions.values()
    assert {tr.name for tr in action.clip.tracks} == {".position", ".quaternion", ".scale"}
    t.handle({"type": "loop", "value": False})
    assert action.loop == "LoopOnce" and not s.clips[0].loop


def test_play_without_keys_says_so():
    s = Scene()
    t = Timeline(s)
    t.handle({"type": "play"})
    assert not t.playing and "no clip" in t.status.value
    with pytest.raises(ValueError):
        t.handle({"type": "dance"})


def test_creator_key_slots():
    s = Scene()
    m = stick_figure()
    s.models = [m]
    s.selection = 0
    t = Timeline(s)
    assert len(t.slots.options) == 6
    times = t.slot_times()
    assert times[0] == 0 and np.isclose(times[-1], t.length)
    t.handle({"type": "slot", "value": 2})
    assert np.isclose(s.current_time, times[2]) and t.slots.value == 2
    t.handle({"type": "set_key"})
    t.handle({"type": "slot", "value": 4})
    t.handle({"type": "set_key"})
    labels = [label for label, _ in t.slots.options]
    assert labels[2].startswith("\u25cf") and labels[4].startswith("\u25cf") and not labels[0].startswith("\u25cf")
    t.handle({"type": "slot", "value": 0})
    t.handle({"type": "key_step", "value": 1})
    assert np.isclose(s.current_time, times[2])
    t.handle({"type": "key_step", "value": 1})
    assert np.isclose(s.current_time, s.clips[0].times[-1])
    t.handle({"type": "key_step", "value": -1})
    assert np.isclose(s.current_time, times[2])
    t.slots.value = 5                                     # the user presses slot 6
    assert np.isclose(s.current_time, t.slot_times()[5])


def test_rebuilt_or_new_models_are_followed(scene):
    vp = Viewport(scene)
    t = Timeline(scene, vp)
    m, clip = scene.models[0], scene.clips[0]
    t.handle({"type": "play"})
    t.handle({"type": "pause"})
    assert t._actions
    m.W = m.W.copy()                         # re-weighting rebuilds the SkinnedMesh in the viewport
    t.handle({"type": "scrub", "value": 0.4})
    assert not t._actions and np.allclose(m.pose.rotations, clip.sample(0.4).rotations)
    other = stick_figure(name="other")
    scene.models = [m, other]                # a model added later is followed too
    other.set_pose(clip.sample(0.1), undoable=False)
    assert t._editing


def test_the_clip_menu_shows_the_clip_that_plays(scene):
    """A clip chosen by code (the new clip Animate makes) is the one the clip menu shows."""
    t = Timeline(scene)
    m = scene.models[0]
    scene.clips = list(scene.clips) + [two_endpoint_clip(end_position=(1.0, 0.0, 0.0), target=m.name)]
    t.handle({"type": "clip", "value": 1})
    assert t.clip is scene.clips[1] and t.clip_menu.value == 1
    t.clip_menu.value = 0                          # the user picks the first one again
    assert t.clip is scene.clips[0] and t.clip_menu.value == 0


def test_the_time_label_shows_what_the_slider_spans():
    """While keying (no clip, or one key) the label reads e.g. '1.50 s / 2.50 s', never '1.50 s / 0.00 s'."""
    from creator_nb.widgets.timeline import KEYING_LENGTH
    s = Scene()
    s.models, s.selection = [stick_figure()], 0
    t = Timeline(s)
    assert f"0.00 s / {KEYING_LENGTH:.2f} s" in t.time_label.value
    t.handle({"type": "set_key"})
    t.handle({"type": "slot", "value": 3})
    assert f"{s.current_time:.2f} s / {t.length:.2f} s" in t.time_label.value
    assert np.isclose(t.slider.max, t.length) and t.length > 0


def test_refusals_read_as_sentences():
    """Careless input (key with no rig, delete with no key) is told in a sentence, capital first."""
    import re
    s = Scene()
    t = Timeline(s)
    for event in ({"type": "set_key"}, {"type": "play"}):
        t.handle(event)
        text = re.sub("<[^>]+>", "", t.status.value)
        assert text and text[0].isupper(), text


def test_two_views_of_one_scene_agree_on_playing_and_paused():
    s = Scene()
    m = stick_figure(detail=6)
    s.set_models([m])
    s.clips = [builtin_motion("run", model=m)]
    views = [Viewport(s), Viewport(s)]
    a, b = (Timeline(s, vp) for vp in views)
    a.handle({"type": "play"})
    assert s.playing and a.playing and b.playing             # one fact: the scene plays
    assert b.play_button.value and b.play_button.description == "pause"
    for t in (a, b):                                           # and both views play it
        (mixer, action, _, mesh), = t._actions.values()
        assert action.timeScale == 1.0 and mesh is t.viewport.mesh_of(m)
    b.handle({"type": "pause"})                                # pausing either pauses both
    assert not s.playing and not a.playing and not a.play_button.value
    assert all(act.timeScale == 0 for t in (a, b) for _, act, _, _ in t._actions.values())
    times = {round(act.time, 6) for t in (a, b) for _, act, _, _ in t._actions.values()}
    assert len(times) == 1 and times == {round(float(a.clip.local_time(s.current_time)), 6)}
    b.handle({"type": "toggle"})
    a.handle({"type": "scrub", "value": 0.25})                 # scrubbing on one stops both
    assert not s.playing and not b.play_button.value and s.current_time == 0.25
    late = Timeline(s, Viewport(s))
    a.handle({"type": "play"})
    assert late.playing and late.play_button.value
    m.pose = m.pose.copy()                                     # editing a pose stops the play
    assert not s.playing and not late.play_button.value
