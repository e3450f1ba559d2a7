"""A sheet of paper in a photo: its edges and corners, and the plane it lies on.

MagicToon registers the model on the drawing card itself (an image target, Sec. 4.3); here the
card is found without a target database: the sheet is the largest bright, weakly coloured region
(Otsu's threshold on a smoothed grey image, closing over the ink, hole filling), its outline is
traced with sub-pixel accuracy on the grey image (marching squares at the threshold level, kept
where it follows the region's border and not the picture's border), straight edges are found
by sequential RANSAC of lines on those outline points and refitted by total least squares, and
the corners are the intersections of consecutive edges (sub-pixel, even when the corner itself is
blurred or hidden).

When the sheet runs off the picture (a close-up of a drawing), fewer than four edges are
visible: :func:`sheet_plane` then uses the vanishing point of the two opposite edges and, for the
missing tilt, the assumption that the camera looks straight at the sheet (reported in ``info``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from creator_nb.errors import PhotoARError
from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.plane import PlaneFit, check_convex_quad, plane_from_quad

__all__ = ["SheetDetection", "detect_sheet", "sheet_plane", "PAPER_SIZES"]

#: Paper sizes (long side, short side) in metres.
PAPER_SIZES = {"A4": (0.297, 0.210), "A5": (0.210, 0.148), "A3": (0.420, 0.297), "letter": (0.2794, 0.2159)}

SHEET_HINT = ("Photograph the drawing with the whole sheet and some table around it, or click the "
              "sheet's four corners.")


@dataclass
class SheetDetection:
    """Edges and corners of a sheet of paper in image pixels.

    Attributes
    ----------
    lines : (k, 3) float64
        Visible edges as homogeneous lines ``a u + b v + c = 0`` (``a^2 + b^2 = 1``), in order
        around the sheet, ``2 <= k <= 4``.
    corners : (4, 2) float64 or None
        Corners (consecutive edges' intersections) in the same order, when all four edges are seen.
    mask : (H, W) bool
        The sheet region, at the input's resolution.
    support : list of int
        Outline points behind each edge.
    """

    lines: np.ndarray
    corners: np.ndarray | None
    mask: np.ndarray
    support: list = field(default_factory=list)

    @property
    def complete(self) -> bool:
        return self.corners is not None


def _gray(rgb):
    a = np.asarray(rgb)
    if a.ndim == 2:
        return a.astype(np.float64) / (255.0 if a.dtype == np.uint8 else 1.0)
    f = a[..., :3].astype(np.float64) / (255.0 if a.dtype == np.uint8 else 1.0)
    # paper is bright and grey: lightness minus saturation-like spread between channels
    return f.mean(axis=2) - 0.5 * (f.max(axis=2) - f.min(axis=2))


def _fit_line(pts):
    c = pts.mean(axis=0)
    _, _, Vt = np.linalg.svd(pts - c, full_matrices=False)
    nrm = Vt[1]
    return np.array([nrm[0], nrm[1], -nrm @ c])


def detect_sheet(rgb, *, max_side=1000, min_area_fraction=0.04, min_edge_fraction=0.06,
                 line_tolerance=None, seed=0) -> SheetDetection:
    """Find a sheet of paper in a photo.

    Parameters
    ----------
    rgb : (H, W, 3) uint8 or float, or (H, W) grey
    max_side : int
        The search runs on a copy at most this large; lines are mapped back to input pixels.
    min_area_fraction : float
        The sheet covers at least this fraction of the picture.
    min_edge_fraction : float
        An edge is supported by outline points spanning at least this fraction of the picture's
        diagonal.
    line_tolerance : float, optional
        Outline points within this many working pixels belong to an edge (default: 0.4% of the
        diagonal, at least 1.5).
    seed : int

    Raises
    ------
    PhotoARError
        No bright region large enough, or fewer than two straight edges.
    """
    from skimage import filters, transform

    g = _gray(rgb)
    H, W = g.shape
    s = min(1.0, max_side / max(H, W))
    gw = transform.rescale(g, s, anti_aliasing=True) if s < 1 else g
    h, w = gw.shape
    diag = float(np.hypot(h, w))
    gs = filters.gaussian(gw, 1.0)
    thresholds = [filters.threshold_otsu(gs)]
    try:  # a shadow across the sheet makes three classes: table, shaded paper, lit paper
        thresholds += [float(x) for x in filters.threshold_multiotsu(gs, classes=3)]
    except ValueError:
        pass
    best, errors = None, []
    for t in thresholds:
        try:
            found = _sheet_at_threshold(gs, t, diag, min_area_fraction, min_edge_fraction, line_tolerance, seed)
        except PhotoARError as exc:
            errors.append(exc)
            continue
        # rank: more edges (4 = corners), then the share of the outline the edges explain
        key = (found[3] >= 0.8, len(found[0]), found[3])
        if best is None or key > best[0]:
            best = (key, found)
    if best is None:
        raise errors[0]
    lines, support, region, _ = best[1]
    h, w = gs.shape
    # order the edges around the region's centre by the direction of their closest point
    cy, cx = np.argwhere(region).mean(axis=0)
    L = np.array(lines)
    foot = np.array([[cx, cy]]) - (L[:, :2] @ [cx, cy] + L[:, 2])[:, None] * L[:, :2]
    ang = np.arctan2(foot[:, 1] - cy, foot[:, 0] - cx)
    o = np.argsort(ang)
    L, support = L[o], [support[i] for i in o]

    # back to input pixels: u_in + 0.5 = (u_w + 0.5) / s
    if s < 1:
        a, b, c = L[:, 0], L[:, 1], L[:, 2]
        # a u_w + b v_w + c = 0 with u_w = s (u + 0.5) - 0.5
        c_in = a * (0.5 * s - 0.5) + b * (0.5 * s - 0.5) + c
        L = np.column_stack([a * s, b * s, c_in])
        L /= np.linalg.norm(L[:, :2], axis=1, keepdims=True)
    corners = None
    if len(L) == 4:
        C = np.array([np.cross(L[i], L[(i + 1) % 4]) for i in range(4)])
        if np.all(np.abs(C[:, 2]) > 1e-12):
            C = C[:, :2] / C[:, 2:]
            # corner i sits between edge i-1 and edge i
            C = np.roll(C, 1, axis=0)
            try:
                corners = check_convex_quad(C)
            except PhotoARError:
                corners = None
    mask = region if s == 1 else transform.resize(region.astype(float), (H, W), order=0) > 0.5
    return SheetDetection(lines=L, corners=corners, mask=mask, support=support)


def _sheet_at_threshold(gs, t, diag, min_area_fraction, min_edge_fraction, line_tolerance, seed):
    """Bright region at threshold ``t`` and its straight edges: ``(lines, support, region, explained)``."""
    from scipy import ndimage as ndi
    from skimage import measure, morphology

    h, w = gs.shape
    bright = gs > t
    r = max(2, int(round(0.01 * diag)))
    bright = ndi.binary_closing(np.pad(bright, r), morphology.disk(r))[r:-r, r:-r]
    bright = ndi.binary_fill_holes(bright)
    bright = ndi.binary_opening(bright, morphology.disk(max(1, r // 2)))
    lab = measure.label(bright, connectivity=1)
    if lab.max() == 0:
        raise PhotoARError("No sheet of paper was found (nothing bright in the picture).", hint=SHEET_HINT)
    counts = np.bincount(lab.ravel())
    counts[0] = 0
    k = int(np.argmax(counts))
    if counts[k] < min_area_fraction * h * w:
        raise PhotoARError("No sheet of paper was found (the brightest region is too small).", hint=SHEET_HINT)
    region = lab == k
    if region.mean() > 0.995:
        raise PhotoARError("The whole picture is bright: the sheet's edges are not visible.", hint=SHEET_HINT)

    # sub-pixel outline at the threshold level, near the region's own border
    border = region ^ ndi.binary_erosion(region, morphology.disk(1), border_value=1)
    near = ndi.distance_transform_edt(~border) <= max(2.0, 0.004 * diag)
    pts = np.concatenate([c for c in measure.find_contours(gs, t) if len(c)] or [np.zeros((0, 2))])
    if len(pts):
        iy = np.clip(np.round(pts[:, 0]).astype(int), 0, h - 1)
        ix = np.clip(np.round(pts[:, 1]).astype(int), 0, w - 1)
        pts = pts[near[iy, ix]]
    m = max(3.0, 0.006 * diag)
    inside = (pts[:, 0] > m) & (pts[:, 0] < h - 1 - m) & (pts[:, 1] > m) & (pts[:, 1] < w - 1 - m)
    xy = pts[inside][:, ::-1]  # (u, v)
    tol = line_tolerance or max(1.5, 0.004 * diag)
    min_span = min_edge_fraction * diag

    rng = np.random.default_rng(seed)
    lines, support = [], []
    remaining = xy.copy()
    for _ in range(6):  # a few more attempts than edges: chaff lines are dropped below
        if len(remaining) < 20 or len(lines) == 4:
            break
        model, inl = measure.ransac(remaining, measure.LineModelND, min_samples=2,
                                    residual_threshold=tol, max_trials=300, rng=rng)
        if model is None or inl is None or inl.sum() < 20:
            break
        P = remaining[inl]
        # keep the longest contiguous run along the line (a line can graze other parts of the outline)
        origin, dirn = (model.origin, model.direction) if hasattr(model, "direction") else model.params
        tpos = (P - origin) @ dirn
        order = np.argsort(tpos)
        gaps = np.diff(tpos[order])
        cuts = np.nonzero(gaps > 4 * tol)[0]
        runs = np.split(order, cuts + 1)
        best = max(runs, key=lambda r_: np.ptp(tpos[r_]) if len(r_) > 1 else 0)
        span = np.ptp(tpos[best]) if len(best) > 1 else 0.0
        used = np.zeros(len(remaining), bool)
        used[np.nonzero(inl)[0][best]] = True
        if span >= min_span:
            lines.append(_fit_line(remaining[used]))
            support.append(int(used.sum()))
        remaining = remaining[~used] if span >= min_span else remaining[~inl]
    if support:  # chaff: a short straight stretch of a curled or shaded border
        keep = [i for i in range(len(lines)) if support[i] >= 0.2 * max(support)]
        lines, support = [lines[i] for i in keep], [support[i] for i in keep]
    if len(lines) < 2:
        raise PhotoARError(f"Only {len(lines)} straight edge of a sheet of paper is visible.", hint=SHEET_HINT)
    explained = sum(support) / max(len(xy), 1)
    return lines, support, region, explained


def sheet_plane(det: SheetDetection, K, paper="A4") -> PlaneFit:
    """The plane of a detected sheet, with metric scale from the paper size.

    With four edges this is :func:`creator_nb.algorithms.camera.plane.plane_from_quad` with the paper's
    size. With two opposite edges (three or two visible) the normal combines their vanishing
    direction with either the third edge or, for two edges only, the assumption that the camera
    looks straight at the sheet; the distance between the two opposite edges is the paper's long
    side when it spans more of the picture than the visible edges do, else its short side.
    ``info["assumed"]`` says what was assumed.
    """
    size = PAPER_SIZES.get(paper, paper) if isinstance(paper, str) else paper
    if isinstance(paper, str) and paper not in PAPER_SIZES:
        raise PhotoARError(f"Unknown paper size {paper!r}.", hint=f"Use one of {sorted(PAPER_SIZES)} or (long, short) in metres.")
    K = cam.check_intrinsics(K)
    if det.complete:
        fit = plane_from_quad(det.corners, K, rectangle=size)
        fit.source = "sheet"
        fit.info["assumed"] = ""
        return fit
    L = det.lines
    # the most parallel pair are opposite edges
    best, pair = -1.0, None
    for i in range(len(L)):
        for j in range(i + 1, len(L)):
            c = abs(L[i, :2] @ L[j, :2])
            if c > best:
                best, pair = c, (i, j)
    if best < np.cos(np.radians(30)):
        raise PhotoARError("The visible edges of the sheet meet at a corner; the sheet's plane is not determined.",
                           hint=SHEET_HINT)
    i, j = pair
    Kinv = np.linalg.inv(K)
    vp = np.cross(L[i], L[j])
    d1 = cam.CV_TO_GL @ (Kinv @ vp)
    d1 /= np.linalg.norm(d1)
    others = [k for k in range(len(L)) if k not in pair
              and abs(L[k, :2] @ L[i, :2]) < np.cos(np.radians(30))]  # a real adjacent edge
    if others:
        m3 = cam.CV_TO_GL @ (K.T @ L[others[0]])  # normal of the plane through the camera and that edge
        d2 = np.cross(m3, d1)
        assumed = "the third edge is perpendicular to the opposite pair"
    else:
        d2 = np.cross(np.array([0.0, 0.0, 1.0]), d1)
        d2 = np.cross(d1, np.cross(d2, d1)) if np.linalg.norm(d2) > 1e-9 else d2
        assumed = "the camera looks straight at the sheet (tilt about the visible edges unknown)"
    n = np.cross(d1, d2)
    n /= np.linalg.norm(n)
    if n[2] < 0:
        n = -n
    # metric scale: the two opposite edges' distance on the plane at unit distance
    Hh, Ww = det.mask.shape
    ys, xs = np.nonzero(det.mask)
    centre_px = np.array([xs.mean(), ys.mean()])
    r0 = cam.pixel_ray(centre_px, K)
    X0 = r0 / -(r0 @ n)  # the sheet's visible centre on the plane at unit distance
    def hit(line):
        # the point of `line` nearest the centre, on the plane
        a, b, c = line
        p = centre_px - (np.dot([a, b], centre_px) + c) * np.array([a, b])
        r = cam.pixel_ray(p, K)
        return r / -(r @ n), p
    (Xi, pi), (Xj, pj) = hit(L[i]), hit(L[j])
    across = abs(np.dot(Xj - Xi, np.cross(n, d1)))
    across_px = np.linalg.norm(pj - pi)
    along_px = np.ptp((np.column_stack([xs, ys]) @ np.array([-L[i, 1], L[i, 0]])))
    real = size[0] if across_px >= along_px else size[1]
    k = real / across
    pt = X0 * k
    corners = []
    half_along = 0.5 * (size[1] if real == size[0] else size[0])
    e_across = np.cross(n, d1)
    mid = 0.5 * (Xi + Xj) * k
    for sa, sb in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
        corners.append(mid + sa * half_along * d1 + sb * 0.5 * real * e_across)
    return PlaneFit(normal=n, offset=float(k), point=pt, corners=np.array(corners), area=float(size[0] * size[1]),
                    source="sheet", info={"assumed": assumed, "edges": len(L), "across_m": float(real),
                                          "opposite_edges": pair})
