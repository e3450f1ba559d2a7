"""Regions as layers: which is drawn over which, and one texture for all (generated inputs)."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from creator_nb.algorithms.photo.layers import atlas_uv, drawn_over, pack_textures, sides


def _ellipse_mask(shape, c, r):
    yy, xx = np.mgrid[:shape[0], :shape[1]]
    return ((xx - c[0]) / r[0]) ** 2 + ((yy - c[1]) / r[1]) ** 2 < 1


@settings(max_examples=20, deadline=None)
@given(st.floats(-40, 40), st.floats(-50, 50), st.floats(15, 35), st.floats(8, 20))
def test_an_arm_drawn_over_the_body_is_over_it_and_a_leg_beside_it_is_not(dx, dy, ra, rb):
    shape = (300, 300)
    body = _ellipse_mask(shape, (150, 130), (80, 100))
    arm = _ellipse_mask(shape, (150 + dx, 130 + dy), (ra, rb))
    leg = _ellipse_mask(shape, (150, 260), (20, 30)) & ~body
    regions = [body & ~arm, arm, leg]        # the arm hides the body's outline: the body wraps it
    over = drawn_over(regions)
    assert over[1, 0] and not over[0, 1]
    assert not over[2, 0] and not over[0, 2]
    assert not (over & over.T).any()
    assert sides(over, 0) == ["front", "front", "front"]
    assert sides(over.T, 0)[1] == "back"      # the body drawn over it: behind


@settings(max_examples=20, deadline=None)
@given(st.lists(st.tuples(st.integers(1, 60), st.integers(1, 60)), min_size=1, max_size=8), st.integers(0, 10**6))
def test_every_texel_is_found_again_in_the_atlas(sizes, seed):
    rng = np.random.default_rng(seed)
    tex = [rng.integers(0, 256, (h, w, 4), dtype=np.uint8) for h, w in sizes]
    atlas, places = pack_textures(tex)
    boxes = [(x, y, x + w, y + h) for x, y, w, h in places]
    for i, (a, b) in enumerate(zip(boxes, boxes[1:] + boxes[:1])):      # no two overlap
        for j, c in enumerate(boxes):
            if j != i:
                assert a[2] <= c[0] or c[2] <= a[0] or a[3] <= c[1] or c[3] <= a[1]
    for t, place in zip(tex, places):
        h, w = t.shape[:2]
        ys, xs = rng.integers(0, h, 20), rng.integers(0, w, 20)
        UV = np.column_stack([(xs + 0.5) / w, 1.0 - (ys + 0.5) / h])      # texel centres, v up
        uv = atlas_uv(UV, place, atlas.shape)
        ax = np.floor(uv[:, 0] * atlas.shape[1]).astype(int)
        ay = np.floor((1.0 - uv[:, 1]) * atlas.shape[0]).astype(int)
        assert (atlas[ay, ax] == t[ys, xs]).all()
