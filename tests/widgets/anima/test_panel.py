"""AnimaPanel: fake front-end events (picker states, drags, uploads) and assertions on the scene."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh

from creator_nb.pipelines.anima.examples import label_person, person_model
from creator_nb.io.meshes import view_transform
from creator_nb.model.scene import Scene
from creator_nb.widgets.anima import AnimaPanel
from creator_nb.widgets.view.viewport import Viewport


def _obj_bytes(V, F):
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in V]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in F]
    return ("\n".join(lines) + "\n").encode()


def _bar_file(tmp_path, offset=(50.0, 0, 0), scale=10.0):
    m = trimesh.creation.box(extents=(2.0, 0.4, 0.4))
    for _ in range(2):
        m = m.subdivide()
    V = np.asarray(m.vertices) * scale + offset
    path = tmp_path / "bar.obj"
    path.write_bytes(_obj_bytes(V, m.faces))
    return path, V, np.asarray(m.faces)


@pytest.fixture
def panel():
    vp = Viewport(Scene())
    return AnimaPanel(vp)


def _pick(panel, face, point):
    """What a browser sends on a double-click on the mesh: the picker's object, point and faceIndex."""
    mesh = panel.viewport.mesh_of(panel.model)
    panel.picker.set_state({"object": f"IPY_MODEL_{mesh.model_id}", "faceIndex": int(face),
                            "point": [float(c) for c in point]})


def test_open_path_and_upload(tmp_path, panel):
    path, V, F = _bar_file(tmp_path)
    panel.handle({"type": "open", "path": str(path)})
    m = panel.model
    assert m is not None and np.array_equal(m.V, V)       # stored as in the file
    mesh = panel.viewport.mesh_of(m)
    s, off = view_transform(m)
    assert mesh.scale == (s, s, s) and np.allclose(mesh.position, off)   # shown fitted
    assert "no problems" in panel.report.value
    item = {"name": "up.obj", "type": "", "size": 0, "content": memoryview(path.read_bytes()), "last_modified": 0}
    panel.handle({"type": "upload", "value": (item,)})
    assert panel.model.name == "up" and len(panel.scene.models) == 1


def test_bad_file_keeps_the_model(tmp_path, panel):
    path, V, F = _bar_file(tmp_path)
    panel.open_mesh(str(path))
    before = panel.model
    bad = tmp_path / "cloud.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                    b"property float z\nend_header\n0 0 0\n")
    assert panel.open_mesh(str(bad)) is False
    assert panel.model is before and "point cloud" in panel.status_text


def test_hole_reported_and_repaired_on_request(tmp_path, panel):
    m = trimesh.creation.icosphere(subdivisions=2)
    F = np.asarray(m.faces)[1:]                       # one triangle missing: a hole
    path = tmp_path / "holey.obj"
    path.write_bytes(_obj_bytes(m.vertices, F))
    panel.open_mesh(str(path))
    assert "hole" in panel.status_text and panel.repair_button.layout.display == "flex"
    assert panel.model.n_faces == len(F)              # not repaired silently
    panel.repair()
    assert panel.model.n_faces == len(F) + 3 and "filled 1 hole" in panel.status_text


def test_pick_nearest_vertex_of_the_face_and_brush(tmp_path, panel):
    path, V, F = _bar_file(tmp_path)
    panel.open_mesh(str(path))
    m = panel.model
    s, off = view_transform(m)
    face = 7
    tri = m.F[face]
    target = V[tri[2]] * 0.8 + V[tri[0]] * 0.2          # nearest to the third corner
    _pick(panel, face, target * s + off)
    assert panel.selection == [int(tri[2])]
    panel.clear_selection()
    panel.brush.value = 0.15
    _pick(panel, face, target * s + off)
    r = 0.15 / s
    expected = set(np.flatnonzero(np.linalg.norm(V - V[tri[2]], axis=1) <= r).tolist())
    assert set(panel.selection) == expected and len(expected) > 1


def test_pick_off_the_model_is_ignored(tmp_path, panel):
    path, V, F = _bar_file(tmp_path)
    panel.open_mesh(str(path))
    panel.picker.set_state({"object": None, "faceIndex": -1, "point": [0.0, 0.0, 0.0]})
    assert panel.selection == []


