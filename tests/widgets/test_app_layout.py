"""The app's panes wrap and its drawing canvas scales (what a browser shows is in tests/e2e)."""
from __future__ import annotations

from creator_nb.model.scene import Scene
from creator_nb.widgets import CreatorApp


def test_panes_wrap_and_the_canvas_scales_with_its_pane():
    app = CreatorApp(Scene(canvas_width=640, canvas_height=480))
    panes = [c for c in app.children if "creator-panes" in c._dom_classes]
    assert len(panes) == 1
    box = panes[0]
    assert box.layout.flex_flow == "row wrap"
    left, right = box.children
    assert left is app.inputs and app.viewport in right.children
    assert left.layout.max_width == f"{max(640, app.TOOLBAR_WIDTH) + app.TAB_CHROME}px"
    assert right.layout.flex == "0 0 auto"
    c = app.sketch.canvas
    assert (c.layout.width, c.layout.height, c.layout.max_width) == ("100%", "auto", "640px")
    assert (c.width, c.height) == (640, 480)       # canvas pixels (stroke coordinates) unchanged
