"""Texture extension beyond the drawing (no paper on a model's sides) and its measure."""
import numpy as np
from hypothesis import given, settings, strategies as st

from creator_nb.algorithms.sketch.texture import extend_colours, mask_core, nearest_inside, sampled_share


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.05, 0.6))
def test_outside_pixels_take_the_colour_of_a_nearest_inside_pixel(seed, density):
    rng = np.random.default_rng(seed)
    h, w = rng.integers(3, 24, 2)
    mask = rng.random((h, w)) < density
    tex = rng.integers(0, 256, (h, w, 4), dtype=np.uint8)
    out = extend_colours(tex, mask)
    assert out.shape == tex.shape and out.dtype == tex.dtype
    if not mask.any():
        assert (out == tex).all()
        return
    assert (out[mask] == tex[mask]).all()                       # the character is kept
    iy, ix = np.nonzero(mask)
    for y, x in zip(*np.nonzero(~mask)):
        d2 = (iy - y) ** 2 + (ix - x) ** 2
        nearest = d2 == d2.min()                                # ties: any of the nearest
        assert any((out[y, x] == tex[a, b]).all() for a, b in zip(iy[nearest], ix[nearest]))
    src = nearest_inside(mask)
    assert mask.ravel()[src.ravel()].all()                      # every source is a character pixel


def test_input_is_not_changed_and_an_empty_mask_keeps_the_texture():
    tex = np.arange(48, dtype=np.uint8).reshape(4, 3, 4)
    before = tex.copy()
    mask = np.zeros((4, 3), bool)
    mask[1, 1] = True
    out = extend_colours(tex, mask)
    assert (tex == before).all() and (out == tex[1, 1]).all()
    assert nearest_inside(np.zeros((2, 2), bool)) is None


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.0, 6.0))
def test_mask_core_is_a_subset_that_keeps_thin_strokes(seed, depth):
    rng = np.random.default_rng(seed)
    mask = np.zeros((40, 60), bool)
    mask[5:35, 5:30] = True                                     # a body
    y = rng.integers(8, 32)
    mask[y:y + rng.integers(1, 4), 30:58] = True                # a thin stroke, 1-3 px
    core = mask_core(mask, depth)
    assert not (core & ~mask).any()
    assert core[:, 35:55].any(axis=0).all()                     # the stroke is still there, end to end
    if depth >= 3:
        assert not core[5, 5:30].any()                          # the body's edge is not


def _square(n=4):
    """A flat unit square in the xy plane, UVs = xy, 2 n^2 triangles."""
    g = np.linspace(0, 1, n + 1)
    X, Y = np.meshgrid(g, g)
    V = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    i = np.arange(n * (n + 1)).reshape(n, n + 1)[:, :n].ravel()
    F = np.vstack([np.column_stack([i, i + 1, i + n + 2]), np.column_stack([i, i + n + 2, i + n + 1])])
    return V, F, V[:, :2].copy()


@settings(max_examples=20, deadline=None)
@given(st.integers(2, 64), st.integers(0, 10_000))
def test_sampled_share_of_all_none_and_half_of_the_texels(w, seed):
    V, F, UV = _square()
    rng = np.random.default_rng(seed)
    h = int(rng.integers(2, 64))
    assert sampled_share(V, F, UV, np.ones((h, w), bool)) == 1.0
    assert sampled_share(V, F, UV, np.zeros((h, w), bool)) == 0.0
    left = np.zeros((h, 2 * w), bool)
    left[:, :w] = True                                           # the left half of the texture
    assert abs(sampled_share(V, F, UV, left) - 0.5) < 0.05
    # area-weighted: stretching the surface over the flagged texels raises their share
    V2 = V.copy()
    V2[:, 0] = np.where(V[:, 0] <= 0.5, V[:, 0] * 3.0, 1.5 + (V[:, 0] - 0.5))
    assert sampled_share(V2, F, UV, left) > 0.6
