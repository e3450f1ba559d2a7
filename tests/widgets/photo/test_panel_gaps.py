"""From photo: an outline with a gap. The status line says it was closed, or where to close it."""
import datetime
import io
import warnings

from PIL import Image, ImageDraw

from creator_nb.model.scene import Scene
from creator_nb.widgets.photo.panel import PhotoPanel


def _upload(gap_degrees):
    im = Image.new("RGB", (600, 450), (244, 241, 234))
    ImageDraw.Draw(im).arc((150, 80, 450, 380), gap_degrees / 2, 360 - gap_degrees / 2, fill=(28, 27, 30), width=4)
    buf = io.BytesIO()
    im.save(buf, format="PNG")
    return ({"name": "circle.png", "type": "image/png", "size": buf.tell(), "content": memoryview(buf.getvalue()),
             "last_modified": datetime.datetime.now(datetime.timezone.utc)},)


def test_the_status_says_a_gap_was_closed_or_where_to_close_it():
    scene = Scene()
    panel = PhotoPanel(scene)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        panel.upload.value = _upload(8)             # a small gap: closed, one filled model
    assert panel.result is not None and panel.result.kinds == ["region"]
    assert "was closed" in panel.status.value
    kept = panel.result
    panel.upload.value = _upload(40)                # too wide: refused, with where the gap is
    assert "not closed near (4" in panel.status.value and "Close the outline near" in panel.status.value
    assert "#b00020" in panel.status.value          # shown as an error
    assert panel.result is kept                     # the photo before stays
