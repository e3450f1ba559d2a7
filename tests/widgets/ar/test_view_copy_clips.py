"""MagicToon's copies, each animated on its own: a clip per placed copy, chosen in the AR tab, shown
in the view, kept in the scene file and written by every export."""
from __future__ import annotations

import numpy as np
import pygltflib

from creator_nb.model.scene import Scene
from creator_nb.pipelines.animate.motions import builtin_motion
from creator_nb.pipelines.animate.playback import vertices_at
from creator_nb.widgets.ar import ARView
from tests.widgets.ar.test_view import _posed_scene


def _two_copies_two_clips():
    sc, fig = _posed_scene()
    sc.clips = [builtin_motion("wave", fig.skeleton).aim_at(fig), builtin_motion("jump", fig.skeleton).aim_at(fig)]
    view = ARView(sc, width=320)
    view.handle_event({"type": "dblclick", "pixel": (100, 200), "time": 10.0})   # a copy beside the first
    assert len(sc.ar.placements) == 2 and sc.ar.selected == 1
    return sc, fig, view


def _shape(view, i):
    mesh = view.instance_meshes()[i]
    return mesh, np.asarray(mesh.geometry.attributes["position"].array, float)


def test_the_menu_lists_the_model_s_clips_and_each_copy_plays_its_own():
    sc, fig, view = _two_copies_two_clips()
    values = [v for _, v in view.clip_menu.options]
    assert values[2:] == ["wave", "jump"]
    view.clip_menu.value = "jump"                       # the user's choice for the selected copy
    assert sc.ar.placements[1].clip == "jump" and sc.ar.placements[0].clip is None
    sc.ar.selected = 0
    assert view.clip_menu.value == values[0]            # the menu shows the selected copy's choice
    view.clip_menu.value = "wave"
    assert sc.ar.placements[0].clip == "wave"
    sc.current_time = 0.6
    (m0, V0), (m1, V1) = _shape(view, 0), _shape(view, 1)
    assert m0.geometry is not m1.geometry
    assert np.allclose(V0, vertices_at(fig, sc.clips[0], 0.6), atol=1e-5)
    assert np.allclose(V1, vertices_at(fig, sc.clips[1], 0.6), atol=1e-5)
    assert not np.allclose(V0, V1, atol=1e-3)
    view.clip_menu.value = [v for _, v in view.clip_menu.options][1]   # none: it stands still
    assert sc.ar.placements[0].clip == ""
    assert np.allclose(_shape(view, 0)[1], vertices_at(fig, None, 0.6), atol=1e-5)


def test_a_clip_the_model_does_not_have_is_refused_and_nothing_changes():
    sc, fig, view = _two_copies_two_clips()
    assert view.choose_clip("fly") is None
    assert sc.ar.placements[1].clip is None and "no clip called" in view.status.value


def test_each_copy_s_clip_and_walk_survive_a_save_and_open(tmp_path):
    sc, fig, view = _two_copies_two_clips()
    view.choose_clip("jump")
    view.path_mode.value = True
    for uv in [(100, 200), (140, 190), (180, 185)]:
        view.handle_event({"type": "click", "pixel": uv})
    view.start_walk()
    sc.ar.selected = 0
    view.choose_clip("wave")
    sc.save(tmp_path / "copies.creator.zip")
    back = Scene.load(tmp_path / "copies.creator.zip")
    assert [p.clip for p in back.ar.placements] == ["wave", "jump"]
    assert back.ar.placements[0].walk is None and back.ar.placements[1].walk is not None
    again = ARView(back, width=320)
    back.current_time = 0.6
    assert np.allclose(_shape(again, 0)[1], vertices_at(back.models[0], back.clips[0], 0.6), atol=1e-5)


def test_the_exports_show_each_copy_playing_its_own_clip(tmp_path):
    from PIL import Image
    sc, fig, view = _two_copies_two_clips()
    view.shadows.value = False
    sc.current_time = 0.75
    view.choose_clip("", index=1)
    still = np.asarray(Image.open(view.export_png(tmp_path / "still.png")))
    view.choose_clip("jump", index=1)
    jump = np.asarray(Image.open(view.export_png(tmp_path / "jump.png")))
    diff = np.any(still != jump, axis=2)
    x1 = sc.ar.plane.project(sc.ar.placements[1].position[None])[0][0, 0]
    x0 = sc.ar.plane.project(sc.ar.placements[0].position[None])[0][0, 0]
    cols = np.flatnonzero(diff.any(axis=0))
    assert len(cols) and abs(cols.mean() - x1) < abs(cols.mean() - x0)   # only copy 1 changed
    view.choose_clip("wave", index=0)
    glb = view.export_glb(tmp_path / "copies.glb")
    doc = pygltflib.GLTF2.load(str(glb))
    names = sorted(a.name for a in doc.animations)
    assert {"jump", "wave"} <= set(names)
    # every clip of the model is an animation a viewer can pick, on every copy of it
    for anim in doc.animations:
        nodes = {doc.nodes[c.target.node].name for c in anim.channels}
        which = {n.rsplit("placement ", 1)[1] for n in nodes if "placement " in n}
        assert which == {"0", "1"}
