"""Foreground IoU of the photo segmentation: the new default, MagicToon's pipeline, the AnimatedDrawings baseline.

Run: ``python benchmarks/bench_segmentation.py [--seeds 0,1,2] [--quickdraw N]`` (the shared data folder
is ``../shared/data`` beside the checkout, or ``$CREATOR_NB_SHARED_DATA``).

Inputs: the procedural paper photos of :mod:`creator_nb.testsets.paper_photos` (every kind,
the given seeds; exact masks by construction), the Quick, Draw! angels drawn with pencil and
ball pen (when ``../shared/data/strokes/angel.json`` is beside the checkout), and the real
drawings ``char1``, ``char6`` (hand-checked masks) and ``garlic`` (no mask: its region and part
counts are printed) from ``../shared/data/drawings``.

Methods, in the same run on the same pictures:

* ``new``: ``from_drawing(photo).foreground`` (method ``"character"``);
* ``paper``: ``from_drawing(photo, method="magictoon").foreground``;
* ``baseline``: :func:`creator_nb.algorithms.photo.foreground.animated_drawings_mask` on the
  600-px working picture, scaled back to the photo.

Prints IoU per kind (min / median), per real drawing, the segmentation time of the new
method (median, ms), the machine and its load.
"""
import argparse
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from creator_nb.algorithms.photo.foreground import animated_drawings_mask  # noqa: E402
from creator_nb.pipelines.photo.drawing import from_drawing  # noqa: E402
from creator_nb.errors import CreatorError  # noqa: E402
from creator_nb.io.image import load_drawing  # noqa: E402
from creator_nb.testsets import paper_photos  # noqa: E402

DATA = Path(os.environ.get("CREATOR_NB_SHARED_DATA", ROOT / ".." / "shared" / "data"))
METHODS = ("new", "paper", "baseline")


def iou(a, b):
    return float((a & b).sum() / max((a | b).sum(), 1))


def baseline(image):
    """The AnimatedDrawings-style mask in the input's pixels."""
    img = load_drawing(image)
    m = animated_drawings_mask(img.rgb)
    w, h = img.input_size
    return np.asarray(Image.fromarray(m).resize((int(w), int(h)), Image.NEAREST))


def run(image):
    """{method: (foreground or None, result or None, seconds)}."""
    out = {}
    for name, method in (("new", "character"), ("paper", "magictoon")):
        t = time.process_time()      # CPU time: on a shared machine the wall clock is mostly waiting
        try:
            r = from_drawing(image, method=method)
            out[name] = (r.foreground, r, time.process_time() - t)
        except CreatorError as exc:
            out[name] = (None, exc, time.process_time() - t)
    t = time.perf_counter()
    out["baseline"] = (baseline(image), None, time.perf_counter() - t)
    return out


def inputs(seeds, quickdraw):
    for p in paper_photos.samples(seeds=seeds):
        yield p.kind, p.name, p.jpeg, p.mask
    qd = DATA / "strokes" / "angel.json"
    if quickdraw and qd.exists():
        for p in paper_photos.samples(seeds=(), quickdraw=qd, quickdraw_count=quickdraw):
            yield p.kind, p.name, p.jpeg, p.mask


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--quickdraw", type=int, default=20, help="how many Quick, Draw! angels (0: none)")
    args = ap.parse_args(argv)
    seeds = tuple(int(s) for s in args.seeds.split(",") if s)
    warnings.simplefilter("ignore")
    la = os.getloadavg()
    print(f"machine: {os.cpu_count()} cores, load average before {la[0]:.2f} {la[1]:.2f} {la[2]:.2f}")
    per_kind, seg_ms, worst = {}, [], {}
    for kind, name, jpeg, mask in inputs(seeds, args.quickdraw):
        res = run(jpeg)
        row = {m: (iou(res[m][0], mask) if res[m][0] is not None else 0.0) for m in METHODS}
        per_kind.setdefault(kind, []).append(row)
        if isinstance(res["new"][1], CreatorError):
            print(f"  {name}: new method failed: {res['new'][1]}")
        else:
            seg_ms.append((res["new"][1].timings["segmentation"], 1000 * res["new"][2]))
        if row["new"] < worst.get(kind, (2.0, ""))[0]:
            worst[kind] = (row["new"], name)
    print(f"\nForeground IoU on the procedural paper photos (seeds {seeds}) and Quick, Draw! angels")
    print(f"  {'kind':22s} {'n':>3s}" + "".join(f"{m + ' min':>14s}{m + ' med':>13s}" for m in METHODS)
          + "   worst (new)")
    all_new = []
    for kind, rows in per_kind.items():
        line = f"  {kind:22s} {len(rows):3d}"
        for m in METHODS:
            v = np.array([r[m] for r in rows])
            line += f"{v.min():14.3f}{np.median(v):13.3f}"
        all_new += [r["new"] for r in rows]
        print(line + f"   {worst[kind][1]}")
    if all_new:
        v = np.array(all_new)
        print(f"  all: new median {np.median(v):.3f}, min {v.min():.3f}, {np.mean(v >= 0.9) * 100:.0f} % >= 0.90")
    print("\nReal drawings (../shared/data/drawings)")
    for name in ("char1", "char6"):
        folder = DATA / "drawings" / name
        if not (folder / "mask.png").exists():
            print(f"  {name}: not beside the checkout, skipped")
            continue
        mask = np.asarray(Image.open(folder / "mask.png").convert("L")) > 127
        res = run(folder / "texture.png")
        parts = res["new"][1].kinds.count("part") if not isinstance(res["new"][1], CreatorError) else 0
        print(f"  {name:8s}" + "".join(f"  {m} {iou(res[m][0], mask) if res[m][0] is not None else 0.0:.3f}"
                                       for m in METHODS) + f"   (new: {len(res['new'][1].models)} models, {parts} parts)")
    garlic = DATA / "drawings" / "garlic.png"
    if garlic.exists():
        res = run(garlic)
        for m in ("new", "paper"):
            r = res[m][1]
            if isinstance(r, CreatorError):
                print(f"  garlic  {m}: {r}")
            else:
                print(f"  garlic  {m}: {len(r.models)} models ({r.kinds.count('region')} regions, "
                      f"{r.kinds.count('part')} parts), foreground {100 * r.foreground.mean():.1f} % of the photo")
    if seg_ms:
        wall, cpu = np.array(seg_ms).T
        print(f"\nnew method over {len(wall)} photos (600-px working picture): segmentation wall clock median "
              f"{np.median(wall):.0f} ms (max {wall.max():.0f}); whole from_drawing CPU time median {np.median(cpu):.0f} ms")
    la = os.getloadavg()
    print(f"load average after {la[0]:.2f} {la[1]:.2f} {la[2]:.2f}")


if __name__ == "__main__":
    main()
