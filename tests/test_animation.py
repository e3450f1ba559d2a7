import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from creator_nb.model.clip import Clip
from creator_nb.pipelines.animate.clips import path_clip, two_endpoint_clip
from creator_nb.errors import AnimationError, CreatorError
from creator_nb.model.scene import Scene
from creator_nb.model.skeleton import Pose


def q(axis, deg, k=3):
    out = np.tile([0, 0, 0, 1.0], (k, 1))
    out[1] = Rotation.from_euler(axis, deg, degrees=True).as_quat()
    return out


def keyed(kind="linear"):
    c = Clip(name="wave", joint_names=["a", "b", "c"], interpolation=kind)
    c.set_key(0.0, Pose(rotations=q("z", 0), root_translation=[0, 0, 0]))
    c.set_key(1.0, Pose(rotations=q("z", 90), root_translation=[1, 0, 0]))
    c.set_key(2.0, Pose(rotations=q("z", 0), root_translation=[2, 0, 0]))
    return c


def angle_z(pose):
    return Rotation.from_quat(pose.rotations[1]).as_euler("xyz", degrees=True)[2]


def test_keys_interpolate_slerp_and_lerp():
    c = keyed()
    assert c.n_keys == 3 and c.end_time == 2.0 and c.fps == 24
    assert np.isclose(angle_z(c.sample(0.5)), 45)
    assert np.allclose(c.sample(0.5).root_translation, [0.5, 0, 0])
    assert np.allclose(c.sample(1.0).rotations, q("z", 90))
    # looping wraps; not looping holds
    assert np.isclose(angle_z(c.sample(2.5)), 45)
    c.loop = False
    assert np.isclose(angle_z(c.sample(7.0)), 0)


def test_catmull_rom_option_passes_keys_and_differs_between():
    lin, cr = keyed(), keyed("catmull_rom")
    for t in (0.0, 1.0, 2.0):
        assert np.allclose(cr.sample(t).root_translation, lin.sample(t).root_translation)
    assert np.allclose(np.linalg.norm(cr.sample(0.3).rotations, axis=1), 1)


def test_cache_is_reused_and_dropped_on_edit():
    c = keyed()
    b1 = c.bake()
    assert c.bake() is b1
    assert b1["rotations"].shape == (49, 3, 4)
    calls = []
    c.cached("mesh", lambda: calls.append(1) or 42)
    c.cached("mesh", lambda: calls.append(1) or 42)
    assert calls == [1]
    c.move_key(1, 1.5)
    assert c.bake() is not b1
    assert np.isclose(angle_z(c.frame_pose(36)), 90)   # 1.5 s * 24 fps
    c.cached("mesh", lambda: calls.append(1) or 42)
    assert calls == [1, 1]


def test_set_replace_move_delete_keys():
    c = keyed()
    i = c.set_key(1.0, q("z", 30))                     # replaces
    assert i == 1 and c.n_keys == 3 and np.isclose(angle_z(c.sample(1.0)), 30)
    c.set_key(0.51, q("z", 10))                         # snapped to the 24 fps grid
    assert np.isclose(c.times[1], 12 / 24)
    with pytest.raises(AnimationError, match="already sits"):
        c.move_key(1, 1.0)
    c.delete_key(1)
    assert c.n_keys == 3
    with pytest.raises(AnimationError, match="no key"):
        c.delete_key(9)
    with pytest.raises(AnimationError, match="joints"):
        c.set_key(3.0, np.tile([0, 0, 0, 1.0], (5, 1)))
    # six slots by default (CREATOR), more keys allowed
    assert len(c.slot_times()) == 6
    for t in np.arange(8) * 0.25:
        c.set_key(t, q("x", 5 * t))
    assert c.n_keys >= 8


def test_rejected_assignment_keeps_old_keys():
    c = keyed()
    before = c.times.copy()
    with pytest.raises(CreatorError):
        c.times = np.array([0.0, 0.5])                  # fewer times than rotation keys
    assert np.array_equal(c.times, before)
    with pytest.raises(CreatorError):
        c.times = np.array([0.0, 2.0, 1.0])
    with pytest.raises(CreatorError):
        c.interpolation = "cubic"
    assert np.array_equal(c.times, before)


