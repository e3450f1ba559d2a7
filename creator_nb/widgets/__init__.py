"""Widgets: thin views on a :class:`creator_nb.model.scene.Scene`."""
from creator_nb.widgets.app import CreatorApp
from creator_nb.widgets.sketch_canvas import SketchCanvas
from creator_nb.widgets.viewport import Viewport

__all__ = ["CreatorApp", "SketchCanvas", "Viewport"]
