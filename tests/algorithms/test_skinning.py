"""Forward kinematics, LBS and DQS."""
from __future__ import annotations

import numpy as np
import trimesh
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from creator_nb.algorithms.rig.skinning import INFLUENCES, dqs, forward_kinematics, lbs, strongest_influences


def random_weights(rng, n, k):
    W = rng.random((n, k)) ** 3
    return W / W.sum(axis=1, keepdims=True)


@settings(max_examples=30, deadline=None)
@given(n=st.integers(1, 40), k=st.integers(1, 6), seed=st.integers(0, 10_000))
def test_identity_pose_gives_rest_mesh_exactly(n, k, seed):
    rng = np.random.default_rng(seed)
    V = rng.normal(size=(n, 3)) * 10 ** rng.uniform(-3, 3)
    W = random_weights(rng, n, k)
    J = rng.normal(size=(k, 3))
    P = np.arange(k) - 1
    q = np.tile([0.0, 0, 0, 1], (k, 1))
    R, t = forward_kinematics(J, P, q, np.zeros(3))
    assert (R == np.eye(3)).all() and (t == 0).all()
    assert np.array_equal(lbs(V, W, R, t), V)
    assert np.array_equal(dqs(V, W, R, t), V)


def test_fk_of_a_chain_by_hand():
    # joints on the x axis at 0, 1, 2; joint 0 turns 90 deg about z, joint 1 another 90 deg
    J = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]])
    P = np.array([-1, 0, 1])
    rz = Rotation.from_euler("z", 90, degrees=True).as_quat()
    q = np.array([rz, rz, [0, 0, 0, 1]])
    R, t = forward_kinematics(J, P, q, root_translation=[0, 0, 5])
    posed = np.einsum("kij,kj->ki", R, J) + t
    # joint 1 goes to (0, 1), joint 2 to (-1, 1), all lifted by 5 in z
    np.testing.assert_allclose(posed, [[0, 0, 5], [0, 1, 5], [-1, 1, 5]], atol=1e-12)
    # joint 2's frame has turned 180 deg
    np.testing.assert_allclose(R[2], Rotation.from_euler("z", 180, degrees=True).as_matrix(), atol=1e-12)


