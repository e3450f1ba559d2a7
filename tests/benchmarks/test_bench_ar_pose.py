"""Smoke test of benchmarks/bench_ar_pose.py (smallest figure): it runs and prints its table.

Not a speed test (no timed asserts): it keeps the benchmark script from rotting.
"""
from __future__ import annotations


BENCH_NAME = "bench_ar_pose"


def test_bench_ar_pose_runs(bench, capsys):
    mod = bench
    mod.bench(frames=2, details={1000: 6})
    out = capsys.readouterr().out
    assert "with AR view" in out and "load average" in out
    rows = [line for line in out.splitlines() if line.strip()[:1].isdigit()]
    assert len(rows) == 1 and rows[0].count("ms") == 3
