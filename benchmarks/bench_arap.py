"""Benchmark (prints figures, asserts nothing): ARAP on the Armadillo over a 30-frame drag, and the planners.

1. ``precompute`` (CHOLMOD where scikit-sparse is installed, and SciPy's SuperLU) against
   ``igl.arap_precomputation`` on the same mesh and handles.
2. A 30-frame drag of the Armadillo's right hand (its feet held), solved frame after frame
   as the app's live drag and keyframe playback do: each frame starts from the secant
   prediction of the last two results (``creator_nb.algorithms.deform.arap.extrapolate``; the
   first frames from the last result). On every frame, from that same start:
   ``igl.arap_solve`` with its default 10 iterations (spokes energy), and
   ``creator_nb.algorithms.deform.arap.solve`` at its default tolerance (Anderson-accelerated;
   ``--plain`` adds plain local/global). The converged energy E* of each frame comes from
   a long solve; printed per frame: the time our solve takes to come within 1e-3 of E*
   (relative), as a multiple of igl's 10-iteration time (the target is <= 0.5x), the
   default solve's time, iterations and how far above E* it stopped, and where igl's 10
   iterations end. The same is measured from the previous frame's result as it is (no
   prediction) to show what the predictor contributes.
3. The offline planner's time for the paper's prompt, against ANIMA's ~60 s per prompt
   (GPT-4.1), and against ~1 s per ARAP deformation on the Armadillo.

Energies use the project's default spoke weights (cotangent weights with the negative ones
clamped, never below zero); ``--weights cotan`` uses libigl's, whose energy goes below zero
on the Armadillo, so "1e-3 of E*" is then measured against |E*|. igl minimises the cotan
energy either way; its energies below are measured with ours. Times are wall clock
(``time.perf_counter``) and CPU time of this process (``time.process_time``; libigl may
use two threads where we use one); the machine and its load are printed, and on a shared
machine single runs vary by up to 2x.

Run::

    python benchmarks/bench_arap.py                  # needs ../shared/data/meshes/armadillo.obj
    python benchmarks/bench_arap.py --frames 30 --mesh path/to/mesh.obj
    python benchmarks/bench_arap.py --backend superlu --no-planner   # what a machine without scikit-sparse gets
    python benchmarks/bench_arap.py --star-iter 40 --no-planner      # quicker, E* less exact
"""
from __future__ import annotations

import os

# ours runs on one thread (CHOLMOD's and numpy's BLAS included); set before numpy loads
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from creator_nb.algorithms.deform import arap  # noqa: E402
from creator_nb.io.meshes import load_mesh  # noqa: E402

SHARED = Path(os.environ.get("CREATOR_NB_SHARED_DATA") or REPO / ".." / "shared" / "data")
GAP = 1e-3


