"""From photo: a sheet with several characters makes models of each, and the status says how many."""
from __future__ import annotations

import datetime
import io
import warnings

import numpy as np
from PIL import Image

from creator_nb.model.scene import Scene
from creator_nb.widgets.photo.panel import PhotoPanel
from tests.algorithms.test_characters import sheet


def _upload(rgb):
    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="PNG")
    return ({"name": "sheet.png", "type": "image/png", "size": buf.tell(), "content": memoryview(buf.getvalue()),
             "last_modified": datetime.datetime.now(datetime.timezone.utc)},)


def test_two_characters_on_the_sheet_become_models_of_both():
    scene = Scene()
    panel = PhotoPanel(scene)
    rgb, truth = sheet(2, 7)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        panel.upload.value = _upload(rgb)            # what the browser's file chooser sends
    assert "2 characters on the sheet" in panel.status.value
    chars = {m.meta["character"] for m in scene.models}
    assert chars == {1, 2} and len(scene.models) == len(panel.result.models)
    # the models of each character come from where that character is drawn
    for t in truth:
        hit = [m.meta["character"] for m, mask in zip(panel.result.models, panel.result.masks)
               if (mask & _working(t, mask.shape)).sum() > 0.5 * mask.sum()]
        assert len(set(hit)) == 1


def test_one_character_says_one():
    scene = Scene()
    panel = PhotoPanel(scene)
    rgb, _ = sheet(1, 3)
    panel.load(rgb)
    assert "1 character," in panel.status.value


def _working(mask, shape):
    rows = (np.arange(shape[0]) * mask.shape[0] / shape[0]).astype(int)
    cols = (np.arange(shape[1]) * mask.shape[1] / shape[1]).astype(int)
    return mask[rows][:, cols]
