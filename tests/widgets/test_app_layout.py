"""The app's columns hold still, its drawing canvas scales, its tabs are built when opened
(what a browser shows is in tests/e2e)."""
from __future__ import annotations

import ipywidgets as W

from creator_nb.model.scene import Scene
from creator_nb.widgets import CreatorApp


def _widget_count() -> int:
    from ipywidgets.widgets.widget import _instances   # every live widget (what a page must load)
    return len(_instances)


def test_the_tools_and_the_3d_view_stay_side_by_side_and_the_canvas_scales():
    app = CreatorApp(Scene(canvas_width=640, canvas_height=480))
    panes = [c for c in app.children if "creator-panes" in c._dom_classes]
    assert len(panes) == 1
    box = panes[0]
    assert box.layout.flex_flow == "row nowrap"
    left, right = box.children
    assert left is app.left and app.inputs in left.children and app.viewport in right.children and app.timeline in right.children
    assert left.layout.max_width == f"{max(640, app.TOOLBAR_WIDTH) + app.TAB_CHROME}px"
    assert right.layout.flex == "0 0 auto"
    assert right.layout.width == f"{app.viewport.renderer.width + 4}px"
    c = app.sketch.canvas
    assert (c.layout.width, c.layout.height, c.layout.max_width) == ("100%", "auto", "640px")
    assert (c.width, c.height) == (640, 480)       # canvas pixels (stroke coordinates) unchanged


def test_tabs_are_built_when_first_opened():
    before = _widget_count()
    app = CreatorApp()
    at_start = _widget_count() - before
    assert app._built == {}
    slots = app.inputs.children[1:]
    assert len(slots) == len(app.LAZY_TABS)
    assert all("creator-tab-placeholder" in s.children[0]._dom_classes for s in slots)
    for title in app.LAZY_TABS:
        app.show_tab(title)
        panel = app.selected_panel
        assert app.tab_titles[app.inputs.selected_index] == title
        assert app.inputs.children[app.inputs.selected_index].children == (panel,)
    assert tuple(app.inputs.children[1:]) == tuple(slots)   # the tabs' boxes stay: only their content changes
    built = _widget_count() - before
    assert built > 2 * at_start, (at_start, built)   # most widgets live in the lazy tabs
    assert app.tab_titles == ["Sketch", *app.LAZY_TABS]


def test_a_panel_asked_for_by_code_is_built_into_its_tab_without_opening_it():
    app = CreatorApp()
    rig = app.rig_panel
    assert app.inputs.selected_index == 0
    assert app.inputs.children[app.tab_titles.index("Rig")].children == (rig,)
    assert app.rig_panel is rig                       # built once
    assert app.region_picker is not None and app.region_picker in app.right.children
    assert app.region_picker.layout.display == "none"
    app.show_tab("From photo")
    assert app.region_picker.layout.display == "flex"
    app.show_tab("Sketch")
    assert app.region_picker.layout.display == "none"


def test_no_two_buttons_share_a_label():
    app = CreatorApp()
    for title in app.LAZY_TABS:
        app.show_tab(title)
    seen = {}

    def walk(w):
        if isinstance(w, (W.Button, W.ToggleButton, W.FileUpload)) and w.description:
            seen.setdefault(w.description.lower(), []).append(w)
        for child in getattr(w, "children", ()):
            if isinstance(child, W.Widget):
                walk(child)

    walk(app)
    dups = {k: len(v) for k, v in seen.items() if len(v) > 1}
    assert not dups, f"buttons with the same label: {dups}"
