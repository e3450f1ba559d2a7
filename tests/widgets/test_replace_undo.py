"""From photo and Open mesh replace the scene's models as Make 3D does: clips follow, undo brings back."""
from __future__ import annotations

import numpy as np
import trimesh

from creator_nb.pipelines.animate.clips import two_endpoint_clip
from creator_nb.pipelines.photo.drawing import synthetic_drawing
from creator_nb.pipelines.sketch.examples import example_strokes
from creator_nb.pipelines.animate.motions import builtin_motion
from creator_nb.widgets.app import CreatorApp
from creator_nb.widgets.timeline import KEYING_LENGTH


def _app_with_a_model_and_clips():
    app = CreatorApp()
    app.scene.set_strokes(example_strokes("bear"))
    assert app.make_3d()
    bear = app.scene.models[0]
    slide = two_endpoint_clip([1.0, 0, 0], duration=2.0, model=bear)
    app.scene.clips = [slide]
    return app, bear, slide


def _bar_obj(tmp_path):
    m = trimesh.creation.box(extents=(2.0, 0.4, 0.4)).subdivide()
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in np.asarray(m.vertices, float) + [5.0, 0, 0]]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in m.faces]
    path = tmp_path / "bar.obj"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_photo_in_place_of_the_model_takes_its_clip_out_and_undo_brings_both_back():
    app, bear, slide = _app_with_a_model_and_clips()
    slide.duration = 7.0                       # longer than the timeline's keying span
    app.scene.current_time = 1.0
    assert app.timeline.length == 7.0 and "moves no model" not in app.timeline.markers.value
    strokes = list(app.scene.strokes)
    rgb, _ = synthetic_drawing(0)
    app.photo.load(rgb)
    regions = list(app.scene.models)
    assert len(regions) >= 2 and bear not in regions and app.scene.drawing is not None
    # the clip left with its model: nothing in the scene plays it, nor sets the timeline's length
    assert app.scene.clips == [] and slide.drives(bear)
    assert app.timeline.clip is None and app.timeline.length == KEYING_LENGTH
    assert "moves no model" not in app.timeline.markers.value
    for said in (app.status, app.photo.status.value):
        assert slide.name in said and "Removed 1 clip" in said and "Undo From photo" in said
    assert app.undo_make_button.layout.display is None
    assert app.undo_make_button.description == "Undo From photo"
    app.undo_make_button.click()
    assert app.scene.models == [bear] and app.scene.drawing is None and slide.drives(bear)
    assert app.scene.clips == [slide] and app.timeline.clip is slide and app.timeline.length == 7.0
    assert list(app.scene.strokes) == strokes


def test_placements_in_the_photo_follow_their_models_and_come_back_on_undo(tmp_path):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from tests.widgets.ar.test_view import make_scene

    app, bear, slide = _app_with_a_model_and_clips()
    app.scene.ar = make_scene().ar
    view = app.ar_view
    view.handle_event({"type": "click", "pixel": (160, 200)})
    view.handle_event({"type": "dblclick", "pixel": (80, 190)})
    placed = list(app.scene.ar.placements)
    assert len(placed) == 2 and len(view.instance_meshes()) == 2
    # Open mesh: the bar takes the bear's place, in the photo too
    assert app.anima.open_mesh(str(_bar_obj(tmp_path)))
    bar = app.scene.models[0]
    assert app.scene.ar.placements == placed and all(p.model == 0 for p in placed)
    assert len(view.instance_meshes()[0].geometry.attributes["position"].array) == len(bar.V)
    assert app.undo_make_3d()
    # From photo: several new models, none in the bear's place: its placements leave
    rgb, _ = synthetic_drawing(0)
    app.photo.load(rgb)
    assert app.scene.ar.placements == [] and view.instance_meshes() == []
    assert app.undo_make_3d()
    assert app.scene.ar.placements == placed and [p.model for p in placed] == [0, 0]
    assert len(view.instance_meshes()) == 2
    assert len(view.instance_meshes()[0].geometry.attributes["position"].array) == len(bear.V)


def test_merging_regions_is_undone_step_by_step_and_a_region_clip_follows_the_merge():
    app = CreatorApp()
    rgb, _ = synthetic_drawing(0)
    app.photo.load(rgb)
    first = app.photo.result
    regions = list(app.scene.models)
    spin = two_endpoint_clip([0, 0.5, 0], duration=1.0, model=regions[0])
    app.scene.clips = [spin]
    assert app.photo.merge([1, 2]) is not None
    merged = app.scene.models[0]
    assert len(app.scene.models) == len(regions) - 1 and merged not in regions
    assert spin.drives(merged) and "Kept 1 animation clip" in app.photo.status.value
    # the regions not merged are the same models (renumbered copies keep their id)
    assert [m.meta["uid"] for m in app.scene.models[1:]] == [r.meta["uid"] for r in regions[2:]]
    assert app.undo_make_3d()
    assert app.scene.models == regions and app.scene.drawing is first and spin.drives(regions[0])


