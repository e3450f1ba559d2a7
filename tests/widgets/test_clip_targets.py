"""A clip drives the model it was made for, not a later model that took the same name."""
from __future__ import annotations

import numpy as np

from creator_nb.animation import two_endpoint_clip
from creator_nb.examples import example_strokes
from creator_nb.motions import builtin_motion, stick_figure
from creator_nb.scene import Scene
from creator_nb.widgets import CreatorApp
from creator_nb.widgets.timeline import Timeline
from creator_nb.widgets.viewport import Viewport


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


def test_make_3d_again_removes_the_old_models_clips_and_says_so():
    app = CreatorApp()
    app.scene.set_strokes(example_strokes("bear"))
    assert app.make_3d()
    first = app.scene.models[0]
    app.scene.clips = [two_endpoint_clip([1, 0, 0], model=first)]
    assert app.make_3d()
    assert app.scene.models[0] is not first and app.scene.models[0].name == first.name
    assert app.scene.clips == []
    assert "Removed 1 animation clip" in app.status


def test_make_3d_again_removes_an_untargeted_clip_that_moved_the_old_model_and_keeps_others():
    app = CreatorApp()
    app.scene.set_strokes(example_strokes("bear"))
    old = stick_figure()                           # a rigged model (as from a photo), clip without target
    app.scene.set_models([old])
    moved = builtin_motion("wave", old.skeleton)
    other = builtin_motion("wave", old.skeleton)
    other.joint_names = [n + "_x" for n in other.joint_names]   # a skeleton no model here has
    assert moved.target == "" and moved.animates(old) and not other.animates(old)
    app.scene.clips = [moved, other]
    assert app.make_3d()
    assert app.scene.clips == [other]
    assert "Removed 1 animation clip" in app.status and moved.name in app.status
