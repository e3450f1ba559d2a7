"""Baran and Popovic's visibility test: the ray casters against a brute-force reference, and the
nearest-first walk against testing every vertex-bone pair."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st

from creator_nb.algorithms.rig.bone_heat import TIE, bone_segments, point_segment_distances
from creator_nb.algorithms.rig.visibility import (
    END_GAP,
    _available,
    bone_visibility,
    nearest_on_segments,
    segments_blocked,
)
from creator_nb.constants import TINY

FAST = [b for b in ("embreex", "libigl-embree") if _available(b)]


def _rotation(seed):
    from scipy.spatial.transform import Rotation

    return Rotation.random(random_state=seed).as_matrix()


def shape(kind, seed):
    """A small closed mesh whose parts hide bones from each other, and bones for it (inside the parts,
    through empty space, one leaving the model), all turned, scaled and moved at random.

    Returns V (n, 3), F (m, 3), J (5, 3), P (5,), R (3, 3) the rotation."""
    if kind == "torus":
        m = trimesh.creation.torus(major_radius=1.0, minor_radius=0.3, major_sections=24, minor_sections=10)
        J = [[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0.0]]
    elif kind == "two capsules":   # two islands side by side
        a = trimesh.creation.capsule(height=1.5, radius=0.35, count=[10, 10])
        b = a.copy()
        b.apply_translation([1.0, 0, 0])
        m = trimesh.util.concatenate([a, b])
        J = [[0, 0, -0.6], [0, 0, 0.6], [1, 0, -0.6], [1, 0, 0.6]]
    else:                          # a U: two arms and a bar, overlapping (a self-intersecting union)
        arm = trimesh.creation.capsule(height=1.6, radius=0.25, count=[10, 10])
        left, right = arm.copy(), arm.copy()
        left.apply_translation([-0.7, 0, 0])
        right.apply_translation([0.7, 0, 0])
        bar = trimesh.creation.capsule(height=1.4, radius=0.25, count=[10, 10])
        bar.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
        bar.apply_translation([0, 0, -0.8])
        m = trimesh.util.concatenate([left, right, bar])
        J = [[-0.7, 0, 0.7], [-0.7, 0, -0.8], [0.7, 0, -0.8], [0.7, 0, 0.7]]
    rng = np.random.default_rng(seed)
    J = np.asarray(J, float)
    J = np.vstack([J, J[0] + [0, 0, 3.0]]) + rng.normal(scale=0.03, size=(5, 3))
    P = np.array([-1, 0, 1, 2, 0])
    R = _rotation(seed)
    scale, shift = rng.uniform(0.5, 20), rng.uniform(-50, 50, 3)
    V = np.asarray(m.vertices, float) @ R.T * scale + shift
    return V, np.asarray(m.faces, np.int64), J @ R.T * scale + shift, P, R


def ambiguous(V, F, Q, X, eps=1e-6):
    """Rays that pass within ``eps`` (relative) of a triangle's edge or of the tested stretch's ends."""
    v0, e1, e2 = V[F[:, 0]], V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]
    size = float(np.linalg.norm(np.ptp(V, axis=0)))
    out = np.zeros(len(Q), bool)
    for i in range(len(Q)):
        d = X[i] - Q[i]
        L = np.linalg.norm(d)
        if L <= END_GAP * size:
            continue
        tf = 1 - END_GAP * size / L
        p = np.cross(d, e2)
        det = np.einsum("fk,fk->f", p, e1)
        ok = np.abs(det) > 1e-14 * size ** 2 * L
        inv = np.where(ok, 1 / np.where(ok, det, 1), 0)
        sv = Q[i] - v0
        u = np.einsum("fk,fk->f", sv, p) * inv
        q = np.cross(sv, e1)
        v = (q @ d) * inv
        t = np.einsum("fk,fk->f", q, e2) * inv
        margin = np.minimum(np.minimum(u, v), 1 - u - v)
        near_edge = (np.abs(margin) < eps) & (t > -eps) & (t < tf + eps)
        near_end = (margin > -eps) & ((np.abs(t) < eps) | (np.abs(t - tf) < eps))
        out[i] = bool((ok & (near_edge | near_end)).any())
    return out


@pytest.mark.skipif(not FAST, reason="no Embree here (neither embreex nor libigl's)")
@pytest.mark.parametrize("backend", FAST)
@settings(max_examples=6, deadline=None)
@given(kind=st.sampled_from(["torus", "two capsules", "U"]), seed=st.integers(0, 10_000))
def test_every_pair_agrees_with_brute_force_ray_triangle_tests(backend, kind, seed):
    V, F, J, P, R = shape(kind, seed)
    A, B, _ = bone_segments(J, P)
    vis = bone_visibility(V, F, A, B, backend=backend)
    ref = bone_visibility(V, F, A, B, backend="brute")
    n, b = vis.shape
    rows, bones = np.divmod(np.arange(n * b), b)
    Q = nearest_on_segments(V[rows], A[bones], B[bones])
    unclear = ambiguous(V, F, Q, V[rows]).reshape(n, b)
    assert unclear.mean() < 0.02
    assert ((vis == ref) | unclear).all(), f"{int(((vis != ref) & ~unclear).sum())} pairs differ"
    # the shapes do hide bones: both answers occur
    assert ref.any() and not ref.all()


def nearest_rule(vis, D):
    """What bone heat takes from the test: each vertex's nearest seen distance and its ties, bones nobody sees."""
    vis = vis.copy()
    vis[:, ~vis.any(axis=0)] = True
    Dv = np.where(vis, D, np.inf)
    dmin = Dv.min(axis=1)
    seen = np.isfinite(dmin)
    ties = np.zeros(D.shape, bool)
    ties[seen] = Dv[seen] <= dmin[seen, None] * (1 + TIE) + TINY
    return dmin, ties


