"""from_drawing / merge: synthetic drawings, the AnimatedDrawings children's drawings, bad input."""
import os
import warnings
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy import ndimage as ndi

from creator_nb.algorithms.photo.character_regions import line_width
from creator_nb.pipelines.photo.drawing import from_drawing, merge, synthetic_drawing
from creator_nb.errors import CreatorError, ImageError, SegmentationError
from creator_nb.testsets import paper_photos

DATA = Path(os.environ.get("CREATOR_NB_SHARED_DATA", Path(__file__).resolve().parents[1] / ".." / "shared" / "data")) / "drawings"


def _iou(a, b):
    return (a & b).sum() / max((a | b).sum(), 1)


@pytest.fixture(scope="module")
def colour():
    rgb, truth = synthetic_drawing(0)
    return rgb, truth, from_drawing(rgb)


def test_models_are_closed_and_cover_the_drawing(colour):
    rgb, truth, r = colour
    assert len(r.models) == len(r.masks) >= 5
    for m in r.models:
        tm = m.to_trimesh()
        assert tm.is_watertight and tm.is_winding_consistent
        assert m.texture.shape[2] == 4 and len(m.UV) == len(m.V)
        assert m.meta["shading"] == "toon"
    filled = ndi.binary_fill_holes(ndi.binary_closing(truth > 0, np.ones((9, 9))))
    assert r.foreground.shape == rgb.shape[:2]
    assert _iou(r.foreground, filled) > 0.85      # the 1.08 enlargement overshoots by design (measured 0.88)
    row = r.table1()
    assert row["regions"] == len(r.models) and row["vertices"] > 1000
    t = r.table2()
    assert t["total"] >= t["segmentation"] + t["triangulation"] + t["inflation"] - 1e-6


def test_foreground_is_in_the_input_frame():
    rgb, truth = synthetic_drawing(0, size=(300, 260))
    r = from_drawing(rgb)
    assert r.image.rgb.shape[0] == 600 and r.foreground.shape == (300, 260)
    # the character as a person sees it: the regions and the 7-px outline around them
    silhouette = ndi.binary_fill_holes(ndi.binary_dilation(truth > 0, np.ones((9, 9))))
    assert _iou(r.foreground, silhouette) > 0.9
    paper = from_drawing(rgb, method="magictoon")    # regions stop at the outline, enlarged by 1.08
    assert _iou(paper.foreground, ndi.binary_fill_holes(ndi.binary_closing(truth > 0, np.ones((5, 5))))) > 0.85


def test_merge_by_drag_path(colour):
    rgb, truth, r = colour
    lab = r.labels
    h, w = lab.shape
    body, belly = lab[int(h * 0.55), int(w * 0.25)], lab[int(h * 0.67), int(w * 0.5)]
    assert body and belly and body != belly
    path = [(w * 0.25, h * 0.55), (w * 0.5, h * 0.67)]
    m = merge(r, path=path)
    assert len(m.models) == len(r.models) - 1
    merged = m.masks[min(body, belly) - 1]
    assert merged[r.masks[body - 1]].all() and merged[r.masks[belly - 1]].all()
    assert m.merge_maps is not None and set("efgh") <= {k[0] for k in m.maps}
    assert m.models[min(body, belly) - 1].to_trimesh().is_watertight
    with pytest.raises(SegmentationError):
        merge(r, path=[(w * 0.25, h * 0.55)])
    with pytest.raises(SegmentationError):
        merge(r, [1, 99])


def test_merge_leaves_the_input_result_unchanged(colour):
    rgb, truth, r = colour
    labels, masks = r.labels.copy(), [m.copy() for m in r.masks]
    models, regions = list(r.models), [m.meta["region"] for m in r.models]
    V = [m.V.copy() for m in r.models]
    m = merge(r, [1, 2])
    assert len(m.models) == len(r.models) - 1
    assert (r.labels == labels).all()
    assert all((a == b).all() for a, b in zip(r.masks, masks)) and len(r.masks) == len(masks)
    assert r.models == models and [x.meta["region"] for x in r.models] == regions
    assert all((x.V == v).all() for x, v in zip(r.models, V))
    assert [x.meta["region"] for x in m.models] == list(range(1, len(m.models) + 1))


