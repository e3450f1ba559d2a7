"""The shared three.js pieces (creator_nb.widgets.three)."""
import numpy as np
import pythreejs as p3
from scipy.spatial.transform import Rotation

from creator_nb.model.scene import Model
from creator_nb.pictures.view_setup import PLAIN_COLOR
from creator_nb.pipelines.view import surface_arrays
from creator_nb.widgets.three import (
    hover_color,
    image_texture,
    line_geometry,
    model_geometry,
    model_texture,
    rest_bones,
    rod,
    same_point,
    set_surface,
    skinned_geometry,
    surface_material,
)

V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
IMG = np.zeros((2, 3, 4), np.uint8)
IMG[0] = 255       # the top row white


def _model(uv=True, texture=True, weights=False):
    m = Model(V=V, F=F)
    if uv:
        m.UV = V[:, :2].copy()
    if texture:
        m.texture = IMG
    if weights:
        m.W = np.tile([0.25, 0.75], (len(V), 1))
    return m


def test_model_geometry_has_uv_only_with_one_per_vertex():
    geo = model_geometry(_model())
    assert set(geo.attributes) == {"position", "normal", "uv"}
    np.testing.assert_array_equal(geo.index.array, F.ravel())
    assert geo.index.array.dtype == np.uint32 and geo.attributes["position"].array.dtype == np.float32
    np.testing.assert_allclose(geo.attributes["normal"].array, surface_arrays(V, F)[1])
    assert "uv" not in model_geometry(_model(uv=False)).attributes


def test_set_surface_replaces_positions_and_normals_in_place():
    geo = model_geometry(_model())
    position = geo.attributes["position"]
    turned = Rotation.from_euler("z", 90, degrees=True).apply(V)
    set_surface(geo, turned, F)
    assert geo.attributes["position"] is position
    np.testing.assert_allclose(position.array, turned, atol=1e-6)
    np.testing.assert_allclose(geo.attributes["normal"].array, surface_arrays(turned, F)[1], atol=1e-6)


def test_skinned_geometry_carries_four_influences_summing_to_one():
    geo = skinned_geometry(_model(weights=True))
    w = geo.attributes["skinWeight"].array
    assert w.shape == (len(V), 4) and geo.attributes["skinIndex"].array.shape == (len(V), 4)
    np.testing.assert_allclose(w.sum(axis=1), 1, rtol=1e-6)
    assert {"position", "normal", "uv", "color"} <= set(geo.attributes)


def test_a_texture_shows_only_with_uvs_and_top_row_first():
    tex = model_texture(_model())
    np.testing.assert_array_equal(tex.data[-1], IMG[0])     # DataTexture's last row is the image's top
    assert model_texture(_model(uv=False)) is None and model_texture(_model(texture=False)) is None
    assert image_texture(IMG, generateMipmaps=False).generateMipmaps is False


def test_materials_of_one_texture_share_its_widget_until_the_texture_changes():
    m = _model()
    lit, skinned = surface_material(m), surface_material(m, skinning=True)
    assert skinned.map is lit.map                            # the image is not sent to the page again
    assert surface_material(_model()).map is not lit.map      # another model: its own
    m.texture = IMG.copy()                                    # a new image: a new texture
    fresh = surface_material(m)
    assert fresh.map is not lit.map
    np.testing.assert_array_equal(fresh.map.data, lit.map.data)
    fresh.map.close()                                         # a closed widget is never handed out
    assert surface_material(m).map is not fresh.map


def test_surface_material_textured_plain_toon_and_skinned():
    lit = surface_material(_model())
    assert isinstance(lit, p3.MeshLambertMaterial) and lit.map is not None and not lit.skinning
    plain = surface_material(_model(uv=False))
    assert plain.map is None and plain.color == PLAIN_COLOR
    toon = surface_material(_model(), toon=True, skinning=True)
    assert isinstance(toon, p3.MeshToonMaterial) and toon.defines == {"TOON": ""} and toon.skinning


