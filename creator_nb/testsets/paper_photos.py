"""Photos of paper drawings with exact character masks, made by the project (fixed seeds).

Each sample is a figure drawn procedurally (a body, a head, limbs as outlined shapes or as
single strokes, ears, hair, antennae) or one of the Quick, Draw! drawings (Quick, Draw!
dataset, Google Inc., CC BY 4.0; read only when a strokes file is given), rendered with one
drawing tool onto paper and "photographed": paper colour and grain, uneven light, a soft
shadow, a slight rotation and perspective, sensor noise and JPEG compression.

The exact mask is known by construction: it is what a person sees as the character, the
inside of every closed shape, every drawn line (open strokes included) and the crayon fill,
warped with the same camera as the picture. For Quick, Draw! drawings, whose strokes are not
closed shapes, the inside is what the strokes enclose once gaps of up to
:data:`QUICKDRAW_GAP` of the picture height are closed (a person reads a nearly closed
loop as closed).

:func:`photo` makes one sample, :func:`samples` the set used by the tests and the benchmark.
"""
from __future__ import annotations

import io
from dataclasses import dataclass, field

import numpy as np
from PIL import Image, ImageDraw
from scipy import ndimage as ndi
from skimage.transform import ProjectiveTransform, warp

__all__ = ["KINDS", "TOOLS", "QUICKDRAW_GAP", "PaperPhoto", "photo", "quickdraw_photo", "samples",
           "read_quickdraw", "draw_coverage", "photograph", "densify", "wobble", "grain"]

#: Drawing tools: ink colour (RGB), line width in px at a 600-px-high photo, opacity, grain.
TOOLS = {
    "pencil": dict(colour=(70, 70, 76), width=2.6, opacity=0.75, grain=0.45),
    "ballpen": dict(colour=(30, 50, 150), width=2.2, opacity=0.9, grain=0.15),
    "feltpen": dict(colour=(200, 30, 60), width=4.5, opacity=0.95, grain=0.05),
    "marker": dict(colour=(20, 20, 24), width=10.0, opacity=1.0, grain=0.02),
}

#: Procedural kinds: ``tool`` (a :data:`TOOLS` key, or None: no lines, the fill only), ``fill``
#: (None, "crayon" or "felt"), ``limbs`` ("stick": single strokes, "outlined": closed shapes),
#: ``stick_figure`` (a closed head on a stick body), ``gaps`` (px cut into every outline).
KINDS = {
    "pencil-stick-limbs": dict(tool="pencil", fill=None, limbs="stick"),
    "pencil-stick-figure": dict(tool="pencil", fill=None, limbs="stick", stick_figure=True),
    "ballpen-lines": dict(tool="ballpen", fill=None, limbs="outlined"),
    "feltpen-antennae": dict(tool="feltpen", fill=None, limbs="outlined"),
    "marker-colour": dict(tool="marker", fill="felt", limbs="outlined"),
    "crayon-in-pencil": dict(tool="pencil", fill="crayon", limbs="outlined"),
    "crayon-only": dict(tool=None, fill="crayon", limbs="outlined"),
    "pencil-gaps": dict(tool="pencil", fill=None, limbs="outlined", gaps=4.0),
}

#: Gaps of up to this fraction of the picture height count as closed in Quick, Draw! masks.
QUICKDRAW_GAP = 0.02

_SS = 2   # supersampling of the rendering


@dataclass
class PaperPhoto:
    """One sample: the photo and its exact mask.

    Attributes
    ----------
    name : str
    kind : str
    rgb : (H, W, 3) uint8
        The photo (JPEG-decoded).
    mask : (H, W) bool
        The character as a person sees it, in the photo's pixels.
    jpeg : bytes
        The photo as a JPEG file (what a user would upload).
    meta : dict
        Seed, tool, camera parameters.
    """

    name: str
    kind: str
    rgb: np.ndarray
    mask: np.ndarray
    jpeg: bytes
    meta: dict = field(default_factory=dict)


