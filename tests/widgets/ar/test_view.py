"""The AR view without a browser: fake clicks, instances sharing geometry, refusals shown."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pythreejs as p3
import pytest

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.plane import PlaneFit
from creator_nb.io.rgbd import ARPhoto
from creator_nb.model.placement import ARPlane, ARScene
from creator_nb.model.scene import Model, Scene
from creator_nb.widgets.ar import ARView

W, H = 320, 240
K = cam.intrinsic_matrix(300.0, 300.0, (W - 1) / 2, (H - 1) / 2)


def make_scene(depth=True):
    T = cam.look_at_pose([0, 1.5, 0], [0, 1.5 - np.tan(np.radians(15)), -1.0])
    Ti = np.linalg.inv(T)
    corners = np.array([[-2, 0, -5], [2, 0, -5], [2, 0, -1], [-2, 0, -1]], float)
    cc = (np.column_stack([corners, np.ones(4)]) @ Ti.T)[:, :3]
    fit = PlaneFit(normal=T[:3, :3].T @ [0, 1, 0], offset=1.5, point=cc.mean(axis=0), corners=cc, area=16, source="clicks")
    d = np.full((H, W), 3.0) if depth else None
    photo = ARPhoto(rgb=np.full((H, W, 3), 100, np.uint8), K=K, depth=d)
    import trimesh

    m = trimesh.creation.box(extents=(1, 2, 1))
    V = np.asarray(m.vertices)
    model = Model(V=V, F=np.asarray(m.faces), UV=np.zeros((len(V), 2)), texture=np.full((2, 2, 4), 200, np.uint8))
    sc = Scene()
    sc.add_model(model)
    sc.ar = ARScene(plane=ARPlane.from_fit(photo, fit))
    return sc


def test_click_then_double_click_places_instances_sharing_geometry():
    sc = make_scene()
    view = ARView(sc, width=320)
    p = view.handle_event({"type": "click", "pixel": (160, 200)})
    assert p is not None and len(sc.ar.placements) == 1
    for u in (80, 240):
        view.handle_event({"type": "dblclick", "pixel": (u, 190)})
    meshes = view.instance_meshes()
    assert len(meshes) == 3
    assert meshes[0].geometry is meshes[1].geometry is meshes[2].geometry  # copies are instances
    assert meshes[0].material is meshes[2].material
    # the mesh transform puts the model's base where the placement says
    M = sc.ar.placements[1].matrix(sc.models[0].V)
    assert np.allclose(meshes[1].position, M[:3, 3])
    names = [c.name for c in view.root.children]
    assert "grid" in names and "occluder" in names and sum(n.startswith("shadow") for n in names) == 3


def test_a_dom_click_becomes_a_pixel():
    sc = make_scene()
    view = ARView(sc, width=320)
    view._on_dom({"type": "click", "relativeX": 0.5 * W, "relativeY": 200 + 0.5, "timeStamp": 1000.0})
    p = sc.ar.placements[0]
    uv, _ = sc.ar.plane.project(p.position[None])
    assert np.allclose(uv[0], [(0.5 * W) - 0.5, 200], atol=1e-6)


def test_camera_and_photo_plane_from_the_intrinsics():
    sc = make_scene(depth=False)
    view = ARView(sc, width=320)
    assert view.camera.fov == pytest.approx(np.degrees(2 * np.arctan(H / 600)))
    assert view.camera.aspect == pytest.approx(W / H)
    photo = view._photo
    D = np.linalg.norm(np.subtract(photo.position, view.camera.position))
    assert photo.geometry.width == pytest.approx(D * W / 300) and photo.geometry.height == pytest.approx(D * H / 300)
    assert photo.material.depthTest is False and photo.renderOrder == -2
    assert "occluder" not in [c.name for c in view.root.children]  # no depth, no occluder


def test_refused_clicks_change_nothing_and_say_why():
    sc = make_scene()
    view = ARView(sc, width=320)
    assert view.handle_event({"type": "click", "pixel": (160, 3)}) is None  # the sky
    assert "horizon" in view.status.value and not sc.ar.placements
    sc.selection = -1
    assert view.handle_event({"type": "click", "pixel": (160, 200)}) is None
    assert "No model" in view.status.value


def test_turn_and_size_sliders_act_on_the_selected_placement():
    sc = make_scene()
    view = ARView(sc, width=320)
    view.handle_event({"type": "click", "pixel": (160, 200)})
    s0 = sc.ar.placements[0].scale
    view.yaw.value = 90
    view.size.value = 2.0
    p = sc.ar.placements[0]
    assert p.yaw == pytest.approx(np.pi / 2) and p.scale == pytest.approx(2 * s0)
    mesh = view.instance_meshes()[0]
    assert mesh.scale[0] == pytest.approx(2 * s0) and np.allclose(mesh.quaternion, p.quaternion())
    # moving it (from code, not a click) moves its mesh too
    sc.ar.update(0, sc.models[0].V, position=sc.ar.plane.hit((100, 210)))
    assert np.allclose(view.instance_meshes()[0].position, p.matrix(sc.models[0].V)[:3, 3])
    view.remove.click()
    assert not sc.ar.placements and not view.instance_meshes()


def test_a_browser_double_click_copies_without_moving_the_original():
    sc = make_scene()
    view = ARView(sc, width=320)
    view.handle_event({"type": "click", "pixel": (160, 200), "time": 0.0})
    first = sc.ar.placements[0].position.copy()
    # what a browser sends for a double click elsewhere: click, click, dblclick
    for kind, t in (("click", 5.0), ("click", 5.1), ("dblclick", 5.1)):
        view.handle_event({"type": kind, "pixel": (90, 190), "time": t})
    assert len(sc.ar.placements) == 2
    assert np.allclose(sc.ar.placements[0].position, first)
    assert np.allclose(sc.ar.placements[1].position, sc.ar.plane.hit((90, 190)))


def test_a_photo_without_depth_or_sheet_asks_for_four_corners():
    rng = np.random.default_rng(0)
    photo = ARPhoto(rgb=rng.uniform(0, 80, (H, W, 3)).astype(np.uint8), K=K)
    sc = make_scene()
    view = ARView(sc, width=320)
    assert view.load_photo(photo) is False
    assert "four corners" in view.status.value
    for uv in ([100, 150], [220, 150], [260, 220]):
        view.handle_event({"type": "click", "pixel": uv})
    assert "Corner 3 of 4" in view.status.value
    # a criss-cross fourth click is refused and the clicks start again
    view.handle_event({"type": "click", "pixel": [200, 140]})
    assert "convex" in view.status.value and view._corners is not None
    for uv in ([100, 150], [220, 150], [260, 220], [60, 220]):
        view.handle_event({"type": "click", "pixel": uv})
    assert view._corners is None and sc.ar.plane.source == "clicks"
    assert sc.ar.plane.camera_pose[1, 3] == pytest.approx(1.5)  # the assumed camera height
    assert view.handle_event({"type": "click", "pixel": (160, 200)}) is not None


def test_uploads_open_a_photo_with_depth(tmp_path):
    import datetime
    import io

    from PIL import Image

    def png(a):
        b = io.BytesIO()
        Image.fromarray(a).save(b, format="PNG")
        return b.getvalue()

    view = ARView(Scene(), width=320, upload=True)
    assert view.open_uploads() is False and "No photo" in view.status.value
    # a floor seen from 1.5 m (depth in millimetres), as the depth camera writes it
    T = cam.look_at_pose([0, 1.5, 0], [0, 1.5 - np.tan(np.radians(25)), -1.0])
    from creator_nb.io.rgbd import DEFAULT_FOV_X

    # an upload carries no intrinsics: the photo gets the default field of view
    rays = cam.pixel_rays(cam.intrinsics_from_fov(W, H, DEFAULT_FOV_X), W, H).reshape(-1, 3) @ T[:3, :3].T
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(rays[:, 1] < 0, -1.5 / rays[:, 1], 0)
    t[t > 8] = 0  # beyond the depth camera's range
    depth_mm = np.round(t * 1000).astype(np.uint16).reshape(H, W)
    def upload(name, data):
        return ({"name": name, "type": "image/png", "size": len(data), "last_modified": datetime.datetime(2024, 1, 1),
                 "content": memoryview(data)},)

    view.photo_upload.value = upload("room.png", png(np.full((H, W, 3), 120, np.uint8)))
    view.depth_upload.value = upload("depth.png", png(depth_mm))
    assert view.open_uploads() is True
    assert view.scene.ar.plane.source == "depth"
    assert view.scene.ar.plane.camera_pose[1, 3] == pytest.approx(1.5, rel=0.02)


def test_draw_a_path_and_walk_it_in_the_browser():
    sc = make_scene()
    view = ARView(sc, width=320)
    view.handle_event({"type": "click", "pixel": (60, 200)})
    view.path_mode.value = True
    for uv in ((60, 200), (160, 190), (260, 200), (160, 3)):  # the last is the sky: refused
        view.handle_event({"type": "click", "pixel": uv})
    assert len(view.path_pixels) == 3 and "horizon" in view.status.value
    assert len(sc.ar.placements) == 1  # path clicks place nothing
    assert "path" in [c.name for c in view.root.children]
    clip = view.start_walk(duration=2.0)
    assert clip is not None and 0 in view.walks and not view.path_mode.value
    action = view.actions[0]
    assert action.localRoot is view.instance_meshes()[0] and action.loop == "LoopRepeat"
    pos_track = action.clip.tracks[0]
    assert pos_track.name == ".position" and len(pos_track.times) == len(clip.model_times)
    # the first key puts the mesh where the walk starts: the first path point
    from creator_nb.pipelines.ar.walk import placement_at

    start = placement_at(sc.ar.placements[0], clip, 0.0).matrix(sc.models[0].V)[:3, 3]
    assert np.allclose(np.asarray(pos_track.values[:3]), start, atol=1e-5)
    assert sc.ar.placements[0].walk is clip and sc.ar.walking and not sc.ar.path   # in the scene
    view.stop_walks()            # they stop; the walk stays with its placement
    assert not view.actions and not sc.ar.walking and sc.ar.placements[0].walk is clip
    assert "shadow 0" in [c.name for c in view.root.children]     # standing: its shadow is back
    view.clear_walks_button.click()
    assert not view.walks and sc.ar.placements[0].walk is None


def test_a_new_model_in_the_scene_is_drawn_in_the_photo():
    """Make 3D again or opening a file replaces the models: the photo shows the new one, not the old."""
    import trimesh

    sc = make_scene()
    view = ARView(sc, width=320)
    view.handle_event({"type": "click", "pixel": (160, 200)})
    old = view.instance_meshes()[0].geometry
    m = trimesh.creation.icosphere(subdivisions=1)
    V = np.asarray(m.vertices)
    sc.set_models([Model(V=V, F=np.asarray(m.faces), name="ball")])    # no texture: plain
    mesh = view.instance_meshes()[0]
    assert mesh.geometry is not old
    assert len(mesh.geometry.attributes["position"].array) == len(V)
    assert mesh.material.map is None


def test_buttons_keep_their_labels_in_a_narrow_tab():
    view = ARView(make_scene(), width=320, upload=True)
    for b in (view.occlusion, view.shadows, view.remove, view.path_mode, view.photo_upload, view.open_button):
        assert b.layout.width == "auto"
    rows = [c for c in view.children if isinstance(c, type(view.children[0])) and view.occlusion in c.children]
    assert rows and rows[0].layout.flex_flow == "row wrap"


def test_export_writes_the_walks_playing_in_the_view(tmp_path):
    from creator_nb.pipelines.ar.export import WALK_ANIMATION
    from creator_nb.io.gltf import read_glb

    sc = make_scene()
    view = ARView(sc, width=320)
    js = tmp_path / "model-viewer.min.js"
    js.write_text("/* stand-in for the bundle */")
    assert view.export_model_viewer(tmp_path / "empty", model_viewer_js=js) is None
    assert "No model is placed" in view.status.value and not (tmp_path / "empty").exists()  # said, not raised
    view.handle_event({"type": "click", "pixel": (60, 200)})
    view.handle_event({"type": "dblclick", "pixel": (200, 200)})
    view.path_pixels = [(60, 200), (160, 190), (260, 200)]
    view.ar.selected = 0
    clip = view.start_walk(duration=2.0)
    page = view.export_model_viewer(tmp_path / "site", model_viewer_js=js)
    assert page is not None and "autoplay" in page.read_text()
    doc = read_glb(tmp_path / "site" / "scene.glb")
    chans = doc["animations"][WALK_ANIMATION]
    assert {doc["gltf"].nodes[n].name for n, *_ in chans} == {"placement0"}  # only the walking one
    assert all(np.allclose(times, clip.model_times, atol=1e-6) for _, _, times, _ in chans)


# -- the pose of the 3-D view at the scene's time ------------------------------------------
def _posed_scene():
    from creator_nb.pipelines.animate.motions import stick_figure

    sc = make_scene(depth=False)
    fig = stick_figure(height=1.0, detail=6)
    fig.texture = np.full((2, 2, 4), 200, np.uint8)
    sc.set_models([fig])
    sc.ar.add(0, fig.V, position=(0.0, 0.0, -3.0))
    return sc, fig


def _shown(view):
    return np.asarray(view.instance_meshes()[0].geometry.attributes["position"].array, float)


def test_the_photo_shows_a_clip_at_the_scene_time_as_the_3d_view_does():
    from creator_nb.pipelines.animate.motions import builtin_motion
    from creator_nb.widgets.timeline import Timeline

    sc, fig = _posed_scene()
    sc.clips = [builtin_motion("wave", fig.skeleton).aim_at(fig)]
    view = ARView(sc, width=320)
    timeline = Timeline(sc)                 # no viewport: it poses the model in the kernel
    timeline.handle({"type": "scrub", "value": 0.5})
    seen = fig.posed_vertices()             # what the 3-D view draws
    assert not np.allclose(seen, fig.V, atol=1e-3)
    assert np.allclose(_shown(view), seen, atol=1e-5)
    # the mesh still stands where it was placed (a pose moves the model, not its base)
    M = sc.ar.placements[0].matrix(fig.V)
    assert np.allclose(view.instance_meshes()[0].position, M[:3, 3])


def test_the_photo_follows_a_pose_edited_by_hand_and_a_whole_model_clip():
    from scipy.spatial.transform import Rotation

    from creator_nb.pipelines.animate.clips import two_endpoint_clip
    from creator_nb.model.skeleton import Pose

    sc, fig = _posed_scene()
    view = ARView(sc, width=320)
    q = np.tile([0.0, 0.0, 0.0, 1.0], (fig.skeleton.k, 1))
    q[fig.skeleton.names.index("right_shoulder")] = Rotation.from_euler("z", -100, degrees=True).as_quat()
    fig.set_pose(Pose(rotations=q, root_translation=np.zeros(3)))
    assert np.allclose(_shown(view), fig.posed_vertices(), atol=1e-5)
    assert not np.allclose(_shown(view), fig.V, atol=1e-3)
    fig.pose.root_translation = [0.0, 0.2, 0.0]     # code changing the Pose object itself
    assert np.allclose(_shown(view), fig.posed_vertices(), atol=1e-5)
    sc.clips = [two_endpoint_clip([1.0, 0, 0], duration=2.0, model=fig)]
    sc.current_time = 1.0                   # half way: half a unit to the right, posed as it is
    want = fig.posed_vertices() + [0.5, 0.0, 0.0]
    assert np.allclose(_shown(view), want, atol=1e-5)
    names = [c.name for c in view.root.children]
    shadow = view.root.children[names.index("shadow 0")]
    M = sc.ar.placements[0].matrix(fig.V)
    Vw = want @ M[:3, :3].T + M[:3, 3]
    assert shadow.position[0] == pytest.approx((Vw[:, 0].min() + Vw[:, 0].max()) / 2)


def test_the_png_export_shows_the_pose_the_view_shows(tmp_path):
    from PIL import Image

    from creator_nb.pipelines.animate.motions import builtin_motion
    from creator_nb.widgets.timeline import Timeline

    sc, fig = _posed_scene()
    sc.clips = [builtin_motion("jump", fig.skeleton).aim_at(fig)]
    view = ARView(sc, width=320)
    view.shadows.value = False              # the shadow stays on the ground as the figure jumps
    Timeline(sc)
    rest = np.asarray(Image.open(view.export_png(tmp_path / "rest.png")))
    sc.current_time = 0.75                  # in the air
    air = np.asarray(Image.open(view.export_png(tmp_path / "air.png")))
    drawn = lambda img: np.any(img != 100, axis=2)   # noqa: E731 (the photo is flat grey)
    rows = lambda img: np.flatnonzero(drawn(img).any(axis=1))   # noqa: E731
    assert drawn(rest).any() and drawn(air).any()
    assert rows(air)[-1] < rows(rest)[-1] - 2     # the feet left the ground: higher in the picture


def test_while_the_scene_plays_the_photo_plays_it_in_the_browser_too():
    from creator_nb.pipelines.animate.clips import two_endpoint_clip
    from creator_nb.pipelines.animate.motions import builtin_motion
    from creator_nb.widgets.timeline import Timeline
    from creator_nb.widgets.view.viewport import Viewport

    sc, fig = _posed_scene()
    run = builtin_motion("run", model=fig)
    sc.clips = [run]
    view = ARView(sc, width=320)
    timeline = Timeline(sc, Viewport(sc))
    static = view.instance_meshes()[0]
    timeline.handle({"type": "play"})
    (i, mesh), = view.playing_meshes().items()
    group, action, _ = view._playing[0]
    assert isinstance(mesh, p3.SkinnedMesh) and not static.visible
    assert group.position == static.position and group.scale == static.scale   # where it stands
    assert action.timeScale == 1.0 and mesh.skeleton.bones[0].name == fig.skeleton.names[0]
    assert {f"{n}.quaternion" for n in fig.skeleton.names} <= {t.name for t in action.clip.tracks}
    timeline.handle({"type": "pause"})
    assert view.playing_meshes() == {} and static.visible
    assert group not in view.root.children
    from creator_nb.algorithms.rig.skinning import forward_kinematics, lbs
    pose = run.sample(sc.current_time)           # the frame the browser paused on
    R, tr = forward_kinematics(fig.skeleton.J, fig.skeleton.P, pose.rotations, pose.root_translation)
    assert sc.current_time > 0 and np.allclose(_shown(view), lbs(fig.V, fig.W, R, tr), atol=1e-5)
    # a whole-model clip: the object's own transform is animated, the model keeps the pose it has
    sc.clips = [two_endpoint_clip([1.0, 0, 0], duration=2.0, model=fig)]
    fig.pose = run.sample(0.3)
    timeline.handle({"type": "play"})
    (mesh,) = view.playing_meshes().values()
    names = {t.name for t in view._playing[0][1].clip.tracks}
    assert {".position", ".quaternion", ".scale"} <= names
    assert np.allclose(mesh.geometry.attributes["position"].array, fig.posed_vertices(), atol=1e-5)
    timeline.handle({"type": "pause"})


# -- the scene holds it all: two views, a saved file, the exports -----------------------------
def _walking_scene(view):
    view.handle_event({"type": "click", "pixel": (60, 200)})
    view.handle_event({"type": "dblclick", "pixel": (200, 200)})
    view.ar.selected = 0
    view.path_mode.value = True
    for uv in ((60, 200), (160, 190), (260, 200)):
        view.handle_event({"type": "click", "pixel": uv})
    view.walk_button.click()
    return view.ar.placements[0].walk


def test_two_views_of_one_scene_show_the_same_path_and_walks():
    sc = make_scene()
    a, b = ARView(sc, width=320), ARView(sc, width=320)
    a.handle_event({"type": "click", "pixel": (60, 200)})
    a.path_mode.value = b.path_mode.value = True
    a.handle_event({"type": "click", "pixel": (60, 200)})
    b.handle_event({"type": "click", "pixel": (160, 190)})     # either view draws the one path
    assert sc.ar.path == [[60.0, 200.0], [160.0, 190.0]] and a.path_pixels == b.path_pixels
    assert "path" in [c.name for c in a.root.children] and "path" in [c.name for c in b.root.children]
    clip = b.start_walk(duration=2.0)
    assert clip is not None and a.walks == b.walks == {0: clip} and sc.ar.walking
    assert set(a.actions) == set(b.actions) == {0}
    a.grid.value = False                    # a's meshes are rebuilt: its walk goes on playing
    assert set(a.actions) == {0} and a.actions[0].localRoot is a.instance_meshes()[0]
    a.stop_button.click()
    assert not a.actions and not b.actions and b.walks == {0: clip}


_REOPEN = """
import json, sys
import numpy as np
from creator_nb.io.gltf import read_glb
from creator_nb.model.scene import Scene
from creator_nb.pipelines.ar.export import WALK_ANIMATION
from creator_nb.widgets.ar import ARView
sc = Scene.load(sys.argv[1])
view = ARView(sc, width=320)
out = {"walks": {str(i): np.asarray(c.model_position).tolist() for i, c in view.walks.items()},
       "positions": [p.position.tolist() for p in sc.ar.placements], "actions_before": len(view.actions)}
