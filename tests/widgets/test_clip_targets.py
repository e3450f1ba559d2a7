"""A clip drives the model it was made for, not a later model that took the same name."""
from __future__ import annotations

import numpy as np

from creator_nb.pipelines.animate.clips import two_endpoint_clip
from creator_nb.pipelines.sketch.examples import example_strokes
from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure
from creator_nb.model.scene import Scene
from creator_nb.widgets import CreatorApp
from creator_nb.widgets.timeline import Timeline
from creator_nb.widgets.view.viewport import Viewport


def test_a_clip_does_not_drive_a_new_model_with_the_old_name():
    s = Scene()
    old = stick_figure()
    s.set_models([old])
    moving = two_endpoint_clip([2, 0, 0], duration=2.0, model=old)
    dancing = builtin_motion("wave", old.skeleton).aim_at(old)
    s.clips = [moving, dancing]
    vp = Viewport(s)
    t = Timeline(s, vp)
    assert t.targets(moving) == [old] and t.targets(dancing) == [old]
    new = stick_figure()                    # same name, same joints: only the id tells them apart
    assert new.name == old.name
    s.set_models([new])
    assert t.targets(moving) == [] and t.targets(dancing) == []
    t.handle({"type": "scrub", "value": 1.0})
    assert np.allclose(vp.mesh_of(new).position, (0, 0, 0))
    assert new.pose is None or np.allclose(new.posed_vertices(), new.V)


def test_the_clip_finds_its_model_again_after_a_scene_file(tmp_path):
    s = Scene()
    m = stick_figure()
    s.set_models([m])
    s.clips = [two_endpoint_clip([2, 0, 0], duration=2.0, model=m)]
    s.save(tmp_path / "a.creator.zip")
    back = Scene.load(tmp_path / "a.creator.zip")
    (clip,), (model,) = back.clips, back.models
    assert clip.target_uid == s.clips[0].target_uid != ""
    assert clip.drives(model) and not clip.drives(stick_figure())


def test_make_3d_again_keeps_a_whole_model_clip_says_so_and_can_be_undone():
    app = CreatorApp()
    app.scene.set_strokes(example_strokes("bear"))
    assert app.make_3d()
    first = app.scene.models[0]
    assert app.undo_make_button.layout.display == "none"     # nothing was replaced yet
    clip = two_endpoint_clip([1, 0, 0], model=first)
    app.scene.clips = [clip]
    pivot = clip.pivot.copy()
    app.thickness.value = 0.6                                 # a thinner model this time
    assert app.make_3d()
    new = app.scene.models[0]
    assert new is not first and app.scene.clips == [clip]    # nothing lost
    assert clip.drives(new) and not clip.drives(first)
    c = 0.5 * (new.V.min(0) + new.V.max(0))
    assert np.allclose(clip.pivot, c)                         # turns about the new model's centre
    assert "Kept 1 animation clip" in app.status and "Undo Make 3D" in app.status
    assert app.undo_make_button.layout.display is None
    assert app.undo_make_3d()
    assert app.scene.models == [first] and app.scene.clips == [clip]
    assert clip.drives(first) and np.allclose(clip.pivot, pivot)
    assert app.undo_make_button.layout.display == "none" and "Brought back" in app.status


def test_make_3d_again_keeps_the_rig_and_its_bone_clip():
    from creator_nb.pipelines.rig.rigging import rig_model
    from creator_nb.model.skeleton import Skeleton

    app = CreatorApp()
    app.scene.set_strokes(example_strokes("bear"))
    assert app.make_3d()
    first = app.scene.models[0]
    lo, hi = first.V.min(0), first.V.max(0)
    c, h = (lo + hi) / 2, (hi - lo)[1]
    rig_model(first, Skeleton(np.array([c - [0, 0.3 * h, 0], c, c + [0, 0.3 * h, 0]]),
                              np.array([-1, 0, 1]), names=["hip", "chest", "head"]))
    bend = np.tile([0.0, 0.0, 0.0, 1.0], (3, 1))
    bend[1] = [0.0, 0.0, np.sin(0.4), np.cos(0.4)]
    from creator_nb.model.clip import Clip
    clip = Clip(name="bend", joint_names=["hip", "chest", "head"]).aim_at(first)
    clip.set_keys([0.0, 1.0], np.stack([np.tile([0.0, 0.0, 0.0, 1.0], (3, 1)), bend]))
    app.scene.clips = [clip]
    assert app.make_3d()
    new = app.scene.models[0]
    assert new.is_rigged and list(new.skeleton.names) == ["hip", "chest", "head"]
    assert Timeline(app.scene).targets(clip) == [new]          # plays on the new model
    assert "rig" in app.status and "Kept 1 animation clip" in app.status


def test_make_3d_again_keeps_a_bone_clip_waiting_when_the_rig_cannot_follow(monkeypatch):
    import creator_nb.pipelines.rig.rigging as rigging
    from creator_nb.errors import RigError

    app = CreatorApp()
    app.scene.set_strokes(example_strokes("bear"))
    old = stick_figure()                           # a rigged model (as from a photo), clip without target
    app.scene.set_models([old])
    moved = builtin_motion("wave", old.skeleton)
    other = builtin_motion("wave", old.skeleton)
    other.joint_names = [n + "_x" for n in other.joint_names]   # a skeleton no model here has
    app.scene.clips = [moved, other]

    def refuse(*a, **k):
        raise RigError("the skeleton does not fit.")
    monkeypatch.setattr(rigging, "rig_model", refuse)
    assert app.make_3d()
    new = app.scene.models[0]
    assert app.scene.clips == [moved, other]       # nothing lost
    assert not new.is_rigged and not moved.animates(new) and moved.drives(new)
    assert "once the new model is rigged" in app.status and moved.name in app.status
    assert "did not fit" in app.status
    assert app.undo_make_3d()
    assert app.scene.models == [old] and moved.animates(old) and not other.animates(old)


def test_undo_make_3d_goes_back_step_by_step():
    app = CreatorApp()
    app.scene.set_strokes(example_strokes("bear"))
    made = []
    for thickness in (1.0, 0.7, 0.4):
        app.thickness.value = thickness
        assert app.make_3d()
        made.append(app.scene.models[0])
    assert app.undo_make_3d() and app.scene.models == [made[1]]
    assert app.undo_make_3d() and app.scene.models == [made[0]]
    assert app.undo_make_button.layout.display == "none"
    assert not app.undo_make_3d() and "no Make 3D to undo" in app.status
