"""Inflation of a flat triangulation into a closed, symmetric 3-D shape.

CREATOR (creator_report.txt, "Mesh Inflation & Laplacian smoothing") moves each
vertex along z by its distance to the nearest edge point and mirrors the
result; MagicToon (magictoon_paper.txt §4.2, eqs. 1-2, after NaturaSketch)
maps the distance D through a circle, H = sqrt(Dmax^2 - (Dmax - D)^2), so the
cross-section is round instead of a ridge.

With one Dmax for the whole shape, thin parts (legs, tails) become fins: a
leg 10 px wide on a body 200 px wide rises almost vertically at its edges.
The default here is the same circular mapping with a *local* radius: the
height is that of the union of the shape's medial balls,
``h(x) = max_i sqrt(r_i^2 - |x - c_i|^2)``, where the balls ``(c_i, r_i)`` are
maximal inscribed discs (centres on the medial axis, from the Voronoi diagram
of the boundary). For a disc of radius R this is exactly eq. 1 with
Dmax = R; for an elongated part the radius is the part's own half-width.

Mirroring a 2-D triangulation and stitching it along the boundary gives a
non-manifold edge wherever an interior edge joins two boundary vertices (a
chord in a narrow part); :func:`split_chords` splits those first.
"""
from __future__ import annotations

import igl
import numpy as np
from scipy.spatial import Voronoi, cKDTree

from creator_nb.algorithms.sketch.winding import points_inside

__all__ = ["split_chords", "boundary_distance", "medial_balls", "height_field",
           "mirror_stitch", "mirror_surface", "HEIGHT_MODES"]

HEIGHT_MODES = ("circular", "circular-global", "linear")


def split_chords(V: np.ndarray, F: np.ndarray, is_boundary: np.ndarray):
    """Split interior edges whose two ends are both on the boundary.

    Parameters
    ----------
    V : (n, 2) float array
    F : (m, 3) int array
    is_boundary : (n,) bool array

    Returns
    -------
    V : (n', 2) float array
        New midpoint vertices appended.
    F : (m', 3) int64 array
        Each split edge's two triangles become four; orientation kept.
    is_boundary : (n',) bool array
        New vertices are interior.
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    is_boundary = np.asarray(is_boundary, dtype=bool)
    for _ in range(8):  # a split never creates a new chord; a few passes for safety
        E = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
        cand = np.flatnonzero(is_boundary[E[:, 0]] & is_boundary[E[:, 1]])  # few: count only these
        n = len(V)
        key = np.minimum(E[cand, 0], E[cand, 1]) * n + np.maximum(E[cand, 0], E[cand, 1])
        ukey, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
        chord = cnt == 2
        if not chord.any():
            break
        chord_ids = np.flatnonzero(chord)
        uniq = np.column_stack([ukey[chord_ids] // n, ukey[chord_ids] % n])
        new_index = np.full(len(ukey), -1, dtype=np.int64)
        new_index[chord_ids] = len(V) + np.arange(len(chord_ids))
        V = np.vstack([V, 0.5 * (V[uniq[:, 0]] + V[uniq[:, 1]])])
        is_boundary = np.concatenate([is_boundary, np.zeros(len(chord_ids), dtype=bool)])
        m = len(F)
        Mflat = np.full(3 * m, -1, dtype=np.int64)
        Mflat[cand] = new_index[inv.ravel()]
        M = Mflat.reshape(3, m).T  # midpoint per face edge (01, 12, 20), -1 if none
        F = _split_faces(F, M)
    return V, F, is_boundary


def _split_faces(F: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Split triangles at the midpoints ``M`` (m, 3) of their edges (-1: not split).

    One, two or three split edges give two, three or four triangles, all with
    the orientation of the original, so neighbours stay conforming.
    """
    marked = M >= 0
    count = marked.sum(axis=1)
    out = [F[count == 0]]
    for k in range(3):  # rotate each face so its split edges come first
        a, b, c = F[:, k], F[:, (k + 1) % 3], F[:, (k + 2) % 3]
        mab, mbc, mca = M[:, k], M[:, (k + 1) % 3], M[:, (k + 2) % 3]
        one = (count == 1) & marked[:, k]
        out += [np.column_stack([a, mab, c])[one], np.column_stack([mab, b, c])[one]]
        two = (count == 2) & marked[:, k] & marked[:, (k + 1) % 3]
        out += [np.column_stack([mab, b, mbc])[two], np.column_stack([a, mab, mbc])[two],
                np.column_stack([a, mbc, c])[two]]
        if k == 0:
            three = count == 3
            out += [np.column_stack([a, mab, mca])[three], np.column_stack([mab, b, mbc])[three],
                    np.column_stack([mca, mbc, c])[three], np.column_stack([mab, mbc, mca])[three]]
    return np.vstack(out).astype(np.int64)


