"""Real freehand strokes (Quick, Draw! 'angel', CC BY 4.0, in ../shared/data/strokes), and generated ones.

Children's and adults' quick doodles are full of open lines, dots and crossings. What must hold
for every input of a kind: a stroke that outlines a simple shape (its ends close, it does not cross
itself, it encloses an area) becomes a closed model; every other stroke or drawing gives a model or
a CreatorError with a hint, never anything else.
"""
import json

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from shapely.geometry import Polygon

import creator_nb
from creator_nb.errors import CreatorError


@pytest.fixture
def angels(shared_data):
    records = json.loads((shared_data / "strokes" / "angel.json").read_text())
    # 0..255 pixels, y down: scale to a 600-px canvas
    return [[np.column_stack(s[:2]).astype(float) * 2 + 20 for s in r["drawing"]] for r in records]


def outlines_a_simple_shape(P: np.ndarray) -> bool:
    """Ends within a quarter of the box's diagonal, no self-crossing, an area worth modelling."""
    if len(P) < 4:
        return False
    diag = float(np.linalg.norm(np.ptp(P, axis=0)))
    if diag < 40 or np.linalg.norm(P[-1] - P[0]) > 0.25 * diag:
        return False
    poly = Polygon(P)
    return poly.is_valid and poly.area > 0.05 * diag ** 2


def check_model_or_clear_error(strokes, must_model: bool, **kw):
    try:
        model = creator_nb.from_strokes(strokes, **kw)
    except CreatorError as exc:
        assert not must_model, f"a simple closed outline was refused: {exc}"
        assert exc.hint, exc
        return False
    tm = model.to_trimesh()
    assert tm.is_watertight and tm.is_winding_consistent and tm.volume > 0
    return True


def test_every_drawing_gives_a_model_or_a_clear_error(angels):
    for strokes in angels:
        check_model_or_clear_error(strokes, must_model=False, target_vertices=800)


def test_every_stroke_that_outlines_a_shape_becomes_a_closed_model(angels):
    simple = 0
    for strokes in angels:
        for s in strokes:
            must = outlines_a_simple_shape(s)
            simple += must
            check_model_or_clear_error([s], must_model=must, target_vertices=600)
    assert simple > 0, "the set has no simple outline at all: the property was never checked"


@settings(max_examples=25, deadline=None)
@given(st.integers(5, 40), st.floats(0.0, 0.35), st.floats(0.0, 0.2), st.integers(0, 2**31 - 1))
def test_generated_wobbly_outlines_become_closed_models(lobes, depth, gap, seed):
    """Star-like outlines with jitter and a gap between their ends, as a hand draws them."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2 * np.pi * (1 - gap / 2), 150)
    r = 120 * (1 + depth * np.sin(lobes * t) / 2) + rng.normal(0, 1.5, t.size)
    P = np.column_stack([300 + r * np.cos(t), 250 + r * np.sin(t)])
    check_model_or_clear_error([P], must_model=outlines_a_simple_shape(P), target_vertices=600)
