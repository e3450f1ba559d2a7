"""Smoke test of benchmarks/bench_modeling.py: it runs on the smallest size and prints its tables.

Not a speed test (no timed asserts): it only keeps the benchmark script from rotting.
"""
from __future__ import annotations

import io


BENCH_NAME = "bench_modeling"



def _header_after(text: str, title: str) -> list[str]:
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith(title))
    return lines[i + 1].split()


def test_bench_runs_and_prints_tables(bench):
    buf = io.StringIO()
    res = bench.run(sizes=[600], shapes=["star"], repeats=1, references=True, memory=True,
                    progress=False, out=buf)
    text = buf.getvalue()
    assert text.startswith("# creator_nb modeling benchmark")
    assert "command: python benchmarks/bench_modeling.py" in text
    assert "cpus:" in text and "numpy" in text
    assert _header_after(text, "## from_strokes, per step") == list(bench.STEP_COLUMNS)
    assert _header_after(text, "## naive references") == list(bench.REF_COLUMNS)
    assert "within_1GB" in _header_after(text, "## peak memory")
    for step in ("contour", "triangulate", "inflate", "smooth", "texture"):
        assert step in bench.STEP_COLUMNS
    (row,) = res["steps"]
    assert row["n_V"] > 100 and row["total_ms"] > 0
    checks = {r["check"] for r in res["references"]}
    assert checks == {"a contour", "b distance", "c smooth", "d height"}
    assert res["memory"][0]["peak_MB"] > 0


def test_references_agree_with_ours(bench):
    """The brute-force references compute the same numbers as the pipeline's functions."""
    import numpy as np
    from creator_nb.algorithms.sketch.contour import union_strokes
    from creator_nb.algorithms.sketch.inflate import boundary_distance, height_field

    res = union_strokes(bench.pen_strokes("star"), spacing=2.0)
    st = bench.front_stages(res.outer, 800)
    V2, Eb = st["V2"], st["Eb"]
    assert np.allclose(boundary_distance(V2, V2, Eb), bench.brute_boundary_distance(V2, V2, Eb))
    h = height_field(V2, st["D"], "circular", st["C"], st["R"])
    assert np.allclose(h, bench.brute_circular_height(V2, st["D"], st["C"], st["R"]), atol=1e-3)
