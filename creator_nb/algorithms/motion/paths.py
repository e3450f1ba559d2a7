"""Motion paths: checking, mid-point smoothing, arc-length timing and facing.

CREATOR (Zhou et al., *CREATOR: sketch-based 3D modeling and animation in
augmented reality*, "AR System 1. Motion Path", Fig. 8) records the phone's
positions as a 3-D path for the model and, "to avoid the turbulence effect
caused by sudden track loss and hand shaking", smooths it with "a simple
mid-point smoothing method" once the user finishes drawing. Here that is
corner cutting: each pass replaces the path's interior by the mid-points of its
segments, keeping both ends, so jitter halves in amplitude per pass while the
path keeps its start and end.

A path is ``P (k, 3) float64`` in world units (y up, the ground is the x-z
plane). The model moves along it at constant speed (arc-length timing) and
turns about y to face along the tangent; its own forward direction is +z.
"""
from __future__ import annotations

import numpy as np

from creator_nb.constants import ROUNDING, SAME_POINT, TINY
from creator_nb.errors import AnimationError

__all__ = ["clean_path", "check_path", "midpoint_smooth", "arc_length", "resample",
           "point_at", "tangent_at", "facing_quaternions", "arc_length_times"]


#: A crossing enclosing less than this fraction of the path's length is jitter, not a loop.
LOOP_FRACTION = 0.05


def clean_path(P):
    """Validate a path and drop consecutive repeated points.

    Parameters
    ----------
    P : (k, 2) or (k, 3) array_like
        Points; 2-D points are taken as ground-plane ``(x, z)`` at ``y = 0``.

    Returns
    -------
    (k', 3) float64
        A copy without consecutive duplicates, ``k' >= 2``.

    Raises
    ------
    AnimationError
        Not a (k, 3) array of finite numbers, or fewer than two distinct points.
    """
    P = np.asarray(P, dtype=float)
    if P.ndim != 2 or P.shape[1] not in (2, 3):
        raise AnimationError(f"a motion path must be a (k, 3) array of x, y, z points; got shape "
                             f"{P.shape}.", "Pass a list of (x, y, z) points in world units.")
    if P.shape[1] == 2:
        P = np.column_stack([P[:, 0], np.zeros(len(P)), P[:, 1]])
    if not np.all(np.isfinite(P)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(P), axis=1))[0])
        raise AnimationError(f"point {bad} of the motion path is not a finite number.",
                             "Remove it or draw the path again.")
    if len(P) == 0:
        raise AnimationError("the motion path has no points.", "Draw a path with at least two points.")
    scale = max(float(np.linalg.norm(P.max(0) - P.min(0))), TINY)
    step = np.linalg.norm(np.diff(P, axis=0), axis=1)
    keep = np.concatenate([[True], step > SAME_POINT * scale])   # repeated points merge
    P = P[keep]
    if len(P) < 2:
        raise AnimationError("the motion path is a single point: the model would not move.",
                             "Draw a path with at least two different points.",
                             where=tuple(P[0]))
    return P


