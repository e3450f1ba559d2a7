"""Smoke test of benchmarks/bench_hostile.py: one cheap case, before and after, prints its table.

Not a speed test (no timed asserts): it keeps the benchmark script from rotting.
"""
from __future__ import annotations

import importlib.util
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
BENCH = REPO / "benchmarks" / "bench_hostile.py"


def test_bench_runs_one_case(capsys):
    probe = subprocess.run(["git", "-C", str(REPO), "cat-file", "-e", "caffb62^{commit}"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip("the 'before' commit is not in this clone")
    spec = importlib.util.spec_from_file_location("bench_hostile", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.main(["--cases", "strings", "--timeout", "20"])
    out = capsys.readouterr().out
    lines = [ln for ln in out.splitlines() if ln.split()[:1] in (["strings"], ["after"])]
    assert len(lines) == 2
    assert "ValueError" in lines[0] and "InvalidStrokeError" in lines[1]
    assert "shapely.unary_union" in out
