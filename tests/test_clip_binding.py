"""Clips are bound to their model by id when they join a scene; names alone never decide."""
from __future__ import annotations

import numpy as np
import pytest

from creator_nb.pipelines.animate.clips import two_endpoint_clip
from creator_nb.errors import ClipTargetError
from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure
from creator_nb.model.scene import Model, Scene
from creator_nb.widgets.timeline import Timeline


def _twins():
    s = Scene()
    a, b = stick_figure(detail=5), stick_figure(detail=5)
    assert a.name == b.name
    s.set_models([a, b])
    return s, a, b


def test_a_named_clip_two_models_answer_to_is_refused_until_told_which():
    s, a, b = _twins()
    wave = builtin_motion("wave", a.skeleton)
    wave.target = a.name                       # as retarget(..., target=name) makes it
    with pytest.raises(ClipTargetError, match="2 models fit") as err:
        s.clips = [wave]
    assert "add_clip" in err.value.hint and s.clips == [] and wave.target_uid == ""
    s.add_clip(wave, model=b)
    assert Timeline(s).targets(wave) == [b]     # b waves, a does not
    assert wave.drives(b) and not wave.drives(a)


def test_a_bound_clip_plays_on_after_its_model_is_renamed():
    s = Scene()
    fig = stick_figure(detail=5)
    s.set_models([fig])
    wave = builtin_motion("wave", fig.skeleton)
    wave.target = fig.name
    s.clips = [wave]
    fig.name = "hero"
    t = Timeline(s)
    assert t.targets(wave) == [fig]
    t.handle({"type": "scrub", "value": 0.5})
    assert not np.allclose(fig.posed_vertices(), fig.V, atol=1e-3)


def test_an_unnamed_clip_binds_to_the_one_model_it_fits_and_not_to_a_later_copy():
    s = Scene()
    fig = stick_figure(detail=5)
    s.set_models([fig])
    run = builtin_motion("run", fig.skeleton)
    s.clips = [run]
    s.add_model(stick_figure(detail=5))
    assert Timeline(s).targets(run) == [fig]


def test_one_unnamed_clip_still_drives_every_piece_of_a_drawing():
    s, a, b = _twins()                          # pieces rigged with one skeleton (as from a photo)
    run = builtin_motion("run", a.skeleton)
    s.clips = [run]
    assert run.target_uid == "" and Timeline(s).targets(run) == [a, b]


def test_a_clip_added_before_its_model_is_bound_when_the_model_comes():
    s = Scene()
    fig = stick_figure(detail=5)
    slide = two_endpoint_clip([1, 0, 0], target=fig.name)
    s.clips = [slide]
    assert slide.target_uid == ""
    s.set_models([fig])
    assert slide.drives(fig) and slide.target_uid == fig.meta["uid"]


def test_add_clip_says_why_it_cannot_bind():
    s = Scene()
    plain = Model(name="box", V=np.eye(3), F=np.array([[0, 1, 2]]))
    s.set_models([plain])
    wave = builtin_motion("wave")
    with pytest.raises(ClipTargetError, match="no skeleton") as err:
        s.add_clip(wave, model=plain)
    assert "Rig the model" in err.value.hint and s.clips == []
    with pytest.raises(ClipTargetError, match="no model in the scene fits"):
        s.add_clip(wave)
    with pytest.raises(ClipTargetError, match="not in the scene"):
        s.add_clip(wave, model=stick_figure(detail=5))
    assert s.clips == [] and wave.target_uid == ""


def test_the_motion_makers_bind_to_a_model_given():
    fig = stick_figure(detail=5)
    wave = builtin_motion("wave", model=fig)
    assert wave.drives(fig) and not wave.drives(stick_figure(detail=5))


def test_older_files_with_clips_found_by_name_still_open(tmp_path):
    # a format-2 file from before the binding: clips with a target name and no id
    s, a, b = _twins()
    b.name = "other"
    clip = builtin_motion("wave", model=a)
    both = builtin_motion("run", model=a)
    s.clips = [clip, both]
    for c in (clip, both):
        c.target_uid = ""
    both.target = ""
    a.meta.pop("uid")
    b.meta.pop("uid", None)
    s.save(tmp_path / "old.creator.zip")
    back = Scene.load(tmp_path / "old.creator.zip")
    (c1, c2), (m1, m2) = back.clips, back.models
    assert c1.target_uid == m1.meta["uid"] and c1.drives(m1) and not c1.drives(m2)
    assert c2.target_uid == "" and c2.animates(m1) and c2.animates(m2)   # as before: both
    # and twins of one name with a named clip open too (left found by name, as they were)
    m2.name = m1.name
    c1.target_uid = ""
    back.save(tmp_path / "twins.creator.zip")
    again = Scene.load(tmp_path / "twins.creator.zip")
    assert len(again.clips) == 2 and again.clips[0].target_uid == ""


def test_the_timeline_says_when_its_clip_moves_no_model():
    s = Scene()
    fig = stick_figure(detail=5)
    s.set_models([fig])
    gone = builtin_motion("wave", fig.skeleton)
    gone.joint_names = [n + "_x" for n in gone.joint_names]
    gone.target = fig.name
    s.clips = [gone]
    t = Timeline(s)
    assert "moves no model here" in t.markers.value and "joints" in t.markers.value
    s.clips = [builtin_motion("wave", model=fig)]
    assert "moves no model" not in t.markers.value
