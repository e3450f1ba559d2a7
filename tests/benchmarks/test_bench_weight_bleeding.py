"""Smoke test of benchmarks/bench_weight_bleeding.py's pieces (no timings asserted)."""
from __future__ import annotations


import numpy as np

BENCH_NAME = "bench_weight_bleeding"



def test_every_character_is_one_shape_with_a_torso_and_a_template_skeleton(bench):
    from creator_nb.algorithms.rig.bone_heat import bone_heat

    for name, (strokes, torso_px, placed) in bench.characters().items():
        model, frame, sk = bench.rig_inputs(strokes, placed)
        torso = torso_px(frame.to_pixels(model.V))
        assert torso.dtype == bool and 200 < torso.sum() < 0.8 * model.n_vertices, name
        assert sk.k == 18
        W = bone_heat(model.V, model.F, sk.J, sk.P, top_k=4, visibility=False)
        dominant, arm_w, moved, p95 = bench.measure(model, sk, W, torso)
        assert 0 <= dominant <= 1 and 0 <= arm_w <= 1 and 0 <= p95 <= moved < 1, name
        assert np.isfinite([dominant, arm_w, moved, p95]).all()
