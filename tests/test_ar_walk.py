"""A placed model walking a path clicked on the plane; the GIF of it."""
from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from creator_nb.pipelines.ar.walk import export_gif, placement_at, walk_clip, walk_frames
from creator_nb.errors import PhotoARError

from test_placement import ar, box_model  # noqa: F401  (fixture and helper)


def test_walk_follows_the_clicked_path_facing_along_it(ar):  # noqa: F811
    ars, _ = ar
    m = box_model()
    ars.click((60, 200), 0, m.V)
    clicks = [(60, 200), (160, 200), (260, 200)]  # a straight line across the floor
    clip = walk_clip(ars, clicks, duration=2.0)
    start, end = ars.plane.hit(clicks[0]), ars.plane.hit(clicks[-1])
    p0, p1 = placement_at(ars.placements[0], clip, 0.0), placement_at(ars.placements[0], clip, 2.0)
    assert np.allclose(p0.position, start, atol=1e-9) and np.allclose(p1.position, end, atol=1e-9)
    mid = placement_at(ars.placements[0], clip, 1.0)
    # the model's forward (+z) points along the path
    fwd = mid.matrix(m.V)[:3, :3] @ [0, 0, 1]
    d = (end - start) / np.linalg.norm(end - start)
    assert fwd @ d / np.linalg.norm(fwd) > 0.999
    assert mid.scale == ars.placements[0].scale


def test_gif_of_the_walk(ar, tmp_path):  # noqa: F811
    ars, _ = ar
    m = box_model()
    ars.click((60, 200), 0, m.V)
    clip = walk_clip(ars, [(60, 200), (160, 190), (260, 200)], duration=1.0)
    frames = walk_frames(ars, [m], {0: clip}, fps=4)
    assert len(frames) == 5 and not np.array_equal(frames[0], frames[-1])
    p = export_gif(ars, [m], {0: clip}, tmp_path / "walk.gif", fps=4)
    with Image.open(p) as im:
        assert im.n_frames == 5


def test_bad_paths(ar):  # noqa: F811
    ars, _ = ar
    with pytest.raises(PhotoARError, match="two clicks"):
        walk_clip(ars, [(60, 200)])
    with pytest.raises(PhotoARError, match="horizon"):
        walk_clip(ars, [(60, 200), (60, 2)])
    with pytest.raises(PhotoARError):
        walk_clip(ars, [(60, 200), (60, 200)])  # goes nowhere
    with pytest.raises(PhotoARError):
        walk_frames(ars, [], {})
