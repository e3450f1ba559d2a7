"""Mesh import: formats, vertex order, the report, opt-in repairs, bad files."""
from __future__ import annotations

import numpy as np
import pytest
import trimesh
from PIL import Image

from creator_nb.algorithms.mesh.check import boundary_loops, check_mesh
from creator_nb.errors import CreatorError, MeshFileError
from creator_nb.io.meshes import VIEW_KEY, load_mesh, mesh_report, repair_mesh, view_transform


def _box(seed=0):
    """A closed box with its vertices in a shuffled order, far from the origin and large."""
    m = trimesh.creation.box(extents=(40.0, 20.0, 10.0))
    rng = np.random.default_rng(seed)
    perm = rng.permutation(len(m.vertices))
    inv = np.argsort(perm)
    V = m.vertices[perm] + [100.0, -50.0, 7.0]
    F = inv[m.faces]
    return V, F


def _write_obj(path, V, F, uv=None, mtl=None):
    lines = [f"mtllib {mtl}", "usemtl skin"] if mtl else []
    lines += [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in V]
    if uv is not None:
        lines += [f"vt {float(u)!r} {float(v)!r}" for u, v in uv]
        lines += [f"f {a + 1}/{a + 1} {b + 1}/{b + 1} {c + 1}/{c + 1}" for a, b, c in F]
    else:
        lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in F]
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("fmt", ["obj", "ply", "off", "glb"])
def test_vertex_order_and_coordinates_kept(tmp_path, fmt):
    V, F = _box()
    path = tmp_path / f"box.{fmt}"
    if fmt == "obj":
        _write_obj(path, V, F)
    else:
        trimesh.Trimesh(V, F, process=False).export(path)
    m = load_mesh(path)
    tol = 1e-5 if fmt == "glb" else 0   # glTF stores float32
    np.testing.assert_allclose(m.V, V, rtol=0, atol=tol * 200)
    np.testing.assert_array_equal(m.F, F)
    assert m.name == "box" and m.meta["format"] == fmt
    assert m.UV.shape == (len(V), 2) and m.texture.ndim == 3


def test_stl_corners_are_welded_and_say_so(tmp_path):
    V, F = _box()
    path = tmp_path / "box.stl"
    trimesh.Trimesh(V, F, process=False).export(path)
    m = load_mesh(path)
    assert m.n_vertices == len(V) and m.n_faces == len(F)
    assert m.meta["stl_welded"] == 3 * len(F) - len(V)
    assert check_mesh(m.V, m.F).closed


def test_view_transform_fits_without_changing_coordinates(tmp_path):
    V, F = _box()
    _write_obj(tmp_path / "b.obj", V, F)
    m = load_mesh(tmp_path / "b.obj")
    np.testing.assert_array_equal(m.V, V)
    s, off = view_transform(m)
    shown = m.V * s + off
    ext = np.ptp(shown, axis=0)
    assert np.isclose(ext.max(), 2.0)
    np.testing.assert_allclose(0.5 * (shown.min(0) + shown.max(0)), 0, atol=1e-12)
    assert m.meta[VIEW_KEY]["scale"] == s


def test_texture_and_uv_read_from_obj_with_material(tmp_path):
    V, F = _box()
    uv = np.random.default_rng(1).random((len(V), 2))
    img = np.zeros((8, 16, 4), np.uint8)
    img[..., 0] = 200
    img[..., 3] = 255
    Image.fromarray(img, "RGBA").save(tmp_path / "skin.png")
    (tmp_path / "box.mtl").write_text("newmtl skin\nKd 1 1 1\nmap_Kd skin.png\n")
    _write_obj(tmp_path / "box.obj", V, F, uv=uv, mtl="box.mtl")
    m = load_mesh(tmp_path / "box.obj")
    np.testing.assert_allclose(m.UV, uv, atol=1e-12)
    assert m.texture.shape == (8, 16, 4) and m.texture[0, 0, 0] == 200


def test_no_texture_gives_neutral(shared_data):
    m = load_mesh(shared_data / "meshes" / "spot.obj")
    assert m.n_vertices == 2930 and m.n_faces == 5856   # the file's vertices, not split at UV seams
    assert len(np.unique(m.texture.reshape(-1, 4), axis=0)) == 1
    assert mesh_report(m).clean and mesh_report(m).closed


def test_camelhead_hole_reported_and_filled_only_when_asked(shared_data):
    m = load_mesh(shared_data / "meshes" / "camelhead.off")
    rep = mesh_report(m)
    assert len(rep.holes) == 1 and len(rep.holes[0]) == 56
    assert any("hole" in w for w in m.meta["warnings"])
    V0 = m.V.copy()
    fixed, done = repair_mesh(m, fill_holes=True)
    np.testing.assert_array_equal(m.V, V0)                    # the input is untouched
    np.testing.assert_array_equal(fixed.V[:len(V0)], V0)      # old vertices keep their place
    assert mesh_report(fixed).closed and "filled 1 hole" in done[0]
    # consistent orientation: every edge used once in each direction
    he = np.concatenate([fixed.F[:, [0, 1]], fixed.F[:, [1, 2]], fixed.F[:, [2, 0]]])
    assert len(np.unique(he, axis=0)) == len(he)