def _two_handles(panel):
    m = panel.model
    V = m.V
    left = int(np.argmin(V[:, 0]))
    right = int(np.argmax(V[:, 0]))
    s, off = view_transform(m)
    for v, lab in ((left, "left end"), (right, "right end")):
        face = int(np.flatnonzero((m.F == v).any(axis=1))[0])
        _pick(panel, face, V[v] * s + off)
        panel.label.value = lab
        panel.add_button.click()
    return left, right


def test_labels_make_handles_and_markers(tmp_path, panel):
    path, V, F = _bar_file(tmp_path)
    panel.open_mesh(str(path))
    left, right = _two_handles(panel)
    h = panel.model.handles
    assert h.labels == ["left end", "right end"] and list(h.b) == [left, right]
    assert panel.handle_list.options == ("left end", "right end")
    assert set(panel.drag.handles) == {"left end", "right end"}
    assert panel.viewport.mode.layout.display is None          # the edit toggle appears
    # a second handle on a taken vertex is refused, the handles are kept
    _pick(panel, int(np.flatnonzero((panel.model.F == left).any(axis=1))[0]),
          V[left] * view_transform(panel.model)[0] + view_transform(panel.model)[1])
    panel.label.value = "again"
    panel.add_button.click()
    assert "already belongs" in panel.status_text and h.labels == ["left end", "right end"]


def test_drag_deforms_live_through_the_drag_controller(tmp_path, panel):
    path, V, F = _bar_file(tmp_path)
    panel.open_mesh(str(path))
    left, right = _two_handles(panel)
    panel.viewport.mode.value = "edit"
    marker = panel.drag.handles["right end"]
    start = np.array(marker.position)
    panel.drag.handle({"type": "press", "object": marker, "point": tuple(start)})
    for k in range(1, 4):
        panel.drag.handle({"type": "move", "object": panel.drag.plane, "point": tuple(start + [0, 0.1 * k, 0])})
    panel.drag.handle({"type": "release", "object": panel.drag.plane, "point": tuple(start + [0, 0.3, 0])})
    m = panel.model
    s, off = view_transform(m)
    shown = panel.shown_vertices()
    np.testing.assert_allclose(shown[right], (start + [0, 0.3, 0] - off) / s, atol=1e-5)   # the handle is met
    np.testing.assert_allclose(shown[left], V[left], atol=1e-5)                            # the other holds
    mid = int(np.argmin(np.abs(V[:, 0] - V[:, 0].mean())))
    assert shown[mid, 1] > V[mid, 1]                     # the middle bends along
    assert np.array_equal(m.V, V)                        # the stored rest shape is untouched
    assert "energy:" in panel.energy.value and "–" not in panel.energy.value
    assert np.allclose(marker.position, start + [0, 0.3, 0], atol=1e-6)


def test_keys_play_through_scene_time(tmp_path, panel):
    path, V, F = _bar_file(tmp_path)
    panel.open_mesh(str(path))
    left, right = _two_handles(panel)
    panel.scene.current_time = 0.0
    panel.set_key()
    panel.drag_to("right end", np.array(panel.drag.handles["right end"].position) + [0, 0.4, 0])
    panel.scene.current_time = 1.0
    panel.set_key()
    assert "0.00, 1.00" in panel.keys_info.value
    panel.scene.current_time = 0.5
    half = panel.shown_vertices()[right]
    h = panel.model.handles
    np.testing.assert_allclose(half, h.positions_at(0.5)[1], atol=1e-5)
    assert panel.deformer.cached_frames == [12, 24] or 12 in panel.deformer.cached_frames


