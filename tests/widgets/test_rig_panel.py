"""RigPanel (the app's Rig step): template joints clicked on the model, spheres linked into chains,
weights, then dragging; bad input goes to the status line and loses nothing."""
from __future__ import annotations

import numpy as np
import pytest

from creator_nb.posing import joint_positions
from creator_nb.rigging import PLACED_JOINTS
from creator_nb.widgets import CreatorApp
from creator_nb.widgets.drag import SENTINEL

#: Where a person would click on the bear, in units of its half-extent from its centre
#: (x to the viewer's right = the character's own left).
BEAR_CLICKS = {
    "head": (0.0, 0.75), "neck": (0.0, 0.35), "pelvis": (0.0, -0.35),
    "left_shoulder": (0.4, 0.2), "right_shoulder": (-0.4, 0.2),
    "left_hand": (0.8, -0.1), "right_hand": (-0.8, -0.1),
    "left_foot": (0.45, -0.85), "right_foot": (-0.45, -0.85),
}


@pytest.fixture(scope="module")
def bear_app():
    return CreatorApp.with_example("bear", make=True)


@pytest.fixture
def app(bear_app):
    m = bear_app.scene.models[0]
    with m.hold_trait_notifications():
        m.skeleton, m.pose, m.W = None, None, None
    bear_app.rig_panel.clear_placed()
    bear_app.rig_panel.method.value = "template"
    bear_app.viewport.mode.value = "orbit"
    return bear_app


def _click_point(model, name):
    V = model.V
    c, h = (V.max(0) + V.min(0)) / 2, (V.max(0) - V.min(0)) / 2
    fx, fy = BEAR_CLICKS[name]
    return np.array([c[0] + fx * h[0], c[1] + fy * h[1], V[:, 2].max()])


def test_the_app_has_a_rig_step(app):
    titles = [app.inputs.get_title(i) for i in range(len(app.inputs.children))]
    assert titles[-1] == "Rig" and app.inputs.children[-1] is app.rig_panel
    assert app.rig_panel.next_joint == "head" and "head" in app.rig_panel.prompt.value


def test_template_joints_clicked_on_the_model_then_rig_then_drag(app):
    panel, model = app.rig_panel, app.scene.models[0]
    app.viewport.mode.value = "edit"
    for name in PLACED_JOINTS:
        # as the browser sends a click on the model: the picker's point and object
        panel.place_picker.set_state({"point": list(_click_point(model, name)),
                                      "object": app.viewport.mesh_of(model)})
    assert list(panel.placed) == list(PLACED_JOINTS) and panel.next_joint is None
    # each placed joint went half-way through the model, not onto its front surface
    assert all(abs(p[2]) < 0.5 * model.V[:, 2].max() for p in panel.placed.values())
    assert len(panel.markers.children) == 9
    assert panel.rig(), app.status
    assert model.is_rigged and model.skeleton.k == 18 and model.pose.is_identity()
    assert "Rigged" in app.status and app.viewport.mode.value == "edit"
    assert type(app.viewport.mesh_of(model)).__name__ == "SkinnedMesh"
    np.testing.assert_allclose(model.W.sum(axis=1), 1, atol=1e-9)
    # drag the left hand down through the rig view's controller
    j = model.skeleton.index("left_hand")
    X = joint_positions(model.skeleton, model.pose)
    ctl = app.viewport.rig.controller_of(model)
    ctl.handle({"type": "press", "object": ctl.handles[j], "point": X[j]})
    s = model.skeleton.index("left_shoulder")
    from scipy.spatial.transform import Rotation
    target = X[s] + Rotation.from_euler("z", -50, degrees=True).apply(0.9 * (X[j] - X[s]))   # within reach
    ctl.handle({"type": "move", "object": ctl.plane, "point": target})
    ctl.handle({"type": "release", "object": ctl.plane, "point": target})
    X2 = joint_positions(model.skeleton, model.pose)
    assert np.linalg.norm(X2[j] - target) < 0.05 * np.linalg.norm(X[j] - target)
    np.testing.assert_allclose(X2[s], X[s])   # the shoulder stays; the elbow bends
    bones = app.viewport.rig.bones_of(model)
    np.testing.assert_allclose([b.quaternion for b in bones], model.pose.rotations, atol=1e-12)
    assert model.can_undo_pose


def test_clicks_in_orbit_mode_do_not_place(app):
    panel, model = app.rig_panel, app.scene.models[0]
    panel.place_picker.set_state({"point": list(_click_point(model, "head")), "object": app.viewport.mesh_of(model)})
    assert panel.placed == {}
    assert tuple(panel.place_picker.point) != SENTINEL


def test_eight_of_nine_joints_is_an_error_that_loses_nothing(app):
    panel, model = app.rig_panel, app.scene.models[0]
    for name in PLACED_JOINTS[:-1]:
        panel.on_model_click(_click_point(model, name))
    V = model.V.copy()
    assert not panel.rig()
    assert panel.last_kind == "error" and "not placed" in app.status and PLACED_JOINTS[-1] in app.status
    assert model.skeleton is None and model.W is None
    np.testing.assert_array_equal(model.V, V)
    assert len(panel.placed) == 8          # the eight stay; place the last one and rig
    panel.on_model_click(_click_point(model, PLACED_JOINTS[-1]))
    assert panel.rig()


def test_undo_and_clear_placed_joints(app):
    panel, model = app.rig_panel, app.scene.models[0]
    panel.on_model_click(_click_point(model, "head"))
    panel.on_model_click(_click_point(model, "neck"))
    panel.unplace()
    assert list(panel.placed) == ["head"] and panel.next_joint == "neck"
    panel.clear_placed()
    assert panel.placed == {} and panel.markers.children == ()


def test_auto_rig_spheres_linked_by_dragging_across_them(app):
    panel, model = app.rig_panel, app.scene.models[0]
    panel.method.value = "spheres"
    assert not panel.rig() and "spheres" in app.status.lower()   # no spheres yet
    panel.n_spheres.value = 8
    sm = panel.make_spheres()
    assert sm is not None and len(sm) == 8 and len(panel.linker.meshes) == 8
    assert app.viewport.mode.value == "edit"
    assert not panel.rig() and "link" in app.status.lower()      # no bones yet
    # a vertical chain: the spheres ordered by height, dragged across from the top
    order = [int(i) for i in np.argsort(-sm.centers[:, 1])[:3]]
    ctl = panel.linker.controller
    ctl.handle({"type": "press", "object": panel.linker.meshes[order[0]], "point": sm.centers[order[0]]})
    cam = np.asarray(app.viewport.camera.position, float)
    for i in order[1:]:
        # a point on the drag plane in front of the sphere, on the camera's ray through its centre
        p = cam + 0.5 * (sm.centers[i] - cam)
        ctl.handle({"type": "move", "object": ctl.plane, "point": p})
    ctl.handle({"type": "release", "object": ctl.plane, "point": p})
    assert panel.linker.chains == [order]
    assert len(panel.linker.links.children) == 2
    assert panel.rig(), app.status
    assert model.is_rigged and model.skeleton.k == 3
    np.testing.assert_allclose(model.skeleton.J, sm.centers[order])
    assert panel.linker.meshes == []   # the spheres go once the skeleton is made


def test_no_model_is_an_error():
    app = CreatorApp()
    assert not app.rig_panel.rig()
    assert "no model" in app.status.lower()
