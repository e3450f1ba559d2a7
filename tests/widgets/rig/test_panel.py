"""RigPanel (the app's Rig step): template joints clicked on the model, spheres linked into chains,
weights, then dragging; bad input goes to the status line and loses nothing."""
from __future__ import annotations

import numpy as np
import pytest

from creator_nb.pipelines.rig.posing import joint_positions
from creator_nb.pipelines.rig.rigging import PLACED_JOINTS
from creator_nb.widgets import CreatorApp
from creator_nb.widgets.three import SENTINEL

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
    bear_app.rig_panel.placing.value = True   # (this turns edit mode on)
    bear_app.viewport.mode.value = "orbit"
    return bear_app


def _click_point(model, name):
    V = model.V
    c, h = (V.max(0) + V.min(0)) / 2, (V.max(0) - V.min(0)) / 2
    fx, fy = BEAR_CLICKS[name]
    return np.array([c[0] + fx * h[0], c[1] + fy * h[1], V[:, 2].max()])


def test_the_app_has_a_rig_step(app):
    titles = app.tab_titles
    # the rig step comes after the ways of making a model, before placing it in a photo
    assert titles.index("Rig") > max(titles.index(t) for t in ("Sketch", "From photo", "Open mesh"))
    app.show_tab("Rig")
    assert app.selected_panel is app.rig_panel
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
    assert "Rigged from these nine joints" in panel.prompt.value      # not "press Rig" any more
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
    # a hip hangs from the fixed root (the pelvis, with three children): not dragged
    hip = model.skeleton.index("left_hip")
    before = model.pose.rotations.copy()
    ctl.handle({"type": "press", "object": ctl.handles[hip], "point": X2[hip]})
    assert ctl.active is None and "fixed root" in app.viewport.rig.info.value and "fixed root" in app.status
    ctl.handle({"type": "move", "object": ctl.plane, "point": X2[hip] + 0.3})
    np.testing.assert_array_equal(model.pose.rotations, before)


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
    # the status line follows the placing: the error is gone, the next step is named
    assert "not placed" not in app.status and "9 of 9" in app.status and "Rig" in app.status
    assert panel.rig()


def test_rig_before_any_joint_says_where_to_start(app):
    panel = app.rig_panel
    assert not panel.rig()
    assert "0 of 9" in app.status and "where the head is" in app.status
    assert "or the photo" not in panel.prompt.value        # no photo was opened
    panel.on_model_click(_click_point(app.scene.models[0], "head"))
    assert "Placed the head (1 of 9); next: the neck" in app.status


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
    assert "Rigged" in panel.linker.status.value and "first" not in panel.linker.status.value


def test_no_model_is_an_error():
    app = CreatorApp()
    assert not app.rig_panel.rig()
    assert "no model" in app.status.lower()


