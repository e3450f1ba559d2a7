"""PointerWatch: drags end when the pointer leaves the view or its button is up; hover highlights.

Fake ipyevents payloads (as the browser sends them on the renderer) and fake picker
states drive the viewport's watch, its drag controllers, the ANIMA panel (markers and
gizmo) and the rig view's joints.
"""
from __future__ import annotations

import numpy as np
import pytest
import pythreejs as p3

from creator_nb.pipelines.rig.posing import joint_positions
from creator_nb.model.scene import Scene
from creator_nb.pipelines.anima.selection import ScreenView
from creator_nb.widgets.anima import RELEASE_ITERATIONS, AnimaPanel
from creator_nb.widgets.three import handle_material, hover_color
from creator_nb.widgets.view.drag import DragController
from creator_nb.widgets.view.gizmo import ACTIVE_COLOR, AXIS_COLORS
from creator_nb.widgets.view.pointer import PointerWatch
from creator_nb.widgets.view.viewport import Viewport

from ..rig_fixtures import rigged_tube
from ..anima.test_panel import _bar_file, _two_handles


def _dom(kind, x=10.0, y=10.0, buttons=1):
    """An ipyevents mouse event on the renderer."""
    return {"type": kind, "relativeX": x, "relativeY": y, "button": 0, "buttons": buttons}


def _pixel(vp, X):
    return ScreenView.of_viewport(vp).project(np.asarray(X, float).reshape(1, 3))[0][0]


@pytest.fixture
def simple():
    vp = Viewport(Scene(), width=200, height=200)
    log = {"drag": [], "release": []}
    hs = [p3.Mesh(p3.SphereBufferGeometry(radius=0.05), handle_material(), position=(0.5 * i, 0.0, 0.0))
          for i in range(3)]
    ctl = DragController(vp, hs, on_drag=lambda k, p: log["drag"].append((k, p.copy())),
                         on_release=lambda k, p: log["release"].append((k, None if p is None else p.copy())))
    return vp, ctl, hs, log


def _start(ctl, hs, key=1):
    ctl.handle({"type": "press", "object": hs[key], "point": hs[key].position})
    for x in (0.6, 0.7):
        ctl.handle({"type": "move", "object": ctl.plane, "point": (x, 0.2, 0.0)})


def test_a_move_with_no_button_ends_the_drag_at_the_last_point(simple):
    vp, ctl, hs, log = simple
    vp.mode.value = "edit"
    _start(ctl, hs)
    assert ctl.active == 1
    ctl.watch._on_dom_event(_dom("mousemove", buttons=1))      # still held: nothing ends
    assert ctl.active == 1 and not log["release"]
    ctl.watch._on_dom_event(_dom("mousemove", buttons=0))      # released where no picker saw it
    assert ctl.active is None and not ctl.plane.visible and ctl.ended_by == "buttons"
    assert len(log["release"]) == 1 and log["release"][0][0] == 1
    np.testing.assert_allclose(log["release"][0][1], (0.7, 0.2, 0.0))   # committed, not lost
    # the pointer wanders over the view with no button: the handle does not follow
    ctl.handle({"type": "move", "object": ctl.plane, "point": (0.9, 0.9, 0.0)})
    assert len(log["drag"]) == 2 and len(log["release"]) == 1


def test_leaving_the_view_ends_the_drag_and_coming_back_does_not_drag(simple):
    vp, ctl, hs, log = simple
    vp.mode.value = "edit"
    _start(ctl, hs, key=2)
    ctl.watch._on_dom_event(_dom("mouseleave", x=-1.0, y=50.0))
    assert ctl.active is None and ctl.ended_by == "leave" and not ctl.plane.visible
    # the handle went to where the pointer crossed the edge (the last pick may still be held back
    # in the browser), on the drag plane, and that is what the release committed
    end = log["release"][-1][1]
    np.testing.assert_allclose(log["drag"][-1][1], end)
    np.testing.assert_allclose(_pixel(vp, end), (-1.0, 50.0), atol=1e-6)
    np.testing.assert_allclose(end[2], hs[2].position[2], atol=1e-9)    # on the plane through the handle
    assert len(log["drag"]) == 3
    ctl.watch._on_dom_event(_dom("mouseenter", buttons=0))
    ctl.handle({"type": "move", "object": ctl.plane, "point": (0.1, 0.1, 0.0)})
    ctl.handle({"type": "release", "object": ctl.backdrop, "point": (0, 0, -200)})
    assert len(log["drag"]) == 3 and len(log["release"]) == 1
    # a normal drag afterwards still works and ends on its release
    _start(ctl, hs, key=0)
    ctl.handle({"type": "release", "object": ctl.plane, "point": (0.8, 0.2, 0.0)})
    assert ctl.ended_by == "release" and len(log["release"]) == 2


