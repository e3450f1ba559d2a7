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

__all__ = ["SphereMesh", "sphere_mesh", "vertex_quadrics", "barycentric_cell_areas", "inside_spheres",
           "merge_coincident", "sphere_links", "sphere_chains", "REGULARIZATION"]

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


def inside_spheres(V, F, sphere_mesh, samples=24):
    """The sphere mesh with every centre inside the model and every radius its distance to the surface.

    The SQEM optimum of a few nearly coplanar faces is a sphere of radius zero
    on (or just off) the surface, and on a convex bulge the optimum's centre
    can leave the model: as joints such spheres put a bone outside the body.
    A centre outside the closed mesh (generalised winding number below 1/2),
    or a sphere of radius zero, is moved to the middle of the model's
    thickness under the vertices it covers: along their mean inward normal
    from their centroid, half-way between where that line enters and leaves
    the model. Each radius becomes the centre's distance to the nearest of
    its vertices (the sphere then touches the surface).

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
        A closed mesh (each island closed).
    sphere_mesh : SphereMesh
    samples : int
        Points tried along each inward line.

    Returns
    -------
    SphereMesh
        A new sphere mesh (same edges and ``vertex_sphere``).
    """
    import igl

    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    C = np.array(sphere_mesh.centers, dtype=float)
    R = np.array(sphere_mesh.radii, dtype=float)
    vs = sphere_mesh.vertex_sphere
    N = igl.per_vertex_normals(V, F)
    diag = float(np.linalg.norm(np.ptp(V, axis=0))) or 1.0
    wn = np.abs(igl.fast_winding_number(V, F, C))
    for s in np.flatnonzero((wn < 0.5) | (R <= 1e-6 * diag)):
        idx = np.flatnonzero(vs == s)
        if not len(idx):
            continue
        base = V[idx].mean(axis=0)
        inward = -N[idx].sum(axis=0)
        if np.linalg.norm(inward) < 1e-12:
            inward = V.mean(axis=0) - base
        inward /= np.linalg.norm(inward) or 1.0
        t = np.linspace(-0.25, 1.0, samples) * diag
        line = base + t[:, None] * inward
        inside = np.abs(igl.fast_winding_number(V, F, line)) > 0.5
        if not inside.any():
            continue
        # the first run of inside points along the line
        first = int(np.argmax(inside))
        last = first
        while last + 1 < len(inside) and inside[last + 1]:
            last += 1
        C[s] = 0.5 * (line[first] + line[last])
    R = np.array([np.linalg.norm(V[vs == s] - C[s], axis=1).min() if (vs == s).any() else R[s]
                  for s in range(len(C))])
    return SphereMesh(centers=C, radii=R, edges=sphere_mesh.edges.copy(), vertex_sphere=vs.copy())


def sphere_links(sphere_mesh, overlap=0.0):
    """Pairs of spheres a drag may link: the mesh's links, overlapping spheres, and the joins of islands.

    Parameters
    ----------
    sphere_mesh : SphereMesh
    overlap : float
        Spheres ``i, j`` with ``|c_i - c_j| < overlap (r_i + r_j)`` are linked
        too (0, the default: only the mesh's links and the joins).

    Returns
    -------
    (e, 2) int64
        ``i < j``. Groups of spheres still apart (separate islands that do not
        overlap) are joined by their closest pair of spheres, so the links make
        one connected graph.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    C, R = sphere_mesh.centers, sphere_mesh.radii
    s = len(C)
    D = np.linalg.norm(C[:, None] - C[None], axis=2)
    i, j = np.nonzero(np.triu(D < overlap * (R[:, None] + R[None]), 1))
    E = np.vstack([sphere_mesh.edges.reshape(-1, 2), np.column_stack([i, j])]).astype(np.int64)
    E = np.unique(np.sort(E, axis=1), axis=0) if len(E) else np.zeros((0, 2), np.int64)
    while s > 1:
        n, lab = connected_components(coo_matrix((np.ones(len(E)), (E[:, 0], E[:, 1])), shape=(s, s)),
                                      directed=False)
        if n == 1:
            break
        gap = D - R[:, None] - R[None]
        gap[lab[:, None] == lab[None]] = np.inf
        a, b = np.unravel_index(np.argmin(np.where(lab[:, None] == 0, gap, np.inf)), gap.shape)
        E = np.vstack([E, np.sort([[a, b]], axis=1)])
    return E


def sphere_chains(sphere_mesh, root, links=None):
    """Chains from ``root`` out to every extremity, along the shortest paths over the links.

    What a person drags in CREATOR's rig step: from the middle of the body out
    to each hand, foot and the head. The shortest-path tree from the root
    (edge lengths between centres) never runs a leg through the other foot
    (a spanning tree of shortest links can).

    Parameters
    ----------
    sphere_mesh : SphereMesh
    root : int
    links : (e, 2) int64, optional
        Default :func:`sphere_links`.

    Returns
    -------
    list of list of int
        One chain per leaf of the tree, each starting at ``root``.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    C = sphere_mesh.centers
    s = len(C)
    E = sphere_links(sphere_mesh) if links is None else np.asarray(links, np.int64)
    w = np.linalg.norm(C[E[:, 0]] - C[E[:, 1]], axis=1) + 1e-12
    G = coo_matrix((np.r_[w, w], (np.r_[E[:, 0], E[:, 1]], np.r_[E[:, 1], E[:, 0]])), shape=(s, s)).tocsr()
    dist, pred = dijkstra(G, indices=int(root), return_predecessors=True)
    reach = np.flatnonzero(np.isfinite(dist))
    has_child = np.zeros(s, bool)
    has_child[pred[reach[pred[reach] >= 0]]] = True
    chains = []
    for leaf in sorted((x for x in reach if not has_child[x] and x != root), key=lambda x: -dist[x]):
        path = [int(leaf)]
        while path[-1] != root:
            path.append(int(pred[path[-1]]))
        chains.append(path[::-1])
    return chains


def merge_coincident(sphere_mesh, tolerance=0.25):
    """Merge spheres whose centres (nearly) coincide: as joints they would hide each other.

    On a round, thick body the SQEM keeps two almost equal spheres at one
    place; two joints there make a zero-length bone and hide each other in
    every picture.

    Parameters
    ----------
    sphere_mesh : SphereMesh
    tolerance : float
        Spheres closer than ``tolerance`` times the smaller radius merge.

    Returns
    -------
    SphereMesh
        Merged spheres take the mean centre and the larger radius; edges and
        ``vertex_sphere`` are renumbered.
    """
    C, R = sphere_mesh.centers, sphere_mesh.radii
    s = len(C)
    group = np.arange(s)
    D = np.linalg.norm(C[:, None] - C[None], axis=2)
    close = np.triu(D < tolerance * np.minimum(R[:, None], R[None]), 1)
    for i, j in zip(*np.nonzero(close)):
        gi, gj = group[i], group[j]
        group[group == gj] = gi
    keep, new = np.unique(group, return_inverse=True)
    if len(keep) == s:
        return sphere_mesh
    Cn = np.array([C[new == g].mean(axis=0) for g in range(len(keep))])
    Rn = np.array([R[new == g].max() for g in range(len(keep))])
    E = new[sphere_mesh.edges] if len(sphere_mesh.edges) else np.zeros((0, 2), np.int64)
    E = np.unique(np.sort(E[E[:, 0] != E[:, 1]], axis=1), axis=0).reshape(-1, 2).astype(np.int64)
    return SphereMesh(centers=Cn, radii=Rn, edges=E, vertex_sphere=new[sphere_mesh.vertex_sphere].astype(np.int64))
