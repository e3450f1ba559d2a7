"""Replacing a scene's model keeps its rig and clips, and can be undone."""
from __future__ import annotations

import numpy as np
import pytest

from creator_nb.pipelines.animate.clips import path_clip
from creator_nb.errors import RemakeError
from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure
from creator_nb.pipelines.remake import can_undo_remake, replace_models, undo_remake
from creator_nb.model.scene import Model, Scene


def test_the_rig_pose_and_clips_follow_the_new_model_and_come_back():
    s = Scene()
    old = stick_figure(detail=5)
    s.set_models([old])
    run = builtin_motion("run", old.skeleton).aim_at(old)
    walk = path_clip([[0, 0], [1, 0], [2, 1]], base=run).aim_at(old)
    s.clips = [run, walk]
    old.pose = run.sample(0.3)
    from creator_nb.model.rig_draft import RigDraft
    old.rig_draft = RigDraft()
    old.rig_draft.set_placed({"head": (0.0, 1.9, 0.0), "pelvis": (0.0, 1.0, 0.0)}, "model")
    new = stick_figure(detail=5)                  # the same mesh again, unrigged, moved
    with new.hold_trait_notifications():
        new.skeleton, new.W, new.pose = None, None, None
    new.set_geometry(new.V + [0.5, 0, 0], new.F, new.UV)
    rec = replace_models(s, new)
    assert s.models == [new] and new.is_rigged and rec.rigged_from == old.name
    assert np.allclose(new.pose.rotations, old.pose.rotations)
    assert new.rig_draft is not old.rig_draft and new.rig_draft.placed == old.rig_draft.placed
    assert rec.playing == [run, walk] and rec.waiting == []
    assert np.allclose(walk.pivot, [0.5, 0, 0])   # shifted with the model's centre
    assert can_undo_remake(s, rec)
    undo_remake(s, rec)
    assert s.models == [old] and run.drives(old) and walk.drives(old)
    assert np.allclose(walk.pivot, 0)


def test_undo_is_refused_once_another_model_took_its_place():
    s = Scene()
    old = stick_figure(detail=5)
    s.set_models([old])
    rec = replace_models(s, Model(name="x", V=np.eye(3), F=np.array([[0, 1, 2]])))
    s.set_models([stick_figure(detail=5)])
    with pytest.raises(RemakeError, match="no longer"):
        undo_remake(s, rec)


def test_joints_placed_on_an_unrigged_model_follow_it_and_undo_leaves_them_on_the_old_one():
    from creator_nb.pipelines.sketch.modeling import from_strokes
    from creator_nb.model.rig_draft import RigDraft
    from creator_nb.pipelines.rig.draft import mid_depth
    square = np.array([[100, 100], [300, 100], [300, 300], [100, 300], [100, 100]], float)
    old = from_strokes([square], target_vertices=800)
    s = Scene()
    s.set_models([old])
    old.rig_draft = RigDraft()
    placed = {"head": (0.0, 0.8, mid_depth(old.V, (0.0, 0.8))), "pelvis": (0.1, -0.5, mid_depth(old.V, (0.1, -0.5)))}
    old.rig_draft.set_placed(placed, "model")
    new = from_strokes([square], target_vertices=800, thickness=0.5)   # Make 3D again, thinner
    rec = replace_models(s, new)
    assert new.rig_draft is not None and new.rig_draft.placed_on == "model"
    assert list(new.rig_draft.placed) == ["head", "pelvis"] and rec.joints_carried == ["head", "pelvis"]
    for name, p in new.rig_draft.placed.items():
        assert np.allclose(p[:2], placed[name][:2], atol=1e-9)          # the same place in the drawing
        assert np.isclose(p[2], mid_depth(new.V, p[:2]))                 # half-way through the new model
    assert "Kept 2 placed joint(s)" in rec.describe() and rec.joints_dropped == []
    undo_remake(s, rec)
    assert s.models == [old] and old.rig_draft.placed == placed


def _tri(name):
    return Model(name=name, V=np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), F=np.array([[0, 1, 2]]))


def test_clips_of_a_model_nothing_replaces_leave_with_it_and_the_playing_one_keeps_playing():
    from creator_nb.pipelines.animate.clips import two_endpoint_clip
    from creator_nb.pipelines.animate.playback import active_clip

    s = Scene()
    bear, ball = _tri("bear"), _tri("ball")
    s.set_models([bear, ball])
    slide = two_endpoint_clip([1.0, 0, 0], duration=2.0, model=bear)
    wave = builtin_motion("wave").aim_at(bear)            # bone keys, bound to the bear by id
    roll = two_endpoint_clip([0, 1.0, 0], duration=3.0, model=ball)
    anyone = two_endpoint_clip([0, 0, 1.0], duration=1.0)  # no target: drives every model
    s.clips = [slide, roll, wave, anyone]
    s.clip_index = 1                                       # roll plays
    assert anyone.target_uid == "" or anyone.drives(ball)
    regions = [_tri("region0"), _tri("region1")]
    rec = replace_models(s, [ball] + regions, action="From photo")   # two new models: no heir
    assert rec.new is None and rec.detached == [slide, wave]
    assert s.clips == [roll, anyone] and active_clip(s) is roll   # still the one playing
    assert "Removed 2 clip(s) (two endpoints, wave)" in rec.describe()
    undo_remake(s, rec)
    assert s.models == [bear, ball] and s.clips == [slide, roll, wave, anyone]
    assert s.clip_index == 1 and active_clip(s) is roll and slide.drives(bear) and wave.drives(bear)


def test_a_clip_the_new_model_takes_over_stays():
    from creator_nb.pipelines.animate.clips import two_endpoint_clip

    s = Scene()
    bear = _tri("bear")
    s.set_models([bear])
    slide = two_endpoint_clip([1.0, 0, 0], duration=2.0, model=bear)
    s.clips = [slide]
    new = _tri("bear")
    rec = replace_models(s, new)
    assert rec.detached == [] and rec.removed == [] and s.clips == [slide] and slide.animates(new)