def test_merging_regions_that_do_not_touch_keeps_both_pieces(colour):
    rgb, truth, r = colour
    lab = r.labels
    h, w = lab.shape
    ears = lab[int(h * 0.10), int(w * 0.29)], lab[int(h * 0.10), int(w * 0.71)]
    assert ears[0] and ears[1] and ears[0] != ears[1]
    m = merge(r, list(ears))
    merged = m.models[min(ears) - 1]
    tm = merged.to_trimesh()
    assert tm.is_watertight and len(tm.split(only_watertight=False)) == 2   # one model, two pieces
    both = r.masks[ears[0] - 1] | r.masks[ears[1] - 1]
    assert m.masks[min(ears) - 1][both].all()
    assert _iou(m.foreground, r.foreground) > 0.99       # nothing dropped


@pytest.mark.parametrize("regions", [["a"], [1.5, 2], "12", 3, [True, 2], [None]])
def test_merge_rejects_bad_region_lists(colour, regions):
    with pytest.raises(CreatorError, match="regions"):
        merge(colour[2], regions)


@pytest.mark.parametrize("option", [dict(bridge="abc"), dict(bridge=[1, "x"]), dict(min_area=-5),
                                    dict(min_area=float("nan")), dict(mode="fancy"), dict(method="other"),
                                    dict(enlarge=3), dict(thickness=0), dict(density=0), dict(holes="yes"),
                                    dict(height="600"), dict(inflation="cubic"), dict(close_regions=2),
                                    dict(smooth_iterations=-1), dict(progress=5)])
def test_bad_options_name_the_argument(option):
    rgb, _ = synthetic_drawing(0, size=(120, 100))
    with pytest.raises(CreatorError) as e:
        from_drawing(rgb, **option)
    assert next(iter(option)) in str(e.value)


@pytest.mark.parametrize("convert", [lambda a: a.astype(np.float64) / 255.0, lambda a: a.astype(np.float32),
                                     lambda a: a.astype(np.uint16) * 257])
def test_float_and_16_bit_arrays_give_the_same_picture(convert):
    rgb, _ = synthetic_drawing(0)
    a = from_drawing(rgb)
    b = from_drawing(convert(rgb))
    assert np.abs(a.image.rgb.astype(int) - b.image.rgb.astype(int)).max() <= 1
    assert len(a.models) == len(b.models)
    tex = b.models[0].texture
    assert tex[..., :3].mean() > 60                    # not a black texture
    assert _iou(a.foreground, b.foreground) > 0.98


def test_pencil_drawing_uses_darkness():
    rgb, _ = synthetic_drawing(2, style="pencil", noise=0.0)   # no saturation contrast at all
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = from_drawing(rgb, method="magictoon")
    assert r.segmentation.mode == "darkness" and len(r.models) >= 5
    assert any("darkness" in str(x.message) for x in w)


def test_bad_inputs_fail_clearly(tmp_path):
    rng = np.random.default_rng(0)
    blank = np.clip(rng.normal(242, 1.5, (500, 400, 3)), 0, 255).astype(np.uint8)
    with pytest.raises(SegmentationError) as e:
        from_drawing(blank)
    assert e.value.hint
    low = blank.copy()
    low[100:400, 100:300] -= 1                   # a shape one grey level darker
    with pytest.raises(SegmentationError):
        from_drawing(low)
    ring = np.full((600, 600, 3), 245, np.uint8)
    yy, xx = np.mgrid[:600, :600]
    rad = np.hypot(xx - 300, yy - 300)
    ring[(rad < 200) & (rad > 192) & ~((abs(yy - 300) < 20) & (xx > 450))] = 20
    with pytest.raises(SegmentationError, match="not closed near") as e:
        from_drawing(ring, method="magictoon")
    assert abs(e.value.where[0] - 496) < 30
    (tmp_path / "x.png").write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    with pytest.raises(ImageError):
        from_drawing(tmp_path / "x.png")
    with pytest.raises(CreatorError):
        from_drawing(blank, no_such_option=1)
    with pytest.warns(UserWarning, match="was closed"):
        open_ring = from_drawing(ring)              # the default closes the 40-px gap of a 400-px ring
    assert open_ring.kinds == ["region"] and open_ring.models[0].to_trimesh().is_watertight
    assert open_ring.foreground[rad < 190].mean() > 0.99


