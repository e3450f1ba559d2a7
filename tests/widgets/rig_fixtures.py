"""A small rigged model for widget tests: a vertical tube with a three-joint chain.

The weights are simple distance-based ones made here (not bone heat), enough to
see a skinned mesh bend.
"""
from __future__ import annotations

import numpy as np

from creator_nb.model.scene import Model
from creator_nb.model.skeleton import Pose, Skeleton


def tube(n_around=16, n_along=21, radius=0.2, height=2.0):
    """Open tube along y, centred at the origin: V (n, 3), F (m, 3), UV (n, 2)."""
    a = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    y = np.linspace(-height / 2, height / 2, n_along)
    A, Y = np.meshgrid(a, y)
    V = np.stack([radius * np.cos(A), Y, radius * np.sin(A)], axis=-1).reshape(-1, 3)
    F = []
    for i in range(n_along - 1):
        for j in range(n_around):
            a0, a1 = i * n_around + j, i * n_around + (j + 1) % n_around
            b0, b1 = a0 + n_around, a1 + n_around
            F += [(a0, b1, a1), (a0, b0, b1)]
    UV = np.stack([A.ravel() / (2 * np.pi), (Y.ravel() + height / 2) / height], axis=1)
    return V, np.asarray(F, np.int64), UV


def chain_skeleton(height=2.0):
    """Root at the bottom, a middle joint, a leaf at the top (y up)."""
    J = np.array([[0, -height / 2, 0], [0, 0, 0], [0, height / 2, 0]], float)
    return Skeleton(J, np.array([-1, 0, 1]), names=["hip", "knee", "foot"])


def distance_weights(V, skeleton, sharpness=8.0):
    """Weights falling off with the distance to each bone segment (leaf columns are zero)."""
    J, P = skeleton.J, skeleton.P
    k = len(J)
    W = np.zeros((len(V), k))
    for c in range(k):
        p = P[c]
        if p < 0:
            continue
        a, b = J[p], J[c]
        t = np.clip((V - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
        d = np.linalg.norm(V - (a + t[:, None] * (b - a)), axis=1)
        W[:, p] += np.exp(-sharpness * d)
    return W / W.sum(axis=1, keepdims=True)


def rigged_tube(name="tube") -> Model:
    V, F, UV = tube()
    sk = chain_skeleton()
    tex = np.full((8, 8, 4), 200, np.uint8)
    m = Model(name=name, V=V, F=F, UV=UV, texture=tex)
    m.skeleton = sk
    m.W = distance_weights(V, sk)
    m.pose = Pose.identity(sk)
    return m
