"""Lasso selection of mesh vertices on the screen: projection, inside test, visibility.

A lasso is a closed outline drawn with the mouse over a perspective view; the
vertices it selects are those whose screen projections fall inside it and,
unless selecting *through* the mesh, that are not hidden behind the surface
from the camera (the "limit selection to visible" of mesh editors).

Conventions (declared once here):

* **Screen pixels** ``(x, y)``: the pointer's offset from the top-left *corner* of
  the canvas in CSS pixels, x to the right, y down; pixel ``(i, j)`` covers
  ``[i, i + 1) x [j, j + 1)`` and its centre is ``(i + 0.5, j + 0.5)``. This is what
  a browser's ``clientX - rect.left`` gives, and what the z-buffer of
  :mod:`creator_nb.pictures.render` samples.
* **Camera**: three.js r97's ``PerspectiveCamera``: a world-to-camera ``view``
  matrix (4, 4) (x right, y up, looking down -z), a *vertical* field of view
  ``fov`` in degrees, ``zoom`` (which narrows it: ``tan(fov_eff / 2) =
  tan(fov / 2) / zoom``) and ``aspect = width / height`` of the drawing buffer
  (pythreejs's renderer sets the camera's aspect from its own size). NDC
  ``x = (f / aspect) * xc / -zc``, ``y = f * yc / -zc`` with ``f = 1 / tan(fov_eff / 2)``,
  then ``x_px = (x + 1) / 2 * width`` and ``y_px = (1 - y) / 2 * height``.
* **Depth**: distance along the view direction, ``-zc``; points with depth at most
  zero are behind the camera.
* **Inside**: the *non-zero winding* rule (:func:`creator_nb.algorithms.sketch.winding.winding_number`).
  A self-crossing lasso (a figure of eight) selects both of its lobes, and a region
  circled twice stays selected (the even-odd rule would drop it).

Visibility follows the depth-buffer test of interactive editors: a vertex is seen
when the surface drawn at its pixel is not in front of it. The surface is given as a
face-index buffer (which triangle is seen at each pixel centre, e.g.
:func:`creator_nb.pictures.render.visible_faces`); the depth of that triangle is evaluated
exactly along the vertex's own viewing ray (its plane), not at the pixel centre, so a
vertex on a steep slope is not hidden by its own neighbourhood.
"""
from __future__ import annotations

import numpy as np

from creator_nb.constants import TINY
from creator_nb.errors import SelectionError

__all__ = [
    "SELECTION_MODES",
    "combine_selection",
    "in_lasso",
    "lasso_polygon",
    "screen_project",
    "unproject",
    "visible_points",
]

#: How a lasso combines with the current selection.
SELECTION_MODES = ("replace", "add", "subtract")
#: Pixels within which a lasso's points count as one (and as a straight line).
_SAME_PIXEL = 0.5
#: Default allowance (in pixel footprints) before a surface in front counts as hiding a vertex.
_DEPTH_TOLERANCE_PX = 1.5


def _focal(fov: float, zoom: float) -> float:
    """``1 / tan(fov_eff / 2)`` of a three.js PerspectiveCamera."""
    return float(zoom) / np.tan(np.radians(float(fov)) / 2.0)


def screen_project(X, view, fov: float, width: int, height: int, zoom: float = 1.0):
    """Screen pixels and depths of world points, as three.js draws them.

    Parameters
    ----------
    X : (n, 3) float array
        World positions.
    view : (4, 4) float array
        World-to-camera matrix (three.js ``camera.matrixWorldInverse``).
    fov : float
        Vertical field of view, degrees.
    width, height : int
        Drawing-buffer size in pixels (its ratio is the aspect).
    zoom : float
        The camera's ``zoom``.

    Returns
    -------
    xy : (n, 2) float64
        Screen pixels (see the module's conventions); meaningless where ``depth <= 0``.
    depth : (n,) float64
        Distance in front of the camera along its view direction.
    """
    X = np.asarray(X, dtype=np.float64).reshape(-1, 3)
    view = np.asarray(view, dtype=np.float64)
    Xc = X @ view[:3, :3].T + view[:3, 3]
    depth = -Xc[:, 2]
    w = np.where(np.abs(depth) < TINY, TINY, depth)
    f = _focal(fov, zoom)
    aspect = width / height
    x = (Xc[:, 0] / w * (f / aspect) + 1.0) * 0.5 * width
    y = (1.0 - Xc[:, 1] / w * f) * 0.5 * height
    return np.stack([x, y], axis=1), depth


