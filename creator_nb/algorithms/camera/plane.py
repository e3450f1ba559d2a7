"""Support planes in a photo: RANSAC on depth, or a clicked rectangle's vanishing geometry.

The plane a model stands on (CREATOR's "AR plane detection", MagicToon's image target) is
found in the camera frame of :mod:`creator_nb.algorithms.camera.pinhole` (x right, y up, looking down
-z), as ``n . X + offset = 0`` with the unit normal ``n`` pointing to the camera's side, so
``offset > 0`` is the camera's distance to the plane.

* :func:`ransac_plane`: RANSAC (Fischler & Bolles, "Random sample consensus", 1981) on the
  back-projected depth pixels, restricted to normals within ``max_tilt_deg`` of "up" (the
  dominant plane in a room is often a wall), each minimal sample drawn from a small image window
  (nearby pixels lie on the same surface far more often than random ones), scored in one
  vectorised pass, then least-squares refitted on the largest connected component of its
  inliers and checked for area and extent (a thin band of a chair back is no floor).
* :func:`plane_from_quad`: four clicked image corners of a rectangle (a rug, a tile, a sheet of
  paper): the two vanishing points of its opposite sides give two directions in the plane
  (Hartley & Zisserman, "Multiple View Geometry", ch. 8), their cross product the normal; one
  known length, the rectangle's size, or an assumed camera height sets the distance.
* :func:`plane_frame`: the plane as a right-handed frame (y = normal) for placing models.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from creator_nb.errors import PhotoARError
from creator_nb.algorithms.camera import pinhole as cam

__all__ = [
    "PlaneFit",
    "fit_plane_lstsq",
    "ransac_plane",
    "plane_from_quad",
    "plane_from_directions",
    "plane_frame",
    "ray_plane",
    "check_convex_quad",
    "angle_deg",
    "DEFAULT_CAMERA_HEIGHT",
    "CLICK_HINT",
]

#: Camera height above the floor assumed when nothing sets the scale (a hand-held photo), metres.
DEFAULT_CAMERA_HEIGHT = 1.5
#: What to offer when the plane cannot be found from depth.
CLICK_HINT = ("Click the four corners of a rectangle on the floor or table (a rug, a tile, a sheet "
              "of paper), or put a sheet of paper in the picture.")


@dataclass
class PlaneFit:
    """A plane in the camera frame.

    Attributes
    ----------
    normal : (3,) float64
        Unit normal, pointing to the camera's side.
    offset : float
        ``n . X + offset = 0``; the camera's distance to the plane.
    point : (3,) float64
        A point of the plane (centroid of the inliers or of the rectangle).
    corners : (4, 3) float64
        A rectangle on the plane covering the support (inliers' oriented extent, or the clicked
        rectangle), counter-clockwise seen from above.
    area : float
        Supported area in square metres (inlier surface, or the rectangle's area).
    mask : (H, W) bool or None
        Inlier pixels (the connected component kept), for depth planes.
    source : str
        ``"depth"``, ``"clicks"`` or ``"sheet"``.
    info : dict
        Diagnostics: ``n_inliers``, ``rms``, ``tilt_deg``, ``trials``, ``orthogonality_deg`` ...
    """

    normal: np.ndarray
    offset: float
    point: np.ndarray
    corners: np.ndarray
    area: float
    mask: np.ndarray | None = None
    source: str = "depth"
    info: dict = field(default_factory=dict)

    def distance(self, X) -> np.ndarray:
        """Signed distances ``(n,)`` of points ``X (n, 3)`` (positive on the camera's side)."""
        return np.asarray(X, float).reshape(-1, 3) @ self.normal + self.offset

    def frame(self) -> np.ndarray:
        """Plane-to-camera transform ``(4, 4)`` (see :func:`plane_frame`)."""
        return plane_frame(self.normal, self.point)


def angle_deg(a, b) -> float:
    """Angle in degrees between two directions (unsigned: 0..180)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    c = np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def fit_plane_lstsq(X):
    """Total least-squares plane through points ``X (n, 3)``: ``(normal (3,), offset, rms)``."""
    X = np.asarray(X, dtype=np.float64).reshape(-1, 3)
    if len(X) < 3:
        raise PhotoARError("A plane needs at least three points.", hint=CLICK_HINT)
    c = X.mean(axis=0)
    _, s, Vt = np.linalg.svd(X - c, full_matrices=False)
    n = Vt[2]
    return n, float(-n @ c), float(s[2] / np.sqrt(len(X)))


def plane_frame(normal, point, x_hint=(1.0, 0.0, 0.0)) -> np.ndarray:
    """Plane-to-camera transform ``(4, 4)``: origin ``point``, y along ``normal``, x along
    ``x_hint`` projected on the plane (the camera's right by default), z = x cross y."""
    y = np.asarray(normal, float) / np.linalg.norm(normal)
    x = np.asarray(x_hint, float) - np.dot(x_hint, y) * y
    if np.linalg.norm(x) < 1e-6:
        x = np.array([0.0, 0.0, 1.0]) - y[2] * y
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, point
    return T


def ray_plane(origins, dirs, normal, offset):
    """Where rays ``origins + t dirs`` meet the plane ``n . X + offset = 0``.

    Returns ``(t (n,), X (n, 3))``; ``t`` is NaN where a ray is parallel to the plane and
    negative where the plane is behind the ray.
    """
    o = np.asarray(origins, float).reshape(-1, 3)
    d = np.asarray(dirs, float).reshape(-1, 3)
    nd = d @ normal
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -(o @ normal + offset) / nd
    t[np.abs(nd) < 1e-12] = np.nan
    return t, o + t[:, None] * d


def _rectangle_on_plane(X, normal, point):
    """Oriented rectangle ``(4, 3)`` (2-D PCA on the plane, 2nd-98th percentiles) of points
    ``X`` and its side lengths."""
    T = plane_frame(normal, point)
    local = (X - point) @ T[:3, :3]
    xz = local[:, [0, 2]]
    c = xz.mean(axis=0)
    _, _, Vt = np.linalg.svd(xz - c, full_matrices=False)
    q = (xz - c) @ Vt.T
    lo, hi = np.percentile(q, 2, axis=0), np.percentile(q, 98, axis=0)
    box = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]]) @ Vt + c
    pts = np.column_stack([box[:, 0], np.zeros(4), box[:, 1]]) @ T[:3, :3].T + point
    e1, e2 = pts[1] - pts[0], pts[3] - pts[0]
    if np.dot(np.cross(e1, e2), normal) > 0:  # counter-clockwise seen from the normal's side
        pts = pts[[0, 3, 2, 1]]
    return pts, hi - lo


