"""Messages that say what is wrong: glTF files on the network, cut-short meshes, a file in the way of a folder."""
import json

import numpy as np
import pytest

from creator_nb.errors import ExportError, MeshFileError
from creator_nb.io.atomic import write_atomic
from creator_nb.io.meshes import load_mesh


def gltf(tmp_path, uri, name="m.gltf"):
    doc = {"asset": {"version": "2.0"}, "buffers": [{"uri": uri, "byteLength": 36}],
           "bufferViews": [{"buffer": 0, "byteLength": 36}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                          "max": [1, 1, 0], "min": [0, 0, 0]}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}],
           "scenes": [{"nodes": [0]}], "scene": 0}
    p = tmp_path / name
    p.write_text(json.dumps(doc))
    return p


@pytest.mark.parametrize("uri", ["http://example.invalid/b.bin", "https://x.invalid/b.bin", "//host/b.bin",
                                 "file:///etc/passwd"])
def test_a_gltf_buffer_on_the_network_says_so(tmp_path, uri):
    with pytest.raises(MeshFileError, match="from the network") as info:
        load_mesh(gltf(tmp_path, uri))
    assert "FileNotFoundError" not in str(info.value)


@pytest.mark.parametrize("uri", ["../b.bin", "/etc/passwd", "sub/../../b.bin"])
def test_a_gltf_buffer_outside_its_folder_says_so(tmp_path, uri):
    with pytest.raises(MeshFileError, match="outside its own folder"):
        load_mesh(gltf(tmp_path, uri))


def test_a_gltf_with_its_buffer_beside_it_loads(tmp_path):
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "<f4")
    (tmp_path / "b.bin").write_bytes(V.tobytes())
    model = load_mesh(gltf(tmp_path, "b.bin"))
    np.testing.assert_allclose(np.sort(model.V, axis=0), np.sort(V, axis=0))


PLY_HEAD = (b"ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\n"
            b"property float z\nelement face 50\nproperty list uchar int vertex_indices\nend_header\n")


@pytest.mark.parametrize("name, data", [("m.off", b"OFF\n1000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                                        ("m.ply", PLY_HEAD + np.arange(9, dtype="<f4").tobytes())])
def test_a_cut_short_mesh_is_described_not_numpys_words(tmp_path, name, data):
    p = tmp_path / name
    p.write_bytes(data)
    with pytest.raises(MeshFileError) as info:
        load_mesh(p)
    msg = str(info.value)
    assert "reshape" not in msg and "array of size" not in msg


def test_writing_under_a_file_names_the_file(tmp_path):
    blocker = tmp_path / "notes.txt"
    blocker.write_text("x")
    with pytest.raises(ExportError, match="notes.txt is a file, not a folder"):
        write_atomic(blocker / "exports" / "bear.glb", b"glb")
    assert blocker.read_text() == "x"