def unproject(xy, depth, view, fov: float, width: int, height: int, zoom: float = 1.0) -> np.ndarray:
    """World points seen at screen pixels ``xy`` at distances ``depth``; inverse of :func:`screen_project`.

    Parameters
    ----------
    xy : (n, 2) float array
        Screen pixels.
    depth : float or (n,) float array
        Distance in front of the camera along its view direction.
    view, fov, width, height, zoom
        As in :func:`screen_project`.

    Returns
    -------
    (n, 3) float64
        World positions.
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    d = np.broadcast_to(np.asarray(depth, dtype=np.float64), (len(xy),))
    f = _focal(fov, zoom)
    aspect = width / height
    ndc_x = 2.0 * xy[:, 0] / width - 1.0
    ndc_y = 1.0 - 2.0 * xy[:, 1] / height
    Xc = np.stack([ndc_x * d * aspect / f, ndc_y * d / f, -d], axis=1)
    view = np.asarray(view, dtype=np.float64)
    R, t = view[:3, :3], view[:3, 3]
    return (Xc - t) @ R          # R orthonormal: world = R^T (Xc - t)


def lasso_polygon(points, *, min_points: int = 3) -> np.ndarray:
    """The outline of a lasso as drawn, checked and cleaned.

    Consecutive repeats (within half a pixel) and a closing point equal to the
    first are dropped; the closing edge back to the first point is implied.

    Parameters
    ----------
    points : (k, 2) float array
        Screen pixels in drawing order.
    min_points : int
        Fewest distinct points a lasso needs (three make a triangle).

    Returns
    -------
    (k', 2) float64
        The polygon.

    Raises
    ------
    SelectionError
        Fewer than ``min_points`` distinct points, non-finite coordinates, or all
        points on one line (no area).
    """
    try:
        P = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    except (TypeError, ValueError):
        raise SelectionError("The lasso's points are not pairs of pixel coordinates.",
                             "Pass a (k, 2) array of (x, y) screen pixels.") from None
    if not np.all(np.isfinite(P)):
        raise SelectionError("The lasso has points with NaN or infinite coordinates.",
                             "Draw the lasso again inside the view.")
    if len(P):
        keep = np.ones(len(P), dtype=bool)
        keep[1:] = np.linalg.norm(np.diff(P, axis=0), axis=1) > _SAME_PIXEL
        P = P[keep]
        while len(P) > 1 and np.linalg.norm(P[-1] - P[0]) <= _SAME_PIXEL:
            P = P[:-1]
    where = tuple(P[0]) if len(P) else None
    if len(P) < min_points:
        raise SelectionError(f"The lasso has only {len(P)} distinct point{'s' if len(P) != 1 else ''}; "
                             f"it needs at least {min_points}.",
                             "Press the mouse, drag it around the region, and release.", where=where)
    C = P - P.mean(axis=0)
    thickness = np.linalg.svd(C, compute_uv=False)[-1] / np.sqrt(len(P))
    if thickness <= _SAME_PIXEL:
        raise SelectionError("The lasso is a line: it encloses no area.",
                             "Drag around the region (a loop), not along it.", where=where)
    return P


def in_lasso(xy, polygon) -> np.ndarray:
    """Which screen points the lasso encloses (non-zero winding rule).

    Parameters
    ----------
    xy : (n, 2) float array
        Screen pixels (e.g. from :func:`screen_project`).
    polygon : (k, 2) float array
        The lasso (from :func:`lasso_polygon`); may cross itself.

    Returns
    -------
    (n,) bool
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    P = np.asarray(polygon, dtype=np.float64).reshape(-1, 2)
    out = np.zeros(len(xy), dtype=bool)
    if len(P) < 3 or not len(xy):
        return out
    lo, hi = P.min(axis=0), P.max(axis=0)
    cand = np.flatnonzero(np.all((xy >= lo) & (xy <= hi), axis=1))   # a cheap box test first
    if len(cand):
        out[cand] = _winding_banded(xy[cand], P) != 0
    return out


def _winding_banded(Q, P) -> np.ndarray:
    """Winding numbers of points around a closed polygon, edge by edge over horizontal bands.

    The same numbers as :func:`creator_nb.algorithms.sketch.winding.winding_number` (Alciatore
    and Miranda's crossing count with signs), but each edge only meets the points whose
    height lies within its own span (found by binary search over the points sorted by
    height), so the work grows with the points times the edges crossing a horizontal
    line, not with the points times all the edges. This suits a lasso (thousands of
    vertices, hundreds of edges, one Python step per edge); ``winding_number``, one
    array operation over all pairs, suits short queries against long contours.

    Parameters
    ----------
    Q : (m, 2) float array
        Query points.
    P : (k, 2) float array
        Polygon, closing edge implied; may cross itself.

    Returns
    -------
    (m,) int64
    """
    Q = np.asarray(Q, dtype=np.float64).reshape(-1, 2)
    P = np.asarray(P, dtype=np.float64).reshape(-1, 2)
    w = np.zeros(len(Q), dtype=np.int64)
    if len(P) < 3 or not len(Q):
        return w
    order = np.argsort(Q[:, 1], kind="stable")
    ys = Q[order, 1]
    A, B = P, np.roll(P, -1, axis=0)
    lo = np.searchsorted(ys, np.minimum(A[:, 1], B[:, 1]), side="left")
    hi = np.searchsorted(ys, np.maximum(A[:, 1], B[:, 1]), side="left")
    for i in np.flatnonzero(hi > lo):
        (ax, ay), (bx, by) = A[i], B[i]
        idx = order[lo[i]:hi[i]]
        q = Q[idx]
        cross = (bx - ax) * (q[:, 1] - ay) - (q[:, 0] - ax) * (by - ay)
        if by > ay:      # upward: ay <= y < by, the point left of the edge
            w[idx] += cross > 0
        else:            # downward: by <= y < ay, the point right of the edge
            w[idx] -= cross < 0
    return w


def visible_points(X, F, view, fov: float, face_buffer, zoom: float = 1.0, *, near: float = 0.0,
                   tolerance: float = _DEPTH_TOLERANCE_PX, which=None) -> np.ndarray:
    """Which mesh vertices the camera sees (not hidden behind the surface).

    Parameters
    ----------
    X : (n, 3) float array
        World positions of the mesh vertices, as drawn.
    F : (m, 3) int array
        Triangles; ``face_buffer`` indexes them.
    view, fov, zoom
        The camera, as in :func:`screen_project`.
    face_buffer : (height, width) int array
        The triangle seen at each pixel centre, -1 where none is (e.g.
        :func:`creator_nb.pictures.render.visible_faces` with the same camera and size).
    near : float
        Vertices nearer than this (or behind the camera) are not seen.
    tolerance : float
        How far (in pixel footprints, the width a pixel covers at the vertex's depth)
        a surface may lie in front of a vertex without hiding it.
    which : (k,) int array, optional
        Test only these vertices (default all).

    Returns
    -------
    (k,) bool
        For each tested vertex: seen. A vertex counts as seen when nothing is drawn at
        its pixel, when a triangle it belongs to is drawn at its pixel or at one of the 8
        around it, or when the triangle drawn at its pixel, cut by the vertex's viewing
        ray, is not nearer than the tolerance (no tolerance when all the vertex's own
        triangles turn away from the camera: the far side of a thin plate stays hidden).
        Vertices off the screen are not seen.
    """
    X = np.asarray(X, dtype=np.float64).reshape(-1, 3)
    F = np.asarray(F, dtype=np.int64).reshape(-1, 3)
    fb = np.asarray(face_buffer)
    H, W = fb.shape
    idx = np.arange(len(X)) if which is None else np.asarray(which, dtype=np.int64).reshape(-1)
    seen = np.zeros(len(idx), dtype=bool)
    if not len(idx):
        return seen
    xy, depth = screen_project(X[idx], view, fov, W, H, zoom)
    px, py = np.floor(xy[:, 0]).astype(np.int64), np.floor(xy[:, 1]).astype(np.int64)
    ok = (depth > max(near, 0.0)) & (px >= 0) & (px < W) & (py >= 0) & (py < H)
    k = np.flatnonzero(ok)
    if not len(k):
        return seen
    v, px, py = idx[k], px[k], py[k]
    face = fb[py, px]
    res = face < 0                                                   # nothing in front at that pixel
    # a triangle of the vertex's own at its pixel or next to it
    for dy in (0, -1, 1):
        for dx in (0, -1, 1):
            f = fb[np.clip(py + dy, 0, H - 1), np.clip(px + dx, 0, W - 1)]
            res |= (f >= 0) & (F[np.maximum(f, 0)] == v[:, None]).any(axis=1)
    # else: where the drawn triangle's plane cuts the vertex's ray, s * p (s = 1 at the vertex)
    test = np.flatnonzero(~res)
    if len(test):
        view = np.asarray(view, dtype=np.float64)
        Xc = X @ view[:3, :3].T + view[:3, 3]
        T = Xc[F[face[test]]]                                        # (t, 3, 3)
        n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
        p = Xc[v[test]]
        num = np.einsum("ij,ij->i", n, T[:, 0])
        den = np.einsum("ij,ij->i", n, p)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = num / den
        footprint = 2.0 / (_focal(fov, zoom) * H)                    # pixel width / depth
        # a vertex whose triangles all turn away lies on the far side of the surface: whatever is
        # drawn in front of it hides it, however thin the shape (the tolerance is for the near side)
        Fv = F[np.any(np.isin(F, v[test]), axis=1)]
        Tv = Xc[Fv]
        nv = np.cross(Tv[:, 1] - Tv[:, 0], Tv[:, 2] - Tv[:, 0])
        facing = np.einsum("ij,ij->i", nv, -Tv[:, 0]) > 0               # the eye is the origin here
        has_front = np.zeros(len(X), dtype=bool)
        has_front[Fv[facing].ravel()] = True
        allowance = np.where(has_front[v[test]], tolerance * footprint, 0.0)
        in_front = np.isfinite(s) & (s > 0) & (s < 1.0 - allowance - 1e-12)
        res[test] = ~in_front
    seen[k] = res
    return seen


def combine_selection(current, picked, mode: str = "replace") -> list[int]:
    """The selection after a lasso.

    Parameters
    ----------
    current : sequence of int
        Selected vertices, in the order they were picked.
    picked : sequence of int
        Vertices the lasso enclosed.
    mode : {'replace', 'add', 'subtract'}
        ``replace``: the lasso's vertices; ``add``: the current ones, then the lasso's
        new ones; ``subtract``: the current ones the lasso did not enclose.

    Returns
    -------
    list of int
        Without repeats; the current order is kept, new vertices come in index order.
    """
    if mode not in SELECTION_MODES:
        raise SelectionError(f"mode={mode!r} is not a selection mode.", f"Use one of {SELECTION_MODES}.")
    picked = sorted({int(i) for i in np.asarray(picked, dtype=np.int64).reshape(-1)})
    current = list(dict.fromkeys(int(i) for i in current))
    if mode == "replace":
        return picked
    taken = set(picked)
    if mode == "subtract":
        return [i for i in current if i not in taken]
    have = set(current)
    return current + [i for i in picked if i not in have]
