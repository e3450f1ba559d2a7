"""Benchmark (prints figures, asserts nothing): how much of a model's surface shows paper.

An inflated model's flanks are steep over a thin band of the drawing along its outline,
so whatever lies just outside the outline (the paper around the drawing) is stretched
down the sides. This prints, per kind of input, the share of the models' surface whose
colour comes from the paper around the drawing (outside the character's mask):
area-weighted over the texture samples the mesh actually uses (12 points per triangle,
both sides, each a bilinear blend of four texels as the viewport's ``LinearFilter``;
:func:`creator_nb.algorithms.sketch.texture.sampled_share`), for

* ``old``: the drawing as it is (``sides='drawing'``, the first release's texture);
* ``new``: the texture extended from the character's own colours
  (:func:`creator_nb.algorithms.sketch.texture.extend_colours`; ``sides='fill'``, the default).

A texel's colour "comes from the paper" when the pixel it was copied from is outside the
character's mask: for the old texture that is the texel itself, for the new one the
nearest pixel inside the mask the pipeline used (the photo pipeline's own segmentation,
checked here against the exact mask), so a wrong segmentation still counts.

Inputs (all generated with fixed seeds, or the shared drawings when present):

* sketches through :func:`creator_nb.from_strokes` (mask: inside the outline or on its
  ink): the built-in examples (pen outline, coloured fills), and generated blobs drawn
  with pens 1 to 8 px wide, with and without fills;
* photos of paper drawings through :func:`creator_nb.from_drawing`
  (:mod:`creator_nb.testsets.paper_photos`: pencil, ballpoint, felt pen, marker with
  colour, crayon, with paper grain, uneven light, shadow and sensor noise; exact masks);
* AnimatedDrawings' children's drawings in ``../shared/data/drawings`` (``texture.png``
  with ``mask.png``), skipped with a note when absent.

Run::

    python benchmarks/bench_texture_paper.py            # everything
    python benchmarks/bench_texture_paper.py --quick    # one seed per kind
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

import creator_nb  # noqa: E402
from creator_nb.algorithms.sketch.texture import extend_colours, nearest_inside, sampled_share  # noqa: E402
from creator_nb.model.scene import Stroke  # noqa: E402
from creator_nb.pipelines.sketch.examples import EXAMPLES, example_strokes  # noqa: E402
from creator_nb.pipelines.sketch.modeling import kept_pixels  # noqa: E402
from creator_nb.pipelines.sketch.raster import BACKGROUND  # noqa: E402
from creator_nb.testsets import paper_photos  # noqa: E402

#: The target: at most this share of a model's surface shows paper (new texture).
TARGET = 0.005

SHARED = Path(os.environ.get("CREATOR_NB_SHARED_DATA", REPO.parent / "shared" / "data"))


# -- inputs -----------------------------------------------------------------------------------
def blob(rng, cx=300.0, cy=240.0, r=150.0, n=160):
    """A closed wobbly outline (k, 2), canvas pixels."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    k = rng.integers(2, 6)
    rr = r * (1 + 0.25 * np.sin(k * t + rng.uniform(0, 6)) + 0.1 * np.sin((k + 3) * t + rng.uniform(0, 6)))
    P = np.column_stack([cx + rr * np.cos(t), cy + 0.8 * rr * np.sin(t)])
    return np.vstack([P, P[:1]])


def sketch_cases(seeds):
    """(kind, strokes) pairs: the examples, and blobs drawn with several pens, filled or not."""
    for name in EXAMPLES:   # drawn as one outline: the measure reads the one contour's stages
        strokes = example_strokes(name, parts=False) if name == "bear" else example_strokes(name)
        yield f"sketch: {name} example (pen + fills)", strokes
    for seed in seeds:
        rng = np.random.default_rng(seed)
        for width in (1.0, 2.0, 4.0, 8.0):
            P = blob(rng)
            pen = Stroke(points=P, color="#303030", width=width, tool="pen")
            yield f"sketch: pen {width:g} px", [pen]
            fill = Stroke(points=np.array([[300.0, 240.0]]), color="#e09040", width=1.0, tool="fill")
            eye = Stroke(points=blob(rng, 260, 200, 12, 30), color="#202020", width=3.0, tool="pen")
            yield f"sketch: pen {width:g} px + fill", [pen, fill, eye]


def photo_cases(seeds):
    """(kind, rgb, exact mask) of the procedural paper photos, then the shared drawings."""
    for p in paper_photos.samples(seeds=seeds):
        yield f"photo: {p.kind}", p.rgb, p.mask
    for name in ("char1", "char6"):
        d = SHARED / "drawings" / name
        if (d / "texture.png").exists() and (d / "mask.png").exists():
            rgb = np.asarray(Image.open(d / "texture.png").convert("RGB"))
            mask = np.asarray(Image.open(d / "mask.png").convert("L")) > 127
            yield f"shared: {name} (children's drawing)", rgb, mask


