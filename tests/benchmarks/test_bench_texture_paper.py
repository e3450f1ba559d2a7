"""Smoke test of benchmarks/bench_texture_paper.py: it measures sketches and one photo kind.

Not a threshold tuned to the set: it checks the measure follows the pipeline (the script asserts
that the texture it reconstructs is the model's) and that the extended texture shows no more paper.
"""
from __future__ import annotations


BENCH_NAME = "bench_texture_paper"


def test_sketch_shares_and_a_photo(bench):
    rows = bench.run(seeds=(0,), photos=False)
    assert any(k.startswith("sketch: pen") for k in rows)
    for kind, (old, new, area, count) in rows.items():
        assert area > 0 and count >= 1
        assert new == 0.0, kind          # a sketch's texture keeps no paper texel at all
        assert 0.0 <= old <= area
    from creator_nb.testsets.paper_photos import photo
    p = photo("pencil-stick-limbs", 0)
    old, new, area = bench.photo_share(p.rgb, p.mask)
    assert area > 0 and new < old