def test_a_move_sent_late_from_before_the_press_does_not_end_the_drag(simple):
    """ipyevents' throttle sends the last hover move (no button) up to its wait after it happened,
    so it can arrive after the press that started the drag; its time says it is old."""
    vp, ctl, hs, log = simple
    vp.mode.value = "edit"
    watch = ctl.watch
    watch._on_dom_event(dict(_dom("mousedown"), timeStamp=1000.0))
    _start(ctl, hs)
    watch._on_dom_event(dict(_dom("mousemove", buttons=0), timeStamp=990.0))   # before the press
    watch._on_dom_event(dict(_dom("mouseleave"), timeStamp=995.0))
    assert ctl.active == 1 and not log["release"]
    watch._on_dom_event(dict(_dom("mousemove", buttons=1), timeStamp=1030.0))
    watch._on_dom_event(dict(_dom("mousemove", buttons=0), timeStamp=1060.0))  # after it: the button is up
    assert ctl.active is None and ctl.ended_by == "buttons"
    # with no press time known, a move with no button ends a drag only once the button was seen held
    watch.down_time = None
    _start(ctl, hs)
    watch._on_dom_event(dict(_dom("mousemove", buttons=0), timeStamp=2000.0))
    assert ctl.active == 1
    watch._on_dom_event(dict(_dom("mousemove", buttons=1), timeStamp=2010.0))
    watch._on_dom_event(dict(_dom("mousemove", buttons=0), timeStamp=2020.0))
    assert ctl.active is None


def test_coming_back_with_the_button_held_keeps_a_drag_that_missed_its_leave(simple):
    vp, ctl, hs, _ = simple
    vp.mode.value = "edit"
    _start(ctl, hs)
    ctl.watch._on_dom_event(_dom("mouseenter", buttons=1))
    assert ctl.active == 1
    ctl.watch._on_dom_event(_dom("mouseenter", buttons=0))
    assert ctl.active is None and ctl.ended_by == "buttons"


def test_listeners_only_in_edit_mode_and_moves_only_when_needed(simple):
    vp, ctl, hs, _ = simple
    watch = ctl.watch
    assert watch is PointerWatch.of(vp)                       # one watch per viewport
    assert watch.events.watched_events == []                  # orbit mode: nothing is heard
    vp.mode.value = "edit"
    # no hover wanted (no on_hover): only the cheap boundary events
    assert watch.events.watched_events == ["mouseleave", "mouseenter", "mousedown"]
    _start(ctl, hs)
    assert "mousemove" in watch.events.watched_events         # the button's state, during the drag
    ctl.handle({"type": "release", "object": ctl.plane, "point": (0.8, 0.2, 0.0)})
    assert watch.events.watched_events == ["mouseleave", "mouseenter", "mousedown"]
    assert watch.events.throttle_or_debounce == "throttle" and watch.events.wait > 0
    vp.mode.value = "orbit"
    assert watch.events.watched_events == []
    ctl.close()
    assert ctl not in watch.controllers


# -- ANIMA: markers and the gizmo ----------------------------------------------------------

@pytest.fixture
def panel(tmp_path):
    p = AnimaPanel(Viewport(Scene()))
    path, _, _ = _bar_file(tmp_path)
    p.open_mesh(str(path))
    _two_handles(p)
    return p


def _press(panel, obj, point):
    state = {"object": f"IPY_MODEL_{obj.model_id}", "point": [float(c) for c in point]}
    panel.drag.press_picker.set_state(state)
    panel.gizmo.controller.press_picker.set_state(state)


def _move(ctl, point):
    ctl.move_picker.set_state({"object": f"IPY_MODEL_{ctl.plane.model_id}", "point": [float(c) for c in point]})


