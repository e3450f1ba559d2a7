"""DragController: a drag from fake picker events, as a browser would send them."""
from __future__ import annotations

import numpy as np
import pythreejs as p3
import pytest

from creator_nb.model.scene import Scene
from creator_nb.widgets.three import SENTINEL, handle_material
from creator_nb.widgets.view.drag import DragController
from creator_nb.widgets.view.viewport import Viewport


def _handles(n=3):
    return [p3.Mesh(p3.SphereBufferGeometry(radius=0.05), handle_material(),
                    position=(0.5 * i, 0.0, 0.0)) for i in range(n)]


@pytest.fixture
def rig():
    vp = Viewport(Scene(), width=200, height=200)
    log = {"drag": [], "release": [], "select": []}
    hs = _handles()
    ctl = DragController(vp, hs, on_drag=lambda k, p: log["drag"].append((k, p.copy())),
                         on_release=lambda k, p: log["release"].append((k, p)),
                         on_select=lambda k: log["select"].append(k))
    return vp, ctl, hs, log


def test_pickers_and_surface_join_the_viewport(rig):
    vp, ctl, hs, _ = rig
    assert {ctl.press_picker, ctl.move_picker, ctl.up_picker} <= set(vp.renderer.controls)
    assert ctl.surface in vp.three.children and ctl.root in vp.three.children
    assert vp.mode.layout.display != "none"   # the toggle shows once something can be dragged
    assert ctl.press_picker.event == "mousedown" and ctl.move_picker.event == "mousemove"
    assert not ctl.plane.visible   # no plane, so moves send nothing until a drag starts
    ctl.close()
    assert ctl.press_picker not in vp.renderer.controls and ctl.surface not in vp.three.children


def test_orbit_mode_selects_but_does_not_drag(rig):
    vp, ctl, hs, log = rig
    assert vp.mode.value == "orbit" and vp.controls.enableRotate
    ctl.press_picker.set_state({"point": [0.5, 0.0, 0.05], "object": hs[1]})
    assert log["select"] == [1] and ctl.active is None and not ctl.plane.visible


def test_drag_through_picker_states(rig):
    vp, ctl, hs, log = rig
    vp.mode.value = "edit"
    assert vp.controls.enableRotate is False   # the orbit controls stop turning, stay enabled
    assert vp.controls.enabled
    ctl.press_picker.set_state({"point": [0.5, 0.01, 0.05], "object": hs[1]})
    assert ctl.active == 1 and ctl.plane.visible
    np.testing.assert_allclose(ctl.plane.position, (0.5, 0.01, 0.05))
    # the follow-up pickers were reset, so a move at any point registers
    assert tuple(ctl.move_picker.point) == SENTINEL
    for x in (0.6, 0.7, 0.8):
        ctl.move_picker.set_state({"point": [x, 0.2, 0.05], "object": ctl.plane})
    assert [k for k, _ in log["drag"]] == [1, 1, 1]
    np.testing.assert_allclose(log["drag"][-1][1], (0.8, 0.2, 0.05))
    ctl.up_picker.set_state({"point": [0.8, 0.2, 0.05], "object": ctl.plane})
    assert ctl.active is None and not ctl.plane.visible
    assert len(log["release"]) == 1 and log["release"][0][0] == 1
    np.testing.assert_allclose(log["release"][0][1], (0.8, 0.2, 0.05))
    assert len(log["drag"]) == 3   # the release at the last point is not a new drag step


def test_release_off_the_plane_ends_the_drag_at_the_last_point(rig):
    vp, ctl, hs, log = rig
    vp.mode.value = "edit"
    ctl.handle({"type": "press", "object": hs[0], "point": (0, 0, 0.05)})
    ctl.handle({"type": "move", "object": ctl.plane, "point": (0.1, 0.1, 0.05)})
    ctl.handle({"type": "move", "object": None, "point": (0, 0, 0)})   # left the plane: ignored
    ctl.handle({"type": "release", "object": ctl.backdrop, "point": (50, 3, -190)})
    assert len(log["drag"]) == 1
    np.testing.assert_allclose(log["release"][0][1], (0.1, 0.1, 0.05))


