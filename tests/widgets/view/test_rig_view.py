"""RigView: rigged models as skinned meshes posed by bone quaternions; joints dragged by fake events."""
from __future__ import annotations

import numpy as np
import pythreejs as p3
import pytest
from scipy.spatial.transform import Rotation

from creator_nb.pipelines.rig.posing import joint_positions
from creator_nb.model.scene import Model, Scene
from creator_nb.model.skeleton import Pose
from creator_nb.pipelines.view import weight_colors
from creator_nb.widgets.view.viewport import Viewport

from ..rig_fixtures import rigged_tube, tube


@pytest.fixture
def view():
    scene = Scene()
    model = scene.add_model(rigged_tube())
    vp = Viewport(scene, width=200, height=200)
    return vp, model


def test_rigged_model_is_a_skinned_mesh_bound_at_rest(view):
    vp, model = view
    mesh = vp.mesh_of(model)
    assert isinstance(mesh, p3.SkinnedMesh) and mesh is vp.rig.mesh_of(model)
    assert mesh.material.skinning and not mesh.frustumCulled
    bones = vp.rig.bones_of(model)
    assert [b.name for b in bones] == model.skeleton.names
    assert list(mesh.skeleton.bones) == bones
    root, rods = mesh.children            # the root bone hangs from the mesh, beside the bones' rods
    assert root is bones[0]
    # the rods: one skinned mesh on the same skeleton, each rod's vertices wholly its parent joint's
    assert isinstance(rods, p3.SkinnedMesh) and rods.skeleton is mesh.skeleton and rods.material.skinning
    ri, rw = rods.geometry.attributes["skinIndex"].array, rods.geometry.attributes["skinWeight"].array
    parents = model.skeleton.P
    assert set(ri[:, 0].astype(int)) == {int(p) for p in parents if p >= 0}
    assert (rw[:, 0] == 1).all() and (rw[:, 1:] == 0).all()
    # bones at rest: offsets from the parent, identity quaternions
    np.testing.assert_allclose(bones[1].position, model.skeleton.J[1] - model.skeleton.J[0])
    assert all(tuple(b.quaternion) == (0, 0, 0, 1) for b in bones)
    geo = mesh.geometry.attributes
    idx, w = geo["skinIndex"].array, geo["skinWeight"].array
    assert idx.shape == w.shape == (model.n_vertices, 4) and w.dtype == np.float32
    np.testing.assert_allclose(w.sum(axis=1), 1, atol=1e-6)
    # the strongest influence is the model's argmax
    np.testing.assert_array_equal(idx[:, 0].astype(int), np.argmax(model.W, axis=1))


def test_unrigged_models_stay_plain_meshes():
    V, F, UV = tube()
    scene = Scene()
    m = scene.add_model(Model(V=V, F=F, UV=UV, texture=np.zeros((2, 2, 4), np.uint8)))
    vp = Viewport(scene)
    assert type(vp.mesh_of(m)) is p3.Mesh
    assert vp.mode.layout.display == "none"   # nothing to drag: no orbit/edit toggle


def test_rigging_a_shown_model_turns_it_skinned():
    scene = Scene()
    rigged = rigged_tube()
    m = scene.add_model(Model(V=rigged.V, F=rigged.F, UV=rigged.UV, texture=rigged.texture))
    vp = Viewport(scene)
    assert type(vp.mesh_of(m)) is p3.Mesh
    with m.hold_trait_notifications():
        m.skeleton, m.W, m.pose = rigged.skeleton, rigged.W, rigged.pose
    assert isinstance(vp.mesh_of(m), p3.SkinnedMesh)
    assert vp.mesh_of(m) in vp.root.children
    m.W = None
    assert type(vp.mesh_of(m)) is p3.Mesh and vp.rig.mesh_of(m) is None


def test_pose_reaches_the_bones_as_quaternions(view):
    vp, model = view
    q = Rotation.from_euler("z", 40, degrees=True).as_quat()
    model.pose = Pose.identity(model.skeleton).with_rotation(1, q)
    bones = vp.rig.bones_of(model)
    np.testing.assert_allclose(bones[1].quaternion, q)
    assert tuple(bones[0].quaternion) == (0, 0, 0, 1)
    # an in-place change of the Pose object is followed too
    model.pose.root_translation = np.array([0.5, 0, 0])
    np.testing.assert_allclose(bones[0].position, model.skeleton.J[0] + [0.5, 0, 0])
    # only changed bones are sent
    assert vp.rig.sync(model) == 0


def _drag(vp, model, j, path):
    ctl = vp.rig.controller_of(model)
    X = joint_positions(model.skeleton, model.pose)
    ctl.press_picker.set_state({"point": list(X[j]), "object": ctl.handles[j]})
    for p in path:
        ctl.move_picker.set_state({"point": list(p), "object": ctl.plane})
    ctl.up_picker.set_state({"point": list(path[-1]), "object": ctl.plane})


