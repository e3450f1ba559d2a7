"""Smoke test of benchmarks/bench_arap_stopping.py (no timings; its figures are printed, not asserted)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

BENCH_NAME = "bench_arap_stopping"


def test_a_small_drag_reports_gaps_to_the_converged_energy(bench, monkeypatch):
    monkeypatch.setattr(bench, "SHARED", Path("/nonexistent"))
    name, V, F, b, motion = next(iter(bench.cases(sizes=(1,))))
    assert "box" in name and np.allclose(motion(1e-9), V[b], atol=1e-6)     # the drag starts at rest
    r = bench.run_case(V, F, b, motion, frames=2, star_iter=50)
    assert r["gaps"].shape == (2,) and np.all(np.isfinite(r["gaps"])) and np.all(r["gaps"] >= -1e-9)
    assert r["iters"].min() >= 1 and r["cold_iters"] >= 1
