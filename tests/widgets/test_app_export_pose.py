"""The app's Export GLB says when the file shows a pose made by hand."""
import numpy as np
from scipy.spatial.transform import Rotation

from creator_nb.io.gltf import INFLUENCES, pose_glb, read_glb
from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure
from creator_nb.model.scene import Scene
from creator_nb.model.skeleton import Pose
from creator_nb.widgets.app import CreatorApp


def test_export_of_a_posed_model_says_the_pose_is_included(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scene = Scene()
    m = stick_figure(name="kid")
    # the file and the viewport skin with the four strongest influences: give the model just those
    idx = np.argsort(-m.W, axis=1)[:, :INFLUENCES]
    W4 = np.zeros_like(m.W)
    np.put_along_axis(W4, idx, np.take_along_axis(m.W, idx, 1), 1)
    m.W = W4 / W4.sum(axis=1, keepdims=True)
    scene.set_models([m])
    app = CreatorApp(scene)
    app.file_name.value = "rest.creator.zip"
    app.export_button.click()
    assert "Exported" in app.status and "pose" not in app.status, app.status   # the rest pose: nothing to say
    j = m.skeleton.index("right_elbow")                  # bends the forearm, as dragging the hand does
    m.set_pose(m.pose.with_rotation(j, Rotation.from_euler("x", 70, degrees=True)))
    assert np.abs(m.posed_vertices() - m.V).max() > 0.05 * np.ptp(m.V, axis=0).max()
    app.file_name.value = "posed.creator.zip"
    app.export_button.click()
    assert "The pose of kid is included" in app.status, app.status
    doc = read_glb(tmp_path / "posed.glb")
    assert np.abs(pose_glb(doc, None) - m.posed_vertices()).max() < 1e-5 * np.ptp(m.V, axis=0).max()
    # the file's joint nodes carry what the viewport's bones carry
    nodes = {n.name: n for n in doc["gltf"].nodes}
    for bone in app.viewport.rig.bones_of(m):
        n = nodes[bone.name]
        assert np.allclose(n.rotation or [0, 0, 0, 1], bone.quaternion, atol=1e-7), bone.name
        assert np.allclose(n.translation, bone.position, atol=1e-6), bone.name
    # with a clip that moves the bones, the file carries the clip instead and says nothing of the pose
    clip = builtin_motion("wave", m.skeleton)
    clip.target = m.name
    scene.clips = [clip]
    app.file_name.value = "wave.creator.zip"
    app.export_button.click()
    assert "Exported" in app.status and "pose" not in app.status, app.status
    assert isinstance(m.pose, Pose) and not m.pose.is_identity()                  # the model keeps its pose