def test_report_finds_each_problem():
    V, F = _box()
    # a second island, a duplicate of vertex 0, a degenerate triangle, a non-manifold fin
    V2 = np.vstack([V, V[:1], [[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[500, 0, 0]]])
    n = len(V)
    fin = [F[0][0], F[0][1], n + 4]
    F2 = np.vstack([F, [[n + 1, n + 2, n + 3]], [fin]])
    rep = check_mesh(V2, F2)
    assert len(rep.duplicate_vertices) == 1 and tuple(rep.duplicate_vertices[0]) == (0, n)
    assert list(rep.degenerate_faces) == [len(F)]
    assert len(rep.non_manifold_edges) == 1
    assert rep.islands == 2 and list(rep.unreferenced_vertices) == [n]
    text = " ".join(rep.problems())
    for word in ("hole", "islands", "non-manifold", "degenerate", "duplicate", "used by no triangle"):
        assert word in text


def test_repairs_keep_order_and_map_indices():
    V, F = _box()
    n = len(V)
    V2 = np.vstack([V, V[3:4]])
    F2 = F.copy()
    F2[F2 == 3] = n                      # vertex 3's copy is used instead, 3 is unreferenced ...
    F2[0] = [3, F[0][1], F[0][2]] if 3 not in F[0] else F2[0]   # ... except by one triangle
    m = load_mesh_from_arrays(V2, F2)
    fixed, done = repair_mesh(m, merge_duplicates=True)
    assert fixed.n_vertices == n and "merged 1" in done[0]
    np.testing.assert_array_equal(fixed.V, V)
    assert fixed.meta["vertex_index"][n] == 3


def load_mesh_from_arrays(V, F):
    from creator_nb.model.scene import Model
    return Model(V=V, F=F, UV=np.zeros((len(V), 2)), texture=np.zeros((2, 2, 4), np.uint8), meta={})


def test_repair_nothing_asked_is_an_error():
    V, F = _box()
    with pytest.raises(MeshFileError):
        repair_mesh(load_mesh_from_arrays(V, F))


def test_boundary_loop_of_a_single_triangle():
    loops = boundary_loops(np.array([[0, 1, 2]]))
    assert len(loops) == 1 and list(loops[0]) == [0, 1, 2]


@pytest.mark.parametrize("content, ext, words", [
    (b"", "obj", "empty"),
    (b"   \n", "ply", "empty"),
    (b"hello, this is not a mesh\n", "obj", "no triangle"),
    (b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", "obj", "point cloud"),
    (b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
     b"end_header\n0 0 0\n1 1 1\n", "ply", "point cloud"),
    (b"\x00\x01garbage", "glb", "could not be read"),
    (b"a picture", "png", "not a mesh file"),
])
def test_bad_files_are_clear_errors(tmp_path, content, ext, words):
    path = tmp_path / f"bad.{ext}"
    path.write_bytes(content)
    with pytest.raises(MeshFileError) as info:
        load_mesh(path)
    assert isinstance(info.value, CreatorError) and words in str(info.value) and info.value.hint


def test_missing_file_and_bytes_without_type(tmp_path):
    with pytest.raises(MeshFileError, match="no file"):
        load_mesh(tmp_path / "nope.obj")
    with pytest.raises(MeshFileError, match="file type"):
        load_mesh(b"v 0 0 0")


def test_upload_item(tmp_path):
    V, F = _box()
    _write_obj(tmp_path / "b.obj", V, F)
    item = {"name": "thing.obj", "content": memoryview((tmp_path / "b.obj").read_bytes())}
    m = load_mesh(item)
    assert m.name == "thing" and m.n_vertices == len(V)


def test_glb_texture_and_uv(tmp_path):
    m = trimesh.creation.box()
    uv = np.random.default_rng(0).random((len(m.vertices), 2))
    img = np.zeros((8, 8, 4), np.uint8)
    img[..., 1] = 200
    img[..., 3] = 255
    m.visual = trimesh.visual.TextureVisuals(uv=uv, image=Image.fromarray(img))
    m.export(tmp_path / "tex.glb")
    r = load_mesh(tmp_path / "tex.glb")
    np.testing.assert_allclose(r.V, m.vertices, atol=1e-6)
    np.testing.assert_allclose(r.UV, uv, atol=1e-6)
    assert r.texture.shape == (8, 8, 4) and r.texture[0, 0, 1] == 200


def test_glb_with_two_meshes_is_one_model(tmp_path):
    a = trimesh.creation.box()
    b = trimesh.creation.icosphere(subdivisions=1)
    b.apply_translation([3, 0, 0])
    trimesh.Scene([a, b]).export(tmp_path / "two.glb")
    r = load_mesh(tmp_path / "two.glb")
    assert r.n_vertices == len(a.vertices) + len(b.vertices)
    assert mesh_report(r).islands == 2 and any("islands" in w for w in r.meta["warnings"])
