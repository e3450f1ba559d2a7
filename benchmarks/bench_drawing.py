"""MagicToon Tables 1-2 for our inputs, beside the paper's iPad Mini 2 figures.

Run: ``python benchmarks/bench_drawing.py [repeats] [--quick]`` (needs ../shared/data, or
``$CREATOR_NB_SHARED_DATA``, for the real drawings; ``--quick`` skips the width comparison and the 8000-px run). Prints the machine's load
average: other jobs on a shared machine inflate every figure, so the timings are medians.
The 5x targets are the paper's best figure per Table 2 column divided by 5. Tables 1-2 use the
paper's pipeline (``method="magictoon"``); the default pipeline's times follow.
Also compares the outline-width estimate (one distance transform) against the paper's
thinning-iteration count, and measures an 8000-px photo's peak RSS in a subprocess.
"""
import os
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from creator_nb.algorithms.photo import segment as S  # noqa: E402
from creator_nb.testsets import magictoon_tables as P  # noqa: E402
from creator_nb.pipelines.photo.drawing import TABLE2_STEPS, from_drawing, synthetic_drawing  # noqa: E402

DATA = Path(os.environ.get("CREATOR_NB_SHARED_DATA", ROOT / ".." / "shared" / "data")) / "drawings"


def inputs():
    yield "synthetic", synthetic_drawing(0)[0]
    yield "synthetic-pencil", synthetic_drawing(0, style="pencil")[0]
    for name, rel in [("char1", "char1/texture.png"), ("char6", "char6/texture.png"), ("garlic", "garlic.png")]:
        if (DATA / rel).exists():
            yield name, DATA / rel


def main(repeats=7, quick=False):
    warnings.simplefilter("ignore")
    la = os.getloadavg()
    print(f"machine: {os.cpu_count()} cores, load average before {la[0]:.2f} {la[1]:.2f} {la[2]:.2f}")
    print("Table 1 (paper: regions / vertices / 'triangles' as printed = 3 x (2V - 4R), the index count)")
    for k, v in P.TABLE1.items():
        c = P.triangles_check()[k]
        print(f"  paper {k:16s} {v['regions']:3d} {v['vertices']:6d} {v['triangles']:7d}  "
              f"(/3 = {c['printed_over_3']:.0f}; 2V-4R = {c['closed_mesh_triangles']})")
    rows, new = {}, {}
    for name, img in inputs():
        from_drawing(img, method="magictoon")              # warm-up (imports, caches)
        runs = [from_drawing(img, method="magictoon") for _ in range(repeats)]
        default = [from_drawing(img) for _ in range(max(repeats // 2, 1))]
        new[name] = ({k: float(np.median([r.timings[k] for r in default])) for k in TABLE2_STEPS},
                     default[0].table1(), default[0].kinds.count("part"))
        t = {k: float(np.median([r.timings[k] for r in runs])) for k in TABLE2_STEPS + ("boundaries", "texture")}
        rows[name] = (runs[0].table1(), t)
        r1 = runs[0].table1()
        print(f"  ours  {name:16s} {r1['regions']:3d} {r1['vertices']:6d} {3 * r1['triangles']:7d}  "
              f"(triangles {r1['triangles']}; 2V-4R = {2 * r1['vertices'] - 4 * r1['regions']})")
    target = P.targets_ms("min")
    print(f"\nTable 2 (ms, median of {repeats}; paper: {P.DEVICE}; target: paper's best / {P.SPEEDUP_TARGET:g})")
    print("  %-22s" % "" + "".join(f"{c:>14s}" for c in TABLE2_STEPS) + "   (ours: boundaries, texture)")
    for k, v in P.TABLE2.items():
        print("  %-22s" % ("paper " + k) + "".join(f"{v[c]:14.0f}" for c in TABLE2_STEPS))
    print("  %-22s" % "5x target" + "".join(f"{target[c]:14.1f}" for c in TABLE2_STEPS))
    for name, (_, t) in rows.items():
        print("  %-22s" % ("ours " + name) + "".join(f"{t[c]:14.1f}" for c in TABLE2_STEPS)
              + f"   ({t['boundaries']:.1f}, {t['texture']:.1f})")
    for name, (_, t) in rows.items():
        print("  %-22s" % ("met? " + name) + "".join(f"{'yes' if t[c] <= target[c] else 'no':>14s}" for c in TABLE2_STEPS))
    print("\nThe default pipeline (method='character': whole character, open strokes as parts), ms")
    for name, (t, r1, parts) in new.items():
        print("  %-22s" % ("default " + name) + "".join(f"{t[c]:14.1f}" for c in TABLE2_STEPS)
              + f"   ({r1['regions']} models, {parts} parts, {r1['vertices']} vertices)")
    la = os.getloadavg()
    print(f"load average after {la[0]:.2f} {la[1]:.2f} {la[2]:.2f}")
    if quick:
        return

    print("\nOutline width: one chessboard distance transform vs the paper's thinning iterations")
    for name, img in inputs():
        seg = S.segment(from_drawing(img, method="magictoon").image.rgb)
        t0 = time.perf_counter()
        a = S.outline_width(seg.outline, method="distance")
        t1 = time.perf_counter()
        b = S.outline_width(seg.outline, method="thinning")
        t2 = time.perf_counter()
        print(f"  {name:18s} distance {a:3d} ({1000 * (t1 - t0):6.1f} ms)   thinning {b:3d} ({1000 * (t2 - t1):7.1f} ms)")

    code = (
        "import numpy as np, resource, sys, time, warnings; warnings.simplefilter('ignore');"
        f"sys.path.insert(0, {str(ROOT)!r});"
        "from PIL import Image; from creator_nb.pipelines.photo.drawing import synthetic_drawing, from_drawing;"
        "rgb = synthetic_drawing(0)[0]; Image.fromarray(rgb).resize((6933, 8000)).save('/tmp/_bench_8000.jpg', quality=90);"
        "del rgb; t = time.perf_counter(); r = from_drawing('/tmp/_bench_8000.jpg');"
        "print(len(r.models), r.foreground.shape, round(1000 * (time.perf_counter() - t)),"
        " resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    if out.returncode == 0:
        n, *rest = out.stdout.split()
        print(f"\n8000-px photo (6933x8000 JPEG): {n} models, foreground {' '.join(rest[:-2])}, "
              f"{rest[-2]} ms, peak RSS {rest[-1]} MB (limit 1024 MB; includes writing the JPEG)")
    else:
        print("8000-px run failed:", out.stderr[-500:])


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(int(args[0]) if args else 7, quick="--quick" in sys.argv)