def _surface_area(P, mask):
    """Area (m^2) of the grid cells of ``P (H, W, 3)`` whose four corners are in ``mask``."""
    a, b, c, d = P[:-1, :-1], P[:-1, 1:], P[1:, :-1], P[1:, 1:]
    m = mask[:-1, :-1] & mask[:-1, 1:] & mask[1:, :-1] & mask[1:, 1:]
    if not m.any():
        return 0.0
    a, b, c, d = a[m], b[m], c[m], d[m]
    return float(0.5 * (np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
                        + np.linalg.norm(np.cross(b - d, c - d), axis=1).sum()))


def _components(mask, k, min_size):
    """Up to ``k`` largest 4-connected components of ``mask`` with at least ``min_size`` pixels."""
    from skimage.measure import label

    lab = label(mask, connectivity=1)
    counts = np.bincount(lab.ravel())
    counts[0] = 0
    order = np.argsort(-counts)[:k]
    return [lab == i for i in order if counts[i] >= max(min_size, 3)]


def _refit(P, pts, vy, vx, normal, thr_all, seed_mask, rounds=3):
    """Least-squares refits on the component of the inliers that overlaps ``seed_mask`` most."""
    H, Wd = seed_mask.shape
    mask = seed_mask
    nn = normal
    for _ in range(rounds):
        X = P[mask]
        nn2, dd2, rms = fit_plane_lstsq(X)
        if nn2 @ nn < 0:
            nn2, dd2 = -nn2, -dd2
        nn, dd = nn2, dd2
        inl = np.abs(pts @ nn + dd) < thr_all
        new = np.zeros((H, Wd), bool)
        new[vy[inl], vx[inl]] = True
        from skimage.measure import label

        lab = label(new, connectivity=1)
        hits = np.bincount(lab[mask & new], minlength=lab.max() + 1)
        hits[0] = 0
        if hits.max() == 0:
            break
        mask = lab == int(np.argmax(hits))
    X = P[mask]
    nn, dd, rms = fit_plane_lstsq(X) if len(X) >= 3 else (nn, dd, np.inf)
    if nn @ normal < 0:
        nn, dd = -nn, -dd
    return nn, dd, rms, mask


