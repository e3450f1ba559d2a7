"""Smoke test of benchmarks/bench_rigging.py's pieces (no timings asserted, bbw not run)."""
from __future__ import annotations


import numpy as np
import trimesh

BENCH_NAME = "bench_rigging"



def test_the_50k_model_is_a_closed_tube_with_a_chain_inside(bench):
    V, F, J, P = bench.tube_50k()
    assert 49_000 < len(V) < 51_000
    m = trimesh.Trimesh(V, F, process=False)
    assert m.is_watertight and m.volume > 0
    from creator_nb.pipelines.rig.rigging import joints_outside
    assert not joints_outside(V, F, J).any()
    assert P[0] == -1 and (P[1:] == np.arange(len(J) - 1)).all()


def test_auto_skeleton_is_a_tree_of_sphere_centres(bench):
    m = trimesh.creation.capsule(height=2.0, radius=0.4, count=[16, 16])
    from creator_nb.model.skeleton import Skeleton
    J, P = bench.mst_skeleton(np.asarray(m.vertices), np.asarray(m.faces, np.int64), 5)
    s = Skeleton(J, P)
    assert s.k == 5 and len(s.bones()) == 4


def test_machine_line_names_the_solver(bench):
    assert "solver" in bench.machine() and "load" in bench.machine()


def test_the_previous_pipeline_is_put_back_and_gives_the_same_weights(bench):
    from creator_nb.algorithms.rig import bone_heat as bh

    m = trimesh.creation.capsule(height=2.0, radius=0.4, count=[12, 12])
    V, F = np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)
    J, P = np.array([[0, 0, -1.0], [0, 0, 0], [0, 0, 1.0]]), np.array([-1, 0, 1])
    solve, vis = bh.solve_spd, bh.bone_visibility
    with bench.previous_pipeline():
        assert bh.solve_spd is not solve and bh.bone_visibility is not vis
        W_prev = bh.bone_heat(V, F, J, P)
    assert bh.solve_spd is solve and bh.bone_visibility is vis
    np.testing.assert_allclose(bh.bone_heat(V, F, J, P), W_prev, atol=1e-10)


def test_a_row_has_both_cases_and_the_previous_pipeline(bench):
    m = trimesh.creation.capsule(height=2.0, radius=0.4, count=[12, 12])
    V, F = np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)
    row, W = bench.heat_row("capsule", V, F, np.array([[0, 0, -1.0], [0, 0, 0], [0, 0, 1.0]]),
                            np.array([-1, 0, 1]), 10, run_bbw=False)
    assert row["heat_s"] > 0 and row["heat0_s"] > 0 and row["prev_s"] > 0 and row["dW"] < 1e-9
    bench.print_heat([row])   # prints without bbw figures
