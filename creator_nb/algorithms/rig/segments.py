"""Bones as segments, and distances from points to them (bone heat and the part weights measure both)."""
from __future__ import annotations

import numpy as np

from creator_nb.constants import TINY

__all__ = ["bone_segments", "point_segment_distances"]


def bone_segments(J, P):
    """Bone segments and the joint whose frame carries each.

    Returns
    -------
    A, B : (b, 3) float64
        Segment ends, from a joint to one of its children.
    owner : (b,) int64
        The joint each segment belongs to (the segment's parent end).
    """
    J = np.asarray(J, dtype=float)
    P = np.asarray(P, dtype=np.int64)
    child = np.flatnonzero(P >= 0)
    return J[P[child]], J[child], P[child].astype(np.int64)


def point_segment_distances(X, A, B):
    """Distances from points to segments.

    Parameters
    ----------
    X : (n, 3) float64
    A, B : (b, 3) float64

    Returns
    -------
    D : (n, b) float64
    """
    AB = B - A
    L2 = np.maximum(np.einsum("ij,ij->i", AB, AB), TINY)
    D = np.empty((len(X), len(A)))
    for s in range(len(A)):  # one segment at a time keeps memory at (n, 3)
        AX = X - A[s]
        t = np.clip(AX @ AB[s] / L2[s], 0.0, 1.0)
        D[:, s] = np.linalg.norm(AX - t[:, None] * AB[s], axis=1)
    return D
