"""MotionPanel: moves, motion-file and joint-map uploads, speed and the video export, driven by widget events;
a four-legged figure rigged with the sphere mesh (its chains named) takes a human motion through a retarget file."""
import datetime

import numpy as np
import pytest

from creator_nb.algorithms.rig.sqem import SphereMesh
from creator_nb.io.bvh import write_bvh
from creator_nb.model.scene import Scene
from creator_nb.pipelines.animate.motion_files import clip_motion
from creator_nb.pipelines.animate.motions import FOUR_LEGGED_CMU, builtin_motion, four_legged, retarget_yaml, stick_figure
from creator_nb.pipelines.animate.retarget import family_names
from creator_nb.widgets.animate.motions import VIDEO_CHOICES, MotionPanel
from creator_nb.widgets.rig.panel import RigPanel
from creator_nb.widgets.timeline import Timeline
from creator_nb.widgets.view.viewport import Viewport


@pytest.fixture
def app_parts():
    s = Scene()
    m = stick_figure(detail=4)
    s.models = [m]
    s.selection = 0
    vp = Viewport(s, width=160, height=160)
    tl = Timeline(s, vp)
    seen = []
    return s, m, tl, MotionPanel(s, tl, progress=lambda f, step: seen.append(f)), seen


def upload(widget, name, data):
    """What ipywidgets 8's FileUpload sets when the user picks a file."""
    widget.value = ({"name": name, "type": "", "size": len(data), "content": memoryview(data),
                     "last_modified": datetime.datetime.now(datetime.timezone.utc)},)


def bvh_of(tmp_path, move, family="cmu", name=None):
    h = stick_figure(detail=3)
    motion = clip_motion(builtin_motion(move, model=h), h.skeleton, family_names(family))
    return write_bvh(motion, tmp_path / (name or f"{move}.bvh")).read_bytes()


def test_each_move_is_a_clip_in_the_timelines_menu(app_parts):
    s, m, tl, panel, _ = app_parts
    for i, move in enumerate(["jump", "wave"]):
        panel.move.value = move
        panel.add_button.click()
        assert len(s.clips) == i + 1 and tl.clip is s.clips[-1] and s.clips[-1].drives(m)
        assert tl.clip_menu.value == i and len(tl.clip_menu.options) == i + 1
    assert "figure wave" in panel.status.value and "data-kind='ok'" in panel.status.value
    tl.handle({"type": "clip", "value": 0})         # picking the other clip in the menu
    assert tl.clip.name == "figure jump"


@pytest.mark.parametrize("family, label", [("cmu", "CMU"), ("mixamo", "Mixamo/Rokoko"),
                                           ("animated_drawings", "AnimatedDrawings")])
def test_a_bvh_upload_says_which_joint_map_it_used(tmp_path, app_parts, family, label):
    s, m, tl, panel, _ = app_parts
    upload(panel.bvh_upload, "run.bvh", bvh_of(tmp_path, "run", family))
    assert len(s.clips) == 1 and tl.clip.n_keys > 0 and tl.clip.drives(m)
    assert f"<b>{label}</b>" in panel.status.value
    assert panel.bvh_upload.value == ()               # ready for the same file again


def test_an_upload_no_naming_fits_names_the_joints_missing(tmp_path, app_parts):
    s, m, tl, panel, _ = app_parts
    h = stick_figure(detail=3)
    odd = {n: f"b{i}" for i, n in enumerate(h.skeleton.names)}
    data = write_bvh(clip_motion(builtin_motion("walk", model=h), h.skeleton, odd), tmp_path / "odd.bvh").read_bytes()
    upload(panel.bvh_upload, "odd.bvh", data)
    assert not s.clips and "data-kind='error'" in panel.status.value
    assert "no joint" in panel.status.value and "left_knee" in panel.status.value.lower().replace("leftknee", "left_knee")
    upload(panel.bvh_upload, "broken.bvh", b"HIERARCHY\nROOT")
    assert not s.clips and "data-kind='error'" in panel.status.value


