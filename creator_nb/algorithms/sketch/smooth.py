"""Laplacian smoothing that does not shrink: the HC algorithm.

CREATOR (creator_report.txt, "Mesh Inflation & Laplacian smoothing", ref. [15])
smooths the inflated mesh with the improved Laplacian smoothing of Vollmer,
Mencl & Mueller (1999). Plain umbrella smoothing pulls every vertex towards
its neighbours' centroid and so shrinks the shape; HC ("Humphrey's classes")
pushes each vertex back by a blend of its own and its neighbours' displacement
from the previous and original positions. Vertices flagged as fixed (the
outline, which is the model's silhouette) do not move.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__ = ["adjacency", "uniform_laplacian_smooth", "hc_smooth"]


def adjacency(F: np.ndarray, n: int) -> sp.csr_matrix:
    """Symmetric 0/1 vertex adjacency of a triangle mesh.

    Parameters
    ----------
    F : (m, 3) int array
    n : int
        Number of vertices.

    Returns
    -------
    (n, n) scipy.sparse.csr_matrix of float
    """
    F = np.asarray(F, dtype=np.int64)
    # each edge in both directions at once; duplicates (an edge's two triangles) sum, then become 1
    i = np.concatenate([F[:, 0], F[:, 1], F[:, 2], F[:, 1], F[:, 2], F[:, 0]])
    j = np.concatenate([F[:, 1], F[:, 2], F[:, 0], F[:, 0], F[:, 1], F[:, 2]])
    A = sp.csr_matrix((np.ones(len(i)), (i, j)), shape=(n, n))
    A.sum_duplicates()
    A.data[:] = 1.0
    return A


def _setup(V, F, fixed):
    """Positions as floats, adjacency, degrees, and which vertices may move."""
    V = np.asarray(V, dtype=float)
    A = adjacency(F, len(V))
    deg = np.asarray(A.sum(axis=1)).ravel()
    free = np.ones(len(V), bool) if fixed is None else ~np.asarray(fixed, bool)
    return V, A, deg, free & (deg > 0)


def uniform_laplacian_smooth(V, F, iterations=10, lam=0.5, fixed=None):
    """Plain umbrella smoothing (shrinks; kept as the reference HC is compared with).

    Parameters
    ----------
    V : (n, 3) float array
    F : (m, 3) int array
    iterations : int
    lam : float
        Step towards the neighbours' centroid, 0..1.
    fixed : (n,) bool array, optional

    Returns
    -------
    (n, 3) float array
    """
    V, A, deg, free = _setup(V, F, fixed)
    P = V.copy()
    for _ in range(iterations):
        avg = (A @ P) / np.maximum(deg, 1)[:, None]
        P[free] += lam * (avg[free] - P[free])
    return P


def hc_smooth(V, F, iterations=10, alpha=0.0, beta=0.5, fixed=None):
    """HC Laplacian smoothing (Vollmer, Mencl & Mueller 1999).

    Parameters
    ----------
    V : (n, 3) float array
        Vertex positions (not modified).
    F : (m, 3) int array
    iterations : int
    alpha : float
        Pull towards the original positions, 0..1 (0 in the paper's examples).
    beta : float
        Weight of a vertex's own correction against its neighbours', 0..1.
    fixed : (n,) bool array, optional
        Vertices that stay where they are.

    Returns
    -------
    (n, 3) float array
    """
    O, A, deg, free = _setup(V, F, fixed)
    # the umbrella operator with the fixed rows dropped (S) and with them kept as identity (T)
    keep = sp.diags(free / np.maximum(deg, 1))
    S = (keep @ A).tocsr()
    T = S + sp.diags((~free).astype(float))
    P = O.copy()
    held = ~free
    for _ in range(int(iterations)):
        Q = P
        P = T @ Q
        Bc = P - (alpha * O + (1.0 - alpha) * Q)
        Bc[held] = 0.0
        P = P - (beta * Bc + (1.0 - beta) * (S @ Bc))
    return P
