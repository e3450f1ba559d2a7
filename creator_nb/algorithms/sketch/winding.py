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
    ax, ay, bx, by = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
    step = max(1, _CHUNK // len(P))
    for s in range(0, len(Q), step):
        qx = Q[s:s + step, 0:1]
        qy = Q[s:s + step, 1:2]
        # cross > 0: the point is left of edge a->b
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
