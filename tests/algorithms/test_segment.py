"""MagicToon segmentation (Sec. 4.1, Fig. 3/4) on procedural drawings."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage as ndi
from skimage.draw import disk, rectangle

from creator_nb.algorithms.photo import masks as M
from creator_nb.algorithms.photo import segment as S
from creator_nb.algorithms.photo.merge import merge_regions
from creator_nb.algorithms.photo.outline import skeleton_ends
from creator_nb.algorithms.photo.regions import enlarge_loop, loop_area, region_loops, regions_on_path
from creator_nb.pipelines.photo.drawing import synthetic_drawing


def _iou(a, b):
    return (a & b).sum() / max((a | b).sum(), 1)


def _truth_regions(truth, min_px=500):
    lab, n = ndi.label(truth > 0)
    return [lab == i for i in range(1, n + 1) if (lab == i).sum() >= min_px]


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 6), st.floats(0.02, 0.98))
def test_square_morphology_is_binary_morphology(seed, r, p):
    # the separable max/min filters are binary dilation / erosion by a square (outside = paper)
    a = np.random.default_rng(seed).random((37, 41)) < p
    k = np.ones((2 * r + 1, 2 * r + 1), bool)
    assert (M.dilate(a, r) == ndi.binary_dilation(a, k)).all()
    assert (M.erode(a, r) == ndi.binary_erosion(a, k, border_value=0)).all()
    assert (M.close(a, r) == M.erode(M.dilate(np.pad(a, r + 1), r), r)[r + 1:-r - 1, r + 1:-r - 1]).all()


@pytest.mark.parametrize("w", [3, 5, 8, 13])
def test_outline_width_counts_thinning_iterations(w):
    img = np.zeros((120, 140), bool)
    img[30:30 + w, 10:130] = True
    img[10:110, 60:60 + w] = True
    a = S.outline_width(img, method="thinning")
    b = S.outline_width(img, method="distance")
    assert abs(a - b) <= 1
    assert abs(a - w) <= 1                        # one layer per iteration: the count is the width
    assert S.outline_width(np.ones((200, 200), bool), max_iterations=20) == 20   # the paper's cap


@pytest.mark.parametrize("style", ["colour", "ink-colour", "pencil"])
def test_regions_match_the_drawn_shapes(style):
    rgb, truth = synthetic_drawing(3, style=style)
    seg = S.segment(rgb)
    assert seg.mode == ("darkness" if style == "pencil" else "saturation")
    for t in _truth_regions(truth):
        best = max(_iou(t, m) for m in seg.masks)
        assert best > 0.85
    # every map of Fig. 3 a-d is there, at the picture's size
    for name, m in seg.maps().items():
        assert m.shape == rgb.shape[:2], name


def test_per_region_close_removes_internal_lines():
    rgb, truth = synthetic_drawing(0)
    body = max(_truth_regions(truth), key=lambda m: m.sum())
    with_close = S.segment(rgb)
    without = S.segment(rgb, close_regions=False)
    a = max(with_close.masks, key=lambda m: _iou(m, body))
    b = max(without.masks, key=lambda m: _iou(m, body))
    assert a.sum() > b.sum() + 200            # the dangling line's pixels were claimed (Fig. 4)
    assert (a & with_close.background).sum() == 0


def test_blank_page_and_low_contrast_fail_clearly():
    rng = np.random.default_rng(0)
    blank = np.clip(rng.normal(240, 2, (600, 450, 3)), 0, 255).astype(np.uint8)
    with pytest.raises(S.SegmentationFailure, match="No outline"):
        S.segment(blank)


def test_open_outline_reports_where_the_gap_is():
    img = np.full((600, 600, 3), 245, np.uint8)
    rr, cc = disk((300, 300), 200)
    ring = np.zeros((600, 600), bool)
    ring[rr, cc] = True
    rr, cc = disk((300, 300), 192)
    ring[rr, cc] = False
    ring[280:320, 480:520] = False            # a 40-px gap on the right
    img[ring] = 20
    with pytest.raises(S.SegmentationFailure, match="not closed") as e:
        S.segment(img)
    x, y = e.value.where
    assert abs(x - 496) < 30 and abs(y - 300) < 30


def test_small_gaps_are_bridged():
    rgb, truth = synthetic_drawing(1, gap=5)
    seg = S.segment(rgb)
    assert seg.bridge > 0 and seg.gaps
    body = max(_truth_regions(truth), key=lambda m: m.sum())
    assert max(_iou(body, m) for m in seg.masks) > 0.85


def test_merge_makes_one_region_over_the_shared_line():
    outline = np.zeros((200, 300), bool)
    outline[rectangle((40, 40), (160, 260))] = True
    outline[rectangle((46, 46), (154, 254))] = False
    outline[46:155, 148:153] = True               # the line between two halves
    fill, bg, regions, small = S.fill_regions(outline, 50)
    assert len(regions) == 2
    mm = merge_regions(regions, outline, S.outline_width(outline))
    assert mm.region[100, 150]                    # the separating line is gone (Fig. 3h)
    assert mm.region[regions[0]].all() and mm.region[regions[1]].all()
    assert not mm.region[20, 20]
    assert mm.combined.sum() >= mm.region.sum() - outline.sum()


def test_region_loops_and_path_picking():
    m = np.zeros((100, 100), bool)
    m[rectangle((20, 20), (80, 80))] = True
    m[45:55, 45:55] = False
    outer, holes = region_loops(m, holes=True, min_hole_area=20)
    assert abs(abs(loop_area(outer)) - 61 * 61) < 130 and len(holes) == 1
    assert region_loops(m)[1] == []
    big = enlarge_loop(outer, 1.08)
    assert abs(loop_area(big)) == pytest.approx(1.08 ** 2 * abs(loop_area(outer)), rel=1e-6)
    lab = np.zeros((10, 30), np.int32)
    lab[:, 0:10], lab[:, 10:20], lab[:, 20:30] = 3, 1, 2
    assert regions_on_path(lab, [(25, 5), (2, 5)]) == [2, 1, 3]


def test_gap_ends_are_skeleton_ends():
    line = np.zeros((60, 80), bool)
    line[30:33, 10:70] = True
    P = skeleton_ends(line)
    assert len(P) == 2 and sorted(P[:, 0].round()) == [pytest.approx(10, abs=2), pytest.approx(69, abs=2)]


def test_segmentation_boxes_are_the_masks_bounding_boxes():
    seg = S.segment(synthetic_drawing(0)[0])
    for m, box in zip(seg.masks, seg.boxes):
        ys, xs = np.nonzero(m)
        assert box == (slice(ys.min(), ys.max() + 1), slice(xs.min(), xs.max() + 1))


