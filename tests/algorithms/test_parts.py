"""Parts drawn over the body, inflated apart and placed in depth (Monster Mash's layers)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import creator_nb
from creator_nb.algorithms.mesh.check import check_mesh
from creator_nb.algorithms.sketch.parts import depth_offset, footprint_contains, join_parts, surface_depth
from creator_nb.errors import InvalidStrokeError
from creator_nb.model.scene import Scene, Stroke
from creator_nb.pipelines.sketch.parts import depth_order


def ellipse(c, r, n=72):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    P = np.column_stack([c[0] + r[0] * np.cos(t), c[1] + r[1] * np.sin(t)])
    return np.vstack([P, P[:1]])


@settings(max_examples=6, deadline=None)
@given(dx=st.floats(-60, 60), dy=st.floats(-60, 60), rx=st.floats(15, 40), ry=st.floats(25, 70),
       side=st.sampled_from(["front", "back"]))
def test_a_part_over_the_body_is_its_own_closed_surface_with_its_rim_on_the_body(dx, dy, rx, ry, side):
    body = Stroke(ellipse((300, 250), (110, 130)))
    part = Stroke(ellipse((300 + dx, 250 + dy), (rx, ry)), part=1, side=side)
    model = creator_nb.from_strokes([body, part], target_vertices=1200)
    report = check_mesh(model.V, model.F)
    assert report.islands == 2 and not len(report.holes) and not len(report.non_manifold_edges)
    assert set(np.unique(model.parts)) == {0, 1} and model.part_sides == {"1": side}
    B, Pt = model.V[model.parts == 0], model.V[model.parts == 1]
    mid = 0.5 * (Pt[:, 2].min() + Pt[:, 2].max())
    # the part's mid-plane sits on the body's front (back) surface under it: it shows on that side
    z = surface_depth(B, Pt, side)
    assert np.isfinite(z).any()
    assert abs(mid - np.nanmean(z)) < 0.05 * np.ptp(B[:, 2])
    assert (Pt[:, 2].max() > B[:, 2].max() * 0.5) if side == "front" else (Pt[:, 2].min() < B[:, 2].min() * 0.5)


def test_join_parts_keeps_vertices_and_a_part_off_the_body_stays():
    V0 = np.array([[0, 0, -1], [1, 0, 1], [0, 1, 1.0], [1, 1, -1]])
    V1 = V0 + [10, 10, 0]
    F = np.array([[0, 1, 2], [1, 3, 2]])
    V, F2, labels, off = join_parts([(V0, F), (V1, F)], ["front", "back"])
    assert V.shape == (8, 3) and F2.max() == 7 and labels.tolist() == [0] * 4 + [1] * 4
    assert off[1] == 0.0 == depth_offset(V0, V1, "back")


def test_footprint_contains_points_in_projected_triangles():
    V = np.array([[0, 0, 5], [2, 0, 5], [0, 2, 5.0]])
    X = np.array([[0.5, 0.5], [1.5, 1.5], [-0.1, 0.2]])
    assert footprint_contains(V, np.array([[0, 1, 2]]), X).tolist() == [True, False, False]


def test_depth_order_puts_back_parts_first_and_front_parts_last():
    s = [Stroke([(0, 0)], tool="fill", part=2), Stroke([(1, 1), (2, 2)]), Stroke([(3, 3), (4, 4)], part=1, side="back")]
    out = depth_order(s)
    assert out == [s[2], s[1], s[0]]


def test_strokes_keep_their_part_in_a_scene_file(tmp_path):
    scene = Scene()
    scene.add_stroke(ellipse((300, 250), (100, 120)))
    assert scene.new_part("back") == 1
    scene.add_stroke(ellipse((220, 250), (30, 60)))
    assert scene.new_part("front") == 2
    scene.add_stroke(ellipse((380, 250), (30, 60)))
    scene.body_part()
    scene.add_stroke(ellipse((300, 100), (50, 50)))
    scene.models = [creator_nb.from_strokes(scene.strokes, target_vertices=800)]
    loaded = Scene.load(scene.save(tmp_path / "parts.creator.zip"))
    assert [(s.part, s.side) for s in loaded.strokes] == [(0, "front"), (1, "back"), (2, "front"), (0, "front")]
    assert np.array_equal(loaded.models[0].parts, scene.models[0].parts)
    assert loaded.models[0].part_sides == {"1": "back", "2": "front"}


@pytest.mark.parametrize("bad", [-1, 1.5, True, 10_000])
def test_a_stroke_part_is_a_small_whole_number(bad):
    with pytest.raises(InvalidStrokeError):
        Stroke([(0, 0), (1, 1)], part=bad)
    with pytest.raises(InvalidStrokeError):
        Stroke([(0, 0), (1, 1)], side="above")
