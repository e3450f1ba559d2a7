"""Smoke test of benchmarks/bench_render.py: it runs on the smallest model and prints its table.

Not a speed test (no timed asserts): it keeps the benchmark from rotting, and where its
references are installed (Embree, OpenGL on EGL) checks that they agree with the renderer.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_render.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_render", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_bench_runs_and_its_references_agree(bench, capsys):
    bench.main(["--sizes", "800", "--repeats", "1"])
    out = capsys.readouterr().out
    assert "machine:" in out and "load average at start" in out
    header = next(line for line in out.splitlines() if line.startswith("vertices"))
    row = out.splitlines()[out.splitlines().index(header) + 2].split("|")
    assert len(row) == 5
    embree, gl = row[3].split(), row[4].split()
    if embree:                       # time, IoU, share of pixels showing the same face
        assert float(embree[1]) > 0.995 and float(embree[2]) > 0.99
    if gl:                           # time, mean and 99th-percentile colour difference (0-255)
        assert float(gl[1]) < 1.0 and float(gl[2]) <= 4
