"""The procedural paper-photo test set: fixed seeds, exact masks that match the picture."""
import numpy as np
import pytest
from scipy import ndimage as ndi

from creator_nb.testsets import paper_photos as T


def test_same_seed_same_photo_other_seed_other_photo():
    a, b, c = T.photo("ballpen-lines", 3), T.photo("ballpen-lines", 3), T.photo("ballpen-lines", 4)
    assert a.jpeg == b.jpeg and (a.mask == b.mask).all()
    assert a.jpeg != c.jpeg


@pytest.mark.parametrize("kind", sorted(T.KINDS))
def test_the_drawn_pixels_are_inside_the_mask(kind):
    p = T.photo(kind, 0)
    assert p.rgb.shape[:2] == p.mask.shape and p.rgb.dtype == np.uint8
    assert 0.01 < p.mask.mean() < 0.5
    dark = p.rgb.min(axis=2).astype(float)
    contrast = ndi.uniform_filter(dark, 25) - dark     # darker than the paper around: the lines, not the shadow
    darkest = contrast >= np.percentile(contrast, 99.5)
    assert p.mask[darkest].mean() > 0.9


def test_quickdraw_strokes_render_when_present(shared_data):
    path = shared_data / "strokes" / "angel.json"
    if not path.exists():
        pytest.skip("no Quick, Draw! strokes")
    drawings = T.read_quickdraw(path)
    p = T.quickdraw_photo(drawings[0], 0, tool="ballpen")
    assert p.kind == "quickdraw-ballpen" and p.mask.any()
