"""Smoke test of benchmarks/bench_lasso.py: it runs on the smallest model and prints its table.

Not a speed test (no timed asserts): it keeps the benchmark from rotting and checks that its
references agree: matplotlib on the inside test, Embree (where installed) on visibility.
"""
from __future__ import annotations



BENCH_NAME = "bench_lasso"



def test_bench_runs_and_its_references_agree(bench, capsys):
    bench.main(["--sizes", "1500", "--repeats", "1"])
    out = capsys.readouterr().out
    assert "machine:" in out and "load average at start" in out
    lines = out.splitlines()
    header = next(i for i, line in enumerate(lines) if line.lstrip().startswith("vertices"))
    row = lines[header + 2].split("|")
    assert len(row) == 4
    inside = row[2].split()
    assert inside[2] == "100.0%"
    embree = row[3].split()
    if embree:                       # time, agreement on visibility, share seen
        assert float(embree[1].rstrip("%")) > 97.0
