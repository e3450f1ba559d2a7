"""The offline planner's arm motions keep the arms' length over the whole clip: a hand turns about its
shoulder between keys (the keys are close enough that the handles' linear interpolation stays on the arc)."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from creator_nb.model.handles import lerp_keys
from creator_nb.pipelines.anima.planner import MAX_ARM_TURN, OfflinePlanner, PlanRequest, shoulder_of

LABELS = ["left hand", "right hand", "left foot", "right foot", "torso", "head"]
PROMPTS = ["clap the hands", ("make the model's hands clap while having his left leg move forward and right leg "
                              "move backwards"), "wave the right hand", "wave the left hand", "raise the hands", "raise both arms",
           "raise the left hand and wave the right hand", "lower the hands", "clap and jump",
           "walk forward", "move the hands up", "nod the head and wave the left hand"]


def _figure(span, height, depth, size):
    """A figure's handles: the hands out at ``span`` (fractions of its size) and ``height``."""
    c = np.array([0.1, 0.2, 0.0])
    P = np.array([[span * size, height * size, depth], [-span * size, height * size, depth],
                  [0.11 * size, -0.5 * size, 0], [-0.11 * size, -0.5 * size, 0], [0, -0.05 * size, 0],
                  [0, 0.5 * size, 0]]) + c
    return P, c


def _arm_lengths(plan, req, fps=48):
    """(frames, 2) shoulder-to-hand distances over the clip (as the handles play it: linear between keys),
    over the rest length; the shoulders go with the torso (a jump carries them up)."""
    t = np.linspace(0, plan.times[-1], int(plan.times[-1] * fps) + 1)
    body = plan.positions["torso"] - plan.positions["torso"][:1]
    out = []
    for lab in ("left hand", "right hand"):
        P = req.positions[req.labels.index(lab)]
        s = shoulder_of(req, P)
        track = np.array([lerp_keys(plan.times, plan.positions[lab] - body, x) for x in t])
        out.append(np.linalg.norm(track - s, axis=1) / np.linalg.norm(P - s))
    return np.column_stack(out)


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(PROMPTS), st.integers(1, 3), st.floats(0.5, 1.5), st.floats(0.3, 0.5), st.floats(-0.1, 0.3),
       st.floats(-0.1, 0.1), st.floats(1.0, 3.0))
def test_the_arms_keep_their_length_over_the_whole_clip(prompt, cycles, amplitude, span, height, depth, size):
    P, c = _figure(span, height, depth, size)
    req = PlanRequest(LABELS, P, prompt, size, c, 2.0, np.array([size, size, 0.3 * size]))
    plan = OfflinePlanner(cycles=cycles, amplitude=amplitude).plan(req)
    r = _arm_lengths(plan, req)
    sag = 1 - np.cos(MAX_ARM_TURN / 2)                                 # the chord of one step, at worst
    assert r.min() >= 1 - sag - 1e-9 and r.max() <= 1 + 1e-9, (r.min(), r.max())


def test_the_clap_still_claps():
    P, c = _figure(0.45, 0.15, 0.0, 2.0)
    req = PlanRequest(LABELS, P, "clap the hands", 2.0, c, 2.0, np.array([2.0, 2.0, 0.6]))
    plan = OfflinePlanner(cycles=2).plan(req)
    gap = np.linalg.norm(plan.positions["left hand"] - plan.positions["right hand"], axis=1)
    closest = np.flatnonzero(gap < 0.1 * gap[0])
    assert len(closest) == 2                                           # two claps ...
    assert np.isclose(gap[-1], gap[0])                                 # ... and back to rest
    np.testing.assert_allclose(plan.times[[0, -1]], [0.0, 2.0])