def boundary_distance(Q: np.ndarray, V: np.ndarray, E: np.ndarray) -> np.ndarray:
    """Exact distance from points to a set of segments (the outline).

    libigl's ``point_mesh_squared_distance`` (an AABB tree over the segments)
    does the work; it takes 2-D points and 2-column edge lists.

    Parameters
    ----------
    Q : (q, 2) float array
        Query points.
    V : (n, 2) float array
        Vertices the segments index.
    E : (b, 2) int array
        Segments (boundary edges).

    Returns
    -------
    (q,) float array
    """
    sq, _, _ = igl.point_mesh_squared_distance(np.ascontiguousarray(Q, dtype=np.float64),
                                               np.ascontiguousarray(V, dtype=np.float64),
                                               np.ascontiguousarray(E, dtype=np.int64))
    return np.sqrt(np.maximum(np.asarray(sq, dtype=float).ravel(), 0.0))


def medial_balls(B: np.ndarray, loops, cell: float):
    """Maximal inscribed discs of a shape, from the Voronoi diagram of its outline.

    Parameters
    ----------
    B : (b, 2) float array
        Dense samples of the outline.
    loops : list of (k, 2) float arrays
        The outline loops (to keep Voronoi vertices inside the shape).
    cell : float
        Centres closer than about ``max(cell, r / 20)`` are merged (the
        larger disc is kept), which bounds the number of discs.

    Returns
    -------
    C : (c, 2) float array
        Disc centres (approximate medial axis).
    R : (c,) float array
        Disc radii (distance from the centre to the outline samples).
    """
    if len(B) < 4:
        return np.zeros((0, 2)), np.zeros(0)
    vor = Voronoi(B)
    C = vor.vertices
    lo, hi = B.min(axis=0), B.max(axis=0)
    box = np.all((C >= lo) & (C <= hi), axis=1)
    C = C[box]
    if len(C) == 0:
        return np.zeros((0, 2)), np.zeros(0)
    C = C[points_inside(C, loops)]
    R, _ = cKDTree(B).query(C)
    # merge near-duplicate centres, coarser for bigger discs (the error in the
    # height is about the merge distance, small against the radius)
    size = np.maximum(cell, R / 20.0)
    level = np.floor(np.log2(size / cell)).astype(np.int64)
    q = np.floor(C / (cell * 2.0 ** level)[:, None]).astype(np.int64)
    keys = np.column_stack([level, q])
    order = np.lexsort((-R,) + tuple(keys.T[::-1]))
    ks = keys[order]
    first = np.concatenate([[True], np.any(ks[1:] != ks[:-1], axis=1)])
    sel = order[first]
    return C[sel], R[sel]