def test_speed_retimes_the_played_clip_and_is_saved(tmp_path, app_parts):
    s, m, tl, panel, _ = app_parts
    panel.handle({"type": "move", "value": "walk"})
    length = tl.clip.end_time
    panel.speed.value = 2.0
    assert np.isclose(tl.clip.end_time, length / 2) and np.isclose(tl.slider.max, length / 2)
    s.save(tmp_path / "s.creator.zip")
    back = Scene.load(tmp_path / "s.creator.zip")
    assert back.clips[0].speed == 2.0 and np.isclose(back.clips[0].end_time, length / 2)
    panel.handle({"type": "move", "value": "jump"})   # a new clip shows its own speed
    assert panel.speed.value == 1.0


@pytest.mark.parametrize("choice", list(VIDEO_CHOICES)[:3])
def test_export_video_writes_the_file_with_the_progress_bar(tmp_path, app_parts, choice):
    s, m, tl, panel, seen = app_parts
    panel.handle({"type": "move", "value": "wave"})
    s.fps = 6
    panel.handle({"type": "video", "value": choice, "path": tmp_path / ("v" + VIDEO_CHOICES[choice][0])})
    assert panel.last_video is not None and panel.last_video.stat().st_size > 0
    assert "creator-download" in panel.status.value
    assert seen[0] == 0.0 and seen[-1] is None and max(f for f in seen if f is not None) == 1.0


def test_video_without_a_clip_or_photo_says_why(app_parts, tmp_path):
    s, m, tl, panel, _ = app_parts
    panel.handle({"type": "video", "value": "MP4 of the 3-D view", "path": tmp_path / "v.mp4"})
    assert "data-kind='error'" in panel.status.value and not (tmp_path / "v.mp4").exists()
    panel.handle({"type": "move", "value": "wave"})
    panel.handle({"type": "video", "value": "MP4 of the photo", "path": tmp_path / "p.mp4"})
    assert "photo" in panel.status.value and "data-kind='error'" in panel.status.value


def test_four_legged_figure_rigged_with_named_spheres_walks_by_a_retarget_file(tmp_path):
    s = Scene()
    animal = four_legged(detail=5)
    J, names = animal.skeleton.J, list(animal.skeleton.names)
    animal.skeleton = None
    s.models = [animal]
    s.selection = 0
    vp = Viewport(s, width=160, height=160)
    tl = Timeline(s, vp)
    rig = RigPanel(s, vp)
    rig.method.value = "spheres"
    rig.linker.set_spheres(SphereMesh(centers=J.copy(), radii=np.full(len(J), 0.05), edges=np.zeros((0, 2), np.int64),
                                      vertex_sphere=np.zeros(0, np.int64)))
    chains = [[0, 1, 2, 3], [0, 4], [1, 5, 6, 7], [1, 8, 9, 10], [0, 11, 12, 13], [0, 14, 15, 16]]
    for ch in chains:
        rig.linker.new_chain()
        for i in ch:
            rig.linker.link(i)
    rig.linker.names.value = ", ".join(names)         # the naming control, in link order
    assert "1=torso" in rig.linker.status.value
    assert rig.rig() and animal.skeleton.names[:len(names)] == names
    # each branch hangs from a joint of its own, named by the two spheres
    assert "torso>left_front_shoulder" in animal.skeleton.names and "hip>torso" in animal.skeleton.names
    panel = MotionPanel(s, tl)
    upload(panel.bvh_upload, "walk.bvh", bvh_of(tmp_path, "walk"))
    first = s.clips[-1]
    # the human naming reaches only the back: the status says how few joints it drives
    assert "CMU" in panel.status.value and f"of {animal.skeleton.k} joints" in panel.status.value
    upload(panel.map_upload, "four_legs.yaml", retarget_yaml(FOUR_LEGGED_CMU).encode())
    clip = s.clips[-1]
    assert clip is not first and tl.clip is clip and clip.drives(animal)
    assert "retarget file four_legs.yaml" in panel.status.value and f"{len(FOUR_LEGGED_CMU)} of" in panel.status.value
    # the front legs swing as the arms did: the shoulder turns the bone to the knee, about x
    for leg in ("left_front_shoulder", "right_front_shoulder", "left_back_hip", "right_back_hip"):
        assert np.ptp(clip.rotations[:, names.index(leg), 0]) > 0.05
    assert np.allclose(clip.rotations[:, names.index("torso")], clip.rotations[0, names.index("torso")])
    # a map that does not fit the last motion file is kept for the next one, and the status says so
    upload(panel.bvh_upload, "walk_mixamo.bvh", bvh_of(tmp_path, "walk", "mixamo"))
    assert "data-kind='error'" in panel.status.value and "LeftShoulder" in panel.status.value
    upload(panel.map_upload, "four_legs.yaml", retarget_yaml(FOUR_LEGGED_CMU).encode())
    assert "four_legs.yaml kept" in panel.status.value and panel.config[0] == "four_legs.yaml"
    n = len(s.clips)
    upload(panel.bvh_upload, "walk.bvh", bvh_of(tmp_path, "walk"))
    assert len(s.clips) == n + 1 and "retarget file four_legs.yaml" in panel.status.value
    # a joint map naming joints the rig lacks is refused with their names
    upload(panel.map_upload, "bad.yaml", retarget_yaml({"tentacle_3": ("LeftHip", "LeftKnee")}).encode())
    assert "tentacle_3" in panel.status.value and "data-kind='error'" in panel.status.value
    s.save(tmp_path / "animal.creator.zip")
    back = Scene.load(tmp_path / "animal.creator.zip")
    assert back.models[0].skeleton.names == animal.skeleton.names and any(c.name == clip.name for c in back.clips)