def _check(P, res, n_valid, up, threshold, relative_threshold, min_inlier_fraction, min_area,
           min_extent, max_tilt_deg):
    """``(why, PlaneFit)``: why the refitted plane is no support plane (None if it is)."""
    nn, dd, rms, mask = res
    X = P[mask]
    frac = len(X) / n_valid
    if frac < min_inlier_fraction:
        return f"only {100 * frac:.1f}% of the pixels lie on it", None
    Xp = X - np.outer(X @ nn + dd, nn)
    corners, sides = _rectangle_on_plane(Xp, nn, Xp.mean(axis=0))
    area = _surface_area(P - (np.einsum("hwk,k->hw", P, nn) + dd)[..., None] * nn, mask)
    tilt = angle_deg(nn, up)
    if area < min_area:
        return f"its area is only {area:.2f} m^2", None
    if sides.min() < min_extent:
        return f"it is a band only {sides.min():.2f} m wide", None
    if rms > 0.5 * np.median(threshold + relative_threshold * (-X[:, 2])):
        # residuals spread evenly over the inlier band: it slices through another surface
        return f"its points are not flat (rms {100 * rms:.1f} cm)", None
    if tilt > max_tilt_deg:
        return f"after refitting it is tilted {tilt:.0f} degrees from up", None
    return None, PlaneFit(normal=nn, offset=float(dd), point=X.mean(axis=0), corners=corners, area=area,
                          mask=mask, source="depth",
                          info={"n_inliers": int(mask.sum()), "inlier_fraction": float(frac),
                                "rms": float(rms), "tilt_deg": tilt})