def timed(fn):
    """(wall seconds, CPU seconds of this process, result) of ``fn()``."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - t0, time.process_time() - c0, out


def rel(E, E_star) -> str:
    return f"{(E - E_star) / abs(E_star):+.2e}"


def machine() -> str:
    try:
        load = os.getloadavg()
    except OSError:
        load = (float("nan"),) * 3
    return (f"{platform.node()} {platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}, "
            f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}, "
            f"load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


def handles(V):
    y = V[:, 1]
    feet = np.flatnonzero(y < y.min() + 0.05 * np.ptp(y))
    hand = np.flatnonzero(V[:, 0] > V[:, 0].max() - 0.04 * np.ptp(V[:, 0]))
    return feet, hand


def local_step(data, V, b, H, feet, repeats: int = 10) -> None:
    """CPU time of one local step on a mid-drag state: igl.fit_rotations (double, single) and ours."""
    import igl
    from creator_nb.algorithms.deform.rotation_fit import closest_rotations
    bc = V[b].copy()
    bc[len(feet):] += 0.5 * np.array([0.0, 0.35 * H, 0.10 * H])
    U0 = arap.solve(data, bc, tol=-1.0, max_iter=6)          # two consecutive iterates of a solve
    _, info = arap.solve(data, bc, initial=U0, tol=-1.0, max_iter=1, return_info=True)
    R_prev, (_, S) = info.rotations, arap.rotations(data, U0)
    n = data.n
    A = np.ascontiguousarray(S.reshape(3, n, 3).transpose(0, 2, 1))
    Q0 = np.ascontiguousarray(R_prev.reshape(3, n, 3).transpose(0, 2, 1))

    def cpu(fn):
        fn()
        c0 = time.process_time()
        for _ in range(repeats):
            fn()
        return 1000 * (time.process_time() - c0) / repeats

    exact = closest_rotations(A, Q0)
    one = closest_rotations(A, Q0, max_steps=1, exact=False)
    ref = np.ascontiguousarray(arap.rotations(data, U0)[0].reshape(3, n, 3).transpose(0, 2, 1))
    print(f"   local step, {n:,} rotations, CPU ms (mean of {repeats}): igl.fit_rotations double "
          f"{cpu(lambda: igl.fit_rotations(S, False)):.1f}, single {cpu(lambda: igl.fit_rotations(S, True)):.1f}; "
          f"Newton from the last iteration's rotations: converged {cpu(lambda: closest_rotations(A, Q0)):.1f} "
          f"(max difference to libigl's {np.abs(exact - ref).max():.1e}), one step "
          f"{cpu(lambda: closest_rotations(A, Q0, max_steps=1, exact=False)):.1f} (max difference "
          f"{np.abs(one - ref).max():.1e})")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mesh", default=str(SHARED / "meshes" / "armadillo.obj"))
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--plain", action="store_true", help="also plain local/global (no acceleration)")
    ap.add_argument("--weights", default="clamped", choices=arap.WEIGHTS,
                    help="spoke weights (clamped: the project's default; cotan: the energy libigl minimises)")
    ap.add_argument("--star-iter", type=int, default=80, help="further Anderson iterations giving E*")
    ap.add_argument("--trace-iter", type=int, default=60, help="iteration cap when timing the way to E*")
    ap.add_argument("--backend", default="auto", choices=("auto", "cholmod", "superlu"),
                    help="factorisation used by the drag (auto: CHOLMOD where installed)")
    ap.add_argument("--no-planner", action="store_true", help="skip the planner timing")
    args = ap.parse_args(argv)
    import igl
    print("machine:", machine())
    print(f"libigl {igl.__version__ if hasattr(igl, '__version__') else '?'}, CHOLMOD "
          f"{'available' if arap.cholmod_available() else 'not installed'}")
    path = Path(args.mesh)
    if not path.exists():
        print(f"no mesh at {path}: nothing to measure (the shared data sits beside the checkout)")
        return
    m = load_mesh(path)
    V, F = m.V, m.F
    feet, hand = handles(V)
    b = np.concatenate([feet, hand])
    H = float(np.ptp(V[:, 1]))
    print(f"mesh {path.name}: {len(V):,} vertices, {len(F):,} triangles; {len(feet)} foot + {len(hand)} hand "
          f"handle vertices")

    # 1. precompute
    print("\n1. precompute (s)")
    t0 = time.perf_counter()
    d_igl = igl.ARAPData()
    d_igl.energy = igl.ARAP_ENERGY_TYPE_SPOKES
    d_igl.max_iter = 10
    igl.arap_precomputation(V, F, 3, b, d_igl)
    t_igl_pre = time.perf_counter() - t0
    backends = ["superlu"] + (["cholmod"] if arap.cholmod_available() else [])
    datas = {}
    for be in backends:
        t0 = time.perf_counter()
        datas[be] = arap.precompute(V, F, b, backend=be, weights=args.weights)
        print(f"   creator_nb precompute ({be:8s}) {time.perf_counter() - t0:7.2f}")
    print(f"   igl.arap_precomputation          {t_igl_pre:7.2f}")
    data = datas[backends[-1] if args.backend == "auto" else args.backend]
    print(f"   (the drag below uses {data.backend} and {args.weights} weights; energies are measured with them)")

    # 1b. the local step alone: libigl's SVDs against Newton on SO(3) from the last iteration's rotations
    local_step(data, V, b, H, feet)

    # 2. the drag
    accs = ("anderson", None) if args.plain else ("anderson",)
    print(f"\n2. {args.frames}-frame drag of the right hand (up 0.35 H, forward 0.10 H), each frame from the "
          "secant prediction of the last two results; igl and ours start from the same start")
    history, rows = [(V[b].copy(), V)], []       # the rest shape solves the handles at rest (as the app counts it)
    U_prev, R_prev = V.copy(), None       # ours also warm starts its first local step from the last rotations
    for f in range(args.frames):
        s = (f + 1) / args.frames
        bc = V[b].copy()
        bc[len(feet):] += s * np.array([0.0, 0.35 * H, 0.10 * H])
        starts = {"previous": U_prev}
        if len(history) == 2:
            (bc0, U0), (bc1, U1) = history
            starts["predicted"] = arap.extrapolate(U0, U1, bc0, bc1, bc)
        row = {"frame": f}
        # our default solve from the predicted start: its result carries the drag on
        main_start = starts.get("predicted", U_prev)
        results = {}
        for kind, start in starts.items():
            t_igl, c_igl, U_igl = timed(lambda: igl.arap_solve(bc, d_igl, start.copy()))
            row[f"{kind}_igl"] = (t_igl, c_igl, arap.energy(data, U_igl))
            for acc in accs:
                t, c, (U, info) = timed(lambda: arap.solve(data, bc, initial=start, accelerate=acc, return_info=True,
                                                           initial_rotations=R_prev))
                row[f"{kind}_{acc}"] = (t, c, info.iterations, info.energies[-1])
                results[(kind, acc)] = U, info.rotations
        U_main, R_main = results[("predicted" if "predicted" in starts else "previous", "anderson")]
        # E*: a long solve from our result
        _, inf = arap.solve(data, bc, initial=U_main, tol=-1.0, max_iter=args.star_iter, return_info=True)
        E_star = min(inf.energies[-1], min(v[-1] for k, v in row.items() if k.endswith(("anderson", "None"))))
        row["E_star"] = E_star
        gap = GAP * abs(E_star)
        for kind, start in starts.items():
            for acc in accs:
                trace = []
                t0, c0 = time.perf_counter(), time.process_time()

                def cb(it, E, trace=trace, t0=t0, c0=c0):
                    trace.append((time.perf_counter() - t0, time.process_time() - c0, E))
                    return E - E_star <= gap

                arap.solve(data, bc, initial=start, tol=-1.0, max_iter=args.trace_iter, callback=cb, accelerate=acc,
                           initial_rotations=R_prev)
                hit = next(((t, c, k) for k, (t, c, E) in enumerate(trace) if E - E_star <= gap), None)
                row[f"{kind}_{acc}_reach"] = hit
        rows.append(row)
        history = (history + [(bc, U_main)])[-2:]
        U_prev, R_prev = U_main, R_main
        for kind in starts:
            ti, ci, Ei = row[f"{kind}_igl"]
            parts = [f"frame {f:2d} {kind:9s}: igl 10 it {ti:5.2f} s (cpu {ci:5.2f}) ends {rel(Ei, E_star)}"]
            for acc in accs:
                t, c, its, E = row[f"{kind}_{acc}"]
                hit = row[f"{kind}_{acc}_reach"]
                reach = ("1e-3 not reached" if hit is None else
                         f"1e-3 of E* in {hit[0]:.3f} s = {hit[0] / ti:.2f}x igl (cpu {hit[1] / ci:.2f}x, {hit[2]} it)")
                parts.append(f"{acc or 'plain'}: {reach}; default tol {t:.3f} s {its} it, stops {rel(E, E_star)}")
            print("   " + " | ".join(parts))
    print(f"\n   E* from {args.star_iter} further Anderson iterations after our result; 'ends/stops +x' = (E - E*) / |E*|")
    for kind in ("predicted", "previous"):
        done = [r for r in rows if f"{kind}_igl" in r]
        if not done:
            continue
        ti = np.array([r[f"{kind}_igl"][0] for r in done])
        ci = np.array([r[f"{kind}_igl"][1] for r in done])
        print(f"   from the {kind} start ({len(done)} frames): igl 10 it {np.median(ti):.3f} s/frame median")
        for acc in accs:
            hits = [r[f"{kind}_{acc}_reach"] for r in done]
            ok = [h is not None for h in hits]
            ratio = np.array([h[0] / t if h is not None else np.inf for h, t in zip(hits, ti)])
            cratio = np.array([h[1] / c if h is not None else np.inf for h, c in zip(hits, ci)])
            t_def = np.array([r[f"{kind}_{acc}"][0] for r in done])
            stops = np.array([(r[f"{kind}_{acc}"][3] - r["E_star"]) / abs(r["E_star"]) for r in done])
            print(f"     {acc or 'plain':8s}: within 1e-3 of E* on {sum(ok)}/{len(done)} frames; time to it / igl's "
                  f"10 it: median {np.median(ratio):.2f}x, worst {np.max(ratio):.2f}x, frames <= 0.5x: "
                  f"{int(np.sum(ratio <= 0.5))}/{len(done)} (cpu median {np.median(cratio):.2f}x, worst "
                  f"{np.max(cratio):.2f}x); default tolerance: {np.median(t_def):.3f} s/frame median "
                  f"({1 / np.median(t_def):.1f} updates/s), stops {100 * np.median(stops):.3f} % above E* "
                  f"median, {100 * np.max(stops):.3f} % worst")

    # 3. the planners
    if args.no_planner:
        print("machine (end):", machine())
        return
    from creator_nb.pipelines.anima.examples import label_person, person_model
    from creator_nb.pipelines.anima.planner import plan_animation
    person = person_model(2000)
    label_person(person)
    prompt = "make the model's hands clap while having his left leg move forward and right leg move backwards."
    times = []
    for _ in range(20):
        t0 = time.perf_counter()
        plan_animation(person, prompt, "offline")
        times.append(time.perf_counter() - t0)
    print(f"\n3. offline planner, the paper's clap prompt: {1000 * statistics.median(times):.2f} ms median of 20 "
          f"(ANIMA with GPT-4.1: ~60 s per prompt, {60 / statistics.median(times):,.0f}x longer)")
    t_ours = statistics.median(r[f"{'predicted' if 'predicted_igl' in r else 'previous'}_anderson"][0] for r in rows)
    t_igl = statistics.median(r[f"{'predicted' if 'predicted_igl' in r else 'previous'}_igl"][0] for r in rows)
    print(f"   ARAP per drag frame on the Armadillo: ours (default tolerance) {t_ours:.2f} s, igl 10 it "
          f"{t_igl:.2f} s (ANIMA: ~1 s per deformation, libigl)")
    print("machine (end):", machine())


if __name__ == "__main__":
    main()
