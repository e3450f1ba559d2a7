"""PhotoPanel: fake uploads and canvas events, assertions on the scene."""
import datetime
import io

from PIL import Image

from creator_nb.pipelines.photo.drawing import synthetic_drawing
from creator_nb.model.scene import Scene
from creator_nb.widgets.photo.panel import PhotoPanel


def _upload_value(rgb):
    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="PNG")
    data = memoryview(buf.getvalue())
    return (_entry("drawing.png", data),)


def _entry(name, data):
    return {"name": name, "type": "image/png", "size": len(data), "content": data,
            "last_modified": datetime.datetime.now(datetime.timezone.utc)}


def test_upload_drag_merge_and_errors():
    scene = Scene()
    panel = PhotoPanel(scene)
    rgb, _ = synthetic_drawing(0)
    panel.upload.value = _upload_value(rgb)
    assert panel.result is not None and len(scene.models) == len(panel.result.models) >= 5
    n = len(scene.models)
    h, w = panel.result.image.shape
    ev = panel.canvas._handle_frontend_event
    ev(None, {"event": "mouse_down", "x": w * 0.25, "y": h * 0.55}, [])
    ev(None, {"event": "mouse_move", "x": w * 0.4, "y": h * 0.6}, [])
    ev(None, {"event": "mouse_up", "x": w * 0.5, "y": h * 0.67}, [])
    assert len(scene.models) == n - 1 and "Merged" in panel.status.value
    # a click on one region merges nothing and says so
    ev(None, {"event": "mouse_down", "x": w * 0.5, "y": h * 0.3}, [])
    ev(None, {"event": "mouse_up", "x": w * 0.5 + 5, "y": h * 0.3}, [])
    assert len(scene.models) == n - 1 and "at least two" in panel.status.value
    kept = panel.result
    panel.upload.value = (_entry("x.png", memoryview(b"abc")),)
    # a bad upload says so and keeps the photo and regions shown before
    assert panel.result is kept and not panel.send.disabled and "not an image" in panel.status.value


def test_panels_follow_scene_drawing():
    scene = Scene()
    first = PhotoPanel(scene, auto_send=False)
    rgb, _ = synthetic_drawing(0)
    first.load(rgb)
    second = PhotoPanel(scene)               # a second panel on the same scene shows the same photo
    assert second.result is first.result and not second.send.disabled
    assert (second.canvas.width, second.canvas.height) == (first.canvas.width, first.canvas.height)
    scene.drawing = None                     # e.g. Make 3D from the sketch: no stale preview is left
    assert first.send.disabled and second.send.disabled


def test_the_sides_choice_is_the_sketchs_and_goes_into_the_photos_models(tmp_path):
    import numpy as np

    from creator_nb.model.archive import load_scene, save_scene
    from creator_nb.widgets.app import CreatorApp
    from creator_nb.widgets.sides import SIDES_CHOICES

    app = CreatorApp()
    panel = app.photo
    assert list(panel.sides.options) == list(app.sides.options) == list(SIDES_CHOICES)   # one declaration
    scene = panel.scene
    rgb, _ = synthetic_drawing(0)
    panel.upload.value = _upload_value(rgb)
    made = {m.meta["options"]["sides"] for m in scene.models}
    assert made == {"fill"} and panel.result.options["sides"] == "fill"
    fill_textures = [m.texture.copy() for m in scene.models]
    panel.sides.value = "drawing"                     # remakes this photo's models with the new sides
    assert {m.meta["options"]["sides"] for m in scene.models} == {"drawing"}
    assert panel.result.options["sides"] == "drawing"
    assert any(a.shape != b.texture.shape or (a != b.texture).any() for a, b in zip(fill_textures, scene.models))
    panel.sides.value = "outline"
    n = len(scene.models)
    panel.merge([1, 2])                               # a merged region is made with the choice too
    assert len(scene.models) == n - 1 and scene.models[0].meta["options"]["sides"] == "outline"
    # saved and reopened: the scene keeps it, and a panel on the reopened scene shows it
    back = load_scene(save_scene(scene, tmp_path / "photo.creator"))
    assert back.drawing.options["sides"] == "outline"
    assert {m.meta["options"]["sides"] for m in back.models} == {"outline"}
    again = PhotoPanel(back)
    assert again.sides.value == "outline"
    assert np.isfinite(back.models[0].V).all()


def test_one_model_puts_the_regions_as_parts_of_one_model_and_send_brings_them_back():
    import numpy as np

    scene = Scene()
    panel = PhotoPanel(scene)
    assert panel.one_model.disabled
    rgb, _ = synthetic_drawing(1)
    panel.upload.value = _upload_value(rgb)
    regions = list(scene.models)
    assert not panel.one_model.disabled
    panel.one_model.click()
    assert len(scene.models) == 1 and scene.drawing is panel.result
    m = scene.models[0]
    assert sorted(np.unique(m.parts)) == list(range(len(regions)))
    assert m.n_vertices == sum(r.n_vertices for r in regions) and "parts" in panel.status.value
    panel.send.click()                        # the regions again, for merging
    assert [x.name for x in scene.models] == [r.name for r in regions]
