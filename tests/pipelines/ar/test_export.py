"""The AR GLB carries every clip of the placed models, and its model-viewer page offers each one."""
from __future__ import annotations

import re

import numpy as np
import pytest

from tests.io.test_gltf import validate
from tests.widgets.ar.test_view import make_scene

from creator_nb.io.gltf import read_glb
from creator_nb.pipelines.animate.clips import two_endpoint_clip
from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure
from creator_nb.pipelines.ar.export import WALK_ANIMATION, export_glb, export_model_viewer, find_model_viewer_js
from creator_nb.pipelines.ar.walk import walk_clip
from creator_nb.widgets.ar import ARView


def _four_influences(model):
    """The model's weights cut to the file's top four per vertex."""
    from creator_nb.algorithms.rig.skinning import INFLUENCES, strongest_influences
    J4, W4 = strongest_influences(model.W, INFLUENCES, dtype=np.float32)
    W = np.zeros_like(model.W)
    np.put_along_axis(W, J4, W4.astype(float), axis=1)
    model.W = W / W.sum(axis=1, keepdims=True)


@pytest.fixture
def clips_scene():
    """A rigged figure with three clips (two bone motions and a whole-model move), placed twice."""
    sc = make_scene(depth=False)
    fig = stick_figure(height=1.0, detail=6)
    fig.texture = np.full((2, 2, 4), 200, np.uint8)
    _four_influences(fig)
    sc.set_models([fig])
    clips = [builtin_motion("jump", fig.skeleton, model=fig), builtin_motion("run", fig.skeleton, model=fig),
             two_endpoint_clip((0.5, 0, 0), model=fig, name="slide")]
    for c in clips:
        sc.add_clip(c)
    sc.ar.add(0, fig.V, position=(0.0, 0.0, -3.0))
    sc.ar.add(0, fig.V, position=(0.8, 0.0, -3.5))
    return sc, fig, clips


def _targets(anim):
    return {(node, path) for node, path, _, _ in anim}


def test_every_clip_is_an_animation_setting_all_the_channels_of_the_models_it_moves(clips_scene, tmp_path):
    sc, _, clips = clips_scene
    view = ARView(sc, width=320)
    view.choose_clip("jump", 0)
    path = view.export_glb(tmp_path / "clips.glb")
    report = validate(path)
    assert report["errors"] == 0, report["messages"][:5]
    doc = read_glb(path)
    assert set(doc["animations"]) == {c.name for c in clips}
    # each animation sets the same channels (switching from one to another leaves nothing of the former)
    first = _targets(doc["animations"]["jump"])
    assert all(_targets(a) == first for a in doc["animations"].values())
    # and the bone keys are the clip's own: run's rotations differ from jump's
    def rotations(name):
        return np.concatenate([np.asarray(v, float).ravel() for _, p, _, v in doc["animations"][name] if p == "rotation"])
    a, b = rotations("jump"), rotations("run")
    assert a.shape != b.shape or not np.allclose(a, b)
    assert np.ptp(a) > 0.1 and np.ptp(b) > 0.1          # the joints really turn in both


def test_the_page_offers_each_clip_by_name(clips_scene, tmp_path):
    if find_model_viewer_js() is None:
        pytest.fail("the npm package @google/model-viewer is missing: run `make install` (npm ci)")
    sc, _, clips = clips_scene
    view = ARView(sc, width=320)
    view.choose_clip("run", 1)
    page = view.export_model_viewer(tmp_path / "site")
    assert page is not None, view.status.value
    text = page.read_text()
    options = re.findall(r'<option value="([^"]*)"', text)
    assert set(options) - {""} == {c.name for c in clips}
    assert 'id="animation"' in text and "viewer.animationName = e.target.value" in text
    assert set(read_glb(page.parent / "scene.glb")["animations"]) == {c.name for c in clips}


def test_with_a_walk_the_page_plays_the_walk_and_still_offers_the_clips(clips_scene, tmp_path):
    if find_model_viewer_js() is None:
        pytest.fail("the npm package @google/model-viewer is missing: run `make install` (npm ci)")
    sc, _, clips = clips_scene
    walks = {0: walk_clip(sc.ar, [(80, 215), (140, 205), (200, 215)], duration=2.0)}
    page = export_model_viewer(sc.ar, sc.models, tmp_path / "walk", walks=walks, more_clips=clips)
    text = page.read_text()
    assert f'autoplay animation-name="{WALK_ANIMATION}"' in text
    assert re.search(rf'<option value="{WALK_ANIMATION}" selected>', text)
    assert {c.name for c in clips} <= set(re.findall(r'<option value="([^"]*)"', text))
    report = validate(export_glb(sc.ar, sc.models, tmp_path / "w.glb", walks, more_clips=clips))
    assert report["errors"] == 0, report["messages"][:5]
