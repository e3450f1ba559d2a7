"""A drawing's characters in the photo: each its own group, laid over the drawing on its sheet."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.plane import PlaneFit
from creator_nb.errors import PhotoARError
from creator_nb.io.rgbd import ARPhoto
from creator_nb.model.drawing import DrawingResult
from creator_nb.model.frame import Frame
from creator_nb.model.placement import LYING, ARPlane, ARScene
from creator_nb.model.scene import Model, Scene
from creator_nb.pipelines.ar.drawing import (character_of, characters, drawing_on_photo, fit_over_drawing,
                                             place_drawing)

W, H = 320, 240
K = cam.intrinsic_matrix(300.0, 300.0, (W - 1) / 2, (H - 1) / 2)


def sheet_scene(pitch_deg=80.0, turn_deg=0.0, seed=0):
    """A camera looking down on a sheet, the photo is the drawing's; two characters (one of two parts)
    drawn at random places on it; their models in the drawing's frame (working pixels at half size)."""
    rng = np.random.default_rng(seed)
    p, t = np.radians(pitch_deg), np.radians(turn_deg)
    ahead = np.array([-np.sin(t), 0.0, -np.cos(t)])
    T = cam.look_at_pose([0, 0.5, 0], np.array([0, 0.5, 0]) + np.cos(p) * ahead - [0, np.sin(p), 0], up=(0, 1, 0))
    hit = 0.5 / np.tan(p) * ahead
    side = np.cross(ahead, [0, 1, 0])
    corners = np.array([hit - 0.15 * ahead - 0.1 * side, hit - 0.15 * ahead + 0.1 * side,
                        hit + 0.15 * ahead + 0.1 * side, hit + 0.15 * ahead - 0.1 * side])
    Ti = np.linalg.inv(T)
    cc = (np.column_stack([corners, np.ones(4)]) @ Ti.T)[:, :3]
    fit = PlaneFit(normal=T[:3, :3].T @ [0, 1, 0], offset=0.5, point=cc.mean(axis=0), corners=cc, area=0.06,
                   source="sheet")
    rgb = np.full((H, W, 3), 235, np.uint8)
    frame = Frame((80.0, 60.0), 20.0)            # working pixels (half the photo's): 20 px per model unit
    boxes = []                                   # (character, centre px in the photo, size px)
    for ch, n_parts in ((1, 2), (2, 1)):
        c = np.array([rng.uniform(70, 130) + 120 * (ch - 1), rng.uniform(90, 150)])
        for k in range(n_parts):
            size = rng.uniform(25, 45, 2)
            boxes.append((ch, c + [0, 30 * k], size))
    models = []
    for ch, c, size in boxes:
        lo, hi = (c - size / 2).astype(int), (c + size / 2).astype(int)
        rgb[lo[1]:hi[1], lo[0]:hi[0]] = rng.integers(30, 200, 3)
        box = trimesh.creation.box(extents=(size[0] / 40, size[1] / 40, 0.3))    # model units (half px / 20)
        V = np.asarray(box.vertices) + [(c[0] / 2 - 80) / 20, (60 - c[1] / 2) / 20, 0.0]
        models.append(Model(name=f"c{ch}", V=V, F=np.asarray(box.faces), UV=np.zeros((len(V), 2)),
                            texture=np.full((2, 2, 4), 200, np.uint8), meta={"character": ch}))
    from PIL import Image
    small = np.asarray(Image.fromarray(rgb).resize((W // 2, H // 2), Image.BILINEAR))
    sc = Scene()
    sc.set_models(models)
    sc.drawing = DrawingResult(models=models, picture=small, input_size=[W, H], scale=0.5,
                               origin_px=list(frame.origin_px), px_per_unit=frame.px_per_unit)
    sc.ar = ARScene(plane=ARPlane.from_fit(ARPhoto(rgb=rgb, K=K), fit))
    return sc, boxes


def test_the_characters_are_the_models_of_one_drawn_character():
    sc, _ = sheet_scene()
    assert characters(sc) == [[0, 1], [2]]
    assert character_of(sc, 1) == [0, 1] and character_of(sc, 2) == [2]


@pytest.mark.parametrize("seed,pitch,turn", [(0, 80, 0), (1, 70, 25), (2, 88, -40)])
def test_each_character_lies_over_its_drawing_at_its_size(seed, pitch, turn):
    sc, boxes = sheet_scene(pitch, turn, seed)
    assert drawing_on_photo(sc)
    groups = place_drawing(sc)
    assert [[p.model for p in g] for g in groups] == [[0, 1], [2]]
    ar = sc.ar
    assert len({p.group for p in ar.placements}) == 2 and all(p.tilt == LYING for p in ar.placements)
    for p, (_, c, size) in zip(ar.placements, boxes):
        V = sc.models[p.model].V
        W_ = p.world_vertices(V)
        back = W_[np.argsort(W_[:, 1])[:4]]            # the model's back, on the sheet
        uv = ar.plane.project(back)[0]
        lo, hi = uv.min(0), uv.max(0)
        assert np.allclose((lo + hi) / 2, c, atol=2.0), "over the drawing"
        assert np.allclose(hi - lo, size, rtol=0.08, atol=2.0), "at its size"
        front = W_[:, 1].max()
        assert front > 0.0 and W_[:, 1].min() == pytest.approx(0.0, abs=1e-9)   # lying on it, front up


def test_a_character_moves_turns_and_walks_as_one_group():
    sc, _ = sheet_scene()
    place_drawing(sc)
    ar = sc.ar
    before = [p.position.copy() for p in ar.placements]
    X = ar.plane.hit((160, 200), on_grid=False)
    ar.plane.grid = ar.plane.grid * 3
    ar.update(1, sc.models[1].V, position=X, yaw=0.3)
    assert np.allclose(ar.placements[0].position, X) and ar.placements[0].yaw == pytest.approx(0.3)
    assert np.allclose(ar.placements[2].position, before[2]), "the other character stays"
    from creator_nb.pipelines.animate.clips import path_clip
    ar.set_walk(0, path_clip(np.array([[0, 0, 0], [0.1, 0, 0.0], [0.2, 0, 0.05]]) + X, duration=1.0))
    assert ar.placements[1].walk is ar.placements[0].walk and ar.placements[2].walk is None
    ar.remove(0)
    assert [p.model for p in ar.placements] == [2]


def test_another_photo_is_not_the_drawing_s():
    sc, _ = sheet_scene()
    sc.ar.plane.photo = np.ascontiguousarray(np.roll(sc.ar.plane.photo, 100, axis=1))
    assert not drawing_on_photo(sc)
    with pytest.raises(PhotoARError, match="not the drawing"):
        fit_over_drawing(sc, [0, 1])
    groups = place_drawing(sc)         # side by side instead
    assert len(groups) == 2 and groups[0][0].group != groups[1][0].group


def test_the_groups_are_kept_in_the_scene_file(tmp_path):
    sc, _ = sheet_scene()
    place_drawing(sc)
    sc.save(tmp_path / "groups.creator.zip")
    back = Scene.load(tmp_path / "groups.creator.zip")
    assert [p.group for p in back.ar.placements] == [p.group for p in sc.ar.placements]
    assert np.allclose([p.scale for p in back.ar.placements], [p.scale for p in sc.ar.placements])
