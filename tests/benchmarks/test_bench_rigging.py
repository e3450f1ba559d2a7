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