def test_a_handle_dragged_out_of_the_view_keeps_its_pose_and_gets_the_final_solve(panel, monkeypatch):
    vp = panel.viewport
    vp.mode.value = "edit"
    marker = panel.drag.handles["left end"]
    start = np.array(marker.position)
    _press(panel, marker, start)
    assert panel.drag.active == "left end"
    for k in range(1, 4):
        _move(panel.drag, start + [0.05 * k, 0.1 * k, 0.0])
    last = start + [0.15, 0.3, 0.0]
    iterations = []
    solve = panel.deformer.solve
    monkeypatch.setattr(panel.deformer, "solve", lambda: (iterations.append(panel.deformer.max_iter), solve())[1])
    PointerWatch.of(vp)._on_dom_event(_dom("mouseleave", *_pixel(vp, last)))   # it left right there
    assert panel.drag.active is None and not panel.drag.plane.visible
    assert iterations == [RELEASE_ITERATIONS]                 # the polish solve of a release
    np.testing.assert_allclose(panel._marker_world("left end"), last, atol=1e-9)
    np.testing.assert_allclose(marker.position, last, atol=1e-6)
    assert "left the view" in panel.status_text and "stays where you dragged it" in panel.status_text
    U = np.array(panel.U)
    _move(panel.drag, start - [0.3, 0.3, 0.0])                 # back over the view, no button held
    np.testing.assert_allclose(panel._marker_world("left end"), last, atol=1e-9)
    np.testing.assert_array_equal(panel.U, U)


def test_a_gizmo_arrow_drag_ends_on_a_move_without_button_and_stays_on_its_axis(panel):
    vp, g = panel.viewport, panel.gizmo
    vp.mode.value = "edit"
    start = np.asarray(panel._marker_world("left end"))
    s = g.scale_for_view()
    grab = start + [0.0, 0.6 * s, 0.0]
    _press(panel, g.parts["y"], grab)
    assert g.active_part == "y" and g._looks["y"][0].color == ACTIVE_COLOR
    _move(g.controller, grab + [0.1, 0.2, 0.0])
    moved = np.asarray(panel._marker_world("left end"))
    PointerWatch.of(vp)._on_dom_event(_dom("mousemove", buttons=0))
    assert g.active_part is None and g.controller.ended_by == "buttons"
    assert g._looks["y"][0].color == AXIS_COLORS["y"] and not g.axis_line.visible
    np.testing.assert_allclose(panel._marker_world("left end"), moved, atol=1e-9)
    np.testing.assert_allclose(moved[[0, 2]], start[[0, 2]], atol=1e-9)
    assert moved[1] > start[1] + 0.1
    assert "released outside the view" in panel.status_text


def test_hovering_lightens_what_a_press_would_grab(panel):
    vp, g = panel.viewport, panel.gizmo
    watch = PointerWatch.of(vp)
    marker = panel.drag.handles["left end"]
    base = marker.material.color
    centre = np.asarray(panel._marker_world("left end"))
    watch.hover_at(*_pixel(vp, centre))
    assert marker.material.color == base                       # orbit mode: no hover
    vp.mode.value = "edit"
    assert "mousemove" in watch.events.watched_events          # hover: throttled moves in edit mode
    s = g.scale_for_view()
    on_arrow = _pixel(vp, centre + [0.0, 0.6 * s, 0.0])
    watch._on_dom_event(_dom("mousemove", *on_arrow, buttons=0))
    assert g.hovered == "y" and panel.drag.hovered is None
    assert g._looks["y"][0].color == hover_color(AXIS_COLORS["y"]) and g._looks["x"][0].color == AXIS_COLORS["x"]
    on_square = _pixel(vp, centre + s * np.array([0.46, 0.46, 0.0]))   # the XY square faces the camera
    watch._on_dom_event(_dom("mousemove", *on_square, buttons=0))
    assert g.hovered == "xy" and g._looks["y"][0].color == AXIS_COLORS["y"]
    watch._on_dom_event(_dom("mousemove", *_pixel(vp, centre), buttons=0))   # the marker (the free centre)
    assert panel.drag.hovered == "left end" and g.hovered is None
    assert marker.material.color == hover_color(base)
    watch._on_dom_event(_dom("mousemove", 2.0, 2.0, buttons=0))               # empty corner
    assert panel.drag.hovered is None and marker.material.color == base
    watch._on_dom_event(_dom("mousemove", *on_arrow, buttons=0))
    _press(panel, g.parts["y"], centre + [0.0, 0.6 * s, 0.0])   # grabbing: held colour, not hover
    assert g._looks["y"][0].color == ACTIVE_COLOR and g.hovered is None
    n = watch.n_hover_tests
    watch._on_dom_event(_dom("mousemove", *on_square, buttons=1))   # no hover test during a drag
    assert watch.n_hover_tests == n
    watch._on_dom_event(_dom("mouseleave"))
    vp.mode.value = "orbit"
    assert watch.events.watched_events == [] and not g.group.visible


