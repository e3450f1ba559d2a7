"""Smoke test of benchmarks/bench_weight_bleeding.py's pieces (no timings asserted)."""
from __future__ import annotations

import numpy as np

BENCH_NAME = "bench_weight_bleeding"


def test_every_drawn_figure_has_limbs_known_from_its_shapes_and_no_leak_in_parts(bench):
    for drawn in (bench.bear(), bench.figure(3)):
        for parts in (False, True):
            model, frame, _ = bench.rig_drawn(drawn, parts)
            truth = drawn.truth(model, frame)
            limbs = set(truth) - {bench.UNKNOWN}
            # one outline: an arm is known where it leaves the body; in parts, every limb is a part
            assert ({bench.TRUNK, "left arm", "right arm"} if parts else {bench.TRUNK}) <= limbs, (drawn.name, limbs)
            lk = bench.leak(model, truth, joint_limbs=drawn.joint_limbs(model, frame))
            assert 0 <= lk["max"] <= 1 and lk["per_vertex"].shape == (model.n_vertices,)
            if parts:
                assert lk["count"] == 0, (drawn.name, lk["worst"])


def test_limbs_from_joint_names(bench):
    assert bench.limb_of("left_elbow") == "left arm" and bench.limb_of("RightKnee") == "right leg"
    assert bench.limb_of("chest") == "trunk"


def test_the_mannequin_tubes_have_limbs(bench):
    m, truth, _ = bench.mannequin("parts")
    assert len(truth) == m.n_vertices
    lk = bench.leak(m, truth)
    assert np.isfinite(lk["max"])


def test_a_photographed_figure_has_its_limbs_known_and_no_leak_in_parts(bench):
    rows = bench.photo_figure(2)
    assert [r[1] for r in rows] == ["regions", "one surface", "parts"]
    drawn = bench.figure(2)
    img = bench.photographed(drawn)
    assert img.shape == (600, 600, 3) and (img.min(axis=2) < 100).any()      # ink on paper
    parts = rows[-1]
    assert parts[4]["count"] == 0, parts[4]["worst"]
    measured = parts[4]["measured"]
    assert measured.sum() > 0.2 * parts[2]
