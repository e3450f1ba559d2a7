"""Gaps in a drawn outline: closed when narrow next to the area they open onto, reported when wider.

A child's outline often does not quite close. Line-art fill tools close such gaps before they
flood an area: Fourey, Tschumperlé and Revoy, "A Fast and Efficient Semi-guided Algorithm for
Flat Coloring Line-arts" (VMV 2018; GIMP's "fill by line art detection") link the end points of
the lines to other line points within a maximum distance. Here the same links are judged by the
area they would close (the *room* behind the gap), so that open strokes stay strokes:

1. the skeleton of the ink (already thickened by the silhouette's small bridge) and its end
   points (skeleton pixels with one 8-neighbour);
2. for every end, the nearest skeleton point *across a gap* on each of the nearest few lines:
   within :data:`REACH` of the drawing's size, ahead of the end (within :data:`CONE` of the
   line's direction there), and far from the end along the lines (the geodesic distance along the
   skeleton, ``scipy.sparse.csgraph.dijkstra``, is more than three times the straight one),
   so never a point of the end's own line;
3. the link from the end to that point closes a room, the new enclosed area
   (``scipy.ndimage.binary_fill_holes``); its *width* is the diameter of the largest disc
   inside it (``distance_transform_edt``). The gap is

   * **closed** when it is at most :data:`CLOSE_FRACTION` of the size of the shape it closes
     (the larger side of the room's box: a circle whose outline misses up to 14 degrees) and at
     most :data:`CLOSE_RATIO` of the room's width (a long thin shape is closed only across a
     narrow gap);
   * **open** (reported, never closed) when it is wider but at most :data:`OPEN_RATIO` of the
     room's width (the room is still a nearly closed outline: a circle missing up to 60 degrees)
     and the room is worth a model;
   * otherwise a stroke's end: a wedge between two strokes (stick limbs, a star of crossing
     lines, a V), the channel of a spiral, the mouth of a U or a C are as wide as or wider than
     their room.

Rooms with several gaps (an outline broken twice) are tried with all their links at once.
Pure numpy / scipy / scikit-image.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage as ndi
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from skimage.draw import line as _line
from skimage.morphology import skeletonize

from creator_nb.algorithms.photo.masks import bbox, dilate, grow_box, line_width

__all__ = ["Gap", "outline_gaps", "CLOSE_FRACTION", "CLOSE_RATIO", "OPEN_RATIO", "REACH"]

#: A gap is closed only when it is at most this fraction of the size of the shape it closes (the
#: larger side of the room's bounding box): 36 px of a 300-px-wide shape.
CLOSE_FRACTION = 0.12
#: ... and at most this fraction of the width of the room (the diameter of the largest disc
#: inside it).
CLOSE_RATIO = 1 / 3
#: Wider gaps, up to this fraction of their room's width (a circle missing up to 60 degrees), are
#: an outline left open: reported, not closed.
OPEN_RATIO = 0.5
#: Ends are linked to line points at most this fraction of the drawing's size away.
REACH = 0.5
#: Geodesic over straight distance above which a line point is "across the gap" from an end.
_ACROSS = 3.0
#: A link leaves an end within this angle of the line's own direction there (degrees), as a gap
#: continues the line; gaps narrower than two line widths are linked whatever the direction.
CONE = 60.0
_CROSS = ndi.generate_binary_structure(2, 1)
#: Links tried per end: to the nearest point of each of this many nearest lines.
_PER_END = 3


@dataclass(frozen=True)
class Gap:
    """One gap of a drawn outline, in the picture's pixels.

    Attributes
    ----------
    end : (x, y)
        The open line's end (on its centre line).
    to : (x, y)
        The nearest line point across the gap (on its centre line).
    width : float
        The gap between the lines, px.
    room_width : float
        The diameter of the largest disc inside the area the gap leaves open, px.
    room_area : int
        That area, px.
    closed : bool
        True when the gap was closed; False when it was too wide to close safely.
    """

    end: tuple
    to: tuple
    width: float
    room_width: float
    room_area: int
    closed: bool

    @property
    def where(self):
        """(x, y): the middle of the gap."""
        return (0.5 * (self.end[0] + self.to[0]), 0.5 * (self.end[1] + self.to[1]))


def _ends(sk):
    """(k, 2) (row, col) of the skeleton pixels with one 8-neighbour."""
    nb = ndi.convolve(sk.astype(np.uint8), np.ones((3, 3), np.uint8), mode="constant")
    return np.argwhere(sk & (nb == 2))


def _skeleton_graph(sk):
    """Pixel coordinates (n, 2) of the skeleton and its 8-neighbour graph (CSR, weights 1 or sqrt 2)."""
    pts = np.argwhere(sk)
    idx = np.full(sk.shape, -1, np.int64)
    idx[sk] = np.arange(len(pts))
    rows, cols, w = [], [], []
    h, wd = sk.shape
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        ca, cb = (slice(0, wd - dc), slice(dc, wd)) if dc >= 0 else (slice(-dc, wd), slice(0, wd + dc))
        a, b = idx[0:h - dr, ca], idx[dr:h, cb]     # pixel (r, c) and its neighbour (r + dr, c + dc)
        ok = (a >= 0) & (b >= 0)
        rows.append(a[ok])
        cols.append(b[ok])
        w.append(np.full(int(ok.sum()), np.hypot(dr, dc)))
    n = len(pts)
    g = coo_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)).tocsr()
    return pts, g


def _between(ink, p, q, r):
    """The gap (px) between the drawn line near ``p`` and the one near ``q`` (row, col): the least
    distance between the ink pixels within ``r`` of each, each nearer its own point (0: they touch)."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    lo = np.maximum(np.floor(np.minimum(p, q) - r).astype(int), 0)
    hi = np.ceil(np.maximum(p, q) + r).astype(int) + 1
    P = np.argwhere(ink[lo[0]:hi[0], lo[1]:hi[1]]) + lo
    dp, dq = np.hypot(*(P - p).T), np.hypot(*(P - q).T)
    A, B = P[(dp <= r) & (dp < dq)], P[(dq <= r) & (dq <= dp)]
    if len(A) == 0 or len(B) == 0:
        return max(float(np.hypot(*(p - q))) - 2 * r, 0.0)
    d = np.sqrt(((A[:, None, :] - B[None, :, :]) ** 2).sum(axis=2)).min()
    return max(float(d) - 1.0, 0.0)      # pixel centres one apart touch: no gap


