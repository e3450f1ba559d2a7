"""Benchmark (prints figures, asserts nothing): ARAP on the Armadillo over a 30-frame drag, and the planners.

1. ``precompute`` (CHOLMOD where scikit-sparse is installed, and SciPy's SuperLU) against
   ``igl.arap_precomputation`` on the same mesh and handles.
2. A 30-frame drag of the Armadillo's right hand (its feet held): every frame, all solvers
   start from the previous frame's result (that of the default, Anderson-accelerated
   solve): ``igl.arap_solve`` (spokes energy, its default 10 iterations) and
   ``creator_nb.algorithms.arap.solve`` at its default relative tolerance, plain
   local/global (``accelerate=None``) and Anderson-accelerated (Peng et al. 2018, the
   default). Per frame: times, iterations and the energies reached (all measured with
   :func:`creator_nb.algorithms.arap.energy`).
3. On ``--sampled`` frames only (E* is expensive): the converged energy E*, the lower of
   ``--star-iter`` plain iterations and a third as many Anderson ones (both printed, they
   agree), and the time and iterations each solver (plain, Anderson, libigl one iteration
   per call) takes from the frame's start to come within 1e-3 of E* (relative to |E*|),
   and to 99.9 % of the way from the start's energy to E* (the gentler measure when E*
   is near zero: libigl's cotangent weights make it negative on the Armadillo), as a
   multiple of igl's 10-iteration time on that frame; and where igl's 10 iterations
   end. The drag uses libigl's cotangent weights by default so both minimise the same
   energy (``--weights clamped`` for ours).
4. The offline planner's time for the paper's prompt, against ANIMA's ~60 s per prompt
   (GPT-4.1), and against ~1 s per ARAP deformation on the Armadillo.

Times are wall-clock ``time.perf_counter``; the machine and its load are printed, and on a
shared machine single runs vary by up to 2x.

Run::

    python benchmarks/bench_arap.py                  # needs ../shared/data/meshes/armadillo.obj
    python benchmarks/bench_arap.py --frames 30 --sampled 3 --mesh path/to/mesh.obj
    python benchmarks/bench_arap.py --backend superlu --no-planner   # what a machine without scikit-sparse gets
    python benchmarks/bench_arap.py --sampled 0 --no-planner         # per-frame figures only (about a minute)
    python benchmarks/bench_arap.py --at 14 --no-planner             # E* on frame 14 only
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from creator_nb.algorithms import arap  # noqa: E402
from creator_nb.io.meshes import load_mesh  # noqa: E402

SHARED = Path(os.environ.get("CREATOR_NB_SHARED_DATA") or REPO / ".." / "shared" / "data")
GAP = 1e-3
ACC = ("anderson", None)


def within(trace, E_star, gap=None):
    """(time, iteration) of the first entry of ``trace`` within ``gap`` of E* (default GAP |E*|), else (nan, -1)."""
    gap = GAP * abs(E_star) if gap is None else gap
    return next(((t, k) for k, (t, E) in enumerate(trace) if (E - E_star) <= gap), (float("nan"), -1))


def machine() -> str:
    try:
        load = os.getloadavg()
    except OSError:
        load = (float("nan"),) * 3
    return (f"{platform.node()} {platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}, "
            f"load {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


def handles(V):
    y = V[:, 1]
    feet = np.flatnonzero(y < y.min() + 0.05 * np.ptp(y))
    hand = np.flatnonzero(V[:, 0] > V[:, 0].max() - 0.04 * np.ptp(V[:, 0]))
    return feet, hand


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mesh", default=str(SHARED / "meshes" / "armadillo.obj"))
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--sampled", type=int, default=3, help="how many frames (evenly spread) E* is computed on")
    ap.add_argument("--at", type=int, nargs="*", help="the frames E* is computed on (instead of --sampled)")
    ap.add_argument("--weights", default="cotan", choices=arap.WEIGHTS,
                    help="spoke weights (cotan: the same energy libigl minimises)")
    ap.add_argument("--star-iter", type=int, default=300, help="iterations of the long solve giving E*")
    ap.add_argument("--trace-iter", type=int, default=150, help="iteration cap when timing the way to E*")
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
    d_one = igl.ARAPData()
    d_one.energy = igl.ARAP_ENERGY_TYPE_SPOKES
    d_one.max_iter = 1
    igl.arap_precomputation(V, F, 3, b, d_one)
    backends = ["superlu"] + (["cholmod"] if arap.cholmod_available() else [])
    datas = {}
    for be in backends:
        t0 = time.perf_counter()
        datas[be] = arap.precompute(V, F, b, backend=be, weights=args.weights)
        print(f"   creator_nb precompute ({be:8s}) {time.perf_counter() - t0:7.2f}")
    print(f"   igl.arap_precomputation          {t_igl_pre:7.2f}")
    data = datas[backends[-1] if args.backend == "auto" else args.backend]
    print(f"   (the drag below uses {data.backend} and {args.weights} weights; energies are measured with them)")

    # 2. the drag
    print(f"\n2. {args.frames}-frame drag of the right hand (up {0.35:.2f} H, forward 0.10 H); every frame all solvers "
          "start from the previous frame's (Anderson) result")
    sampled = set(np.linspace(0, args.frames - 1, args.sampled).round().astype(int).tolist()) if args.sampled else set()
    sampled = set(args.at) if args.at is not None else sampled
    U_prev = V.copy()
    rows = []
    for f in range(args.frames):
        s = (f + 1) / args.frames
        bc = V[b].copy()
        bc[len(feet):] += s * np.array([0.0, 0.35 * H, 0.10 * H])
        t0 = time.perf_counter()
        U_igl = igl.arap_solve(bc, d_igl, U_prev.copy())
        t_igl = time.perf_counter() - t0
        row = {"frame": f, "t_igl": t_igl, "E_igl": arap.energy(data, U_igl)}
        out = {}
        for acc in ACC:
            t0 = time.perf_counter()
            U, info = arap.solve(data, bc, initial=U_prev, accelerate=acc, return_info=True)
            row[f"t_{acc}"], row[f"its_{acc}"], row[f"E_{acc}"] = time.perf_counter() - t0, info.iterations, info.energies[-1]
            out[acc] = U
        if f in sampled:
            # E*: the plain solver's long run, and Anderson's; the lower one
            _, inf = arap.solve(data, bc, initial=out["anderson"], tol=-1.0, max_iter=args.star_iter,
                                accelerate=None, return_info=True)
            _, inf_a = arap.solve(data, bc, initial=out["anderson"], tol=-1.0, max_iter=args.star_iter // 3,
                                  return_info=True)
            E_star = min(inf.energies[-1], inf_a.energies[-1])
            row.update(E_star=E_star, E_star_plain=inf.energies[-1], E_star_aa=inf_a.energies[-1])
            for acc in ACC:
                trace = []
                t_start = time.perf_counter()

                def cb(it, E, trace=trace, t_start=t_start):
                    trace.append((time.perf_counter() - t_start, E))
                    return (E - E_star) <= GAP * abs(E_star)

                # tol < 0: only the callback (E* reached) or the cap stops it
                arap.solve(data, bc, initial=U_prev, tol=-1.0, max_iter=args.trace_iter, callback=cb, accelerate=acc)
                row[f"reach_{acc}"] = within(trace, E_star)
                row["E_start"] = trace[0][1]
                row[f"dec_{acc}"] = within(trace, E_star, GAP * (row["E_start"] - E_star))
            # libigl, one iteration per call (ten calls of one equal one call of ten), timed without the energy
            itrace, Ui, t_acc = [(0.0, row["E_start"])], U_prev.copy(), 0.0
            for _ in range(args.trace_iter):
                t0 = time.perf_counter()
                Ui = igl.arap_solve(bc, d_one, Ui)
                t_acc += time.perf_counter() - t0
                Ei = arap.energy(data, Ui)
                itrace.append((t_acc, Ei))
                if (Ei - E_star) <= GAP * abs(E_star):
                    break
            row["reach_igl"] = within(itrace, E_star)
            row["dec_igl"] = within(itrace, E_star, GAP * (row["E_start"] - E_star))
        rows.append(row)
        U_prev = out["anderson"]
        print(f"   frame {f:2d}: igl 10 it {t_igl:5.2f} s E {row['E_igl']:.5g} | plain {row['its_None']:3d} it "
              f"{row['t_None']:5.2f} s E {row['E_None']:.5g} | anderson {row['its_anderson']:3d} it "
              f"{row['t_anderson']:5.2f} s E {row['E_anderson']:.5g}")
        if "E_star" in row:
            fmt = lambda tk: "not reached" if tk[1] < 0 else f"{tk[0]:.2f} s ({tk[1]} it)"
            print(f"      E* = {row['E_star']:.6g} (start {row['E_start']:.5g}; plain {args.star_iter} it "
                  f"{row['E_star_plain']:.6g}, anderson {args.star_iter // 3} it {row['E_star_aa']:.6g}); "
                  f"within 1e-3 of E*: plain {fmt(row['reach_None'])}, anderson {fmt(row['reach_anderson'])}, "
                  f"igl {fmt(row['reach_igl'])}; igl's 10 iterations end "
                  f"{100 * (row['E_igl'] / row['E_star'] - 1):+.2f} % above E*, anderson's default tolerance "
                  f"{100 * (row['E_anderson'] / row['E_star'] - 1):+.2f} %, plain's "
                  f"{100 * (row['E_None'] / row['E_star'] - 1):+.2f} %")
    ti = [r["t_igl"] for r in rows]
    print(f"\n   totals over {len(rows)} frames: igl 10 it {sum(ti):.1f} s ({statistics.median(ti):.2f} s/frame median)")
    for acc in ACC:
        to = [r[f"t_{acc}"] for r in rows]
        print(f"   {str(acc):8s} (default tol): {sum(to):.1f} s ({statistics.median(to):.2f} s/frame, "
              f"{statistics.median([r[f'its_{acc}'] for r in rows]):.0f} iterations median); "
              f"ratio to igl {sum(to) / sum(ti):.2f}")
    to = [r["t_anderson"] for r in rows]
    gaps = [r for r in rows if "E_star" in r]
    if gaps:
        print("\n3. time to within 1e-3 of E* over igl's 10-iteration time on the same frame, frames "
              + ", ".join(str(r["frame"]) for r in gaps) + " (target: <= 0.5x):")
        rows3 = [(f"{k}_{s}", f"{w} {'within 1e-3 of E*' if k == 'reach' else 'at 99.9 % of the decrease'}")
                 for k in ("reach", "dec") for s, w in (("anderson", "anderson"), ("None", "plain"), ("igl", "igl"))]
        for key, what in rows3:
            print(f"   {what:36s}: " + ", ".join(
                "not reached" if r[key][1] < 0 else f"{r[key][0] / r['t_igl']:.2f}x ({r[key][1]} it)" for r in gaps))
        print(f"   live updates per second in the kernel (anderson, default tolerance): {1.0 / statistics.median(to):.2f}; "
              f"the panel caps a drag event at 8 iterations")

    # 4. the planners
    if args.no_planner:
        print("machine (end):", machine())
        return
    from creator_nb.anima_examples import label_person, person_model
    from creator_nb.planner import plan_animation
    person = person_model(2000)
    label_person(person)
    prompt = "make the model's hands clap while having his left leg move forward and right leg move backwards."
    times = []
    for _ in range(20):
        t0 = time.perf_counter()
        plan_animation(person, prompt, "offline")
        times.append(time.perf_counter() - t0)
    print(f"\n4. offline planner, the paper's clap prompt: {1000 * statistics.median(times):.2f} ms median of 20 "
          f"(ANIMA with GPT-4.1: ~60 s per prompt, {60 / statistics.median(times):,.0f}x longer)")
    print(f"   ARAP per drag frame on the Armadillo: ours (anderson) {statistics.median(to):.2f} s, igl 10 it "
          f"{statistics.median(ti):.2f} s (ANIMA: ~1 s per deformation, libigl, no parallelism)")
    print("machine (end):", machine())


if __name__ == "__main__":
    main()
