"""Photos of outlines with a gap, and of open stroke drawings, with their exact masks (fixed seeds).

A child's outline often does not quite close; a stick figure, a spiral or a star of crossing
strokes is meant as lines. :func:`gapped` draws one closed shape (an ellipse, a wobbly blob, a
rounded box or a bean) with one gap cut into its outline, of a given fraction of the drawing's
size, in pencil, pen or crayon; its mask is what a person sees, the whole shape. :func:`strokes`
draws an open stroke drawing; its mask is the ink (and what its own crossings enclose). Both are
photographed as :mod:`.paper_photos` does (paper grain, light, shadow, a slight rotation and
perspective, noise, JPEG).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage as ndi

from creator_nb.testsets.paper_photos import TOOLS, densify, draw_coverage, grain, photograph, wobble

__all__ = ["SHAPES", "STYLES", "STROKES", "GappedPhoto", "gapped", "strokes"]

#: Closed shapes an outline is drawn around.
SHAPES = ("ellipse", "blob", "rounded-box", "bean")
#: Drawing tools (colour, width px at 600 px high, opacity, grain): a pencil and a ball pen as
#: :data:`.paper_photos.TOOLS`, and a wax crayon's broad grainy line.
STYLES = {"pencil": TOOLS["pencil"], "pen": TOOLS["ballpen"],
          "crayon": dict(colour=(205, 70, 40), width=7.0, opacity=0.85, grain=0.55)}
#: Open stroke drawings.
STROKES = ("stick-figure", "spiral", "star", "zigzag", "c-curve", "loops")


@dataclass
class GappedPhoto:
    """One sample.

    Attributes
    ----------
    name, kind, style : str
    rgb : (H, W, 3) uint8
        The photo (JPEG-decoded).
    mask : (H, W) bool
        What a person sees: the whole shape (:func:`gapped`), or the lines (:func:`strokes`).
    jpeg : bytes
    gap : float
        The gap between the line's two ends, px (0 for :func:`strokes`).
    size : float
        The drawing's size: the larger side of the mask's bounding box, px.
    inscribed : float
        The diameter of the largest disc inside the shape, px (0 for :func:`strokes`).
    where : (x, y) or None
        The middle of the gap, in the photo's pixels.
    meta : dict
    """

    name: str
    kind: str
    style: str
    rgb: np.ndarray
    mask: np.ndarray
    jpeg: bytes
    gap: float = 0.0
    size: float = 0.0
    inscribed: float = 0.0
    where: tuple = None
    meta: dict = field(default_factory=dict)


def _shape(kind, rng, H, W):
    """A closed (n, 2) polyline of ``kind`` around the middle of an (H, W) sheet, px."""
    t = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    R = H * rng.uniform(0.25, 0.36)
    if kind == "ellipse":
        rx, ry = R, R * rng.uniform(0.7, 1.0)
        x, y = rx * np.cos(t), ry * np.sin(t)
    elif kind == "blob":
        r = R * (1 + sum(rng.uniform(0.03, 0.09) * np.cos(k * t + rng.uniform(0, 2 * np.pi)) for k in (2, 3, 5)))
        x, y = r * np.cos(t), r * np.sin(t)
    elif kind == "rounded-box":
        a, b, n = R, R * rng.uniform(0.7, 0.95), 4.0
        c, s = np.cos(t), np.sin(t)
        x, y = a * np.sign(c) * np.abs(c) ** (2 / n), b * np.sign(s) * np.abs(s) ** (2 / n)
    elif kind == "bean":
        t0 = rng.uniform(0, 2 * np.pi)
        dent = 0.22 * np.exp(-(np.angle(np.exp(1j * (t - t0))) / 0.45) ** 2)
        r = R * (1 - dent)
        x, y = r * np.cos(t), 0.8 * r * np.sin(t)
    else:
        raise KeyError(f"unknown shape {kind!r}; use one of {SHAPES}")
    rot = rng.uniform(0, np.pi)
    c, s = np.cos(rot), np.sin(rot)
    cx, cy = W / 2 + rng.uniform(-0.05, 0.05) * W, H / 2 + rng.uniform(-0.04, 0.04) * H
    return np.column_stack([cx + c * x - s * y, cy + s * x + c * y])


def _cut(P, rng, gap, width):
    """Cut an opening into the closed 1-px polyline ``P`` so that the round-capped ends of a
    ``width``-px line are ``gap`` px apart: (the open line, the gap's middle, the gap)."""
    n = len(P)
    k = int(rng.integers(0, n))
    Q = np.roll(P, -k, axis=0)
    chord = np.hypot(*(Q - Q[0]).T)        # from the cut's start along the loop
    half = n // 2
    m = int(np.argmax(chord[:half] - width >= gap)) if (chord[:half] - width >= gap).any() else half
    m = max(m, 1)
    return Q[m:], tuple((Q[0] + Q[m]) / 2), float(max(chord[m] - width, 0.0))


def _paper_photo(rng, H, W, lines, inside, style, camera):
    """Draw ``lines`` with ``style`` on paper and photograph it: (jpeg, rgb, mask, meta, line width).

    ``inside``: what the mask holds besides the ink; None: what the drawn lines enclose."""
    t = STYLES[style]
    k = H / 600.0
    width = t["width"] * k * rng.uniform(0.85, 1.15)
    ink, _ = draw_coverage((H, W), [], lines, width)
    paper = np.array([rng.uniform(236, 250), rng.uniform(232, 246), rng.uniform(220, 238)], np.float32)
    img = np.broadcast_to(paper, (H, W, 3)).copy()
    img *= (1 + 0.012 * grain(rng, (H, W), 1.2) + 0.015 * grain(rng, (H, W), 12))[..., None]
    cov = ink * t["opacity"] * np.clip(1 - t["grain"] * np.abs(grain(rng, (H, W), 0.7)), 0.2, 1)
    a = cov[..., None]
    img = img * (1 - a) + img * (np.array(t["colour"], np.float32) / 255.0) * a
    if inside is None:
        inside = ndi.binary_fill_holes(ink >= 0.5)
    mask = (ink >= 0.5) | inside
    jpeg, rgb, m, meta = photograph(rng, img, mask, camera)
    return jpeg, rgb, m, dict(meta, width_px=float(width)), width


def _size(mask):
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    return float(max(rows[-1] - rows[0] + 1, cols[-1] - cols[0] + 1)) if len(rows) else 0.0


def gapped(shape, seed=0, *, gap=0.05, style="pencil", size=(600, 800), camera=1.0) -> GappedPhoto:
    """One closed shape drawn with a gap in its outline, photographed.

    Parameters
    ----------
    shape : str
        One of :data:`SHAPES`.
    seed : int
    gap : float
        The gap between the line's ends, as a fraction of the drawing's size.
    style : str
        One of :data:`STYLES`.
    size : (H, W)
    camera : float
        Strength of the camera effects (:func:`.paper_photos.photo`).

    Returns
    -------
    GappedPhoto
        ``gap`` and ``where`` are measured on the drawn line, in the photo's pixels (the camera's
        slight zoom included).
    """
    if style not in STYLES:
        raise KeyError(f"unknown style {style!r}; use one of {sorted(STYLES)}")
    rng = np.random.default_rng([seed, SHAPES.index(shape), sorted(STYLES).index(style), int(1000 * gap)])
    H, W = size
    P = _shape(shape, rng, H, W)
    P = wobble(densify(P, 3.0, True), rng, 1.0 * H / 600, True)
    loop = densify(P, 1.0, True)
    _, inside = draw_coverage((H, W), [P], [], 0.0)
    inside = inside >= 0.5
    drawn = _size(inside)
    width0 = STYLES[style]["width"] * H / 600.0          # the nominal width; the drawn one varies by 15 %
    line, mid, g = _cut(loop, rng, gap * drawn, width0)
    jpeg, rgb, m, meta, width = _paper_photo(rng, H, W, [line], inside, style, camera)
    # the camera zooms by about 1.1: measure on the photographed mask, move the gap's middle with it
    zoom = _size(m) / max(_size(inside), 1.0)
    cx, cy = W / 2, H / 2
    where = (cx + (mid[0] - cx) * zoom, cy + (mid[1] - cy) * zoom)
    inscribed = 2.0 * float(ndi.distance_transform_edt(m).max())
    return GappedPhoto(name=f"{shape}-{style}-gap{gap:.2f}-{seed}", kind=shape, style=style, rgb=rgb, mask=m,
                       jpeg=jpeg, gap=(g - (width - width0)) * zoom, size=_size(m), inscribed=inscribed,
                       where=where, meta=dict(meta, seed=seed, gap_fraction=float(gap)))


def _stroke_lines(kind, rng, H, W):
    """Open polylines (px) of an open stroke drawing."""
    cx, cy, s = W / 2, H / 2, H * rng.uniform(0.75, 0.9)
    if kind == "stick-figure":
        r = s * 0.08
        hy = cy - s * 0.3
        head = densify(np.column_stack([cx + r * np.cos(np.linspace(0, 2 * np.pi, 60)),
                                         hy + r * np.sin(np.linspace(0, 2 * np.pi, 60))]), 1.0, False)
        neck, hip = (cx, hy + r), (cx + rng.uniform(-8, 8), cy + s * 0.08)
        sh = (cx, hy + r + s * 0.06)
        out = [head, np.array([neck, hip])]
        for side in (-1, 1):
            out.append(np.array([sh, (cx + side * s * rng.uniform(0.15, 0.25), sh[1] + s * rng.uniform(-0.1, 0.15))]))
            out.append(np.array([hip, (hip[0] + side * s * rng.uniform(0.08, 0.16), hip[1] + s * rng.uniform(0.22, 0.3))]))
        return out
    if kind == "spiral":
        turns = rng.uniform(2.0, 3.5)
        t = np.linspace(0, 2 * np.pi * turns, 900)
        r = s * 0.06 + s * 0.4 * t / t[-1]
        return [np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])]
    if kind == "star":
        n = int(rng.integers(3, 7))
        a0 = rng.uniform(0, np.pi)
        return [np.array([(cx - s * 0.42 * np.cos(a), cy - s * 0.42 * np.sin(a)),
                          (cx + s * 0.42 * np.cos(a), cy + s * 0.42 * np.sin(a))])
                for a in a0 + np.arange(n) * np.pi / n]
    if kind == "zigzag":
        n = int(rng.integers(4, 8))
        x = np.linspace(cx - s * 0.55, cx + s * 0.55, n + 1)
        y = cy + s * rng.uniform(0.2, 0.35) * (np.arange(n + 1) % 2 - 0.5)
        return [np.column_stack([x, y])]
    if kind == "c-curve":        # an arc of at most two thirds of a turn: a C or a U, meant open
        span = np.deg2rad(rng.uniform(150, 240))
        a0 = rng.uniform(0, 2 * np.pi)
        t = np.linspace(a0, a0 + span, 300)
        return [np.column_stack([cx + s * 0.35 * np.cos(t), cy + s * 0.35 * np.sin(t)])]
    if kind == "loops":          # one line looping over itself (a cursive "eee"): the loops enclose
        t = np.linspace(0, 2 * np.pi * rng.uniform(3.2, 4.2), 1200)
        r = s * 0.09
        return [np.column_stack([cx - s * 0.5 + s * 0.05 * t + r * 1.6 * np.cos(t + np.pi),
                                 cy + r * 1.6 * np.sin(t + np.pi)])]
    raise KeyError(f"unknown stroke drawing {kind!r}; use one of {STROKES}")


def strokes(kind, seed=0, *, style="pencil", size=(600, 800), camera=1.0) -> GappedPhoto:
    """An open stroke drawing, photographed; its mask is the lines and what their crossings enclose."""
    if style not in STYLES:
        raise KeyError(f"unknown style {style!r}; use one of {sorted(STYLES)}")
    rng = np.random.default_rng([seed, 100 + STROKES.index(kind) if kind in STROKES else 0,
                                 sorted(STYLES).index(style)])
    H, W = size
    lines = [wobble(densify(P, 3.0, False), rng, 0.8 * H / 600, False) for P in _stroke_lines(kind, rng, H, W)]
    jpeg, rgb, m, meta, _ = _paper_photo(rng, H, W, lines, None, style, camera)
    return GappedPhoto(name=f"{kind}-{style}-{seed}", kind=kind, style=style, rgb=rgb, mask=m, jpeg=jpeg,
                       size=_size(m), meta=dict(meta, seed=seed))
