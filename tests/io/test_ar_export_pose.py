"""The AR GLB shows what the photo shows: the pose at the scene's time and the playing clip."""
from __future__ import annotations


import numpy as np
import pytest

from tests.widgets.ar.test_view import make_scene  # noqa: E402

from test_gltf import validate  # noqa: E402

from creator_nb.pipelines.animate.clips import two_endpoint_clip  # noqa: E402
from creator_nb.pipelines.ar.walk import placement_at, walk_clip  # noqa: E402
from creator_nb.errors import PhotoARError  # noqa: E402
from creator_nb.pipelines.ar.export import (  # noqa: E402
    WALK_ANIMATION,
    clip_animation_name,
    export_glb,
    glb_bytes,
)
from creator_nb.algorithms.rig.skinning import INFLUENCES, strongest_influences  # noqa: E402
from creator_nb.io.gltf import pose_glb, read_glb  # noqa: E402
from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure  # noqa: E402
from creator_nb.pipelines.animate.playback import shown_vertices, vertices_at  # noqa: E402


def _four_influences(model):
    """The model's weights cut to the file's top four per vertex (so numpy and the file agree exactly)."""
    J4, W4 = strongest_influences(model.W, INFLUENCES, dtype=np.float32)
    W = np.zeros_like(model.W)
    np.put_along_axis(W, J4, W4.astype(float), axis=1)
    model.W = W / W.sum(axis=1, keepdims=True)


@pytest.fixture
def figure_scene():
    sc = make_scene(depth=False)
    fig = stick_figure(height=1.0, detail=6)
    fig.texture = np.full((2, 2, 4), 200, np.uint8)
    _four_influences(fig)
    sc.set_models([fig])
    sc.ar.add(0, fig.V, position=(0.0, 0.0, -3.0))
    sc.ar.add(0, fig.V, position=(0.8, 0.0, -3.5))
    sc.ar.update(1, fig.V, yaw=0.7)
    return sc, fig


def _world(p, model, U):
    M = p.matrix(model.V)      # placed by its rest shape, as the photo places it
    return U @ M[:3, :3].T + M[:3, 3]


def _size(model):
    return float(np.ptp(model.V, axis=0).max())


def test_a_posed_model_is_written_in_its_pose(figure_scene, tmp_path):
    sc, fig = figure_scene
    fig.pose = builtin_motion("wave", fig.skeleton).sample(0.6)
    assert not np.allclose(fig.posed_vertices(), fig.V)
    path = export_glb(sc.ar, sc.models, tmp_path / "posed.glb")
    report = validate(path)
    assert report["errors"] == 0, report["messages"]
    doc = read_glb(path)
    assert len(doc["gltf"].meshes) == 1 and len(doc["gltf"].skins) == 2   # one mesh, a skeleton per copy
    for k, p in enumerate(sc.ar.placements):
        want = _world(p, fig, fig.posed_vertices())
        assert np.abs(pose_glb(doc, None, 0.0, mesh=k) - want).max() < 1e-5 * _size(fig), k


def test_a_playing_clip_is_a_skinned_animation_beside_the_walk(figure_scene, tmp_path):
    sc, fig = figure_scene
    wave = builtin_motion("wave", fig.skeleton).aim_at(fig)
    sc.clips = [wave]
    sc.current_time = 0.45
    walks = {1: walk_clip(sc.ar, [(150, 200), (230, 205)], duration=2.0)}
    path = export_glb(sc.ar, sc.models, tmp_path / "wave.glb", walks=walks, clip=wave, time=sc.current_time)
    report = validate(path)
    assert report["errors"] == 0, report["messages"]
    doc = read_glb(path)
    assert sorted(doc["animations"]) == sorted([WALK_ANIMATION, clip_animation_name(wave)])
    tol = 1e-5 * _size(fig)
    for k, p in enumerate(sc.ar.placements):   # the still file: the frame the photo shows now
        assert np.abs(pose_glb(doc, None, 0.0, mesh=k) - _world(p, fig, shown_vertices(sc, fig))).max() < tol
    for t in np.linspace(0.0, wave.end_time, 6):
        for k, p in enumerate(sc.ar.placements):
            got = pose_glb(doc, clip_animation_name(wave), t, mesh=k)
            assert np.abs(got - _world(p, fig, vertices_at(fig, wave, t))).max() < 1e-4 * _size(fig), (t, k)
    # a viewer plays one animation: the walk moves the walking copy and plays the clip on both, as
    # the photo's GIF shows them (the clip sampled at its frame rate)
    for t in np.linspace(0.0, walks[1].end_time, 9):
        U = vertices_at(fig, wave, t)
        q = placement_at(sc.ar.placements[1], walks[1], t)
        assert np.abs(pose_glb(doc, WALK_ANIMATION, t, mesh=1) - _world(q, fig, U)).max() < 1e-3 * _size(fig), t
        p = sc.ar.placements[0]
        assert np.abs(pose_glb(doc, WALK_ANIMATION, t, mesh=0) - _world(p, fig, U)).max() < 1e-3 * _size(fig), t