# -- measures ---------------------------------------------------------------------------------
def _fill_loops(shape, outer, inner):
    img = Image.new("1", (shape[1], shape[0]), 0)
    draw = ImageDraw.Draw(img)
    for group, value in ((outer, 1), (inner, 0)):
        for L in group:
            draw.polygon([tuple(p) for p in np.asarray(L, float).tolist()], fill=value)
    return np.asarray(img, dtype=bool)


def sketch_share(strokes, sides):
    """(paper share, surface area) of the model ``from_strokes`` makes with ``sides``."""
    st = {}
    m = creator_nb.from_strokes(strokes, sides=sides, stages=st)
    img = st["image"]
    contour = st["contour"]
    # the character: inside the outline, or any ink (the outline's outer half) -- the paper is the rest
    inside = _fill_loops(img.shape[:2], contour.outer, contour.holes)
    blank = np.all(img[..., :3] == np.array(BACKGROUND[:3], np.uint8), axis=2)
    paper = ~inside & blank
    x0, y0, x1, y1 = (int(v) for v in m.meta["texture_rect"])
    crop = paper[y0:y1, x0:x1]
    assert m.texture.shape[:2] == crop.shape, "texture was scaled: the measure needs its own crop"
    src = st.get("texture_source")
    flag = crop if src is None else crop.ravel()[src]
    return sampled_share(m.V, m.F, m.UV, flag), _area(m)


def photo_share(rgb, truth):
    """(old share, new share, area) over the models ``from_drawing`` makes of one photo."""
    res = creator_nb.from_drawing(rgb)
    work = res.image.rgb
    if truth.shape != work.shape[:2]:
        truth = np.asarray(Image.fromarray(truth).resize(work.shape[1::-1], Image.NEAREST), dtype=bool)
    old = new = total = 0.0
    for m, mask in zip(res.models, res.masks):
        x0, y0, x1, y1 = (int(v) for v in m.meta["texture_rect"])
        paper = ~truth[y0:y1, x0:x1]
        kept = kept_pixels([], [], (x0, y0, x1, y1), m.meta["options"]["sides"], 0.0, mask)
        src = nearest_inside(kept)
        # the texture the pipeline made is the crop extended from this very source
        crop = work[y0:y1, x0:x1]
        if m.texture.shape[:2] == crop.shape[:2]:
            expect = crop if src is None else extend_colours(crop, kept, src)
            assert np.array_equal(m.texture[..., :3], expect), "the measure does not follow the pipeline"
        a = _area(m)
        old += a * sampled_share(m.V, m.F, m.UV, paper)
        new += a * sampled_share(m.V, m.F, m.UV, paper if src is None else paper.ravel()[src])
        total += a
    return old, new, total


def _area(m):
    V, F = np.asarray(m.V), np.asarray(m.F)
    return float(0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1).sum())


# -- run --------------------------------------------------------------------------------------
def run(seeds=(0, 1, 2), photos=True):
    """Measure every input; returns {kind: [old, new, area, count]} (shares area-weighted)."""
    rows: dict[str, list] = {}

    def add(kind, old, new, area):
        r = rows.setdefault(kind, [0.0, 0.0, 0.0, 0])
        r[0] += old * area
        r[1] += new * area
        r[2] += area
        r[3] += 1

    for kind, strokes in sketch_cases(seeds):
        old, a = sketch_share(strokes, "drawing")
        new, _ = sketch_share(strokes, "fill")
        add(kind, old, new, a)
    if photos:
        for kind, rgb, truth in photo_cases(seeds):
            o, n, a = photo_share(rgb, truth)
            add(kind, o / max(a, 1e-12), n / max(a, 1e-12), a)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="one seed per kind")
    ap.add_argument("--no-photos", action="store_true", help="sketches only")
    a = ap.parse_args(argv)
    t0 = time.monotonic()
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"# {os.cpu_count()} cores, load average {load}; shared data: "
          f"{SHARED if (SHARED / 'drawings').exists() else 'absent (skipped)'}")
    rows = run(seeds=(0,) if a.quick else (0, 1, 2), photos=not a.no_photos)
    print("\nShare of the models' surface showing paper from around the drawing (area-weighted, %)")
    print(f"{'input':<44} {'n':>3} {'old (drawing)':>14} {'new (fill)':>11}")
    tot = [0.0, 0.0, 0.0]
    for kind, (o, n, area, count) in rows.items():
        print(f"{kind:<44} {count:>3} {100 * o / area:14.2f} {100 * n / area:11.3f}")
        tot[0] += o / area
        tot[1] += n / area
        tot[2] += 1
    worst = max(n / area for (_, n, area, _) in rows.values())
    print(f"{'mean over inputs':<44} {'':>3} {100 * tot[0] / tot[2]:14.2f} {100 * tot[1] / tot[2]:11.3f}")
    print(f"target: new below {100 * TARGET:g} % for every input -> worst {100 * worst:.3f} % ->"
          f" {'met' if worst < TARGET else 'NOT met'}")
    print(f"# {time.monotonic() - t0:.0f} s; load average at the end "
          + " ".join(f"{x:.1f}" for x in os.getloadavg()))


if __name__ == "__main__":
    main()