def test_a_missed_release_ends_at_the_next_press(rig):
    vp, ctl, hs, log = rig
    vp.mode.value = "edit"
    ctl.handle({"type": "press", "object": hs[0], "point": (0, 0, 0)})
    ctl.handle({"type": "move", "object": ctl.plane, "point": (0.3, 0, 0)})
    ctl.handle({"type": "press", "object": hs[2], "point": (1, 0, 0)})
    assert [k for k, _ in log["release"]] == [0] and ctl.active == 2


def test_press_on_nothing_or_refused(rig):
    vp, ctl, hs, log = rig
    vp.mode.value = "edit"
    ctl.handle({"type": "press", "object": None, "point": (0, 0, 0)})
    ctl.handle({"type": "press", "object": p3.Group(), "point": (0, 0, 0)})   # not a handle
    assert ctl.active is None
    ctl.on_press = lambda k, p: k != 0
    ctl.handle({"type": "press", "object": hs[0], "point": (0, 0, 0)})
    assert ctl.active is None and log["select"] == [0]
    ctl.handle({"type": "press", "object": hs[1], "point": (0.5, 0, 0)})
    assert ctl.active == 1
    with pytest.raises(ValueError):
        ctl.handle({"type": "wiggle"})


def test_plane_faces_the_camera(rig):
    vp, ctl, hs, _ = rig
    vp.mode.value = "edit"
    vp.camera.position = (3.0, 0.0, 0.0)   # looking along -x, not turned by a browser yet
    ctl.handle({"type": "press", "object": hs[0], "point": (0, 0, 0)})
    from scipy.spatial.transform import Rotation
    normal = Rotation.from_quat(ctl.plane.quaternion).apply([0, 0, 1])
    np.testing.assert_allclose(normal, (1, 0, 0), atol=1e-9)


def test_position_of_puts_the_plane_through_the_handle_centre():
    vp = Viewport(Scene(), width=100, height=100)
    hs = _handles(2)
    ctl = DragController(vp, {"a": hs[0], "b": hs[1]}, on_drag=lambda k, p: None,
                         position_of=lambda k: (9.0, 8.0, 7.0))
    vp.mode.value = "edit"
    ctl.handle({"type": "press", "object": hs[1], "point": (0.5, 0.05, 0)})
    assert ctl.active == "b"
    np.testing.assert_allclose(ctl.plane.position, (9, 8, 7))


def test_a_constrained_drag_reports_points_on_its_axis():
    from creator_nb.pipelines.pick import DragConstraint
    from scipy.spatial.transform import Rotation
    vp = Viewport(Scene(), width=100, height=100)
    hs = _handles(2)
    got = []
    ctl = DragController(vp, {"a": hs[0], "b": hs[1]}, on_drag=lambda k, p: got.append(p.copy()),
                         on_release=lambda k, p: got.append(("end", p)),
                         position_of=lambda k: (0.5, 0.0, 0.0),
                         constrain=lambda k, grab: DragConstraint("axis", (0.0, 0.0, 1.0), (0.5, 0.0, 0.0),
                                                                  tuple(grab)) if k == "b" else None)
    vp.mode.value = "edit"
    vp.camera.position = (0.5, 2.0, 0.0)    # looking down -y at the handle
    ctl.handle({"type": "press", "object": hs[1], "point": (0.5, 0.0, 0.1)})
    assert ctl.constraint is not None and ctl.constraint.kind == "axis"
    normal = Rotation.from_quat(ctl.plane.quaternion).apply([0, 0, 1])
    np.testing.assert_allclose(normal, (0, 1, 0), atol=1e-9)   # contains the z axis, faces the camera
    ctl.handle({"type": "move", "object": ctl.plane, "point": (0.9, 0.0, 0.4)})
    np.testing.assert_allclose(got[-1], (0.5, 0.0, 0.3))       # moved by the grab's z offset only
    ctl.handle({"type": "release", "object": ctl.plane, "point": (0.7, 0.0, 0.6)})
    assert got[-1][0] == "end" and ctl.constraint is None
    np.testing.assert_allclose(got[-1][1], (0.5, 0.0, 0.5))
    ctl.handle({"type": "press", "object": hs[0], "point": (0.0, 0.0, 0.0)})   # unconstrained: as before
    ctl.handle({"type": "move", "object": ctl.plane, "point": (0.2, 0.3, 0.1)})
    np.testing.assert_allclose(got[-1], (0.2, 0.3, 0.1))