def test_dragging_a_joint_poses_the_model(view):
    vp, model = view
    vp.mode.value = "edit"
    target = np.array([0.7, 0.7, 0.0])
    _drag(vp, model, 2, [np.array([0.3, 0.95, 0]), target])   # drag the leaf (a child joint)
    X = joint_positions(model.skeleton, model.pose)
    # the leaf went towards the target, the root stayed, the bone lengths held
    assert np.linalg.norm(X[2] - target) < np.linalg.norm(model.skeleton.J[2] - target) - 0.3
    np.testing.assert_allclose(X[0], model.skeleton.J[0])
    L = np.linalg.norm(np.diff(X, axis=0), axis=1)
    np.testing.assert_allclose(L, [1.0, 1.0], atol=1e-9)
    # the pose went to the browser as bone quaternions
    for b, q in zip(vp.rig.bones_of(model), model.pose.rotations):
        np.testing.assert_allclose(b.quaternion, q, atol=1e-12)
    assert not model.pose.is_identity()
    # the deformed mesh follows: the tube's top moved towards the target
    U = model.posed_vertices()
    top = model.V[:, 1] > 0.9
    assert U[top, 0].mean() > 0.3


def test_a_parent_joint_rotates_its_bone(view):
    vp, model = view
    vp.mode.value = "edit"
    X0 = joint_positions(model.skeleton, model.pose)
    point = np.array([0.5, -0.5, 0])
    _drag(vp, model, 1, [point])   # the middle joint swings about the root
    X = joint_positions(model.skeleton, model.pose)
    np.testing.assert_allclose(np.linalg.norm(X[1] - X[0]), np.linalg.norm(X0[1] - X0[0]), atol=1e-9)
    # it swung to where the pointer's ray (from the camera through the picked point) meets its reach
    cam = np.asarray(vp.camera.position, float)
    d = (point - cam) / np.linalg.norm(point - cam)
    w = X[1] - cam
    assert np.linalg.norm(w - (w @ d) * d) < 1e-9
    assert not np.allclose(X[1], X0[1])


def test_one_drag_is_one_undo_step(view):
    vp, model = view
    vp.mode.value = "edit"
    assert vp.rig.undo_button.disabled
    _drag(vp, model, 2, [np.array([0.2, 0.9, 0]), np.array([0.5, 0.8, 0]), np.array([0.8, 0.5, 0])])
    posed = model.pose.rotations.copy()
    assert not vp.rig.undo_button.disabled
    assert vp.rig.undo()
    assert model.pose.is_identity()
    assert all(tuple(b.quaternion) == (0, 0, 0, 1) for b in vp.rig.bones_of(model))
    assert not vp.rig.undo()   # one drag, one step
    assert vp.rig.redo()
    np.testing.assert_allclose(model.pose.rotations, posed)


def test_root_is_fixed_unless_asked(view):
    vp, model = view
    vp.mode.value = "edit"
    _drag(vp, model, 0, [np.array([0.5, -1, 0])])
    assert model.pose.is_identity() and "fixed" in vp.rig.info.value
    vp.rig.select(model, None)
    assert vp.rig.handles_of(model)[0].material.color == "#7a7a7a"   # the fixed root is grey
    vp.rig.move_root.value = True
    assert vp.rig.handles_of(model)[0].material.color != "#7a7a7a"
    _drag(vp, model, 0, [np.array([0.5, -1, 0])])
    np.testing.assert_allclose(model.pose.root_translation, [0.5, 0, 0])
    np.testing.assert_allclose(vp.rig.bones_of(model)[0].position, [0.5, -1, 0])


def test_orbit_mode_does_not_pose(view):
    vp, model = view
    _drag(vp, model, 2, [np.array([0.7, 0.7, 0])])
    assert model.pose.is_identity()
    assert vp.rig.selected == (id(model), 2)   # a press selects in either mode


def test_weights_mode_colours_the_selected_bone(view):
    vp, model = view
    vp.rig.display.value = "weights"
    vp.rig.select(model, 1)
    mesh = vp.mesh_of(model)
    assert mesh.material.skinning and mesh.material.vertexColors == "VertexColors"
    col = mesh.geometry.attributes["color"].array
    np.testing.assert_allclose(col, weight_colors(model.W[:, 1]))
    # a leaf shows the weights of the bone ending at it
    vp.rig.select(model, 2)
    np.testing.assert_allclose(mesh.geometry.attributes["color"].array, weight_colors(model.W[:, 1]))
    vp.rig.display.value = "wireframe"
    assert mesh.material.wireframe and mesh.material.skinning
    vp.rig.display.value = "normals"
    assert mesh.material.skinning and mesh.material.vertexColors == "VertexColors"
    col = mesh.geometry.attributes["color"].array
    np.testing.assert_allclose(np.linalg.norm(2 * col - 1, axis=1), 1, atol=1e-5)   # unit normals
    vp.rig.display.value = "texture"
    assert mesh.material.map is not None and mesh.material.skinning


