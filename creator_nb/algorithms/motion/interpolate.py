"""Interpolation of keyframes: slerp for rotations, lerp and Catmull-Rom for positions.

Quaternions are ``(x, y, z, w)``, scalar last (as scipy, three.js and glTF).
Keys are ``times (m,)`` strictly increasing seconds and ``values (m, ..., d)``;
:func:`sample_keys` evaluates them at any times, holding the first and last key
outside their range, and returns a key's value exactly at its own time.

CREATOR (Zhou et al., *CREATOR: sketch-based 3D modeling and animation in
augmented reality*) computes the frames between keys by spherical linear
interpolation (Shoemake, *Animating rotation with quaternion curves*, 1985).
"""
from __future__ import annotations

import numpy as np

from creator_nb.constants import ZERO_NORM
from creator_nb.errors import AnimationError

__all__ = ["KINDS", "normalize_quaternions", "slerp", "lerp", "catmull_rom", "key_segments",
           "sample_keys"]

#: Interpolation kinds understood by :func:`sample_keys`.
KINDS = ("linear", "slerp", "catmull_rom", "step")

#: Below this angle (radians) slerp falls back to a normalised lerp, which is
#: then exact to float precision and avoids dividing by sin(angle) ~ 0.
_SMALL_ANGLE = 1e-6


def normalize_quaternions(q):
    """Unit quaternions with ``w >= 0`` (one representative of each rotation).

    Parameters
    ----------
    q : (..., 4) array_like
        Quaternions ``(x, y, z, w)``, any non-zero length.

    Returns
    -------
    (..., 4) float64
    """
    q = np.asarray(q, dtype=float)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n < ZERO_NORM) or not np.all(np.isfinite(q)):
        raise AnimationError("a quaternion is zero or not finite.",
                           "Rotations are (x, y, z, w) with a non-zero length; identity is (0, 0, 0, 1).")
    q = q / n
    return np.where(q[..., 3:4] < 0, -q, q)


def slerp(q0, q1, t):
    """Spherical linear interpolation along the shortest arc.

    Parameters
    ----------
    q0, q1 : (..., 4) array_like
        Unit quaternions ``(x, y, z, w)``; they broadcast together.
    t : float or (...,) array_like
        Fraction in [0, 1]; broadcasts against the leading shape of ``q0``.

    Returns
    -------
    (..., 4) float64
        Unit quaternions. ``t = 0`` gives ``q0`` and ``t = 1`` gives ``q1``
        (up to sign when ``q1`` lies on the far hemisphere: ``-q1`` is the same
        rotation, and the path taken is the short one).
    """
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    for name, q in (("q0", q0), ("q1", q1)):
        if q.shape[-1:] != (4,) or not np.isfinite(q).all() or (np.linalg.norm(q, axis=-1) < ZERO_NORM).any():
            raise AnimationError(f"{name} must hold finite, non-zero quaternions (x, y, z, w); got shape "
                                 f"{q.shape}.", "Use unit quaternions, e.g. scipy's Rotation.as_quat().")
    t = np.asarray(t, dtype=float)[..., None]
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(dot < 0, -q1, q1)          # shortest path
    dot = np.clip(np.abs(dot), 0.0, 1.0)
    theta = np.arccos(dot)
    small = theta < _SMALL_ANGLE
    sin_theta = np.where(small, 1.0, np.sin(theta))
    w0 = np.where(small, 1.0 - t, np.sin((1.0 - t) * theta) / sin_theta)
    w1 = np.where(small, t, np.sin(t * theta) / sin_theta)
    out = w0 * q0 + w1 * q1
    out = out / np.linalg.norm(out, axis=-1, keepdims=True)
    # exact endpoints (no rounding drift at the keys themselves)
    out = np.where(t == 0, q0 / np.linalg.norm(q0, axis=-1, keepdims=True), out)
    out = np.where(t == 1, q1 / np.linalg.norm(q1, axis=-1, keepdims=True), out)
    return out


