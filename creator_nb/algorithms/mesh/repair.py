"""Repairing a triangle mesh: fill holes, drop degenerate triangles, merge duplicates, keep islands.

Each function returns new arrays (inputs are never changed) and keeps the vertex
order: new vertices go at the end, removed ones close the gap in order, and an
``index`` map from old to new vertex indices is returned where indices change.
"""
from __future__ import annotations

import numpy as np

from creator_nb.algorithms.mesh.check import boundary_loops, duplicate_pairs, vertex_islands

__all__ = ["fill_holes", "remove_degenerate", "merge_duplicates", "keep_islands", "compact"]


def fill_holes(V: np.ndarray, F: np.ndarray, max_size: int | None = None):
    """Close every boundary loop with a fan of triangles around a new centre vertex.

    The fan is oriented like the surrounding triangles (the loop runs along
    their half-edges, the cap runs against it), so a closed, consistently
    oriented surface results from a manifold disc-like hole.

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    max_size : int, optional
        Leave loops with more edges than this open.

    Returns
    -------
    V2 : (n + h, 3) float64
        ``V`` with one centre vertex per filled hole appended.
    F2 : (m + t, 3) int64
    filled : int
        Number of holes filled.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    newV, newF = [V], [F]
    n = len(V)
    filled = 0
    for loop in boundary_loops(F):
        if len(loop) < 3 or (max_size is not None and len(loop) > max_size):
            continue
        c = n + filled
        newV.append(V[loop].mean(axis=0, keepdims=True))
        nxt = np.roll(loop, -1)
        # boundary half-edge a->b belongs to a face; the cap uses b->a
        newF.append(np.column_stack([nxt, loop, np.full(len(loop), c)]))
        filled += 1
    return np.concatenate(newV), np.concatenate(newF).astype(np.int64), filled


def remove_degenerate(V: np.ndarray, F: np.ndarray, faces: np.ndarray):
    """Drop the triangles listed in ``faces``.

    Returns
    -------
    F2 : (m - d, 3) int64
    """
    F = np.asarray(F, dtype=np.int64)
    keep = np.ones(len(F), bool)
    keep[np.asarray(faces, dtype=np.int64)] = False
    return F[keep]


def compact(V: np.ndarray, F: np.ndarray, keep: np.ndarray):
    """Keep the vertices flagged in ``keep`` (in order) and the triangles using only them.

    Returns
    -------
    V2 : (k, 3) float64
    F2 : (m2, 3) int64
    index : (n,) int64
        New index of each old vertex, -1 when removed.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    keep = np.asarray(keep, bool)
    index = np.full(len(V), -1, np.int64)
    index[keep] = np.arange(int(keep.sum()))
    F2 = index[F]
    F2 = F2[(F2 >= 0).all(axis=1)]
    return V[keep], F2, index


def merge_duplicates(V: np.ndarray, F: np.ndarray, tol: float):
    """Weld vertices closer than ``tol`` onto the first of each group; triangles that collapse are dropped.

    Returns
    -------
    V2 : (k, 3) float64
    F2 : (m2, 3) int64
    index : (n,) int64
        New index of each old vertex (copies map to their original).
    """
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    n = len(V)
    pairs = duplicate_pairs(V, tol)
    A = sp.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, lab = connected_components(A, directed=False)
    first = np.full(lab.max() + 1 if n else 0, n, np.int64)
    np.minimum.at(first, lab, np.arange(n))
    target = first[lab]                       # each vertex -> the first vertex of its group
    F2 = target[F]
    F2 = F2[(F2[:, 0] != F2[:, 1]) & (F2[:, 1] != F2[:, 2]) & (F2[:, 2] != F2[:, 0])]
    keep = target == np.arange(n)
    V2, _, index = compact(V, F2, keep)
    F3 = index[F2]
    return V2, F3, index[target]


def keep_islands(V: np.ndarray, F: np.ndarray, min_vertices: int = 0, largest_only: bool = False):
    """Keep the largest island, or the islands with at least ``min_vertices`` vertices.

    Returns
    -------
    V2, F2, index : as :func:`compact`
    """
    lab, count = vertex_islands(len(V), F)
    if count == 0:
        return compact(V, F, np.zeros(len(V), bool))
    sizes = np.bincount(lab[lab >= 0], minlength=count)
    good = (np.arange(count) == np.argmax(sizes)) if largest_only else (sizes >= min_vertices)
    keep = (lab >= 0) & good[np.maximum(lab, 0)]
    return compact(V, F, keep)
