"""Benchmark (prints figures, asserts nothing): the modeling pipeline, step by step.

For outlines that give ~3k, ~10k and ~50k-vertex models (the built-in bear and
star drawings, :func:`creator_nb.from_strokes` with ``target_vertices``) it prints

1. the median over ``--repeats`` runs of each step's time from
   ``model.meta['timings']`` (contour, triangulate, inflate, smooth, texture), the
   wall-clock total of ``from_strokes``, the model's vertex and triangle counts and
   the bytes the browser has to receive for it (float32 positions, normals, UVs,
   uint32 indices and the RGBA texture, as :mod:`creator_nb.widgets.view.viewport` sends them);
2. naive references, run in the same process on the same inputs:

   (a) the contour union (:func:`~creator_nb.algorithms.sketch.contour.boolean_loops`, and the
       whole :func:`~creator_nb.algorithms.sketch.contour.union_strokes` with its stroke
       clean-up) against ``shapely.unary_union`` of the same cleaned stroke polygons,
       with the relative area difference as a correctness check;
   (b) :func:`~creator_nb.algorithms.sketch.inflate.boundary_distance` (libigl's AABB
       ``point_mesh_squared_distance`` on 2-D segments) against brute force over every
       boundary segment (numpy, chunked), with the largest difference;
   (c) :func:`~creator_nb.algorithms.sketch.smooth.hc_smooth` against plain umbrella smoothing
       (:func:`~creator_nb.algorithms.sketch.smooth.uniform_laplacian_smooth`, and libigl's
       ``per_vertex_attribute_smoothing`` iterated with the outline held), as time and the
       volume lost against the unsmoothed inflated mesh;
   (d) the local-radius circular height
       (:func:`~creator_nb.algorithms.sketch.inflate.height_field`, ``mode='circular'``)
       against a loop-free brute force that forms every (vertex, ball) distance;
3. the peak kernel memory of building the largest model, measured in a fresh
   subprocess as ``ru_maxrss`` after building minus ``ru_maxrss`` after the imports,
   against the 1 GB target.

The intermediate arrays for the references are made with the public algorithm
functions on the intermediates :mod:`creator_nb.pipelines.sketch.modeling` records (see ``front_stages``).
Times are medians of wall-clock ``time.perf_counter`` figures; on a shared machine
single runs vary by up to 2x, so read differences below that as noise.

Run::

    python benchmarks/bench_modeling.py                         # 3k, 10k, 50k; bear and star
    python benchmarks/bench_modeling.py --sizes 10000 --repeats 7 --shapes bear
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

import creator_nb  # noqa: E402
from creator_nb.algorithms.sketch import contour as _contour  # noqa: E402
from creator_nb.algorithms.sketch.inflate import boundary_distance, height_field  # noqa: E402
from creator_nb.algorithms.mesh.normals import signed_volume  # noqa: E402
from creator_nb.algorithms.sketch.smooth import hc_smooth, uniform_laplacian_smooth  # noqa: E402
from creator_nb.algorithms.sketch.winding import signed_area  # noqa: E402
from creator_nb.pipelines.sketch.examples import example_strokes  # noqa: E402
from creator_nb.pipelines.sketch.modeling import STEPS  # noqa: E402

#: Columns of the per-step table, in order (the smoke test checks them).
STEP_COLUMNS = ("shape", "target", "n_V", "n_F") + STEPS + ("total_ms", "send_MB")
#: Columns of the reference table.
REF_COLUMNS = ("shape", "n_V", "check", "method", "ms", "x_ours", "error")

SIZES = (3000, 10000, 50000)
SHAPES = ("bear", "star")
MEMORY_TARGET_MB = 1024.0


# -- machine ------------------------------------------------------------------
def machine_info() -> list[str]:
    """Lines describing the machine and library versions.

    Returns
    -------
    list of str
    """
    import scipy
    import triangle  # noqa: F401
    lines = [f"platform: {platform.platform()}  python {platform.python_version()}",
             f"cpus: {os.cpu_count()} (os.cpu_count)  processor: {platform.processor() or platform.machine()}"]
    try:
        la = os.getloadavg()
        lines.append(f"load average (1/5/15 min): {la[0]:.2f} {la[1]:.2f} {la[2]:.2f}")
    except OSError:
        pass
    vers = [f"numpy {np.__version__}", f"scipy {scipy.__version__}", f"creator_nb {creator_nb.__version__}"]
    for mod in ("igl", "shapely", "triangle"):
        try:
            m = __import__(mod)
            v = getattr(m, "__version__", None)
            if v is None:
                from importlib.metadata import version
                v = version({"igl": "libigl"}.get(mod, mod))
            vers.append(f"{mod} {v}")
        except Exception:  # noqa: BLE001 - optional
            vers.append(f"{mod} (not installed)")
    lines.append("versions: " + ", ".join(vers))
    try:
        from threadpoolctl import threadpool_info
        pools = [f"{p.get('internal_api')}:{p.get('num_threads')}" for p in threadpool_info()]
        lines.append("threadpools: " + (", ".join(pools) or "none"))
    except ImportError:
        lines.append("threadpools: threadpoolctl not installed (BLAS threads unknown)")
    return lines


# -- helpers ------------------------------------------------------------------
def _timeit(fn, repeats: int):
    """Median seconds of ``fn()`` over ``repeats`` calls, and the last result."""
    times, out = [], None
    for _ in range(max(1, repeats)):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def pen_strokes(name: str) -> list[np.ndarray]:
    """The pen strokes (outline) of a built-in example drawing."""
    return [s.points for s in example_strokes(name) if s.tool == "pen"]


def front_stages(loops, target_vertices: int):
    """The pipeline's intermediates (``stages`` of :func:`creator_nb.model_from_loops`).

    Returns
    -------
    dict
        ``V2`` etc. as documented there, plus ``C``, ``R`` (the medial balls)
        and, for the steps measured here, ``V2``/``D`` after chord splitting.
    """
    st = {}
    creator_nb.model_from_loops(loops, target_vertices=target_vertices, stages=st)
    C, R = st["balls"]
    return dict(st, V2=st["V2s"], is_b=st["is_bs"], C=C, R=R)


def brute_boundary_distance(Q, V, E, chunk: int = 1 << 22) -> np.ndarray:
    """Distance from each point to the nearest of all segments (chunked numpy, O(q * b)).

    Parameters
    ----------
    Q : (q, 2) float array
    V : (n, 2) float array
    E : (b, 2) int array

    Returns
    -------
    (q,) float array
    """
    a = V[E[:, 0]]
    d = V[E[:, 1]] - a
    dd = np.maximum((d * d).sum(axis=1), 1e-300)
    out = np.empty(len(Q))
    step = max(1, chunk // len(E))
    for s in range(0, len(Q), step):
        w = Q[s:s + step, None, :] - a[None]
        t = np.clip((w * d[None]).sum(-1) / dd, 0.0, 1.0)
        r = w - t[..., None] * d[None]
        out[s:s + step] = np.sqrt((r * r).sum(-1).min(axis=1))
    return out


def brute_circular_height(V, D, C, R, chunk: int = 1 << 22) -> np.ndarray:
    """Union-of-balls height, every (vertex, ball) pair formed directly (O(n * c)).

    Parameters
    ----------
    V : (n, 2) float array
    D : (n,) float array
        Distance to the outline (each vertex's own inscribed disc).
    C : (c, 2) float array
    R : (c,) float array

    Returns
    -------
    (n,) float array
    """
    h2 = np.maximum(D, 0.0) ** 2
    step = max(1, chunk // max(len(C), 1))
    for s in range(0, len(V), step):
        diff = V[s:s + step, None, :] - C[None]
        val = R[None] ** 2 - (diff * diff).sum(-1)
        h2[s:s + step] = np.maximum(h2[s:s + step], val.max(axis=1))
    return np.sqrt(np.maximum(h2, 0.0))


def igl_umbrella_smooth(X, G, iterations: int, fixed) -> np.ndarray:
    """libigl's uniform averaging (``per_vertex_attribute_smoothing``), outline held."""
    import igl
    P = np.ascontiguousarray(X, dtype=float)
    G = np.ascontiguousarray(G, dtype=np.int64)
    for _ in range(iterations):
        Q = igl.per_vertex_attribute_smoothing(P, G)
        Q[fixed] = P[fixed]
        P = Q
    return P


def send_bytes(model) -> int:
    """Bytes the viewport sends for a model: float32 V, normals, UV; uint32 F; RGBA texture."""
    n, m = len(model.V), len(model.F)
    return n * 3 * 4 * 2 + n * 2 * 4 + m * 3 * 4 + int(np.asarray(model.texture).nbytes)


# -- the runs ------------------------------------------------------------------
def bench_steps(shape: str, target: int, repeats: int):
    """Median per-step times of ``from_strokes`` on an example drawing.

    Returns
    -------
    row : dict
        Keys :data:`STEP_COLUMNS` (times in ms).
    model : creator_nb.Model
        The last model built.
    """
    strokes = example_strokes(shape)
    per = {s: [] for s in STEPS}
    totals = []
    model = None
    for _ in range(max(1, repeats)):
        t = time.perf_counter()
        model = creator_nb.from_strokes(strokes, target_vertices=target)
        totals.append(time.perf_counter() - t)
        for s in STEPS:
            per[s].append(model.meta["timings"].get(s, 0.0))
    row = {"shape": shape, "target": target, "n_V": len(model.V), "n_F": len(model.F)}
    row.update({s: 1000 * statistics.median(per[s]) for s in STEPS})
    row["total_ms"] = 1000 * statistics.median(totals)
    row["send_MB"] = send_bytes(model) / 1e6
    return row, model


def bench_references(shape: str, target: int, repeats: int, n_vertices: int) -> list[dict]:
    """Our algorithms against naive references on one drawing and size.

    Returns
    -------
    list of dict
        Keys :data:`REF_COLUMNS`; ``x_ours`` is the reference's time over ours
        (above 1: ours is faster), ``error`` a correctness figure.
    """
    import shapely
    from shapely.geometry import Polygon

    rows = []

    def add(check, method, sec, ours_sec, error):
        rows.append({"shape": shape, "n_V": n_vertices, "check": check, "method": method,
                     "ms": 1000 * sec, "x_ours": (sec / ours_sec) if ours_sec else float("nan"),
                     "error": error})

    pen = pen_strokes(shape)
    spacing = creator_nb.pipelines.sketch.modeling.contour_spacing(pen, target)
    # (a) contour union
    t_us, res = _timeit(lambda: _contour.union_strokes(pen, spacing=spacing), repeats)
    polys = res.polygons
    t_bl, (loops, _) = _timeit(lambda: _contour.boolean_loops(polys), repeats)
    ours_area = sum(signed_area(L) for L in loops)
    t_sh, geom = _timeit(lambda: shapely.unary_union([Polygon(P) for P in polys]), repeats)
    rel = abs(ours_area - geom.area) / geom.area
    add("a contour", "union_strokes (clean-up+union)", t_us, t_bl, "")
    add("a contour", "boolean_loops (union only)", t_bl, t_bl, f"area {ours_area:.0f} px2")
    add("a contour", "shapely.unary_union", t_sh, t_bl, f"rel. area diff {rel:.1e}")

    st = front_stages(res.outer, target)
    V2, Eb = st["V2"], st["Eb"]
    # (b) boundary distance
    t_bd, D = _timeit(lambda: boundary_distance(V2, V2, Eb), repeats)
    t_bf, Dbf = _timeit(lambda: brute_boundary_distance(V2, V2, Eb), repeats)
    add("b distance", f"boundary_distance = igl AABB ({len(V2)} pts, {len(Eb)} segs)", t_bd, t_bd, "")
    add("b distance", "brute force, all segments", t_bf, t_bd, f"max |diff| {np.abs(D - Dbf).max():.1e} px")

    # (c) smoothing: volume of the closed mesh before and after
    X, G, fixed = st["X"], st["G"], st["fixed"]
    vol0 = abs(signed_volume(X, G))
    it = 6  # the pipeline's default smooth_iterations

    def shrink(Y):
        return f"volume {100 * (abs(signed_volume(Y, G)) / vol0 - 1):+.2f}%"
    t_hc, Yhc = _timeit(lambda: hc_smooth(X, G, iterations=it, fixed=fixed), repeats)
    t_um, Yum = _timeit(lambda: uniform_laplacian_smooth(X, G, iterations=it, lam=0.5, fixed=fixed), repeats)
    t_igs, Yig = _timeit(lambda: igl_umbrella_smooth(X, G, it, fixed), repeats)
    add("c smooth", f"hc_smooth, {it} it.", t_hc, t_hc, shrink(Yhc))
    add("c smooth", f"uniform_laplacian_smooth lam=.5, {it} it.", t_um, t_hc, shrink(Yum))
    add("c smooth", f"igl per_vertex_attribute_smoothing, {it} it.", t_igs, t_hc, shrink(Yig))

    # (d) circular height with local radius
    C, R, Dm = st["C"], st["R"], st["D"]
    t_h, h = _timeit(lambda: height_field(V2, Dm, "circular", C, R), repeats)
    t_hb, hb = _timeit(lambda: brute_circular_height(V2, Dm, C, R), repeats)
    add("d height", f"height_field circular ({len(V2)} pts, {len(C)} balls)", t_h, t_h, "")
    add("d height", "brute force (n x balls distances)", t_hb, t_h,
        f"max |diff| {np.abs(h - hb).max():.1e} px")
    return rows


_MEMORY_CODE = r"""
import json, resource, sys
sys.path.insert(0, {repo!r})

def hwm_kb():  # this process's own peak RSS (Linux; not inherited across exec)
    try:
        with open('/proc/self/status') as f:
            return int(next(l for l in f if l.startswith('VmHWM')).split()[1])
    except (OSError, StopIteration):
        return -1

import numpy, scipy, triangle, igl
import creator_nb
from creator_nb.pipelines.sketch.examples import example_strokes
creator_nb.from_strokes(example_strokes('star'), target_vertices=300)   # lazy imports, tiny model
base, base_hwm = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, hwm_kb()
m = creator_nb.from_strokes(example_strokes({shape!r}), target_vertices={target})
peak, peak_hwm = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, hwm_kb()
print(json.dumps({{"base_kb": base, "peak_kb": peak, "base_hwm_kb": base_hwm,
                  "peak_hwm_kb": peak_hwm, "n_V": len(m.V)}}))
"""


def bench_memory(shape: str, target: int) -> dict:
    """Peak kernel memory of one ``from_strokes`` call, in a fresh subprocess.

    ``ru_maxrss`` on Linux keeps the high-water mark of the process that
    called ``exec`` (here: this benchmark, which may be bigger than the child by
    then), so :func:`run` measures memory first, and the child also reports its
    own ``VmHWM`` from ``/proc/self/status`` as a cross-check.

    Returns
    -------
    dict
        ``base_MB`` (``ru_maxrss`` after imports and a tiny warm-up model),
        ``peak_MB``, ``extra_MB`` (their difference), the same from ``VmHWM``
        (``hwm_extra_MB``, -1 where unavailable), ``n_V``.
    """
    code = _MEMORY_CODE.format(repo=str(REPO), shape=shape, target=int(target))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    d = json.loads(out.stdout.strip().splitlines()[-1])
    kb = 1024.0  # ru_maxrss is in KiB on Linux
    hwm = (d["peak_hwm_kb"] - d["base_hwm_kb"]) / kb if d["base_hwm_kb"] >= 0 else -1.0
    return {"shape": shape, "target": target, "n_V": d["n_V"], "base_MB": d["base_kb"] / kb,
            "peak_MB": d["peak_kb"] / kb, "extra_MB": (d["peak_kb"] - d["base_kb"]) / kb,
            "hwm_extra_MB": hwm}


# -- output ---------------------------------------------------------------------
def format_table(rows, columns) -> str:
    """A plain-text table (right-aligned numbers)."""
    def cell(v):
        if isinstance(v, float):
            return f"{v:.3g}" if abs(v) < 10 else f"{v:.0f}" if abs(v) >= 100 else f"{v:.1f}"
        return str(v)
    cells = [[cell(r[c]) for c in columns] for r in rows]
    width = [max([len(c)] + [len(row[i]) for row in cells]) for i, c in enumerate(columns)]
    num = [all(isinstance(r[c], (int, float)) for r in rows) for c in columns]
    fmt = lambda vals: "  ".join(v.rjust(w) if n else v.ljust(w) for v, w, n in zip(vals, width, num))  # noqa: E731
    lines = [fmt(list(columns)), "  ".join("-" * w for w in width)]
    lines += [fmt(row) for row in cells]
    return "\n".join(lines)


def run(sizes=SIZES, shapes=SHAPES, repeats: int = 3, references: bool = True, memory: bool = True,
        progress: bool = True, out=None) -> dict:
    """Run the benchmark and print its tables.

    Parameters
    ----------
    sizes : sequence of int
        ``target_vertices`` values.
    shapes : sequence of str
        Example drawings (see :func:`creator_nb.pipelines.sketch.examples.example_strokes`).
    repeats : int
        Runs per figure (medians are printed).
    references : bool
        Also run the naive references.
    memory : bool
        Also measure peak memory for the largest size, in a subprocess.
    progress : bool
        Show a tqdm progress bar (on stderr).
    out : file, optional
        Where to print (default ``sys.stdout``).

    Returns
    -------
    dict
        ``steps``, ``references``, ``memory``: lists of row dicts.
    """
    out = out or sys.stdout
    say = lambda s="": print(s, file=out, flush=True)  # noqa: E731
    cmd = "python benchmarks/bench_modeling.py " + " ".join(
        [f"--sizes {','.join(map(str, sizes))}", f"--shapes {','.join(shapes)}", f"--repeats {repeats}"]
        + ([] if references else ["--no-references"]) + ([] if memory else ["--no-memory"]))
    say("# creator_nb modeling benchmark")
    say(f"command: {cmd}")
    for line in machine_info():
        say(line)
    jobs = [(s, n) for n in sizes for s in shapes]
    bar = None
    if progress:
        try:
            from tqdm.auto import tqdm
            bar = tqdm(total=len(jobs) * (2 if references else 1) + (len(shapes) if memory else 0),
                       desc="bench", file=sys.stderr, leave=False)
        except ImportError:
            bar = None
    step_rows, ref_rows, mem_rows = [], [], []
    if memory:  # first, while this process is still small (see bench_memory)
        for shape in shapes:
            mem_rows.append(bench_memory(shape, max(sizes)))
            if bar:
                bar.update()
    for shape, n in jobs:
        row, model = bench_steps(shape, n, repeats)
        step_rows.append(row)
        if bar:
            bar.update()
        if references:
            ref_rows += bench_references(shape, n, repeats, len(model.V))
            if bar:
                bar.update()
    if bar:
        bar.close()
    say()
    say(f"## from_strokes, per step: median of {repeats} run(s), ms "
        "(send_MB: float32 V+normals+UV, uint32 F, RGBA texture)")
    say(format_table(step_rows, STEP_COLUMNS))
    if ref_rows:
        say()
        say(f"## naive references on the same inputs: median of {repeats} run(s); "
            "x_ours = reference time / our time")
        say(format_table(ref_rows, REF_COLUMNS))
    if mem_rows:
        say()
        say(f"## peak memory of one from_strokes call (fresh subprocess): ru_maxrss after it minus "
            f"after the imports (hwm_extra_MB: the same from /proc VmHWM); target {MEMORY_TARGET_MB:.0f} MB")
        for r in mem_rows:
            worst = max(r["extra_MB"], r["hwm_extra_MB"])
            r["within_1GB"] = "yes" if worst <= MEMORY_TARGET_MB else "NO"
        say(format_table(mem_rows, ("shape", "target", "n_V", "base_MB", "peak_MB", "extra_MB",
                                    "hwm_extra_MB", "within_1GB")))
    return {"steps": step_rows, "references": ref_rows, "memory": mem_rows}


def main(argv=None) -> int:
    """Command-line entry point."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sizes", default=",".join(map(str, SIZES)), help="target vertex counts, comma-separated")
    p.add_argument("--shapes", default=",".join(SHAPES), help="example drawings, comma-separated")
    p.add_argument("--repeats", type=int, default=3, help="runs per figure (median printed)")
    p.add_argument("--no-references", action="store_true", help="skip the naive references")
    p.add_argument("--no-memory", action="store_true", help="skip the memory subprocess")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = p.parse_args(argv)
    run(sizes=[int(s) for s in a.sizes.split(",") if s], shapes=[s for s in a.shapes.split(",") if s],
        repeats=a.repeats, references=not a.no_references, memory=not a.no_memory,
        progress=not a.no_progress)
    return 0


if __name__ == "__main__":
    sys.exit(main())
