"""Unexpected errors in the app are logged (logger "creator_nb") and the status line stays friendly."""
from __future__ import annotations

import logging

import pytest

import creator_nb.widgets.app as app_module
from creator_nb.pipelines.sketch.examples import example_strokes
from creator_nb.widgets import CreatorApp


def boom(*args, **kwargs):
    raise RuntimeError("boom: a bug deep in the pipeline")


def test_unexpected_error_in_make_3d_is_logged_with_its_traceback(monkeypatch, caplog):
    app = CreatorApp()
    app.scene.set_strokes(example_strokes("bear"))
    strokes = list(app.scene.strokes)
    monkeypatch.setattr(app_module, "from_strokes", boom)
    with caplog.at_level(logging.ERROR, logger="creator_nb"):
        assert app.make_3d() is False
    records = [r for r in caplog.records if r.name.startswith("creator_nb")]
    assert len(records) == 1
    rec = records[0]
    assert rec.levelno == logging.ERROR
    assert rec.exc_info and rec.exc_info[0] is RuntimeError
    assert "boom: a bug deep in the pipeline" in caplog.text and "Traceback" in caplog.text
    assert f"{len(strokes)} strokes" in rec.getMessage()
    # the user sees a friendly line, not the traceback; the drawing and the app are intact
    assert "Something went wrong" in app.status and "Traceback" not in app.status
    assert "RuntimeError" in app.status
    assert list(app.scene.strokes) == strokes and app.scene.models == []
    assert not app.make_button.disabled and not app.scene.busy


def test_bad_input_is_not_logged_as_a_bug(caplog):
    app = CreatorApp()
    with caplog.at_level(logging.DEBUG, logger="creator_nb"):
        assert app.make_3d() is False        # no strokes: a CreatorError, told to the user
    assert not [r for r in caplog.records if r.name.startswith("creator_nb") and r.levelno >= logging.ERROR]
    assert "Something went wrong" not in app.status


@pytest.mark.parametrize("action", ["save", "open"])
def test_unexpected_error_in_save_and_open_is_logged(monkeypatch, caplog, tmp_path, action):
    app = CreatorApp.with_example("bear")
    if action == "save":
        monkeypatch.setattr(app.scene, "save", boom)
        call = lambda: app.save_scene(str(tmp_path / "x.creator.zip"))  # noqa: E731
    else:
        import creator_nb.model.scene as scene_module
        monkeypatch.setattr(scene_module.Scene, "load", staticmethod(boom))
        call = lambda: app.open_scene(str(tmp_path / "x.creator.zip"))  # noqa: E731
    with caplog.at_level(logging.ERROR, logger="creator_nb"):
        assert call() is False
    assert any(r.exc_info and r.exc_info[0] is RuntimeError for r in caplog.records)
    assert "Something went wrong" in app.status
