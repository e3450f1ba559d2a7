"""Parts drawn over the body: inflated apart, placed in depth, joined (Monster Mash's layers).

Dvorožňák, Sýkora, Curtis, Curless, Sorkine-Hornung and Salesin, "Monster Mash:
a single-view approach to casual 3D modeling and animation": the user draws the
character part by part, and a part drawn over another one is given a depth
order, in front of it or behind it. Each part is inflated from its own outline
and then joined to the part it overlaps. CREATOR's single outline (the union of
every stroke) instead fuses a limb drawn over the body into the body's
surface, and no skinning weights can separate a surface that is one: posing
the arm then pulls the belly along (MagicToon names the missing depth order
among its limitations).

Here a part keeps its own closed surface. Its mid-plane (its rim) is moved in
depth onto the surface of the part it lies over, the front or the back one, so
the two overlap and look joined from every side: the part sinks half into the
body, as a limb does at its shoulder. Monster Mash goes further and stitches
the two surfaces into one; keeping them as two closed surfaces is what lets a
bone's weight stay on the parts its chain belongs to
(:mod:`creator_nb.algorithms.rig.part_weights`).

Functions take arrays and return new arrays: ``V (n, 3)`` vertices with the
drawing in the x-y plane and depth along +z (towards the viewer), ``F (m, 3)``.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["surface_depth", "depth_offset", "join_parts", "footprint_contains", "SIDES"]

#: Depth order of a part relative to the surface it lies over.
SIDES = ("front", "back")


def surface_depth(V, X, side="front", reach=None):
    """Depth of a closed inflated surface's front (or back) under points of the drawing's plane.

    Parameters
    ----------
    V : (n, 3) float64
        The surface the points lie over (depth along z).
    X : (m, 2) or (m, 3) float64
        Points; only x and y are used.
    side : {'front', 'back'}
    reach : float, optional
        A point further than this (in x-y) from every vertex is not over the
        surface (default: three times the surface's median vertex spacing).

    Returns
    -------
    z : (m,) float64
        The front's largest (the back's smallest) depth near each point, NaN
        where the point is not over the surface.
    """
    V = np.asarray(V, dtype=float)
    X = np.asarray(X, dtype=float)[:, :2]
    if side not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, not {side!r}")
    mid = 0.5 * (V[:, 2].min() + V[:, 2].max())
    half = V[V[:, 2] >= mid] if side == "front" else V[V[:, 2] <= mid]
    tree = cKDTree(half[:, :2])
    if reach is None:
        d, _ = tree.query(half[:, :2], k=2)
        reach = 3.0 * float(np.median(d[:, 1])) if len(half) > 1 else np.inf
    d, i = tree.query(X, k=min(4, len(half)))
    d, i = np.atleast_2d(d.T).T, np.atleast_2d(i.T).T
    z = half[i, 2]
    z = z.max(axis=1) if side == "front" else z.min(axis=1)
    return np.where(d[:, 0] <= reach, z, np.nan)


def depth_offset(base_V, part_V, side="front"):
    """How far to move a part in depth so that its rim lies on the surface it is drawn over.

    Parameters
    ----------
    base_V : (n, 3) float64
        The surface the part is drawn over (the body), depth along z.
    part_V : (p, 3) float64
        The part, inflated on its own (its rim at the same depth as the
        base's rim).
    side : {'front', 'back'}

    Returns
    -------
    float
        Added to the part's z, it puts the part's mid-plane at the mean depth
        of the base's front (back) surface under the part's vertices that lie
        over the base; 0 when the part does not lie over the base.
    """
    base_V = np.asarray(base_V, dtype=float)
    part_V = np.asarray(part_V, dtype=float)
    z = surface_depth(base_V, part_V, side)
    over = np.isfinite(z)
    if not over.any():
        return 0.0
    mid_part = 0.5 * (part_V[:, 2].min() + part_V[:, 2].max())
    return float(np.mean(z[over]) - mid_part)


def join_parts(meshes, sides=None, bases=None):
    """Join separately inflated parts into one mesh, each part placed in depth over its base.

    Parameters
    ----------
    meshes : list of (V (n_i, 3), F (m_i, 3))
        The parts, in drawing pixels or world units alike; ``meshes[0]`` is the
        body, which stays where it is.
    sides : list of str, optional
        ``'front'`` or ``'back'`` for each mesh (the body's entry is ignored);
        default all in front.
    bases : list of int, optional
        For each mesh the index of the mesh it is drawn over (default 0, the
        body; the body's entry is ignored). A base must come before the part.

    Returns
    -------
    V : (N, 3) float64
    F : (M, 3) int64
        The meshes one after the other (indices offset), parts moved in depth.
    labels : (N,) int64
        Index into ``meshes`` of each vertex.
    offsets : (len(meshes),) float64
        The depth each mesh was moved by.
    """
    if not meshes:
        raise ValueError("join_parts needs at least one mesh")
    sides = ["front"] * len(meshes) if sides is None else list(sides)
    bases = [0] * len(meshes) if bases is None else list(bases)
    placed, offsets = [], np.zeros(len(meshes))
    for i, (V, _) in enumerate(meshes):
        V = np.array(V, dtype=float)
        if i > 0:
            b = int(bases[i])
            if not 0 <= b < i:
                raise ValueError(f"part {i} is drawn over mesh {b}, which does not come before it")
            offsets[i] = depth_offset(placed[b], V, sides[i])
            V[:, 2] += offsets[i]
        placed.append(V)
    n = np.cumsum([0] + [len(V) for V in placed])
    V = np.vstack(placed)
    F = np.vstack([np.asarray(f, dtype=np.int64) + n[i] for i, (_, f) in enumerate(meshes)])
    labels = np.repeat(np.arange(len(meshes), dtype=np.int64), np.diff(n))
    return V, F, labels, offsets


def footprint_contains(V, F, X):
    """Which points lie on a mesh's footprint in the drawing's plane (x-y).

    Parameters
    ----------
    V : (n, 3) or (n, 2) float64
    F : (m, 3) int64
    X : (s, 2) or (s, 3) float64

    Returns
    -------
    (s,) bool
        True where a point lies inside (or on) one of the triangles projected
        onto x-y.
    """
    V = np.asarray(V, dtype=float)[:, :2]
    F = np.asarray(F, dtype=np.int64)
    X = np.asarray(X, dtype=float)[:, :2]
    inside = np.zeros(len(X), bool)
    if not len(F) or not len(X):
        return inside
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    lo = np.minimum(np.minimum(A, B), C)
    hi = np.maximum(np.maximum(A, B), C)
    area = (B[:, 0] - A[:, 0]) * (C[:, 1] - A[:, 1]) - (B[:, 1] - A[:, 1]) * (C[:, 0] - A[:, 0])
    keep = np.abs(area) > 0
    A, B, C, lo, hi, area = A[keep], B[keep], C[keep], lo[keep], hi[keep], area[keep]
    eps = 1e-9
    for start in range(0, len(X), 256):          # (256, m) at a time keeps memory small
        P = X[start:start + 256]
        box = ((P[:, None, 0] >= lo[None, :, 0]) & (P[:, None, 0] <= hi[None, :, 0])
               & (P[:, None, 1] >= lo[None, :, 1]) & (P[:, None, 1] <= hi[None, :, 1]))
        rows, cols = np.nonzero(box)
        if not len(rows):
            continue
        p = P[rows]
        a, b, c, s = A[cols], B[cols], C[cols], area[cols]
        w0 = ((b[:, 0] - p[:, 0]) * (c[:, 1] - p[:, 1]) - (b[:, 1] - p[:, 1]) * (c[:, 0] - p[:, 0])) / s
        w1 = ((c[:, 0] - p[:, 0]) * (a[:, 1] - p[:, 1]) - (c[:, 1] - p[:, 1]) * (a[:, 0] - p[:, 0])) / s
        w2 = 1.0 - w0 - w1
        hit = (w0 >= -eps) & (w1 >= -eps) & (w2 >= -eps)
        inside[start + rows[hit]] = True
    return inside
