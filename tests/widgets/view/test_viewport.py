"""Viewport and CreatorApp through fake front-end events."""
import numpy as np
import pythreejs as p3
import pytest

import creator_nb
from creator_nb.pipelines.sketch.examples import example_strokes
from creator_nb.model.scene import Scene
from creator_nb.widgets import CreatorApp, Viewport
from tests.widgets.sketch.test_canvas import draw, ring


def test_viewport_shows_models_and_updates_in_place():
    scene = Scene()
    view = Viewport(scene)
    assert view.root.children == ()
    model = creator_nb.from_strokes(example_strokes("fish"))
    scene.add_model(model)
    mesh = view.mesh_of(model)
    geo = mesh.geometry
    pos = geo.attributes["position"]
    assert pos.array.dtype == np.float32 and pos.array.shape == model.V.shape
    assert geo.index.array.dtype == np.uint32 and geo.index.array.size == model.F.size
    n = geo.attributes["normal"].array
    assert np.allclose(np.linalg.norm(n, axis=1), 1, atol=1e-5)
    assert isinstance(mesh.material.map, p3.DataTexture)
    # deformation: same geometry object, new arrays
    model.V = model.V * [1.0, 1.2, 1.0]
    assert view.mesh_of(model).geometry is geo and pos is geo.attributes["position"]
    assert np.allclose(pos.array, model.V)
    # toon shading swaps the material
    view.toon.value = True
    assert isinstance(view.mesh_of(model).material, p3.MeshToonMaterial)
    scene.set_models([])
    assert view.root.children == () and view.mesh_of(model) is None


def test_app_draw_then_make_3d_sets_the_viewport_geometry():
    app = CreatorApp()
    draw(app.sketch, ring())
    assert len(app.scene.strokes) == 1
    app.make_button.click()
    (model,) = app.scene.models
    assert model.n_vertices > 500
    mesh = app.viewport.mesh_of(model)
    assert mesh is not None and mesh.geometry.attributes["position"].array.shape == (model.n_vertices, 3)
    assert "Made a model" in app.status and app.progress.layout.visibility == "hidden"


@pytest.mark.parametrize("strokes, words", [
    ([], "nothing drawn"),
    ([[(10, 10)]], "dot"),
    ([[(0, 0), (100, 0), (200, 1), (300, 0)]], "line"),
    ([[(300 + 100 * np.sin(t), 200 + 60 * np.sin(2 * t)) for t in np.linspace(0, 2 * np.pi, 80)]], "crosses itself"),
    ([ring(100, 100, 40), ring(480, 300, 40)], "separate shapes"),
])
def test_app_reports_bad_drawings_and_keeps_them(strokes, words):
    app = CreatorApp()
    for s in strokes:
        draw(app.sketch, s)
    before = list(app.scene.strokes)
    assert app.make_3d() is False
    assert words in app.status
    assert "error" in app.status_line.value
    assert app.scene.strokes == before and app.scene.models == []
    assert not app.make_button.disabled


def test_with_example_and_example_picker():
    app = CreatorApp.with_example("bear", make=True)
    assert len(app.scene.models) == 1
    app.example.value = "fish"
    assert app.example.value == "(example)"
    assert len(app.scene.strokes) == len(example_strokes("fish"))
    app.scene.undo()
    assert len(app.scene.strokes) == len(example_strokes("bear"))


def test_detail_and_shape_options_reach_the_model():
    app = CreatorApp.with_example("star")
    app.detail.value = "coarse (1k)"
    app.inflation.value = "linear"
    app.make_3d()
    m = app.scene.models[0]
    assert m.n_vertices < 1500 and m.meta["options"]["inflation"] == "linear"


def test_app_photo_path_puts_toon_shaded_region_models_in_the_viewport():
    from creator_nb.pipelines.photo.drawing import synthetic_drawing
    app = CreatorApp()
    assert app.inputs.get_title(1) == "From photo"
    out = synthetic_drawing(0)
    image = out[0] if isinstance(out, tuple) else out
    app.photo.load(image)
    if not app.scene.models:          # the panel may wait for "send to scene"
        app.photo.send_to_scene()
    models = app.scene.models
    assert len(models) >= 3
    for m in models:
        assert isinstance(app.viewport.mesh_of(m).material, p3.MeshToonMaterial)
    # the picker shows with the photo tab only
    assert app.region_picker.layout.display == "none"
    app.show_tab("From photo")
    assert app.region_picker.layout.display == "flex"
    # the segmentation lives in the scene, where a second panel sees it too
    from creator_nb.widgets.photo.panel import PhotoPanel
    assert app.scene.drawing is app.photo.result is not None
    assert PhotoPanel(app.scene).result is app.photo.result
    # and sketching again replaces the photo's models
    app.scene.set_strokes(example_strokes("star"))
    app.make_3d()
    assert len(app.scene.models) == 1 and app.scene.drawing is None


