"""GLB export of a DeformClip (ANIMA frames): morph targets + a weights channel, checked by the Khronos
validator, by the reader and by three.js against numpy."""
import json
import shutil
import subprocess

import numpy as np
import pytest

from creator_nb.io.gltf import export_glb, pose_glb, read_glb
from creator_nb.model.deform_clip import DeformClip
from creator_nb.model.scene import Scene

from tests.model.test_deform_clip import _ball, _frames
from tests.io.test_gltf import REPO, validate


@pytest.fixture
def scene_file(tmp_path):
    m = _ball()
    s = Scene()
    s.models = [m]
    U = _frames(m)
    clip = DeformClip.from_frames(m, U, fps=24, name="nod")
    s.clips = [clip]
    return export_glb(s, tmp_path / "nod.glb"), m, clip


def test_morph_export_validates_with_no_errors(scene_file):
    path, m, clip = scene_file
    report = validate(path)
    assert report["errors"] == 0, report["messages"][:5]
    doc = read_glb(path)
    assert len(doc["meshes"][0]["targets"]) == clip.n_vertex_frames
    paths = [p for _, p, _, _ in doc["animations"]["nod"]]
    assert paths == ["weights"]
    assert doc["gltf"].animations[0].extras["loop"] is True


def test_reader_poses_the_frames_as_numpy(scene_file):
    path, m, clip = scene_file
    doc = read_glb(path)
    for t in (0.0, 2 / 24, 2.5 / 24, 7.9 / 24):
        np.testing.assert_allclose(pose_glb(doc, "nod", t), clip.vertices_at(t), atol=1e-5)


def test_three_js_plays_the_frames_as_numpy(scene_file):
    node = shutil.which("node")
    if node is None or not (REPO / "node_modules" / "three").is_dir():
        pytest.skip("node or the npm package three is missing, so three.js cannot pose the file")
    path, m, clip = scene_file
    for t in (0.0, 3 / 24, 4.25 / 24, 8 / 24):
        r = subprocess.run([node, str(REPO / "scripts" / "pose_glb_three.mjs"), str(path), "nod", str(t)],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        U = np.array(json.loads(r.stdout)["vertices"])
        assert np.abs(U - clip.vertices_at(min(t, clip.end_time - 1e-9))).max() < 1e-5
