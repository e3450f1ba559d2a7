import numpy as np
import pytest
import yaml

from creator_nb.algorithms.rig.skinning import forward_kinematics
from creator_nb.errors import AnimationError, MotionFileError
from creator_nb.io.bvh import read_bvh, write_bvh
from creator_nb.model.motion import Motion
from creator_nb.pipelines.animate.motions import default_human
from creator_nb.pipelines.animate.retarget import bone_map, detect_family, read_retarget_config, retarget
from creator_nb.model.skeleton import Skeleton

CMU_TO_MIXAMO = {"Hips": "Hips", "LeftHip": "LeftUpLeg", "LeftKnee": "LeftLeg", "LeftAnkle": "LeftFoot",
                 "LeftToe": "LeftToeBase", "RightHip": "RightUpLeg", "RightKnee": "RightLeg",
                 "RightAnkle": "RightFoot", "RightToe": "RightToeBase", "lowerback": "Spine",
                 "Chest2": "Spine2", "Chest": "Spine1", "Neck": "Neck", "Head": "Head",
                 "LeftCollar": "LeftShoulder", "LeftShoulder": "LeftArm", "LeftElbow": "LeftForeArm",
                 "LeftWrist": "LeftHand", "RightCollar": "RightShoulder", "RightShoulder": "RightArm",
                 "RightElbow": "RightForeArm", "RightWrist": "RightHand"}


@pytest.fixture
def jacks(shared_data):
    return read_bvh(shared_data / "bvh" / "jumping_jacks.bvh")


def posed_joints(skel, clip, f):
    R, t = forward_kinematics(skel.J, skel.P, clip.rotations[f], clip.root_translation[f])
    return np.einsum("kab,kb->ka", R, skel.J) + t


def limb_angle(X, a, b, c):
    u, v = X[b] - X[a], X[c] - X[b]
    return np.degrees(np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1, 1)))


def check_keeps_bone_lengths(skel, clip):
    rest = np.linalg.norm(skel.J[skel.bones()[:, 1]] - skel.J[skel.bones()[:, 0]], axis=1)
    for f in range(0, clip.n_keys, 7):
        X = posed_joints(skel, clip, f)
        L = np.linalg.norm(X[skel.bones()[:, 1]] - X[skel.bones()[:, 0]], axis=1)
        assert np.allclose(L, rest, rtol=1e-9, atol=1e-12)


def test_jumping_jacks_onto_the_human_template(jacks):
    skel = default_human()
    clip = retarget(jacks, skel)
    assert clip.n_keys == jacks.n_frames and np.isclose(clip.fps, 1 / jacks.frame_time)
    check_keeps_bone_lengths(skel, clip)
    # the elbows and knees bend as the source's do (angles do not depend on the frame)
    Xs = jacks.world_positions()
    idx = skel.index
    for (ta, tb, tc), (sa, sb, sc) in [(("left_shoulder", "left_elbow", "left_hand"),
                                         ("LeftShoulder", "LeftElbow", "LeftWrist")),
                                        (("right_hip", "right_knee", "right_foot"),
                                         ("RightHip", "RightKnee", "RightAnkle"))]:
        for f in range(0, jacks.n_frames, 9):
            X = posed_joints(skel, clip, f)
            assert np.isclose(limb_angle(X, idx(ta), idx(tb), idx(tc)),
                              limb_angle(Xs[f], *(jacks.index(n) for n in (sa, sb, sc))), atol=1e-4)
    # jumping jacks: the hands go above the head at some point and the root moves up and down
    hands_up = [posed_joints(skel, clip, f)[idx("left_hand"), 1] > posed_joints(skel, clip, f)[idx("head"), 1]
                for f in range(jacks.n_frames)]
    assert any(hands_up) and not all(hands_up)
    assert np.ptp(clip.root_translation[:, 1]) > 0.01


