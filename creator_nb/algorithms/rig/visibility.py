"""Baran and Popovic's visibility test for bone heat: which bones each vertex sees.

Baran and Popovic ("Automatic rigging and animation of 3D characters") let a
vertex heat up only from bones it can see: vertex ``v`` sees bone ``AB`` when
the segment from ``q``, the point of ``AB`` nearest to ``v``, to ``v`` crosses
no triangle of the model before it reaches ``v`` (libigl's embree
``bone_visible`` tests the same segment). Here the segment is shortened at
``v``'s end by :data:`END_GAP` of the model's size, so the triangles around
``v`` (and those of a seam's duplicate of ``v``) do not count.

Bone heat only needs, per vertex, the nearest bone it sees (and the bones tied
with it), and which bones no vertex sees at all. With ``nearest_first`` the
test walks each vertex's bones from the nearest outwards and stops there, so it
casts about one ray per vertex instead of one per vertex and bone; the bones
no vertex saw on that walk are then tested against every vertex. Entries it
did not need stay ``False`` ("hidden or not needed"). A vertex near a joint is
as far from the bones meeting there (the joint is the nearest point of each):
that one segment is cast once, not once per bone.

Ray casting, one acceleration structure per call built over the model's own
triangles:

* ``"embreex"``: Embree through embreex (in the ``test`` and ``bench``
  extras), every ray of a round in one batch;
* ``"libigl-embree"``: the Embree inside libigl's wheels, one ray per call
  (used when embreex is absent);
* ``"brute"``: every segment against every triangle in numpy, in double
  precision (a reference for small meshes).
"""
from __future__ import annotations

import numpy as np

from creator_nb.constants import TINY

__all__ = ["bone_visibility", "segments_blocked", "nearest_on_segments", "visibility_backend",
           "BACKENDS", "BACKEND_NAMES", "END_GAP"]

#: Backends in the order they are tried.
BACKENDS = ("embreex", "libigl-embree", "brute")
BACKEND_NAMES = {
    "embreex": "Embree via embreex, batched rays",
    "libigl-embree": "Embree inside libigl, one ray per call",
    "brute": "numpy, every segment against every triangle",
}
#: The segment stops this far (relative to the model's bounding-box diagonal) before the vertex: far
#: enough that a single-precision ray (Embree) grazing the faces around the vertex stops short of
#: them (at 1e-5, hypothesis found rays on a coarse torus that Embree saw hit those faces).
END_GAP = 1e-3
#: Segment starts closer than this (relative to the model's size) are one point: a vertex tied between
#: two bones at the joint they share tests that joint once (the two nearest points differ by rounding).
SAME_POINT = 1e-12
#: Relative slack on the distance ties bone heat takes (wider than its own tie rule: testing more is harmless).
SLACK = 1e-3


def _available(backend):
    if backend == "embreex":
        try:
            import embreex.mesh_construction  # noqa: F401
            import embreex.rtcore_scene  # noqa: F401
        except Exception:
            return False
        return True
    if backend == "libigl-embree":
        try:
            import igl.embree  # noqa: F401
        except Exception:  # pragma: no cover - libigl built without embree
            return False
        return True
    return True


def visibility_backend():
    """The ray caster :func:`bone_visibility` uses here (a key of :data:`BACKEND_NAMES`)."""
    return next(b for b in BACKENDS if _available(b))


def nearest_on_segments(X, A, B):
    """The point of segment ``(A[i], B[i])`` nearest to ``X[i]``, row by row.

    Parameters
    ----------
    X, A, B : (r, 3) float64

    Returns
    -------
    Q : (r, 3) float64
    """
    AB = B - A
    L2 = np.maximum(np.einsum("ij,ij->i", AB, AB), TINY)
    t = np.clip(np.einsum("ij,ij->i", X - A, AB) / L2, 0.0, 1.0)
    return A + t[:, None] * AB


