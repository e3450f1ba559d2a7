"""AnimaPanel's lasso: fake ipyevents mouse events into the panel's one handler, assertions on the selection."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from creator_nb.io.meshes import view_transform
from creator_nb.model.scene import Scene
from creator_nb.pipelines.anima.selection import ScreenView
from creator_nb.widgets.anima import AnimaPanel
from creator_nb.widgets.view.lasso import LASSO_EVENTS, PRESS_EVENTS
from creator_nb.pictures.view_setup import DEFAULT_CAMERA
from creator_nb.widgets.view.viewport import Viewport


def _obj_bytes(V, F):
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in V]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in F]
    return ("\n".join(lines) + "\n").encode()


@pytest.fixture
def panel(tmp_path):
    """The panel with a bar opened from a file far from the origin and large (shown fitted)."""
    m = trimesh.creation.box(extents=(2.0, 0.4, 0.4))
    for _ in range(3):
        m = m.subdivide()
    path = tmp_path / "bar.obj"
    path.write_bytes(_obj_bytes(np.asarray(m.vertices) * 10.0 + (50.0, 0, 0), m.faces))
    p = AnimaPanel(Viewport(Scene()))
    assert p.open_mesh(str(path))
    return p


def _world(panel):
    return panel._to_world(panel.model.V)


def _screen(panel, X):
    return ScreenView.of_viewport(panel.viewport).project(X)[0]


def _box_around(panel, X, margin=6.0):
    xy = _screen(panel, X)
    (x0, y0), (x1, y1) = xy.min(0) - margin, xy.max(0) + margin
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def _raw(kind, x, y, panel, **mods):
    """An ipyevents mouse event on the renderer (positions are whole pixels, as ipyevents rounds them)."""
    r = panel.viewport.renderer
    return {"type": kind, "relativeX": round(x), "relativeY": round(y), "button": 0,
            "buttons": 0 if kind == "mouseup" else 1, "boundingRectWidth": r.width,
            "boundingRectHeight": r.height + 3, "shiftKey": mods.get("shift", False),
            "ctrlKey": mods.get("ctrl", False), "altKey": mods.get("alt", False), "metaKey": False}


def _draw(panel, points, **mods):
    """Press at the first point, move through the others, release at the first: as a browser sends it."""
    tool = panel.lasso
    tool._on_dom_event(_raw("mousedown", *points[0], panel, **mods))
    for p in points[1:]:
        tool._on_dom_event(_raw("mousemove", *p, panel, **mods))
    tool._on_dom_event(_raw("mouseup", *points[0], panel, **mods))


def _normal(panel, axis, sign):
    V = panel.model.V
    c = V[:, axis]
    return np.isclose(c, c.max() if sign > 0 else c.min())


def test_lasso_mode_stops_the_orbit_and_listens_only_while_on(panel):
    vp = panel.viewport
    # only presses are heard while off (no hover traffic), so the first press after turning it on counts
    assert set(panel.lasso.events.watched_events) == set(PRESS_EVENTS) and vp.controls.enableRotate
    panel.lasso.toggle.value = True
    assert not vp.controls.enableRotate and set(panel.lasso.events.watched_events) == set(LASSO_EVENTS)
    assert vp.controls.enabled                          # never toggled: three r97 would lose a mouse-up
    panel.lasso.toggle.value = False
    assert vp.controls.enableRotate and set(panel.lasso.events.watched_events) == set(PRESS_EVENTS)
    # the edit mode (dragging handles) and the lasso exclude each other
    vp.mode.value = "edit"
    panel.lasso.toggle.value = True
    assert vp.mode.value == "orbit" and not vp.controls.enableRotate
    vp.mode.value = "edit"
    assert not panel.lasso.on and not vp.controls.enableRotate
    vp.mode.value = "orbit"
    assert vp.controls.enableRotate
    # another tab opened: the lasso ends and the view turns again
    panel.lasso.toggle.value = True
    panel.active = False
    assert not panel.lasso.on and vp.controls.enableRotate


def test_events_go_through_the_panels_handler(panel, monkeypatch):
    seen = []
    original = panel.handle
    monkeypatch.setattr(panel.lasso, "route", lambda e: (seen.append(e["phase"]), original(e)))
    panel.lasso.toggle.value = True
    V = _world(panel)
    _draw(panel, _box_around(panel, V[panel.model.V[:, 0] > 55]))
    assert seen == ["down", "move", "move", "move", "up"] and panel.selection


def test_lasso_selects_the_visible_end_then_add_handle(panel):
    panel.lasso.toggle.value = True
    V = panel.model.V
    right = V[:, 0] >= 55.0 - 1e-9
    _draw(panel, _box_around(panel, _world(panel)[right]))
    sel = np.asarray(panel.selection)
    front = _normal(panel, 2, +1)
    assert len(sel) and front[sel].all() and (V[sel, 0] >= 55.0 - 1e-9).all()
    assert set(np.flatnonzero(front & right)) == set(sel.tolist())
    assert "visible only" in panel.status_text and panel.status.value.count("data-kind='ok'")
    shown = np.asarray(panel.pick_marker.geometry.attributes["position"].array)
    np.testing.assert_allclose(shown, _world(panel)[sel], atol=1e-5)        # the pick markers show it
    assert panel.pick_marker.visible
    panel.label.value = "right end"
    assert panel.add_handle()
    assert sorted(panel.model.handles.vertices("right end").tolist()) == sorted(sel.tolist())
    assert panel.selection == []


def test_through_selects_the_hidden_side_too(panel):
    panel.lasso.toggle.value = True
    panel.lasso.through.value = True
    V = panel.model.V
    right = V[:, 0] >= 55.0 - 1e-9
    _draw(panel, _box_around(panel, _world(panel)[right]))
    assert set(panel.selection) == set(np.flatnonzero(right).tolist())
    assert _normal(panel, 2, -1)[panel.selection].any() and "through the mesh" in panel.status_text


def test_a_wireframe_view_selects_through(panel):
    panel.visual.value = "wireframe"
    panel.lasso.toggle.value = True
    right = panel.model.V[:, 0] >= 55.0 - 1e-9
    _draw(panel, _box_around(panel, _world(panel)[right]))
    assert set(panel.selection) == set(np.flatnonzero(right).tolist())


def test_shift_adds_ctrl_and_alt_subtract_and_the_mode_buttons(panel):
    panel.lasso.toggle.value = True
    V, W = panel.model.V, _world(panel)
    front = _normal(panel, 2, +1)
    right, left = V[:, 0] >= 55.0 - 1e-9, V[:, 0] <= 45.0 + 1e-9
    _draw(panel, _box_around(panel, W[right]))
    first = list(panel.selection)
    _draw(panel, _box_around(panel, W[left]), shift=True)
    assert panel.selection[:len(first)] == first
    assert set(panel.selection) == set(np.flatnonzero(front & (right | left)).tolist())
    assert "added" in panel.status_text
    tip = V[:, 0] >= 57.5 - 1e-9
    _draw(panel, _box_around(panel, W[tip]), ctrl=True)
    assert set(panel.selection) == set(np.flatnonzero(front & ((right & ~tip) | left)).tolist())
    assert "removed" in panel.status_text
    _draw(panel, _box_around(panel, W[left]), alt=True)
    assert set(panel.selection) == set(np.flatnonzero(front & right & ~tip).tolist())
    panel.lasso.mode.value = "add"
    _draw(panel, _box_around(panel, W[tip]))
    assert set(panel.selection) == set(np.flatnonzero(front & right).tolist())
    panel.lasso.mode.value = "replace"
    _draw(panel, _box_around(panel, W[left]))
    assert set(panel.selection) == set(np.flatnonzero(front & left).tolist())


def test_pointer_positions_are_canvas_pixels_whatever_the_elements_width(panel):
    # the renderer's element spans its container; the canvas sits at its corner, unscaled
    panel.lasso.toggle.value = True
    right = panel.model.V[:, 0] >= 55.0 - 1e-9
    box = _box_around(panel, _world(panel)[right])
    tool = panel.lasso
    wide = lambda kind, p: dict(_raw(kind, *p, panel), boundingRectWidth=650.0, boundingRectHeight=423.0)
    tool._on_dom_event(wide("mousedown", box[0]))
    for p in box[1:]:
        tool._on_dom_event(wide("mousemove", p))
    tool._on_dom_event(wide("mouseup", box[0]))
    assert set(panel.selection) == set(np.flatnonzero(_normal(panel, 2, +1) & right).tolist())


def test_bad_lassos_keep_the_selection_and_say_why(panel):
    panel.lasso.toggle.value = True
    right = panel.model.V[:, 0] >= 55.0 - 1e-9
    _draw(panel, _box_around(panel, _world(panel)[right]))
    before = list(panel.selection)
    _draw(panel, [(100, 100)])                                   # a click
    assert panel.selection == before and "at least 3" in panel.status_text
    assert "unchanged" in panel.status_text
    _draw(panel, [(100, 100), (150, 150), (200, 200)])           # a stroke: no area
    assert panel.selection == before and "line" in panel.status_text
    _draw(panel, [(5, 5), (60, 5), (60, 60), (5, 60)])           # empty space
    assert panel.selection == before and "encloses no visible vertex" in panel.status_text
    assert "through" in panel.status_text


def test_a_self_crossing_lasso_selects_both_lobes(panel):
    from matplotlib.path import Path
    panel.lasso.toggle.value = True
    V, W = panel.model.V, _world(panel)
    front = _normal(panel, 2, +1)
    (x0, y0), _, (x1, y1), _ = _box_around(panel, W, margin=10.0)
    # a bow tie over the whole bar: its diagonals cross in the middle
    tie = [(x0, y0), (x1, y1), (x1, y0), (x0, y1)]
    _draw(panel, tie)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    xy = _screen(panel, W)
    lobes = (Path([(x0, y0), (cx, cy), (x0, y1)]).contains_points(xy)
             | Path([(x1, y0), (cx, cy), (x1, y1)]).contains_points(xy))
    clear = np.abs(xy[:, 0] - cx) > 4          # away from the crossing, where a pixel decides
    sel = np.zeros(len(V), bool)
    sel[panel.selection] = True
    assert (lobes & front & clear).sum() > 20
    np.testing.assert_array_equal(sel[clear], (lobes & front)[clear])


def test_circling_twice_keeps_the_region(panel):
    panel.lasso.toggle.value = True
    right = panel.model.V[:, 0] >= 55.0 - 1e-9
    box = _box_around(panel, _world(panel)[right])
    _draw(panel, box + box[:1] + box[1:])      # round the right end twice (winding 2: non-zero rule)
    assert set(panel.selection) == set(np.flatnonzero(_normal(panel, 2, +1) & right).tolist())


def test_the_outline_is_drawn_while_dragging(panel):
    tool = panel.lasso
    tool.toggle.value = True
    pts = [(100, 100), (300, 110), (320, 300), (90, 280)]
    tool._on_dom_event(_raw("mousedown", *pts[0], panel))
    for p in pts[1:]:
        tool._on_dom_event(_raw("mousemove", *p, panel))
    assert tool.drawing and tool.line.visible
    X = np.asarray(tool.line.geometry.attributes["position"].array, dtype=float)
    np.testing.assert_allclose(_screen(panel, X[:4]), pts, atol=1e-3)     # it lies under the pointer
    tool._on_dom_event(_raw("mouseup", *pts[0], panel))
    assert not tool.drawing and not tool.line.visible


def test_what_does_not_start_a_lasso(panel):
    tool = panel.lasso
    box = _box_around(panel, _world(panel))
    tool._on_dom_event(_raw("mousedown", *box[0], panel))          # lasso off: the view orbits
    assert not tool.drawing
    tool.toggle.value = True
    right_button = dict(_raw("mousedown", *box[0], panel), button=2)
    tool._on_dom_event(right_button)                                # the right button pans
    assert not tool.drawing
    tool._on_dom_event(_raw("mousemove", *box[1], panel))           # moves without a press
    assert not tool.drawing and panel.selection == []
    panel.active = True
    tool.toggle.value = True
    panel.active = False                                            # another tab
    tool.toggle.value = True
    tool._on_dom_event(_raw("mousedown", *box[0], panel))
    assert not tool.drawing


def test_a_release_outside_the_view_ends_the_lasso(panel):
    tool = panel.lasso
    tool.toggle.value = True
    right = panel.model.V[:, 0] >= 55.0 - 1e-9
    box = _box_around(panel, _world(panel)[right])
    tool._on_dom_event(_raw("mousedown", *box[0], panel))
    for p in box[1:]:
        tool._on_dom_event(_raw("mousemove", *p, panel))
    tool._on_dom_event(_raw("mouseleave", *box[0], panel))
    assert not tool.drawing and panel.selection
    assert panel.status_text.startswith("The pointer left the view, so the lasso closed at its edge.")
    assert "selected" in panel.status_text
    # a move with no button held (released where the view could not see it) ends it too
    panel.clear_selection()
    tool._on_dom_event(_raw("mousedown", *box[0], panel))
    for p in box[1:]:
        tool._on_dom_event(_raw("mousemove", *p, panel))
    tool._on_dom_event(dict(_raw("mousemove", *box[0], panel), buttons=0))
    assert not tool.drawing and panel.selection
    assert "closed at the last point seen" in panel.status_text


def test_a_hover_move_sent_late_after_the_press_does_not_end_the_lasso(panel):
    tool = panel.lasso
    tool.toggle.value = True
    right = panel.model.V[:, 0] >= 55.0 - 1e-9
    box = _box_around(panel, _world(panel)[right])
    tool._on_dom_event(dict(_raw("mousedown", *box[0], panel), timeStamp=500.0))
    tool._on_dom_event(dict(_raw("mousemove", *box[0], panel), buttons=0, timeStamp=480.0))   # the throttle's late one
    assert tool.drawing
    for k, p in enumerate(box[1:]):
        tool._on_dom_event(dict(_raw("mousemove", *p, panel), timeStamp=520.0 + 20 * k))
    tool._on_dom_event(dict(_raw("mouseup", *box[0], panel), timeStamp=600.0))
    assert not tool.drawing and panel.selection


def test_a_press_while_the_listeners_are_on_their_way_still_starts_the_lasso(panel):
    """The toggle's value reaches the kernel before a later press (messages keep their order); the
    press listener was on all along, only the moves before the move listener arrived are missing."""
    tool = panel.lasso
    right = panel.model.V[:, 0] >= 55.0 - 1e-9
    box = _box_around(panel, _world(panel)[right])
    tool._on_dom_event(_raw("mousedown", *box[0], panel))     # lasso off: a press is heard and ignored
    assert not tool.drawing and tool.n_events == 1
    tool.toggle.value = True
    tool._on_dom_event(_raw("mousedown", *box[0], panel))     # right after the toggle: no move listener yet
    assert tool.drawing
    (x0, y0), (x1, _) = box[0], box[1]
    first_edge = [(x0 + (x1 - x0) * k / 8, y0) for k in range(1, 8)]
    for p in first_edge[4:] + box[1:]:                        # the first moves along the top edge were missed
        tool._on_dom_event(_raw("mousemove", *p, panel))
    tool._on_dom_event(_raw("mouseup", *box[0], panel))
    assert not tool.drawing
    front = _normal(panel, 2, +1)
    assert set(panel.selection) == set(np.flatnonzero(front & right).tolist())

def test_the_lasso_selects_on_the_deformed_shape(panel):
    V = panel.model.V
    s, _ = view_transform(panel.model)
    left, right = int(np.argmin(V[:, 0] + V[:, 1] + V[:, 2])), int(np.argmax(V[:, 0] - V[:, 1] + V[:, 2]))
    for v, lab in ((left, "left"), (right, "right")):
        panel.selection = [v]
        panel.add_handle(lab)
    panel.drag_to("right", np.array(panel.drag.handles["right"].position) + [0, 0.6, 0])
    U = panel.U
    assert U[right, 1] > V[right, 1] + 0.5 / s
    lifted = np.flatnonzero(U[:, 1] > V[:, 1].max() + 0.2 / s)        # only the bent end is up there
    assert len(lifted)
    panel.lasso.toggle.value = True
    panel.lasso.through.value = True
    _draw(panel, _box_around(panel, panel._to_world(U[lifted]), margin=2.0))
    assert set(lifted) <= set(panel.selection)
    assert (U[panel.selection, 1] > V[:, 1].max()).all()


def test_no_mesh_no_lasso():
    panel = AnimaPanel(Viewport(Scene()))
    panel.lasso.toggle.value = True
    _draw(panel, [(10, 10), (100, 10), (100, 100)])
    assert panel.selection == [] and "Open a mesh" in panel.status_text


def _touch(kind, x, y, fingers=1):
    """An ipyevents touch event: positions are per touch, in changedTouches."""
    t = {"identifier": 0, "relativeX": round(x), "relativeY": round(y), "clientX": 0, "clientY": 0}
    return {"type": kind, "event": kind, "changedTouches": [t], "targetTouches": [t] * fingers,
            "touches": [t] * fingers, "altKey": False, "ctrlKey": False, "metaKey": False, "shiftKey": False}


def test_a_finger_draws_a_lasso_and_a_second_one_cancels_it(panel):
    tool = panel.lasso
    tool.toggle.value = True
    right = panel.model.V[:, 0] >= 55.0 - 1e-9
    box = _box_around(panel, _world(panel)[right])
    tool._on_dom_event(_touch("touchstart", *box[0]))
    for p in box[1:]:
        tool._on_dom_event(_touch("touchmove", *p))
    tool._on_dom_event(_touch("touchend", *box[0]))
    expected = set(np.flatnonzero(_normal(panel, 2, +1) & right).tolist())
    assert set(panel.selection) == expected
    panel.lasso.mode.value = "add"
    tool._on_dom_event(_touch("touchstart", *box[0]))
    tool._on_dom_event(_touch("touchmove", *box[1]))
    tool._on_dom_event(_touch("touchstart", *box[2], fingers=2))      # a pinch begins
    assert not tool.drawing and "cancelled" in panel.status_text
    tool._on_dom_event(_touch("touchend", *box[2]))
    assert set(panel.selection) == expected


def test_another_button_cancels_the_lasso(panel):
    tool = panel.lasso
    tool.toggle.value = True
    box = _box_around(panel, _world(panel))
    tool._on_dom_event(_raw("mousedown", *box[0], panel))
    tool._on_dom_event(_raw("mousemove", *box[1], panel))
    tool._on_dom_event(dict(_raw("mousedown", *box[1], panel), button=2))
    assert not tool.drawing and not tool.line.visible and "cancelled" in panel.status_text
    tool._on_dom_event(_raw("mouseup", *box[1], panel))
    assert panel.selection == []


def test_in_the_app_another_tab_ends_the_lasso(tmp_path):
    from creator_nb.widgets.app import CreatorApp
    app = CreatorApp()
    titles = [app.inputs.get_title(i) for i in range(len(app.inputs.children))]
    app.inputs.selected_index = titles.index("Open mesh")
    panel = app.anima
    assert panel.lasso in panel.children                      # the lasso row is in the panel
    panel.lasso.toggle.value = True
    assert not app.viewport.controls.enableRotate
    app.inputs.selected_index = titles.index("Sketch")
    assert not panel.lasso.on and app.viewport.controls.enableRotate


def test_a_lasso_over_a_handle_says_so(panel):
    V = panel.model.V
    tip = int(np.argmax(V[:, 0] + V[:, 1] + V[:, 2]))          # a front corner of the right end
    panel.selection = [tip]
    assert panel.add_handle("tip")
    panel.lasso.toggle.value = True
    right = V[:, 0] >= 55.0 - 1e-9
    _draw(panel, _box_around(panel, _world(panel)[right]))
    assert tip in panel.selection
    assert "1 of them belong to 'tip'" in panel.status_text and "data-kind='warn'" in panel.status.value
    _draw(panel, _box_around(panel, _world(panel)[[tip]], margin=3.0), ctrl=True)
    assert tip not in panel.selection and "data-kind='ok'" in panel.status.value
    panel.label.value = "end"
    assert panel.add_handle()


def test_an_early_press_that_turned_the_view_puts_the_camera_back(panel):
    """A press heard before any lasso move may have reached the orbit controls before
    enableRotate=False did: the turn the browser reports after is undone (the selection was
    made with the camera the user pressed in); later reports, and the kernel's own moves, stay."""
    tool, cam = panel.lasso, panel.viewport.camera
    right = panel.model.V[:, 0] >= 55.0 - 1e-9
    box = _box_around(panel, _world(panel)[right])
    tool.toggle.value = True
    at_press = tuple(cam.position)
    _draw(panel, box)                                        # the press came before any move was heard
    assert panel.selection
    turned = [at_press[0] + 0.3, at_press[1] + 0.2, at_press[2]]
    cam.set_state({"position": turned})                      # the orbit's end, from the browser
    np.testing.assert_allclose(cam.position, at_press)
    cam.set_state({"position": turned})                      # a later report (a pan or zoom) stays
    np.testing.assert_allclose(cam.position, turned)
    # once moves were heard the listeners (and enableRotate) had arrived: nothing is undone
    tool.toggle.value = False
    tool.toggle.value = True
    tool._on_dom_event(_raw("mousemove", *box[0], panel))
    before = tuple(cam.position)
    _draw(panel, box)
    cam.set_state({"position": [before[0] - 0.2, before[1], before[2]]})
    np.testing.assert_allclose(cam.position, [before[0] - 0.2, before[1], before[2]])
    # nor a camera the kernel moves itself
    tool.toggle.value = False
    tool.toggle.value = True
    _draw(panel, box)
    panel.viewport.reset_view()
    np.testing.assert_allclose(cam.position, DEFAULT_CAMERA.position)
