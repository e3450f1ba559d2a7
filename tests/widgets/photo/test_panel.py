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