class _Caster:
    """Segments against one model's triangles (``blocked(Q, X)``: any triangle between Q and X)."""

    def __init__(self, V, F, backend):
        self.backend = backend
        self.V, self.F = V, F
        self.center = V.mean(axis=0) if len(V) else np.zeros(3)
        self.size = float(np.linalg.norm(np.ptp(V, axis=0))) if len(V) else 1.0
        self.gap = END_GAP * (self.size or 1.0)
        self.scene = None
        if len(F) == 0:
            return
        if backend == "embreex":
            from embreex import mesh_construction, rtcore_scene

            self.scene = rtcore_scene.EmbreeScene()
            mesh_construction.TriangleMesh(self.scene, (V - self.center).astype(np.float32),
                                           F.astype(np.int32))
        elif backend == "libigl-embree":
            import igl.embree

            self.scene = igl.embree.EmbreeIntersector()
            self.scene.init(np.asfortranarray(V - self.center, dtype=np.float32),
                            np.asfortranarray(F, dtype=np.int32), True)

    def blocked(self, Q, X):
        """(r,) bool: a triangle crosses the segment from ``Q[i]`` to ``X[i]`` before ``X[i]``."""
        r = len(Q)
        out = np.zeros(r, bool)
        if r == 0 or len(self.F) == 0:
            return out
        d = X - Q
        length = np.linalg.norm(d, axis=1)
        tfar = 1.0 - self.gap / np.maximum(length, TINY)
        live = tfar > 0           # a vertex (almost) on its bone sees it
        if not live.any():
            return out
        idx = np.flatnonzero(live)
        if self.backend == "embreex":
            hit = self.scene.run((Q[idx] - self.center).astype(np.float32), d[idx].astype(np.float32),
                                 dists=tfar[idx].astype(np.float32), query="OCCLUDED")
            out[idx] = np.asarray(hit) >= 0
        elif self.backend == "libigl-embree":
            O32 = np.ascontiguousarray(Q[idx] - self.center, dtype=np.float32)
            D32 = np.ascontiguousarray(d[idx], dtype=np.float32)
            first = self.scene.intersectRay_first
            out[idx] = [first(o, v, 0.0, float(t))[0] >= 0 for o, v, t in zip(O32, D32, tfar[idx])]
        else:
            out[idx] = _brute_blocked(self.V, self.F, Q[idx], d[idx], tfar[idx])
        return out


def _brute_blocked(V, F, O, D, tfar, chunk=2_000_000):
    """Möller and Trumbore's ray-triangle test, every ray against every triangle (double precision)."""
    v0, e1, e2 = V[F[:, 0]], V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]
    out = np.zeros(len(O), bool)
    step = max(1, chunk // max(len(F), 1))
    for s in range(0, len(O), step):
        o, dd, tf = O[s:s + step, None, :], D[s:s + step, None, :], tfar[s:s + step, None]
        p = np.cross(dd, e2[None])
        det = np.einsum("rfk,fk->rf", p, e1)
        ok = np.abs(det) > 1e-300
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        sv = o - v0[None]
        u = np.einsum("rfk,rfk->rf", sv, p) * inv
        q = np.cross(sv, e1[None])
        v = np.einsum("rfk,rfk->rf", np.broadcast_to(dd, q.shape), q) * inv
        t = np.einsum("rfk,fk->rf", q, e2) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0) & (t <= tf)
        out[s:s + step] = hit.any(axis=1)
    return out