def lerp(a, b, t):
    """Linear interpolation ``a + t (b - a)``.

    Parameters
    ----------
    a, b : (..., d) array_like
    t : float or (...,) array_like
        Broadcasts against the leading shape of ``a``.

    Returns
    -------
    (..., d) float64
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    t = np.asarray(t, dtype=float)[..., None]
    return a + t * (b - a)


def catmull_rom(p0, p1, p2, p3, t):
    """Uniform Catmull-Rom spline between ``p1`` (t=0) and ``p2`` (t=1).

    Catmull and Rom, *A class of local interpolating splines*, 1974. The curve
    passes through every key, with tangents ``(p2 - p0) / 2`` at ``p1`` and
    ``(p3 - p1) / 2`` at ``p2``.

    Parameters
    ----------
    p0, p1, p2, p3 : (..., d) array_like
    t : float or (...,) array_like

    Returns
    -------
    (..., d) float64
    """
    p0, p1, p2, p3 = (np.asarray(p, dtype=float) for p in (p0, p1, p2, p3))
    t = np.asarray(t, dtype=float)[..., None]
    t2, t3 = t * t, t * t * t
    return 0.5 * ((2.0 * p1) + (-p0 + p2) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
                  + (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3)


def _check_keys(times, values):
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)
    if times.ndim != 1 or times.size == 0:
        raise AnimationError("there are no keys to interpolate.",
                           "Set at least one key first.")
    if values.shape[0] != times.size:
        raise AnimationError(f"{times.size} key times but {values.shape[0]} key values.",
                           "Give one value per key time.")
    if not (np.all(np.isfinite(times)) and np.all(np.isfinite(values))):
        raise AnimationError("a key time or value is not a finite number.")
    if np.any(np.diff(times) <= 0):
        raise AnimationError("key times must increase strictly.",
                           "Sort the keys and merge keys set at the same time.")
    return times, values


def key_segments(times, t):
    """For each query time, the key segment it falls in and the fraction along it.

    Parameters
    ----------
    times : (m,) float, strictly increasing
    t : (s,) float

    Returns
    -------
    i : (s,) int64
        Index of the segment's first key, in ``[0, max(m - 2, 0)]``.
    u : (s,) float64
        Fraction in [0, 1] (clamped outside the keys' range).
    """
    times = np.asarray(times, dtype=float)
    t = np.asarray(t, dtype=float)
    m = times.size
    if m == 1:
        return np.zeros(t.shape, np.int64), np.zeros(t.shape)
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, m - 2)
    u = (t - times[i]) / (times[i + 1] - times[i])
    return i.astype(np.int64), np.clip(u, 0.0, 1.0)


def sample_keys(times, values, t, kind="linear"):
    """Evaluate keys at times ``t``.

    Parameters
    ----------
    times : (m,) array_like
        Strictly increasing key times (seconds).
    values : (m, ..., d) array_like
        Key values: positions (``d`` any) or quaternions (``d = 4``) for
        ``kind='slerp'``.
    t : float or (s,) array_like
        Query times; outside ``[times[0], times[-1]]`` the end keys hold.
    kind : {'linear', 'slerp', 'catmull_rom', 'step'}
        ``catmull_rom`` on quaternions (``d = 4``, values are kept on one
        hemisphere and renormalised) gives smooth rotations through the keys.

    Returns
    -------
    (s, ..., d) float64, or (..., d) for a scalar ``t``.
    """
    if kind not in KINDS:
        raise AnimationError(f"unknown interpolation {kind!r}.", f"Use one of {KINDS}.")
    times, values = _check_keys(times, values)
    if values.ndim == 1:
        return sample_keys(times, values[:, None], t, kind)[..., 0]
    scalar = np.ndim(t) == 0
    tq = np.atleast_1d(np.asarray(t, dtype=float))
    if not np.all(np.isfinite(tq)):
        raise AnimationError("a sample time is not a finite number.")
    quat = kind == "slerp" or (kind == "catmull_rom" and values.shape[-1] == 4
                               and np.allclose(np.linalg.norm(values, axis=-1), 1.0, atol=1e-6))
    exact = values
    if quat:
        normalize_quaternions(values)      # raises on zero / non-finite quaternions
        values = values / np.linalg.norm(values, axis=-1, keepdims=True)
        exact = values
        # keep consecutive keys on one hemisphere so every segment is the short arc
        flips = np.cumprod(np.where(np.sum(values[1:] * values[:-1], axis=-1) < 0, -1.0, 1.0),
                           axis=0)
        values = values.copy()
        values[1:] *= flips[..., None]
    m = times.size
    i, u = key_segments(times, tq)
    extra = (1,) * (values.ndim - 1)
    ub = u.reshape(u.shape + extra[:-1]) if values.ndim > 2 else u
    if m == 1:
        out = np.broadcast_to(values[0], (tq.size,) + values.shape[1:]).copy()
    elif kind == "step":
        out = values[np.where(u >= 1.0, i + 1, i)]
    elif kind == "slerp":
        out = slerp(values[i], values[i + 1], np.broadcast_to(ub, values[i].shape[:-1]))
    elif kind == "linear":
        out = lerp(values[i], values[i + 1], np.broadcast_to(ub, values[i].shape[:-1]))
    else:
        # end keys are mirrored so the curve starts and ends with a one-sided tangent
        ext = np.concatenate([2 * values[:1] - values[1:2], values, 2 * values[-1:] - values[-2:-1]])
        out = catmull_rom(ext[i], ext[i + 1], ext[i + 2], ext[i + 3],
                          np.broadcast_to(ub, values[i].shape[:-1]))
        if quat:
            out = out / np.linalg.norm(out, axis=-1, keepdims=True)
    # a key's own time gives its value exactly
    hit = np.isin(tq, times)
    if np.any(hit):
        out[hit] = exact[np.searchsorted(times, tq[hit])]
    return out[0] if scalar else out
