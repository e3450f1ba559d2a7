"""The AR view's drawing: *Use the drawing's photo* finds the sheet in the photo the models were made
from and lays each character over its drawing, at its size, as a group of its own."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from creator_nb.model.drawing import DrawingResult
from creator_nb.model.scene import Model, Scene
from creator_nb.widgets.ar import ARView
from tests.algorithms.test_sheet import render_sheet, sheet_pose


def drawn_sheet(seed):
    """A photo (800 x 600) of a sheet on a table with two characters drawn on it (one of two parts),
    and a drawing made from it at half size: its models where the characters are drawn."""
    rng = np.random.default_rng(seed)
    rgb, corners, _ = render_sheet(sheet_pose(rng.uniform(55, 80), rng.uniform(-20, 20), 0.6), seed=seed)
    centre = corners.mean(axis=0)
    span = np.ptp(corners, axis=0)
    parts = []                                       # (character, centre px, size px) in the photo
    for ch, dx, n in ((1, -0.18, 2), (2, 0.18, 1)):
        c = centre + [dx * span[0], rng.uniform(-0.05, 0.05) * span[1]]
        for k in range(n):
            size = rng.uniform(0.07, 0.12, 2) * span
            parts.append((ch, c + [0, 0.12 * k * span[1]], size))
    models = []
    ppu, origin = 20.0, np.array([200.0, 150.0])    # working pixels (half the photo's) per model unit
    for ch, c, size in parts:
        lo, hi = (c - size / 2).astype(int), (c + size / 2).astype(int)
        rgb[lo[1]:hi[1], lo[0]:hi[0]] = rng.integers(40, 220, 3)
        box = trimesh.creation.box(extents=(size[0] / 2 / ppu, size[1] / 2 / ppu, 0.4))
        V = np.asarray(box.vertices) + [(c[0] / 2 - origin[0]) / ppu, (origin[1] - c[1] / 2) / ppu, 0.0]
        models.append(Model(name=f"character {ch}", V=V, F=np.asarray(box.faces), UV=np.zeros((len(V), 2)),
                            texture=np.full((2, 2, 4), 200, np.uint8), meta={"character": ch}))
    from PIL import Image
    picture = np.asarray(Image.fromarray(rgb).resize((400, 300), Image.BILINEAR))
    sc = Scene()
    sc.set_models(models)
    sc.drawing = DrawingResult(models=models, picture=picture, input_size=[800, 600], scale=0.5,
                               origin_px=origin.tolist(), px_per_unit=ppu, source="sheet.png")
    return sc, parts


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_drawing_s_photo_lays_each_character_over_its_drawing(seed):
    sc, parts = drawn_sheet(seed)
    view = ARView(sc, width=320, upload=True)
    view.drawing_photo_button.click()
    plane = sc.ar.plane
    assert plane is not None and plane.source == "sheet", view.status.value
    assert "over the drawing" in view.status.value
    assert [p.model for p in sc.ar.placements] == [0, 1, 2]
    g = [p.group for p in sc.ar.placements]
    assert g[0] == g[1] != g[2]
    k = plane.photo.shape[1] / 800.0                 # the AR photo is the drawing's, perhaps resized
    for p, (_, c, size) in zip(sc.ar.placements, parts):
        W_ = p.world_vertices(sc.models[p.model].V)
        back = W_[np.argsort(W_[:, 1])[:4]]            # its back, on the sheet
        uv = plane.project(back)[0] / k
        lo, hi = uv.min(0), uv.max(0)
        assert np.allclose((lo + hi) / 2, c, atol=3.0 / k), "over its drawing"
        assert np.allclose(hi - lo, size, rtol=0.1, atol=3.0 / k), "at its size"


def test_without_a_drawing_the_button_says_so():
    sc = Scene()
    view = ARView(sc, width=320, upload=True)
    assert view.use_drawing_photo() is False
    assert "no drawing" in view.status.value and sc.ar is None
