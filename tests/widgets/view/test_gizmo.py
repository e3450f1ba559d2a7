"""TranslateGizmo in the ANIMA panel, driven by the picker states a browser sends.

A press reaches every press picker over the markers' group (the panel's and the
gizmo's), with the nearest object hit; moves reach the move picker of whichever
controller showed its drag plane, at the point where the mouse ray meets it.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from creator_nb.algorithms.pick.constrained_drag import ray_plane_intersection
from creator_nb.io.meshes import view_transform
from creator_nb.model.scene import Scene
from creator_nb.widgets.anima import AnimaPanel
from creator_nb.widgets.view.gizmo import ACTIVE_COLOR, AXIS_COLORS, TranslateGizmo
from creator_nb.widgets.view.viewport import Viewport

from ..anima.test_panel import _bar_file, _two_handles


@pytest.fixture
def panel(tmp_path):
    p = AnimaPanel(Viewport(Scene()))
    path, _, _ = _bar_file(tmp_path)
    p.open_mesh(str(path))
    _two_handles(p)
    return p


def _look_from(vp, position, target=(0.0, 0.0, 0.0)):
    """The camera pose a browser reports after orbiting: at ``position``, looking at ``target``."""
    p, t = np.asarray(position, float), np.asarray(target, float)
    back = (p - t) / np.linalg.norm(p - t)
    up = np.array([0.0, 1.0, 0.0]) if abs(back[1]) < 0.99 else np.array([0.0, 0.0, -1.0])
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    R = np.column_stack([right, np.cross(back, right), back])
    with vp.camera.hold_sync():
        vp.camera.position = tuple(p)
        vp.camera.quaternion = tuple(Rotation.from_matrix(R).as_quat())


def _press(panel, obj, point):
    """Every press picker over the markers sees the same nearest hit."""
    state = {"object": f"IPY_MODEL_{obj.model_id}", "point": [float(c) for c in point]}
    panel.drag.press_picker.set_state(state)
    panel.gizmo.controller.press_picker.set_state(state)


def _mouse_to(ctl, camera, aim):
    """The mouse over the world point ``aim``: the browser reports where that ray meets the drag plane."""
    n = Rotation.from_quat(ctl.plane.quaternion).apply([0, 0, 1])
    hit = ray_plane_intersection(camera, np.asarray(aim) - camera, ctl.plane.position, n)
    assert hit is not None
    ctl.move_picker.set_state({"object": f"IPY_MODEL_{ctl.plane.model_id}", "point": hit.tolist()})
    return hit


def _release(ctl, point):
    ctl.up_picker.set_state({"object": f"IPY_MODEL_{ctl.plane.model_id}", "point": list(point)})


def _world_centroid(panel, label):
    return np.asarray(panel._marker_world(label))


def test_the_gizmo_sits_on_the_selected_handle_in_edit_mode(panel):
    g = panel.gizmo
    assert g.label == "left end" and panel.handle_list.value == "left end"
    assert g.group in panel.markers.children
    assert not g.group.visible                              # orbit mode: nothing to drag
    panel.viewport.mode.value = "edit"
    assert g.group.visible
    np.testing.assert_allclose(g.group.position, panel.drag.handles["left end"].position)
    panel.handle_list.value = "right end"                   # the list's selection
    assert g.label == "right end"
    np.testing.assert_allclose(g.group.position, panel.drag.handles["right end"].position)
    left = panel.drag.handles["left end"]
    panel.viewport.mode.value = "orbit"
    _press(panel, left, left.position)                      # a click on a marker selects it
    assert g.label == "left end" and panel.handle_list.value == "left end"
    assert panel.drag.active is None and g.controller.active is None
    panel.remove_handle("left end")                         # the gizmo moves to what is left
    assert g.label == "right end"


@pytest.mark.parametrize("camera", [(0.0, 0.0, 3.6), (2.5, 1.4, 2.2), (-1.0, -2.5, 1.5), (3.0, 0.3, 0.0)])
def test_dragging_the_y_arrow_changes_only_y_and_deforms(panel, camera):
    vp, g = panel.viewport, panel.gizmo
    camera = np.asarray(camera)
    _look_from(vp, camera)
    vp.mode.value = "edit"
    panel.handle_list.value = "right end"
    m = panel.model
    V = np.array(m.V)
    start = _world_centroid(panel, "right end")
    s = g.scale_for_view()
    grab = start + [0.01 * s, 0.62 * s, -0.02 * s]          # on the Y arrow's pick cylinder
    _press(panel, g.parts["y"], grab)
    assert g.active_part == "y" and panel.drag.active is None   # the gizmo drags, not the marker
    assert g._looks["y"][0].color == ACTIVE_COLOR and g._looks["x"][0].color == AXIS_COLORS["x"]
    assert g.axis_line.visible
    plane_n = Rotation.from_quat(g.controller.plane.quaternion).apply([0, 0, 1])
    assert abs(plane_n[1]) < 1e-9                            # the drag plane contains the Y axis
    rng = np.random.default_rng(1)
    for k in range(1, 6):                                    # the mouse wanders off the axis
        hit = _mouse_to(g.controller, camera, grab + [0.0, 0.06 * k, 0.0] + 0.05 * rng.normal(size=3))
        now = _world_centroid(panel, "right end")
        np.testing.assert_allclose(now[[0, 2]], start[[0, 2]], atol=1e-9)
        np.testing.assert_allclose(g.group.position, panel.drag.handles["right end"].position)   # follows
    _release(g.controller, hit)                              # released where the last move was
    end = _world_centroid(panel, "right end")
    assert end[1] - start[1] > 0.15
    np.testing.assert_allclose(end[[0, 2]], start[[0, 2]], atol=1e-9)
    assert g.active_part is None and not g.axis_line.visible and g._looks["y"][0].color == AXIS_COLORS["y"]
    sc, off = view_transform(m)
    shown = panel.shown_vertices()
    right = m.handles.vertices("right end")
    np.testing.assert_allclose(shown[right].mean(0), (end - off) / sc, atol=1e-6)   # the mesh meets the handle
    mid = int(np.argmin(np.abs(V[:, 0] - V[:, 0].mean())))
    assert shown[mid, 1] > V[mid, 1] + 1e-3                  # and bends along, live
    assert np.array_equal(m.V, V) and "energy:" in panel.energy.value and "–" not in panel.energy.value


def test_a_plane_square_keeps_the_third_coordinate(panel):
    vp, g = panel.viewport, panel.gizmo
    camera = np.array([1.5, 2.5, 2.5])
    _look_from(vp, camera)
    vp.mode.value = "edit"
    start = _world_centroid(panel, "left end")
    s = g.scale_for_view()
    grab = start + [0.45 * s, 0.0, 0.45 * s]                 # the ZX square
    _press(panel, g.parts["zx"], grab)
    assert g.active_part == "zx"
    hit = _mouse_to(g.controller, camera, grab + [0.2, 0.3, -0.1])
    _release(g.controller, hit)
    end = _world_centroid(panel, "left end")
    assert abs(end[1] - start[1]) < 1e-9 and np.linalg.norm((end - start)[[0, 2]]) > 0.05


def test_the_marker_is_the_free_centre(panel):
    vp, g = panel.viewport, panel.gizmo
    vp.mode.value = "edit"
    marker = panel.drag.handles["left end"]
    start = np.array(marker.position)
    _press(panel, marker, start)
    assert panel.drag.active == "left end" and g.active_part is None
    panel.drag.move_picker.set_state({"object": f"IPY_MODEL_{panel.drag.plane.model_id}",
                                      "point": (start + [0.1, 0.2, 0.0]).tolist()})
    np.testing.assert_allclose(_world_centroid(panel, "left end"), start + [0.1, 0.2, 0.0], atol=1e-9)
    np.testing.assert_allclose(g.group.position, marker.position)


def test_about_the_same_size_on_screen(panel):
    vp, g = panel.viewport, panel.gizmo
    vp.mode.value = "edit"
    at = np.asarray(g.group.position)
    _look_from(vp, at + [0, 0, 3.0], at)
    near = g.scale_for_view()
    _look_from(vp, at + [0, 0, 6.0], at)
    assert g.scale_for_view() == pytest.approx(2 * near)
    np.testing.assert_allclose(g.group.scale, [2 * near] * 3)
    _look_from(vp, at + [0, 0, 0.05], at)                    # very close: the arrows stay off the marker
    assert g.scale_for_view() * 0.2 >= g.clearance


def test_arrows_seen_end_on_and_squares_seen_edge_on_hide(panel):
    vp, g = panel.viewport, panel.gizmo
    vp.mode.value = "edit"
    at = np.asarray(g.group.position)
    _look_from(vp, at + [0, 4.0, 0], at)                     # from straight above: along -y
    assert not g.parts["y"].visible and g.parts["x"].visible and g.parts["z"].visible
    assert g.parts["zx"].visible and not g.parts["xy"].visible and not g.parts["yz"].visible
    _look_from(vp, at + [1.0, 1.2, 3.0], at)
    assert all(p.visible for p in g.parts.values())


def test_a_standalone_gizmo_without_a_handle_refuses_drags():
    vp = Viewport(Scene(), width=200, height=200)
    moved = []
    g = TranslateGizmo(vp, on_drag=lambda label, p: moved.append(p), planes=False)
    assert set(g.parts) == {"x", "y", "z"} and g.group in vp.three.children
    vp.mode.value = "edit"
    g.controller.handle({"type": "press", "object": g.parts["x"], "point": (0.5, 0, 0)})
    assert g.active_part is None and not moved               # nothing attached
    import pythreejs as p3
    target = p3.Group(position=(1.0, 2.0, 3.0))
    g.attach("thing", target)
    g.controller.handle({"type": "press", "object": g.parts["x"], "point": (1.5, 2.0, 3.0)})
    g.controller.handle({"type": "move", "object": g.controller.plane, "point": (1.9, 2.7, 3.0)})
    np.testing.assert_allclose(moved[-1], (1.4, 2.0, 3.0))
    g.close()
    assert g.group not in vp.three.children and g.controller.press_picker not in vp.renderer.controls


def test_an_arrow_in_front_of_the_marker_yields_to_the_free_centre(panel):
    vp, g = panel.viewport, panel.gizmo
    vp.mode.value = "edit"
    at = np.asarray(g.group.position)
    camera = at + [0.6, 0.3, 3.0]                            # the Z arrow points almost at the camera
    _look_from(vp, camera, at)
    assert g.parts["z"].visible
    s = g.scale_for_view()
    ray = (at - camera) / np.linalg.norm(at - camera)
    # where the ray to the marker's centre first meets the Z arrow's pick cylinder (about)
    hit = camera + ray * (np.linalg.norm(at - camera) - 0.5 * s)
    _press(panel, g.parts["z"], hit)
    assert panel.drag.active == "left end" and g.active_part is None   # the marker's free drag
    panel.drag.handle({"type": "release", "object": None, "point": None})
    # a press on the same arrow away from the marker is the arrow's
    off = hit + 3 * g.clearance * np.array([1.0, 0.0, 0.0])
    _press(panel, g.parts["z"], off)
    assert g.active_part == "z" and panel.drag.active is None


def test_in_the_app_the_gizmo_shows_only_in_the_open_mesh_tab():
    from creator_nb.pipelines.anima.examples import label_person, person_model
    from creator_nb.widgets.app import CreatorApp
    app = CreatorApp()
    model = person_model(target_vertices=900)
    label_person(model)
    app.scene.set_models([model])
    app.viewport.mode.value = "edit"
    g = app.anima.gizmo
    assert g.label is not None and not g.group.visible          # another tab is open
    titles = [app.inputs.get_title(i) for i in range(len(app.inputs.children))]
    app.inputs.selected_index = titles.index("Open mesh")
    assert g.group.visible
    app.inputs.selected_index = 0
    assert not g.group.visible
