"""drag_joint with the pointer's ray: the dragged joint ends on the ray wherever the ray passes within its reach."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from creator_nb.model.skeleton import Skeleton
from creator_nb.pipelines.rig.posing import drag_joint, joint_positions


def _ray_distance(origin, through, x):
    d = (through - origin) / np.linalg.norm(through - origin)
    w = x - origin
    return float(np.linalg.norm(w - (w @ d) * d))


def _arm(seed):
    """A root with a body bone and a three-bone arm, bones of random lengths and directions."""
    rng = np.random.default_rng(seed)
    J = [np.zeros(3)]
    for _ in range(4):
        J.append(J[-1] + rng.uniform(0.3, 1.0) * _unit(rng.normal(size=3)))
    J.append(J[1] + 0.5 * _unit(rng.normal(size=3)))       # a second child of joint 1 (it branches)
    return Skeleton(np.array(J), [-1, 0, 1, 2, 3, 1])


def _unit(v):
    return v / np.linalg.norm(v)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([3, 4]), st.floats(0.2, 0.8), st.floats(0.1, 0.9))
def test_the_dragged_joint_ends_under_the_pointer(seed, joint, along, reach):
    sk = _arm(seed)
    rng = np.random.default_rng(seed + 1)
    X0 = joint_positions(sk)
    # a point the joint can reach: the last bone (joint 3: one bone turns) or the chain up to the
    # branching joint 1 (joint 4: CCD turns joints 3 and 2)
    if joint == 3:
        goal = X0[2] + np.linalg.norm(X0[3] - X0[2]) * _unit(rng.normal(size=3))
    else:
        lengths = np.linalg.norm(np.diff(X0[2:5], axis=0), axis=1)
        r_min = max(0.0, 2 * lengths.max() - lengths.sum())
        goal = X0[2] + (r_min + reach * (lengths.sum() - r_min)) * _unit(rng.normal(size=3))
    camera = goal + 6.0 * _unit(rng.normal(size=3))
    pointer = camera + along * (goal - camera)       # where the drag plane met the pointer's ray
    pose = drag_joint(sk, None, joint, pointer, ray_origin=camera)
    X = joint_positions(sk, pose)
    assert _ray_distance(camera, pointer, X[joint]) < 1e-3 * np.ptp(sk.J, axis=0).max()
    np.testing.assert_allclose(np.linalg.norm(np.diff(X[:5], axis=0), axis=1),
                               np.linalg.norm(np.diff(X0[:5], axis=0), axis=1), atol=1e-9)


def test_without_the_ray_a_turning_bone_ends_off_it():
    sk = _arm(7)
    X0 = joint_positions(sk)
    goal = X0[2] + np.linalg.norm(X0[3] - X0[2]) * _unit(np.array([0.3, -1.0, 0.2]))
    camera = goal + [0.0, 0.0, 6.0]
    pointer = camera + 0.5 * (goal - camera)
    off = _ray_distance(camera, pointer, joint_positions(sk, drag_joint(sk, None, 3, pointer))[3])
    on = _ray_distance(camera, pointer, joint_positions(sk, drag_joint(sk, None, 3, pointer, ray_origin=camera))[3])
    assert on < 1e-9 and off > 1e-3


def test_a_ray_out_of_reach_brings_the_joint_as_near_as_it_can():
    sk = _arm(11)
    X0 = joint_positions(sk)
    L = np.linalg.norm(X0[3] - X0[2])
    camera = X0[2] + [5.0, 0.0, 0.0]
    pointer = X0[2] + [0.0, 3 * L, 0.0]                # the ray passes 3L x sin from joint 2's place
    X = joint_positions(sk, drag_joint(sk, None, 3, pointer, ray_origin=camera))
    d = _ray_distance(camera, pointer, X0[2])
    np.testing.assert_allclose(_ray_distance(camera, pointer, X[3]), d - L, atol=1e-9)


def test_a_target_or_ray_that_is_not_a_point_is_refused():
    import pytest

    from creator_nb.errors import RigError

    sk = _arm(3)
    X0 = joint_positions(sk)
    for target, origin in [((np.nan, 0.0, 0.0), None), (X0[3], (0.0, np.inf, 6.0))]:
        with pytest.raises(RigError, match="not a point"):
            drag_joint(sk, None, 3, target, ray_origin=origin)
