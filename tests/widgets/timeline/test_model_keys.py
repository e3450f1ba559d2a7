"""CREATOR's whole-model keys on the timeline: x, y, z, turn and size keyed with the pose into the key slots,
shown in the 3-D view, saved, and exported to glTF as the model node's TRS animation."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from creator_nb.io.gltf import export_glb, pose_glb, read_glb
from creator_nb.model.scene import Model, Scene
from creator_nb.pipelines.animate.motions import stick_figure
from creator_nb.pipelines.animate.playback import vertices_at
from creator_nb.widgets.timeline import Timeline
from creator_nb.widgets.view.viewport import Viewport


def make(rigged=True):
    s = Scene()
    m = stick_figure(detail=4)
    if not rigged:
        plain = Model(name="blob")
        plain.set_geometry(np.asarray(m.V), np.asarray(m.F), np.asarray(m.UV))
        m = plain
    s.models = [m]
    s.selection = 0
    vp = Viewport(s, width=120, height=120)
    return s, m, vp, Timeline(s, vp)


def move(tl, x=0.0, y=0.0, z=0.0, turn=0.0, size=1.0):
    tl.move_x.value, tl.move_y.value, tl.move_z.value, tl.key_turn.value, tl.grow.value = x, y, z, turn, size


@pytest.mark.parametrize("rigged", [True, False])
@pytest.mark.parametrize("seed", [0, 1])
def test_slot_keys_move_turn_and_size_the_model_and_play_back(rigged, seed):
    rng = np.random.default_rng(seed)
    s, m, vp, tl = make(rigged)
    keyed = {}
    for slot in (0, 2, 5):
        tl.handle({"type": "slot", "value": slot})
        want = dict(x=rng.uniform(-1, 1), y=rng.uniform(-1, 1), z=rng.uniform(-1, 1),
                    turn=float(rng.integers(-17, 18) * 10), size=float(2 ** rng.uniform(-1, 1)))
        move(tl, **want)
        mesh = vp.mesh_of(m)
        # the 3-D view shows the move before it is keyed
        c = np.asarray(m.V).mean(0)
        R = Rotation.from_euler("y", want["turn"], degrees=True)
        assert np.allclose(np.asarray(mesh.position), c + [want["x"], want["y"], want["z"]]
                           - R.apply(c * want["size"]), atol=1e-6)
        tl.handle({"type": "set_key"})
        keyed[float(tl.slot_times()[slot])] = want
    clip = tl.clip
    assert clip is not None and len(clip.model_times) == 3
    assert (clip.n_keys == 3) == rigged and "place, turn and size" in tl.status.value
    # going back to a slot shows its key on the sliders and in the view
    for t, want in keyed.items():
        tl.handle({"type": "scrub", "value": t})
        assert np.isclose(tl.move_x.value, want["x"]) and np.isclose(tl.grow.value, want["size"])
        assert np.isclose(tl.key_turn.value, want["turn"], atol=1e-6)
        pos, rot, sc = clip.node_transform(t)
        assert np.allclose(np.asarray(vp.mesh_of(m).position), pos)
    # slot markers show the keys
    assert sum("\u25cf" in label for label, _ in tl.slots.options) == 3


def test_a_move_not_keyed_goes_when_the_time_changes():
    s, m, vp, tl = make()
    tl.handle({"type": "slot", "value": 1})
    move(tl, x=0.7)
    assert np.asarray(vp.mesh_of(m).position)[0] != 0
    tl.handle({"type": "slot", "value": 2})
    assert tl.move_x.value == 0 and np.allclose(np.asarray(vp.mesh_of(m).position), 0)


def test_nothing_to_key_says_so():
    s, m, vp, tl = make(rigged=False)
    tl.handle({"type": "set_key"})
    assert "no rigged model" in tl.status.value and not s.clips


@pytest.mark.parametrize("rigged", [True, False])
def test_whole_model_keys_are_saved_and_exported_as_the_nodes_trs(tmp_path, rigged):
    s, m, vp, tl = make(rigged)
    for slot, kw in ((0, {}), (3, dict(x=0.8, turn=90, size=1.5)), (5, dict(y=0.4, turn=-45, size=0.7))):
        tl.handle({"type": "slot", "value": slot})
        move(tl, **kw)
        tl.handle({"type": "set_key"})
    clip = tl.clip
    s.save(tmp_path / "k.creator.zip")
    back = Scene.load(tmp_path / "k.creator.zip").clips[0]
    for name in ("model_times", "model_position", "model_rotation", "model_scale", "pivot"):
        assert np.allclose(getattr(back, name), getattr(clip, name))
    doc = read_glb(export_glb(s, tmp_path / "k.glb"))
    anim = next(iter(doc["animations"]))
    paths = {p for _, p, _, _ in doc["animations"][anim]}
    assert {"translation", "rotation", "scale"} <= paths
    for t in np.linspace(0, clip.end_time, 7):
        U = pose_glb(doc, anim, t)
        assert np.allclose(U, vertices_at(m, clip, t), atol=1e-4)