def segments_blocked(V, F, Q, X, *, backend=None):
    """Whether a triangle of ``(V, F)`` crosses each segment ``Q[i] -> X[i]`` before ``X[i]``.

    Parameters
    ----------
    V : (n, 3) float64
    F : (m, 3) int64
    Q, X : (r, 3) float64
        Segment starts and ends; the last :data:`END_GAP` (relative to the
        model's size) before ``X`` is not tested.
    backend : str, optional
        One of :data:`BACKENDS` (default :func:`visibility_backend`).

    Returns
    -------
    (r,) bool
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64).reshape(-1, 3)
    caster = _Caster(V, F, backend or visibility_backend())
    return caster.blocked(np.asarray(Q, float).reshape(-1, 3), np.asarray(X, float).reshape(-1, 3))


def bone_visibility(V, F, A, B, *, nearest_first=None, slack=SLACK, backend=None):
    """Which bones each vertex sees (Baran and Popovic's visibility test).

    Parameters
    ----------
    V : (n, 3) float64
        Vertices.
    F : (m, 3) int64
        Triangles (the ones that block).
    A, B : (b, 3) float64
        Bone segments.
    nearest_first : (n, b) float64, optional
        The distances bone heat ranks the bones by (3-D or in a plane). Then
        only what bone heat needs is tested: per vertex its bones from the
        nearest outwards, up to the nearest one it sees and the bones within
        ``slack`` (relative) of that distance; then every vertex against each
        bone no vertex saw on that walk. Without it every pair is tested.
    slack : float
        Relative distance within which bones count as tied with the nearest seen one.
    backend : str, optional
        One of :data:`BACKENDS` (default :func:`visibility_backend`).

    Returns
    -------
    vis : (n, b) bool
        ``vis[i, s]``: vertex ``i`` sees bone ``s``. With ``nearest_first``,
        pairs that were not needed are False; the nearest visible bone of
        each vertex (and its ties), and whether a bone is seen by any vertex,
        are the same as with every pair tested.
    """
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64).reshape(-1, 3)
    A = np.asarray(A, dtype=float).reshape(-1, 3)
    B = np.asarray(B, dtype=float).reshape(-1, 3)
    n, b = len(V), len(A)
    caster = _Caster(V, F, backend or visibility_backend())
    vis = np.zeros((n, b), bool)
    if n == 0 or b == 0:
        return vis

    def test(rows, bones):
        ok = ~caster.blocked(nearest_on_segments(V[rows], A[bones], B[bones]), V[rows])
        vis[rows[ok], bones[ok]] = True
        return ok

    if nearest_first is None:
        rows, bones = np.divmod(np.arange(n * b), b)
        test(rows, bones)
        return vis
    D = np.asarray(nearest_first, dtype=float)
    if D.shape != (n, b):
        raise ValueError(f"nearest_first must be ({n}, {b}), got {D.shape}")
    order = np.argsort(D, axis=1, kind="stable")
    Ds = np.take_along_axis(D, order, axis=1)
    tested = np.zeros((n, b), bool)
    found = np.full(n, np.inf)              # distance of the nearest bone seen so far
    rows = np.arange(n)
    last_q = np.full((n, 3), np.nan)        # each vertex's last segment start and what its ray found
    last_ok = np.zeros(n, bool)
    same = SAME_POINT * (caster.size or 1.0)
    for rank in range(b):
        d = Ds[rows, rank]
        want = ~np.isfinite(found[rows]) | (d <= found[rows] * (1 + slack) + TINY)
        rows, d = rows[want], d[want]
        if rows.size == 0:
            break
        bones = order[rows, rank]
        Q = nearest_on_segments(V[rows], A[bones], B[bones])
        # bones tied at a joint they share have the same nearest point: the same segment, no new ray
        again = np.einsum("ij,ij->i", Q - last_q[rows], Q - last_q[rows]) <= same * same
        ok = last_ok[rows].copy()
        cast = np.flatnonzero(~again)
        ok[cast] = ~caster.blocked(Q[cast], V[rows[cast]])
        vis[rows[ok], bones[ok]] = True
        last_q[rows], last_ok[rows] = Q, ok
        tested[rows, bones] = True
        found[rows[ok]] = np.minimum(found[rows[ok]], d[ok])
    for s in np.flatnonzero(~vis.any(axis=0)):   # seen by none on the walk: by any at all?
        rest = np.flatnonzero(~tested[:, s])
        if rest.size:
            test(rest, np.full(rest.size, s))
    return vis
