"""Benchmark (prints figures, asserts nothing): ARAP on the Armadillo over a 30-frame drag, and the planners.

1. ``precompute`` (CHOLMOD where scikit-sparse is installed, and SciPy's SuperLU) against
   ``igl.arap_precomputation`` on the same mesh and handles.
2. A 30-frame drag of the Armadillo's right hand (its feet held): every frame starts
   from the previous frame's result; ``igl.arap_solve`` (spokes energy, its default
   10 iterations) and ``creator_nb.algorithms.arap.solve`` (warm started, default
   relative tolerance) both start from that same shape. Per frame: times and the
   energies reached (both measured with :func:`creator_nb.algorithms.arap.energy`).
3. On sampled frames: the converged energy E* (a long solve), and the time each solver
   (ours; libigl one iteration per call) takes from the same start to come within 1e-3 of
   E* (relative to |E*|) and to 99.9 % of the way from the start's energy to E*; and
   where igl's 10 iterations end. The drag uses libigl's cotangent weights by default so
   both minimise the same energy (``--weights clamped`` for ours).
4. The offline planner's time for the paper's prompt, against ANIMA's ~60 s per prompt
   (GPT-4.1), and against ~1 s per ARAP deformation on the Armadillo.

Times are wall-clock ``time.perf_counter``; the machine and its load are printed, and on a
shared machine single runs vary by up to 2x.

Run::

    python benchmarks/bench_arap.py                  # needs ../shared/data/meshes/armadillo.obj
    python benchmarks/bench_arap.py --frames 30 --sampled 3 --mesh path/to/mesh.obj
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
    ap.add_argument("--sampled", type=int, default=3, help="frames on which E* is computed")
    ap.add_argument("--weights", default="cotan", choices=arap.WEIGHTS,
                    help="spoke weights (cotan: the same energy libigl minimises)")
    ap.add_argument("--star-iter", type=int, default=300, help="iterations of the long solve giving E*")
    ap.add_argument("--trace-iter", type=int, default=100, help="iteration cap when timing the way to E*")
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
    data = datas[backends[-1]]
    print(f"   (the drag below uses {data.backend} and {args.weights} weights; energies are measured with them)")

    # 2. the drag
    print(f"\n2. {args.frames}-frame drag of the right hand (up {0.35:.2f} H, forward 0.10 H), same start each frame")
    sampled = set(np.linspace(0, args.frames - 1, args.sampled).round().astype(int).tolist()) if args.sampled else set()
    U_prev = V.copy()
    rows = []
    for f in range(args.frames):
        s = (f + 1) / args.frames
        bc = V[b].copy()
        bc[len(feet):] += s * np.array([0.0, 0.35 * H, 0.10 * H])
        t0 = time.perf_counter()
        U_igl = igl.arap_solve(bc, d_igl, U_prev.copy())
        t_igl = time.perf_counter() - t0
        t0 = time.perf_counter()
        U, info = arap.solve(data, bc, initial=U_prev, return_info=True)
        t_ours = time.perf_counter() - t0
        row = {"frame": f, "t_igl": t_igl, "t_ours": t_ours, "its": info.iterations,
               "E_igl": arap.energy(data, U_igl), "E_ours": info.energies[-1]}
        if f in sampled:
            U_star, inf = arap.solve(data, bc, initial=U, tol=1e-9, max_iter=args.star_iter, return_info=True)
            E_star = inf.energies[-1]
            trace = []
            t_start = time.perf_counter()

            def cb(it, E, trace=trace, t_start=t_start):
                trace.append((time.perf_counter() - t_start, E))
                return (E - E_star) <= GAP * abs(E_star)

            # tol < 0: only the callback (E* reached) or the cap stops it
            arap.solve(data, bc, initial=U_prev, tol=-1.0, max_iter=args.trace_iter, callback=cb)
            # libigl, one iteration per call (ten calls of one equal one call of ten), timed without the energy
            itrace, Ui, t_acc = [], U_prev.copy(), 0.0
            for _ in range(args.trace_iter):
                t0 = time.perf_counter()
                Ui = igl.arap_solve(bc, d_one, Ui)
                t_acc += time.perf_counter() - t0
                Ei = arap.energy(data, Ui)
                itrace.append((t_acc, Ei))
                if (Ei - E_star) <= GAP * abs(E_star):
                    break
            E_start = trace[0][1]
            within = lambda tr, g: next(((t, k) for k, (t, E) in enumerate(tr) if (E - E_star) <= g), (float("nan"), -1))
            row.update(E_star=E_star, E_start=E_start,
                       ours_rel=within(trace, GAP * abs(E_star)), igl_rel=within(itrace, GAP * abs(E_star)),
                       ours_dec=within(trace, GAP * (E_start - E_star)), igl_dec=within(itrace, GAP * (E_start - E_star)))
        rows.append(row)
        U_prev = U
        print(f"   frame {f:2d}: igl 10 it {t_igl:6.2f} s E {row['E_igl']:.5g} | ours {info.iterations:3d} it "
              f"{t_ours:6.2f} s E {row['E_ours']:.5g}"
              )
        if "E_star" in row:
            fmt = lambda tk: "not reached" if tk[1] < 0 else f"{tk[0]:.2f} s ({tk[1]} it)"
            print(f"      E* = {row['E_star']:.5g} (start {row['E_start']:.5g}); within 1e-3 of E*: ours {fmt(row['ours_rel'])}, "
                  f"igl {fmt(row['igl_rel'])}; 99.9 % of the decrease: ours {fmt(row['ours_dec'])}, igl {fmt(row['igl_dec'])}; "
                  f"igl's 10 iterations end {100 * (row['E_igl'] / row['E_star'] - 1):+.1f} % above E*")
    ti = [r["t_igl"] for r in rows]
    to = [r["t_ours"] for r in rows]
    print(f"\n   totals over {len(rows)} frames: igl {sum(ti):.1f} s ({statistics.median(ti):.2f} s/frame median), "
          f"ours {sum(to):.1f} s ({statistics.median(to):.2f} s/frame, "
          f"{statistics.median([r['its'] for r in rows]):.0f} iterations median); ratio ours/igl {sum(to) / sum(ti):.2f}")
    gaps = [r for r in rows if "E_star" in r]
    if gaps:
        print(f"\n3. against igl's 10-iteration time ({statistics.median(ti):.2f} s per frame), on frames "
              + ", ".join(str(r["frame"]) for r in gaps) + " (target: ours <= 0.5x):")
        for key, what in (("ours_rel", "ours within 1e-3 of E*"), ("ours_dec", "ours at 99.9 % of the decrease"),
                          ("igl_rel", "igl within 1e-3 of E*"), ("igl_dec", "igl at 99.9 % of the decrease")):
            print(f"   {what:32s}: " + ", ".join(
                "not reached" if r[key][1] < 0 else f"{r[key][0] / r['t_igl']:.2f}x" for r in gaps))
        print(f"   live updates per second in the kernel (ours, default tolerance): {1.0 / statistics.median(to):.2f}; "
              f"the panel caps a drag event at 8 iterations")

    # 4. the planners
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
    print(f"   ARAP per drag frame on the Armadillo: ours {statistics.median(to):.2f} s, igl 10 it "
          f"{statistics.median(ti):.2f} s (ANIMA: ~1 s per deformation, libigl, no parallelism)")
    print("machine (end):", machine())


if __name__ == "__main__":
    main()