@pytest.mark.parametrize("backend", FAST + ["brute"])
@settings(max_examples=6, deadline=None)
@given(kind=st.sampled_from(["torus", "two capsules", "U"]), seed=st.integers(0, 10_000),
       in_plane=st.booleans())
def test_nearest_first_walk_gives_what_testing_every_pair_gives(backend, kind, seed, in_plane):
    V, F, J, P, R = shape(kind, seed)
    A, B, _ = bone_segments(J, P)
    if in_plane:   # ranked by in-plane distances, as bone heat's plane_normal does; rays stay 3-D
        nrm = R[:, 2]
        flat = lambda X: X - np.outer(X @ nrm, nrm)  # noqa: E731
        D = point_segment_distances(flat(V), flat(A), flat(B))
    else:
        D = point_segment_distances(V, A, B)
    full = bone_visibility(V, F, A, B, backend=backend)
    lazy = bone_visibility(V, F, A, B, nearest_first=D, backend=backend)
    assert not (lazy & ~full).any()            # the walk only leaves pairs out
    d_full, t_full = nearest_rule(full, D)
    d_lazy, t_lazy = nearest_rule(lazy, D)
    np.testing.assert_array_equal(d_lazy, d_full)
    np.testing.assert_array_equal(t_lazy, t_full)
    np.testing.assert_array_equal(lazy.any(axis=0), full.any(axis=0))


def test_a_segment_through_a_wall_is_blocked_and_one_stopping_at_it_is_not():
    m = trimesh.creation.box(extents=[2, 2, 2])
    V, F = np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)
    Q = np.array([[0, 0, 0], [0, 0, 0], [0, 0, -3.0]])
    X = np.array([[0.2, 0.1, 1.0], [0, 0, 3.0], [0.1, 0.2, -1.0]])  # to the top face; through it; to the bottom from outside
    for backend in FAST + ["brute"]:
        np.testing.assert_array_equal(segments_blocked(V, F, Q, X, backend=backend), [False, True, False])


def test_the_walk_casts_about_one_ray_per_vertex_on_a_body_that_sees_its_bones():
    from creator_nb.algorithms.rig import visibility as vz

    m = trimesh.creation.capsule(height=3.0, radius=0.5, count=[16, 16])
    V, F = np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)
    ring = float(np.unique(V[:, 2].round(9))[len(np.unique(V[:, 2].round(9))) // 2])
    J = np.array([[0, 0, -1.5], [0, 0, ring], [0, 0, 1.5]])   # the middle joint at a ring of vertices
    A, B, _ = bone_segments(J, np.array([-1, 0, 1]))
    D = point_segment_distances(V, A, B)
    counted = []
    orig = vz._Caster.blocked

    def counting(self, Q, X):
        counted.append(len(Q))
        return orig(self, Q, X)

    vz._Caster.blocked = counting
    try:
        vis = bone_visibility(V, F, A, B, nearest_first=D, backend="brute")
    finally:
        vz._Caster.blocked = orig
    ties = np.abs(D[:, 0] - D[:, 1]) <= 1e-3 * D.min(axis=1) + TINY
    q0, q1 = (vz.nearest_on_segments(V, np.repeat(A[[s]], len(V), 0), np.repeat(B[[s]], len(V), 0)) for s in (0, 1))
    apart = ties & (np.linalg.norm(q0 - q1, axis=1) > vz.SAME_POINT * np.linalg.norm(np.ptp(V, axis=0)))
    assert ties.sum() > apart.sum()                   # the ring around the middle joint ties at the joint
    # one ray each, a second where the two bones tie at different points (at the joint: the same segment)
    assert sum(counted) == len(V) + int(apart.sum())
    assert vis[np.arange(len(V)), D.argmin(axis=1)].all()
