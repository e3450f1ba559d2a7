"""A hand-made pose (joints dragged in the Rig view) reaches the GLB as the joint nodes' transforms."""
import json
import shutil
import subprocess

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from creator_nb.pipelines.animate.clips import two_endpoint_clip
from creator_nb.io.gltf import export_glb, glb_bytes, pose_glb, read_glb, still_posed_models
from creator_nb.pipelines.animate.motions import builtin_motion
from creator_nb.pipelines.animate.playback import vertices_at
from creator_nb.model.scene import Scene
from creator_nb.model.skeleton import Pose
from tests.io.test_gltf import REPO, numpy_pose, stick_figure, validate


def three_pose(path, animation="-", t=0.0):
    """The vertices three.js (GLTFLoader, CPU skinning under node) draws for a file."""
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed, so three.js cannot pose the file")
    if not (REPO / "node_modules" / "three").is_dir():
        pytest.fail("the npm package three is missing: run `make install` (npm ci)")
    r = subprocess.run([node, str(REPO / "scripts" / "pose_glb_three.mjs"), str(path), animation, str(t)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return np.array(json.loads(r.stdout)["vertices"])


def hand_pose(model, seed=0):
    """A pose as a drag leaves it: some joints turned, the root moved."""
    rng = np.random.default_rng(seed)
    k = model.skeleton.k
    q = Rotation.from_rotvec(rng.normal(scale=0.6, size=(k, 3))).as_quat()
    q[rng.random(k) < 0.3] = [0, 0, 0, 1]                # some joints stay at rest
    return Pose(rotations=q, root_translation=rng.normal(scale=0.2, size=3))


def scene_of(model, clips=()):
    s = Scene()
    s.models = [model]
    s.clips = list(clips)
    return s


def size_of(model):
    return np.ptp(model.V, axis=0).max()


def read_glb_bytes(data, tmp_path, name="x.glb"):
    p = tmp_path / name
    p.write_bytes(data)
    return read_glb(p)


def rest_inverse_binds(doc):
    from creator_nb.io.gltf import _read_accessor
    g = doc["gltf"]
    return _read_accessor(g, doc["blob"], g.skins[0].inverseBindMatrices).reshape(-1, 4, 4).transpose(0, 2, 1)


def test_a_posed_model_without_clips_exports_its_pose(tmp_path):
    m = stick_figure()
    m.pose = hand_pose(m)
    U = m.posed_vertices()
    assert np.abs(U - m.V).max() > 0.05 * size_of(m)     # the pose is visible
    path = export_glb(scene_of(m), tmp_path / "posed.glb")
    report = validate(path)
    assert report["errors"] == 0, report["messages"]
    doc = read_glb(path)
    assert not doc["animations"]
    tol = 1e-5 * size_of(m)
    assert np.abs(pose_glb(doc, None) - U).max() < tol
    assert np.abs(three_pose(path) - U).max() < tol
    # the mesh stays the rest mesh, bound in the rest pose: inverse binds are T(-J)
    assert np.allclose(doc["meshes"][0]["V"], m.V, atol=1e-6)
    ibm = rest_inverse_binds(doc)
    assert np.allclose(ibm[:, :3, :3], np.eye(3)) and np.allclose(ibm[:, :3, 3], -m.skeleton.J, atol=1e-6)
    assert still_posed_models(scene_of(m)) == [m.name]


def test_the_rest_pose_writes_no_node_rotations(tmp_path):
    m = stick_figure()
    doc = read_glb_bytes(glb_bytes(scene_of(m)), tmp_path)
    assert all(n.rotation is None for n in doc["gltf"].nodes)
    assert still_posed_models(scene_of(m)) == []
    m.pose = None
    assert still_posed_models(scene_of(m)) == []
    assert np.allclose(pose_glb(read_glb_bytes(glb_bytes(scene_of(m)), tmp_path), None), m.V, atol=1e-6)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.floats(0.01, 100.0))
def test_any_pose_at_any_size_round_trips(tmp_path_factory, seed, scale):
    m = stick_figure(textured=False)
    m.set_geometry(m.V * scale, m.F, m.UV, m.W)
    m.skeleton = m.skeleton.transformed(scale)
    p = hand_pose(m, seed)
    m.pose = Pose(rotations=p.rotations, root_translation=p.root_translation * scale)
    doc = read_glb_bytes(glb_bytes(scene_of(m)), tmp_path_factory.mktemp("p"))
    assert np.abs(pose_glb(doc, None) - m.posed_vertices()).max() < 1e-5 * size_of(m)


def test_bone_clips_keep_being_animations_and_the_rest_pose_is_bound(tmp_path):
    m = stick_figure()
    m.pose = hand_pose(m)
    run = builtin_motion("run", m.skeleton)
    run.target = m.name
    s = scene_of(m, [run])
    assert still_posed_models(s) == []
    path = export_glb(s, tmp_path / "run.glb")
    assert validate(path)["errors"] == 0
    doc = read_glb(path)
    assert set(doc["animations"]) == {"run"}
    for t in (0.0, 0.3):
        assert np.abs(pose_glb(doc, "run", t) - numpy_pose(m, run, t)).max() < 1e-5 * size_of(m)


def test_a_whole_model_clip_moves_the_posed_model(tmp_path):
    m = stick_figure()
    m.pose = hand_pose(m, seed=3)
    c = two_endpoint_clip([0.5, 0.2, 0], Rotation.from_euler("y", 60, degrees=True).as_quat(), 1.3,
                          duration=1.0, model=m)
    assert not c.n_keys and np.any(c.pivot != 0)
    s = scene_of(m, [c])
    assert still_posed_models(s) == [m.name]
    path = export_glb(s, tmp_path / "move.glb")
    assert validate(path)["errors"] == 0
    doc = read_glb(path)
    tol = 1e-5 * size_of(m)
    for t in (0.0, 0.4, 1.0):
        expect = vertices_at(m, c, min(t, 1.0 - 1e-9))
        assert np.abs(pose_glb(doc, c.name, t) - expect).max() < tol
    assert np.abs(three_pose(path, c.name, 0.4) - vertices_at(m, c, 0.4)).max() < tol