def height_field(V: np.ndarray, D: np.ndarray, mode: str = "circular", C=None, R=None) -> np.ndarray:
    """Height of each vertex above the drawing plane.

    Parameters
    ----------
    V : (n, 2) float array
        Vertex positions.
    D : (n,) float array
        Distance of each vertex to the outline.
    mode : {'circular', 'circular-global', 'linear'}
        ``circular``: union of medial balls (local radius, default);
        ``circular-global``: MagicToon eq. 1 with one Dmax for the region;
        ``linear``: CREATOR's z = D.
    C, R : arrays, optional
        Medial balls from :func:`medial_balls` (``circular`` only).

    Returns
    -------
    (n,) float array, >= 0, zero on the outline.
    """
    D = np.maximum(np.asarray(D, dtype=float), 0.0)
    if mode == "linear":
        return D.copy()
    if mode == "circular-global":
        Dmax = float(D.max()) if len(D) else 0.0
        return np.sqrt(np.maximum(Dmax * Dmax - (Dmax - D) ** 2, 0.0))
    if mode != "circular":
        raise ValueError(f"unknown inflation mode {mode!r}; use one of {HEIGHT_MODES}")
    h2 = D * D  # each vertex's own inscribed disc
    if C is not None and len(C):
        # max_i (r_i^2 - |x - c_i|^2) is a nearest-neighbour query in 3-D: lift each
        # centre to (c_i, sqrt(M - r_i^2)) with M = max r^2; then
        # |(x, 0) - lifted_i|^2 = |x - c_i|^2 + M - r_i^2, so the nearest lifted centre
        # is the ball that reaches highest over x, and its height^2 is M - dist^2.
        C = np.asarray(C, dtype=float)
        R2 = np.asarray(R, dtype=float) ** 2
        M = float(R2.max())
        lifted = np.column_stack([C, np.sqrt(np.maximum(M - R2, 0.0))])
        dist, _ = cKDTree(lifted).query(np.column_stack([V, np.zeros(len(V))]))
        np.maximum(h2, M - dist * dist, out=h2)
    h = np.sqrt(np.maximum(h2, 0.0))
    return h


def mirror_stitch(V: np.ndarray, F: np.ndarray, h: np.ndarray, is_boundary: np.ndarray):
    """Front at ``+h``, mirrored back at ``-h``, sharing the boundary vertices.

    Parameters
    ----------
    V : (n, 2) float array
        Flat vertices (chords already split, see :func:`split_chords`).
    F : (m, 3) int array
        Triangles with positive orientation in the (x, y) frame of ``V``.
    h : (n,) float array
        Heights; boundary vertices are placed at z = 0.
    is_boundary : (n,) bool array

    Returns
    -------
    X : (n + n_interior, 3) float array
        Front vertices (all of ``V``) then back copies of interior vertices.
    G : (2m, 3) int64 array
        Front triangles then back triangles, oriented so normals point out
        (front +z for a positively oriented input).
    back_of : (n + n_interior,) int64 array
        For each vertex of ``X``, the index in ``V`` it was copied from.
    """
    z = np.where(is_boundary, 0.0, h)
    return mirror_surface(np.column_stack([V, z]), F, is_boundary)


def mirror_surface(Xf: np.ndarray, F: np.ndarray, is_boundary: np.ndarray):
    """Close a front surface with its mirror image in the plane z = 0.

    The same as :func:`mirror_stitch` for a front already in 3-D (for
    example smoothed with its rim held: smoothing commutes with the mirror,
    so smoothing the front and mirroring it equals smoothing the closed
    model, at half the cost).

    Parameters
    ----------
    Xf : (n, 3) float array
        Front vertices; the boundary ones should lie at z = 0.
    F : (m, 3) int array
        Front triangles, positive orientation in (x, y).
    is_boundary : (n,) bool array

    Returns
    -------
    X, G, back_of
        As :func:`mirror_stitch`.
    """
    Xf = np.asarray(Xf, dtype=float)
    is_boundary = np.asarray(is_boundary, dtype=bool)
    n = len(Xf)
    interior = np.flatnonzero(~is_boundary)
    back = Xf[interior] * np.array([1.0, 1.0, -1.0])
    X = np.vstack([Xf, back])
    remap = np.arange(n, dtype=np.int64)
    remap[interior] = n + np.arange(len(interior))
    F = np.asarray(F, dtype=np.int64)
    G = np.vstack([F, remap[F][:, ::-1]]).astype(np.int64)
    back_of = np.concatenate([np.arange(n), interior]).astype(np.int64)
    return X, G, back_of