class _Link:
    """A link from ``p`` to ``q`` (row, col) drawn ``radius`` px thick (a square brush), kept as
    its box in the crop and its pixels there."""

    def __init__(self, shape, p, q, radius):
        lo = np.maximum(np.minimum(p, q) - radius - 1, 0).astype(int)
        hi = np.minimum(np.maximum(p, q) + radius + 2, shape).astype(int)
        self.box = (slice(lo[0], hi[0]), slice(lo[1], hi[1]))
        self.p, self.q = tuple(int(v) for v in p), tuple(int(v) for v in q)
        self.radius, self._pixels = radius, None

    @property
    def pixels(self):
        """The link's pixels in its box (drawn when first needed: most links are never tried)."""
        if self._pixels is None:
            lo = (self.box[0].start, self.box[1].start)
            m = np.zeros((self.box[0].stop - lo[0], self.box[1].stop - lo[1]), bool)
            rr, cc = _line(self.p[0] - lo[0], self.p[1] - lo[1], self.q[0] - lo[0], self.q[1] - lo[1])
            m[rr, cc] = True
            self._pixels = dilate(m, self.radius)
        return self._pixels

    def draw(self, out):
        """Add the link to the (H, W) bool ``out`` (in place)."""
        out[self.box] |= self.pixels
        return out


def _enclosed(wall):
    """(H, W) bool: ``wall`` and what it encloses (``binary_fill_holes``, by one labelling)."""
    lab, _ = ndi.label(~wall, structure=_CROSS)
    border = np.zeros(int(lab.max()) + 1, bool)
    border[np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]])] = True
    border[0] = False
    return ~border[lab]


def _rooms(wall, filled, links, box=None):
    """The areas ``links`` (a list of _Link) newly enclose in ``wall``: list of (mask, width px,
    area px, size px), masks in ``box`` (a crop of ``wall``; the whole of it by default).

    A room lies inside the loop a link closes, so within the box of the lines the link joins.
    The width is the diameter of the largest disc inside, the size the larger side of the box.
    """
    box = box or (slice(0, wall.shape[0]), slice(0, wall.shape[1]))
    off = (box[0].start, box[1].start)
    drawn = np.zeros((box[0].stop - off[0], box[1].stop - off[1]), bool)
    for k in links:
        r0, c0 = k.box[0].start - off[0], k.box[1].start - off[1]
        h, w = k.pixels.shape
        drawn[max(r0, 0):r0 + h, max(c0, 0):c0 + w] |= k.pixels[max(-r0, 0):, max(-c0, 0):][:drawn.shape[0] - max(r0, 0),
                                                                                             :drawn.shape[1] - max(c0, 0)]
    new = _enclosed(wall[box] | drawn) & ~filled[box] & ~drawn
    if not new.any():
        return []
    lab, n = ndi.label(new, structure=_CROSS)
    touch = np.unique(lab[dilate(drawn, 1) & new])
    out = []
    for i in touch[touch > 0]:
        m = lab == i
        b = grow_box(bbox(m), 1, m.shape)
        r = float(ndi.distance_transform_edt(m[b]).max())
        extent = max(b[0].stop - b[0].start, b[1].stop - b[1].start) - 2
        out.append((m, 2.0 * r, int(m.sum()), float(extent)))
    return out


