"""Monster Mash's recording on the timeline: with record on and play pressed, a dragged joint is keyed at
every frame (the rest of the clip plays on), and an ANIMA handle drag becomes a clip of shapes."""
import time

import numpy as np
import pytest

from creator_nb.model.scene import Scene
from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure
from creator_nb.pipelines.rig.posing import drag_joint
from creator_nb.widgets.timeline import Timeline
from creator_nb.widgets.timeline.recording import HOLD_SECONDS
from creator_nb.widgets.view.viewport import Viewport


class Clock:
    """A stand-in for time.monotonic that the test moves on."""

    def __init__(self):
        self.now = 1000.0

    def __call__(self):
        return self.now


@pytest.fixture
def clock(monkeypatch):
    c = Clock()
    monkeypatch.setattr(time, "monotonic", c)
    return c


def setup(with_clip=True):
    s = Scene()
    m = stick_figure(detail=4)
    s.models = [m]
    s.selection = 0
    if with_clip:
        s.add_clip(builtin_motion("walk", model=m), model=m)
    vp = Viewport(s, width=120, height=120)
    return s, m, Timeline(s, vp)


def beat(tl, clock, fps):
    clock.now += 1.0 / fps
    tl.ticker.value = (tl.ticker.value + tl.ticker.step) % (tl.ticker.max + 1)   # the browser's timer


@pytest.mark.parametrize("start, frames", [(0, 10), (7, 5)])
def test_a_joint_dragged_while_playing_is_keyed_at_every_frame(clock, start, frames):
    s, m, tl = setup()
    walk = s.clips[0].copy()
    fps = s.fps
    sk = m.skeleton
    hand = sk.index("left_hand")
    tl.handle({"type": "scrub", "value": start / fps})
    tl.record_button.value = True                  # the Record toggle
    tl.play_button.value = True                    # play
    assert tl.playing and not tl._actions and tl.ticker.interval == round(1000 / fps)
    dragged = {}
    for k in range(frames):
        target = sk.J[hand] + [0.1, 0.3 + 0.02 * k, 0.2]
        m.pose = drag_joint(sk, m.pose, hand, target)     # what the rig view's drag sets
        beat(tl, clock, fps)
        f = int(round(tl.play_position() * fps))
        dragged[f] = m.pose.rotations.copy()
    # the drag ends; the clip plays on and nothing more is keyed
    clock.now += HOLD_SECONDS + 0.01
    n = tl.recorded_frames
    beat(tl, clock, fps)
    assert tl.recorded_frames == n == frames
    tl.play_button.value = False
    tl.record_button.value = False
    clip = tl.clip
    moved = [j for j in range(sk.k) if not np.allclose(
        np.stack(list(dragged.values()))[:, j], walk.sample(0).rotations[j], atol=1e-6) and j != 0]
    for f, q in dragged.items():
        got = clip.sample(f / fps).rotations
        held = [j for j in range(sk.k) if np.abs(q[j] - got[j]).max() < 1e-9]
        # the turned joints carry the drag at that frame ...
        arm = [sk.index("left_shoulder"), sk.index("left_elbow")]
        assert all(np.allclose(got[j], q[j], atol=1e-9) for j in arm)
        # ... and the others what the walk had there
        legs = [sk.index("left_hip"), sk.index("right_knee")]
        assert all(np.allclose(got[j], walk.sample(f / fps).rotations[j], atol=1e-9) for j in legs)
        assert len(held) >= 2
    # outside the recorded frames the walk is as it was
    outside = [f for f in range(walk.n_keys) if f not in dragged and abs(f - min(dragged)) > 1
               and abs(f - max(dragged)) > 1]
    for f in outside:
        assert np.allclose(clip.sample(f / fps).rotations, walk.sample(f / fps).rotations, atol=1e-9)
    assert moved


def test_recording_with_no_clip_makes_one_and_it_plays_back(clock):
    s, m, tl = setup(with_clip=False)
    sk = m.skeleton
    hand = sk.index("right_hand")
    tl.handle({"type": "record", "value": True})
    tl.handle({"type": "play"})
    assert tl.clip is not None and tl.clip.duration > 0 and tl.playing
    for k in range(6):
        m.pose = drag_joint(sk, m.pose, hand, sk.J[hand] + [-0.2, 0.1 * k, 0.1])
        beat(tl, clock, s.fps)
    tl.handle({"type": "pause"})
    tl.handle({"type": "record", "value": False})
    clip = tl.clip
    assert clip.n_keys == tl.recorded_frames == 6
    last = clip.times[-1]
    tl.handle({"type": "scrub", "value": float(last)})          # plays back (the kernel poses the model)
    assert np.allclose(m.pose.rotations, clip.sample(last).rotations)


def test_a_handle_dragged_while_recording_becomes_a_clip_of_shapes(clock):
    s, m, tl = setup()
    shapes = {}

    def live(model):
        return np.asarray(model.V) + [0.0, 0.01 * len(shapes), 0.0]

    tl.live_shape = live
    tl.handle({"type": "record", "value": True})
    tl.handle({"type": "play"})
    for k in range(4):
        tl._on_handles_edit({"name": "bc"})      # what a handle drag's observer gets
        beat(tl, clock, s.fps)
        shapes[k] = True
    tl.handle({"type": "pause"})
    deform = s.clips[-1]
    assert getattr(deform, "n_vertex_frames", 0) >= 4 and deform.drives(m)
    assert tl.clip is deform and "Recorded 4 frames" in tl.status.value


def test_record_off_while_playing_plays_on_in_the_browser(clock):
    s, m, tl = setup()
    tl.handle({"type": "record", "value": True})
    tl.handle({"type": "play"})
    assert tl.recording_live and not tl._actions
    tl.handle({"type": "record", "value": False})
    assert tl.playing and not tl.recording_live and len(tl._actions) == 1
    assert tl.ticker.interval == tl.ticker.step and tl.ticker.interval != round(1000 / s.fps)
