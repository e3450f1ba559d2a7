"""Checking a triangle mesh: holes, islands, non-manifold edges, degenerate triangles, duplicates.

Pure functions on ``V (n, 3) float64`` and ``F (m, 3) int64``; nothing is changed.
Repairs live in :mod:`creator_nb.algorithms.mesh.repair`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from creator_nb.constants import SAME_POINT, TINY

__all__ = ["MeshReport", "check_mesh", "edge_counts", "boundary_loops", "vertex_islands",
           "DEGENERATE_AREA"]

#: A triangle is degenerate when its area is below this fraction of the bounding box diagonal squared.
DEGENERATE_AREA = 1e-12


@dataclass
class MeshReport:
    """What is wrong (or fine) with a mesh.

    Attributes
    ----------
    n_vertices, n_faces : int
    holes : list of (k,) int64 arrays
        Boundary loops, each a closed chain of vertex indices.
    islands : int
        Connected components (over edges) of the referenced vertices.
    island_sizes : list of int
        Vertex count per island, largest first.
    non_manifold_edges : (e, 2) int64
        Edges shared by more than two triangles.
    degenerate_faces : (d,) int64
        Triangles with (nearly) zero area or a repeated vertex.
    duplicate_vertices : (p, 2) int64
        Pairs ``(i, j)``, ``i < j``, of vertices at the same position (``j`` is the copy).
    unreferenced_vertices : (u,) int64
        Vertices no triangle uses.
    """

    n_vertices: int
    n_faces: int
    holes: list = field(default_factory=list)
    islands: int = 1
    island_sizes: list = field(default_factory=list)
    non_manifold_edges: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    degenerate_faces: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    duplicate_vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    unreferenced_vertices: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))

    @property
    def closed(self) -> bool:
        """True when no edge is on a boundary."""
        return not self.holes

    @property
    def clean(self) -> bool:
        """True when nothing is reported (holes aside, an open surface can be intended)."""
        return (self.islands <= 1 and not len(self.non_manifold_edges) and not len(self.degenerate_faces)
                and not len(self.duplicate_vertices) and not len(self.unreferenced_vertices))

    def problems(self) -> list[str]:
        """One sentence per finding, for a status line or a notebook."""
        out = []
        if self.holes:
            sizes = sorted((len(h) for h in self.holes), reverse=True)
            out.append(f"{len(self.holes)} hole(s) (boundary loops of {', '.join(map(str, sizes[:5]))}"
                       f"{'…' if len(sizes) > 5 else ''} edges)")
        if self.islands > 1:
            out.append(f"{self.islands} separate islands (sizes {', '.join(map(str, self.island_sizes[:5]))}"
                       f"{'…' if self.islands > 5 else ''} vertices)")
        if len(self.non_manifold_edges):
            out.append(f"{len(self.non_manifold_edges)} non-manifold edge(s) (shared by 3+ triangles)")
        if len(self.degenerate_faces):
            out.append(f"{len(self.degenerate_faces)} degenerate triangle(s) (zero area)")
        if len(self.duplicate_vertices):
            out.append(f"{len(self.duplicate_vertices)} duplicate vertex(es) at the same position")
        if len(self.unreferenced_vertices):
            out.append(f"{len(self.unreferenced_vertices)} vertex(es) used by no triangle")
        return out

    def to_dict(self) -> dict:
        """A JSON-able summary (counts and the first few indices)."""
        return {"n_vertices": self.n_vertices, "n_faces": self.n_faces, "holes": len(self.holes),
                "hole_sizes": [len(h) for h in self.holes], "islands": self.islands,
                "island_sizes": list(self.island_sizes),
                "non_manifold_edges": int(len(self.non_manifold_edges)),
                "degenerate_faces": int(len(self.degenerate_faces)),
                "duplicate_vertices": int(len(self.duplicate_vertices)),
                "unreferenced_vertices": int(len(self.unreferenced_vertices))}

    def __str__(self):
        head = f"{self.n_vertices:,} vertices, {self.n_faces:,} triangles"
        probs = self.problems()
        return head + (": " + "; ".join(probs) if probs else ": no problems found")


def edge_counts(F: np.ndarray):
    """Undirected edges and how many triangles use each.

    Returns
    -------
    E : (e, 2) int64
        Sorted vertex pairs, unique.
    count : (e,) int64
    """
    F = np.asarray(F, dtype=np.int64)
    he = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    E, count = np.unique(np.sort(he, axis=1), axis=0, return_counts=True)
    return E, count


def boundary_loops(F: np.ndarray) -> list[np.ndarray]:
    """The mesh's boundary loops, each oriented as its triangles' half-edges run.

    Half-edges without a twin are walked head to tail. Vertices where two loops
    touch (a pinch) are handled by walking each half-edge once.

    Returns
    -------
    list of (k,) int64 arrays
    """
    F = np.asarray(F, dtype=np.int64)
    if not len(F):
        return []
    he = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    key = np.sort(he, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    bnd = he[cnt[inv.ravel()] == 1]
    if not len(bnd):
        return []
    nxt: dict[int, list[int]] = {}
    for k, (a, _) in enumerate(bnd):
        nxt.setdefault(int(a), []).append(k)
    used = np.zeros(len(bnd), bool)
    loops = []
    for start in range(len(bnd)):
        if used[start]:
            continue
        loop, k = [], start
        while not used[k]:
            used[k] = True
            a, b = bnd[k]
            loop.append(int(a))
            cands = [c for c in nxt.get(int(b), []) if not used[c]]
            if not cands:
                break
            k = cands[0]
        loops.append(np.asarray(loop, dtype=np.int64))
    return loops


def vertex_islands(n: int, F: np.ndarray):
    """Connected components over the triangles' edges.

    Returns
    -------
    labels : (n,) int64
        Island per vertex; vertices used by no triangle get -1.
    count : int
        Number of islands among referenced vertices.
    """
    F = np.asarray(F, dtype=np.int64)
    if not len(F):
        return np.full(n, -1, np.int64), 0
    rows = np.concatenate([F[:, 0], F[:, 1], F[:, 2]])
    cols = np.concatenate([F[:, 1], F[:, 2], F[:, 0]])
    A = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    _, lab = connected_components(A, directed=False)
    used = np.zeros(n, bool)
    used[F.ravel()] = True
    uniq, lab = np.unique(np.where(used, lab, -1), return_inverse=True)
    lab = lab.astype(np.int64)
    if uniq[0] == -1:
        lab -= 1
    return lab, int(used.any() and (uniq >= 0).sum())


def check_mesh(V: np.ndarray, F: np.ndarray) -> MeshReport:
    """Report holes, islands, non-manifold edges, degenerate triangles and duplicate vertices.

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64

    Returns
    -------
    MeshReport
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    n = len(V)
    diag = float(np.linalg.norm(np.ptp(V, axis=0))) if n else 0.0
    rep = MeshReport(n_vertices=n, n_faces=len(F))
    if not len(F):
        rep.islands = 0
        rep.unreferenced_vertices = np.arange(n, dtype=np.int64)
        return rep
    E, cnt = edge_counts(F)
    rep.non_manifold_edges = E[cnt > 2]
    rep.holes = boundary_loops(F)
    lab, count = vertex_islands(n, F)
    rep.islands = count
    rep.island_sizes = sorted(np.bincount(lab[lab >= 0]).tolist(), reverse=True)
    rep.unreferenced_vertices = np.flatnonzero(lab < 0).astype(np.int64)
    area2 = np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    repeated = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    rep.degenerate_faces = np.flatnonzero(repeated | (area2 <= 2 * DEGENERATE_AREA * diag ** 2)).astype(np.int64)
    rep.duplicate_vertices = duplicate_pairs(V, SAME_POINT * max(diag, TINY))
    return rep


def duplicate_pairs(V: np.ndarray, tol: float) -> np.ndarray:
    """Pairs ``(i, j)``, ``i < j``, of vertices closer than ``tol`` (the first of a group is ``i``).

    Returns
    -------
    (p, 2) int64
    """
    from scipy.spatial import cKDTree
    V = np.asarray(V, dtype=np.float64)
    if len(V) < 2:
        return np.zeros((0, 2), np.int64)
    pairs = cKDTree(V).query_pairs(max(tol, 0.0) or TINY, output_type="ndarray")
    if not len(pairs):
        return np.zeros((0, 2), np.int64)
    pairs = np.sort(pairs.astype(np.int64), axis=1)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
