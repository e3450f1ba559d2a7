"""Exports of models placed in a photo: GLB with instances, PNG, offline model-viewer page."""
from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image

from tests.widgets.ar.test_view import make_scene  # noqa: E402

from test_gltf import REPO, validate  # noqa: E402

from creator_nb.model.clip import Clip  # noqa: E402
from creator_nb.pipelines.ar.walk import placement_at, walk_clip  # noqa: E402
from creator_nb.errors import PhotoARError  # noqa: E402
from creator_nb.pipelines.ar import export as ar_export  # noqa: E402
from creator_nb.pipelines.ar.export import (  # noqa: E402
    WALK_ANIMATION,
    export_glb,
    export_model_viewer,
    export_png,
    glb_bytes,
)
from creator_nb.io.gltf import pose_glb, read_glb  # noqa: E402


@pytest.fixture
def placed():
    sc = make_scene()
    for u in (100, 160, 220):
        sc.ar.click((u, 200), 0, sc.models[0].V, copy=True)
    sc.ar.update(1, sc.models[0].V, yaw=0.5)
    return sc


def test_glb_has_one_mesh_and_a_node_per_placement(placed, tmp_path):
    path = export_glb(placed.ar, placed.models, tmp_path / "placed.glb")
    assert validate(path)["errors"] == 0
    doc = read_glb(path)
    g = doc["gltf"]
    assert len(g.meshes) == 1 and len(doc["meshes"]) == 3  # copies are instances of one mesh
    V = placed.models[0].V
    for k, p in enumerate(placed.ar.placements):
        # evaluated by the file's node tree (read_glb / pose_glb), not by the writer's code
        assert np.allclose(pose_glb(doc, None, 0.0, mesh=k), p.world_vertices(V), atol=1e-5)
    mat = g.materials[0].pbrMetallicRoughness
    assert mat.metallicFactor == 0.0 and mat.baseColorTexture is not None
    assert not g.animations  # nothing walks


@pytest.fixture
def walking(placed):
    sc = placed
    clip = walk_clip(sc.ar, [(90, 210), (160, 190), (230, 205)], duration=2.5)
    clip2 = walk_clip(sc.ar, [(230, 220), (120, 215)], duration=1.5)
    return sc, {0: clip, 2: clip2}


def test_walks_are_node_animations_that_validate_and_read_back(walking, tmp_path):
    sc, walks = walking
    path = export_glb(sc.ar, sc.models, tmp_path / "walk.glb", walks=walks)
    report = validate(path)
    assert report["errors"] == 0, report["messages"]
    doc = read_glb(path)
    g = doc["gltf"]
    assert [a.name for a in g.animations] == [WALK_ANIMATION]
    chans = doc["animations"][WALK_ANIMATION]
    names = {node: g.nodes[node].name for node, *_ in chans}
    assert sorted(set(names.values())) == ["placement0", "placement2"]
    for node, kind, times, values in chans:
        clip = walks[int(names[node][len("placement"):])]
        assert np.allclose(times, clip.model_times, atol=1e-6)
        if kind == "translation":
            assert np.allclose(values, clip.model_position, atol=1e-6)
        else:
            assert kind == "rotation"
            assert np.allclose(values, clip.model_rotation, atol=1e-6)
    V = sc.models[0].V
    for t in (0.0, 0.37, 1.2, 2.5, 3.0):
        for k, p in enumerate(sc.ar.placements):
            want = placement_at(p, walks[k], t).world_vertices(V) if k in walks else p.world_vertices(V)
            assert np.allclose(pose_glb(doc, WALK_ANIMATION, t, mesh=k), want, atol=1e-4), (t, k)


