"""The shape a model shows at a time: the playing clip's pose and whole-model motion."""
from __future__ import annotations

import numpy as np

from creator_nb.pipelines.animate.clips import two_endpoint_clip
from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure
from creator_nb.pipelines.animate.playback import active_clip, pose_at, shown_vertices
from creator_nb.model.scene import Scene


def test_only_the_playing_clip_moves_its_own_model():
    s = Scene()
    a, b = stick_figure(name="a", detail=5), stick_figure(name="b", detail=5)
    s.set_models([a, b])
    wave, slide = builtin_motion("wave", a.skeleton).aim_at(a), two_endpoint_clip([1, 0, 0], model=b)
    s.clips = [wave, slide]
    s.current_time = 0.5
    assert active_clip(s) is wave
    a.pose = wave.sample(0.5)
    assert np.allclose(shown_vertices(s, a), a.posed_vertices())
    assert np.allclose(shown_vertices(s, b), b.V)           # the slide is not playing
    s.clip_index = 1
    assert active_clip(s) is slide and pose_at(s, a) is a.pose
    assert np.allclose(shown_vertices(s, b), slide.transform_points(b.V, 0.5))


def test_a_pose_given_wins_over_the_clip():
    s = Scene()
    a = stick_figure(detail=5)
    s.set_models([a])
    s.clips = [builtin_motion("run", a.skeleton).aim_at(a)]
    s.current_time = 0.2
    assert not np.allclose(shown_vertices(s, a), a.V)
    assert np.allclose(shown_vertices(s, a, pose=a.pose), a.V)   # the rest pose, as edited
