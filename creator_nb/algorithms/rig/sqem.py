"""Sphere-mesh simplification by spherical quadric error metrics.

Thiery, Guy and Boubekeur, "Sphere-Meshes: shape approximation using spherical
quadric error metrics" (2013), as CREATOR uses it to propose a skeleton: every
vertex starts as a sphere of radius zero carrying the SQEM of the triangle
planes of its barycentric cell (a third of each incident triangle's area);
edges are collapsed, cheapest first, the merged sphere being the one that
minimises the summed quadric, until the requested number of spheres is left.

A sphere ``s = (c, r)`` and a plane through ``p`` with unit normal ``n`` give
the SQEM ``Q(s) = ((n, 1) . s - n . p)^2 = 1/2 s^T A s - b^T s + c`` with
``A = 2 (n, 1)(n, 1)^T``, ``b = 2 (n . p) (n, 1)`` and ``c = (n . p)^2``: zero
when the sphere lies inside the plane and touches it.
"""
from __future__ import annotations

import heapq
import warnings
from dataclasses import dataclass

import numpy as np

from creator_nb.errors import RigError, RigWarning

__all__ = ["SphereMesh", "sphere_mesh", "vertex_quadrics", "barycentric_cell_areas", "REGULARIZATION"]

#: Weight of the term pulling sphere centres towards the vertices they replace
#: (keeps the optimum unique on flat and cylindrical parts; dimensionless).
REGULARIZATION = 1e-3


@dataclass(frozen=True)
class SphereMesh:
    """A simplified sphere mesh.

    Attributes
    ----------
    centers : (s, 3) float64
    radii : (s,) float64
    edges : (e, 2) int64
        Connectivity between spheres (pairs of sphere indices, i < j).
    vertex_sphere : (n,) int64
        The sphere each input vertex was merged into.
    """

    centers: np.ndarray
    radii: np.ndarray
    edges: np.ndarray
    vertex_sphere: np.ndarray

    def __len__(self):
        return len(self.centers)


def barycentric_cell_areas(V, F):
    """Area of each vertex's barycentric cell: a third of each incident triangle's area.

    Returns
    -------
    a : (n,) float64
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    return np.bincount(F.ravel(), weights=np.repeat(area / 3.0, 3), minlength=len(V))


def vertex_quadrics(V, F, regularization=REGULARIZATION):
    """Per-vertex SQEM ``(A, b, c)`` over the barycentric cell, plus a small centre regulariser.

    Returns
    -------
    A : (n, 4, 4) float64
    b : (n, 4) float64
    c : (n,) float64
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    n = len(V)
    e1 = V[F[:, 1]] - V[F[:, 0]]
    e2 = V[F[:, 2]] - V[F[:, 0]]
    cr = np.cross(e1, e2)
    dbl = np.linalg.norm(cr, axis=1)
    ok = dbl > 0
    nrm = np.zeros_like(cr)
    nrm[ok] = cr[ok] / dbl[ok, None]
    w = dbl / 6.0  # a third of the triangle's area
    centroid = V[F].mean(axis=1)
    nh = np.column_stack([nrm, np.ones(len(F))])
    d = np.einsum("ij,ij->i", nrm, centroid)
    Af = 2.0 * w[:, None, None] * nh[:, :, None] * nh[:, None, :]
    bf = 2.0 * (w * d)[:, None] * nh
    cf = w * d ** 2
    A = np.zeros((n, 4, 4))
    b = np.zeros((n, 4))
    c = np.zeros(n)
    for corner in range(3):
        np.add.at(A, F[:, corner], Af)
        np.add.at(b, F[:, corner], bf)
        np.add.at(c, F[:, corner], cf)
    # regulariser: beta * a_i * |centre - v_i|^2 (the same units as the SQEM)
    a = barycentric_cell_areas(V, F)
    a = np.where(a > 0, a, np.median(a[a > 0]) if (a > 0).any() else 1.0)
    beta = regularization * a
    A[:, [0, 1, 2], [0, 1, 2]] += 2.0 * beta[:, None]
    b[:, :3] += 2.0 * beta[:, None] * V
    c += beta * np.einsum("ij,ij->i", V, V)
    return A, b, c


def _optimal_spheres(A, b, c):
    """Minimisers of 1/2 s^T A s - b^T s + c with radius >= 0, and their errors (batched)."""
    s = np.linalg.solve(A, b[..., None])[..., 0]
    neg = s[:, 3] < 0
    if neg.any():  # clamp the radius to zero and re-solve for the centre
        s3 = np.linalg.solve(A[neg][:, :3, :3], b[neg][:, :3, None])[..., 0]
        s[neg, :3] = s3
        s[neg, 3] = 0.0
    err = 0.5 * np.einsum("ni,nij,nj->n", s, A, s) - np.einsum("ni,ni->n", b, s) + c
    return s, np.maximum(err, 0.0)