def test_template_joints_placed_on_the_photo():
    from creator_nb.pipelines.photo.drawing import synthetic_drawing

    app = CreatorApp()
    img = synthetic_drawing(0)
    app.photo.load(img[0] if isinstance(img, tuple) else img)
    models = app.scene.models
    app.scene.selection = int(np.argmax([m.n_vertices for m in models]))
    panel = app.rig_panel
    app.show_tab("Rig")             # the Rig tab turns placing on
    assert panel.placing.value and app.viewport.mode.value == "edit"
    app.show_tab("From photo")      # the photo tab, to click on the photo
    assert panel.placing.value
    r = app.photo.result
    ys, xs = np.nonzero(np.any(np.stack(r.masks), axis=0))
    c, h = np.array([xs.mean(), (ys.min() + ys.max()) / 2]), np.array([np.ptp(xs), np.ptp(ys)]) / 2
    s = app.photo.view_scale()
    for name in PLACED_JOINTS:
        fx, fy = BEAR_CLICKS[name]
        x, y = c[0] + 0.8 * fx * h[0], c[1] - 0.8 * fy * h[1]   # pixels: y down
        app.photo.canvas._handle_frontend_event(None, {"event": "mouse_down", "x": x * s, "y": y * s}, [])
        app.photo.canvas._handle_frontend_event(None, {"event": "mouse_up", "x": x * s, "y": y * s}, [])
    assert panel.placed_on == "photo" and panel.next_joint is None
    assert len(app.scene.models) == len(models)   # the clicks merged no regions
    # a click on the model after one on the photo would mix frames: refused with a message
    assert not panel.placing.value   # all nine placed: placing ends
    panel.clear_placed()
    panel.placing.value = True
    fx, fy = BEAR_CLICKS["head"]
    panel.on_photo_click((c[0] + 0.8 * fx * h[0]) * s, (c[1] - 0.8 * fy * h[1]) * s)
    panel.on_model_click(app.scene.selected.V[0])
    assert list(panel.placed) == ["head"] and panel.last_kind == "error" and "photo" in app.status
    panel.clear_placed()
    panel.placing.value = True
    for name in PLACED_JOINTS:
        fx, fy = BEAR_CLICKS[name]
        panel.on_photo_click((c[0] + 0.8 * fx * h[0]) * s, (c[1] - 0.8 * fy * h[1]) * s)
    panel.method.value = "template"
    model = app.scene.selected
    assert panel.rig(), app.status
    assert model.is_rigged and model.skeleton.k == 18
    # the skeleton is in the model's world frame (near it, not in pixels)
    lo, hi = model.V.min(0), model.V.max(0)
    size = float((hi - lo).max())
    assert np.all(model.skeleton.J[:, :2] > lo[:2] - 2 * size) and np.all(model.skeleton.J[:, :2] < hi[:2] + 2 * size)
    head, pelvis = model.skeleton.J[model.skeleton.index("head")], model.skeleton.J[model.skeleton.index("pelvis")]
    assert head[1] > pelvis[1]   # image y down became world y up


def test_clicks_place_joints_only_while_placing(app):
    panel, model = app.rig_panel, app.scene.models[0]
    app.show_tab("Sketch")
    panel.placing.value = False
    panel.on_model_click(_click_point(model, "head"))
    assert panel.placed == {} and "place joints" in panel.prompt.value
    app.show_tab("Rig")
    assert panel.placing.value
    app.show_tab("Sketch")          # back to the sketch: clicks turn the view again
    assert not panel.placing.value


def test_an_island_no_bone_reaches_is_rigged_with_a_warning_in_the_status_line():
    from creator_nb.model.scene import Model

    from ..rig_fixtures import tube

    V, F, UV = tube(12, 15)
    V2 = np.vstack([V, V + [1.5, 0, 0]])
    F2 = np.vstack([F, F + len(V)])
    app = CreatorApp()
    app.scene.add_model(Model(name="two", V=V2, F=F2, UV=np.vstack([UV, UV]),
                              texture=np.full((4, 4, 4), 200, np.uint8)))
    panel = app.rig_panel
    panel.method.value = "spheres"
    panel.n_spheres.value = 6
    sm = panel.make_spheres()
    left = [int(i) for i in np.flatnonzero(sm.centers[:, 0] < 0.75)]
    left.sort(key=lambda i: -sm.centers[i, 1])
    for i in left[:3]:
        panel.linker.link(i)
    assert panel.rig(), app.status
    assert panel.last_kind == "warn" and "island" in app.status.lower()
    assert app.scene.models[0].is_rigged


def test_a_click_that_misses_the_model_says_so(app):
    panel = app.rig_panel
    app.viewport.mode.value = "edit"
    for _ in range(2):   # as the browser sends a miss: the picker's defaults, no object
        panel.place_picker.set_state({"point": [0.0, 0.0, 0.0], "object": None})
        assert panel.placed == {}
        assert "missed the model" in app.status and "head" in app.status
        app._set_status("")   # a second miss says it again


# -- work in progress is the model's: saved, reopened, kept across tabs and models ---------------


