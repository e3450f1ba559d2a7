"""tube_model's weights (the stick figure's and the four-legged figure's): a tube's vertices are weighted only
by its own bone and the bones it meets at a joint, so moving one limb never moves another."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from creator_nb.model.skeleton import Skeleton
from creator_nb.pipelines.animate.motions import four_legged, stick_figure, tube_model


def _random_tree(seed, k):
    rng = np.random.default_rng(seed)
    P = [-1] + [int(rng.integers(0, i)) for i in range(1, k)]
    J = [np.zeros(3)]
    for i in range(1, k):
        d = rng.normal(size=3)
        J.append(J[P[i]] + rng.uniform(0.2, 0.6) * d / np.linalg.norm(d))
    return Skeleton(np.array(J), P)


def _check(m):
    sk = m.skeleton
    bones = sk.bones()
    n_per = len(m.V) // len(bones)
    assert n_per * len(bones) == len(m.V)
    tube = np.repeat(np.arange(len(bones)), n_per)
    np.testing.assert_allclose(m.W.sum(axis=1), 1.0)
    for i, (p, c) in enumerate(bones):
        # the joints whose bones meet this one: its start, its end, the start of a bone before it
        allowed = {int(p), int(c)} | {int(a) for a, b in bones if b == p}
        others = np.setdiff1d(np.arange(sk.k), sorted(allowed))
        assert np.abs(m.W[tube == i][:, others]).max(initial=0.0) == 0.0, (sk.names[p], sk.names[c])


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 9), st.floats(0.03, 0.2), st.integers(3, 6))
def test_a_tube_is_weighted_by_its_bone_and_the_bones_it_meets(seed, k, radius, detail):
    _check(tube_model(_random_tree(seed, k), radius, detail=detail))


def test_the_stick_figure_and_the_animal_keep_their_limbs_apart():
    for m in (stick_figure(height=1.6), four_legged(detail=5)):
        _check(m)
    m = stick_figure(height=1.6)
    sk = m.skeleton
    bones = sk.bones()
    tube = np.repeat(np.arange(len(bones)), len(m.V) // len(bones))
    thigh = np.isin(tube, [i for i, (p, c) in enumerate(bones) if sk.names[c] == "right_knee"])
    # the right hand hangs beside the right thigh: the thigh takes none of the arm's weight
    arm = [sk.index(n) for n in ("right_shoulder", "right_elbow", "right_hand")]
    assert m.W[thigh][:, arm].max() == 0.0
