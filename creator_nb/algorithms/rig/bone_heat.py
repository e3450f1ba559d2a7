"""Bone-heat skinning weights (Baran and Popovic, "Automatic rigging and animation of 3D characters").

The model is treated as a heat-conducting surface; bone ``j`` is kept at
temperature one and the others at zero, and each vertex ``i`` exchanges heat
with its nearest bone at a rate ``c / d(i)^2``. The equilibrium temperature is
the weight:

    (-L + M H) w_j = M H p_j

with ``L`` the cotangent Laplacian, ``M`` the (Voronoi) mass matrix, ``H``
diagonal with ``H_ii = c / d(i)^2`` and ``p_j[i] = 1/m`` when bone ``j`` is one
of the ``m`` bones nearest to vertex ``i`` (0 otherwise). The mass matrix makes
the weights independent of the model's scale (``L`` is scale free, ``M`` and
``d^2`` grow alike). One sparse factorisation serves every bone.

Baran and Popovic's visibility test is on by default: a vertex heats up only
from bones it can see (the segment to the bone's nearest point stays inside
the model; :mod:`creator_nb.algorithms.rig.visibility`, about one ray per
vertex against one BVH of the model). Without it an arm hanging beside
the body with a gap below the shoulder is nearest to the flank, and posing the
arm drags the belly along. MagicToon ("MagicToon: a 2D-to-3D creative cartoon
modeling system with mobile AR") turned the test off, for its cost on phones
and because no vertex can see a bone outside the volume (its template allows
joints outside the model); here a bone no vertex sees is tested by distance
alone instead, so outside bones still get weights (and a vertex's own surface
faces it, so a bone leaving the model is seen from the part it leaves). The
test makes bone heat 1.5 to 2.5 times slower (``benchmarks/bench_rigging.py``: building
the model's BVH is most of it);
``visibility=False`` skips it. The linear solve is
:func:`creator_nb.algorithms.rig.heat_solver.solve_spd` (a sparse Cholesky).

``plane_normal`` measures the distances to bones in a plane: models inflated
from a drawing are as deep as their outline is wide, so a fat belly is about
as far (in 3-D) from the spine as from an arm drawn against the body, and the
arm, nearer the flank's surface, heats the belly; in the drawing's plane the
belly is near its spine.

Columns follow joints: joint ``j``'s column is the influence of the bone
segments from ``J[j]`` to each of its children; leaf joints get a zero column.
"""
from __future__ import annotations

import warnings

import numpy as np
import scipy.sparse as sp

from creator_nb.constants import TINY
from creator_nb.errors import RigError, RigWarning
from creator_nb.algorithms.mesh.check import DEGENERATE_AREA, vertex_islands
from creator_nb.algorithms.rig.heat_solver import solve_spd
from creator_nb.algorithms.rig.segments import bone_segments, point_segment_distances
from creator_nb.algorithms.rig.visibility import bone_visibility, visibility_backend

__all__ = ["bone_heat", "point_heat", "cotan_laplacian_and_mass", "bone_segments", "point_segment_distances", "mesh_islands", "keep_top_k",
           "HEAT_CONSTANT"]

#: Baran and Popovic's heat constant c.
HEAT_CONSTANT = 1.0
#: Distances closer than this fraction (relative) to the smallest count as ties.
TIE = 1e-6

def mesh_islands(n, F):
    """Connected components of a triangle mesh (isolated vertices are islands too).

    :func:`creator_nb.algorithms.mesh.check.vertex_islands`, with each vertex no
    triangle uses numbered as an island of its own (it still needs a weight).

    Returns
    -------
    count : int
    labels : (n,) int64
    """
    labels, count = vertex_islands(n, F)
    alone = labels < 0
    labels[alone] = count + np.arange(int(alone.sum()))
    return int(count + alone.sum()), labels


