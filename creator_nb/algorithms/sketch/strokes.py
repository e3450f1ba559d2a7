"""Stroke clean-up: arc-length resampling and light smoothing.

The first step of CREATOR's modeling pipeline (creator_report.txt, "2D-to-3D
Modeling System"): raw pointer samples are uneven (slow strokes pile points
up, fast ones leave gaps), so strokes are resampled to an even spacing and
lightly smoothed before contour analysis.
"""
from __future__ import annotations

import igl
import numpy as np
from scipy.ndimage import gaussian_filter1d

__all__ = ["dedupe", "polyline_length", "resample", "smooth", "simplify"]


def dedupe(P: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Drop consecutive points closer than ``tol``.

    Parameters
    ----------
    P : (k, 2) float array

    Returns
    -------
    (j, 2) float array, j <= k
    """
    P = np.asarray(P, dtype=float)
    if len(P) < 2:
        return P.copy()
    step = np.linalg.norm(np.diff(P, axis=0), axis=1)
    keep = np.concatenate([[True], step > tol])
    return P[keep]


def polyline_length(P: np.ndarray, closed: bool = False) -> float:
    """Total length of a polyline (with the closing edge when ``closed``)."""
    P = np.asarray(P, dtype=float)
    if len(P) < 2:
        return 0.0
    Q = np.vstack([P, P[:1]]) if closed else P
    return float(np.linalg.norm(np.diff(Q, axis=0), axis=1).sum())


def resample(P: np.ndarray, spacing: float, closed: bool = False) -> np.ndarray:
    """Resample a polyline at (nearly) even arc-length spacing.

    Parameters
    ----------
    P : (k, 2) float array
        Polyline vertices.
    spacing : float
        Target distance between consecutive output points (> 0).
    closed : bool
        Treat ``P`` as a closed loop (the closing edge is resampled too and
        the output does not repeat its first point).

    Returns
    -------
    (j, 2) float array
        The first point of ``P`` is kept; for an open polyline the last too.
        The spacing is adjusted so the length divides evenly.
    """
    P = dedupe(np.asarray(P, dtype=float))
    if len(P) < 2:
        return P.copy()
    Q = np.vstack([P, P[:1]]) if closed else P
    seg = np.linalg.norm(np.diff(Q, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = s[-1]
    if total <= 0:
        return P[:1].copy()
    n = max(int(round(total / spacing)), 3 if closed else 1)
    if closed:
        t = np.linspace(0.0, total, n, endpoint=False)
    else:
        t = np.linspace(0.0, total, n + 1)
    x = np.interp(t, s, Q[:, 0])
    y = np.interp(t, s, Q[:, 1])
    return np.column_stack([x, y])


def smooth(P: np.ndarray, sigma: float = 1.0, closed: bool = False) -> np.ndarray:
    """Gaussian smoothing of a polyline's coordinates along its length.

    Parameters
    ----------
    P : (k, 2) float array
        Evenly spaced points (see :func:`resample`).
    sigma : float
        Standard deviation in samples. 0 returns a copy.
    closed : bool
        Wrap around (closed loop) or keep the end points fixed (open).

    Returns
    -------
    (k, 2) float array
    """
    P = np.asarray(P, dtype=float)
    if sigma <= 0 or len(P) < 3:
        return P.copy()
    if closed:
        return gaussian_filter1d(P, sigma, axis=0, mode="wrap")
    out = gaussian_filter1d(P, sigma, axis=0, mode="nearest")
    out[0], out[-1] = P[0], P[-1]
    return out


def simplify(P: np.ndarray, tol: float, max_points: int = 4096) -> np.ndarray:
    """Bound a raw stroke's size before any quadratic work sees it.

    First Ramer-Douglas-Peucker simplification within ``tol`` (libigl's
    ``ramer_douglas_peucker``: drops points that add nothing, e.g. the 10^5
    samples of a slow, clean stroke); then, if more than ``max_points``
    remain (a noisy stroke whose jitter exceeds ``tol``), a box filter over
    consecutive points and decimation to ``max_points`` points, which
    averages the jitter away instead of keeping it.

    Parameters
    ----------
    P : (k, 2) float array
        Finite points in drawing order.
    tol : float
        RDP tolerance in the points' units (> 0).
    max_points : int
        Most points returned (>= 3).

    Returns
    -------
    (j, 2) float array, j <= max(k, 1), j <= max_points
        A new array; the first and last points are kept.
    """
    P = dedupe(np.asarray(P, dtype=float))
    if len(P) < 3:
        return P.copy()
    if tol > 0 and len(P) > 8:
        S, _ = igl.ramer_douglas_peucker(np.ascontiguousarray(P), float(tol))
        P = np.asarray(S, dtype=float)
    max_points = max(int(max_points), 3)
    if len(P) <= max_points:
        return P.copy()
    w = int(np.ceil(len(P) / (max_points - 2)))
    inner = P[1:-1]
    n = len(inner) // w * w
    body = inner[:n].reshape(-1, w, 2).mean(axis=1)
    tail = inner[n:].mean(axis=0, keepdims=True) if n < len(inner) else np.zeros((0, 2))
    return np.vstack([P[:1], body, tail, P[-1:]])