def test_opening_a_mesh_keeps_a_whole_model_clip_and_can_be_undone(tmp_path):
    app, bear, slide = _app_with_a_model_and_clips()
    wave = builtin_motion("wave").aim_at(bear)    # bone keys: wait for a rig with these joints
    app.scene.clips = [slide, wave]
    assert app.anima.open_mesh(str(_bar_obj(tmp_path)))
    bar = app.scene.models[0]
    assert app.scene.models == [bar] and slide.drives(bar) and wave.drives(bar) and not wave.animates(bar)
    said = app.anima.status_text
    assert "Opened" in said and "Kept 1 animation clip" in said and "wave" in said and "Undo Open mesh" in said
    assert "Undo Open mesh" in app.status and app.undo_make_button.description == "Undo Open mesh"
    assert app.undo_make_3d()
    assert app.scene.models == [bear] and slide.drives(bear) and wave.drives(bear)
    assert app.undo_make_button.layout.display == "none"


def test_make_3d_undo_is_not_offered_once_a_mesh_took_its_place_and_was_undone(tmp_path):
    app, bear, _ = _app_with_a_model_and_clips()
    app.thickness.value = 0.6
    assert app.make_3d()
    second = app.scene.models[0]
    assert app.anima.open_mesh(str(_bar_obj(tmp_path)))
    assert app.undo_make_3d() and app.scene.models == [second]
    assert app.undo_make_button.description == "Undo Make 3D"
    assert app.undo_make_3d() and app.scene.models == [bear]


def test_make_3d_of_a_smaller_drawing_keeps_the_joints_that_fall_on_it_and_names_the_others():
    from dataclasses import replace

    app = CreatorApp()
    app.scene.set_strokes(example_strokes("bear", parts=False))   # one outline: its rim point falls off
    assert app.make_3d()
    bear = app.scene.models[0]
    panel = app.rig_panel
    app.show_tab("Rig")
    lo, hi = bear.V.min(0), bear.V.max(0)
    centre = (lo + hi) / 2
    inside = [v for v in bear.V if np.linalg.norm(v[:2] - centre[:2]) < 0.15 * np.ptp(bear.V[:, 0])]
    edge = bear.V[np.argmax(bear.V[:, 0])]                 # the right-most point of the outline
    panel.on_model_click(inside[0])
    panel.on_model_click(edge)
    first, second = list(panel.placed)
    assert bear.rig_draft is not None and len(bear.rig_draft.placed) == 2
    # the drawing shrunk towards its centre: the right-most joint no longer falls on the model
    pts = np.vstack([s.points for s in app.scene.strokes])
    c = (pts.min(0) + pts.max(0)) / 2
    app.scene.set_strokes([replace(s, points=c + 0.6 * (np.asarray(s.points) - c)) for s in app.scene.strokes])
    assert app.make_3d()
    new = app.scene.models[0]
    assert list(new.rig_draft.placed) == [first]
    assert "Kept 1 placed joint" in app.status and second.replace("_", " ") in app.status
    assert "Rig tab" in app.status
    assert app.undo_make_3d() and app.scene.models == [bear] and list(bear.rig_draft.placed) == [first, second]


def test_a_repair_keeps_the_clips_and_can_be_undone(tmp_path):
    app = CreatorApp()
    m = trimesh.creation.icosphere(subdivisions=2)
    F = np.asarray(m.faces)[1:]                       # one triangle missing: a hole
    path = tmp_path / "holey.obj"
    path.write_text("\n".join([f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in m.vertices]
                              + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in F]) + "\n")
    assert app.anima.open_mesh(str(path))
    holey = app.scene.models[0]
    slide = two_endpoint_clip([1.0, 0, 0], duration=2.0, model=holey)
    app.scene.clips = [slide]
    assert app.anima.repair()
    fixed = app.scene.models[0]
    assert fixed is not holey and fixed.n_faces == len(F) + 3 and slide.drives(fixed)
    assert "Undo Repair" in app.anima.status_text and app.undo_make_button.description == "Undo Repair"
    assert app.undo_make_3d() and app.scene.models == [holey] and slide.drives(holey)
