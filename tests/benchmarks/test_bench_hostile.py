"""Smoke test of benchmarks/bench_hostile.py: cheap cases run in their sandbox and print their rows.

Not a speed test (no timed asserts): it keeps the benchmark script from rotting, and checks that
the hostile inputs end in the project's own errors. The 'before' column needs an old commit, which
a shallow clone lacks; its check runs only where the commit is there.
"""
from __future__ import annotations

import subprocess

import pytest

from pathlib import Path

BENCH_NAME = "bench_hostile"
BEFORE = "caffb62"


def test_each_hostile_input_ends_in_a_creator_error(bench, capsys):
    bench.main(["--cases", "strings", "--timeout", "20", "--before", "none"])
    out = capsys.readouterr().out
    rows = [ln for ln in out.splitlines() if ln.split()[:1] in (["strings"], ["after"])]
    assert len(rows) == 1 and "InvalidStrokeError" in rows[0]
    assert "shapely.unary_union" in out


def test_the_before_column_shows_the_old_crash(bench, capsys):
    probe = subprocess.run(["git", "-C", str(Path(__file__).resolve().parents[2]), "cat-file", "-e", f"{BEFORE}^{{commit}}"],
                           capture_output=True)
    if probe.returncode != 0:
        pytest.skip(f"the 'before' commit {BEFORE} is not in this clone (a shallow clone)")
    bench.main(["--cases", "strings", "--timeout", "20", "--before", BEFORE])
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.split()[:1] in (["strings"], ["after"])]
    assert len(lines) == 2 and "ValueError" in lines[0] and "InvalidStrokeError" in lines[1]
