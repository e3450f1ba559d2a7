"""Conforming constrained Delaunay triangulation with Ruppert refinement.

CREATOR (creator_report.txt, "Delaunay Triangulation & Ruppert's Mesh
Refinement Algorithm") and MagicToon (magictoon_paper.txt §4.2) triangulate the
outline with a quality Delaunay triangulation. This wraps Shewchuk's Triangle
(the ``triangle`` package; free for research and teaching, not for commercial
use) with its ``p`` (PSLG), ``q`` (Ruppert minimum angle) and ``a`` (maximum
area) switches. Boundary segments may be split (conforming), never dropped.
"""
from __future__ import annotations

import numpy as np
import triangle

from creator_nb.constants import TINY
from creator_nb.errors import ModelingError
from creator_nb.algorithms.sketch.winding import signed_area, winding_number

__all__ = ["triangulate_loops", "boundary_edges", "edge_length_for_area", "area_for_target",
           "MAX_MIN_ANGLE"]

#: Largest minimum angle (degrees) for which Ruppert's refinement is sure to
#: finish (Shewchuk, "Delaunay refinement algorithms for triangular mesh
#: generation", 2002: up to about 33.8 degrees in practice).
MAX_MIN_ANGLE = 34.0


def edge_length_for_area(max_area: float) -> float:
    """Edge length of an equilateral triangle of area ``max_area``."""
    return float(np.sqrt(4.0 * max_area / np.sqrt(3.0)))


def area_for_target(region_area: float, target_vertices: int) -> float:
    """Maximum-area constraint that gives about ``target_vertices`` vertices.

    For a refined Delaunay mesh the number of vertices is close to
    ``0.78 * region_area / max_area`` (measured on blobs and stars; triangles
    come out smaller than the bound). Used for the front face, which holds
    about half of an inflated model's vertices.
    """
    return 0.78 * float(region_area) / max(int(target_vertices), 8)


def _hole_point(L: np.ndarray) -> np.ndarray | None:
    """A point strictly inside the simple loop ``L`` (tries edge midpoints nudged inwards)."""
    sign = 1.0 if signed_area(L) > 0 else -1.0
    nxt = np.roll(L, -1, axis=0)
    d = nxt - L
    length = np.linalg.norm(d, axis=1)
    inward = sign * np.column_stack([-d[:, 1], d[:, 0]]) / np.maximum(length, TINY)[:, None]
    mids = 0.5 * (L + nxt)
    for frac in (0.5, 0.2, 0.05):
        cand = mids + frac * np.median(length) * inward
        w = winding_number(cand, L)
        ok = np.flatnonzero(w != 0)
        if len(ok):
            return cand[ok[len(ok) // 2]]
    return None


def triangulate_loops(loops, max_area: float, min_angle: float = 30.0, max_steiner: int | None = None,
                      return_boundary: bool = False):
    """Quality triangulation of the region bounded by ``loops``.

    Parameters
    ----------
    loops : list of (k_i, 2) float arrays
        Simple closed loops, outer loops with positive signed area and holes
        with negative (see :mod:`.contour`). Must not cross each other.
    max_area : float
        Maximum triangle area (Triangle's ``a``), in squared input units.
    min_angle : float
        Minimum angle in degrees for Ruppert's refinement (Triangle's ``q``;
        at most :data:`MAX_MIN_ANGLE` to be sure it terminates).
    max_steiner : int, optional
        Most Steiner points Triangle may add (its ``S`` switch): bounds the
        work and memory whatever the input; when it is reached the mesh is
        valid but some triangles miss the angle bound.
    return_boundary : bool
        Also return the boundary edges, read from Triangle's neighbour lists
        (its ``n`` switch) in linear time instead of counting edge uses.

    Returns
    -------
    V : (n, 2) float array
        Vertices; the loops' vertices come first, in the loops' order.
    F : (m, 3) int64 array
        Triangles, positive (counter-clockwise in the input frame's sense)
        orientation.
    Eb : (b, 2) int64 array
        Only with ``return_boundary``: the edges with no neighbouring
        triangle, oriented as in their triangle (as :func:`boundary_edges`).
    """
    if not (0.0 <= float(min_angle) <= MAX_MIN_ANGLE):
        raise ModelingError(f"min_angle={min_angle} is out of range.",
                            f"Use 0 to {MAX_MIN_ANGLE:g} degrees: Ruppert's refinement may not finish above.")
    if not (np.isfinite(max_area) and max_area > 0):
        raise ModelingError(f"max_area={max_area} must be a positive number.")
    loops = [np.asarray(L, dtype=float) for L in loops]
    pts = np.vstack(loops)
    segs = []
    off = 0
    for L in loops:
        k = len(L)
        idx = np.arange(off, off + k)
        segs.append(np.column_stack([idx, np.roll(idx, -1)]))
        off += k
    data = {"vertices": pts, "segments": np.vstack(segs)}
    holes = [h for h in (_hole_point(L) for L in loops if signed_area(L) < 0) if h is not None]
    if holes:
        data["holes"] = np.array(holes)
    flags = f"pq{min_angle:g}a{max_area:.10g}Q" + ("n" if return_boundary else "")
    if max_steiner is not None:
        flags += f"S{max(int(max_steiner), 0)}"
    out = triangle.triangulate(data, flags)
    V = np.asarray(out["vertices"], dtype=float)
    F = np.asarray(out["triangles"], dtype=np.int64)
    # keep vertices used by triangles only (defensive; Triangle keeps unused input points)
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    if not used.all():
        remap = np.cumsum(used) - 1
        V, F = V[used], remap[F]
    a = V[F[:, 1]] - V[F[:, 0]]
    b = V[F[:, 2]] - V[F[:, 0]]
    neg = (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]) < 0
    F[neg] = F[neg][:, ::-1]
    if not return_boundary:
        return V, F
    N = np.asarray(out["neighbors"], dtype=np.int64)
    N[neg] = N[neg][:, ::-1]   # neighbour k is opposite vertex k; reversing swaps 0 and 2
    t, k = np.nonzero(N < 0)
    Eb = np.column_stack([F[t, (k + 1) % 3], F[t, (k + 2) % 3]])
    return V, F, Eb


def boundary_edges(F: np.ndarray) -> np.ndarray:
    """Edges used by exactly one triangle, oriented as in their triangle.

    Parameters
    ----------
    F : (m, 3) int array

    Returns
    -------
    (b, 2) int64 array
    """
    E = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    n = int(F.max()) + 1 if len(F) else 0
    key = np.minimum(E[:, 0], E[:, 1]).astype(np.int64) * n + np.maximum(E[:, 0], E[:, 1])
    _, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    return E[cnt[inv] == 1].astype(np.int64)