def _blur(rgb, sigma):
    return np.clip(ndi.gaussian_filter(rgb.astype(float), (sigma, sigma, 0)), 0, 255).astype(np.uint8)


@pytest.mark.parametrize("method", ["character", "magictoon"])
def test_noise_texture_and_blur_say_so(method):
    rng = np.random.default_rng(1)
    noise = rng.integers(0, 256, (600, 800, 3)).astype(np.uint8)
    with pytest.raises(SegmentationError, match="noise") as e:
        from_drawing(noise, method=method)
    assert e.value.hint
    blurred = _blur(paper_photos.photo("ballpen-lines", 0).rgb, 8)
    with pytest.raises(SegmentationError, match="blurred") as e:
        from_drawing(blurred, method=method)
    assert "focus" in e.value.hint


def test_a_photo_of_no_drawing_says_so():
    rng = np.random.default_rng(2)
    x = np.linspace(0, 60, 800)
    wood = np.clip(150 + 40 * np.sin(x)[None, :, None] + rng.normal(0, 8, (600, 800, 3)), 0, 255).astype(np.uint8)
    with pytest.raises(SegmentationError, match="texture") as e:
        from_drawing(wood)
    assert e.value.hint
    smooth = np.clip(128 + 60 * ndi.gaussian_filter(rng.standard_normal((600, 800)), 3), 0, 255).astype(np.uint8)
    with pytest.raises(SegmentationError, match="noise or texture"):
        from_drawing(smooth)


#: What a person expects of the character found in a photo, the same for every kind of drawing:
#: the outline found lies within this share of the picture's height of the character's own (about
#: 9 px of a 600-px photo, the width of a felt pen's line), both ways: nothing of the character lost
#: further than that from what was found (a hole, a dropped limb), nothing added further from it.
FARTHEST = 0.015


def _hausdorff(foreground, mask):
    """How far (in picture heights) the farthest character pixel lies from the foreground (lost), and
    the farthest foreground pixel from the character (added): the two sides of their Hausdorff distance."""
    def farthest(a, b):
        return ndi.distance_transform_edt(~b)[a & ~b].max() / b.shape[0] if (a & ~b).any() else 0.0
    return farthest(mask, foreground), farthest(foreground, mask)


# One sample of every kind, each with a seed of its own (seeds 0-7), so the set differs from the
# benchmark's (python benchmarks/bench_segmentation.py, seeds 0-2).
@pytest.mark.parametrize("seed,kind", list(enumerate(sorted(paper_photos.KINDS))))
def test_foreground_covers_the_whole_character(seed, kind):
    p = paper_photos.photo(kind, seed)
    r = from_drawing(p.jpeg)
    assert r.foreground.shape == p.mask.shape
    lost, added = _hausdorff(r.foreground, p.mask)
    assert lost <= FARTHEST and added <= FARTHEST, (lost, added)
    for m in r.models:
        assert m.to_trimesh().is_watertight


