"""Contour analysis: from strokes to the outline loops of one shape.

Implements CREATOR's contour analysis (creator_report.txt, "2D-to-3D Modeling
System", step 1): every new stroke becomes a polygon; edge points of the new
polygon that lie inside the previous shape, and edge points of the previous
shape that lie inside the new polygon, are dropped, using the winding number
(Alciatore & Miranda 1995; :mod:`.winding`). What is left is the outer contour
of all the strokes together.

Beyond the report, this module

* splits edges where strokes cross (a planar arrangement), so the dropping is
  exact at the crossing points rather than at the nearest sample;
* resolves a stroke that crosses itself: a small loop (an overshoot when
  closing a shape) is dropped, a figure-eight is reported;
* can make an inner closed stroke a hole (``holes=True``);
* bounds the work whatever the input: a stroke's raw points are simplified
  (:func:`.strokes.simplify`) and its samples capped, exact repeats are
  skipped, and each stroke is combined only with the loops of the shape so far
  whose bounding boxes it meets, so the cost grows with the number of strokes
  and points, not with their product.

All coordinates are canvas pixels (x right, y down). A loop with positive
:func:`~.winding.signed_area` bounds the shape with the shape on its left; a
hole loop has negative signed area.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from creator_nb.constants import TINY
from creator_nb.errors import (
    DegenerateStrokeError,
    DisconnectedShapesError,
    EmptySketchError,
    InvalidStrokeError,
    OpenStrokeError,
    SelfCrossingError,
)
from creator_nb.algorithms.sketch.strokes import dedupe, polyline_length, resample, simplify, smooth
from creator_nb.algorithms.sketch.winding import points_inside, signed_area, winding_number

__all__ = ["boolean_loops", "close_stroke", "union_strokes", "ContourResult", "MAX_STROKE_POINTS",
           "MAX_STROKE_SAMPLES"]

ADD, SUBTRACT = 1, -1

#: Most raw points of one stroke kept for contour analysis (see :func:`.strokes.simplify`).
MAX_STROKE_POINTS = 4096

#: Most resampled points of one stroke; a longer stroke is resampled more coarsely.
MAX_STROKE_SAMPLES = 20_000


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _membership(Q, polys, ops, groups=None):
    """Inside-ness of points after applying the polygons' ops in order.

    Polygons with the same ``groups`` label (consecutive) form one region whose
    winding numbers add up (outer loops and their holes); the group's op is
    that of its first polygon.
    """
    inside = np.zeros(len(Q), dtype=bool)
    if groups is None:
        groups = range(len(polys))
    w = np.zeros(len(Q), dtype=np.int64)
    labels = list(groups)
    for k, (P, op) in enumerate(zip(polys, ops)):
        w += winding_number(Q, P)
        if k + 1 == len(polys) or labels[k + 1] != labels[k]:
            inside = (inside | (w != 0)) if op == ADD else (inside & (w == 0))
            w[:] = 0
    return inside


def boolean_loops(polygons, ops=None, min_area=0.0, groups=None):
    """Boundary loops of a region built from closed polygons.

    The region starts empty; each polygon in turn is added (``op = 1``: union
    with its non-zero-winding interior) or subtracted (``op = -1``). Edges are
    split at every crossing, each piece between crossings is kept when the
    region lies on exactly one side of it (decided by the winding number of
    two points just off the piece), and kept pieces are chained into loops.

    Parameters
    ----------
    polygons : list of (k_i, 2) float arrays
        Closed polygons (closing edge implied), any orientation, may self-cross.
    ops : sequence of {1, -1}, optional
        Operation per polygon; default all 1 (union).
    min_area : float
        Loops whose absolute area is below this are dropped.
    groups : sequence of int, optional
        Consecutive polygons with the same label form one region (their
        winding numbers add up: an outer loop and its holes, as returned by
        this function), combined with the op of its first polygon.

    Returns
    -------
    loops : list of (k, 2) float arrays
        Region on the left: outer loops have positive signed area, holes
        negative. Largest first.
    pinches : (p, 2) float array
        Points where the region's boundary touches itself (two loops meet at
        a point), e.g. the crossing of a figure-eight.
    """
    if ops is None:
        ops = [ADD] * len(polygons)
    if groups is None:
        groups = list(range(len(polygons)))
    keep = [k for k, P in enumerate(polygons) if len(P) >= 3]
    polys = [np.asarray(polygons[k], dtype=float) for k in keep]
    ops = [ops[k] for k in keep]
    groups = [groups[k] for k in keep]
    if not polys:
        return [], np.zeros((0, 2))
    sizes = np.array([len(P) for P in polys])
    offs = np.concatenate([[0], np.cumsum(sizes)])
    X = np.vstack(polys)
    N = len(X)
    ea = np.arange(N)
    eb = ea + 1
    eb[offs[1:] - 1] = offs[:-1]
    A, B = X[ea], X[eb]
    D = B - A
    lengths = np.linalg.norm(D, axis=1)

    # -- crossings between edges (candidates from a k-d tree of midpoints) --
    mids = 0.5 * (A + B)
    tree = cKDTree(mids)
    pairs = tree.query_pairs(float(lengths.max()) * 1.0001 + 1e-12, output_type="ndarray")
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        share = (ea[i] == eb[j]) | (eb[i] == ea[j])
        i, j = i[~share], j[~share]
        den = _cross(D[i], D[j])
        w = A[j] - A[i]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = _cross(w, D[j]) / den
            u = _cross(w, D[i]) / den
        ok = (np.abs(den) > 1e-15) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
        i, j, t, u = i[ok], j[ok], t[ok], u[ok]
    else:
        i = j = np.zeros(0, dtype=int)
        t = u = np.zeros(0)
    K = len(i)
    if K == 0 and len(polys) == 1 and ops[0] == ADD:
        # a simple polygon on its own: it is its own outline
        P = polys[0] if signed_area(polys[0]) > 0 else polys[0][::-1].copy()
        return ([P] if abs(signed_area(P)) > min_area else []), np.zeros((0, 2))
    Xn = np.vstack([X, A[i] + t[:, None] * D[i]]) if K else X
    node_ids = N + np.arange(K)

    # -- split every edge at its crossings: records (edge, param, node) -----
    rec_e = np.concatenate([ea, ea, i, j])
    rec_t = np.concatenate([np.zeros(N), np.ones(N), t, u])
    rec_n = np.concatenate([ea, eb, node_ids, node_ids])
    order = np.lexsort((rec_t, rec_e))
    rec_e, rec_t, rec_n = rec_e[order], rec_t[order], rec_n[order]
    same = rec_e[:-1] == rec_e[1:]
    s_from = rec_n[:-1][same]
    s_to = rec_n[1:][same]
    s_edge = rec_e[:-1][same]
    s_poly = np.searchsorted(offs, s_edge, side="right") - 1

    # -- runs: pieces between crossings share their inside/outside status ----
    starts_at_crossing = s_from >= N
    run = np.cumsum(starts_at_crossing | np.concatenate([[True], s_poly[1:] != s_poly[:-1]]))
    run -= 1
    n_runs = int(run[-1]) + 1
    P0, P1 = Xn[s_from], Xn[s_to]
    seg = P1 - P0
    seg_len = np.linalg.norm(seg, axis=1)
    # representative piece of each run: its longest
    rep = np.lexsort((-seg_len, run))
    first = np.concatenate([[True], run[rep][1:] != run[rep][:-1]])
    rep = rep[first]
    c = 0.5 * (P0[rep] + P1[rep])
    nrm = np.column_stack([-seg[rep, 1], seg[rep, 0]]) / np.maximum(seg_len[rep], TINY)[:, None]
    eps = _offset(c, P0, P1, rep, 1e-3 * seg_len[rep])[:, None]
    left = _membership(c + eps * nrm, polys, ops, groups)
    right = _membership(c - eps * nrm, polys, ops, groups)
    keep_run = np.zeros(n_runs, dtype=np.int8)
    keep_run[run[rep]] = np.where(left & ~right, 1, np.where(right & ~left, -1, 0))
    k = keep_run[run]
    fwd = k == 1
    bwd = k == -1
    # reversed pieces in reverse order, so consecutive pieces still chain
    u_from = np.concatenate([s_from[fwd], s_to[bwd][::-1]])
    u_to = np.concatenate([s_to[fwd], s_from[bwd][::-1]])
    loops, pinches = _chain(Xn, u_from, u_to)
    out = [L for L in loops if abs(signed_area(L)) > min_area]
    out.sort(key=lambda L: -abs(signed_area(L)))
    return out, pinches


def _offset(c, P0, P1, own, cap, k=8):
    """A safe distance to step off each piece: under a third of the way to any other piece."""
    mids = 0.5 * (P0 + P1)
    k = min(k, len(mids))
    _, idx = cKDTree(mids).query(c, k=k)
    idx = idx.reshape(len(c), k)
    a = P0[idx]
    d = P1[idx] - a
    w = c[:, None, :] - a
    t = np.clip((w * d).sum(-1) / np.maximum((d * d).sum(-1), TINY), 0.0, 1.0)
    dist = np.linalg.norm(w - t[..., None] * d, axis=-1)
    dist[idx == own[:, None]] = np.inf
    return np.maximum(np.minimum(cap, dist.min(axis=1) / 3.0), 1e-12)


def _chain(Xn, u_from, u_to):
    """Chain directed pieces into loops, separating loops that touch at a node."""
    m = len(u_from)
    if m == 0:
        return [], np.zeros((0, 2))
    out_count = np.bincount(u_from, minlength=Xn.shape[0])
    multi = np.flatnonzero(out_count > 1)
    pinches = Xn[multi] if len(multi) else np.zeros((0, 2))
    if len(multi) == 0:
        # every node has one way out: collapse runs of pieces that already follow
        # each other into one step, then walk the few runs
        starts = np.flatnonzero(np.concatenate([[True], u_to[:-1] != u_from[1:]]))
        ends = np.concatenate([starts[1:], [m]])
        run_from, run_to = u_from[starts].tolist(), u_to[ends - 1].tolist()
        run_of_node = {u: r for r, u in enumerate(run_from)}
        used = [False] * len(starts)
        loops = []
        for r0 in range(len(starts)):
            if used[r0]:
                continue
            pieces = []
            r = r0
            while r is not None and not used[r]:
                used[r] = True
                pieces.append(u_from[starts[r]:ends[r]])
                r = run_of_node.get(run_to[r])
            path = np.concatenate(pieces)
            if len(path) >= 3:
                loops.append(Xn[path])
        return loops, pinches
    # pinched boundary: walk piece by piece, turning leftmost at shared nodes
    outgoing: dict[int, list[int]] = {}
    for e, u in enumerate(u_from.tolist()):
        outgoing.setdefault(u, []).append(e)
    frm, to = u_from.tolist(), u_to.tolist()
    used = [False] * m
    loops = []
    for e0 in range(m):
        if used[e0]:
            continue
        path = []
        e = e0
        while not used[e]:
            used[e] = True
            path.append(frm[e])
            v = to[e]
            cand = [c for c in outgoing.get(v, ()) if not used[c]]
            if not cand:
                break
            if len(cand) > 1:
                # leftmost turn keeps the region tight on the left and splits
                # loops that only touch at this node
                d_in = Xn[v] - Xn[frm[e]]
                d_out = Xn[[to[c] for c in cand]] - Xn[v]
                ang = np.arctan2(_cross(d_in[None, :], d_out), d_out @ d_in)
                cand = [cand[int(np.argmax(ang))]]
            e = cand[0]
        if len(path) >= 3:
            loops.append(Xn[np.array(path)])
    return loops, pinches


def close_stroke(P, *, tolerance=0.5):
    """Whether an open stroke may be closed by joining its ends.

    Parameters
    ----------
    P : (k, 2) float array
    tolerance : float
        The ends may be at most ``tolerance`` times the stroke's bounding-box
        diagonal apart.

    Returns
    -------
    bool
    """
    gap = float(np.linalg.norm(P[-1] - P[0]))
    diag = float(np.linalg.norm(P.max(axis=0) - P.min(axis=0)))
    return gap <= tolerance * diag


@dataclass
class ContourResult:
    """Outline of a sketch.

    Attributes
    ----------
    loops : list of (k, 2) float arrays
        Outer loops (positive signed area) then holes (negative), canvas px.
    polygons : list of (k, 2) float arrays
        The cleaned, closed polygon of each stroke that took part.
    stroke_index : list of int
        Index into the input strokes of each polygon.
    warnings : list of str
        What was skipped or repaired (dots, closed gaps, dropped overshoot loops).
    """

    loops: list
    polygons: list = field(default_factory=list)
    stroke_index: list = field(default_factory=list)
    warnings: list = field(default_factory=list)

    @property
    def outer(self):
        return [L for L in self.loops if signed_area(L) > 0]

    @property
    def holes(self):
        return [L for L in self.loops if signed_area(L) < 0]


def _fmt(p):
    return f"({p[0]:.0f}, {p[1]:.0f})"


def _stroke_points(raw, si):
    if isinstance(raw, (str, bytes, dict)) or raw is None:
        raise InvalidStrokeError(f"Stroke {si + 1} is a {type(raw).__name__}, not a list of (x, y) numbers.",
                                 "Pass each stroke as a (k, 2) array of canvas pixels.")
    try:
        P = np.array(raw, dtype=float)
    except (TypeError, ValueError):
        raise InvalidStrokeError(f"Stroke {si + 1} is not a list of (x, y) numbers.",
                                 "Pass each stroke as a (k, 2) array of canvas pixels.") from None
    if P.ndim != 2 or P.shape[1] != 2:
        raise InvalidStrokeError(f"Stroke {si + 1} has shape {P.shape}, not (k, 2).",
                                 "Pass each stroke as a (k, 2) array of x, y canvas pixels.")
    bad = ~np.isfinite(P).all(axis=1)
    if bad.any():
        raise InvalidStrokeError(
            f"Stroke {si + 1} has {int(bad.sum())} point(s) that are not numbers (NaN or infinite), "
            f"first at point {int(np.flatnonzero(bad)[0])}.",
            "Remove those points or redraw the stroke.")
    return P


class _Region:
    """The shape drawn so far: loops (outer > 0, holes < 0) with their bounding boxes.

    Each new polygon only meets the loops whose boxes overlap its own, so the
    work per stroke is that of the few loops it touches, not of everything
    drawn before (CREATOR's contour analysis is incremental in the same way).
    """

    def __init__(self):
        self.loops = []
        self.boxes = np.zeros((0, 4))

    def __bool__(self):
        return bool(self.loops)

    def touching(self, box) -> np.ndarray:
        """Indices of the loops whose boxes overlap ``box`` (x0, y0, x1, y1)."""
        B = self.boxes
        return np.flatnonzero((B[:, 0] <= box[2]) & (B[:, 2] >= box[0]) & (B[:, 1] <= box[3]) & (B[:, 3] >= box[1]))

    def inside(self, Q) -> np.ndarray:
        """Whether points lie inside the shape (non-zero winding over the loops near them)."""
        Q = np.asarray(Q, dtype=float).reshape(-1, 2)
        near = self.touching(_box(Q))
        if not len(near):
            return np.zeros(len(Q), dtype=bool)
        return points_inside(Q, [self.loops[k] for k in near])

    def combine(self, C, op, spacing, sliver):
        """Add (``op = 1``) or cut out (``op = -1``) polygon ``C``.

        A polygon meeting no loop's box is a new separate loop; one lying inside
        the shape or within about half a sample of its outline (a stroke traced
        twice) adds nothing; otherwise the touched loops and ``C`` are combined.
        """
        cb = _box(C)
        near = self.touching(cb)
        if not len(near):
            if op == ADD:
                self._set(np.ones(len(self.loops), dtype=bool), [C])
            return
        touched = [self.loops[k] for k in near]
        if op == ADD:
            R = np.vstack(touched)
            close = cKDTree(R).query(C, k=1, distance_upper_bound=0.75 * spacing)[0] < np.inf
            if close.all() or points_inside(C[~close], touched).all():
                return
        loops, _ = boolean_loops(touched + [C], [ADD] * len(touched) + [op], min_area=sliver,
                                 groups=[0] * len(touched) + [1])
        rest = np.ones(len(self.loops), dtype=bool)
        rest[near] = False
        self._set(rest, loops)

    def _set(self, keep, new):
        """Keep the loops where ``keep`` is True, append ``new``; boxes are computed for the new ones only."""
        self.loops = [L for L, k in zip(self.loops, keep) if k] + list(new)
        self.boxes = np.vstack([self.boxes[keep], np.array([_box(L) for L in new]).reshape(-1, 4)])


def _box(P):
    return np.concatenate([P.min(axis=0), P.max(axis=0)])


def union_strokes(strokes, *, spacing=2.0, smoothing=1.0, close_tolerance=0.5,
                  holes=False, allow_parts=False, min_extent=3.0):
    """Outline loops of the shape drawn by a list of strokes.

    Parameters
    ----------
    strokes : list of (k_i, 2) array_like
        Pen strokes in canvas pixels, in drawing order.
    spacing : float
        Resampling distance in pixels.
    smoothing : float
        Gaussian smoothing of each stroke, in samples.
    close_tolerance : float
        Open strokes whose ends are within this fraction of their size are
        closed automatically (see :func:`close_stroke`); so is a stroke whose
        two ends lie inside the shape drawn so far (an ear added to a head).
    holes : bool
        A closed stroke drawn entirely inside the shape so far cuts a hole
        (CREATOR has no holes; off by default, the stroke is then absorbed).
    allow_parts : bool
        Accept strokes that make several separate shapes.
    min_extent : float
        Strokes smaller than this many pixels are dots and are skipped.

    Returns
    -------
    ContourResult
        ``polygons`` holds every stroke that took part, including those that
        added nothing to the shape (drawn inside it, or traced over it).

    Raises
    ------
    EmptySketchError, InvalidStrokeError, DegenerateStrokeError,
    OpenStrokeError, SelfCrossingError, DisconnectedShapesError
    """
    strokes = list(strokes) if strokes is not None else []
    if len(strokes) == 0:
        raise EmptySketchError("There is nothing drawn yet.",
                               "Draw a closed outline (a loop back to where you started), then make 3D.")
    rng = np.random.default_rng(12345)
    warnings, polys, ops, index = [], [], [], []
    region = _Region()   # the shape so far
    seen = {}            # exact repeats of a stroke are skipped
    sliver = 0.5 * spacing * spacing
    for si, raw in enumerate(strokes):
        P = _stroke_points(raw, si)
        P = dedupe(P)
        key = P.tobytes()
        if key in seen:
            warnings.append(f"stroke {si + 1} repeats stroke {seen[key] + 1} and was skipped")
            continue
        seen[key] = si
        extent = float(np.linalg.norm(P.max(axis=0) - P.min(axis=0))) if len(P) else 0.0
        if len(P) < 3 or extent < min_extent:
            warnings.append(f"stroke {si + 1} is a dot or too short and was skipped")
            continue
        P = simplify(P, 0.05 * spacing, MAX_STROKE_POINTS)
        step = max(spacing, polyline_length(P) / MAX_STROKE_SAMPLES)
        Q = smooth(resample(P, step), smoothing)
        if len(Q) < 3:
            warnings.append(f"stroke {si + 1} is too short and was skipped")
            continue
        gap_pts = resample(np.vstack([Q[-1], Q[0]]), step)[1:-1]
        C = np.vstack([Q, gap_pts]) if len(gap_pts) else Q
        # break exact ties between integer mouse samples of different strokes
        C = C + rng.uniform(-1e-3, 1e-3, size=C.shape) * spacing
        loops, pinches = boolean_loops([C])
        outer = [L for L in loops if signed_area(L) > 0]
        perim = polyline_length(Q)
        if not outer or sum(signed_area(L) for L in outer) < 0.002 * perim * perim:
            if polys or si < len(strokes) - 1:
                warnings.append(f"stroke {si + 1} is a line, not a shape, and was skipped")
                continue
            raise DegenerateStrokeError(
                f"Stroke {si + 1} is a line: it encloses no area.",
                "Draw a closed outline, such as a circle around the shape.", where=Q[0])
        # close the stroke, if it may be closed
        if not close_tolerance or not close_stroke(Q, tolerance=close_tolerance):
            ends_inside = bool(region) and region.inside(Q[[0, -1]]).all()
            if not ends_inside:
                gap = float(np.linalg.norm(Q[-1] - Q[0]))
                raise OpenStrokeError(
                    f"Stroke {si + 1} is open: its ends are {gap:.0f} px apart, "
                    f"at {_fmt(Q[0])} and {_fmt(Q[-1])}.",
                    "Draw back to where you started to close the shape (or undo it and redraw).",
                    where=Q[-1])
        gap = float(np.linalg.norm(Q[-1] - Q[0]))
        if gap > max(4.0 * spacing, 8.0):  # a gap a person can see, not one sample step
            warnings.append(f"stroke {si + 1} was open ({gap:.0f} px); its ends were joined")
        big = [L for L in outer if signed_area(L) > 0.08 * signed_area(outer[0])]
        if len(big) > 1:
            at = pinches[0] if len(pinches) else big[1][0]
            raise SelfCrossingError(
                f"Stroke {si + 1} crosses itself near {_fmt(at)} and makes {len(big)} separate loops "
                "(like a figure-eight).",
                "Draw each part as its own stroke, overlapping the others, or undo and redraw.",
                where=at)
        if len(outer) > 1 or len(loops) > len(outer):
            warnings.append(f"stroke {si + 1} crossed itself; its small loops were dropped")
        C = outer[0]
        op = ADD
        if holes and region and region.inside(C).all():
            op = SUBTRACT
        polys.append(C)
        ops.append(op)
        index.append(si)
        region.combine(C, op, spacing, sliver)
    if not polys:
        raise DegenerateStrokeError(
            "None of the strokes draws a shape: they are dots or too short.",
            "Draw a closed outline, bigger than a few pixels.")
    total = sum(abs(signed_area(P)) for P in polys)
    min_area = max(4 * spacing * spacing, 1e-4 * total)
    loops = [L for L in region.loops if abs(signed_area(L)) > min_area]
    loops.sort(key=lambda L: -abs(signed_area(L)))
    if not loops:
        raise DegenerateStrokeError("The strokes enclose no area.", "Draw a closed outline.")
    outer = [L for L in loops if signed_area(L) > 0]
    if len(outer) > 1 and not allow_parts:
        where = [L.mean(axis=0) for L in outer]
        raise DisconnectedShapesError(
            f"The strokes make {len(outer)} separate shapes, near "
            + ", ".join(_fmt(w) for w in where[:4]) + ".",
            "Draw a stroke that overlaps them to join them into one shape, or erase the extra ones.",
            where=where[1])
    return ContourResult(loops=loops, polygons=polys, stroke_index=index, warnings=warnings)