def _ellipse(cx, cy, rx, ry, rot=0.0, n=96):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    x, y = rx * np.cos(t), ry * np.sin(t)
    c, s = np.cos(rot), np.sin(rot)
    return np.column_stack([cx + c * x - s * y, cy + s * x + c * y])


def wobble(P, rng, amount, closed):
    """Hand tremor: a smooth random offset along the line."""
    n = len(P)
    k = max(n // 12, 2)
    off = rng.normal(0, amount, (k + 1, 2))
    if closed:
        off[-1] = off[0]
    t = np.linspace(0, k, n)
    return P + np.column_stack([np.interp(t, np.arange(k + 1), off[:, 0]),
                                np.interp(t, np.arange(k + 1), off[:, 1])])


def _figure(rng, H, W, spec):
    """Closed shapes (k, 2) and open strokes (j, 2) of one procedural character, in px."""
    cx, cy = W * rng.uniform(0.45, 0.55), H * rng.uniform(0.52, 0.58)
    s = H * rng.uniform(0.85, 1.0)
    shapes, strokes = [], []
    if spec.get("stick_figure"):
        r = s * rng.uniform(0.07, 0.09)
        hy = cy - s * 0.28
        shapes.append(_ellipse(cx, hy, r, r * rng.uniform(0.95, 1.1)))
        neck, hip = (cx, hy + r), (cx + rng.uniform(-8, 8), cy + s * 0.08)
        strokes.append(np.array([neck, hip]))
        sh = (cx, hy + r + s * 0.06)
        for side in (-1, 1):
            strokes.append(np.array([sh, (cx + side * s * rng.uniform(0.15, 0.22), sh[1] + s * rng.uniform(-0.05, 0.12))]))
            strokes.append(np.array([hip, (hip[0] + side * s * rng.uniform(0.08, 0.14), hip[1] + s * rng.uniform(0.22, 0.28))]))
        strokes.append(np.array([(cx - r * 0.4, hy - r * 0.9), (cx - r * 0.7, hy - r * 1.9)]))   # hair
        strokes.append(np.array([(cx + r * 0.3, hy - r * 0.95), (cx + r * 0.5, hy - r * 2.0)]))
        return shapes, strokes
    bw, bh = s * rng.uniform(0.15, 0.2), s * rng.uniform(0.2, 0.25)
    body = _ellipse(cx, cy, bw, bh, rng.uniform(-0.1, 0.1))
    hr = s * rng.uniform(0.11, 0.14)
    hy = cy - bh - hr * 0.7
    head = _ellipse(cx + rng.uniform(-5, 5), hy, hr * rng.uniform(1.0, 1.15), hr)
    shapes += [body, head]
    if spec["limbs"] == "stick":
        for side in (-1, 1):
            a0 = (cx + side * bw * 0.85, cy - bh * 0.3)
            elbow = (a0[0] + side * s * 0.1, a0[1] + s * rng.uniform(-0.02, 0.06))
            strokes.append(np.array([a0, elbow, (elbow[0] + side * s * 0.08, elbow[1] - s * rng.uniform(0.02, 0.08))]))
            l0 = (cx + side * bw * 0.45, cy + bh * 0.9)
            strokes.append(np.array([l0, (l0[0] + side * s * 0.04, l0[1] + s * rng.uniform(0.15, 0.2))]))
    else:
        for side in (-1, 1):
            shapes.append(_ellipse(cx + side * (bw + s * 0.06), cy - bh * 0.15, s * 0.09, s * 0.035,
                                   side * rng.uniform(0.3, 0.6)))
            shapes.append(_ellipse(cx + side * bw * 0.5, cy + bh + s * 0.05, s * 0.035, s * 0.08))
    for side in (-1, 1):   # ears overlapping the head
        shapes.append(_ellipse(head[:, 0].mean() + side * hr * 0.8, hy - hr * 0.8, hr * 0.3, hr * 0.3))
    if spec.get("tool") == "feltpen" or rng.random() < 0.5:   # antennae or hair: open strokes
        for side in (-1, 1):
            x0 = head[:, 0].mean() + side * hr * 0.3
            strokes.append(np.array([(x0, hy - hr * 0.98), (x0 + side * hr * 0.3, hy - hr * 1.6),
                                     (x0 + side * hr * 0.5, hy - hr * 1.9)]))
    return shapes, strokes


def draw_coverage(size, shapes_px, strokes_px, width):
    """Supersampled coverage of the outlines and strokes, and of the shape interiors: float (H, W) each."""
    H, W = size
    ink = Image.new("L", (W * _SS, H * _SS), 0)
    inside = Image.new("L", (W * _SS, H * _SS), 0)
    di, df = ImageDraw.Draw(ink), ImageDraw.Draw(inside)
    w = max(int(round(width * _SS)), 1)
    for P in shapes_px:
        Q = [tuple(p) for p in (P * _SS).tolist()]
        df.polygon(Q, fill=255)
        if width > 0:
            di.line(Q + Q[:2], fill=255, width=w, joint="curve")
    for P in strokes_px:
        Q = [tuple(p) for p in (P * _SS).tolist()]
        di.line(Q, fill=255, width=w, joint="curve")
        for p in (Q[0], Q[-1]):
            di.ellipse([p[0] - w / 2, p[1] - w / 2, p[0] + w / 2, p[1] + w / 2], fill=255)

    def down(im):
        a = np.asarray(im, np.float32) / 255.0
        return a.reshape(H, _SS, W, _SS).mean(axis=(1, 3))

    return down(ink), down(inside)


def densify(P, step, closed):
    """A (k, 2) polyline resampled every ``step`` px along its length (``closed``: back to its start)."""
    Q = np.vstack([P, P[:1]]) if closed else P
    seg = np.linalg.norm(np.diff(Q, axis=0), axis=1)
    s = np.concatenate([[0], np.cumsum(seg)])
    t = np.arange(0, s[-1], step)
    out = np.column_stack([np.interp(t, s, Q[:, 0]), np.interp(t, s, Q[:, 1])])
    return out


def _gap_shapes(shapes, rng, gap):
    """Cut one ``gap``-px opening in each closed outline: each becomes an open polyline."""
    out = []
    for P in shapes:
        D = densify(P, 1.0, True)
        k = int(rng.integers(0, len(D)))
        g = int(round(gap))
        out.append(np.roll(D, -k - g, axis=0)[: len(D) - g])
    return out


def grain(rng, shape, sigma):
    """(H, W) float32 smooth noise of unit spread (Gaussian-filtered, ``sigma`` px): paper or tool grain."""
    g = ndi.gaussian_filter(rng.standard_normal(shape).astype(np.float32), sigma)
    return g / (g.std() + 1e-9)


def _compose(rng, size, ink, tool, fill_kind, fill_colours, regions):
    """Multiply-blend the ink and fill over textured paper, (H, W, 3) float in [0, 255]."""
    H, W = size
    paper = np.array([rng.uniform(236, 250), rng.uniform(232, 246), rng.uniform(220, 238)], np.float32)
    img = np.broadcast_to(paper, (H, W, 3)).copy()
    img *= (1 + 0.012 * grain(rng, (H, W), 1.2) + 0.015 * grain(rng, (H, W), 12))[..., None]
    if fill_kind is not None:
        for lab, col in zip(regions, fill_colours):
            m = lab.astype(np.float32)
            if fill_kind == "crayon":    # waxy strokes: grain shows through
                cov = np.clip(0.78 + 0.25 * grain(rng, (H, W), 0.8) + 0.1 * grain(rng, (H, W), 4), 0, 1)
            else:
                cov = np.full((H, W), 0.95, np.float32)
            a = (m * cov)[..., None]
            img = img * (1 - a) + img * (np.array(col, np.float32) / 255.0) * a
    if tool is not None:
        t = TOOLS[tool]
        cov = ink * t["opacity"] * np.clip(1 - t["grain"] * np.abs(grain(rng, (H, W), 0.7)), 0.2, 1)
        a = cov[..., None]
        img = img * (1 - a) + img * (np.array(t["colour"], np.float32) / 255.0) * a
    return img


def photograph(rng, img, mask, strength=1.0):
    """Light, shadow, rotation, perspective, noise, JPEG: (jpeg bytes, rgb uint8, mask bool, meta)."""
    H, W = mask.shape
    yy, xx = np.mgrid[:H, :W].astype(np.float32)
    gx, gy = rng.uniform(-1, 1, 2)
    light = 1 - strength * 0.12 * (gx * (xx / W - 0.5) + gy * (yy / H - 0.5)) * 2
    light -= strength * 0.12 * (((xx / W - 0.5) ** 2 + (yy / H - 0.5) ** 2) * 2)
    # a soft shadow (a phone or a hand) over one corner
    ang = rng.uniform(0, 2 * np.pi)
    d = (xx - W / 2) * np.cos(ang) + (yy - H / 2) * np.sin(ang) - rng.uniform(0.25, 0.45) * min(H, W)
    shadow = 1 - strength * rng.uniform(0.15, 0.3) / (1 + np.exp(-d / rng.uniform(10, 25)))
    img = img * (light * shadow)[..., None]
    # camera: slight rotation and perspective about the centre
    rot = np.deg2rad(rng.uniform(-4, 4) * strength)
    c, s = np.cos(rot), np.sin(rot)
    z = 1.0 + 0.1 * strength      # zoomed in enough that the paper fills the frame
    A = np.array([[z * c, -z * s, 0], [z * s, z * c, 0], [0, 0, 1]])
    T1 = np.array([[1, 0, -W / 2], [0, 1, -H / 2], [0, 0, 1]])
    T2 = np.array([[1, 0, W / 2], [0, 1, H / 2], [0, 0, 1]])
    Pp = np.eye(3)
    Pp[2, :2] = rng.uniform(-1, 1, 2) * strength * 1.2e-4
    M = T2 @ Pp @ A @ T1
    tf = ProjectiveTransform(matrix=np.linalg.inv(M))   # warp maps output coords to input coords
    img = warp(img, tf, order=1, mode="edge", preserve_range=True)
    m = warp(mask.astype(np.float32), tf, order=1, mode="constant", cval=0.0) >= 0.5
    img = img + rng.normal(0, 2.5, img.shape)
    u8 = np.clip(img + 0.5, 0, 255).astype(np.uint8)
    buf = io.BytesIO()
    q = int(rng.integers(70, 92))
    Image.fromarray(u8).save(buf, format="JPEG", quality=q)
    rgb = np.asarray(Image.open(io.BytesIO(buf.getvalue())).convert("RGB"))
    return buf.getvalue(), rgb, m, dict(rotation_deg=float(np.rad2deg(rot)), jpeg_quality=q)


_FILL_COLOURS = [(250, 200, 40), (245, 140, 40), (120, 190, 235), (240, 130, 170), (140, 200, 90)]


def photo(kind, seed=0, *, size=(600, 800), camera=1.0) -> PaperPhoto:
    """One procedural drawing photographed on paper.

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`.
    seed : int
        Everything random (figure, grain, light, camera) comes from this seed.
    size : (H, W)
        Photo size in px.
    camera : float
        Strength of the light, shadow and camera effects (0: a flat scan).

    Returns
    -------
    PaperPhoto
    """
    if kind not in KINDS:
        raise KeyError(f"unknown kind {kind!r}; use one of {sorted(KINDS)}")
    spec = KINDS[kind]
    rng = np.random.default_rng([seed, sorted(KINDS).index(kind)])
    H, W = size
    k = H / 600.0
    shapes, strokes = _figure(rng, H, W, spec)
    shapes = [wobble(densify(P, 3.0, True), rng, 1.2 * k, True) for P in shapes]
    strokes = [wobble(densify(P, 3.0, False), rng, 1.0 * k, False) for P in strokes]
    tool = spec["tool"]
    width = TOOLS[tool]["width"] * k * rng.uniform(0.85, 1.2) if tool else 0.0
    if tool is None:    # a fill alone draws no lines: no open strokes, and none in the mask
        strokes = []
    outlines = shapes
    open_lines = list(strokes)
    if spec.get("gaps"):
        open_lines += _gap_shapes(shapes, rng, spec["gaps"] * k + width)
        outlines = []
    ink, inside = draw_coverage((H, W), outlines, open_lines, width)
    if spec.get("gaps"):
        _, inside = draw_coverage((H, W), shapes, [], 0.0)
    regions = []
    if spec["fill"] is not None:
        # each shape filled in its own colour (later shapes on top), crayon slightly over the line
        for P in shapes:
            regions.append(draw_coverage((H, W), [P], [], 0.0)[1] >= 0.5)
    cols = [_FILL_COLOURS[i % len(_FILL_COLOURS)] for i in rng.permutation(len(regions))] if regions else []
    img = _compose(rng, (H, W), ink, tool, spec["fill"], cols, regions)
    mask = (ink >= 0.5) | (inside >= 0.5)
    jpeg, rgb, m, meta = photograph(rng, img, mask, camera)
    return PaperPhoto(name=f"{kind}-{seed}", kind=kind, rgb=rgb, mask=m, jpeg=jpeg,
                      meta=dict(seed=seed, tool=tool, width_px=float(width), **meta))


def read_quickdraw(path):
    """Drawings of a Quick, Draw! simplified JSON array: list of lists of (k, 2) float strokes (0..255)."""
    import json
    with open(path) as f:
        data = json.load(f)
    return [[np.column_stack([np.asarray(s[0], float), np.asarray(s[1], float)]) for s in rec["drawing"]]
            for rec in data]


def quickdraw_photo(strokes, index=0, *, tool="pencil", size=(600, 800), camera=1.0) -> PaperPhoto:
    """A Quick, Draw! drawing (strokes in 0..255) drawn with ``tool`` and photographed.

    The mask is the ink plus what the strokes enclose once gaps up to :data:`QUICKDRAW_GAP`
    of the height are closed.
    """
    rng = np.random.default_rng([index, 1000 + sorted(TOOLS).index(tool)])
    H, W = size
    k = H / 600.0
    allp = np.vstack(strokes)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    scale = 0.8 * min(H / max(hi[1] - lo[1], 1), W / max(hi[0] - lo[0], 1))
    off = np.array([W, H]) / 2 - scale * (lo + hi) / 2
    lines = [wobble(densify(s * scale + off, 3.0, False), rng, 0.8 * k, False) if len(s) > 1 else s * scale + off
             for s in strokes]
    width = TOOLS[tool]["width"] * k * rng.uniform(0.9, 1.2)
    ink, _ = draw_coverage((H, W), [], lines, width)
    r = max(int(round(QUICKDRAW_GAP * H / 2)), 1)
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    disk = xx ** 2 + yy ** 2 <= r * r
    solid = ink >= 0.5
    closed = ndi.binary_closing(np.pad(solid, r + 1), disk)[r + 1:-(r + 1), r + 1:-(r + 1)]
    mask = solid | ndi.binary_fill_holes(closed)
    img = _compose(rng, (H, W), ink, tool, None, [], [])
    jpeg, rgb, m, meta = photograph(rng, img, mask, camera)
    return PaperPhoto(name=f"quickdraw-{tool}-{index}", kind=f"quickdraw-{tool}", rgb=rgb, mask=m,
                      jpeg=jpeg, meta=dict(index=index, tool=tool, width_px=float(width), **meta))


def samples(seeds=(0, 1, 2), *, kinds=None, quickdraw=None, quickdraw_tools=("pencil", "ballpen"),
            quickdraw_count=None, size=(600, 800)):
    """The test set: every kind for every seed, then the Quick, Draw! drawings (when a file is given).

    Yields
    ------
    PaperPhoto
    """
    for kind in (kinds or KINDS):
        for seed in seeds:
            yield photo(kind, seed, size=size)
    if quickdraw is not None:
        drawings = read_quickdraw(quickdraw)
        if quickdraw_count is not None:
            drawings = drawings[:quickdraw_count]
        for i, strokes in enumerate(drawings):
            for tool in quickdraw_tools:
                yield quickdraw_photo(strokes, i, tool=tool, size=size)