def _crossings(Q, arc=None, min_loop=0.0):
    """Pairs of non-adjacent segments of a 2-D polyline that cross or touch.

    Crossings enclosing less than ``min_loop`` of arc length (``arc``: cumulative
    arc length per point) are ignored. Returns the first crossing as
    ``(i, j, u)`` (segment i, segment j, fraction along i) or None.
    """
    a, b = Q[:-1], Q[1:]
    n = len(a)
    if n < 3:
        return None
    d = b - a
    scale = max(float(np.abs(Q).max()), 1.0)
    eps = ROUNDING * scale * scale

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - \
               (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    chunk = max(1, 2_000_000 // n)
    for s in range(0, n, chunk):
        i = np.arange(s, min(n, s + chunk))[:, None]
        j = np.arange(n)[None, :]
        mask = j > i + 1
        if arc is not None and min_loop > 0:
            mask &= (arc[np.minimum(j, n)] - arc[np.minimum(i + 1, n)]) >= min_loop
        ii, jj = np.nonzero(mask)
        ii = ii + s
        if ii.size == 0:
            continue
        o1 = orient(a[ii], b[ii], a[jj])
        o2 = orient(a[ii], b[ii], b[jj])
        o3 = orient(a[jj], b[jj], a[ii])
        o4 = orient(a[jj], b[jj], b[ii])
        hit = (o1 * o2 <= eps) & (o3 * o4 <= eps) & \
              ~((np.abs(o1) <= eps) & (np.abs(o2) <= eps))   # collinear: handled separately
        if np.any(hit):
            k = int(np.flatnonzero(hit)[0])
            i0, j0 = int(ii[k]), int(jj[k])
            den = d[i0, 0] * d[j0, 1] - d[i0, 1] * d[j0, 0]
            w = a[j0] - a[i0]
            u = 0.0 if abs(den) < TINY else (w[0] * d[j0, 1] - w[1] * d[j0, 0]) / den
            return i0, j0, float(np.clip(u, 0, 1))
    return None


def check_path(P, allow_loops=False, min_loop=LOOP_FRACTION):
    """Validate a motion path: finite, at least two points, no loops.

    Parameters
    ----------
    P : (k, 3) array_like
    allow_loops : bool
        Accept a path that crosses itself (on the ground plane) or closes.
    min_loop : float
        Loops shorter than this fraction of the path's length are hand shake,
        not loops (smoothing removes them); they are accepted.

    Returns
    -------
    (k', 3) float64
        The cleaned path (see :func:`clean_path`).

    Raises
    ------
    AnimationError
        With ``where`` the crossing point ``(x, y, z)`` for a loop.
    """
    P = clean_path(P)
    if allow_loops:
        return P
    length = arc_length(P)[-1]
    if len(P) > 2 and np.linalg.norm(P[-1] - P[0]) <= 1e-6 * length:
        raise AnimationError("the motion path is closed: it ends where it starts.",
                             "Draw an open path, or pass allow_loops=True to go round it.",
                             where=tuple(P[0]))
    found = _crossings(P[:, [0, 2]], arc_length(P), min_loop * length)
    if found is not None:
        i, j, u = found
        x = P[i] + u * (P[i + 1] - P[i])
        raise AnimationError(
            f"the motion path crosses itself (segment {i} meets segment {j}) and makes a loop.",
            "Draw a path that does not cross itself, or pass allow_loops=True.", where=tuple(x))
    return P


def midpoint_smooth(P, iterations=3):
    """CREATOR's mid-point smoothing of a drawn path, ends kept.

    Each pass maps ``p_0, ..., p_{k-1}`` to ``p_0, (p_0+p_1)/2, ...,
    (p_{k-2}+p_{k-1})/2, p_{k-1}``: ``k + 1`` points.

    Parameters
    ----------
    P : (k, 3) array_like
    iterations : int
        Number of passes (0 returns a cleaned copy).

    Returns
    -------
    (k + iterations, 3) float64 (fewer when repeated points were dropped)
    """
    P = clean_path(P)
    if int(iterations) != iterations or iterations < 0:
        raise AnimationError(f"iterations must be a whole number >= 0, got {iterations!r}.")
    for _ in range(int(iterations)):
        P = np.concatenate([P[:1], 0.5 * (P[:-1] + P[1:]), P[-1:]])
    return P


def arc_length(P):
    """Cumulative arc length at each point.

    Parameters
    ----------
    P : (k, 3) array_like

    Returns
    -------
    (k,) float64
        ``s[0] = 0``, ``s[-1]`` the length.
    """
    P = np.asarray(P, dtype=float)
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])


