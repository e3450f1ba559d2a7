import numpy as np
import pytest

from creator_nb.pipelines.sketch.examples import example_strokes
from creator_nb.pipelines.sketch.raster import BACKGROUND, DrawingCache, render_strokes
from creator_nb.model.scene import Stroke
from tests.conftest import circle


def test_pen_and_fill():
    ring = np.vstack([circle(50, 50, 30, 60), circle(50, 50, 30, 60)[:1]])
    img = render_strokes([Stroke(ring, "#000000", 3), Stroke([[50, 50]], "#ff0000", 1, "fill")], 100, 100)
    assert img.shape == (100, 100, 4) and img.dtype == np.uint8
    assert tuple(img[50, 50]) == (255, 0, 0, 255)          # inside filled
    assert tuple(img[5, 5]) == BACKGROUND                   # outside untouched
    assert tuple(img[50, 80, :3]) == (0, 0, 0)              # the pen line


def test_fill_outside_the_canvas_is_ignored_and_nan_strokes_skipped():
    img = render_strokes([Stroke([[500, 500]], "#ff0000", 1, "fill"),
                          np.array([[np.nan, 1.0], [2.0, 3.0]])], 40, 30)
    assert (img == 255).all()


def test_cache_matches_full_render_and_handles_undo():
    strokes = example_strokes("bear")
    cache = DrawingCache(600, 450)
    for k in range(1, len(strokes) + 1):
        cache.render(strokes[:k])
    assert np.array_equal(cache.render(strokes), render_strokes(strokes, 600, 450))
    assert np.array_equal(cache.render(strokes[:3]), render_strokes(strokes[:3], 600, 450))


@pytest.mark.parametrize("w, h", [(0, 10), (-5, 10), (10 ** 6, 10 ** 6), (2.5, 10), ("640", 480)])
def test_render_refuses_absurd_sizes(w, h):
    from creator_nb.errors import CreatorError
    with pytest.raises(CreatorError):
        render_strokes([], w, h)


def test_render_strokes_at_negative_coordinates():
    t = np.linspace(0, 2 * np.pi, 50)
    img = render_strokes([np.column_stack([-20 + 40 * np.cos(t), -20 + 40 * np.sin(t)])], 64, 64)
    assert img.shape == (64, 64, 4) and (img[..., 0] < 128).any()


def test_repeated_fills_give_the_same_image(monkeypatch):
    t = np.linspace(0, 2 * np.pi, 60)
    ring = Stroke(np.column_stack([32 + 20 * np.cos(t), 32 + 20 * np.sin(t)]))
    fill = Stroke([[32, 32]], color="#ff0000", tool="fill")
    once = render_strokes([ring, fill], 64, 64)
    import creator_nb.pipelines.sketch.raster as R
    calls = []
    real = R.flood
    monkeypatch.setattr(R, "flood", lambda *a, **k: calls.append(1) or real(*a, **k))
    many = render_strokes([ring] + [fill] * 50, 64, 64)
    assert np.array_equal(once, many) and len(calls) == 1