def test_placed_joints_survive_saving_and_reopening_and_undo_takes_back_the_last(app, tmp_path):
    panel, model = app.rig_panel, app.scene.models[0]
    app.viewport.mode.value = "edit"
    for name in PLACED_JOINTS[:5]:
        panel.on_model_click(_click_point(model, name))
    placed = panel.placed
    assert list(placed) == list(PLACED_JOINTS[:5])
    assert model.rig_draft.placed == placed            # the scene model holds them, not the panel
    app.show_tab("Sketch")                              # switching tabs keeps them
    app.show_tab("Rig")
    assert panel.placed == placed
    assert app.save_scene(tmp_path / "half.creator.zip")

    other = CreatorApp()
    assert other.open_scene(tmp_path / "half.creator.zip")
    p2 = other.rig_panel
    assert p2.placed == placed and list(p2.placed) == list(PLACED_JOINTS[:5]) and p2.placed_on == "model"
    assert len(p2.markers.children) == 5 and p2.next_joint == PLACED_JOINTS[5]
    assert "5 of 9" in p2.prompt.value or "Joint 6 of 9" in p2.prompt.value
    p2.unplace()                                        # undo: the last one placed goes, in the file too
    assert list(p2.placed) == list(PLACED_JOINTS[:4]) and len(p2.markers.children) == 4
    assert list(other.scene.models[0].rig_draft.placed) == list(PLACED_JOINTS[:4])
    p2.placing.value = True
    m2 = other.scene.models[0]
    for name in PLACED_JOINTS[4:]:
        p2.on_model_click(_click_point(m2, name))
    assert p2.rig(), other.status
    assert m2.is_rigged and m2.skeleton.k == 18 and "Rigged from these nine joints" in p2.prompt.value
    assert p2.markers.children == ()


def test_each_model_keeps_its_own_placed_joints():
    from creator_nb.model.scene import Model

    app = CreatorApp.with_example("bear", make=True)
    bear = app.scene.models[0]
    twin = Model(name="twin", V=bear.V + [3.0, 0, 0], F=bear.F, UV=bear.UV, texture=bear.texture)
    app.scene.add_model(twin, select=False)
    app.scene.selection = 0
    panel = app.rig_panel
    panel.placing.value = True
    for name in PLACED_JOINTS[:3]:
        panel.on_model_click(_click_point(bear, name))
    app.scene.selection = 1
    assert panel.placed == {} and panel.next_joint == "head" and panel.markers.children == ()
    panel.placing.value = True
    panel.on_model_click(_click_point(twin, "head"))
    assert list(panel.placed) == ["head"]
    app.scene.selection = 0
    assert list(panel.placed) == list(PLACED_JOINTS[:3]) and len(panel.markers.children) == 3


def test_linked_chains_in_progress_survive_saving_and_reopening(app, tmp_path):
    panel, model = app.rig_panel, app.scene.models[0]
    panel.method.value = "spheres"
    panel.n_spheres.value = 8
    sm = panel.make_spheres()
    order = [int(i) for i in np.argsort(-sm.centers[:, 1])[:3]]
    for i in order:
        panel.linker.link(i)
    assert model.rig_draft.chains == [order]
    assert app.save_scene(tmp_path / "chains.creator.zip")
    other = CreatorApp()
    assert other.open_scene(tmp_path / "chains.creator.zip")
    p2 = other.rig_panel
    assert p2.method.value == "spheres"                 # it shows the spheres being linked
    assert p2.linker.chains == [order] and len(p2.linker.meshes) == 8 and len(p2.linker.links.children) == 2
    np.testing.assert_array_equal(p2.linker.spheres.centers, sm.centers)
    p2.linker.unlink_last()
    assert other.scene.models[0].rig_draft.chains == [order[:2]]
    p2.linker.link(order[2])
    assert p2.rig(), other.status
    np.testing.assert_allclose(other.scene.models[0].skeleton.J, sm.centers[order])
    panel.method.value = "template"


def test_a_joint_placed_outside_the_model_is_named_in_the_status_line(app):
    panel, model = app.rig_panel, app.scene.models[0]
    for name in PLACED_JOINTS:
        p = _click_point(model, name)
        p[2] = 0.0
        if name == "left_foot":
            p[1] -= 0.5 * np.ptp(model.V[:, 1])   # well below the bear
        panel.place(name, p)
    assert panel.rig(), app.status
    assert panel.last_kind == "warn" and "left_foot" in app.status and "outside" in app.status
    assert any("left_foot" in w for w in panel.warnings)


