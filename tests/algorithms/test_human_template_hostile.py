"""The human template given joints at the boundary: a RigError naming the problem, never NaN joints."""
import numpy as np
import pytest

from creator_nb.algorithms.rig.human_template import PLACED, template_joints
from creator_nb.errors import RigError


def person(seed=0):
    rng = np.random.default_rng(seed)
    base = {"head": (0, 1.7), "neck": (0, 1.5), "pelvis": (0, 1.0), "left_shoulder": (0.2, 1.45),
            "right_shoulder": (-0.2, 1.45), "left_hand": (0.5, 1.0), "right_hand": (-0.5, 1.0),
            "left_foot": (0.15, 0.0), "right_foot": (-0.15, 0.0)}
    return {k: np.r_[v, 0.0] + rng.normal(0, 0.01, 3) for k, v in base.items()}


@pytest.mark.parametrize("seed", range(5))
def test_a_person_gives_eighteen_finite_joints(seed):
    assert np.isfinite(template_joints(person(seed))).all()


@pytest.mark.parametrize("where", [(0, 0, 0), (5.0, -3.0, 1.0)])
def test_all_nine_at_one_point(where):
    with pytest.raises(RigError, match="one point"):
        template_joints({n: where for n in PLACED})


def test_neck_on_the_pelvis():
    p = person()
    p["neck"] = p["pelvis"].copy()
    with pytest.raises(RigError, match="neck and the pelvis"):
        template_joints(p)


@pytest.mark.parametrize("bad", [(np.nan, 0, 0), (np.inf, 1, 0), "here", (1,)])
def test_a_joint_that_is_not_a_point(bad):
    p = person()
    p["left_hand"] = bad
    with pytest.raises(RigError, match="'left_hand'.*not a finite point"):
        template_joints(p)


def test_a_missing_joint_is_named():
    p = person()
    del p["right_foot"]
    with pytest.raises(RigError, match="right_foot missing"):
        template_joints(p)
