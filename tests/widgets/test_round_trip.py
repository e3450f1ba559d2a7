"""Every kind of state a person makes in the app, built through the widgets' own events, saved,
opened in a fresh Python process, and compared there view by view and export by export.

The state: a drawn outline made 3-D (the sketch canvas's pointer events and Make 3D), rigged from
the nine template joints clicked on it and posed by dragging a joint (the Rig tab), MagicToon's
two-endpoint clip (Animate), ANIMA's labelled handles and a prompt animation (the Open mesh tab),
a photo with the model placed twice, a motion path and a walk (the In a photo tab's clicks).
What is compared: the scene's contents, what the 3-D view's meshes hold, the timeline's clip menu,
the AR view's instances, and the bytes of the GLB, the AR GLB and the AR PNG.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]

#: Run in both processes: what a person sees and gets, as a JSON-able dict of digests.
FINGERPRINT = r'''
import hashlib, json, numpy as np
from creator_nb.io.gltf import read_glb

def _h(a):
    a = np.ascontiguousarray(np.asarray(a))
    return hashlib.sha256(a.tobytes() + str(a.dtype).encode() + str(a.shape).encode()).hexdigest()[:16]

def _glb(path):
    doc = read_glb(path)
    gltf = json.loads(doc["gltf"].to_json())
    gltf.pop("asset", None)
    blob = doc["gltf"].binary_blob() or b""
    return hashlib.sha256(json.dumps(gltf, sort_keys=True).encode() + blob).hexdigest()[:16]

def fingerprint(app, out_dir):
    sc = app.scene
    fp = {"strokes": [_h(s.points) for s in sc.strokes],
          "models": [(m.name, _h(m.V), _h(m.F), None if m.texture is None else _h(m.texture)) for m in sc.models],
          "rigs": [(m.skeleton.names, _h(m.skeleton.J), _h(np.round(m.W, 12)), _h(m.pose.rotations))
                   for m in sc.models if m.is_rigged],
          "clips": [(type(c).__name__, c.name, round(float(c.end_time), 6), c.drives(m))
                    for c in sc.clips for m in sc.models[:1]],
          "clip_menu": [o[0] for o in app.timeline.clip_menu.options],
          "handles": [(m.handles.labels, _h(m.handles.key_bc), list(map(int, m.handles.picked)), m.handles.active)
                      for m in sc.models if m.handles is not None],
          "placements": [(p.model, _h(np.round(p.position, 9)), p.walk is not None) for p in sc.ar.placements],
          "path": sc.ar.path}
    vp = app.viewport
    fp["viewport"] = [_h(np.round(np.asarray(vp.mesh_of(m).geometry.attributes["position"].array, float), 5))
                      for m in sc.models if vp.mesh_of(m) is not None]
    fp["bones"] = [_h(np.round([b.quaternion for b in vp.rig.bones_of(m)], 9)) for m in sc.models if m.is_rigged]
    fp["ar_instances"] = sorted(c.name for c in app.ar_view.instance_meshes())
    assert app.export_glb(out_dir + "/scene.glb"), app.status
    fp["glb"] = _glb(out_dir + "/scene.glb")
    fp["ar_glb"] = _glb(app.ar_view.export_glb(out_dir + "/ar.glb"))
    png = app.ar_view.export_png(out_dir + "/ar.png")
    from PIL import Image
    fp["ar_png"] = _h(np.asarray(Image.open(png)))
    return fp
'''

REOPEN = FINGERPRINT + r'''
import sys
from creator_nb.widgets.app import CreatorApp
app = CreatorApp()
assert app.open_scene(sys.argv[1]), app.status
print(json.dumps(fingerprint(app, sys.argv[2])))
'''


def _draw(app, pts):
    c = app.sketch
    c.handle_pointer("down", *pts[0])
    for x, y in pts[1:]:
        c.handle_pointer("move", x, y)
    c.handle_pointer("up", *pts[-1])


def _plane():
    from creator_nb.algorithms.camera import pinhole as cam
    from creator_nb.algorithms.camera.plane import PlaneFit
    from creator_nb.io.rgbd import ARPhoto
    from creator_nb.model.placement import ARPlane

    W, H = 240, 180
    K = cam.intrinsics_from_fov(W, H, 60.0)
    T = cam.look_at_pose([0, 1.5, 0], [0, 1.5 - np.tan(np.radians(20)), -1.0])
    corners = np.array([[-2, 0, -5], [2, 0, -5], [2, 0, -1], [-2, 0, -1]], float)
    cc = (np.column_stack([corners, np.ones(4)]) @ np.linalg.inv(T).T)[:, :3]
    fit = PlaneFit(normal=T[:3, :3].T @ [0, 1, 0], offset=1.5, point=cc.mean(axis=0), corners=cc, area=16,
                   source="clicks")
    rgb = (np.indices((H, W)).sum(axis=0)[..., None] % 50 * 4 + np.array([60, 80, 100])).astype(np.uint8)
    return ARPlane.from_fit(ARPhoto(rgb=rgb, K=K, depth=np.full((H, W), 4.0)), fit)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    from creator_nb.model.placement import ARScene
    from creator_nb.pipelines.anima.examples import label_person, person_model
    from creator_nb.widgets.app import CreatorApp

    app = CreatorApp()
    app.scene.clear_strokes()
    t = np.linspace(0, 2 * np.pi, 90)
    _draw(app, np.column_stack([300 + 110 * np.cos(t), 230 + 150 * np.sin(t)]).tolist())
    assert app.make_3d(), app.status
    # the Rig tab: the nine template joints clicked on the model, Rig, then a joint dragged (a pose)
    from scipy.spatial.transform import Rotation

    from creator_nb.pipelines.rig.posing import joint_positions
    from tests.widgets.rig.test_panel import _click_point

    model = app.scene.models[0]
    app.show_tab("Rig")
    for name in ("head", "neck", "pelvis", "left_shoulder", "right_shoulder", "left_hand", "right_hand",
                 "left_foot", "right_foot"):
        app.rig_panel.place_picker.set_state({"point": list(_click_point(model, name)),
                                              "object": app.viewport.mesh_of(model)})
    assert app.rig_panel.rig(), app.status
    sk = model.skeleton
    j, s = sk.index("left_hand"), sk.index("left_shoulder")
    X = joint_positions(sk, model.pose)
    ctl = app.viewport.rig.controller_of(model)
    target = X[s] + Rotation.from_euler("z", -40, degrees=True).apply(0.9 * (X[j] - X[s]))
    ctl.handle({"type": "press", "object": ctl.handles[j], "point": X[j]})
    ctl.handle({"type": "move", "object": ctl.plane, "point": target})
    ctl.handle({"type": "release", "object": ctl.plane, "point": target})
    assert not model.pose.is_identity()
    app.show_tab("Sketch")
    app.animate_panel.handle({"type": "animate"})            # MagicToon's two endpoints
    # ANIMA: a labelled person, a handle picked, a prompt animation
    person = person_model(target_vertices=500)
    label_person(person)
    app.scene.add_model(person)
    app.anima.prompt.value = "wave the right hand"
    assert app.anima.animate(), app.anima.status_text
    person.handles.picked = [0, 1, 2]
    # the photo: the drawn model placed, copied, and walking a path
    app.scene.ar = ARScene(plane=_plane())
    app.scene.selection = 0
    view = app.ar_view
    view.handle_event({"type": "click", "pixel": (70, 140)})
    view.handle_event({"type": "dblclick", "pixel": (170, 140)})
    view.ar.selected = 0
    view.path_mode.value = True
    for uv in ((70, 140), (120, 130), (170, 145)):
        view.handle_event({"type": "click", "pixel": uv})
    view.walk_button.click()
    view.path_mode.value = False
    assert view.actions, "the walk plays in the browser"
    view.stop_button.click()       # a scene opens paused, its walks standing: compare it so
    out = tmp_path_factory.mktemp("round_trip")
    exec(compile(FINGERPRINT, "fingerprint", "exec"), ns := {})
    before = ns["fingerprint"](app, str(out))
    assert app.save_scene(str(out / "all.creator.zip")), app.status
    return app, out, before


def test_the_state_holds_every_kind(built):
    app, _, fp = built
    kinds = {k for k, *_ in fp["clips"]}
    assert {"Clip", "DeformClip"} <= kinds, fp["clips"]
    assert len(fp["placements"]) == 2 and fp["placements"][0][2], "the copy and the walk are there"
    assert fp["handles"] and fp["handles"][0][2] == [0, 1, 2]
    assert len(fp["strokes"]) >= 1 and len(fp["models"]) == 2 and len(fp["rigs"]) == 1


def test_a_fresh_process_shows_and_exports_the_same(built):
    app, out, before = built
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""),
           "MPLBACKEND": "Agg"}
    again = out / "again"
    again.mkdir()
    run = subprocess.run([sys.executable, "-c", REOPEN, str(out / "all.creator.zip"), str(again)],
                         capture_output=True, text=True, env=env, cwd=str(REPO), timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    after = json.loads(run.stdout.strip().splitlines()[-1])
    before = json.loads(json.dumps(before))           # tuples as lists, as the other side printed them
    for key in before:
        assert after[key] == before[key], f"{key} differs after reopening"