def test_an_error_with_a_place_is_circled_on_the_canvas_until_the_next_stroke():
    app = CreatorApp()
    draw(app.sketch, ring()[:20])          # an open arc
    assert app.make_3d() is False and "open" in app.status
    assert app.sketch.marked is not None
    end = app.scene.strokes[0].points[-1]
    assert np.hypot(*(np.array(app.sketch.marked) - end)) < 10
    app.sketch.undo_button.click()         # take the arc back, draw a closed ring
    draw(app.sketch, ring())               # drawing again clears the mark
    assert app.sketch.marked is None
    assert app.make_3d() is True and app.sketch.marked is None


def test_save_and_open_through_the_app(tmp_path):
    import datetime
    app = CreatorApp.with_example("fish", make=True)
    path = tmp_path / "fish.creator.zip"
    app.file_name.value = str(path)
    app.save_button.click()
    assert path.exists() and "Saved" in app.status
    other = CreatorApp()
    draw(other.sketch, ring())
    # the browser sends the chosen file's bytes through the FileUpload widget
    other.open_upload.value = ({"name": "fish.creator.zip", "type": "application/zip", "size": path.stat().st_size,
                                "content": memoryview(path.read_bytes()),
                                "last_modified": datetime.datetime.now(datetime.timezone.utc)},)
    assert "Opened fish.creator.zip" in other.status     # the user's file name, not a temporary one
    assert other.scene.strokes == app.scene.strokes
    assert np.array_equal(other.scene.models[0].V, app.scene.models[0].V)
    assert other.viewport.mesh_of(other.scene.models[0]) is not None
    other.scene.undo()                      # the drawing it replaced comes back
    assert len(other.scene.strokes) == 1
    # a broken file is an error in the status line, and nothing changes
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"nope")
    assert other.open_scene(bad) is False and "not a creator_nb scene" in other.status
    assert len(other.scene.strokes) == 1


@pytest.mark.parametrize("uv", [True, False])
def test_a_model_without_texture_shows_with_a_plain_material(uv):
    """A loaded mesh (no texture, maybe no uv) is drawn in the plain colour; a texture added later shows."""
    from creator_nb.pictures.view_setup import PLAIN_COLOR
    made = creator_nb.from_strokes(example_strokes("fish"))
    model = creator_nb.Model(V=made.V, F=made.F, UV=made.UV if uv else None, name="loaded")
    scene = Scene()
    view = Viewport(scene)
    scene.add_model(model)
    mesh = view.mesh_of(model)
    assert mesh.material.map is None and mesh.material.color == PLAIN_COLOR
    assert ("uv" in mesh.geometry.attributes) == uv
    view.toon.value = True      # toon shading of a plain model: still plain, no texture
    assert isinstance(view.mesh_of(model).material, p3.MeshToonMaterial)
    assert view.mesh_of(model).material.map is None
    view.toon.value = False
    if not uv:
        model.set_geometry(made.V, made.F, made.UV)
    model.texture = made.texture
    mesh = view.mesh_of(model)
    assert isinstance(mesh.material.map, p3.DataTexture) and "uv" in mesh.geometry.attributes


def test_export_glb_writes_the_rig_and_clips_and_offers_a_download(tmp_path, monkeypatch):
    import base64
    import re

    import pygltflib
    from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure
    monkeypatch.chdir(tmp_path)
    empty = CreatorApp()
    assert empty.export_glb() is False and "There is no model to export" in empty.status
    assert not list(tmp_path.iterdir())                 # nothing written
    scene = Scene()
    m = stick_figure()
    scene.set_models([m])
    clip = builtin_motion("wave", m.skeleton)
    clip.target = m.name
    scene.clips = [clip]
    app = CreatorApp(scene)
    app.file_name.value = "figure.creator.zip"
    app.export_button.click()
    out = tmp_path / "figure.glb"
    assert out.exists() and "Exported" in app.status, app.status
    gltf = pygltflib.GLTF2().load(str(out))
    assert len(gltf.skins) == 1 and len(gltf.skins[0].joints) == m.skeleton.k
    assert [a.name for a in gltf.animations] == [clip.name]
    href = re.search(r"href='data:model/gltf-binary;base64,([^']+)'", app.status_line.value)
    assert href and base64.b64decode(href.group(1)) == out.read_bytes()
    assert "base64" not in app.status and "Download it" in app.status   # the plain text has no file in it
