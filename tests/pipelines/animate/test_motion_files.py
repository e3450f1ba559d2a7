"""Motions from uploads: BVH bytes retargeted with the joint map their names show, retarget files,
the errors that name what is missing, speed, and a four-legged figure driven by a human motion."""
import numpy as np
import pytest

from creator_nb.algorithms.rig.skinning import forward_kinematics
from creator_nb.errors import AnimationError, MotionFileError
from creator_nb.io.bvh import write_bvh
from creator_nb.pipelines.animate.motion_files import (builtin_clip, clip_motion, motion_clip, motion_from_bytes,
                                                       retarget_config_from_bytes, set_speed)
from creator_nb.pipelines.animate.motions import (FOUR_LEGGED_CMU, MOTIONS, builtin_motion, four_legged,
                                                  retarget_yaml, stick_figure)
from creator_nb.pipelines.animate.retarget import FAMILY_LABELS, family_names


@pytest.fixture(scope="module")
def figure():
    return stick_figure(detail=4)


def joints_at(sk, clip, f):
    """(k, 3) posed joint positions at key ``f``."""
    R, t = forward_kinematics(sk.J, sk.P, clip.rotations[f], clip.root_translation[f])
    return np.einsum("kab,kb->ka", R, sk.J) + t


def bvh_bytes(tmp_path, clip, skeleton, family, order="ZYX"):
    path = write_bvh(clip_motion(clip, skeleton, family_names(family)), tmp_path / f"{family}.bvh", order=order)
    return path.read_bytes()


@pytest.mark.parametrize("family", ["cmu", "mixamo", "animated_drawings"])
@pytest.mark.parametrize("move", ["run", "wave"])
def test_a_bvh_upload_is_matched_by_its_names_and_moves_the_rig_as_recorded(tmp_path, figure, family, move):
    made = builtin_motion(move, model=figure)
    data = bvh_bytes(tmp_path, made, figure.skeleton, family)
    result = motion_clip(figure, motion_from_bytes(data, f"{move}.bvh"))
    assert result.joint_map == FAMILY_LABELS[family]
    clip = result.clip
    assert clip.n_keys == made.n_keys and clip.drives(figure)
    sk = figure.skeleton
    size = float(np.ptp(sk.J, axis=0).max())
    # the retargeted limbs point where the recorded ones did (same skeleton: the same joints)
    for f in range(0, made.n_keys, 5):
        a, b = joints_at(sk, made, f), joints_at(sk, clip, f)
        limbs = [sk.index(n) for n in ("left_hand", "right_hand", "left_foot", "right_foot")]
        assert np.abs(a[limbs] - b[limbs]).max() < 0.02 * size


def test_names_that_fit_no_naming_are_refused_naming_the_joints_missing(tmp_path, figure):
    made = builtin_motion("walk", model=figure)
    odd = {n: f"bone{i}" for i, n in enumerate(figure.skeleton.names)}
    path = write_bvh(clip_motion(made, figure.skeleton, odd), tmp_path / "odd.bvh")
    with pytest.raises(AnimationError) as info:
        motion_clip(figure, motion_from_bytes(path.read_bytes(), "odd.bvh"))
    text = info.value.user_message()
    assert "no joint" in text and ("LeftKnee" in text or "left_knee" in text)
    assert "retarget file" in text


def test_a_retarget_file_must_name_the_rigs_joints(figure):
    cfg = retarget_config_from_bytes(retarget_yaml({"left_front_knee": ("LeftHip", "LeftKnee")}).encode(), "x.yaml")
    motion = clip_motion(builtin_motion("walk", model=figure), figure.skeleton, family_names("cmu"))
    with pytest.raises(AnimationError, match="left_front_knee"):
        motion_clip(figure, motion, config=cfg, config_name="x.yaml")


@pytest.mark.parametrize("content", [b"not: [valid", b"char_joint_bvh_joints_mapping: 3",
                                     b"char_joint_bvh_joints_mapping:\n  a: [b]\n"])
def test_bad_retarget_uploads(content):
    with pytest.raises(MotionFileError):
        retarget_config_from_bytes(content, "bad.yaml")


def test_a_broken_bvh_upload_is_a_motion_file_error():
    with pytest.raises(MotionFileError):
        motion_from_bytes(b"HIERARCHY\nROOT Hips\n{\n", "broken.bvh")


def test_four_legged_figure_walks_with_a_retarget_file(tmp_path, figure):
    animal = four_legged(detail=4)
    motion = motion_from_bytes(bvh_bytes(tmp_path, builtin_motion("walk", model=figure), figure.skeleton, "cmu"),
                               "walk.bvh")
    cfg = retarget_config_from_bytes(retarget_yaml(FOUR_LEGGED_CMU).encode(), "four_legs.yaml")
    result = motion_clip(animal, motion, config=cfg, config_name="four_legs.yaml")
    assert result.joint_map == "retarget file four_legs.yaml" and result.driven == len(FOUR_LEGGED_CMU)
    sk, clip = animal.skeleton, result.clip
    X = np.stack([joints_at(sk, clip, f) for f in range(clip.n_keys)])
    size = float(np.ptp(sk.J, axis=0).max())
    # every leg swings; the back stays level (not driven) and the bones keep their lengths
    for paw in ("left_front_paw", "right_front_paw", "left_back_paw", "right_back_paw"):
        assert np.ptp(X[:, sk.index(paw), 2]) > 0.02 * size
    back = X[:, sk.index("torso")] - X[:, sk.index("hip")]
    assert np.abs(back[:, 1] - back[0, 1]).max() < 1e-6 * size + 1e-9
    for c in range(1, sk.k):
        p = sk.P[c]
        assert np.allclose(np.linalg.norm(X[:, c] - X[:, p], axis=1), np.linalg.norm(sk.J[c] - sk.J[p]))


@pytest.mark.parametrize("speed", [0.5, 2.0, 3.0])
@pytest.mark.parametrize("move", list(MOTIONS))
def test_speed_retimes_the_clip(figure, move, speed):
    clip = builtin_clip(figure, move).clip
    ref = clip.copy()
    set_speed(clip, speed)
    assert np.isclose(clip.end_time, ref.end_time / speed) and clip.speed == speed
    for t in np.linspace(0, ref.end_time, 7):
        assert np.allclose(clip.sample(t / speed).rotations, ref.sample(t).rotations, atol=1e-9)
    set_speed(clip, 1.0)
    assert np.allclose(clip.times, ref.times)


def test_speed_must_be_positive(figure):
    clip = builtin_clip(figure, "jump").clip
    for bad in (0, -1, float("nan")):
        with pytest.raises(AnimationError):
            set_speed(clip, bad)


def test_an_upload_too_big_is_refused_before_it_is_parsed(monkeypatch):
    import creator_nb.pipelines.animate.motion_files as mf
    monkeypatch.setattr(mf, "MAX_MOTION_BYTES", 100)
    with pytest.raises(MotionFileError, match="MB"):
        motion_from_bytes(b"HIERARCHY\n" + b" " * 200, "big.bvh")
    with pytest.raises(MotionFileError, match="MB"):
        retarget_config_from_bytes(b"#" * 200, "big.yaml")
