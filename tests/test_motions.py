import numpy as np
import pytest

from creator_nb.algorithms.rig.skinning import forward_kinematics
from creator_nb.errors import AnimationError
from creator_nb.pipelines.animate.motions import MOTIONS, builtin_motion, default_human
from creator_nb.model.skeleton import Skeleton


def joints_at(skel, clip, t):
    pose = clip.sample(t)
    R, tr = forward_kinematics(skel.J, skel.P, pose.rotations, pose.root_translation)
    return np.einsum("kab,kb->ka", R, skel.J) + tr


@pytest.mark.parametrize("name", list(MOTIONS))
def test_builtin_motions_loop_and_keep_lengths(name):
    skel = default_human()
    clip = builtin_motion(name, skel)
    assert clip.loop and clip.n_keys > 10 and clip.joint_names == skel.names
    X0, X1 = joints_at(skel, clip, 0.0), joints_at(skel, clip, clip.end_time - 1e-9)
    assert np.allclose(X0, X1, atol=1e-3 * np.ptp(skel.J[:, 1]))           # seamless loop
    b = skel.bones()
    rest = np.linalg.norm(skel.J[b[:, 1]] - skel.J[b[:, 0]], axis=1)
    moved = 0.0
    for t in np.linspace(0, clip.end_time, 9):
        X = joints_at(skel, clip, t)
        assert np.allclose(np.linalg.norm(X[b[:, 1]] - X[b[:, 0]], axis=1), rest)
        moved = max(moved, np.abs(X - skel.J).max())
    assert moved > 0.1 * np.ptp(skel.J[:, 1])


def test_jump_leaves_the_ground_and_run_swings_legs():
    skel = default_human()
    jump = builtin_motion("jump", skel)
    feet = [skel.index("left_foot"), skel.index("right_foot")]
    lowest = min(joints_at(skel, jump, t)[feet, 1].min() for t in np.linspace(0, 1.5, 40))
    highest = max(joints_at(skel, jump, t)[feet, 1].min() for t in np.linspace(0, 1.5, 40))
    assert highest - skel.J[feet, 1].min() > 0.1          # both feet off the ground
    assert lowest < highest
    run = builtin_motion("run", skel)
    z = [joints_at(skel, run, t)[skel.index("left_foot"), 2] for t in np.linspace(0, run.end_time, 20)]
    assert max(z) > 0.1 and min(z) < -0.1                 # the foot goes in front and behind


def test_wave_raises_the_right_hand():
    skel = default_human()
    X = joints_at(skel, builtin_motion("wave", skel), 0.3)
    assert X[skel.index("right_hand"), 1] > X[skel.index("head"), 1] - 0.2


def test_motion_scales_with_the_skeleton():
    small = default_human(1.0)
    big = default_human(4.0)
    a, b = builtin_motion("jump", small), builtin_motion("jump", big)
    assert np.allclose(b.root_translation, 4 * a.root_translation)


def test_unknown_motion_and_unsuitable_skeleton():
    with pytest.raises(AnimationError, match="no built-in motion"):
        builtin_motion("fly")
    tail = Skeleton(np.array([[0, 0, 0], [1, 0, 0.0]]), np.array([-1, 0]), ["a", "b"])
    with pytest.raises(AnimationError, match="human template"):
        builtin_motion("run", tail)