def test_an_arrow_pointing_at_the_camera_hovers_the_marker_it_hides(panel):
    vp, g = panel.viewport, panel.gizmo
    vp.mode.value = "edit"
    centre = np.asarray(panel._marker_world("left end"))
    # look 15 degrees off the X arrow (it shows) onto the marker: the ray through the centre meets
    # the arrow's pick cylinder before the marker, and a press there would drag the marker
    from .test_gizmo import _look_from
    _look_from(vp, centre + 3.0 * np.array([np.cos(np.radians(15)), np.sin(np.radians(15)), 0.0]), centre)
    vp.controls.target = tuple(centre)
    watch = PointerWatch.of(vp)
    origin, direction = watch.ray(*_pixel(vp, centre))
    arrow = [t for t, part in g.hits(origin, direction) if part is g.parts["x"]]
    marker = [t for t, _ in panel.drag.hits(origin, direction)]
    assert arrow and marker and arrow[0] < marker[0]
    watch.hover_at(*_pixel(vp, centre))
    assert panel.drag.hovered == "left end" and g.hovered is None


# -- rig joints ------------------------------------------------------------------------------

@pytest.fixture
def rig():
    scene = Scene()
    model = scene.add_model(rigged_tube())
    return Viewport(scene, width=200, height=200), model


def test_a_joint_dragged_out_of_the_view_keeps_the_pose_as_one_undo_step(rig):
    vp, model = rig
    vp.mode.value = "edit"
    ctl = vp.rig.controller_of(model)
    X = joint_positions(model.skeleton, model.pose)
    ctl.handle({"type": "press", "object": ctl.handles[2], "point": X[2]})
    for p in ([0.3, 0.95, 0.0], [0.6, 0.8, 0.0]):
        ctl.handle({"type": "move", "object": ctl.plane, "point": p})
    posed = model.pose.rotations.copy()
    ctl.watch._on_dom_event(_dom("mouseleave", *_pixel(vp, [0.6, 0.8, 0.0])))
    assert ctl.active is None and "left the view" in vp.rig.info.value
    np.testing.assert_allclose(model.pose.rotations, posed)
    assert not vp.rig.undo_button.disabled
    ctl.handle({"type": "move", "object": ctl.plane, "point": [-0.6, 0.8, 0.0]})   # back, no button
    np.testing.assert_allclose(model.pose.rotations, posed)
    assert vp.rig.undo() and model.pose.is_identity() and not vp.rig.undo()


def test_hover_lightens_draggable_joints_only(rig):
    vp, model = rig
    vp.mode.value = "edit"
    watch = PointerWatch.of(vp)
    handles = vp.rig.handles_of(model)
    X = joint_positions(model.skeleton, model.pose)
    before = [h.material.color for h in handles]
    watch._on_dom_event(_dom("mousemove", *_pixel(vp, X[2]), buttons=0))
    assert vp.rig.hovered == (id(model), 2)
    assert handles[2].material.color == hover_color(before[2])
    assert [h.material.color for h in handles[:2]] == before[:2]
    watch._on_dom_event(_dom("mousemove", *_pixel(vp, X[0]), buttons=0))   # the fixed root: not draggable
    assert vp.rig.hovered is None and [h.material.color for h in handles] == before
    vp.rig.move_root.value = True
    watch._on_dom_event(_dom("mousemove", *_pixel(vp, X[0]) + 0.5, buttons=0))
    assert vp.rig.hovered == (id(model), 0)
    watch._on_dom_event(_dom("mouseleave"))
    assert vp.rig.hovered is None