def test_three_js_plays_the_walk_as_the_photo_frames_do(walking, tmp_path):
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed, so three.js cannot pose the file")
    if not (REPO / "node_modules" / "three").is_dir():
        pytest.fail("the npm package three is missing: run `make install` (npm ci)")
    sc, walks = walking
    path = export_glb(sc.ar, sc.models, tmp_path / "walk.glb", walks=walks)
    p = sc.ar.placements[0]
    for t in (0.4, 1.9):
        r = subprocess.run([node, str(REPO / "scripts" / "pose_glb_three.mjs"), str(path), WALK_ANIMATION, str(t), "0"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        U = np.array(json.loads(r.stdout)["vertices"])
        assert np.abs(U - placement_at(p, walks[0], t).world_vertices(sc.models[0].V)).max() < 1e-4


def test_walk_errors(walking):
    sc, walks = walking
    with pytest.raises(PhotoARError, match="no placed model 7"):
        glb_bytes(sc.ar, sc.models, {7: walks[0]})
    with pytest.raises(PhotoARError, match="no path keys"):
        glb_bytes(sc.ar, sc.models, {0: Clip(name="empty")})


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
    assert "autoplay" not in text


def test_the_page_plays_the_walk(walking, tmp_path):
    sc, walks = walking
    js = tmp_path / "model-viewer.min.js"
    js.write_text("/* stand-in for the bundle */")
    text = export_model_viewer(sc.ar, sc.models, tmp_path / "site", model_viewer_js=js, walks=walks).read_text()
    assert f'autoplay animation-name="{WALK_ANIMATION}"' in text
    assert read_glb(tmp_path / "site" / "scene.glb")["gltf"].animations[0].name == WALK_ANIMATION


def test_the_npm_bundle_is_found_and_copied(placed, tmp_path, monkeypatch):
    """The pinned npm package (package.json, ``npm ci``) is where the export looks for it."""
    if not (REPO / "node_modules" / "@google" / "model-viewer").is_dir():
        pytest.fail("the npm package @google/model-viewer is missing: run `make install` (npm ci)")
    monkeypatch.delenv("MODEL_VIEWER_JS", raising=False)
    monkeypatch.chdir(tmp_path)
    found = ar_export.find_model_viewer_js()
    assert found is not None and found.samefile(REPO / ar_export._MV_REL)
    export_model_viewer(placed.ar, placed.models, tmp_path / "site")
    assert (tmp_path / "site" / "model-viewer.min.js").read_bytes() == found.read_bytes()


def test_errors(placed, tmp_path, monkeypatch):
    monkeypatch.delenv("MODEL_VIEWER_JS", raising=False)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.setattr(ar_export, "_CHECKOUT", tmp_path)
    with pytest.raises(PhotoARError, match="model-viewer"):
        export_model_viewer(placed.ar, placed.models, tmp_path / "site")
    placed.ar.placements = []
    with pytest.raises(PhotoARError, match="No model is placed"):
        glb_bytes(placed.ar, placed.models)


def test_the_scene_s_walks_go_to_the_glb_and_a_png_at_a_walk_time(placed, tmp_path):
    sc = placed
    walk = walk_clip(sc.ar, [(80, 215), (140, 205), (200, 215)], duration=2.0)
    sc.ar.set_walk(2, walk)
    doc = read_glb(export_glb(sc.ar, sc.models, tmp_path / "scene.glb"))     # walks: the scene's
    chans = doc["animations"][WALK_ANIMATION]
    assert {doc["gltf"].nodes[n].name for n, *_ in chans} == {"placement2"}
    assert WALK_ANIMATION not in read_glb(export_glb(sc.ar, sc.models, tmp_path / "none.glb", walks={}))["animations"]
    standing = np.asarray(Image.open(export_png(sc.ar, sc.models, tmp_path / "a.png", occlusion=False)))
    start = np.asarray(Image.open(export_png(sc.ar, sc.models, tmp_path / "b.png", occlusion=False, walk_time=0.0)))
    looped = np.asarray(Image.open(export_png(sc.ar, sc.models, tmp_path / "c.png", occlusion=False,
                                              walk_time=walk.end_time)))   # looping: back at the start
    assert np.any(standing != start, axis=2).sum() > 50   # the walker stands at its path's start
    assert np.any(start != looped, axis=2).sum() < 0.02 * np.any(standing != start, axis=2).sum() + 5
    from creator_nb.pipelines.ar.walk import walking_at
    moved = walking_at(sc.ar, 0.0)
    assert np.allclose(moved.placements[2].position, placement_at(sc.ar.placements[2], walk, 0.0).position)
    assert moved.placements[0] is sc.ar.placements[0] and moved.plane is sc.ar.plane
