"""Widgets: thin views on a :class:`creator_nb.model.scene.Scene`."""
from creator_nb.widgets.app import CreatorApp
from creator_nb.widgets.sketch.canvas import SketchCanvas
from creator_nb.widgets.view.viewport import Viewport

__all__ = ["CreatorApp", "SketchCanvas", "Viewport"]
