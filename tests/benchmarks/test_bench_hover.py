"""Smoke test of benchmarks/bench_hover.py: it runs small and its reference agrees.

Not a speed test (no timed asserts): it keeps the benchmark from rotting and checks that the
kernel's sphere hits agree with Embree's on the tessellated spheres (embreex is in the test extra).
"""
from __future__ import annotations

import re


BENCH_NAME = "bench_hover"



def test_bench_runs_and_agrees_with_embree(bench, capsys):
    bench.main(["--handles", "6", "20", "--repeats", "3"])
    out = capsys.readouterr().out
    assert "machine:" in out and "hover move" in out and "% of a core" in out
    for k, agree, total in re.findall(r"(\d+) spheres:.*agree on (\d+)/(\d+)", out):
        assert int(agree) >= int(total) - 1, out      # a ray grazing a silhouette may differ
