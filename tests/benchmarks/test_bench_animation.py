"""Smoke test of benchmarks/bench_animation.py (kernel part, smallest figure): it runs and prints its table.

Not a speed test (no timed asserts): it keeps the benchmark script from rotting.
"""
from __future__ import annotations


BENCH_NAME = "bench_animation"


def test_bench_animation_kernel_part_runs(bench, capsys):
    mod = bench
    mod.bench_kernel(1, details={1000: 6})
    out = capsys.readouterr().out
    assert "GLB export" in out and "trimesh GLB" in out and "load average" in out
    rows = [line for line in out.splitlines() if line.strip()[:1].isdigit()]
    assert len(rows) == 2 and all("KB" in r for r in rows)