def _doors(room, links):
    """Indices of ``links`` whose pixels touch the (H, W) bool ``room`` (8-neighbours), on boxes only."""
    b = grow_box(bbox(room), 1, room.shape)
    ring = dilate(room[b], 1)
    out = []
    for i, k in enumerate(links):
        r0, r1 = max(k.box[0].start, b[0].start), min(k.box[0].stop, b[0].stop)
        c0, c1 = max(k.box[1].start, b[1].start), min(k.box[1].stop, b[1].stop)
        if r0 < r1 and c0 < c1 and (ring[r0 - b[0].start:r1 - b[0].start, c0 - b[1].start:c1 - b[1].start]
                                    & k.pixels[r0 - k.box[0].start:r1 - k.box[0].start,
                                               c0 - k.box[1].start:c1 - k.box[1].start]).any():
            out.append(i)
    return out


def _around(lines, boxes, link):
    """The box of the line ``link`` starts on, grown by one pixel and to hold the link; None when
    its two ends are on different lines (one link alone then closes nothing)."""
    a, b = lines[link.p], lines[link.q]
    if a == 0 or a != b:
        return None
    sl = boxes[a - 1]
    shape = lines.shape
    r0 = max(min(sl[0].start, link.box[0].start) - 1, 0)
    c0 = max(min(sl[1].start, link.box[1].start) - 1, 0)
    r1 = min(max(sl[0].stop, link.box[0].stop) + 1, shape[0])
    c1 = min(max(sl[1].stop, link.box[1].stop) + 1, shape[1])
    return (slice(r0, r1), slice(c0, c1))


