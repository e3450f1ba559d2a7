"""chains_to_skeleton's branches: every branch of a branching sphere hangs from a joint of its own,
so a drag of one limb moves that limb and nothing else (generated sphere trees)."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from creator_nb.algorithms.rig.sqem import SphereMesh
from creator_nb.pipelines.rig.posing import drag_joint, fixed_joints, joint_positions
from creator_nb.pipelines.rig.rigging import chains_to_skeleton


def _tree(seed, n):
    """Spheres scattered in a box and chains of a random tree over them, rooted at sphere 0."""
    rng = np.random.default_rng(seed)
    c = rng.uniform(-1, 1, (n, 3))
    parent = [-1] + [int(rng.integers(0, i)) for i in range(1, n)]
    sm = SphereMesh(centers=c, radii=rng.uniform(0.05, 0.5, n), edges=np.zeros((0, 2), np.int64),
                    vertex_sphere=np.zeros(0, np.int64))
    has_child = np.zeros(n, bool)
    has_child[parent[1:]] = True
    chains = []
    for leaf in np.flatnonzero(~has_child):
        path = [int(leaf)]
        while parent[path[-1]] >= 0:
            path.append(parent[path[-1]])
        chains.append(path[::-1])
    return sm, chains


def _subtree(P, j):
    inside = np.zeros(len(P), bool)
    inside[j] = True
    changed = True
    while changed:
        new = inside | ((P >= 0) & inside[np.maximum(P, 0)])
        changed = bool((new != inside).any())
        inside = new
    return inside


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 12))
def test_every_branch_hangs_from_a_fixed_joint_of_its_own(seed, n):
    sm, chains = _tree(seed, n)
    plain = chains_to_skeleton(sm, chains, hang=False)
    sk = chains_to_skeleton(sm, chains)
    k = plain.k
    # the spheres' joints keep their places and order; the branches' joints come after them
    np.testing.assert_array_equal(sk.J[:k], plain.J)
    assert sk.names[:k] == plain.names
    n_children = np.bincount(sk.P[sk.P >= 0], minlength=sk.k)
    fixed = fixed_joints(sk)
    for b in range(sk.k):
        if n_children[b] > 1:
            kids = np.flatnonzero(sk.P == b)
            # each child of a branching joint is a fixed joint with one child, on the bone it starts
            assert fixed[kids].all() and (n_children[kids] == 1).all()
            for a in kids:
                (c,) = np.flatnonzero(sk.P == a)
                ab, bc = sk.J[a] - sk.J[b], sk.J[c] - sk.J[b]
                t = ab @ bc / (bc @ bc)
                assert 0.2 < t <= 0.5 + 1e-12
                np.testing.assert_allclose(ab, t * bc, atol=1e-12)
                assert plain.P[c] == b            # it stands between the same two spheres
    assert (n_children[fixed & (sk.P >= 0)] == 1).all()


def _siblings_still(sk, X0, X, j):
    """True when, at every branching joint above joint ``j``, no branch moved but the one holding ``j``."""
    P = np.asarray(sk.P)
    n_children = np.bincount(P[P >= 0], minlength=sk.k)
    for b in np.flatnonzero(n_children > 1):
        subs = [_subtree(P, c) for c in np.flatnonzero(P == b)]
        if not any(sub[j] for sub in subs):
            continue                      # j is not below b (it is b, or above it, or elsewhere)
        for sub in subs:
            if not sub[j] and np.abs(X[sub] - X0[sub]).max() > 1e-12:
                return False
    return True


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(4, 12), st.integers(0, 100), st.tuples(*[st.floats(-1, 1)] * 3))
def test_a_drag_moves_the_dragged_branch_only(seed, n, pick, offset):
    sm, chains = _tree(seed, n)
    sk = chains_to_skeleton(sm, chains)
    movable = np.flatnonzero(~fixed_joints(sk))
    j = int(movable[pick % len(movable)])
    X0 = joint_positions(sk)
    pose = drag_joint(sk, None, j, X0[j] + np.asarray(offset), ray_origin=X0[j] + [0.0, 0.0, 8.0])
    X = joint_positions(sk, pose)
    assert _siblings_still(sk, X0, X, j)
    stay = fixed_joints(sk) & ~_subtree(np.asarray(sk.P), j)      # the body's joints and other limbs' roots
    np.testing.assert_allclose(X[stay], X0[stay], atol=1e-9)


def test_without_a_joint_per_branch_a_limb_drag_swings_the_others():
    """The skeleton before: the root carries every limb, so turning one limb turns them all."""
    sm, chains = _tree(3, 9)
    for hang, still in ((False, False), (True, True)):
        sk = chains_to_skeleton(sm, chains, hang=hang)
        root_kids = np.flatnonzero(sk.P == sk.root)
        j = int(next(c for c in root_kids if not fixed_joints(sk)[c])) if not hang else \
            int(np.flatnonzero(sk.P == root_kids[0])[0])
        X0 = joint_positions(sk)
        X = joint_positions(sk, drag_joint(sk, None, j, X0[j] + [0.3, 0.4, 0.0]))
        assert _siblings_still(sk, X0, X, j) is still