def test_a_whole_model_clip_moves_an_unrigged_model(tmp_path):
    sc = make_scene(depth=False)
    box = sc.models[0]
    sc.ar.add(0, box.V, position=(0.0, 0.0, -3.0))
    slide = two_endpoint_clip([1.0, 0.0, 0.0], duration=2.0, model=box)
    sc.clips = [slide]
    path = export_glb(sc.ar, sc.models, tmp_path / "slide.glb", clip=slide, time=1.0)
    assert validate(path)["errors"] == 0
    doc = read_glb(path)
    p = sc.ar.placements[0]
    assert np.allclose(pose_glb(doc, None, 0.0), _world(p, box, box.V + [0.5, 0, 0]), atol=1e-5)
    for t in (0.0, 0.7, 2.0):
        assert np.allclose(pose_glb(doc, slide.name, t), _world(p, box, vertices_at(box, slide, t)), atol=1e-5)


def test_the_ar_tab_exports_what_it_shows(figure_scene, tmp_path):
    from creator_nb.widgets.ar import ARView

    sc, fig = figure_scene
    wave = builtin_motion("wave", fig.skeleton).aim_at(fig)
    sc.clips = [wave]
    view = ARView(sc, width=320)
    sc.current_time = 0.3
    js = tmp_path / "model-viewer.min.js"
    js.write_text("/* stand-in for the bundle */")
    page = view.export_model_viewer(tmp_path / "site", model_viewer_js=js)
    assert page is not None
    assert f'autoplay animation-name="{clip_animation_name(wave)}"' in page.read_text()
    doc = read_glb(tmp_path / "site" / "scene.glb")
    p = sc.ar.placements[0]
    assert np.abs(pose_glb(doc, None, 0.0, mesh=0) - _world(p, fig, view.shown_vertices(fig))).max() < 1e-5
    # a pose edited by hand is shown (and written) instead of the clip's
    pose = wave.sample(0.9)
    fig.pose = pose
    assert view.export_glb(tmp_path / "edited.glb") is not None
    doc = read_glb(tmp_path / "edited.glb")
    assert np.abs(pose_glb(doc, None, 0.0, mesh=0) - _world(p, fig, fig.posed_vertices())).max() < 1e-5


def test_poses_must_be_one_per_model(figure_scene):
    sc, fig = figure_scene
    with pytest.raises(PhotoARError, match="one pose"):
        glb_bytes(sc.ar, sc.models, poses=[None, None])


def test_three_js_plays_the_clip_and_the_walk_on_the_skinned_copies(figure_scene, tmp_path):
    import json
    import shutil
    import subprocess

    from test_gltf import REPO

    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed, so three.js cannot pose the file")
    if not (REPO / "node_modules" / "three").is_dir():
        pytest.fail("the npm package three is missing: run `make install` (npm ci)")
    sc, fig = figure_scene
    wave = builtin_motion("wave", fig.skeleton).aim_at(fig)
    sc.clips = [wave]
    walks = {1: walk_clip(sc.ar, [(150, 200), (230, 205)], duration=2.0)}
    path = export_glb(sc.ar, sc.models, tmp_path / "wave.glb", walks=walks, clip=wave, time=0.2)
    for name, t, k in ((clip_animation_name(wave), 0.7, 1), (WALK_ANIMATION, 1.3, 1), (WALK_ANIMATION, 0.4, 0)):
        r = subprocess.run([node, str(REPO / "scripts" / "pose_glb_three.mjs"), str(path), name, str(t), str(k)],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        U = np.array(json.loads(r.stdout)["vertices"])
        p = sc.ar.placements[k]
        q = placement_at(p, walks[k], t) if name == WALK_ANIMATION and k in walks else p
        assert np.abs(U - _world(q, fig, vertices_at(fig, wave, t))).max() < 1e-4 * _size(fig), (name, t, k)
