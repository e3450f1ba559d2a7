"""Smoke test of benchmarks/bench_classroom.py: its pieces, and a --quick class of one (a real Voila server
and browser, so it is marked e2e; no timings asserted)."""
from __future__ import annotations

import shutil

import pytest

BENCH_NAME = "bench_classroom"


def test_descendants_follow_the_process_tree(bench):
    parents = {1: 0, 10: 1, 11: 10, 12: 10, 13: 12, 20: 1}
    assert bench._descendants(10, parents) == {11, 12, 13}
    assert bench._descendants(13, parents) == set()


def test_report_names_failures_and_bad_requests(bench):
    r = {"n": 2, "reference": False, "warm_s": 3.0, "pooled_before": 2, "kernels_left": 2, "shutdowns": 1,
         "refused": 0, "bad": ["page 1: leaves 127.0.0.1: https://cdn.example/x.css"],
         "results": [{"page": 0, "usable": 5.0, "first_model": 9.0, "failure": None},
                     {"page": 1, "usable": None, "first_model": None, "failure": "the page says: did not start"}],
         "memory_open": {"server": 100.0, "kernels": {1: 140.0, 2: 150.0}, "total": 390.0},
         "memory_closed": {"total": 250.0},
         "shares": {"browser": 0.5, "kernels": 0.3, "server": 0.1, "wall": 20.0}}
    text = bench.report(r)
    assert "failures        1 of 2" in text and "did not start" in text
    assert "bad requests    1" in text and "cdn.example" in text
    assert "browser 50.0%" in text and "2 kernels left" in text


@pytest.mark.e2e
def test_quick_class_of_one(bench):
    pytest.importorskip("voila")
    pytest.importorskip("playwright")
    if not shutil.which("chromium"):
        pytest.skip("chromium is not installed (scripts/ensure_chromium.sh)")
    r = bench.run_class(1, pool=1)
    print("\n" + bench.report(r))
    [page] = r["results"]
    assert page["failure"] is None, page["failure"]
    assert page["usable"] is not None and page["first_model"] is not None
    assert r["bad"] == [], r["bad"]
    # the page's kernel was shut down when its tab closed (the shutdown request is no longer refused)
    assert r["shutdowns"] >= 1 and r["refused"] == 0
    assert r["memory_open"]["kernels"], "no kernel measured"
