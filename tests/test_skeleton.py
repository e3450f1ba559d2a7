"""Skeleton and Pose validation: bad rigs raise RigError and leave the old value."""
from __future__ import annotations

import numpy as np
import pytest
import traitlets

from creator_nb.errors import CreatorError, RigError
from creator_nb.model.skeleton import Pose, Skeleton


def chain(k=4):
    J = np.column_stack([np.arange(k, dtype=float), np.zeros(k), np.zeros(k)])
    P = np.arange(k) - 1
    return J, P


def test_valid_chain_and_helpers():
    J, P = chain(4)
    s = Skeleton(J, P, names=["a", "b", "c", "d"])
    assert s.k == 4 and s.root == 0
    assert s.kinds == ["root", "parent", "parent", "child"]
    assert s.index("c") == 2
    assert s.children("b").tolist() == [2]
    assert s.bones().tolist() == [[0, 1], [1, 2], [2, 3]]
    assert s.order().tolist() == [0, 1, 2, 3]


def test_parents_need_not_come_first():
    J = np.array([[0, 1, 0], [0, 0, 0], [1, 1, 0.0]])
    P = np.array([1, -1, 0])
    s = Skeleton(J, P)
    order = s.order().tolist()
    assert order.index(1) < order.index(0) < order.index(2)


@pytest.mark.parametrize("P, words", [
    ([-1, 2, 3, 1], "cycle"),
    ([1, 0, 1, 2], "no root"),
    ([-1, -1, 1, 2], "2 roots"),
    ([-1, 0, 1], "3 parents"),
    ([-1, 0, 5, 2], "not a joint"),
])
def test_bad_parents(P, words):
    J, _ = chain(4)
    with pytest.raises(RigError, match=words) as info:
        Skeleton(J, np.array(P))
    assert isinstance(info.value, CreatorError) and info.value.hint


def test_cycle_message_names_the_joints():
    J, _ = chain(4)
    with pytest.raises(RigError, match="'b' -> 'c' -> 'b'"):
        Skeleton(J, np.array([-1, 2, 1, 2]), names=list("abcd"))


def test_zero_length_bone_and_no_bones():
    J, P = chain(3)
    J[2] = J[1]
    with pytest.raises(RigError, match="zero length"):
        Skeleton(J, P)
    with pytest.raises(RigError, match="no bones"):
        Skeleton(np.zeros((1, 3)), np.array([-1]))


def test_names_unique_and_kinds_known():
    J, P = chain(3)
    with pytest.raises(RigError, match="both named"):
        Skeleton(J, P, names=["a", "b", "a"])
    with pytest.raises(RigError, match="kind"):
        Skeleton(J, P, kinds=["root", "bone", "child"])


def test_rejected_assignment_keeps_old_value():
    J, P = chain(4)
    s = Skeleton(J, P)
    bad = J.copy()
    bad[2] = bad[1]
    with pytest.raises(RigError):
        s.J = bad
    np.testing.assert_array_equal(s.J, J)
    with pytest.raises(RigError):
        s.P = np.array([1, 2, 3, 0])
    np.testing.assert_array_equal(s.P, P)
    with pytest.raises(traitlets.TraitError):  # RigError is a TraitError too, for rollback
        s.names = ["x"] * 4


def test_set_rig_changes_size_atomically():
    J, P = chain(4)
    s = Skeleton(J, P)
    J5, P5 = chain(5)
    s.set_rig(J5, P5)
    assert s.k == 5 and len(s.names) == 5 and len(s.kinds) == 5
    with pytest.raises(RigError):
        s.set_rig(J5, np.array([1, 0, 1, 2, 3]))
    assert s.k == 5 and s.P.tolist() == P5.tolist()


def test_unknown_name():
    J, P = chain(3)
    with pytest.raises(RigError, match="Known joints"):
        Skeleton(J, P).index("elbow")


def test_pose_identity_and_normalisation():
    p = Pose.identity(3)
    assert p.is_identity()
    q = Pose(rotations=np.array([[0, 0, 0, 2.0], [0, 0, 1, 1.0]]))
    np.testing.assert_allclose(np.linalg.norm(q.rotations, axis=1), 1.0)
    assert not q.is_identity()
    with pytest.raises(RigError, match="zero quaternion"):
        Pose(rotations=np.zeros((2, 4)))
