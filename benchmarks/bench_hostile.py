"""Benchmark (prints figures, asserts nothing): hostile input, before and after.

Runs each worst case of careless or hostile use -- a small circle far from the
origin, strokes at negative coordinates, 200 overlapping strokes, 1000
identical strokes, a noisy 10^5-point stroke, ``min_angle=40``, junk options
and images, real questionnaire exports, a non-SQLite response store -- twice,
in one run:

* **before**: the code of a reference commit (default ``caffb62``, before the
  hardening), unpacked with ``git archive`` into a temporary folder;
* **after**: the code of this checkout.

Each case runs in a fresh child process with a clean ``PYTHONPATH`` pointing at
one of the two trees, under ``resource.setrlimit`` caps on address space
(``--mem-gb``, default 2) and CPU time, and a wall-clock timeout (``--timeout``,
default 10 s), so the old code cannot eat the machine: a case that hits a cap
prints as such. For each it prints the wall time of the call, the peak
``tracemalloc`` size during the call (Python and numpy allocations), the
child's peak resident memory (``ru_maxrss``, imports included) and the outcome
(the model's size and UV range, or the error class and the start of its
message).

A reference implementation runs in the same process: ``shapely.unary_union``
of the 200 overlapping stroke polygons, with the relative area difference
between its union and the outline :func:`creator_nb.from_strokes` found.

Run::

    python benchmarks/bench_hostile.py                  # all cases, about a minute
    python benchmarks/bench_hostile.py --cases far s200 --timeout 30
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

# -- the child: runs one case, prints one JSON line ---------------------------------
CHILD = r'''
import json, resource, sys, time, tracemalloc, traceback
mem, cpu = int(sys.argv[2]), int(sys.argv[3])
resource.setrlimit(resource.RLIMIT_AS, (mem, mem))
resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 1))
import numpy as np
import creator_nb
from creator_nb import from_strokes  # the public name: the "before" commit has the old layout
if sys.argv[1] in ("sus_export", "tlx_camel", "tlx_0_4", "store_not_sqlite"):
    import creator_nb.study  # imported before the clock starts
def status(key):
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(key):
                return int(line.split()[1])  # kB

try:  # reset the peak (VmHWM) to the current RSS, so the peak after the call is the call's
    with open("/proc/self/clear_refs", "w") as fh:
        fh.write("5")
    RESET, rss0 = True, status("VmRSS:")
except OSError:  # no reset: growth is then that of ru_maxrss (the imports' peak may hide it)
    RESET, rss0 = False, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
CASE = sys.argv[1]
SETUP = json.loads(sys.argv[4])
TRACE = sys.argv[5] == "1"

def circ(cx, cy, r, n=100):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])

def model(m):
    h, w = m.texture.shape[:2]
    return f"model {len(m.V)} V, texture {w}x{h}, UV [{m.UV.min():.2f}, {m.UV.max():.2f}]"

rng = np.random.default_rng(0)
def run():
    c = CASE
    if c == "far":
        return model(from_strokes([circ(1e5, 1e5, 50)]))
    if c == "negative":
        return model(from_strokes([circ(-300, -300, 50)]))
    if c == "origin":
        return model(from_strokes([circ(0, 0, 50)]))
    if c == "s200":
        return model(from_strokes([circ(300 + rng.uniform(-100, 100), 300 + rng.uniform(-100, 100), 60)
                                   for _ in range(200)]))
    if c == "same1000":
        return model(from_strokes([circ(300, 300, 100)] * 1000))
    if c == "noisy1e5":
        return model(from_strokes([circ(300, 300, 150, 100_000) + rng.normal(0, 1, (100_000, 2))]))
    if c == "min_angle40":
        return model(from_strokes([circ(300, 300, 100)], min_angle=40))
    if c == "target-5":
        return model(from_strokes([circ(300, 300, 100)], target_vertices=-5))
    if c == "thickness_nan":
        return model(from_strokes([circ(300, 300, 100)], thickness=float("nan")))
    if c == "strings":
        return model(from_strokes(["abc"]))
    if c == "uint16_image":
        img = np.full((600, 600, 3), 65535, np.uint16)
        img[200:400, 200:400] = (50000, 10000, 10000)
        m = from_strokes([circ(300, 300, 100)], image=img)
        return model(m) + f", mean texel {m.texture[..., :3].mean():.0f}"
    if c == "sus_export":
        from creator_nb.study import read_csv, sus_scores
        return f"{len(sus_scores(read_csv(SETUP['sus'], instrument='sus')))} SUS scores"
    if c == "tlx_camel":
        from creator_nb.study import read_csv
        df = read_csv(SETUP["tlx"], instrument="tlx")
        return f"{len(df)} TLX rows, scale {df.attrs.get('scale')}"
    if c == "tlx_0_4":
        from creator_nb.study import read_csv
        df = read_csv(SETUP["tlx04"], instrument="tlx")
        return f"{len(df)} TLX rows read as scale {df.attrs.get('scale')}, mean {df['mental'].mean():.1f} (no word)"
    if c == "store_not_sqlite":
        from creator_nb.study import ResponseStore
        ResponseStore(SETUP["notdb"])
        return "opened"
    raise SystemExit("unknown case " + c)

if TRACE:
    tracemalloc.start()
t = time.perf_counter()
try:
    out, kind = run(), "ok"
except MemoryError:
    out, kind = "MemoryError (address-space cap)", "mem-cap"
except Exception as exc:
    name = type(exc).__name__
    capped = "bad_alloc" in str(exc) or "alloc" in name.lower()
    out, kind = f"{name}: {str(exc)[:70]}", ("mem-cap" if capped else "error")
dt = time.perf_counter() - t
peak = tracemalloc.get_traced_memory()[1] if TRACE else float("nan")
print(json.dumps({"time": dt, "peak_mb": peak / 2**20,
                  "rss_mb": (status("VmHWM:") if RESET else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) / 1024,
                  "import_rss_mb": rss0 / 1024, "out": out, "kind": kind}))
'''

CASES = ["far", "negative", "origin", "s200", "same1000", "noisy1e5", "min_angle40", "target-5",
         "thickness_nan", "strings", "uint16_image", "sus_export", "tlx_camel", "tlx_0_4", "store_not_sqlite"]


def make_inputs(folder: Path) -> dict:
    """Study files for the study cases (30 participants, fixed seed)."""
    import numpy as np
    sys.path.insert(0, str(REPO))
    from creator_nb.study.instruments import SUS_ITEMS
    rng = np.random.default_rng(8)
    labels = ["Strongly disagree", "Disagree", "Neither agree nor disagree", "Agree", "Strongly agree"]
    ids = [f"{rng.integers(100, 999)}{chr(65 + rng.integers(26))}{chr(65 + rng.integers(26))}{k}" for k in range(30)]
    sus = ",".join(["Participant ID"] + [f'" {t}"' for t in SUS_ITEMS]) + "\n" + "\n".join(
        ",".join([p] + [labels[rng.integers(5)] for _ in range(10)]) for p in ids) + "\n"
    head = "Participant ID,MentalDemand,PhysicalDemand,TemporalDemand,Effort,Frustration,Performance\n"
    tlx = head + "\n".join(",".join([p] + [str(5 * rng.integers(21)) for _ in range(6)]) for p in ids) + "\n"
    canon = "participant,mental,physical,temporal,effort,frustration,performance\n"
    tlx04 = canon + "\n".join(",".join([p] + [str(rng.integers(5)) for _ in range(6)]) for p in ids) + "\n"
    files = {"sus": sus, "tlx": tlx, "tlx04": tlx04, "notdb": "my notes, not a database\n" * 100}
    out = {}
    for k, text in files.items():
        p = folder / f"{k}.csv"
        p.write_text(text)
        out[k] = str(p)
    return out


def run_case(root: Path, case: str, setup: dict, mem: int, timeout: float, trace: bool = False) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONSTARTUP")}
    env.update(PYTHONPATH=str(root), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    cmd = [sys.executable, "-c", CHILD, case, str(mem), str(int(timeout)), json.dumps(setup), "1" if trace else "0"]
    t = time.perf_counter()
    try:
        p = subprocess.run(cmd, env=env, cwd=tempfile.gettempdir(), capture_output=True, text=True,
                           timeout=timeout + 4)  # + the imports
    except subprocess.TimeoutExpired:
        return {"kind": "time-cap", "time": time.perf_counter() - t, "out": f"killed after {timeout + 4:.0f} s wall"}
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("{")]
    if p.returncode == 0 and lines:
        return json.loads(lines[-1])
    wall = time.perf_counter() - t
    if p.returncode in (-9, -24, 152, 137) or "CPU time" in p.stderr:
        return {"kind": "time-cap", "time": wall, "out": f"CPU cap ({int(timeout)} s), killed"}
    tail = (p.stderr.strip().splitlines() or ["?"])[-1]
    kind = "mem-cap" if ("MemoryError" in tail or "bad_alloc" in tail or p.returncode == -6) else "crash"
    return {"kind": kind, "time": wall, "out": f"exit {p.returncode}: {tail[:70]}"}


def fmt(r: dict) -> str:
    t = f"{r['time']:6.2f} s" if r["kind"] != "time-cap" else "  >= cap"
    if "rss_mb" in r:
        trace = "" if r["peak_mb"] != r["peak_mb"] else f"{r['peak_mb']:7.0f} MB "
        mem = f"{trace}{r['rss_mb'] - r['import_rss_mb']:7.0f} MB {r['rss_mb']:7.0f} MB"
    else:
        mem = f"{'-':>10} {'-':>10}"
    return f"{t} {mem}  [{r['kind']}] {r['out']}"


def reference_union(timeout: float):
    """shapely.unary_union of the 200 overlapping circles vs the outline from_strokes finds."""
    import numpy as np
    sys.path.insert(0, str(REPO))
    from shapely.geometry import Polygon
    from shapely.ops import unary_union

    import creator_nb
    rng = np.random.default_rng(0)
    t = np.linspace(0, 2 * np.pi, 100, endpoint=False)
    strokes = []
    for _ in range(200):
        cx, cy = 300 + rng.uniform(-100, 100), 300 + rng.uniform(-100, 100)
        strokes.append(np.column_stack([cx + 60 * np.cos(t), cy + 60 * np.sin(t)]))
    t0 = time.perf_counter()
    ref = unary_union([Polygon(s) for s in strokes])
    t_ref = time.perf_counter() - t0
    st = {}
    t0 = time.perf_counter()
    creator_nb.from_strokes(strokes, stages=st)
    t_all = time.perf_counter() - t0
    c = st["contour"]
    area = sum(abs(Polygon(L).area) for L in c.outer) - sum(abs(Polygon(L).area) for L in c.holes)
    s = st["work_frame"].scale if st.get("work_frame") is not None else 1.0
    return t_ref, t_all, st["contour"], abs(area / s ** 2 - ref.area) / ref.area


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--before", default="caffb62",
                    help="git commit of the 'before' code, or 'none' for the 'after' rows only "
                         "(a shallow clone has no old commit)")
    ap.add_argument("--cases", nargs="*", default=CASES, choices=CASES)
    ap.add_argument("--timeout", type=float, default=10.0, help="seconds per case (wall and CPU cap)")
    ap.add_argument("--mem-gb", type=float, default=2.0, help="address-space cap per case")
    ap.add_argument("--tracemalloc", action="store_true",
                    help="also print tracemalloc's peak during the call (slows the calls down)")
    args = ap.parse_args(argv)
    mem = int(args.mem_gb * 2 ** 30)
    print(f"machine: {platform.machine()} {platform.processor() or ''}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"caps per case: {args.mem_gb:g} GB address space (RLIMIT_AS), {args.timeout:g} s CPU "
          f"(RLIMIT_CPU) and wall clock")
    with tempfile.TemporaryDirectory(prefix="bench_hostile_") as tmp:
        tmp = Path(tmp)
        roots = [("after", REPO)]
        if args.before.lower() != "none":
            before = tmp / "before"
            before.mkdir()
            arch = subprocess.run(["git", "-C", str(REPO), "archive", args.before, "creator_nb"],
                                  capture_output=True, check=True).stdout
            subprocess.run(["tar", "-x", "-C", str(before)], input=arch, check=True)
            roots.insert(0, ("before", before))
            print(f"before: git archive {args.before} in {before}; after: {REPO}")
        else:
            print(f"after: {REPO} (no 'before' column)")
        setup = make_inputs(tmp)
        trace = "tracemalloc " if args.tracemalloc else ""
        print(f"{'case':<17} {'':<6} {'time':>9} {trace}{'RSS growth':>10} {'max RSS':>10}  outcome")
        t_all = time.perf_counter()
        for case in args.cases:
            for label, root in roots:
                r = run_case(root, case, setup, mem, args.timeout, args.tracemalloc)
                print(f"{case if label == roots[0][0] else '':<17} {label:<6} {fmt(r)}", flush=True)
        print(f"(all cases: {time.perf_counter() - t_all:.0f} s. RSS growth = the call's peak resident memory "
              "(VmHWM) minus the resident memory before it; max RSS = that peak, imports included)")
    t_ref, t_ours, _, rel = reference_union(args.timeout)
    print(f"reference: shapely.unary_union of the 200 circles {t_ref * 1e3:.0f} ms; from_strokes (whole "
          f"pipeline) {t_ours:.2f} s; union area difference {100 * rel:.2f} %")


if __name__ == "__main__":
    main()
