"""The Rig step's plumbing: the model's silhouette in one pass (as skimage fills triangle by
triangle), and rig_model naming its stages to a progress callback."""
from __future__ import annotations

import numpy as np
import trimesh
from hypothesis import given, settings, strategies as st
from skimage.draw import polygon

from creator_nb.model.scene import Model
from creator_nb.pipelines.rig.rigging import RIG_STAGES, rig_model, silhouette_mask


def _per_triangle(P, F, shape):
    ref = np.zeros(shape, bool)
    for tri in F:
        rr, cc = polygon(P[tri, 1], P[tri, 0], shape=shape)
        ref[rr, cc] = True
    return ref


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 100_000), on_grid=st.booleans())
def test_silhouette_is_the_union_of_triangles_skimage_fills(seed, on_grid):
    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(5, 40)), int(rng.integers(5, 40)))
    n = int(rng.integers(3, 60))
    P = rng.uniform(-3, max(shape) + 3, (n, 2))
    if on_grid:   # vertices on pixel centres and half-way: edges through pixel centres
        P = np.round(P * 2) / 2
    F = rng.integers(0, n, (int(rng.integers(1, 40)), 3))
    got, ref = silhouette_mask(P, F, shape), _per_triangle(P, F, shape)
    # the same pixels, but for a pixel centre exactly on a triangle's edge (which side gets it is rounding)
    for r, c in np.argwhere(got != ref):
        assert _edge_distance(np.array([c, r], float), P, F) < 1e-9, (r, c)


def _edge_distance(q, P, F):
    """Distance from the point ``q`` (2,) to the nearest edge of the triangles ``P[F]``."""
    A = P[F].reshape(-1, 2)
    B = P[np.roll(F, -1, axis=1)].reshape(-1, 2)
    d = B - A
    t = np.clip(np.einsum("ij,ij->i", q - A, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0, 1)
    return float(np.linalg.norm(A + t[:, None] * d - q, axis=1).min())


def test_rig_model_names_its_stages_in_order():
    m = trimesh.creation.capsule(height=2.0, radius=0.4, count=[12, 12])
    model = Model(name="c", V=np.asarray(m.vertices, float), F=np.asarray(m.faces, np.int64))
    seen = []
    rig_model(model, (np.array([[0, 0, -1.0], [0, 0, 0], [0, 0, 1.0]]), np.array([-1, 0, 1])),
              progress=lambda f, name: seen.append((f, name)))
    assert [s for _, s in seen] == list(RIG_STAGES)
    assert [f for f, _ in seen] == sorted(f for f, _ in seen)
    assert model.is_rigged
