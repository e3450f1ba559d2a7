"""Exports of models placed in a photo: GLB with instances, PNG, offline model-viewer page."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pygltflib
import pytest
from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "widgets"))
from test_ar_view import make_scene  # noqa: E402

from creator_nb.errors import PhotoARError  # noqa: E402
from creator_nb.io.ar_export import export_model_viewer, export_png, glb_bytes  # noqa: E402


@pytest.fixture
def placed():
    sc = make_scene()
    for u in (100, 160, 220):
        sc.ar.click((u, 200), 0, sc.models[0].V, copy=True)
    sc.ar.update(1, sc.models[0].V, yaw=0.5)
    return sc


def _node_matrix(n):
    M = np.eye(4)
    if n.matrix:
        return np.array(n.matrix).reshape(4, 4).T
    from scipy.spatial.transform import Rotation

    if n.rotation:
        M[:3, :3] = Rotation.from_quat(n.rotation).as_matrix()
    if n.scale:
        M[:3, :3] = M[:3, :3] * np.array(n.scale)
    if n.translation:
        M[:3, 3] = n.translation
    return M


def test_glb_has_one_mesh_and_a_node_per_placement(placed):
    g = pygltflib.GLTF2.load_from_bytes(glb_bytes(placed.ar, placed.models))
    assert len(g.meshes) == 1
    nodes = [n for n in g.nodes if n.mesh is not None]
    assert len(nodes) == 3
    V = placed.models[0].V
    for n, p in zip(nodes, placed.ar.placements):
        assert np.allclose(_node_matrix(n), p.matrix(V), atol=1e-6)
    mat = g.materials[0].pbrMetallicRoughness
    assert mat.metallicFactor == 0.0 and mat.baseColorTexture is not None


def test_png_of_the_view(placed, tmp_path):
    p = export_png(placed.ar, placed.models, tmp_path / "view.png")
    img = np.asarray(Image.open(p))
    assert img.shape == (240, 320, 3)
    assert np.any(img != 100)  # models and shadows drawn over the flat photo


def test_model_viewer_page_is_self_contained(placed, tmp_path):
    js = tmp_path / "model-viewer.min.js"
    js.write_text("/* stand-in for the bundle */")
    page = export_model_viewer(placed.ar, placed.models, tmp_path / "site", model_viewer_js=js)
    text = page.read_text()
    assert 'src="model-viewer.min.js"' in text and 'src="scene.glb"' in text and " ar " in text
    assert "http://" not in text.replace("http.server", "") and "https://" not in text
    for f in ("scene.glb", "model-viewer.min.js", "poster.png"):
        assert (tmp_path / "site" / f).is_file()


def test_errors(placed, tmp_path, monkeypatch):
    monkeypatch.delenv("MODEL_VIEWER_JS", raising=False)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("HOME", str(tmp_path))
    with pytest.raises(PhotoARError, match="model-viewer"):
        export_model_viewer(placed.ar, placed.models, tmp_path / "site")
    placed.ar.placements = []
    with pytest.raises(PhotoARError, match="No model is placed"):
        glb_bytes(placed.ar, placed.models)