def test_joints_placed_on_the_photo_stay_when_regions_are_merged():
    from creator_nb.pipelines.photo.drawing import synthetic_drawing

    app = CreatorApp()
    img = synthetic_drawing(0)
    app.photo.load(img[0] if isinstance(img, tuple) else img)
    n_before = len(app.scene.models)
    assert n_before >= 2
    panel = app.rig_panel
    panel.placing.value = True
    r = app.photo.result
    ys, xs = np.nonzero(np.any(np.stack(r.masks), axis=0))
    for name, (x, y) in zip(PLACED_JOINTS[:3], [(xs.mean(), ys.min() + 5), (xs.mean(), ys.mean()),
                                                (xs.mean(), ys.max() - 5)]):
        panel.place(name, (x, y), on="photo")
    placed = panel.placed
    assert app.photo.merge([1, 2]) is not None and len(app.scene.models) == n_before - 1
    assert panel.placed == placed and panel.placed_on == "photo"
    assert app.scene.selected.rig_draft.placed == placed


def test_the_panel_follows_the_draft_whoever_changes_it(app):
    from creator_nb.model.rig_draft import RigDraft

    panel, model = app.rig_panel, app.scene.models[0]
    d = RigDraft()
    d.set_placed({n: tuple(_click_point(model, n) * [1, 1, 0]) for n in PLACED_JOINTS[:2]}, "model")
    model.rig_draft = d                       # a notebook cell, say
    assert list(panel.placed) == list(PLACED_JOINTS[:2]) and len(panel.markers.children) == 2
    d.set_placed(dict(list(d.placed.items())[:1]), "model")
    assert len(panel.markers.children) == 1 and panel.next_joint == PLACED_JOINTS[1]
    model.rig_draft = None
    assert panel.placed == {} and panel.markers.children == ()



def _subtree(P, j):
    """(k,) bool: joint ``j`` and every joint below it."""
    inside = np.zeros(len(P), bool)
    inside[j] = True
    for _ in range(len(P)):
        inside |= (P >= 0) & inside[np.maximum(P, 0)]
    return inside


def test_a_sphere_rig_limb_dragged_with_the_mouse_moves_alone_under_the_pointer(app):
    """Fake pointer events on a sphere rig: the dragged joint ends on the pointer's last ray, and
    the vertices of the other limbs (and of the body) stay."""
    from scipy.spatial.transform import Rotation

    from creator_nb.algorithms.rig.sqem import sphere_chains
    from creator_nb.pipelines.pick import ray_on_plane

    panel, model = app.rig_panel, app.scene.models[0]
    panel.method.value = "spheres"
    panel.n_spheres.value = 10
    sm = panel.make_spheres()
    centre = int(np.argmin(np.linalg.norm(sm.centers - model.V.mean(0), axis=1)))
    panel.linker.chains = sphere_chains(sm, centre)
    assert panel.rig(), app.status
    from creator_nb.pipelines.rig.posing import fixed_joints

    sk, rig = model.skeleton, app.viewport.rig
    P = np.asarray(sk.P)
    hangs = np.flatnonzero(fixed_joints(sk) & (P >= 0))       # where a limb hangs from the body
    assert len(hangs) >= 2, "the rig has fewer than two limbs"
    # every limb's first sphere joint, dragged in turn
    firsts = [int(np.flatnonzero(P == h)[0]) for h in hangs]
    cam = app.viewport.camera
    Rc = Rotation.from_quat(cam.quaternion).as_matrix() if any(cam.quaternion[:3]) else np.eye(3)
    size = float(np.ptp(model.V, axis=0).max())
    app.viewport.mode.value = "edit"
    for j in firsts:
        rig.rest_pose()
        ctl = rig.controller_of(model)
        X0 = joint_positions(sk, model.pose)
        V0 = model.posed_vertices("lbs")
        ctl.handle({"type": "press", "object": ctl.handles[j], "point": X0[j]})
        assert ctl.active == j, app.status
        origin = np.asarray(cam.position, float)
        # the pointer goes round the limb's root on the screen, over points the joint can reach
        a, L = int(sk.P[j]), float(np.linalg.norm(X0[j] - X0[int(sk.P[j])]))
        start = np.arctan2((X0[j] - X0[a]) @ Rc[:, 1], (X0[j] - X0[a]) @ Rc[:, 0])
        for s in np.linspace(0.1, 1.2, 8):
            aim = X0[a] + 0.9 * L * (np.cos(start + s) * Rc[:, 0] + np.sin(start + s) * Rc[:, 1])
            p = ray_on_plane(origin, aim - origin, ctl.plane.position, ctl.plane.quaternion)
            ctl.handle({"type": "move", "object": ctl.plane, "point": p})
        ctl.handle({"type": "release", "object": ctl.plane, "point": p})
        X = joint_positions(sk, model.pose)
        d = (p - origin) / np.linalg.norm(p - origin)
        w = X[j] - origin
        ray_gap = np.linalg.norm(w - (w @ d) * d)
        assert ray_gap < 1e-6 * size, f"joint {sk.names[j]} ended {ray_gap / size:.2%} of the model off the pointer"
        Vp = model.posed_vertices("lbs")
        moved = np.linalg.norm(Vp - V0, axis=1)
        limb = _subtree(P, a)
        dominant = model.W.argmax(axis=1)
        # the other limbs: those hanging elsewhere (neither above nor below this one)
        apart = np.zeros(sk.k, bool)
        for h in hangs:
            sub = _subtree(P, h)
            if not sub[a] and not (sub & limb).any():
                apart |= sub
        other_limbs, mine = apart[dominant], limb[dominant]
        assert moved[mine].max() > 0.02 * size                  # the limb moved
        assert other_limbs.any()
        # the other limbs and the body move only by this limb's share of their weights (the limb
        # turns about a); most of the other limbs' vertices have none and stay exactly
        share = model.W[:, limb].sum(axis=1)
        bound = share * 2 * np.linalg.norm(V0 - X0[a], axis=1)
        body = ~mine & ~other_limbs
        assert (moved[~mine] <= bound[~mine] + 1e-9 * size).all()
        assert np.median(moved[other_limbs]) < 1e-9 * size, f"{sk.names[j]}: the other limbs moved"
        print(f"{sk.names[j]}: ray gap {ray_gap / size:.1e}, the limb's vertices up to {moved[mine].max() / size:.1%}, "
              f"the other limbs' up to {moved[other_limbs].max() / size:.1%} ({(moved[other_limbs] > 1e-3 * size).sum()} "
              f"of {other_limbs.sum()} vertices over 0.1 %), "
              f"the rest of the body's up to {moved[body].max() / size:.1%} of the model's size")


