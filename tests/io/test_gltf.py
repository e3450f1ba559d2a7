import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from creator_nb.algorithms.rig.skinning import forward_kinematics, lbs
from creator_nb.model.clip import Clip
from creator_nb.pipelines.animate.clips import two_endpoint_clip
from creator_nb.errors import CreatorError, ExportError
from creator_nb.io.gltf import export_glb, export_mesh, pose_glb, read_glb
from creator_nb.pipelines.animate.motions import builtin_motion, default_human
from creator_nb.model.scene import Model, Scene
from creator_nb.model.skeleton import Pose

REPO = Path(__file__).resolve().parents[2]
VALIDATOR = REPO / "scripts" / "validate_gltf.js"


def validate(path):
    """Run the Khronos glTF validator; returns its report."""
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed, so the Khronos glTF validator cannot run")
    if not (REPO / "node_modules" / "gltf-validator").is_dir():
        pytest.fail("the npm package gltf-validator is missing: run `make install` (npm install)")
    r = subprocess.run([node, str(VALIDATOR), str(path)], capture_output=True, text=True, timeout=120)
    assert r.returncode in (0, 1), r.stderr
    return json.loads(r.stdout)[0]


def stick_figure(textured=True):
    """A rigged model: a cylinder per bone of the human skeleton, each following its parent joint."""
    sk = default_human()
    parts, owner = [], []
    for p, c in sk.bones():
        cyl = trimesh.creation.cylinder(radius=0.05, segment=[sk.J[p], sk.J[c]], sections=8)
        parts.append(cyl)
        owner.append(np.full(len(cyl.vertices), p))
    mesh = trimesh.util.concatenate(parts)
    V, F = np.asarray(mesh.vertices), np.asarray(mesh.faces, dtype=np.int64)
    owner = np.concatenate(owner)
    # smooth-ish weights: the owner and, near the far end, some of the child's share
    W = np.zeros((len(V), sk.k))
    W[np.arange(len(V)), owner] = 1.0
    rng = np.random.default_rng(0)
    other = rng.integers(0, sk.k, len(V))
    share = rng.uniform(0, 0.4, len(V))
    W[np.arange(len(V)), other] += share
    W /= W.sum(axis=1, keepdims=True)
    m = Model(name="kid")
    UV = (V[:, :2] - V[:, :2].min(0)) / np.ptp(V[:, :2], axis=0)
    m.set_geometry(V, F, UV, W)
    if textured:
        tex = np.zeros((16, 16, 4), np.uint8)
        tex[..., 0] = np.arange(16)[:, None] * 16
        tex[..., 3] = 255
        m.texture = tex
    m.skeleton = sk
    m.pose = Pose.identity(sk)
    return m


@pytest.fixture
def rigged_scene():
    m = stick_figure()
    s = Scene()
    s.models = [m]
    jump = builtin_motion("jump", m.skeleton)
    jump.target = "kid"
    wave = builtin_motion("wave", m.skeleton)
    wave.target = "kid"
    wave.interpolation = "catmull_rom"
    s.clips = [jump, wave]
    return s


def numpy_pose(model, clip, t):
    pose = clip.sample(t)
    R, tr = forward_kinematics(model.skeleton.J, model.skeleton.P, pose.rotations, pose.root_translation)
    return lbs(model.V, model.W, R, tr)


def test_rigged_glb_validates_and_poses_like_numpy_skinning(rigged_scene, tmp_path):
    path = export_glb(rigged_scene, tmp_path / "kid.glb")
    report = validate(path)
    assert report["errors"] == 0, report["messages"]
    doc = read_glb(path)
    model = rigged_scene.models[0]
    assert len(doc["meshes"]) == 1 and set(doc["animations"]) == {"jump", "wave"}
    mesh = doc["meshes"][0]
    assert np.allclose(mesh["V"], model.V, atol=1e-6) and np.array_equal(mesh["F"], model.F)
    assert np.allclose(mesh["UV"], model.UV, atol=1e-6)
    assert np.allclose(mesh["weights"].sum(axis=1), 1, atol=1e-6)
    size = np.ptp(model.V, axis=0).max()
    for name, clip in zip(("jump", "wave"), rigged_scene.clips):
        for t in np.linspace(0, clip.end_time, 7):
            assert np.abs(pose_glb(doc, name, t) - numpy_pose(model, clip, t)).max() < 1e-5 * size
    assert np.allclose(pose_glb(doc, None), model.V, atol=1e-6)