def point_at(P, u):
    """Points at arc-length fractions ``u`` in [0, 1] (clamped).

    Parameters
    ----------
    P : (k, 3) array_like
    u : float or (s,) array_like

    Returns
    -------
    (3,) or (s, 3) float64
    """
    P = clean_path(P)
    s = arc_length(P)
    uu = np.clip(np.asarray(u, dtype=float), 0.0, 1.0) * s[-1]
    return np.stack([np.interp(uu, s, P[:, c]) for c in range(3)], axis=-1)


def resample(P, n):
    """``n`` points evenly spaced in arc length, ends kept.

    Parameters
    ----------
    P : (k, 3) array_like
    n : int, >= 2

    Returns
    -------
    (n, 3) float64
    """
    if int(n) < 2:
        raise AnimationError(f"resampling needs at least 2 points, got {n!r}.")
    return point_at(P, np.linspace(0.0, 1.0, int(n)))


def tangent_at(P, u):
    """Unit tangents at arc-length fractions ``u``, continuous along the path.

    Vertex tangents are the normalised sum of the two adjacent unit segment
    directions; between vertices they are interpolated and renormalised, so the
    model turns smoothly at corners instead of snapping.

    Parameters
    ----------
    P : (k, 3) array_like
    u : float or (s,) array_like

    Returns
    -------
    (3,) or (s, 3) float64
    """
    P = clean_path(P)
    seg = np.diff(P, axis=0)
    seg = seg / np.linalg.norm(seg, axis=1, keepdims=True)
    vt = np.concatenate([seg[:1], seg[:-1] + seg[1:], seg[-1:]])
    n = np.linalg.norm(vt, axis=1, keepdims=True)
    # a full reversal (cusp) has no bisector: use the incoming direction
    vt = np.where(n > 1e-9, vt / np.maximum(n, TINY), np.concatenate([seg[:1], seg])[:len(vt)])
    s = arc_length(P)
    uu = np.clip(np.asarray(u, dtype=float), 0.0, 1.0) * s[-1]
    T = np.stack([np.interp(uu, s, vt[:, c]) for c in range(3)], axis=-1)
    nT = np.linalg.norm(T, axis=-1, keepdims=True)
    return T / np.maximum(nT, TINY)


def facing_quaternions(T, forward=(0.0, 0.0, 1.0)):
    """Rotations about +y turning ``forward`` to face along the tangents.

    Only the ground-plane part of the tangent counts (the model stays upright);
    a vertical tangent keeps the previous heading (the first one: no turn).

    Parameters
    ----------
    T : (s, 3) array_like
        Tangents.
    forward : (3,) array_like
        The model's own forward direction, in the ground plane.

    Returns
    -------
    (s, 4) float64
        Quaternions ``(x, y, z, w)``.
    """
    T = np.atleast_2d(np.asarray(T, dtype=float))
    f = np.asarray(forward, dtype=float)
    yaw_f = np.arctan2(f[0], f[2])
    flat = np.hypot(T[:, 0], T[:, 2]) > 1e-9
    yaw = np.arctan2(T[:, 0], T[:, 2]) - yaw_f
    if not np.any(flat):
        yaw[:] = 0.0
    else:
        idx = np.where(flat, np.arange(len(T)), -1)
        idx = np.maximum.accumulate(idx)
        idx[idx < 0] = np.flatnonzero(flat)[0]
        yaw = yaw[idx]
    yaw = np.unwrap(yaw)
    half = 0.5 * yaw
    return np.column_stack([np.zeros_like(half), np.sin(half), np.zeros_like(half), np.cos(half)])


def arc_length_times(P, duration):
    """Times at which a constant-speed traversal reaches each point.

    Parameters
    ----------
    P : (k, 3) array_like
    duration : float, > 0
        Seconds from start to end.

    Returns
    -------
    (k,) float64
        From 0 to ``duration``, proportional to the arc length.
    """
    if not (np.isfinite(duration) and duration > 0):
        raise AnimationError(f"a motion path's duration must be a positive number of seconds, "
                             f"got {duration!r}.")
    s = arc_length(clean_path(P))
    return duration * s / s[-1]