def test_removing_the_model_removes_its_pickers(view):
    vp, model = view
    ctl = vp.rig.controller_of(model)
    assert ctl.press_picker in vp.renderer.controls
    vp.scene.set_models([])
    assert ctl.press_picker not in vp.renderer.controls and vp.rig.mesh_of(model) is None


def test_a_page_connecting_later_rebinds_at_rest(view):
    vp, model = view
    model.pose = Pose.identity(model.skeleton).with_rotation(1, Rotation.from_euler("x", 30, degrees=True))
    mesh = vp.mesh_of(model)
    old = mesh.skeleton
    sent = []
    bones = vp.rig.bones_of(model)
    bones[1].observe(lambda c: sent.append(tuple(c["new"])), "quaternion")
    vp.renderer._view_count = 1   # as the browser reports a new view
    assert mesh.skeleton is not old and list(mesh.skeleton.bones) == bones
    # the bone went to rest (for the bind) and back to the pose, in that order
    assert sent[0] == (0, 0, 0, 1)
    np.testing.assert_allclose(sent[-1], model.pose.rotations[1])
    vp.renderer._view_count = 1   # no new view: nothing happens
    assert len(sent) == 2


def test_toon_shading_keeps_skinning(view):
    vp, model = view
    vp.toon.value = True
    mesh = vp.mesh_of(model)
    assert isinstance(mesh.material, p3.MeshToonMaterial) and mesh.material.skinning
    vp.toon.value = False
    assert isinstance(mesh.material, p3.MeshLambertMaterial) and mesh.material.skinning


def test_the_rig_bar_shows_only_for_a_rigged_model_and_forgets_old_messages():
    scene = Scene()
    plain = scene.add_model(Model(name="tube"))
    plain.set_geometry(*tube())
    vp = Viewport(scene, width=200, height=200)
    assert vp.rig.bar.layout.display == "none"          # nothing rigged yet: no pose buttons
    rigged = rigged_tube()
    scene.set_models([rigged])
    assert vp.rig.bar.layout.display != "none"
    ctl = vp.rig.controller_of(rigged)
    X = joint_positions(rigged.skeleton, rigged.pose)
    vp.mode.value = "edit"
    ctl.handle({"type": "press", "object": ctl.handles[rigged.skeleton.root], "point": X[rigged.skeleton.root]})
    assert "root" in vp.rig.info.value                   # the fixed-root message
    scene.set_models([rigged_tube()])                    # Make 3D / Open replaces the model
    assert vp.rig.info.value == "" and vp.rig.bar.layout.display != "none"
    scene.set_models([])
    assert vp.rig.bar.layout.display == "none"


def test_rigging_builds_the_rig_once_and_unrigging_drops_its_joints():
    import trimesh

    from creator_nb.model.scene import Model, Scene
    from creator_nb.model.skeleton import Pose, Skeleton
    from creator_nb.widgets.view import rig_view
    from creator_nb.widgets.view.viewport import Viewport

    m = trimesh.creation.capsule(height=2.0, radius=0.4, count=[10, 10])
    model = Model(name="c", V=np.asarray(m.vertices, float), F=np.asarray(m.faces, np.int64))
    scene = Scene()
    scene.set_models([model])
    vp = Viewport(scene)
    built = []
    plain = rig_view._rest_bones
    rig_view._rest_bones = lambda *a, **k: built.append(1) or plain(*a, **k)
    try:
        sk = Skeleton(np.array([[0, 0, -1.0], [0, 0, 0], [0, 0, 1.0]]), np.array([-1, 0, 1]))
        W = np.zeros((model.n_vertices, 3))
        W[:, 0] = 1
        with model.hold_trait_notifications():   # skeleton and W: the viewport rebuilds on each
            model.skeleton, model.W, model.pose = sk, W, Pose.identity(sk)
    finally:
        rig_view._rest_bones = plain
    assert len(built) == 1 and isinstance(vp.mesh_of(model), p3.SkinnedMesh)
    ctl = vp.rig.controller_of(model)
    with model.hold_trait_notifications():
        model.skeleton, model.W, model.pose = None, None, None
    assert vp.rig.controller_of(model) is None and vp.rig._parked is None
    # its joints are dropped; its pickers and drag surface wait (parked) for the next rig ...
    assert ctl.handles == {} and not ctl.press_picker.controlling.children
    controls = list(vp.renderer.controls)
    with model.hold_trait_notifications():
        model.skeleton, model.W, model.pose = sk, W, Pose.identity(sk)
    again = vp.rig.controller_of(model)
    # ... which uses them: no new pickers or surface for the browser to make, its new joints grabbed
    assert again is ctl and list(vp.renderer.controls) == controls
    assert ctl.press_picker.controlling is vp.rig.bones_of(model)[0] and len(ctl.handles) == 3
    scene.set_models([])
    assert not any(c is ctl.surface for c in vp.three.children)   # the model gone: its drag surface too
    assert ctl.press_picker not in vp.renderer.controls