def ransac_plane(P, up=None, *, threshold=0.02, relative_threshold=0.01, trials=300,
                 max_tilt_deg=35.0, window=25, sample=20000, min_inlier_fraction=0.03,
                 min_area=0.1, min_extent=0.25, prefer="largest", candidates=6, seed=0,
                 progress=None) -> PlaneFit:
    """The floor or a table top in back-projected depth.

    Parameters
    ----------
    P : (H, W, 3) float
        Camera-frame points (:func:`creator_nb.algorithms.camera.pinhole.back_project`), NaN where missing.
    up : (3,) float, optional
        The world's up in the camera frame (from gravity or a trajectory); the image's vertical
        ``(0, 1, 0)`` when not known.
    threshold, relative_threshold : float
        Inlier distance: ``threshold + relative_threshold * depth`` metres (depth noise grows
        with distance).
    trials : int
        RANSAC hypotheses, scored together.
    max_tilt_deg : float
        Largest angle between a candidate normal and ``up``.
    window : int
        The 2nd and 3rd sample points are drawn within this many pixels of the first.
    sample : int
        Points scored per hypothesis (a random subset; the refit uses all).
    min_inlier_fraction, min_area, min_extent : float
        A plane must hold this fraction of the valid pixels, this many square metres, and be at
        least ``min_extent`` metres across in both directions.
    prefer : {"largest", "lowest", "highest"}
        Among acceptable planes: the one with most inliers, the lowest (the floor) or the
        highest (a table top).
    candidates : int
        Best distinct hypotheses refitted and checked, in order (twice as many when ``prefer``
        is not "largest": the preferred ones, then the largest).
    seed : int
        Random seed (results are reproducible).
    progress : callable, optional
        ``progress(fraction)`` during the fit.

    Returns
    -------
    PlaneFit

    Raises
    ------
    PhotoARError
        Too few valid depth pixels, no hypothesis near "up", or no candidate that passes the
        area/extent/inlier checks; the message offers the four clicks.
    """
    P = np.asarray(P, dtype=np.float64)
    if P.ndim != 3 or P.shape[2] != 3:
        raise PhotoARError(f"Expected an (H, W, 3) grid of points, not shape {P.shape}.",
                           hint="Back-project the depth map first (camera.back_project).")
    if prefer not in ("largest", "lowest", "highest"):
        raise PhotoARError(f"prefer must be 'largest', 'lowest' or 'highest', not {prefer!r}.", hint="")
    H, Wd = P.shape[:2]
    up = np.array([0.0, 1.0, 0.0]) if up is None else np.asarray(up, float) / np.linalg.norm(up)
    valid = np.all(np.isfinite(P), axis=2)
    vy, vx = np.nonzero(valid)
    n_valid = len(vy)
    if n_valid < 500:
        raise PhotoARError(f"The depth map has only {n_valid} pixels with a depth; no plane can be fitted.",
                           hint=CLICK_HINT)
    rng = np.random.default_rng(seed)
    report = progress or (lambda f: None)

    # -- hypotheses from local minimal samples ----------------------------------------
    first = rng.integers(0, n_valid, trials)
    oy = np.clip(vy[first][:, None] + rng.integers(-window, window + 1, (trials, 2)), 0, H - 1)
    ox = np.clip(vx[first][:, None] + rng.integers(-window, window + 1, (trials, 2)), 0, Wd - 1)
    a = P[vy[first], vx[first]]
    b, c = P[oy[:, 0], ox[:, 0]], P[oy[:, 1], ox[:, 1]]
    n = np.cross(b - a, c - a)
    ln = np.linalg.norm(n, axis=1)
    ok = np.isfinite(ln) & (ln > 1e-9)
    n[ok] /= ln[ok, None]
    side = -(n * a).sum(axis=1)  # n . (camera - a), camera at the origin
    n[side < 0] *= -1
    ok &= np.abs(side) > 1e-6
    cos_tilt = n @ up
    ok &= cos_tilt > np.cos(np.radians(max_tilt_deg))
    if not ok.any():
        raise PhotoARError(
            f"No surface in the depth map faces up (within {max_tilt_deg:g} degrees of the picture's vertical).",
            hint=CLICK_HINT + " If the camera was tilted, give up= from its gravity sensor.")
    n, a = n[ok], a[ok]
    d = -(n * a).sum(axis=1)
    report(0.2)

    # -- score on a subset ------------------------------------------------------------
    pts = P[vy, vx]
    sub = pts if n_valid <= sample else pts[rng.choice(n_valid, sample, replace=False)]
    thr_sub = threshold + relative_threshold * (-sub[:, 2])
    r = np.abs(sub @ n.T + d) / thr_sub[:, None]  # residuals in units of the inlier distance
    inside = r < 1.0
    counts = inside.sum(axis=0)
    # a real surface's inliers crowd near the plane; a plane slicing through a wall or an
    # object's side has residuals spread evenly over the band (rms 1/sqrt(3) = 0.58)
    spread = np.sqrt((np.where(inside, r, 0.0) ** 2).sum(axis=0) / np.maximum(counts, 1))
    report(0.5)

    order = np.argsort(-counts, kind="stable")
    if prefer != "largest":
        keep = order[(counts[order] >= max(min_inlier_fraction * len(sub), 3)) & (spread[order] < 0.5)]
        height = d[keep]  # camera's height above the plane
        keep = keep[np.argsort(-height if prefer == "lowest" else height, kind="stable")]
        order = np.concatenate([keep, order])  # then the largest, should the preferred all fail

    thr_all = threshold + relative_threshold * (-pts[:, 2])
    tried, rejections = [], []
    for h in order:
        if len(tried) >= (candidates if prefer == "largest" else 2 * candidates):
            break
        if any(abs(n[h] @ tn) > np.cos(np.radians(3)) and abs(d[h] - td) < 3 * threshold for tn, td in tried):
            continue  # the same plane again
        tried.append((n[h], d[h]))
        inl = np.abs(pts @ n[h] + d[h]) < thr_all
        first = np.zeros((H, Wd), bool)
        first[vy[inl], vx[inl]] = True
        # each of the largest connected pieces of the inliers is a candidate of its own
        # (a horizontal plane also grazes every wall in a band at its height)
        for seed_mask in _components(first, 3, min_inlier_fraction * n_valid):
            res = _refit(P, pts, vy, vx, n[h], thr_all, seed_mask)
            why, fit = _check(P, res, n_valid, up, threshold, relative_threshold,
                              min_inlier_fraction, min_area, min_extent, max_tilt_deg)
            if why is None:
                report(1.0)
                fit.info.update(trials=int(trials), candidates_tried=len(tried), rejected=list(rejections), up=up)
                return fit
            rejections.append(why)
    raise PhotoARError(
        "No floor or table top was found in the depth map (" + "; ".join(rejections[:3]) + ").",
        hint=CLICK_HINT)