def test_mixamo_names_detected_and_retargeted(jacks, tmp_path):
    renamed = Motion([CMU_TO_MIXAMO.get(n, n) for n in jacks.names], jacks.parents, jacks.offsets,
                     jacks.frame_time, jacks.rotations, jacks.root_translation,
                     end_sites=jacks.end_sites)
    path = write_bvh(renamed, tmp_path / "mixamo.bvh", order="XYZ")
    mix = read_bvh(path)
    assert detect_family(jacks.names) == "cmu" and detect_family(mix.names) == "mixamo"
    skel = default_human()
    a, b = retarget(jacks, skel), retarget(mix, skel)
    check_keeps_bone_lengths(skel, b)
    # the same motion under other names and another channel order gives the same limb poses
    for f in (0, 40, 80):
        Xa, Xb = posed_joints(skel, a, f), posed_joints(skel, b, f)
        assert np.isclose(limb_angle(Xa, *(skel.index(n) for n in ("left_hip", "left_knee", "left_foot"))),
                          limb_angle(Xb, *(skel.index(n) for n in ("left_hip", "left_knee", "left_foot"))),
                          atol=1e-3)


def char1_skeleton(shared_data):
    cfg = yaml.safe_load((shared_data / "drawings" / "char1" / "char_cfg.yaml").read_text())
    joints = [j for j in cfg["skeleton"] if j["name"] != "root"]       # root coincides with hip
    names = [j["name"] for j in joints]
    J = np.array([[j["loc"][0], -j["loc"][1], 0.0] for j in joints]) / 300.0
    parent = {None: None, "root": "hip"}
    P = [-1 if j["name"] == "hip" else names.index(parent.get(j["parent"], j["parent"])) for j in joints]
    return Skeleton(J, np.array(P), names)


def test_animated_drawings_rig_with_its_retarget_config(jacks, shared_data):
    skel = char1_skeleton(shared_data)
    cfg = read_retarget_config(shared_data / "bvh" / "cmu1_pfp.yaml")
    assert cfg["left_elbow"] == ("LeftShoulder", "LeftElbow")
    clip = retarget(jacks, skel, shared_data / "bvh" / "cmu1_pfp.yaml")
    check_keeps_bone_lengths(skel, clip)
    # also with the built-in names (hip/torso are aliases of pelvis/chest)
    clip2 = retarget(jacks, skel)
    check_keeps_bone_lengths(skel, clip2)
    X = posed_joints(skel, clip, 0)
    assert np.all(np.isfinite(X))


def test_name_map_for_any_rig(jacks):
    J = np.array([[0, 1, 0], [0.1, 0.5, 0], [0.1, 0, 0], [0, 1.5, 0]], float)
    skel = Skeleton(J, np.array([-1, 0, 1, 0]), ["base", "thigh", "shin", "top"])
    clip = retarget(jacks, skel, {"base": "Hips", "thigh": "LeftKnee", "shin": "LeftAnkle", "top": "Head"})
    check_keeps_bone_lengths(skel, clip)
    with pytest.raises(AnimationError, match="no joint 'Elbow'"):
        retarget(jacks, skel, {"base": "Hips", "thigh": "Elbow"})
    with pytest.raises(AnimationError, match="lacks"):
        retarget(jacks, skel, {"wing": "Hips"})
    with pytest.raises(AnimationError, match="not a known skeleton"):
        bone_map(skel, ["a", "b", "c"])


def test_bad_retarget_config(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("char_joint_bvh_joints_mapping:\n  left_elbow: [LeftShoulder]\n")
    with pytest.raises(MotionFileError, match="not a pair"):
        read_retarget_config(p)
    p.write_text("a: [1, 2\n")
    with pytest.raises(MotionFileError, match="line"):
        read_retarget_config(p)
    p.write_text("!!python/object/apply:os.system ['echo boom']\n")
    with pytest.raises(MotionFileError):
        read_retarget_config(p)