def test_names_box_refuses_duplicates_and_too_many():
    s = Scene()
    vp = Viewport(s, width=120, height=120)
    rig = RigPanel(s, vp)
    L = rig.linker
    L.set_spheres(SphereMesh(centers=np.eye(3), radii=np.full(3, 0.1), edges=np.zeros((0, 2), np.int64),
                             vertex_sphere=np.zeros(0, np.int64)))
    L.link(2), L.link(0)
    L.names.value = "a, a"
    assert "twice" in L.status.value
    L.names.value = "a, b, c"
    assert "3 names for 2" in L.status.value
    L.names.value = "tip, "
    assert L.joint_names() == {2: "tip"} and "2=tip" in L.status.value


def test_a_joint_file_rigs_the_model_with_its_named_joints(tmp_path):
    from creator_nb.model.frame import Frame
    s = Scene()
    fig = stick_figure(detail=4)
    sk = fig.skeleton
    fig.skeleton = None
    frame = Frame((300.0, 250.0), 120.0)
    fig.meta["origin_px"], fig.meta["px_per_unit"] = list(frame.origin_px), frame.px_per_unit
    s.models = [fig]
    s.selection = 0
    tl = Timeline(s)
    panel = MotionPanel(s, tl)
    px = frame.to_pixels(sk.J)
    lines = ["width: 600", "height: 500", "skeleton:"]
    for j, n in enumerate(sk.names):
        parent = "null" if sk.P[j] < 0 else sk.names[sk.P[j]]
        lines += [f"- name: {n}", f"  parent: {parent}", f"  loc: [{px[j, 0]:.3f}, {px[j, 1]:.3f}]"]
    upload(panel.joint_upload, "char_cfg.yaml", ("\n".join(lines) + "\n").encode())
    assert fig.skeleton is not None and list(fig.skeleton.names) == list(sk.names), panel.status.value
    assert np.allclose(fig.skeleton.J[:, :2], sk.J[:, :2], atol=1e-3)
    assert "Rigged figure from char_cfg.yaml" in panel.status.value
    panel.handle({"type": "move", "value": "jump"})          # the named rig takes a built-in move
    assert s.clips and tl.clip.drives(fig) and tl.clip.n_keys
    upload(panel.joint_upload, "bones.txt", b"1 0 0 0\n#\n#\n")
    assert "not a joint file" in panel.status.value


def test_a_tgf_joint_file_rigs_a_four_legged_figure(tmp_path):
    from creator_nb.io.rig_files import write_tgf
    s = Scene()
    animal = four_legged(detail=4)
    sk = animal.skeleton
    animal.skeleton = None
    s.models = [animal]
    s.selection = 0
    panel = MotionPanel(s)
    write_tgf(tmp_path / "animal.tgf", sk)
    upload(panel.joint_upload, "animal.tgf", (tmp_path / "animal.tgf").read_bytes())
    assert animal.skeleton is not None and np.allclose(animal.skeleton.J, sk.J), panel.status.value
    assert np.allclose(animal.W.sum(axis=1), 1)