def check_convex_quad(q) -> np.ndarray:
    """Validate four image points ``(4, 2)`` as a convex quadrilateral in click order; returns
    them counter-clockwise *on screen* order preserved (as float64)."""
    q = np.asarray(q, dtype=np.float64)
    if q.shape != (4, 2) or not np.all(np.isfinite(q)):
        raise PhotoARError(f"Four clicked points are needed, got {q.reshape(-1, 2).shape[0] if q.size % 2 == 0 else q.shape}.",
                           hint="Click the four corners of the rectangle in order around it.")
    e = np.roll(q, -1, axis=0) - q
    cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    area = 0.5 * np.abs(cross).max()  # the largest corner triangle (a bowtie has zero signed area)
    scale = max(np.ptp(q[:, 0]), np.ptp(q[:, 1]), 1.0)
    if area < 1e-3 * scale * scale or np.min(np.linalg.norm(e, axis=1)) < 1e-6 * scale:
        raise PhotoARError("The four clicks do not enclose an area (points on a line or repeated).",
                           hint="Click the four corners of a rectangle on the floor, in order around it.",
                           where=q.mean(axis=0))
    sign = np.sign(cross)
    if not (np.all(sign > 0) or np.all(sign < 0)):
        bad = int(np.argmin(sign * np.sign(np.sum(cross)))) + 1
        raise PhotoARError("The four clicks are not a convex quadrilateral (the sides cross or one corner points inwards).",
                           hint="Click the corners in order around the rectangle (not criss-cross).",
                           where=q[bad % 4])
    return q


def _to_gl(v_cv):
    return np.asarray(v_cv, float) * np.array([1.0, -1.0, -1.0])


def plane_from_directions(d1, d2, rays, *, scale_from, scale_value):
    """Normal from two in-plane directions and corner rays; used by the rectangle solvers.

    Returns ``(normal, offset, corners (k, 3))`` with the corners where ``rays (k, 3)`` meet the
    plane, scaled by ``scale_from(corners_at_unit_distance) -> factor``.
    """
    n = np.cross(d1, d2)
    if np.linalg.norm(n) < 1e-9:
        raise PhotoARError("The rectangle's sides give no plane (seen edge-on).",
                           hint="Click a rectangle seen from above, not from its side.")
    n /= np.linalg.norm(n)
    s = rays @ n
    if np.all(s > 0):
        n, s = -n, -s
    if not np.all(s < -1e-6):
        raise PhotoARError("The clicked rectangle crosses the horizon of its own plane.",
                           hint="Click the corners of a rectangle lying on the floor; check the order of the clicks.")
    X1 = rays * (-1.0 / s)[:, None]  # corners on the plane at unit distance
    k = float(scale_from(X1)) if scale_value is not None else DEFAULT_CAMERA_HEIGHT
    return n, k, X1 * k


