"""Smoke test of benchmarks/bench_batch.py --quick: every figure line is printed and the files agree.

Not a speed test (no timed asserts): it keeps the script from rotting, and checks what does not
depend on the machine's load: every drawing converted in every mode, the GLB files of the Dask
runs identical to the serial run's, one size-scaling row per size.
"""
from __future__ import annotations

BENCH_NAME = "bench_batch"


def test_quick_prints_every_mode_and_the_size_rows(bench, capsys):
    bench.main(["--quick"])
    out = capsys.readouterr().out
    lines = out.splitlines()
    for mode in ("serial (reference)", "--workers 2 (start included)", "LocalCluster(2) running"):
        (row,) = [ln for ln in lines if ln.startswith(mode)]
        assert "done 4/4" in row and "files/min" in row and "peak MB per worker" in row and "load" in row
    assert out.count("time per stage: segmentation") == 3
    assert "GLB files identical to the serial run's: True" in out
    sizes = [ln.split()[0] for ln in lines if ln.strip().split()[:1] in (["600"], ["900"])]
    assert sizes == ["600", "900"] and "(some failed)" not in out