def keep_top_k(W, top_k):
    """Keep the ``top_k`` largest weights per row and renormalise rows to one.

    Parameters
    ----------
    W : (n, k) float64
    top_k : int
    """
    W = np.asarray(W, dtype=float)
    if top_k is None or top_k >= W.shape[1]:
        return W.copy()
    top_k = int(top_k)
    if top_k < 1:
        raise RigError(f"top_k must be at least 1, got {top_k}.", "Use 4 for the GPU path.")
    drop = np.argpartition(W, W.shape[1] - top_k, axis=1)[:, : W.shape[1] - top_k]
    out = W.copy()
    np.put_along_axis(out, drop, 0.0, axis=1)
    return out / out.sum(axis=1, keepdims=True)


def cotan_laplacian_and_mass(V, F):
    """The cotangent Laplacian and the Voronoi mass of a triangle mesh, from one pass over its faces.

    The formulas of libigl's ``cotmatrix`` and ``massmatrix(..., MASSMATRIX_TYPE_VORONOI)``
    (Meyer et al., "Discrete differential-geometry operators for triangulated
    2-manifolds": the mixed Voronoi area, a quarter or an eighth of an obtuse
    triangle's area at its corners), evaluated in the same order of operations on
    the edge lengths and Kahan's area they share, so the entries equal libigl's up
    to rounding (about 1e-15 relative); one sparse assembly instead of two.

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
        Non-degenerate triangles.

    Returns
    -------
    L : (n, n) scipy.sparse.csc_matrix
        Symmetric, negative semidefinite, rows summing to zero.
    mass : (n,) float64
        The Voronoi area of each vertex (0 for a vertex no triangle uses).
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64).reshape(-1, 3)
    n = len(V)
    if len(F) == 0:
        return sp.csc_matrix((n, n)), np.zeros(n)
    P = V[F]                                        # (m, 3 corners, 3)
    l2 = [np.einsum("ij,ij->i", d, d) for d in (P[:, 1] - P[:, 2], P[:, 2] - P[:, 0], P[:, 0] - P[:, 1])]
    l = [np.sqrt(x) for x in l2]                    # l[k]: the edge opposite corner k
    s = np.sort(np.column_stack(l), axis=1)         # Kahan's area formula on the sorted lengths
    x, y, z = s[:, 2], s[:, 1], s[:, 0]
    dblA = 0.5 * np.sqrt((x + (y + z)) * (z - (x - y)) * (z + (x - y)) * (x + (y - z)))
    dblA[~np.isfinite(dblA)] = 0.0
    C = np.empty((3, len(F)))                       # half the cotangent at each corner
    quads = np.empty((3, len(F)))
    with np.errstate(divide="ignore", invalid="ignore"):
        cos = []
        for k in range(3):
            i, j = (k + 1) % 3, (k + 2) % 3
            C[k] = (l2[i] + l2[j] - l2[k]) / dblA / 4.0
            cos.append((l[j] ** 2 + l[i] ** 2 - l[k] ** 2) / (l[i] * l[j] * 2.0))
        bary = [cos[k] * l[k] for k in range(3)]
        total = bary[0] + bary[1] + bary[2]
        part = [bary[k] / total * (dblA * 0.5) for k in range(3)]
    for k in range(3):
        quads[k] = (part[(k + 1) % 3] + part[(k + 2) % 3]) * 0.5
    for k in range(3):                              # an obtuse corner: a half there, quarters elsewhere
        obtuse = cos[k] < 0
        for j in range(3):
            quads[j][obtuse] = (0.25 if j == k else 0.125) * dblA[obtuse]
    mass = np.bincount(F.T.ravel(), weights=quads.ravel(), minlength=n)
    # the edge opposite corner k joins the other two (libigl's edges [1,2], [2,0], [0,1])
    src, dst, w = F[:, [1, 2, 0]].T.ravel(), F[:, [2, 0, 1]].T.ravel(), C.ravel()
    diag = -(np.bincount(src, weights=w, minlength=n) + np.bincount(dst, weights=w, minlength=n))
    ends = np.arange(n)
    L = sp.csc_matrix((np.concatenate([w, w, diag]), (np.concatenate([src, dst, ends]),
                                                      np.concatenate([dst, src, ends]))), shape=(n, n))
    L.sum_duplicates()
    return L, mass


def _laplacian_and_mass(V, F, laplacian):
    n = len(V)
    if len(F):
        if laplacian == "intrinsic_delaunay":
            import igl

            L = sp.csc_matrix(igl.intrinsic_delaunay_cotmatrix(V, F)[0])
            m = np.asarray(igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI).diagonal()).ravel()
        elif laplacian == "cotan":
            L, m = cotan_laplacian_and_mass(V, F)
        else:
            raise RigError(f"Unknown laplacian {laplacian!r}.", "Use 'cotan' or 'intrinsic_delaunay'.")
    else:
        L = sp.csc_matrix((n, n))
        m = np.zeros(n)
    m = np.where(np.isfinite(m), m, 0.0)
    if len(m) < n:  # vertices after the last one a face uses
        m = np.concatenate([m, np.zeros(n - len(m))])
    pos = m[m > 0]
    m[m <= 0] = np.median(pos) if pos.size else 1.0  # unused vertices: weight = nearest bone
    if L.shape[0] < n:
        L = sp.block_diag([L, sp.csc_matrix((n - L.shape[0], n - L.shape[0]))], format="csc")
    return L, m


def _solve(A, B):
    return solve_spd(A, B)  # one Cholesky factorisation, every column (heat_solver)


def _island_text(labels, island, V, names, owner_of_vertex):
    idx = np.flatnonzero(labels == island)
    c = V[idx].mean(axis=0)
    js, counts = np.unique(owner_of_vertex[idx], return_counts=True)
    main = names[int(js[np.argmax(counts)])] if names is not None else f"joint {int(js[np.argmax(counts)])}"
    return (f"island {island} ({idx.size} vertices around ({c[0]:.3g}, {c[1]:.3g}, {c[2]:.3g})), "
            f"now following mostly {main!r}")


def bone_heat(V, F, J, P, *, visibility=True, top_k=None, heat=HEAT_CONSTANT,
              laplacian="cotan", names=None, plane_normal=None, allowed=None):
    """Bone-heat skinning weights, one column per joint.

    Parameters
    ----------
    V : (n, 3) float64
        Rest vertices.
    F : (m, 3) int64
        Triangles. Degenerate (zero-area) triangles are ignored; every
        connected island gets weights, and islands no bone reaches (no bone
        inside or visible) are named in a :class:`RigWarning`.
    J : (k, 3) float64
        Rest joint positions (may lie outside the model).
    P : (k,) int64
        Parents, ``-1`` for the root.
    visibility : bool
        Only let a vertex heat up from bones it can see (Baran and Popovic's
        test, :func:`~creator_nb.algorithms.rig.visibility.bone_visibility`); a bone no vertex sees (one
        outside the model) counts by distance alone. On by default.
    top_k : int, optional
        Keep this many largest weights per row (4 for GPU skinning).
    heat : float
        The heat constant ``c``.
    laplacian : {"cotan", "intrinsic_delaunay"}
        The cotangent Laplacian, or the intrinsic Delaunay one (robust to
        skinny triangles and keeps weights in [0, 1] by the maximum principle).
    names : list of str, optional
        Joint names, for warnings.
    plane_normal : (3,) float64, optional
        Measure the distances to bones (nearest bone and heat rate) in the
        plane perpendicular to this direction: for a model inflated from a
        drawing, whose depth is made up, a fat belly is then as near its spine
        as the outline shows rather than as far as the model is deep, so an arm
        drawn against the body does not out-heat the spine there. The
        visibility test stays three-dimensional.
    allowed : (n, k) bool, optional
        The joints each vertex may take weight from (a model drawn in parts:
        :func:`creator_nb.algorithms.rig.part_weights.allowed_joints`). A
        vertex then heats up only from the nearest of its allowed bones, and
        the weights are confined to them.

    Returns
    -------
    W : (n, k) float64
        Rows >= 0 summing to one; leaf joints' columns are zero.
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    J = np.asarray(J, dtype=float)
    P = np.asarray(P, dtype=np.int64)
    n, k = len(V), len(J)
    if n == 0:
        raise RigError("The model has no vertices to weight.")
    _check_points(V, "V", "vertices")
    _check_points(J, "J", "joint positions")
    if F.ndim != 2 or F.shape[1] != 3 or (F.size and (F.min() < 0 or F.max() >= n)):
        raise RigError("The triangles F must be (m, 3) indices into V.")
    A, B, owner = bone_segments(J, P)
    if len(A) == 0:
        raise RigError("The skeleton has no bones, so there is nothing to weight the model with.",
                       "Give it at least two joints linked by a parent.")
    if plane_normal is not None:
        nrm = np.asarray(plane_normal, dtype=float).ravel()
        if nrm.shape != (3,) or not np.isfinite(nrm).all() or np.linalg.norm(nrm) == 0:
            raise RigError(f"plane_normal must be a nonzero (3,) direction, got {plane_normal!r}.",
                           "Use (0, 0, 1) for a model inflated from a drawing in the x-y plane.")
        plane_normal = nrm / np.linalg.norm(nrm)
    if allowed is not None:
        allowed = np.asarray(allowed, dtype=bool)
        if allowed.shape != (n, k):
            raise RigError(f"allowed must be an (n, k) = ({n}, {k}) mask, got shape {allowed.shape}.")
        # every vertex needs one allowed bone: a row without any may take them all
        allowed = np.where(allowed[:, owner].any(axis=1)[:, None], allowed, True)
    W = _heat_weights(V, F, A, B, owner, k, visibility=visibility, top_k=top_k, heat=heat,
                      laplacian=laplacian, names=names, plane_normal=plane_normal,
                      allowed=None if allowed is None else allowed[:, owner])
    if allowed is not None:
        from creator_nb.algorithms.rig.part_weights import confine
        W = keep_top_k(confine(W, allowed), top_k)
    return W


