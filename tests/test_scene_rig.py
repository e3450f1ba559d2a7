"""A model's rig on the scene: skeleton and pose traits, posed vertices, pose undo, scene files."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from creator_nb.errors import RigError
from creator_nb.pipelines.rig.posing import drag_joint, joint_positions
from creator_nb.model.scene import Scene
from creator_nb.model.skeleton import Pose

from widgets.rig_fixtures import rigged_tube  # tests/ is on sys.path (rootdir conftest)


def _posed(seed=0):
    m = rigged_tube()
    rng = np.random.default_rng(seed)
    q = Rotation.random(m.skeleton.k, random_state=rng).as_quat()
    m.pose = Pose(rotations=q, root_translation=rng.normal(size=3))
    return m


def test_identity_pose_gives_the_rest_mesh_exactly():
    m = rigged_tube()
    for method in ("lbs", "dqs"):
        np.testing.assert_array_equal(m.posed_vertices(method), m.V)
    m.pose = None
    np.testing.assert_array_equal(m.posed_vertices(), m.V)


def test_posed_vertices_follow_the_pose():
    m = rigged_tube()
    m.pose = Pose.identity(m.skeleton).with_rotation(0, Rotation.from_euler("z", 90, degrees=True))
    U = m.posed_vertices()
    # the whole tube turns a quarter about the root at (0, -1, 0): the top goes to x = -2
    top = m.V[:, 1] > 0.99
    np.testing.assert_allclose(U[top, 0].mean(), -2.0, atol=1e-9)
    with pytest.raises(ValueError):
        m.posed_vertices("nope")


def test_a_pose_that_does_not_fit_is_refused_and_the_old_one_stays():
    m = _posed()
    before = m.pose
    with pytest.raises(RigError):
        m.pose = Pose.identity(5)
    assert m.pose is before


def test_pose_undo_redo():
    m = rigged_tube()
    assert not m.can_undo_pose and not m.undo_pose()
    p1 = drag_joint(m.skeleton, m.pose, 1, (0.5, -0.5, 0))
    m.set_pose(p1)
    p2 = drag_joint(m.skeleton, m.pose, 2, (1.0, 0.0, 0))
    m.set_pose(p2)
    assert m.undo_pose()
    np.testing.assert_allclose(m.pose.rotations, p1.rotations)
    assert m.undo_pose() and m.pose.is_identity()
    assert m.redo_pose() and m.redo_pose()
    np.testing.assert_allclose(m.pose.rotations, p2.rotations)
    assert not m.redo_pose()
    # a new change clears the redo side
    m.undo_pose()
    m.set_pose(Pose.identity(m.skeleton))
    assert not m.can_redo_pose


def test_undo_keeps_copies_even_if_a_pose_is_changed_in_place():
    m = rigged_tube()
    start = Pose.identity(m.skeleton)
    m.pose = start
    m.set_pose(drag_joint(m.skeleton, m.pose, 1, (0.5, -0.5, 0)))
    start.rotations = Rotation.random(3, random_state=1).as_quat()   # someone edits the old object
    m.undo_pose()
    assert m.pose.is_identity()


def test_rigged_posed_scene_saves_and_loads_exactly(tmp_path):
    scene = Scene()
    scene.add_model(_posed(3))
    scene.add_model(rigged_tube("rest"))
    path = scene.save(tmp_path / "rig.creator.zip")
    back = Scene.load(path)
    for a, b in zip(scene.models, back.models):
        assert b.skeleton is not None and b.pose is not None
        np.testing.assert_array_equal(a.skeleton.J, b.skeleton.J)
        np.testing.assert_array_equal(a.skeleton.P, b.skeleton.P)
        assert a.skeleton.names == b.skeleton.names and a.skeleton.kinds == b.skeleton.kinds
        np.testing.assert_array_equal(a.pose.rotations, b.pose.rotations)
        np.testing.assert_array_equal(a.pose.root_translation, b.pose.root_translation)
        np.testing.assert_array_equal(a.W, b.W)
        np.testing.assert_array_equal(a.posed_vertices("dqs"), b.posed_vertices("dqs"))
        assert b.is_rigged


def test_a_model_without_a_rig_loads_without_one(tmp_path):
    m = rigged_tube()
    m.skeleton = None
    m.pose = None
    scene = Scene()
    scene.add_model(m)
    back = Scene.load(scene.save(tmp_path / "plain.creator.zip"))
    assert back.models[0].skeleton is None and back.models[0].pose is None


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2), st.tuples(*[st.floats(-1.5, 1.5)] * 3))
def test_dragging_keeps_bone_lengths_and_the_root(joint, target):
    m = rigged_tube()
    pose = drag_joint(m.skeleton, m.pose, joint, target)
    X = joint_positions(m.skeleton, pose)
    rest = m.skeleton.J
    np.testing.assert_allclose(np.linalg.norm(np.diff(X, axis=0), axis=1),
                               np.linalg.norm(np.diff(rest, axis=0), axis=1), atol=1e-9)
    np.testing.assert_allclose(X[0], rest[0], atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(st.floats(-np.pi, np.pi), st.floats(-0.9, 0.9))
def test_a_reachable_target_is_reached_by_a_child_joint(angle, r):
    m = rigged_tube()
    # anything within the two-bone reach around the root (not too near it)
    radius = 1.0 + abs(r)
    target = m.skeleton.J[0] + radius * np.array([np.cos(angle), np.sin(angle), 0.0])
    pose = drag_joint(m.skeleton, m.pose, 2, target)
    assert np.linalg.norm(joint_positions(m.skeleton, pose)[2] - target) < 1e-2


def test_a_target_near_full_reach_off_the_chain_is_reached():
    """CCD's slow case (found by hypothesis): a straight chain dragged to a target at 94 % of its reach, sideways."""
    m = rigged_tube()
    angle, r = 1.5625, 0.875
    target = m.skeleton.J[0] + (1.0 + r) * np.array([np.cos(angle), np.sin(angle), 0.0])
    pose = drag_joint(m.skeleton, m.pose, 2, target)
    assert np.linalg.norm(joint_positions(m.skeleton, pose)[2] - target) < 1e-2
