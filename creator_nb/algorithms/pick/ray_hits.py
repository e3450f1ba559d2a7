"""Ray hits: where a mouse ray first meets spheres, capped cylinders and rectangles.

What a browser's picker (three.js ``Raycaster``) would report for simple handle
shapes, computed in the kernel from the pointer's pixel: used to say which handle a
press *would* grab before the user presses (hover highlighting), without a picker
message per mouse move. The shapes are exact (a sphere, not its tessellation), so a
pixel on a handle's silhouette may differ from the browser's by a fraction of a
facet.

Every function returns the ray parameters ``t`` (distance along the unit ray
direction from its origin) of the first hit in front of the origin, ``inf`` for a
miss, and ``0`` when the origin lies inside the shape. Inputs are never mutated.
"""
from __future__ import annotations

import numpy as np

__all__ = ["ray_capped_cylinder_hits", "ray_rectangle_hits", "ray_sphere_hits"]

_EPS = 1e-12


def _ray(origin, direction):
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    d = np.asarray(direction, dtype=np.float64).reshape(3)
    n = float(np.linalg.norm(d))
    if not np.isfinite(n) or n < _EPS:
        raise ValueError(f"a ray direction must be a finite non-zero vector, got {d.tolist()}")
    return o, d / n


def ray_sphere_hits(origin, direction, centers, radii) -> np.ndarray:
    """First hits of a ray with spheres.

    Parameters
    ----------
    origin, direction : (3,) array_like
        The ray (the direction need not be unit).
    centers : (k, 3) array_like
    radii : float or (k,) array_like

    Returns
    -------
    t : (k,) float64
        Distance to the first hit along the ray, ``inf`` where it misses.
    """
    o, d = _ray(origin, direction)
    C = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    r = np.broadcast_to(np.asarray(radii, dtype=np.float64), (len(C),))
    w = C - o
    b = w @ d                                   # distance to the closest approach
    q = np.einsum("ij,ij->i", w, w) - b * b     # squared distance of the centre from the line
    h2 = r * r - q
    t = np.full(len(C), np.inf)
    hit = h2 >= 0
    h = np.sqrt(np.where(hit, h2, 0.0))
    near, far = b - h, b + h
    t = np.where(hit & (far >= -1e-9 * np.maximum(1.0, r)), np.maximum(near, 0.0), t)   # on the surface: inside
    return t


def ray_capped_cylinder_hits(origin, direction, a, b, radii) -> np.ndarray:
    """First hits of a ray with closed cylinders (three.js ``CylinderGeometry``, not open ended).

    Parameters
    ----------
    origin, direction : (3,) array_like
    a, b : (k, 3) array_like
        The centres of each cylinder's two caps.
    radii : float or (k,) array_like

    Returns
    -------
    t : (k,) float64
    """
    o, d = _ray(origin, direction)
    A = np.asarray(a, dtype=np.float64).reshape(-1, 3)
    B = np.asarray(b, dtype=np.float64).reshape(-1, 3)
    r = np.broadcast_to(np.asarray(radii, dtype=np.float64), (len(A),))
    out = np.full(len(A), np.inf)
    for i in range(len(A)):
        axis = B[i] - A[i]
        length = float(np.linalg.norm(axis))
        if length < _EPS:
            continue
        u = axis / length
        # the slab between the caps: s(t) = (o + t d - A) . u in [0, length]
        s0, ds = float((o - A[i]) @ u), float(d @ u)
        if abs(ds) < _EPS:
            if not 0.0 <= s0 <= length:
                continue
            lo, hi = -np.inf, np.inf
        else:
            t1, t2 = (0.0 - s0) / ds, (length - s0) / ds
            lo, hi = min(t1, t2), max(t1, t2)
        # the infinite cylinder: |(o + t d - A) - s(t) u| <= r
        p, v = (o - A[i]) - s0 * u, d - ds * u
        qa, qb, qc = float(v @ v), 2.0 * float(p @ v), float(p @ p) - r[i] * r[i]
        if qa < _EPS:
            if qc > 0:
                continue
            c_lo, c_hi = -np.inf, np.inf
        else:
            disc = qb * qb - 4.0 * qa * qc
            if disc < 0:
                continue
            sq = np.sqrt(disc)
            c_lo, c_hi = (-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)
        enter, leave = max(lo, c_lo), min(hi, c_hi)
        if enter <= leave and leave >= -1e-9 * max(1.0, length):   # an origin on the surface counts as inside
            out[i] = max(enter, 0.0)
    return out


def ray_rectangle_hits(origin, direction, centers, u, v) -> np.ndarray:
    """Hits of a ray with flat rectangles, seen from either side (three.js ``DoubleSide``).

    Parameters
    ----------
    origin, direction : (3,) array_like
    centers : (k, 3) array_like
    u, v : (k, 3) array_like
        Half the rectangle's sides, as vectors (perpendicular to each other).

    Returns
    -------
    t : (k,) float64
    """
    o, d = _ray(origin, direction)
    C = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    U = np.asarray(u, dtype=np.float64).reshape(-1, 3)
    V = np.asarray(v, dtype=np.float64).reshape(-1, 3)
    n = np.cross(U, V)
    denom = n @ d
    t = np.full(len(C), np.inf)
    ok = np.abs(denom) > _EPS
    tt = np.where(ok, np.einsum("ij,ij->i", C - o, n) / np.where(ok, denom, 1.0), -1.0)
    P = o + tt[:, None] * d - C
    su = np.einsum("ij,ij->i", P, U) / np.maximum(np.einsum("ij,ij->i", U, U), _EPS)
    sv = np.einsum("ij,ij->i", P, V) / np.maximum(np.einsum("ij,ij->i", V, V), _EPS)
    inside = ok & (tt >= 0) & (np.abs(su) <= 1.0) & (np.abs(sv) <= 1.0)
    return np.where(inside, tt, t)