def test_fk_matrices_equal_quaternions_and_parents_any_order():
    rng = np.random.default_rng(1)
    J = rng.normal(size=(4, 3))
    P = np.array([2, 0, -1, 2])  # root is joint 2
    q = Rotation.random(4, random_state=2).as_quat()
    R1, t1 = forward_kinematics(J, P, q, [1, 2, 3])
    R2, t2 = forward_kinematics(J, P, Rotation.from_quat(q).as_matrix(), [1, 2, 3])
    np.testing.assert_allclose(R1, R2, atol=1e-12)
    np.testing.assert_allclose(t1, t2, atol=1e-12)
    # a joint's rest position moves with its parent's transform (it is the pivot of its own rotation)
    for j, p in enumerate(P):
        if p >= 0:
            np.testing.assert_allclose(R1[j] @ J[j] + t1[j], R1[p] @ J[j] + t1[p], atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(quat=arrays(np.float64, 4, elements=st.floats(-1, 1)).filter(lambda q: np.linalg.norm(q) > 0.1),
       shift=arrays(np.float64, 3, elements=st.floats(-10, 10)))
def test_one_joint_weights_give_the_rigid_transform(quat, shift):
    rng = np.random.default_rng(0)
    V = rng.normal(size=(30, 3))
    W = np.zeros((30, 3))
    W[:, 1] = 1.0
    R = np.stack([np.eye(3), Rotation.from_quat(quat).as_matrix(), np.eye(3)])
    t = np.stack([np.zeros(3), shift, np.zeros(3)])
    expect = V @ R[1].T + shift
    np.testing.assert_allclose(lbs(V, W, R, t), expect, atol=1e-9)
    np.testing.assert_allclose(dqs(V, W, R, t), expect, atol=1e-9)


def test_dqs_handles_antipodal_quaternions():
    # the same rotation given as q and -q must blend to that rotation, not to garbage
    V = np.random.default_rng(3).normal(size=(20, 3))
    Rm = Rotation.from_euler("x", 170, degrees=True).as_matrix()
    W = np.full((20, 2), 0.5)
    R = np.stack([Rm, Rm])
    t = np.zeros((2, 3))
    np.testing.assert_allclose(dqs(V, W, R, t), V @ Rm.T, atol=1e-9)
    # a blend of rotations at 170 and -170 degrees (20 degrees apart through 180) stays rigid-length
    R2 = np.stack([Rotation.from_euler("x", 170, degrees=True).as_matrix(),
                   Rotation.from_euler("x", -170, degrees=True).as_matrix()])
    U = dqs(V, W, R2, t)
    np.testing.assert_allclose(np.linalg.norm(U, axis=1), np.linalg.norm(V, axis=1), atol=1e-9)
    np.testing.assert_allclose(U, V @ Rotation.from_euler("x", 180, degrees=True).as_matrix().T, atol=1e-9)


def twisted_cylinder(angle_deg):
    mesh = trimesh.creation.cylinder(radius=0.3, height=4.0, sections=48)
    # subdivide along the axis so the twist has vertices to act on
    for _ in range(4):
        mesh = mesh.subdivide()
    V = np.asarray(mesh.vertices)[:, [2, 0, 1]]  # axis along x
    F = np.asarray(mesh.faces)
    J = np.array([[-2.0, 0, 0], [0.0, 0, 0], [2.0, 0, 0]])
    P = np.array([-1, 0, 1])
    s = 1.0 / (1.0 + np.exp(-V[:, 0] / 0.4))
    W = np.column_stack([1 - s, s, np.zeros(len(V))])
    q = np.array([[0, 0, 0, 1.0], Rotation.from_euler("x", angle_deg, degrees=True).as_quat(), [0, 0, 0, 1]])
    R, t = forward_kinematics(J, P, q)
    return V, F, W, R, t


def volume(V, F):
    return trimesh.Trimesh(V, F, process=False).volume


def test_dqs_keeps_a_twisted_cylinder_volume_better_than_lbs():
    V, F, W, R, t = twisted_cylinder(150)
    v0 = volume(V, F)
    v_lbs = volume(lbs(V, W, R, t), F)
    v_dqs = volume(dqs(V, W, R, t), F)
    assert abs(v_dqs / v0 - 1) < 0.02
    assert abs(v_lbs / v0 - 1) > 5 * abs(v_dqs / v0 - 1)
    assert v_lbs < v0  # the candy wrapper


def test_sparse_weights_accepted():
    import scipy.sparse as sp
    V, F, W, R, t = twisted_cylinder(60)
    np.testing.assert_allclose(lbs(V, sp.csr_matrix(W), R, t), lbs(V, W, R, t))
    np.testing.assert_allclose(dqs(V, sp.csr_matrix(W), R, t), dqs(V, W, R, t))


def test_skinning_refuses_mismatched_arrays():
    import pytest as _pytest

    from creator_nb.algorithms.rig.skinning import dqs, lbs
    from creator_nb.errors import RigError
    V = np.zeros((5, 3))
    R, t = np.tile(np.eye(3), (2, 1, 1)), np.zeros((2, 3))
    for f in (lbs, dqs):
        with _pytest.raises(RigError, match="W must be"):
            f(V, np.ones((4, 2)) / 2, R, t)          # a weight row missing
        with _pytest.raises(RigError, match="R must be"):
            f(V, np.ones((5, 2)) / 2, R, np.zeros((3, 3)))


def test_strongest_influences_keep_the_largest_and_sum_to_one():
    from creator_nb.algorithms.rig.skinning import strongest_influences
    rng = np.random.default_rng(5)
    W = rng.random((50, 7)) ** 3
    W[3] = 0.0                                           # no weight at all: wholly joint 0
    idx, w = strongest_influences(W, 4)
    assert idx.shape == w.shape == (50, 4)
    np.testing.assert_allclose(w.sum(axis=1), 1.0)
    for i in (0, 10, 49):
        assert set(idx[i]) == set(np.argsort(-W[i])[:4])
        np.testing.assert_allclose(w[i], W[i, idx[i]] / W[i, idx[i]].sum())
    assert idx[3, 0] == 0 and w[3, 0] == 1.0 and not w[3, 1:].any()
    idx2, w2 = strongest_influences(W[:, :2], 4)          # fewer joints than slots: padded with joint 0, weight 0
    assert np.all(idx2[:, 2:] == 0) and np.all(w2[:, 2:] == 0)


def test_strongest_influences_in_float32_rows_sum_to_one_in_float32():
    rng = np.random.default_rng(7)
    W = rng.random((200, 9)) ** 3
    W /= W.sum(axis=1, keepdims=True)
    W[5] = 0.0                                   # a vertex without weight
    i64, w64 = strongest_influences(W)
    i32, w32 = strongest_influences(W, dtype=np.float32)
    assert w32.dtype == np.float32 and w64.dtype == np.float64
    assert np.array_equal(i32, i64)              # the same joints either way
    assert np.abs(w32.sum(axis=1, dtype=np.float32) - 1).max() <= 2 * np.finfo(np.float32).eps
    assert np.allclose(w32, w64, atol=1e-6)
    assert w32[5, 0] == 1 and i32[5, 0] == 0
    order = np.argsort(-W, axis=1, kind="stable")[:, :INFLUENCES]
    assert np.array_equal(np.sort(i64[np.arange(200) != 5], axis=1), np.sort(order[np.arange(200) != 5], axis=1))