def test_clip_survives_export_and_read_back(rigged_scene, tmp_path):
    path = export_glb(rigged_scene, tmp_path / "kid.glb")
    doc = read_glb(path)
    clip = rigged_scene.clips[0]
    model = rigged_scene.models[0]
    g = doc["gltf"]
    by_node = {g.nodes[n].name: (p, times, vals) for n, p, times, vals in doc["animations"]["jump"]
               if p == "rotation"}
    for j, name in enumerate(model.skeleton.names):
        _, times, vals = by_node[name]
        assert np.allclose(times, clip.times, atol=1e-6)
        assert np.allclose(vals, clip.rotations[:, j], atol=1e-6)
    root = model.skeleton.names[model.skeleton.root]
    trans = [v for n, p, t, v in doc["animations"]["jump"] if p == "translation" and g.nodes[n].name == root][0]
    assert np.allclose(trans - model.skeleton.J[model.skeleton.root], clip.root_translation, atol=1e-6)


def test_two_endpoint_animation_of_an_unrigged_model(tmp_path):
    box = trimesh.creation.box()
    m = Model(name="cloud")
    m.set_geometry(np.asarray(box.vertices), np.asarray(box.faces, dtype=np.int64))
    s = Scene()
    s.models = [m]
    end_rot = Rotation.from_euler("y", 90, degrees=True).as_quat()
    m.set_geometry(m.V + [3, 0, 0], m.F)                        # away from the origin
    c = two_endpoint_clip([2, 1, 0], end_rot, 1.5, duration=2.0, model=m)
    assert np.allclose(c.pivot, [3, 0, 0]) and c.target == "cloud"
    s.clips = [c]
    path = export_glb(s, tmp_path / "cloud.glb")
    assert validate(path)["errors"] == 0
    doc = read_glb(path)
    for t in (0.0, 0.5, 1.0, 2.0):
        pos, rot, sc = c.sample_transform(min(t, 2.0 - 1e-9))
        expect = Rotation.from_quat(rot).apply((m.V - c.pivot) * sc) + c.pivot + pos
        assert np.allclose(pose_glb(doc, c.name, t), expect, atol=1e-5)
        assert np.allclose(c.transform_points(m.V, min(t, 2.0 - 1e-9)), expect)
    # the model turns and grows about its own centre: the centre only moves by the offset
    centre = pose_glb(doc, c.name, 1.0).mean(axis=0)
    assert np.allclose(centre, m.V.mean(axis=0) + [1, 0.5, 0], atol=1e-5)


def test_morph_target_fallback(tmp_path):
    box = trimesh.creation.box()
    m = Model(name="blob")
    m.set_geometry(np.asarray(box.vertices), np.asarray(box.faces, dtype=np.int64))
    s = Scene()
    s.models = [m]
    times = np.array([0.0, 0.5, 1.0])
    U = np.stack([m.V, m.V * [1, 2, 1], m.V * [0.5, 1, 1]])
    path = export_glb(s, tmp_path / "blob.glb", morph={"blob": (times, U)})
    assert validate(path)["errors"] == 0
    doc = read_glb(path)
    name = next(iter(doc["animations"]))
    for t, f in zip(times, U):
        assert np.allclose(pose_glb(doc, name, t), f, atol=1e-6)
    assert np.allclose(pose_glb(doc, name, 0.25), 0.5 * (U[0] + U[1]), atol=1e-6)
    with pytest.raises(ExportError, match="frames"):
        export_glb(s, tmp_path / "bad.glb", morph={"blob": (times, U[:, :3])})