def sphere_mesh(V, F, n_spheres, progress=None, regularization=REGULARIZATION):
    """Simplify a triangle mesh into ``n_spheres`` spheres (Thiery et al. 2013).

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    n_spheres : int
        How many spheres to keep (CREATOR: the number of bones the user wants).
    progress : callable, optional
        Called with the fraction done (0..1) as the collapses go.
    regularization : float
        Weight of the centre regulariser.

    Returns
    -------
    SphereMesh
        Separate islands never merge, so a mesh with more islands than
        ``n_spheres`` keeps one sphere per island (with a RigWarning).
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    n = len(V)
    n_spheres = int(n_spheres)
    if n == 0 or len(F) == 0:
        raise RigError("The model has no triangles to approximate with spheres.")
    if not 1 <= n_spheres <= n:
        raise RigError(f"Cannot make {n_spheres} spheres from {n} vertices.",
                       f"Pick between 1 and {n} spheres.")
    A, b, c = vertex_quadrics(V, F, regularization)
    spheres = np.column_stack([V, np.zeros(n)])
    used = np.zeros(n, bool)
    used[F.ravel()] = True

    E = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    E = np.unique(E[E[:, 0] != E[:, 1]], axis=0)
    adj = [set() for _ in range(n)]
    for i, k in E:
        adj[i].add(int(k))
        adj[k].add(int(i))
    version = np.zeros(n, np.int64)
    parent = np.arange(n)
    alive = used.copy()
    n_alive = int(alive.sum())

    heap = []
    if len(E):
        s_opt, err = _optimal_spheres(A[E[:, 0]] + A[E[:, 1]], b[E[:, 0]] + b[E[:, 1]], c[E[:, 0]] + c[E[:, 1]])
        heap = [(float(e), int(i), int(k), 0, 0) for e, (i, k) in zip(err, E)]
        heapq.heapify(heap)
    target = max(n_spheres, 1)
    total = max(n_alive - target, 1)
    step = max(total // 100, 1)
    done = 0
    while n_alive > target and heap:
        err, i, k, vi, vk = heapq.heappop(heap)
        if not (alive[i] and alive[k]) or version[i] != vi or version[k] != vk:
            continue  # stale entry (lazy deletion)
        # merge k into i
        A[i] += A[k]
        b[i] += b[k]
        c[i] += c[k]
        s_new, _ = _optimal_spheres(A[i][None], b[i][None], c[i][None])
        spheres[i] = s_new[0]
        alive[k] = False
        parent[k] = i
        version[i] += 1
        nbrs = (adj[i] | adj[k]) - {i, k}
        for x in adj[k]:
            adj[x].discard(k)
            if x != i:
                adj[x].add(i)
        adj[i] = nbrs
        adj[k] = set()
        n_alive -= 1
        if nbrs:
            nb = np.fromiter(nbrs, dtype=np.int64, count=len(nbrs))
            _, errs = _optimal_spheres(A[i] + A[nb], b[i] + b[nb], c[i] + c[nb])
            vi = int(version[i])
            for x, e in zip(nb.tolist(), errs.tolist()):
                heapq.heappush(heap, (e, i, x, vi, int(version[x])) if i < x else (e, x, i, int(version[x]), vi))
        done += 1
        if progress is not None and done % step == 0:
            progress(min(done / total, 1.0))
    if progress is not None:
        progress(1.0)
    if n_alive > target:
        warnings.warn(f"The model has {n_alive} separate parts, so it keeps {n_alive} spheres "
                      f"instead of {target}.", RigWarning, stacklevel=2)

    # follow the merge chains to each vertex's final sphere
    root = parent.copy()
    while True:
        nxt = root[root]
        if np.array_equal(nxt, root):
            break
        root = nxt
    keep = np.flatnonzero(alive)
    label = np.full(n, -1, np.int64)
    label[keep] = np.arange(len(keep))
    vertex_sphere = label[root]
    if (~used).any():  # vertices no triangle uses join the nearest sphere
        lone = np.flatnonzero(~used)
        d = np.linalg.norm(V[lone, None] - spheres[keep][None, :, :3], axis=2)
        vertex_sphere[lone] = np.argmin(d, axis=1)
    edges = np.sort(vertex_sphere[E], axis=1) if len(E) else np.zeros((0, 2), np.int64)
    edges = np.unique(edges[edges[:, 0] != edges[:, 1]], axis=0).astype(np.int64).reshape(-1, 2)
    return SphereMesh(centers=spheres[keep, :3].copy(), radii=spheres[keep, 3].copy(),
                      edges=edges, vertex_sphere=vertex_sphere)
