"""The character silhouette and the AnimatedDrawings baseline on the procedural paper photos."""
import numpy as np
import pytest
from scipy import ndimage as ndi

from creator_nb.algorithms.photo import foreground as FG
from creator_nb.algorithms.photo.masks import SegmentationFailure
from creator_nb.io.image import load_drawing
from creator_nb.testsets import paper_photos


def _iou(a, b):
    return (a & b).sum() / max((a | b).sum(), 1)


def _working(p):
    img = load_drawing(p.rgb)
    h, w = img.shape
    rows = (np.arange(h) / img.scale).astype(int).clip(0, p.mask.shape[0] - 1)
    cols = (np.arange(w) / img.scale).astype(int).clip(0, p.mask.shape[1] - 1)
    return img.rgb, p.mask[rows][:, cols]


# measured on this machine (seeds 0 and 1, at the working resolution): 0.93-0.99; the baseline's
# dilated lines make thin drawings its weak spot (stick figure 0.62-0.63, stick limbs 0.67-0.88)
@pytest.mark.parametrize("kind", sorted(paper_photos.KINDS))
def test_character_mask_matches_the_exact_mask(kind):
    for seed in (0, 1):
        rgb, truth = _working(paper_photos.photo(kind, seed))
        mask, ink = FG.character_mask(rgb)
        assert _iou(mask, truth) > 0.9
        assert not (ink & ~mask).any()


def test_baseline_is_the_animated_drawings_recipe():
    rgb, truth = _working(paper_photos.photo("marker-colour", 0))
    base = FG.animated_drawings_mask(rgb)
    assert _iou(base, truth) > 0.9
    # one component, no holes, and grown beyond the lines by the 5x5 dilation
    assert ndi.label(base)[1] == 1 and (ndi.binary_fill_holes(base) == base).all()
    mask, _ = FG.character_mask(rgb)
    assert base.sum() > mask.sum()


def test_open_strokes_keep_their_width():
    # a stick figure is mostly open strokes: the silhouette must not fatten them
    rgb, truth = _working(paper_photos.photo("pencil-stick-figure", 2))
    mask, _ = FG.character_mask(rgb)
    assert 0.8 < mask.sum() / truth.sum() < 1.25


def test_blank_noise_and_blur_fail_clearly():
    rng = np.random.default_rng(0)
    blank = np.clip(rng.normal(240, 2, (600, 800, 3)), 0, 255).astype(np.uint8)
    with pytest.raises(SegmentationFailure, match="No drawing"):
        FG.character_mask(blank)
    with pytest.raises(SegmentationFailure, match="noise"):
        FG.character_mask(rng.integers(0, 256, (600, 800, 3)).astype(np.uint8))
    rgb, _ = _working(paper_photos.photo("pencil-stick-limbs", 0))
    assert FG.blur_ratio(rgb) < FG.BLUR_LIMIT
    blurred = np.clip(ndi.gaussian_filter(rgb.astype(float), (8, 8, 0)), 0, 255).astype(np.uint8)
    with pytest.raises(SegmentationFailure, match="blurred"):
        FG.check_sharp(blurred)