@pytest.mark.parametrize("mode", ["normals", "influence", "wireframe", "energy", "texture"])
def test_visual_modes(tmp_path, panel, mode):
    path, V, F = _bar_file(tmp_path)
    panel.open_mesh(str(path))
    _two_handles(panel)
    panel.drag_to("right end", np.array(panel.drag.handles["right end"].position) + [0, 0.3, 0])
    panel.visual.value = mode
    mesh = panel.viewport.mesh_of(panel.model)
    if mode in ("influence", "energy"):
        col = np.asarray(mesh.geometry.attributes["color"].array)
        assert col.shape == (len(V), 3) and np.ptp(col) > 0
        assert mesh.material.vertexColors == "VertexColors"
    elif mode == "normals":
        assert type(mesh.material).__name__ == "MeshNormalMaterial"
    elif mode == "wireframe":
        assert mesh.material.wireframe
    if mode == "influence":
        w = panel.influence()
        assert w[panel.model.handles.vertices("left end")].min() == 1.0
        assert w[panel.model.handles.vertices("right end")].max() == 0.0


def test_prompt_animates_the_person():
    scene = Scene()
    model = person_model(target_vertices=900)
    label_person(model)
    scene.add_model(model)
    panel = AnimaPanel(Viewport(scene))
    ok = panel.animate("make the model's hands clap while having his left leg move forward and right leg move backwards")
    assert ok and "offline plan" in panel.status_text
    h = model.handles
    n_keys = len(h.key_times)
    assert n_keys > 5 and panel.deformer.cached_frames          # the main keys, and the arms' swings between
    assert set(np.linspace(0.0, 2.0, 5)) <= set(np.round(h.key_times, 9))
    gap = [np.linalg.norm(k[h.indices("left hand")].mean(0) - k[h.indices("right hand")].mean(0)) for k in h.key_bc]
    assert min(gap) < 0.3 * gap[0]
    assert not panel.animate("wag the tail")
    assert "tail" in panel.status_text and len(h.key_times) == n_keys     # the keys are kept


def test_app_has_an_open_mesh_tab(tmp_path):
    from creator_nb.widgets.app import CreatorApp
    app = CreatorApp()
    titles = [app.inputs.get_title(i) for i in range(len(app.inputs.children))]
    assert titles[:1] == ["Sketch"] and "Open mesh" in titles
    tab = titles.index("Open mesh")
    path, V, F = _bar_file(tmp_path)
    app.anima.open_mesh(str(path))
    assert app.scene.selected is app.anima.model
    _pick(app.anima, 0, V[F[0][0]] * view_transform(app.anima.model)[0] + view_transform(app.anima.model)[1])
    assert app.anima.selection == []                   # another tab is open: picks are for it
    app.inputs.selected_index = tab
    _pick(app.anima, 0, V[F[0][0]] * view_transform(app.anima.model)[0] + view_transform(app.anima.model)[1])
    assert app.anima.selection == [int(F[0][0])]


def test_the_project_timeline_scrubs_anima_keys():
    from creator_nb.widgets.app import CreatorApp
    app = CreatorApp()
    model = person_model(target_vertices=900)
    label_person(model)
    app.scene.set_models([model])
    assert app.anima.animate("raise the left hand")
    h = model.handles
    app.timeline.handle({"type": "scrub", "value": 0.5})
    assert app.scene.current_time == pytest.approx(0.5)
    shown = app.anima.shown_vertices()
    np.testing.assert_allclose(shown[h.b], h.positions_at(0.5), atol=1e-5)
    assert np.linalg.norm(shown[h.vertices("left hand")].mean(0) - h.centroid("left hand", rest=True)) > 0.05


def test_llm_settings_and_fallback_in_the_panel(monkeypatch):
    import socket
    for var in ("OPENAI_BASE_URL", "OPENAI_API_KEY", "CREATOR_NB_LLM_MODEL"):
        monkeypatch.delenv(var, raising=False)
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()                                          # nothing listens there: the server is down
    scene = Scene()
    model = person_model(target_vertices=900)
    label_person(model)
    scene.add_model(model)
    panel = AnimaPanel(Viewport(scene))
    panel.planner.value = "llm"
    panel.llm_url.value = f"http://127.0.0.1:{port}/v1"
    panel.llm_model.value = "local-model"
    planner = panel._planner()
    assert planner.base_url.endswith(f"{port}/v1") and planner.model == "local-model"
    assert panel.animate("raise the left hand")         # falls back to the offline planner
    assert "offline plan" in panel.status_text and "cannot be reached" in panel.status_text
    panel.fallback.value = False
    assert not panel.animate("raise the left hand")
    assert "cannot be reached" in panel.status_text