view.walk_button.click()                 # no path drawn: the stored walks play
out["actions"] = sorted(view.actions)
glb = view.export_glb(sys.argv[2] + "/scene.glb")
doc = read_glb(glb)
out["walk_nodes"] = sorted({doc["gltf"].nodes[n].name for n, *_ in doc["animations"][WALK_ANIMATION]})
js = sys.argv[2] + "/model-viewer.min.js"
open(js, "w").write("/* stand-in */")
page = view.export_model_viewer(sys.argv[2] + "/site", model_viewer_js=js)
out["page"] = page.read_text()
print(json.dumps(out))
"""


def test_walks_saved_come_back_in_a_fresh_process_and_go_to_the_exports(tmp_path):
    import json
    import os
    import subprocess
    import sys

    sc = make_scene()
    view = ARView(sc, width=320)
    clip = _walking_scene(view)
    assert clip is not None and set(view.walks) == {0}
    sc.save(tmp_path / "walks.creator.zip")
    repo = str(Path(__file__).resolve().parents[3])
    env = {**os.environ, "PYTHONPATH": repo + os.pathsep + os.environ.get("PYTHONPATH", "")}
    run = subprocess.run([sys.executable, "-c", _REOPEN, str(tmp_path / "walks.creator.zip"), str(tmp_path)],
                         capture_output=True, text=True, env=env, cwd=repo, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    got = json.loads(run.stdout.strip().splitlines()[-1])
    assert list(got["walks"]) == ["0"] and np.allclose(got["walks"]["0"], clip.model_position)
    assert np.allclose(got["positions"], [p.position for p in sc.ar.placements])
    assert got["actions_before"] == 0 and got["actions"] == [0]   # opens standing; Walk plays it
    assert got["walk_nodes"] == ["placement0"]
    assert 'animation-name="walk"' in got["page"] and "1 of them walking" in got["page"]


def test_the_gif_shows_the_scene_s_walks(tmp_path):
    from PIL import Image, ImageSequence

    sc = make_scene(depth=False)
    view = ARView(sc, width=320, grid=False, shadows=False)
    assert view.export_gif(tmp_path / "none.gif") is None and "No placed model has a motion path" in view.status.value
    _walking_scene(view)
    gif = view.export_gif(tmp_path / "walk.gif", fps=4)
    frames = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(Image.open(gif))]
    assert len(frames) >= 8
    moved = lambda a, b: int(np.any(a != b, axis=2).sum())   # noqa: E731
    assert moved(frames[0], frames[len(frames) // 2]) > 50    # the walking copy is elsewhere


def test_the_ar_view_imports_no_algorithms():
    import ast

    folder = Path(__file__).resolve().parents[3] / "creator_nb" / "widgets" / "ar"
    files = sorted(folder.glob("*.py"))
    for f in files:
        for node in ast.walk(ast.parse(f.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            assert not any(n.startswith("creator_nb.algorithms") for n in names), (f.name, names)
        assert len(f.read_text().splitlines()) < 400, f.name


@pytest.mark.parametrize("choice", ["Picture (PNG)", "AR model (GLB)", "Walk (GIF)"])
def test_the_export_button_writes_the_chosen_export_and_offers_it(tmp_path, monkeypatch, choice):
    from creator_nb.widgets.ar.exports import EXPORT_CHOICES
    monkeypatch.chdir(tmp_path)
    sc = make_scene(depth=False)
    view = ARView(sc, width=320)
    view.export_kind.value = choice
    if choice != "Picture (PNG)":      # the photo alone is a picture; nothing to animate is refused
        view.export_button.click()
        assert "color:#b00" in view.status.value and not (tmp_path / EXPORT_CHOICES[choice][1]).exists()
    view.handle_event({"type": "click", "pixel": (160, 200)})
    view.path_pixels = [(120, 200), (160, 190), (200, 200)]
    view.start_walk(duration=0.5)
    view.export_button.click()
    out = tmp_path / EXPORT_CHOICES[choice][1]
    assert out.is_file() and out.stat().st_size > 100, view.status.value
    assert "creator-download" in view.status.value


def test_a_drawing_s_characters_are_placed_as_groups_from_the_view():
    from tests.pipelines.ar.test_drawing import sheet_scene
    sc, boxes = sheet_scene()
    view = ARView(sc, width=320)
    sc.selection = 1                              # a part of character 1
    view.handle_event({"type": "click", "pixel": (160, 200)})
    assert [p.model for p in sc.ar.placements] == [0, 1] and len({p.group for p in sc.ar.placements}) == 1
    view.handle_event({"type": "click", "pixel": (150, 190)})       # moves the character, still one group
    assert len(sc.ar.placements) == 2
    assert np.allclose(sc.ar.placements[0].position, sc.ar.placements[1].position)
    view.handle_event({"type": "dblclick", "pixel": (120, 200)})    # a copy of the character
    assert [p.model for p in sc.ar.placements] == [0, 1, 0, 1] and len({p.group for p in sc.ar.placements}) == 2
    view.place_drawing_button.click()             # the whole sheet, over the drawing
    assert "over the drawing" in view.status.value, view.status.value
    assert [p.model for p in sc.ar.placements] == [0, 1, 2] and len({p.group for p in sc.ar.placements}) == 2
    assert len(view.instance_meshes()) == 3


def test_the_size_slider_scales_a_character_as_a_whole():
    from tests.pipelines.ar.test_drawing import sheet_scene
    sc, _ = sheet_scene()
    view = ARView(sc, width=320)
    view.place_drawing()
    sc.ar.selected = 1
    s0 = sc.ar.placements[1].scale
    view.size.value = 2 * view.size.value
    assert sc.ar.placements[0].scale == pytest.approx(sc.ar.placements[1].scale) == pytest.approx(2 * s0, rel=1e-6)
    assert sc.ar.placements[2].scale != pytest.approx(2 * s0)
