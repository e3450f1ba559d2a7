"""Smoke test of benchmarks/bench_animation.py (kernel part, smallest figure): it runs and prints its table.

Not a speed test (no timed asserts): it keeps the benchmark script from rotting.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_animation.py"


def test_bench_animation_kernel_part_runs(capsys):
    spec = importlib.util.spec_from_file_location("bench_animation", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.bench_kernel(1, details={1000: 6})
    out = capsys.readouterr().out
    assert "GLB export" in out and "trimesh GLB" in out and "load average" in out
    rows = [line for line in out.splitlines() if line.strip()[:1].isdigit()]
    assert len(rows) == 2 and all("KB" in r for r in rows)