def test_stick_limbs_are_parts_attached_to_the_body():
    p = paper_photos.photo("pencil-stick-limbs", 1)
    r = from_drawing(p.jpeg)
    parts = [i for i, k in enumerate(r.kinds) if k == "part"]
    regions = [i for i, k in enumerate(r.kinds) if k == "region"]
    assert len(parts) >= 4                                    # two arms, two legs (and maybe hair)
    body = np.zeros(r.image.shape, bool)
    for i in regions:
        body |= r.masks[i]
    for i in parts:
        assert (r.masks[i] & body).any()                      # touches / overlaps the body
        m = r.models[i]
        assert m.meta["kind"] == "part" and m.to_trimesh().is_watertight
        # round: the height of the thin part is about its half width (local-radius inflation)
        width = line_width(r.masks[i])                        # the stroke's own width, px
        depth = np.ptp(m.V[:, 2]) * m.meta["px_per_unit"]
        assert 0.4 * width < depth < 2.5 * width


def _char(name):
    folder = DATA / name
    if not (folder / "texture.png").exists():
        pytest.skip(f"shared/data/drawings/{name} is not beside the checkout")
    return folder / "texture.png", np.asarray(Image.open(folder / "mask.png")) > 127


# The same expectations for every drawing with a mask (its mask includes a 2-px dilation of the
# lines). The MagicToon method keeps the regions the lines enclose, so it drops open strokes (char6's
# tail) and stops at thick ink lines (char1's marker is ~12 px wide); what it finds still lies on
# the character (with ``enlarge=1.0``), and with ``cover_outline=True`` it keeps at least as much.
@pytest.mark.data
@pytest.mark.parametrize("name", ["char1", "char6"])
def test_children_drawings_are_found_as_a_person_sees_them(name):
    path, mask = _char(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        n = from_drawing(path)
        r = from_drawing(path, method="magictoon")
        c = from_drawing(path, method="magictoon", cover_outline=True, enlarge=1.0)
    assert n.foreground.shape == mask.shape
    lost, added = _hausdorff(n.foreground, mask)
    assert lost <= FARTHEST and added <= FARTHEST, (lost, added)
    assert _hausdorff(c.foreground, mask)[1] <= FARTHEST    # r enlarges its regions 1.08x, as the paper does
    assert (r.foreground & mask).sum() <= (c.foreground & mask).sum()


@pytest.mark.data
def test_garlic_photo_gives_a_centred_model():
    p = DATA / "garlic.png"
    if not p.exists():
        pytest.skip("shared/data/drawings/garlic.png is not beside the checkout")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = from_drawing(p)
    fg = r.foreground
    assert fg.shape == (4032, 3024)
    assert r.kinds.count("part") >= 4                  # its stick arms and legs are models too
    frac = fg.mean()
    assert 0.03 < frac < 0.4
    ys, xs = np.nonzero(fg)
    assert 0.3 < xs.mean() / fg.shape[1] < 0.7 and 0.3 < ys.mean() / fg.shape[0] < 0.7


def test_a_reopened_photo_scene_can_merge(colour, tmp_path):
    from creator_nb.model.archive import load_scene, save_scene
    from creator_nb.model.scene import Scene
    rgb, truth, r = colour
    scene = Scene()
    scene.set_models(list(r.models))
    scene.drawing = r
    save_scene(scene, tmp_path / "photo.zip")
    back = load_scene(tmp_path / "photo.zip").drawing
    assert type(back).__name__ == "DrawingResult" and back is not r
    assert (back.labels == r.labels).all() and (back.foreground == r.foreground).all()
    assert back.kinds == r.kinds and back.options == r.options and back.image.scale == r.image.scale
    assert [m.name for m in back.models] == [m.name for m in r.models]
    assert all((a.V == b.V).all() and (a.texture == b.texture).all() for a, b in zip(back.models, r.models))
    merged, expected = merge(back, [1, 2]), merge(r, [1, 2])
    assert len(merged.models) == len(expected.models)
    assert all((a == b).all() for a, b in zip(merged.masks, expected.masks))
    assert np.allclose(merged.models[0].V, expected.models[0].V)
    assert merged.maps["c_outline"].shape == rgb.shape[:2]