def test_a_first_rig_after_placing_joints_sends_no_new_pickers_or_drag_surface():
    # the joint dragging is made while joints are placed: the Rig click's rig then changes neither
    # the renderer's controls nor the scene's top level (each a redraw in the page after the click)
    app = CreatorApp.with_example("bear", make=True)
    model, panel, vp = app.scene.models[0], app.rig_panel, app.viewport
    app.show_tab("Rig")
    panel.method.value = "template"
    panel.placing.value = True
    for name in PLACED_JOINTS:
        panel.on_model_click(_click_point(model, name))
    controls, top = list(vp.renderer.controls), list(vp.three.children)
    assert panel.rig()
    ctl = vp.rig.controller_of(model)
    assert list(vp.renderer.controls) == controls and list(vp.three.children) == top
    assert len(ctl.handles) == model.skeleton.k and ctl.press_picker in controls


def test_the_markers_go_before_the_rig_comes_and_come_back_when_rigging_fails(app, monkeypatch):
    from creator_nb.errors import RigError
    from creator_nb.widgets.rig import panel as panel_module

    model, panel, vp = app.scene.models[0], app.rig_panel, app.viewport
    for name in PLACED_JOINTS:
        panel.on_model_click(_click_point(model, name))
    assert len(panel.markers.children) == 9
    seen = []
    vp.root.observe(lambda c: seen.append(len(panel.markers.children)), "children")
    assert panel.rig()
    assert seen and seen[0] == 0 and panel.markers.children == ()   # gone when the rig entered the view
    with model.hold_trait_notifications():
        model.skeleton, model.pose, model.W = None, None, None
    panel.clear_placed()
    panel.placing.value = True
    for name in PLACED_JOINTS:
        panel.on_model_click(_click_point(model, name))
    assert len(panel.markers.children) == 9

    def failing(m, sk, progress=None):
        progress(0.8, "drawing the rig")
        raise RigError("no room for bones")

    monkeypatch.setattr(panel_module, "rig_model", failing)
    assert not panel.rig()
    assert len(panel.markers.children) == 9 and not model.is_rigged
