"""Winding numbers of points with respect to closed polygons.

Implements the winding-number point-in-polygon test of Alciatore & Miranda
(1995), the test CREATOR (creator_report.txt, "Contour Analysis", ref. [17])
uses to decide which edge points of a new stroke lie inside the previous
polygon. Vectorised over points and edges.
"""
from __future__ import annotations

import numpy as np

__all__ = ["winding_number", "signed_area", "points_inside"]

_CHUNK = 1 << 22  # points x edges evaluated at once


def signed_area(P: np.ndarray) -> float:
    """Signed area of a closed polygon (shoelace).

    Parameters
    ----------
    P : (k, 2) float array
        Vertices in order; the closing edge back to ``P[0]`` is implied.

    Returns
    -------
    float
        Positive for counter-clockwise in a y-up frame (clockwise on a
        y-down canvas).
    """
    P = np.asarray(P, dtype=float)
    x, y = P[:, 0], P[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def winding_number(Q: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Winding number of each query point around a closed polygon.

    A sweep in y: with the queries sorted by y, the queries an edge can cross
    (``min(ay, by) <= qy < max(ay, by)``) are one contiguous run, found by
    binary search, so only (query, edge) pairs that straddle the edge's
    height are tested: about (queries x edges a horizontal line meets)
    instead of (queries x edges).

    Parameters
    ----------
    Q : (m, 2) float array
        Query points.
    P : (k, 2) float array
        Polygon vertices in order (closing edge implied). May self-cross.

    Returns
    -------
    (m,) int array
        How many times the polygon winds around each point, counter-clockwise
        positive in a y-up frame. Zero means outside. Points exactly on an
        edge get the count of one of the two sides.
    """
    Q = np.asarray(Q, dtype=float).reshape(-1, 2)
    P = np.asarray(P, dtype=float).reshape(-1, 2)
    out = np.zeros(len(Q), dtype=np.int64)
    if len(P) < 3 or len(Q) == 0:
        return out
    a = P
    b = np.roll(P, -1, axis=0)
    order = np.argsort(Q[:, 1], kind="stable")
    qs = Q[order]
    lo = np.searchsorted(qs[:, 1], np.minimum(a[:, 1], b[:, 1]), side="left")
    hi = np.searchsorted(qs[:, 1], np.maximum(a[:, 1], b[:, 1]), side="left")
    count = hi - lo
    acc = np.zeros(len(Q), dtype=np.int64)
    done = 0
    edges = np.flatnonzero(count)
    while done < len(edges):  # bounded batches of (query, edge) pairs
        c = np.cumsum(count[edges[done:]])
        stop = done + max(1, int(np.searchsorted(c, _CHUNK, side="right")))
        e = edges[done:stop]
        k = count[e]
        ei = np.repeat(e, k)
        start = np.repeat(np.cumsum(k) - k, k)
        qi = np.repeat(lo[e], k) + (np.arange(int(k.sum())) - start)
        ax, ay, bx, by = a[ei, 0], a[ei, 1], b[ei, 0], b[ei, 1]
        qx, qy = qs[qi, 0], qs[qi, 1]
        # cross > 0: the point is left of edge a->b; the run holds min(ay, by) <= qy < max(ay, by)
        cross = (bx - ax) * (qy - ay) - (qx - ax) * (by - ay)
        up = (by > ay) & (cross > 0)
        down = (by < ay) & (cross < 0)
        acc += np.bincount(qi, weights=up.astype(np.int64) - down.astype(np.int64),
                           minlength=len(Q)).astype(np.int64)
        done = stop
    out[order] = acc
    return out


def _winding_number_dense(Q: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Every (query, edge) pair tested: the reference :func:`winding_number` is checked against."""
    Q = np.asarray(Q, dtype=float).reshape(-1, 2)
    P = np.asarray(P, dtype=float).reshape(-1, 2)
    out = np.zeros(len(Q), dtype=np.int64)
    if len(P) < 3 or len(Q) == 0:
        return out
    a = P
    b = np.roll(P, -1, axis=0)
    ax, ay, bx, by = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
    step = max(1, _CHUNK // len(P))
    for s in range(0, len(Q), step):
        qx = Q[s:s + step, 0:1]
        qy = Q[s:s + step, 1:2]
        cross = (bx - ax) * (qy - ay) - (qx - ax) * (by - ay)
        up = (ay <= qy) & (by > qy) & (cross > 0)
        down = (ay > qy) & (by <= qy) & (cross < 0)
        out[s:s + step] = up.sum(axis=1) - down.sum(axis=1)
    return out


def points_inside(Q: np.ndarray, loops) -> np.ndarray:
    """Whether points lie inside a shape given by loops (non-zero rule).

    Parameters
    ----------
    Q : (m, 2) float array
    loops : list of (k, 2) float arrays
        Outer loops counter-clockwise, holes clockwise (y-up sense), as
        returned by :func:`creator_nb.algorithms.sketch.contour.union_strokes`.

    Returns
    -------
    (m,) bool array
    """
    total = np.zeros(len(np.asarray(Q).reshape(-1, 2)), dtype=np.int64)
    for L in loops:
        total += winding_number(Q, L)
    return total != 0
