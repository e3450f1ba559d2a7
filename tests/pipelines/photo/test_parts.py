"""A photographed drawing's regions as one character model in parts (generated drawings)."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
from PIL import Image, ImageDraw

import creator_nb
from creator_nb.pipelines.photo.drawing import from_drawing, synthetic_drawing
from creator_nb.pipelines.photo.parts import character_model, character_models

INK, PAPER = (40, 40, 120), (244, 241, 232)


def _ellipse(c, r, a, n=80):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    a = np.radians(a)
    x, y = r[0] * np.cos(t), r[1] * np.sin(t)
    return np.column_stack([c[0] + x * np.cos(a) - y * np.sin(a), c[1] + x * np.sin(a) + y * np.cos(a)])


def arms_over_body(seed):
    """A photo of a figure whose arms are drawn over its body (hiding its outline), and its nine joints."""
    rng = np.random.default_rng(seed)
    cx, cy = 300.0, 260.0
    bw, bh, hr = rng.uniform(75, 105), rng.uniform(100, 125), rng.uniform(42, 55)
    head = (cx, cy - bh - 0.8 * hr)
    placed = {"head": head, "neck": (cx, cy - 0.9 * bh), "pelvis": (cx, cy + 0.7 * bh)}
    legs, arms = [], []
    for side, sgn in (("left", 1.0), ("right", -1.0)):
        sh = np.array([cx + sgn * bw * rng.uniform(0.5, 0.7), cy - 0.6 * bh])
        hand = sh + bh * rng.uniform(1.0, 1.2) * np.array([-sgn * rng.uniform(0.0, 0.2), 1.0])
        c = 0.5 * (sh + hand)
        a = np.degrees(np.arctan2(*(hand - sh)[::-1]))
        arms.append((c, (0.5 * np.linalg.norm(hand - sh) + 14, rng.uniform(16, 22)), a))
        placed[f"{side}_shoulder"] = tuple(sh + 0.12 * (hand - sh))
        placed[f"{side}_hand"] = tuple(hand - 0.12 * (hand - sh))
        top, foot = np.array([cx + sgn * 0.4 * bw, cy + 0.75 * bh]), np.array([cx + sgn * 0.45 * bw, cy + bh + 60])
        legs.append((0.5 * (top + foot), (0.5 * np.linalg.norm(foot - top) + 10, 20), 90.0))
        placed[f"{side}_foot"] = tuple(foot - [0, 6])
    img = Image.new("RGB", (600, 600), PAPER)
    draw = ImageDraw.Draw(img)
    for c, r, a in legs + [((cx, cy), (bw, bh), 0.0), (head, (hr, hr), 0.0)] + arms:
        draw.polygon([tuple(p) for p in _ellipse(c, r, a).tolist()], fill=PAPER, outline=INK, width=5)
    return np.asarray(img), placed, arms


def test_the_regions_become_the_parts_of_one_model_that_looks_the_same():
    from creator_nb.pictures.render import render_models

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = from_drawing(synthetic_drawing(seed=2)[0])
    model = character_model(result)
    assert model.n_vertices == sum(m.n_vertices for m in result.models)
    assert model.n_faces == sum(m.n_faces for m in result.models)
    regions = model.meta["regions"]
    assert sorted(r["part"] for r in regions) == list(range(len(result.models)))
    body = next(r for r in regions if r["part"] == 0)
    assert result.masks[body["region"] - 1].sum() == max(m.sum() for m in result.masks)
    for r in regions:
        assert (model.parts[r["start"]:r["stop"]] == r["part"]).all()
        assert r["part"] == 0 or model.part_sides[str(r["part"])] in ("front", "back")
    a = render_models(result.models, width=160, height=160).astype(float)
    b = render_models([model], width=160, height=160).astype(float)
    assert np.abs(a - b).mean() < 0.5          # the same meshes and texels, one texture
    assert [m.meta["character"] for m in character_models(result)] == [1]


@pytest.mark.parametrize("seed", [1, 2, 4])
def test_an_arm_drawn_over_the_body_keeps_its_weights_and_the_body_its_own(seed):
    img, placed, arms = arms_over_body(seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = creator_nb.animate_drawing(img, "wave", joints=placed)
    assert len(scene.models) == 1 and len(scene.drawing.models) > 1    # one character; its regions kept
    m = scene.models[0]
    names = list(m.skeleton.names)
    arm_j = [j for j, n in enumerate(names) if any(w in n for w in ("shoulder", "elbow", "hand"))
             and ("left" in n or "right" in n)]
    trunk_j = [j for j, n in enumerate(names) if not ("left" in n or "right" in n) and n != "chest"]
    px = scene.drawing.frame.to_pixels(m.V)[:, :2]
    in_arm = np.zeros(len(px), bool)
    for c, r, a in arms:                           # well inside an arm's outline
        t = np.radians(a)
        d = px - c
        u, v = d @ [np.cos(t), np.sin(t)], d @ [-np.sin(t), np.cos(t)]
        in_arm |= (u / (r[0] * 0.75)) ** 2 + (v / (r[1] * 0.6)) ** 2 < 1
    body = m.parts == 0
    in_arm &= ~body                                # the arms' own surfaces (the body's runs on under them)
    assert in_arm.sum() > 20 and body.sum() > 100
    assert (m.W[np.ix_(body, arm_j)] <= 1e-9).all()           # the belly under the arms does not follow them
    assert (m.W[np.ix_(in_arm, trunk_j)] <= 0.05).all()       # an arm takes no weight from the spine


def test_the_character_model_is_saved_and_exported(tmp_path):
    from creator_nb.io.gltf import read_glb
    from creator_nb.model.archive import load_scene, save_scene

    img, placed, _ = arms_over_body(3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = creator_nb.animate_drawing(img, "jump", joints=placed)
    m = scene.models[0]
    back = load_scene(save_scene(scene, tmp_path / "photo.creator"))
    n = back.models[0]
    assert (n.parts == m.parts).all() and n.part_sides == m.part_sides
    assert np.allclose(n.W, m.W) and n.texture.shape == m.texture.shape
    assert len(back.drawing.models) == len(scene.drawing.models)
    doc = read_glb(creator_nb.export_glb(scene, tmp_path / "photo.glb"))
    assert [x["name"] for x in doc["meshes"]] == [m.name]


def test_a_speckled_drawing_keeps_its_part_numbers_in_range():
    from creator_nb.model.drawing import DrawingResult
    from creator_nb.model.scene import MAX_PARTS, Model
    from creator_nb.pipelines.photo.parts import SPARE_PARTS

    rng = np.random.default_rng(0)
    models, masks = [], []
    for i in range(MAX_PARTS + 10):                   # more regions than parts
        x, y, s = rng.uniform(0, 180), rng.uniform(0, 180), 2 + (30 if i == 0 else rng.uniform(1, 8))
        V = np.array([[x, y, 0], [x + s, y, 0], [x, y + s, 0]], float)
        models.append(Model(name=f"r{i}", V=V, F=np.array([[0, 1, 2]]), UV=np.array([[0, 0], [1, 0], [0, 1.0]]),
                            texture=np.full((2, 2, 4), 200, np.uint8), meta={"region": i + 1}))
        m = np.zeros((200, 200), bool)
        m[int(y):int(y + s), int(x):int(x + s)] = True
        masks.append(m)
    model = character_model(DrawingResult(models=models, masks=masks, options={"name": "specks"}))
    assert model.parts.max() < MAX_PARTS - SPARE_PARTS and model.n_vertices == 3 * len(models)
    assert len(np.unique(model.parts)) == MAX_PARTS - SPARE_PARTS
