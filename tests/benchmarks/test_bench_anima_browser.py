"""Smoke test of benchmarks/bench_anima_browser.py's pieces (no browser, no timings asserted)."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

BENCH_NAME = "bench_anima_browser"



def test_rates_count_draws_with_new_positions_only(bench):
    events = [(10.0, 10.1), (10.3, 10.4), (10.6, 10.7)]
    uploads = [10.15, 10.45, 10.75]
    draws = [9.0, 10.2, 10.25, 10.5, 10.8, 10.9]          # two redraws show nothing new
    r = bench.browser_rates(events, uploads, draws, t_first_move=10.0, t_last_move=10.6)
    assert r["events"] == 3 and r["updates"] == 3
    assert r["updates_s"] == pytest.approx(3 / 0.8) and r["events_s"] == pytest.approx(3 / 0.7)
    assert r["handler_ms"] == pytest.approx(100) and r["interval_ms"] == pytest.approx(300)
    assert r["lag_ms"] == pytest.approx(200)
    empty = bench.browser_rates(np.zeros((0, 2)), [], [], 0.0, 1.0)
    assert empty["events_s"] == 0 and empty["updates_s"] == 0


def test_reference_solves_the_same_frames(bench):
    m = trimesh.creation.icosphere(subdivisions=2)
    V, F = np.asarray(m.vertices), np.asarray(m.faces, np.int64)
    b = np.array([int(np.argmin(V[:, 1])), int(np.argmax(V[:, 1]))])
    frames = [V[b] + [[0, 0, 0], [0.1 * k, 0, 0]] for k in range(1, 4)]
    r = bench.reference_rates(V, F, b, frames, tol=1e-3, max_iter=8)
    assert r["ours_s"] > 0 and r["igl_s"] > 0
    # both solved the same last frame, measured in one energy: on an icosphere (no obtuse angles,
    # clamped and plain cotangent weights agree) ours, accelerated, ends no higher than libigl's
    # ten plain iterations; and the drag did bend the sphere
    assert r["igl_energy"] > 1e-6 and r["ours_energy"] > 0
    assert r["ours_energy"] <= 1.05 * r["igl_energy"]


def test_machine_line_and_a_missing_mesh(bench):
    assert "cores" in bench.machine() and "load" in bench.machine()
    path = bench.shared_mesh("no-such-mesh.obj")
    assert path is None
