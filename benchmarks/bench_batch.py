"""Batch conversion (``creator-nb convert``): files per minute serially, with ``--workers 2`` and on a
running LocalCluster; peak memory per worker; the share of time per stage; cost against photo size.

The inputs are the procedural test set (:mod:`creator_nb.testsets.paper_photos`: every kind for
enough seeds, photos at 600 px high by default), written as JPEG files first (not timed). The
reference is the serial run in the same process and the same invocation: the Dask figures are
printed as ratios to it, which hold better than absolute times on a shared machine. The
machine's load average is printed before and after.

* serial: :func:`creator_nb.batch.run_batch` with ``workers=0``, one file after the other;
* ``--workers 2``: the same call with ``workers=2`` (the CLI's path: it starts a local cluster of
  two single-threaded processes, runs, and stops it; the start is included);
* a LocalCluster: the run alone on a cluster already running (as with ``--scheduler``).

Then, for a few drawings photographed at 600 to 4000 px high, the serial time per stage and the
peak memory (``VmHWM``) of a fresh process per size, each beside the same drawing at 600 px run just
before and just after it: the ratio is the figure to read on a busy machine. Every stage works at the 600-px working
resolution (segmentation, the joints and their refinement, the texture), so the cost is nearly flat
beyond it; only the JPEG decoding (at 1/2 to 1/8 scale from the DCT) and the input-frame silhouette
grow with the photo.

    python benchmarks/bench_batch.py                 # 200 drawings, sizes 600 1200 2400 4000
    python benchmarks/bench_batch.py --quick         # a smoke test: 4 drawings, sizes 600 and 900
    python benchmarks/bench_batch.py --sizes-only    # only the cost against photo size
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from creator_nb.batch import find_inputs, local_cluster, options_from, run_batch
from creator_nb.batch.job import STAGES, Job
from creator_nb.batch.runner import measured_job
from creator_nb.testsets.paper_photos import KINDS, photo

BENCH_NAME = "bench_batch"


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def make_inputs(folder: Path, n: int, height: int = 600) -> list:
    """``n`` test-set photos (kinds in turn, seeds counting up) as JPEG files in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    kinds = sorted(KINDS)
    for i in range(n):
        kind, seed = kinds[i % len(kinds)], i // len(kinds)
        (folder / f"{kind}-{seed:03d}.jpg").write_bytes(photo(kind, seed, size=(height, height * 4 // 3)).jpeg)
    return sorted(folder.glob("*.jpg"))


def stage_shares(summary) -> dict:
    done = [r for r in summary.records if r["status"] == "done"]
    total = sum(r["seconds"] for r in done) or 1.0
    return {s: sum(r["stages"][s] for r in done) / total for s in STAGES}


def report(label, summary, n, ref=None):
    fpm = 60.0 * n / summary.seconds
    peaks = ", ".join(f"{p:.0f}" for p in summary.worker_peak_mb)
    shares = "  ".join(f"{k} {v:4.0%}" for k, v in stage_shares(summary).items())
    ratio = f"  {fpm / ref:4.2f}x serial" if ref else ""
    cpu = summary.cpu_seconds / max(n, 1)
    share = summary.cpu_seconds / (summary.seconds * summary.workers)
    print(f"{label:<26} {summary.seconds:7.1f} s  {fpm:6.1f} files/min{ratio}  "
          f"done {summary.count('done')}/{n}  peak MB per worker [{peaks}]  load {load()}")
    print(f"{'':<26} CPU {cpu:.2f} s per file; each process got {share:4.0%} of a core; "
          f"on {summary.workers} idle core(s): {60.0 * summary.workers / cpu:.1f} files/min")
    print(f"{'':<26} time per stage: {shares}")
    return fpm


def _fresh(ctx, job, opts):
    """``measured_job`` in a fresh process: its own time and peak memory."""
    with ProcessPoolExecutor(1, mp_context=ctx) as ex:
        return ex.submit(measured_job, job, opts).result()


def size_scaling(work: Path, heights, kinds):
    """Serial time per stage against the photo's height, each photo beside a 600-px one of the same
    drawing run just before and just after it (the reference: the ratio holds under a changing load)."""
    print(f"\ncost against photo size ({', '.join(kinds)}; serial, a fresh process per photo, each beside "
          f"the same drawing at 600 px; load {load()})")
    print(f"{'height px':>9} {'input KB':>9} {'total s':>8} " + " ".join(f"{s:>12}" for s in STAGES)
          + f" {'peak MB':>8}  {'/ 600 px beside it':>18}")
    ctx = mp.get_context("spawn")
    opts = options_from("glb", motion="jump")
    refs = {}
    for kind in kinds:
        d = work / "size600ref"
        d.mkdir(parents=True, exist_ok=True)
        refs[kind] = d / f"{kind}.jpg"
        refs[kind].write_bytes(photo(kind, 0, size=(600, 800)).jpeg)
    for h in heights:
        rows, ref_s = [], []
        for kind in kinds:
            d = work / f"size{h}"
            d.mkdir(parents=True, exist_ok=True)
            p = d / f"{kind}.jpg"
            p.write_bytes(photo(kind, 0, size=(h, h * 4 // 3)).jpeg)
            # the 600-px reference just before and just after (the first of two runs is slower)
            ref = [_fresh(ctx, Job(image=str(refs[kind]), out_dir=str(d / "ref"), name=kind), opts)]
            rec = _fresh(ctx, Job(image=str(p), out_dir=str(d / "out"), name=kind), opts)
            ref.append(_fresh(ctx, Job(image=str(refs[kind]), out_dir=str(d / "ref"), name=kind), opts))
            rows.append((p.stat().st_size, rec, rec["peak_mb"]))
            ref_s += [r["seconds"] for r in ref]
        secs = sum(r[1]["seconds"] for r in rows) / len(rows)
        stages = {s: sum(r[1]["stages"][s] for r in rows) / len(rows) for s in STAGES}
        print(f"{h:>9} {sum(r[0] for r in rows) / len(rows) / 1024:>9.0f} {secs:>8.2f} "
              + " ".join(f"{stages[s]:>12.2f}" for s in STAGES)
              + f" {max(r[2] for r in rows):>8.0f}  {secs / (sum(ref_s) / len(ref_s)):>17.2f}x"
              + f"  load {os.getloadavg()[0]:.1f}"
              + ("" if all(r[1]["status"] == "done" for r in rows) else "  (some failed)"))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=200, help="drawings (default 200)")
    ap.add_argument("--workers", type=int, default=2, help="Dask workers (default 2)")
    ap.add_argument("--sizes", default="600,1200,2400,4000", help="photo heights for the size scaling")
    ap.add_argument("--quick", action="store_true", help="a smoke test: 4 drawings, sizes 600 and 900")
    ap.add_argument("--keep", default=None, help="a folder to keep inputs and outputs in (default: a temporary one)")
    ap.add_argument("--sizes-only", action="store_true", help="only the cost against photo size")
    args = ap.parse_args(argv)
    n = 4 if args.quick else args.n
    heights = [600, 900] if args.quick else [int(h) for h in args.sizes.split(",")]
    kinds = ["pencil-stick-figure"] if args.quick else ["pencil-stick-figure", "ballpen-lines"]
    print(f"machine: {os.cpu_count()} cores; load average before {load()}")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(args.keep or tmp)
        if args.sizes_only:
            size_scaling(work, heights, kinds)
            print(f"load average after {load()}")
            return
        t0 = time.perf_counter()
        make_inputs(work / "in", n)
        print(f"{n} drawings of the procedural test set at 600 px made in {time.perf_counter() - t0:.1f} s "
              f"(not timed below)")
        opts = options_from("glb", motion="jump")
        serial = run_batch(find_inputs(work / "in", work / "serial"), opts, work / "serial", progress=False)
        ref = report("serial (reference)", serial, n)
        w = run_batch(find_inputs(work / "in", work / "workers"), opts, work / "workers", workers=args.workers,
                      progress=False)
        report(f"--workers {args.workers} (start included)", w, n, ref)
        t1 = time.perf_counter()
        client = local_cluster(args.workers)
        start = time.perf_counter() - t1
        try:
            lc = run_batch(find_inputs(work / "in", work / "cluster"), opts, work / "cluster", client=client,
                           progress=False)
        finally:
            cluster = client.cluster
            client.close()
            cluster.close()
        report(f"LocalCluster({args.workers}) running", lc, n, ref)
        print(f"{'':<26} (the cluster took {start:.1f} s to start, not counted)")
        same = all((work / "serial" / p.name).read_bytes() == p.read_bytes() for p in (work / "cluster").glob("*.glb"))
        print(f"GLB files identical to the serial run's: {same}")
        size_scaling(work, heights, kinds)
    print(f"load average after {load()}")


if __name__ == "__main__":
    main()