def outline_gaps(ink, *, bridge=0, close_fraction=CLOSE_FRACTION, min_room=50, reach=REACH):
    """Find the gaps of a drawing's outlines; close the narrow ones.

    Parameters
    ----------
    ink : (H, W) bool
        The drawn lines (and fills), specks removed.
    bridge : int
        The radius the silhouette dilates the ink by before its fill (gaps up to ``2 * bridge`` px
        are closed by that dilation already); the gaps are measured on the dilated ink.
    close_fraction : float
        Largest gap closed, as a fraction of the size of the shape it closes
        (:data:`CLOSE_FRACTION`; 0 closes nothing and reports nothing).
    min_room : int
        Smallest room (px) whose open gap is reported.
    reach : float
        Largest gap looked at, as a fraction of the drawing's size (the larger side of the ink's box).

    Returns
    -------
    links : (H, W) bool
        The closing links, drawn as thick as the dilated ink (add them to it before the fill).
    gaps : list of Gap
        The closed gaps, then the open ones, in ``(x, y)`` pixels of ``ink``.
    """
    ink = np.asarray(ink, bool)
    links = np.zeros(ink.shape, bool)
    box = bbox(ink)
    if box is None or close_fraction <= 0:
        return links, []
    bridge = int(bridge)
    pad = bridge + 2
    sub = np.pad(ink[box], pad)
    size = float(max(box[0].stop - box[0].start, box[1].stop - box[1].start))
    w = line_width(sub)
    wall = dilate(sub, bridge)
    sk = skeletonize(wall)
    ends = _ends(sk)
    if len(ends) == 0:
        return links, []
    pts, graph = _skeleton_graph(sk)
    lookup = np.full(sk.shape, -1, np.int64)
    lookup[sk] = np.arange(len(pts))
    far = reach * size
    part = ndi.label(wall, structure=np.ones((3, 3), bool))[0][pts[:, 0], pts[:, 1]]   # each point's line
    geo = dijkstra(graph, directed=False, indices=lookup[ends[:, 0], ends[:, 1]],
                   limit=_ACROSS * far + 2 * (w + 2 * bridge) + 2)
    geo = np.atleast_2d(geo)
    step = w + 2 * bridge              # the direction at an end: from the line this far back
    cands = []
    for k, e in enumerate(ends):
        v = pts - e
        d = np.hypot(v[:, 0], v[:, 1])
        ok = (d <= far) & (geo[k] > _ACROSS * d + 2 * step)
        back = (geo[k] > step) & (geo[k] <= 3 * step)
        if back.any():
            u = e - pts[back].mean(axis=0)
            u = u / max(np.hypot(*u), 1e-9)
            ahead = v @ u >= np.cos(np.deg2rad(CONE)) * d
            ok &= ahead | (d <= 2 * w + 2 * bridge)
        if not ok.any():
            continue
        # the nearest point across on each of the nearest few lines (a speck nearer than the
        # line across the gap must not hide it)
        js = np.flatnonzero(ok)
        js = js[np.argsort(d[js], kind="stable")]
        _, first = np.unique(part[js], return_index=True)
        for j in js[np.sort(first)][:_PER_END]:
            cands.append((_between(sub, e, pts[j], step), tuple(e), tuple(pts[j])))
    cands.sort()
    radius = max(int(round((w - 1) / 2)), 0) + bridge
    limit = close_fraction * size        # no room is larger than the drawing
    segs = [_Link(wall.shape, e, q, radius) for _, e, q in cands]
    closed, gaps = np.zeros(len(cands), bool), {}
    filled = _enclosed(wall)
    eight = np.ones((3, 3), bool)
    lines, _ = ndi.label(wall, structure=eight)
    boxes = ndi.find_objects(lines)

    def alone(i):
        box = _around(lines, boxes, segs[i])
        return [] if box is None else _rooms(wall, filled, [segs[i]], box)

    def closable(g, room):
        return g <= close_fraction * (room[3] + 2 * bridge) and g <= CLOSE_RATIO * room[1]

    # one gap at a time, narrowest first
    for i, (g, e, q) in enumerate(cands):
        if g > limit:
            break
        rooms = alone(i)
        if rooms and all(closable(g, r) for r in rooms):
            segs[i].draw(wall)
            filled = _enclosed(wall)
            lines, _ = ndi.label(wall, structure=eight)
            boxes = ndi.find_objects(lines)
            closed[i] = True
            big = max(rooms, key=lambda r: r[2])
            gaps[i] = (big[1], sum(r[2] for r in rooms), True)
    # rooms with several gaps: all the remaining narrow links at once, a room kept when all its gaps are narrow
    rest = [i for i, (g, _, _) in enumerate(cands) if not closed[i] and g <= limit]
    if len(rest) > 1:
        for room in _rooms(wall, filled, [segs[i] for i in rest]):
            m, width, area = room[:3]
            doors = [rest[j] for j in _doors(m, [segs[i] for i in rest]) if not closed[rest[j]]]
            if len(doors) > 1 and all(closable(cands[i][0], room) for i in doors):
                for i in doors:
                    segs[i].draw(wall)
                    closed[i] = True
                    gaps[i] = (width, area, True)
        filled = _enclosed(wall)
        lines, _ = ndi.label(wall, structure=eight)
        boxes = ndi.find_objects(lines)
    # the wider gaps left: an outline left open when its room is round beyond the gap
    for i, (g, e, q) in enumerate(cands):
        if closed[i]:
            continue
        rooms = alone(i)
        if not rooms:
            continue
        big = max(rooms, key=lambda r: r[2])
        if big[2] >= min_room and g <= OPEN_RATIO * big[1]:
            gaps[i] = (big[1], big[2], False)
    drawn = np.zeros(wall.shape, bool)
    for i in closed.nonzero()[0]:
        segs[i].draw(drawn)
    links = _place(drawn, box, pad, ink.shape)
    off = np.array([box[0].start - pad, box[1].start - pad])

    def xy(p):
        r, c = np.asarray(p) + off
        return (float(c), float(r))

    out = [Gap(end=xy(cands[i][1]), to=xy(cands[i][2]), width=cands[i][0], room_width=gaps[i][0],
               room_area=int(gaps[i][1]), closed=gaps[i][2])
           for i in sorted(gaps, key=lambda i: (not gaps[i][2], cands[i][0]))]
    return links, _distinct(out)


def _place(m, box, pad, shape):
    """A crop-frame mask (the box grown by ``pad``) put back into a full (H, W) mask."""
    full = np.zeros((shape[0] + 2 * pad, shape[1] + 2 * pad), bool)
    full[box[0].start:box[0].stop + 2 * pad, box[1].start:box[1].stop + 2 * pad] = m
    return full[pad:-pad, pad:-pad]


def _distinct(gaps):
    """The gaps without repeats (both ends of one gap find each other; a thick line's end may have two)."""
    out = []
    for g in gaps:
        if any(o.closed == g.closed and np.hypot(*np.subtract(g.where, o.where)) < max(g.width, o.width, 4.0)
               for o in out):
            continue
        out.append(g)
    return out
