"""Smoke test of benchmarks/bench_render.py: it runs on the smallest model and prints its table.

Not a speed test (no timed asserts): it keeps the benchmark from rotting, and checks that the
renderer's visibility agrees with Embree's rays (embreex is in the test extra) and, where OpenGL
on EGL is there too, its shading with OpenGL's.
"""
from __future__ import annotations


BENCH_NAME = "bench_render"



def test_bench_runs_and_its_references_agree(bench, capsys):
    bench.main(["--sizes", "800", "--repeats", "1"])
    out = capsys.readouterr().out
    assert "machine:" in out and "load average at start" in out
    header = next(line for line in out.splitlines() if line.startswith("vertices"))
    row = out.splitlines()[out.splitlines().index(header) + 2].split("|")
    assert len(row) == 5
    embree, gl = row[3].split(), row[4].split()
    assert embree, "the Embree reference did not run (pip install -e '.[test]' installs embreex)"
    assert float(embree[1]) > 0.995 and float(embree[2]) > 0.99   # IoU, share of pixels showing the same face
    if gl:                           # time, mean and 99th-percentile colour difference (0-255)
        assert float(gl[1]) < 1.0 and float(gl[2]) <= 4
