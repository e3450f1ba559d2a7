"""Depth holes filled from their neighbourhood before they become an occluder."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage as ndi

from creator_nb.algorithms.camera.holes import fill_depth_holes
from creator_nb.errors import PhotoARError


def scene_depth(seed):
    """A wall at 4 m with 1-3 boxes in front (1-2.5 m), holes punched in the boxes and a missing border."""
    rng = np.random.default_rng(seed)
    h, w = 120, 160
    d = np.full((h, w), 4.0)
    boxes = []
    for _ in range(rng.integers(1, 4)):
        y0, x0 = rng.integers(10, 60), rng.integers(10, 100)
        y1, x1 = y0 + rng.integers(30, 50), x0 + rng.integers(30, 50)
        z = rng.uniform(1.0, 2.5)
        d[y0:y1, x0:x1] = z
        boxes.append((slice(y0 + 8, y1 - 8), slice(x0 + 8, x1 - 8), z))
    truth = d.copy()
    holes = np.zeros_like(d, bool)
    for sy, sx, _ in boxes[-1:]:          # the front-most box is drawn last: its inside is its own
        cy, cx = (sy.start + sy.stop) // 2, (sx.start + sx.stop) // 2
        r = rng.integers(2, 6)
        holes[cy - r:cy + r, cx - r:cx + r] = True
    d[holes] = 0.0
    d[:, :3] = 0.0                         # the camera's unmeasured border
    return d, truth, holes, boxes[-1]


@pytest.mark.parametrize("seed", range(8))
def test_enclosed_holes_take_their_surroundings_depth_and_measured_pixels_stay(seed):
    d, truth, holes, (sy, sx, z) = scene_depth(seed)
    filled, mask = fill_depth_holes(d)
    measured = d > 0
    assert np.array_equal(filled[measured], d[measured])
    assert np.array_equal(mask, holes)                 # the border stays empty: nothing says what is there
    assert np.all(filled[:, :3] == 0)
    assert np.allclose(filled[holes], z)              # a hole inside a box is the box


def test_values_come_from_the_neighbourhood_only():
    rng = np.random.default_rng(3)
    d = rng.uniform(1.0, 3.0, (60, 80))
    d = ndi.gaussian_filter(d, 3)
    hole = np.zeros_like(d, bool)
    hole[20:30, 30:45] = True
    ring = ndi.binary_dilation(hole, iterations=3) & ~hole
    d[hole] = 0
    filled, mask = fill_depth_holes(d)
    assert mask[hole].all()
    assert d[ring].min() - 1e-12 <= filled[hole].min() and filled[hole].max() <= d[ring].max() + 1e-12


def test_large_holes_stay_and_bad_input_is_refused():
    d = np.full((50, 50), 2.0)
    d[10:40, 10:40] = 0                                 # 36 % of the picture
    filled, mask = fill_depth_holes(d)
    assert not mask.any() and np.all(filled[10:40, 10:40] == 0)
    assert fill_depth_holes(d, max_fraction=0.5)[1].sum() == 900
    with pytest.raises(PhotoARError):
        fill_depth_holes(np.zeros(5))
    with pytest.raises(PhotoARError):
        fill_depth_holes(d, max_fraction=2)


def test_the_tum_chair_hides_a_model_behind_its_seat(shared_data):
    """On the TUM frame the yellow chair's seat has no depth in places: filled, it hides more."""
    tum = shared_data / "rgbd" / "tum"
    if not (tum / "TUM_depth.png").is_file():
        pytest.skip("the TUM RGB-D frame is not in ../shared/data")
    from creator_nb.io.rgbd import load_photo
    photo = load_photo(tum / "TUM_color.png", tum / "TUM_depth.png", "primesense", depth_scale="tum")
    filled, mask = fill_depth_holes(photo.depth)
    seat = (slice(315, 365), slice(430, 480))          # the seat and stem of the chair on the right
    assert (photo.depth[seat] == 0).mean() > 0.1        # the hole is there
    assert (filled[seat] > 0).all()
    near = np.median(photo.depth[seat][photo.depth[seat] > 0])
    assert np.median(filled[seat][mask[seat]]) < 1.3 * near   # filled as chair, not as the far wall