def test_rod_runs_from_a_to_b():
    a, b = np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0, 5.0])
    r = rod(a, b, 0.1, 0.2, p3.MeshBasicMaterial())
    assert r.geometry.height == 2.0
    ends = np.asarray(r.position) + Rotation.from_quat(r.quaternion).apply([[0, -1, 0], [0, 1, 0]])
    np.testing.assert_allclose(ends, [a, b], atol=1e-12)


def test_line_geometry_and_small_helpers():
    geo = line_geometry([[0, 0, 0], [1, 1, 1]], lineDistance=[0.0, 3 ** 0.5])
    assert geo.attributes["position"].array.dtype == np.float32 and "lineDistance" in geo.attributes
    assert hover_color("#000000") == "#8c8c8c" and hover_color("#ffffff") == "#ffffff"
    assert same_point((1, 2, 3), np.array([1, 2, 3.0])) and not same_point(None, (0, 0, 0))


def test_rest_bones_rebuild_the_rest_joints_as_a_hierarchy():
    from creator_nb.model.skeleton import Skeleton
    sk = Skeleton(J=np.array([[0, 0, 0], [0, 1, 0], [0, 2, 0], [1, 1, 0]], float), P=np.array([-1, 0, 1, 1]),
                  names=["root", "spine", "head", "arm"])
    marker = p3.Object3D()
    bones = rest_bones(sk, extras=lambda j: [marker] if j == 1 else [])
    assert [b.name for b in bones] == sk.names
    assert bones[1].children == (marker, bones[2], bones[3])

    def world(j):   # rest bones are not turned: positions add up along the chain
        return np.asarray(bones[j].position) + (world(int(sk.P[j])) if sk.P[j] >= 0 else 0)
    np.testing.assert_allclose([world(j) for j in range(4)], sk.J)


def test_what_the_page_computes_is_not_echoed_but_other_writes_are():
    # the page writes morphTargetInfluences back for every mesh it makes: its echo was a message
    # and a redraw per mesh (a rig's twenty); what the page sets otherwise is echoed as before
    for mesh in (p3.Mesh(p3.BoxBufferGeometry(), p3.MeshBasicMaterial()),
                 p3.SkinnedMesh(p3.BufferGeometry(), p3.MeshBasicMaterial(skinning=True)), p3.Bone()):
        if not isinstance(mesh, p3.Mesh):
            mesh.set_state({"matrix": tuple(np.eye(4).ravel())})
            mesh.morphTargetInfluences = []   # (a Bone has none: the same checks below)
        sent = []
        mesh._send = lambda msg, buffers=None, sent=sent: sent.append(msg)
        mesh.set_state({"morphTargetInfluences": []})
        mesh.set_state({"matrix": tuple(np.eye(4).ravel()), "matrixWorld": tuple(np.eye(4).ravel())})
        assert sent == []
        attribute = p3.BufferAttribute(np.zeros((3, 3), np.float32))
        attribute._send = mesh._send
        attribute.set_state({"version": 1})                   # the page uploaded it
        mesh.set_state({"morphTargetInfluences": [], "visible": False})
        assert [m["state"] for m in sent] == [{"visible": False}] and mesh.visible is False


def test_a_models_geometries_share_its_triangles_and_uv_but_not_positions():
    m = _model(weights=True)
    plain, skinned = model_geometry(m), skinned_geometry(m)
    assert skinned.index is plain.index and skinned.attributes["uv"] is plain.attributes["uv"]
    assert skinned.attributes["position"] is not plain.attributes["position"]   # moved in place per view
    set_surface(plain, V + 1.0, F)
    np.testing.assert_array_equal(skinned.attributes["position"].array, surface_arrays(V, F)[0])
    m.F = F[:, ::-1].copy()                      # new triangles: a new index
    again = model_geometry(m)
    assert again.index is not plain.index and again.attributes["uv"] is plain.attributes["uv"]
    np.testing.assert_array_equal(again.index.array, m.F.ravel())