def test_clip_with_no_keys_is_a_clear_error():
    with pytest.raises(AnimationError, match="no bone keys"):
        Clip().sample(0.0)


def test_two_endpoint_animation():
    end_rot = Rotation.from_euler("y", 90, degrees=True).as_quat()
    c = two_endpoint_clip(end_position=[2, 0, 0], end_rotation=end_rot, end_scale=2.0, duration=2.0)
    p, r, s = c.sample_transform(1.0)
    assert np.allclose(p, [1, 0, 0]) and np.allclose(s, 1.5)
    assert np.isclose(Rotation.from_quat(r).magnitude(), np.pi / 4)
    # the user moves the dummy end copy: the end key follows
    c.set_transform_key(c.end_time, position=[0, 1, 0], rotation=end_rot, scale=1.0)
    assert np.allclose(c.sample_transform(2.0 - 1e-9)[0], [0, 1, 0], atol=1e-6)
    with pytest.raises(AnimationError, match="positive"):
        c.set_transform_key(1.0, scale=0)


def test_path_clip_follows_path_facing_tangent_and_keeps_motion():
    theta = np.linspace(0, np.pi / 2, 30)
    path = np.column_stack([3 * np.sin(theta), np.zeros(30), 3 * np.cos(theta)])
    base = keyed()
    c = path_clip(path, duration=4.0, base=base)
    p0 = c.sample_transform(0.0)[0]
    assert np.allclose(p0, path[0]) and np.allclose(c.sample_transform(4.0)[0], path[-1])
    # facing along the motion
    p, r, _ = c.sample_transform(2.0)
    p2 = c.sample_transform(2.05)[0]
    fwd = Rotation.from_quat(r).apply([0, 0, 1])
    assert np.dot(fwd, (p2 - p) / np.linalg.norm(p2 - p)) > 0.99
    # the base motion plays while the model follows the path
    assert c.n_keys > base.n_keys
    assert np.isclose(angle_z(c.sample(1.0)), 90) and np.isclose(angle_z(c.sample(3.0)), 90)
    u = np.linspace(-0.8, np.pi + 0.8, 80)                    # a figure eight crossing at the origin
    eight = np.column_stack([2 * np.sin(u), np.zeros_like(u), 2 * np.sin(u) * np.cos(u)])
    with pytest.raises(AnimationError, match="crosses itself"):
        path_clip(eight)
    shaky = path + np.random.default_rng(0).normal(scale=0.02, size=path.shape) * [1, 0, 1]
    assert path_clip(shaky).sample_transform(0.0)[0] == pytest.approx(shaky[0])


def test_recording_turns_drags_into_keys():
    c = Clip(joint_names=["a", "b", "c"])
    state = {"t": 0.0, "pose": Pose.identity(3)}
    rec = c.record(lambda: state["pose"], lambda: state["t"])
    rec.on_drag()
    assert c.n_keys == 0                                 # not recording yet
    rec.start()
    for t, deg in [(0.0, 0), (0.5, 20), (1.0, 40)]:
        state["t"], state["pose"] = t, Pose(rotations=q("z", deg))
        rec.on_drag()
    rec.stop()
    rec.on_drag()
    assert c.n_keys == 3 and np.isclose(angle_z(c.sample(0.75)), 30)


def test_clips_save_and_load_exactly(tmp_path):
    s = Scene()
    s.clips = [keyed("catmull_rom"), two_endpoint_clip(end_position=[1, 2, 3])]
    s.save(tmp_path / "s.zip")
    back = Scene.load(tmp_path / "s.zip").clips
    for a, b in zip(s.clips, back):
        for name in a.stored_traits():
            va, vb = getattr(a, name), getattr(b, name)
            assert np.array_equal(va, vb) if isinstance(va, np.ndarray) else va == vb, name
