"""Open mesh offers the meshes the package makes by name; its errors reach the app's status line."""
from __future__ import annotations

import numpy as np
import pytest

from creator_nb.model.scene import Scene
from creator_nb.widgets.anima import AnimaPanel
from creator_nb.widgets.anima.panel import EXAMPLE_MESHES
from creator_nb.widgets.view.viewport import Viewport


@pytest.fixture
def panel():
    return AnimaPanel(Viewport(Scene()))


def test_the_placeholder_names_only_examples_that_open(panel):
    named = [w.strip() for w in panel.path.placeholder.split(":", 1)[1].split(",")]
    assert named == list(EXAMPLE_MESHES)
    for name in named[:2]:
        assert panel.handle({"type": "open", "path": name})
        m = panel.model
        assert m is not None and len(m.V) > 100 and len(m.F) > 100
        assert np.isfinite(m.V).all() and "Opened" in panel.status_text


def test_the_menu_opens_an_example_and_resets(panel):
    panel.example.value = "star"
    assert panel.model is not None and panel.model.name == "star"
    assert panel.example.value == ""          # ready to choose again
    assert [o[1] for o in panel.example.options][1:] == list(EXAMPLE_MESHES)


def test_an_unknown_name_says_so_and_keeps_the_model(panel):
    panel.open_example("bear")
    before = panel.model
    assert not panel.open_example("spot")
    assert panel.model is before and "no example mesh" in panel.status_text


def test_errors_show_in_the_app_status_line(tmp_path):
    from creator_nb.widgets.app import CreatorApp
    app = CreatorApp()
    missing = tmp_path / "nothing.obj"
    app.anima.handle({"type": "open", "path": str(missing)})
    assert "nothing.obj" in app.status and app.status_line.value.count("data-kind='error'") == 1
    app.anima.example.value = "fish"
    assert app.scene.selected is app.anima.model and app.scene.selected.name == "fish"