def point_heat(V, F, C, *, top_k=None, heat=HEAT_CONSTANT, laplacian="cotan"):
    """Heat weights for point handles (each handle a bone of length zero).

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    C : (h, 3) float64
        Handle positions.

    Returns
    -------
    W : (n, h) float64
        Rows >= 0 summing to one.
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    C = np.asarray(C, dtype=float).reshape(-1, 3)
    if len(C) == 0:
        raise RigError("There are no handles to weight the model with.")
    _check_points(V, "V", "vertices")
    _check_points(C, "C", "handle points")
    return _heat_weights(V, F, C, C, np.arange(len(C)), len(C), top_k=top_k, heat=heat, laplacian=laplacian)


def _check_points(X, name, what):
    if X.ndim != 2 or X.shape[1] != 3:
        raise RigError(f"{name} must be an (n, 3) array of {what}, got shape {X.shape}.")
    if not np.isfinite(X).all():
        i = int(np.argwhere(~np.isfinite(X))[0, 0])
        raise RigError(f"{name} has NaN or infinite {what} (first at row {i}).", "Give finite coordinates.")


def _flatten(X, n):
    return X - np.outer(X @ n, n)


def _heat_weights(V, F, A, B, owner, k, *, visibility=False, top_k=None, heat=HEAT_CONSTANT,
                  laplacian="cotan", names=None, plane_normal=None, allowed=None):
    n = len(V)
    diag = float(np.linalg.norm(np.ptp(np.vstack([V, A, B]), axis=0))) or 1.0

    # drop zero-area triangles: their cotangents are undefined
    if len(F):
        area2 = np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
        Fg = F[area2 > 2 * DEGENERATE_AREA * diag ** 2]   # as check_mesh: area2 is twice the area
    else:
        Fg = F
    L, m = _laplacian_and_mass(V, Fg, laplacian)

    if plane_normal is None:
        D = point_segment_distances(V, A, B)  # (n, b)
    else:
        D = point_segment_distances(_flatten(V, plane_normal), _flatten(A, plane_normal), _flatten(B, plane_normal))
    if allowed is not None:     # (n, b): a vertex is heated only by the bones of its own part
        D = np.where(allowed, D, np.inf)
    count, labels = mesh_islands(n, Fg)
    reached = np.zeros(count, bool)
    if visibility and visibility_backend() == "brute":  # pragma: no cover - no Embree at all
        warnings.warn("libigl has no embree here, so bone heat ran without the visibility test: "
                      "weights may reach across gaps (an arm's into the flank).", RigWarning, stacklevel=3)
        visibility = False
    if visibility:
        vis = bone_visibility(V, Fg, A, B, nearest_first=D)  # what the nearest-bone rule needs
        vis[:, ~vis.any(axis=0)] = True  # a bone outside the model (MagicToon allows them): by distance
        Dv = np.where(vis, D, np.inf)
        reached[np.unique(labels[np.isfinite(Dv).any(axis=1)])] = True
    else:
        reached[:] = _islands_holding_bones(V, Fg, labels, count, A, B, D)
    if visibility:
        # unreached islands fall back to plain distance; reached ones keep the test
        D_use = np.where(reached[labels][:, None], Dv, D)
    else:
        D_use = D

    dmin = D_use.min(axis=1)
    seen = np.isfinite(dmin)
    ties = np.zeros(D_use.shape, bool)
    ties[seen] = D_use[seen] <= dmin[seen, None] * (1 + TIE) + TINY
    Pm = np.zeros((n, k))  # p_j: 1/m for the m nearest bones' joints
    for s in range(len(A)):
        Pm[:, owner[s]] = np.maximum(Pm[:, owner[s]], ties[:, s])
    Pm[seen] /= Pm[seen].sum(axis=1, keepdims=True)
    d = np.maximum(dmin, 1e-9 * diag)
    h = np.where(seen, heat * m / d ** 2, 0.0)

    cols = np.flatnonzero(Pm.any(axis=0))
    system = sp.csc_matrix(-L + sp.diags(h))
    Wc = _solve(system, Pm[:, cols] * h[:, None])
    W = np.zeros((n, k))
    W[:, cols] = np.asarray(Wc).reshape(n, len(cols))
    W = np.where(np.isfinite(W), W, 0.0)
    W = np.clip(W, 0.0, None)
    s = W.sum(axis=1, keepdims=True)
    empty = s[:, 0] <= 0
    if empty.any():  # numerically dead rows: nearest bone
        W[empty] = _nearest_rows(D[empty], owner, k)
        s = W.sum(axis=1, keepdims=True)
    W /= s

    if not reached.all():
        owner_of_vertex = owner[np.argmin(D, axis=1)]
        texts = [_island_text(labels, i, V, names, owner_of_vertex) for i in np.flatnonzero(~reached)]
        warnings.warn(
            f"{len(texts)} part(s) of the model are not reached by any bone: " + "; ".join(texts[:8])
            + (" ..." if len(texts) > 8 else "")
            + ". They are weighted by distance to the nearest bones; move a joint into them "
              "or join them to the body if that is wrong.", RigWarning, stacklevel=2)
    return keep_top_k(W, top_k)


def _nearest_rows(D, owner, k):
    W = np.zeros((len(D), k))
    W[np.arange(len(D)), owner[np.argmin(D, axis=1)]] = 1.0
    return W


def _islands_holding_bones(V, F, labels, count, A, B, D):
    """Which islands a bone reaches: passes inside the island, or (open/flat islands) comes
    closer to it than the island is large."""
    reached = np.zeros(count, bool)
    if count == 1:
        return np.ones(1, bool)
    samples = (A[:, None, :] + np.linspace(0, 1, 9)[None, :, None] * (B - A)[:, None, :]).reshape(-1, 3)
    import igl

    face_island = labels[F[:, 0]] if len(F) else np.zeros(0, np.int64)
    has_faces = np.zeros(count, bool)
    has_faces[face_island] = True
    reached[~has_faces] = True  # lone vertices (left by degenerate triangles) just follow the nearest bone
    for i in np.flatnonzero(has_faces):
        idx = np.flatnonzero(labels == i)
        size = float(np.linalg.norm(np.ptp(V[idx], axis=0))) if idx.size > 1 else 0.0
        if D[idx].min() <= 0.05 * size:
            reached[i] = True
            continue
        Fi = F[face_island == i]
        if len(Fi):
            wn = igl.fast_winding_number(V, Fi, samples)
            reached[i] = bool((np.abs(wn) > 0.5).any())
    return reached

