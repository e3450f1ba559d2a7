"""Bone-heat weights: a partition of unity, scale free, close to bounded biharmonic weights."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st

from creator_nb.algorithms.rig.bone_heat import (
    bone_heat, bone_segments, cotan_laplacian_and_mass, keep_top_k, mesh_islands,
)
from creator_nb.errors import RigError, RigWarning


def capsule(count=24):
    """A capsule along z (4 long, radius 0.5) with rings all along its length."""
    m = trimesh.creation.capsule(height=3.0, radius=0.5, count=[count, count])
    V, F = trimesh.remesh.subdivide_to_size(m.vertices, m.faces, max_edge=4.0 / count)
    m = trimesh.Trimesh(V, F)  # merges the split edges' duplicate vertices
    return np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)


CHAIN_J = np.array([[0, 0, -1.5], [0, 0, 0], [0, 0, 1.5]])
CHAIN_P = np.array([-1, 0, 1])


def y_skeleton():
    J = np.array([[0, 0, 0], [0, 0, 1.2], [0, 0, -1.2], [0.3, 0, 1.6], [0, 0, -1.7]])
    P = np.array([-1, 0, 0, 1, 2])
    return J, P


def test_rows_are_a_partition_of_unity_and_leaves_get_nothing():
    V, F = capsule()
    W = bone_heat(V, F, CHAIN_J, CHAIN_P)
    assert W.shape == (len(V), 3)
    assert (W >= 0).all()
    np.testing.assert_allclose(W.sum(axis=1), 1.0, atol=1e-12)
    assert (W[:, 2] == 0).all()  # the leaf joint carries no bone
    # the lower half follows joint 0, the upper half joint 1
    assert (W[V[:, 2] < -0.8].argmax(axis=1) == 0).all()
    assert (W[V[:, 2] > 0.8].argmax(axis=1) == 1).all()


@settings(max_examples=8, deadline=None)
@given(scale=st.floats(1e-3, 1e3), shift=st.floats(-100, 100))
def test_weights_do_not_depend_on_scale_or_position(scale, shift):
    V, F = capsule(16)
    J, P = y_skeleton()
    W = bone_heat(V, F, J, P)
    W2 = bone_heat(V * scale + shift, F, J * scale + shift, P)
    np.testing.assert_allclose(W2, W, atol=1e-7)


def test_top_k_keeps_the_largest_and_renormalises():
    V, F = capsule(16)
    J, P = y_skeleton()
    W = bone_heat(V, F, J, P)
    W2 = bone_heat(V, F, J, P, top_k=2)
    assert ((W2 > 0).sum(axis=1) <= 2).all()
    np.testing.assert_allclose(W2.sum(axis=1), 1.0)
    np.testing.assert_array_equal(W2.argmax(axis=1), W.argmax(axis=1))
    rng = np.random.default_rng(0)
    R = rng.random((50, 7))
    K = keep_top_k(R, 4)
    assert ((K > 0).sum(axis=1) == 4).all()
    with pytest.raises(RigError):
        keep_top_k(R, 0)


def test_islands_no_bone_reaches_get_weights_and_a_named_warning():
    V, F = capsule(16)
    far = trimesh.creation.icosphere(subdivisions=2, radius=0.3)
    V2 = np.vstack([V, np.asarray(far.vertices) + [3.0, 0, 1.2]])
    F2 = np.vstack([F, np.asarray(far.faces) + len(V)])
    with pytest.warns(RigWarning, match=rf"island 1 \({len(far.vertices)} vertices") as rec:
        W = bone_heat(V2, F2, CHAIN_J, CHAIN_P, names=["hip", "chest", "head"])
    assert "'chest'" in str(rec[0].message)
    assert (W >= 0).all() and np.allclose(W.sum(axis=1), 1)
    assert (W[len(V):].argmax(axis=1) == 1).all()  # the far ball follows the nearest bone


def test_an_island_holding_a_bone_is_not_warned_about():
    V, F = capsule(16)
    ball = trimesh.creation.icosphere(subdivisions=2, radius=0.4)
    V2 = np.vstack([V, np.asarray(ball.vertices) + [0, 3.0, 0]])
    F2 = np.vstack([F, np.asarray(ball.faces) + len(V)])
    J = np.vstack([CHAIN_J, [[0, 2.9, 0], [0, 3.1, 0]]])
    P = np.array([-1, 0, 1, 0, 3])
    with warnings.catch_warnings():
        warnings.simplefilter("error", RigWarning)
        W = bone_heat(V2, F2, J, P)
    assert (W[len(V):, [0, 3]].sum(axis=1) > 0.99).all()  # the bones inside the ball


def test_degenerate_triangles_and_unused_vertices_are_handled():
    V, F = capsule(16)
    # a zero-area sliver (a repeated vertex) and a vertex no triangle uses
    V2 = np.vstack([V, V[:1], [[0.0, 0.0, 1.0]]])
    F2 = np.vstack([F, [[0, 1, len(V)]], [[len(V), len(V), 1]]])
    W = bone_heat(V2, F2, CHAIN_J, CHAIN_P)
    assert np.isfinite(W).all() and (W >= 0).all()
    np.testing.assert_allclose(W.sum(axis=1), 1.0)
    assert W[-1].argmax() == 1  # the lone vertex near the upper bone


def test_visibility_option_still_partitions_unity():
    pytest.importorskip("igl.embree")
    V, F = capsule(16)
    J, P = y_skeleton()
    W = bone_heat(V, F, J, P, visibility=True)
    assert (W >= 0).all()
    np.testing.assert_allclose(W.sum(axis=1), 1.0)


def test_intrinsic_delaunay_laplacian_option():
    V, F = capsule(16)
    W1 = bone_heat(V, F, CHAIN_J, CHAIN_P)
    W2 = bone_heat(V, F, CHAIN_J, CHAIN_P, laplacian="intrinsic_delaunay")
    assert (W1.argmax(axis=1) == W2.argmax(axis=1)).mean() > 0.95
    with pytest.raises(RigError, match="laplacian"):
        bone_heat(V, F, CHAIN_J, CHAIN_P, laplacian="graph")


def test_bad_input():
    V, F = capsule(8)
    with pytest.raises(RigError, match="no bones"):
        bone_heat(V, F, CHAIN_J[:1], np.array([-1]))
    with pytest.raises(RigError, match="indices"):
        bone_heat(V, F + len(V), CHAIN_J, CHAIN_P)


def test_islands_helper():
    count, labels = mesh_islands(5, np.array([[0, 1, 2]]))
    assert count == 3 and labels[0] == labels[1] == labels[2] != labels[3] != labels[4]


def bbw_weights(V, F, J, P, samples=10):
    """Bounded biharmonic weights (libigl) per joint, on a tetgen mesh holding bone samples."""
    import igl
    tetgen = pytest.importorskip("igl.copyleft.tetgen")
    A, B, owner = bone_segments(J, P)
    t = np.linspace(0, 1, samples + 2)[1:-1]  # the ends are J itself (A + 1 (B - A) is not B to the bit)
    S = np.unique(np.vstack([(A[:, None] + t[None, :, None] * (B - A)[:, None]).reshape(-1, 3), J]), axis=0)
    TV, TT = tetgen.tetrahedralize(np.vstack([V, S]), F, flags="pq2YQ")[:2]
    BE = np.column_stack([P[P >= 0], np.flatnonzero(P >= 0)])
    b, bc = igl.boundary_conditions(TV, TT, J, np.zeros(0, np.int64), BE)
    Wt = np.clip(igl.bbw(TV, TT, b, bc, partition_unity=True, max_iter=8)[: len(V)], 0, None)
    W = np.zeros((len(V), len(J)))
    np.add.at(W.T, owner, Wt.T)
    return W / W.sum(axis=1, keepdims=True)


def test_agrees_with_bounded_biharmonic_weights_on_a_small_mesh():
    V, F = capsule(20)
    J, P = y_skeleton()
    Wb = bbw_weights(V, F, J, P)
    Wh = bone_heat(V, F, J, P)
    agree = (Wb.argmax(axis=1) == Wh.argmax(axis=1)).mean()
    assert agree >= 0.85


def test_point_handles():
    from creator_nb.algorithms.rig.bone_heat import point_heat
    V, F = capsule(16)
    C = np.array([[0, 0, -1.5], [0, 0, 1.5]])
    W = point_heat(V, F, C)
    assert W.shape == (len(V), 2) and (W >= 0).all() and np.allclose(W.sum(axis=1), 1)
    assert (W.argmax(axis=1) == (V[:, 2] > 0)).mean() > 0.95


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000), k=st.integers(2, 7), spread=st.floats(0.1, 3.0))
def test_any_skeleton_gives_a_partition_of_unity(seed, k, spread):
    """Random trees of random joints, inside or far outside the model."""
    rng = np.random.default_rng(seed)
    V, F = capsule(12)
    J = rng.normal(size=(k, 3)) * spread
    P = np.array([-1] + [int(rng.integers(0, j)) for j in range(1, k)])
    W = bone_heat(V, F, J, P, top_k=int(rng.integers(1, 5)))
    assert np.isfinite(W).all() and (W >= 0).all()
    np.testing.assert_allclose(W.sum(axis=1), 1.0, atol=1e-12)
    leaves = np.setdiff1d(np.arange(k), P)
    assert (W[:, leaves] == 0).all()


def test_bone_heat_refuses_nan_points():
    import pytest as _pytest

    from creator_nb.algorithms.rig.bone_heat import bone_heat
    from creator_nb.errors import RigError
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    F = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    with _pytest.raises(RigError, match="V has NaN"):
        bone_heat(np.where(V == 1, np.nan, V), F, [[0, 0, 0], [0, 1, 0]], [-1, 0])
    with _pytest.raises(RigError, match="J has NaN"):
        bone_heat(V, F, [[0, 0, 0], [np.inf, 1, 0]], [-1, 0])


def test_a_bone_reaching_outside_the_model_still_gets_weights_with_the_visibility_test():
    pytest.importorskip("igl.embree")
    V, F = capsule(16)
    # MagicToon's tree: a "foot" placed below the trunk, outside the model
    J = np.array([[0, 0, 0.0], [0, 0, 1.2], [0, 0, -1.2], [0, 0, -3.0]])
    P = np.array([-1, 0, 0, 2])
    W = bone_heat(V, F, J, P)
    np.testing.assert_allclose(W.sum(axis=1), 1.0)
    bottom = V[:, 2] < -1.7
    assert (W[bottom].argmax(axis=1) == 2).all()   # the leg leaving the trunk moves its end


def test_visibility_is_on_by_default():
    pytest.importorskip("igl.embree")
    import inspect

    assert inspect.signature(bone_heat).parameters["visibility"].default is True


def test_in_plane_distances_ignore_the_made_up_depth():
    """With plane_normal, how deep the joints sit along it changes nothing, and turning the mesh,
    the joints and the normal together changes nothing either."""
    from scipy.spatial.transform import Rotation

    V, F = capsule(16)
    J, P = y_skeleton()
    n = np.array([1.0, 0.0, 0.0])
    W = bone_heat(V, F, J, P, plane_normal=n, visibility=False)
    np.testing.assert_allclose(W.sum(axis=1), 1.0)
    W_deeper = bone_heat(V, F, J + 0.3 * n, P, plane_normal=n, visibility=False)
    np.testing.assert_allclose(W_deeper, W, atol=1e-9)
    assert not np.allclose(bone_heat(V, F, J + 0.3 * n, P, visibility=False), W, atol=1e-3)  # in 3-D it does
    R = Rotation.from_euler("xyz", [30, -50, 70], degrees=True)
    W_turned = bone_heat(R.apply(V), F, R.apply(J), P, plane_normal=R.apply(n) * 2.5, visibility=False)
    np.testing.assert_allclose(W_turned, W, atol=1e-7)
    with pytest.raises(RigError, match="plane_normal"):
        bone_heat(V, F, J, P, plane_normal=(0, 0, 0))


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000), count=st.integers(3, 24), noise=st.floats(0.0, 0.4))
def test_cotan_laplacian_and_mass_equal_libigls(seed, count, noise):
    # jittered capsules have obtuse triangles too (the Voronoi area's quarter / eighth rule)
    import igl

    V, F = capsule(count)
    V = V + np.random.default_rng(seed).normal(scale=noise / count, size=V.shape)
    L, m = cotan_laplacian_and_mass(V, F)
    L0 = igl.cotmatrix(V, F)
    m0 = np.asarray(igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI).diagonal()).ravel()
    # the diagonal sums a vertex's cotangents in another order: rounding of the largest term
    scale = np.abs(igl.cotmatrix_entries(V, F)).max()
    assert abs(L - L0).max() <= 1e-12 * 16 * scale
    np.testing.assert_allclose(m, m0, rtol=1e-12, atol=1e-15 * m0.max())