def plane_from_quad(corners_px, K, *, known_length=None, rectangle=None,
                    camera_height=None) -> PlaneFit:
    """The plane of a rectangle from its four image corners.

    Parameters
    ----------
    corners_px : (4, 2) float
        Pixel corners in order around the rectangle (either direction).
    K : (3, 3)
    known_length : float, optional
        Length of the first side (corner 0 to corner 1) in metres.
    rectangle : (2,) float, optional
        The rectangle's two side lengths in metres (e.g. A4 ``(0.297, 0.210)``): the longer
        rectified pair of sides gets the longer length.
    camera_height : float, optional
        The camera's distance to the plane, metres (:data:`DEFAULT_CAMERA_HEIGHT` when nothing
        else is given).

    Returns
    -------
    PlaneFit
        ``source="clicks"``; ``corners`` the 3-D rectangle corners (counter-clockwise seen from
        above); ``info`` holds ``orthogonality_deg`` (how far the rectified corner angles are
        from 90 degrees: large values mean a wrong focal length or a non-rectangle), ``sides``.
    """
    q = check_convex_quad(corners_px)
    K = cam.check_intrinsics(K)
    Kinv = np.linalg.inv(K)
    h = np.column_stack([q, np.ones(4)])
    v1 = np.cross(np.cross(h[0], h[1]), np.cross(h[3], h[2]))
    v2 = np.cross(np.cross(h[1], h[2]), np.cross(h[0], h[3]))
    d1, d2 = _to_gl(Kinv @ v1), _to_gl(Kinv @ v2)
    d1 /= np.linalg.norm(d1)
    d2 /= np.linalg.norm(d2)
    rays = cam.pixel_ray(q, K)

    def scale(X1):
        s01 = np.linalg.norm(X1[1] - X1[0]) + np.linalg.norm(X1[2] - X1[3])
        s12 = np.linalg.norm(X1[2] - X1[1]) + np.linalg.norm(X1[3] - X1[0])
        if known_length is not None:
            return 2 * known_length / s01
        if rectangle is not None:
            big, small = max(rectangle), min(rectangle)
            return (2 * big / max(s01, s12) + 2 * small / min(s01, s12)) / 2
        return camera_height

    given = [x is not None for x in (known_length, rectangle, camera_height)]
    if sum(given) > 1:
        raise PhotoARError("Give only one of known_length, rectangle and camera_height.", hint="They all set the scale.")
    if known_length is not None and not known_length > 0 or camera_height is not None and not camera_height > 0:
        raise PhotoARError("Lengths must be positive (metres).", hint="")
    value = known_length if known_length is not None else rectangle if rectangle is not None else camera_height
    n, k, X = plane_from_directions(d1, d2, rays, scale_from=scale, scale_value=value)
    e = np.roll(X, -1, axis=0) - X
    cosines = [abs(np.dot(e[i], e[(i + 1) % 4])) / (np.linalg.norm(e[i]) * np.linalg.norm(e[(i + 1) % 4])) for i in range(4)]
    ortho = float(np.degrees(np.max(np.arcsin(np.clip(cosines, 0, 1)))))
    if np.dot(np.cross(X[1] - X[0], X[3] - X[0]), n) < 0:
        Xo = X[[0, 3, 2, 1]]
    else:
        Xo = X
    sides = (float(np.linalg.norm(X[1] - X[0])), float(np.linalg.norm(X[2] - X[1])))
    area = float(0.5 * np.linalg.norm(np.cross(X[2] - X[0], X[3] - X[1])))
    return PlaneFit(normal=n, offset=k, point=X.mean(axis=0), corners=Xo, area=area, mask=None,
                    source="clicks", info={"orthogonality_deg": ortho, "sides": sides,
                                           "corners_px": q, "scale_from": ["known_length", "rectangle", "camera_height"][int(np.argmax(given))] if any(given) else "default camera height"})