def test_unwritable_place_and_empty_scene(rigged_scene, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ExportError, match="(?i)(could not|cannot) write") as e:
        export_glb(rigged_scene, blocker / "kid.glb")
    assert isinstance(e.value, CreatorError) and e.value.hint
    keep = tmp_path / "old.glb"
    keep.write_bytes(b"old")
    with pytest.raises(ExportError, match="no model"):
        export_glb(Scene(), keep)
    assert keep.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "old.glb"]


def test_clip_that_does_not_fit_the_model(rigged_scene, tmp_path):
    c = Clip(name="alien", target="kid", joint_names=["a", "b"])
    c.set_key(0, np.tile([0, 0, 0, 1.0], (2, 1)))
    rigged_scene.clips = [c]
    with pytest.raises(ExportError, match="Retarget"):
        export_glb(rigged_scene, tmp_path / "x.glb")
    assert not (tmp_path / "x.glb").exists()


@pytest.mark.parametrize("suffix", [".obj", ".ply", ".stl"])
def test_mesh_formats_of_the_current_pose(suffix, tmp_path):
    m = stick_figure(textured=False)
    clip = builtin_motion("run", m.skeleton)
    m.pose = clip.sample(0.2)
    path = export_mesh(m, tmp_path / f"kid{suffix}")
    back = trimesh.load(path, process=False, force="mesh")
    U = m.posed_vertices()
    assert not np.allclose(U, m.V)
    if suffix == ".stl":  # STL stores triangle corners, not shared vertices
        assert np.allclose(np.sort(back.vertices.reshape(-1)), np.sort(U[m.F].reshape(-1)), atol=1e-5)
    else:
        assert np.allclose(back.vertices, U, atol=1e-5)
    with pytest.raises(ExportError, match="cannot write"):
        export_mesh(m, tmp_path / "kid.fbx")


def test_gif_preview_of_a_clip(tmp_path):
    from PIL import Image
    from creator_nb.pipelines.animate.preview import clip_frames, write_gif
    from creator_nb.pipelines.animate.motions import stick_figure
    m = stick_figure(height=1.6)
    s = Scene()
    s.models = [m]
    clip = builtin_motion("wave", m.skeleton)
    s.clips = [clip]
    V0 = m.V.copy()
    frames = clip_frames(s, times=[0.0, 0.25], width=64, height=64)
    assert len(frames) == 2 and frames[0].shape == (64, 64, 4)
    assert np.abs(frames[0].astype(int) - frames[1].astype(int)).max() > 0   # the arm waves
    assert np.array_equal(m.V, V0)                                            # the scene is untouched
    path = write_gif(s, tmp_path / "wave.gif", fps=4, size=48)
    with Image.open(path) as im:
        assert im.is_animated and im.n_frames == int(round(clip.end_time * 4))


def test_three_js_poses_the_glb_as_numpy_skinning_does(tmp_path):
    """three.js (GLTFLoader, AnimationMixer, CPU skinning under node) against numpy LBS."""
    from creator_nb.io.gltf import INFLUENCES
    from creator_nb.pipelines.animate.motions import stick_figure
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed, so three.js cannot pose the file")
    if not (REPO / "node_modules" / "three").is_dir():
        pytest.fail("the npm package three is missing: run `make install` (npm ci)")
    m = stick_figure()
    # the file keeps the four strongest influences per vertex (the GPU path): compare with those
    idx = np.argsort(-m.W, axis=1)[:, :INFLUENCES]
    W4 = np.zeros_like(m.W)
    np.put_along_axis(W4, idx, np.take_along_axis(m.W, idx, 1), 1)
    W4 /= W4.sum(axis=1, keepdims=True)
    m.W = W4
    s = Scene()
    s.models = [m]
    clip = builtin_motion("run", m.skeleton)
    clip.target = m.name
    s.clips = [clip]
    path = export_glb(s, tmp_path / "run.glb")
    for t in (0.0, 0.2, 0.45):
        r = subprocess.run([node, str(REPO / "scripts" / "pose_glb_three.mjs"), str(path), "run", str(t)],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        U = np.array(json.loads(r.stdout)["vertices"])
        assert np.abs(U - numpy_pose(m, clip, t)).max() < 1e-5 * np.ptp(m.V, axis=0).max()
