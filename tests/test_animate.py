import numpy as np
import pytest

import creator_nb
from creator_nb.errors import AnimationError
from creator_nb.io.gltf import pose_glb, read_glb


def posed(model, clip, t):
    model.pose = clip.sample(t)
    return model.posed_vertices()


def test_char1_photo_to_animated_scene(shared_data, tmp_path):
    char = shared_data / "drawings" / "char1"
    scene = creator_nb.animate_drawing(char / "texture.png", "jump")     # char_cfg.yaml found beside it
    assert len(scene.models) >= 1 and len(scene.clips) == 1
    clip = scene.clips[0]
    for m in scene.models:
        assert m.is_rigged and list(m.skeleton.names) == list(clip.joint_names)
    big = max(scene.models, key=lambda m: m.n_vertices)
    U0, U1 = posed(big, clip, 0.0), posed(big, clip, 0.5)
    assert np.abs(U1 - U0).max() > 0.05 * np.ptp(big.V, axis=0).max()
    path = creator_nb.export_glb(scene, tmp_path / "char1.glb")
    doc = read_glb(path)
    i = [m["name"] for m in doc["meshes"]].index(big.name)
    assert np.abs(pose_glb(doc, clip.name, 0.5, mesh=i) - U1).max() < 1e-4


def test_char1_with_bvh_and_animated_drawings_config(shared_data):
    char = shared_data / "drawings" / "char1"
    scene = creator_nb.animate_drawing(char / "texture.png", shared_data / "bvh" / "jumping_jacks.bvh",
                                       joints=char / "char_cfg.yaml",
                                       joint_map=shared_data / "bvh" / "cmu1_pfp.yaml")
    clip = scene.clips[0]
    assert clip.n_keys == 125 and clip.name == "jumping_jacks"


def test_nine_joints_as_a_dict_and_missing_joints():
    from creator_nb.pipelines.photo.drawing import synthetic_drawing
    img = synthetic_drawing(seed=1)[0]
    h, w = img.shape[:2]
    placed = {"head": (w * 0.5, h * 0.15), "neck": (w * 0.5, h * 0.3), "pelvis": (w * 0.5, h * 0.6),
              "left_shoulder": (w * 0.6, h * 0.32), "right_shoulder": (w * 0.4, h * 0.32),
              "left_hand": (w * 0.75, h * 0.55), "right_hand": (w * 0.25, h * 0.55),
              "left_foot": (w * 0.58, h * 0.92), "right_foot": (w * 0.42, h * 0.92)}
    scene = creator_nb.animate_drawing(img, "wave", joints=placed)
    assert scene.clips[0].name == "wave" and scene.models[0].is_rigged
    with pytest.raises(AnimationError, match="joints"):
        creator_nb.animate_drawing(img, "wave")
    with pytest.raises(AnimationError, match="built-in"):
        creator_nb.animate_drawing(img, "moonwalk", joints=placed)
