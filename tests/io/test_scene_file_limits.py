"""Scene files against hostile, damaged and old inputs, and awkward places to save."""
import io
import json
import os
import stat
import zipfile

import numpy as np
import pytest
import traitlets
from PIL import Image

from creator_nb.errors import SceneFileError
from creator_nb.model import archive as scene_file
from creator_nb.model.scene import Model, Scene
from creator_nb.model.stored import Stored
from creator_nb.model.traits import Array


def small_scene():
    sc = Scene()
    sc.add_stroke([[0, 0], [10, 0], [10, 10]])
    sc.add_model(Model(name="tri", V=np.eye(3), F=[[0, 1, 2]], UV=np.zeros((3, 2)),
                       texture=np.full((2, 2, 4), 200, np.uint8)))
    return sc


def write_zip(path, members: dict):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return path


def manifest(path):
    with zipfile.ZipFile(path) as z:
        return json.loads(z.read("scene.json")), {n: z.read(n) for n in z.namelist() if n != "scene.json"}


def test_unreferenced_members_are_never_read(tmp_path, monkeypatch):
    path = small_scene().save(tmp_path / "s.zip")
    doc, members = manifest(path)
    # a big image nobody references: the reader must not open it
    members["images/huge.png"] = b"\x89PNG garbage that would fail to decode"
    write_zip(path, {"scene.json": json.dumps(doc), **members})
    opened = []
    real = Image.open
    monkeypatch.setattr(scene_file.Image, "open",
                        lambda fp, *a, **k: opened.append(getattr(fp, "name", "?")) or real(fp, *a, **k))
    sc = Scene.load(path)
    assert sc.models[0].name == "tri" and opened and "images/huge.png" not in opened


def test_declared_sizes_are_checked_before_decoding(tmp_path, monkeypatch):
    path = small_scene().save(tmp_path / "s.zip")
    doc, members = manifest(path)
    # an image whose header says 13000 x 13000: refused from the header alone
    buf = io.BytesIO()
    Image.new("1", (13000, 13000)).save(buf, format="PNG")   # 21 MB here, 676 MB as RGBA
    members["images/0.png"] = buf.getvalue()
    write_zip(path, {"scene.json": json.dumps(doc), **members})
    with pytest.raises(SceneFileError, match="13000×13000"):
        Scene.load(path)
    # an array header that promises more than the member holds
    doc, members = manifest(small_scene().save(tmp_path / "t.zip"))
    key = next(k for k in members if k.endswith(".npy"))
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": (10**6, 3)})
    members[key] = header.getvalue() + b"\0" * 64
    write_zip(tmp_path / "t.zip", {"scene.json": json.dumps(doc), **members})
    with pytest.raises(SceneFileError, match="declares"):
        Scene.load(tmp_path / "t.zip")
    # and a cap on any one array, whatever the file holds
    monkeypatch.setitem(scene_file.LIMITS, "array_bytes", 16)
    with pytest.raises(SceneFileError, match="MB"):
        Scene.load(small_scene().save(tmp_path / "u.zip"))


def test_object_arrays_and_unknown_entries_are_refused(tmp_path):
    path = small_scene().save(tmp_path / "s.zip")
    doc, members = manifest(path)
    key = next(k for k in members if k.endswith(".npy"))
    buf = io.BytesIO()
    np.save(buf, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    members[key] = buf.getvalue()
    write_zip(path, {"scene.json": json.dumps(doc), **members})
    with pytest.raises(SceneFileError, match="Python objects"):
        Scene.load(path)
    doc["scene"]["traits"]["clips"] = {"$": "exec", "code": "boom"}
    write_zip(path, {"scene.json": json.dumps(doc), **members})
    with pytest.raises(SceneFileError, match="unknown entry"):
        Scene.load(path)
    doc["scene"] = {"$": "stored", "class": "Popen", "module": "subprocess", "traits": {}}
    write_zip(path, {"scene.json": json.dumps(doc), **members})
    with pytest.raises(SceneFileError, match="does not know"):
        Scene.load(path)


@pytest.mark.parametrize("version", ["2", None, 2.5, True, [], 0])
def test_bad_versions(tmp_path, version):
    path = small_scene().save(tmp_path / "s.zip")
    doc, members = manifest(path)
    doc["version"] = version
    write_zip(path, {"scene.json": json.dumps(doc), **members})
    with pytest.raises(SceneFileError) as info:
        Scene.load(path)
    assert str(info.value).strip() and "version" in str(info.value)


def test_damage_messages_are_never_empty(tmp_path):
    path = small_scene().save(tmp_path / "s.zip")
    doc, members = manifest(path)
    del members[next(k for k in members if k.endswith(".npy"))]
    write_zip(path, {"scene.json": json.dumps(doc), **members})
    with pytest.raises(SceneFileError, match="does not hold"):
        Scene.load(path)
    doc, members = manifest(small_scene().save(path))
    doc["scene"]["traits"]["selection"] = 7    # no such model
    write_zip(path, {"scene.json": json.dumps(doc), **members})
    with pytest.raises(SceneFileError, match="selection"):
        Scene.load(path)


def format1_file(path, scene):
    """A file as creator_nb 0.1 (format 1) wrote it."""
    arrays = {f"stroke{i}": s.points for i, s in enumerate(scene.strokes)}
    models = []
    for i, m in enumerate(scene.models):
        keys = [k for k in ("V", "F", "UV", "W") if getattr(m, k) is not None]
        arrays.update({f"model{i}_{k}": getattr(m, k) for k in keys})
        models.append({"name": m.name, "meta": m.meta, "arrays": keys, "texture": f"texture{i}.png"})
    npz = io.BytesIO()
    np.savez(npz, **arrays)
    png = io.BytesIO()
    Image.fromarray(np.asarray(scene.models[0].texture), "RGBA").save(png, format="PNG")
    doc = {"format": "creator_nb-scene", "version": 1,
           "scene": {"canvas_width": 600, "canvas_height": 450, "selection": 0, "tool": "pen",
                     "pen_color": "#222222", "pen_width": 4.0, "skeletons": {}, "clips": [],
                     "current_frame": 0, "fps": 24.0, "instances": []},
           "strokes": [s.to_dict() for s in scene.strokes], "models": models}
    return write_zip(path, {"scene.json": json.dumps(doc), "arrays.npz": npz.getvalue(),
                            "texture0.png": png.getvalue()})


def test_format_1_files_still_open(tmp_path):
    sc = small_scene()
    loaded = Scene.load(format1_file(tmp_path / "old.zip", sc))
    assert loaded.strokes == sc.strokes and loaded.selection == 0
    assert np.array_equal(loaded.models[0].V, sc.models[0].V)
    assert np.array_equal(loaded.models[0].texture, sc.models[0].texture)


class Marker(Stored):
    """A stored class declared outside the package: stored without any scene-file code."""
    position = Array(dtype=np.float64, shape=(3,), help="where").tag(stored=True)
    label = traitlets.Unicode(help="what").tag(stored=True)
    note = traitlets.Unicode("not stored", help="kept out of files")


class Tagged(Scene):
    markers = traitlets.List(traitlets.Instance(Marker), help="markers").tag(stored=True)
    pair = traitlets.Tuple(help="a tuple").tag(stored=True)


def test_new_stored_classes_need_no_file_code(tmp_path):
    sc = Tagged()
    sc.markers = [Marker(position=[1, 2, 3], label="head", note="x")]
    sc.pair = (1, "two", {"$odd key": np.arange(3)})
    sc.clips = [{"model": 0, "at": np.float32(1.5), "n": np.int64(3)}]
    back = Scene.load(sc.save(tmp_path / "m.zip"))
    assert isinstance(back, Tagged)
    assert back.markers[0].label == "head" and back.markers[0].note == "not stored"
    assert np.array_equal(back.markers[0].position, [1, 2, 3])
    assert back.pair[:2] == (1, "two") and np.array_equal(back.pair[2]["$odd key"], np.arange(3))
    assert back.clips == [{"model": 0, "at": 1.5, "n": 3}]


def test_saving_to_awkward_places(tmp_path):
    sc = small_scene()
    (tmp_path / "afile").write_text("x")
    with pytest.raises(SceneFileError, match="is a file, not a folder"):
        sc.save(tmp_path / "afile" / "s.zip")
    with pytest.raises(SceneFileError, match="folder"):
        sc.save(tmp_path)
    with pytest.raises(SceneFileError, match="Could not write"):
        sc.save("/proc/creator_nb_test.zip")
    if os.geteuid() != 0:   # root may write anywhere
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        with pytest.raises(SceneFileError, match="Could not write"):
            sc.save(ro / "s.zip")


def test_save_keeps_mode_and_symlinks_and_leaves_no_temporary(tmp_path, monkeypatch):
    sc = small_scene()
    real = tmp_path / "real.zip"
    sc.save(real)
    real.chmod(0o644)
    link = tmp_path / "link.zip"
    link.symlink_to(real)
    sc.add_stroke([[5, 5], [6, 6]])
    sc.save(link)
    assert link.is_symlink() and stat.S_IMODE(real.stat().st_mode) == 0o644
    assert len(Scene.load(real).strokes) == 2
    new = sc.save(tmp_path / "new.zip")
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(new.stat().st_mode) == 0o666 & ~umask

    def interrupted(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(scene_file, "_png", interrupted)
    before = real.read_bytes()
    with pytest.raises(KeyboardInterrupt):
        sc.save(real)
    assert real.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.zip", "new.zip", "real.zip"]


def test_an_object_held_twice_is_written_once_and_shared_again(tmp_path):
    sc = Tagged()
    m = Marker(position=[0, 0, 1], label="shared")
    sc.markers = [m, m]
    sc.pair = (m,)
    back = Scene.load(sc.save(tmp_path / "twice.zip"))
    assert back.markers[0] is back.markers[1] is back.pair[0]
    with zipfile.ZipFile(tmp_path / "twice.zip") as z:
        assert sum(n.endswith(".npy") for n in z.namelist()) == 1
    doc, members = manifest(tmp_path / "twice.zip")
    doc["scene"]["traits"]["markers"][0] = {"$": "ref", "id": 99}
    write_zip(tmp_path / "twice.zip", {"scene.json": json.dumps(doc), **members})
    with pytest.raises(SceneFileError, match="refers to object 99"):
        Scene.load(tmp_path / "twice.zip")


def test_one_image_named_by_every_model_is_counted_per_reference_and_decoded_once(tmp_path, monkeypatch):
    """A tiny file whose models all name one big PNG: the plan counts every reference (each model
    holds its own copy), the PNG is decoded once, and the file is refused in seconds when the
    machine cannot give what it would take."""
    import time

    scene = Scene()
    tex = np.zeros((2048, 2048, 4), np.uint8)
    tex[..., 3] = 255
    for i in range(12):
        scene.add_model(Model(name=f"m{i}", V=np.eye(3), F=np.array([[0, 1, 2]]), UV=np.zeros((3, 2)),
                              texture=tex))
    path = scene.save(tmp_path / "many.zip")
    doc, members = manifest(path)
    keys = sorted(k for k in members if k.endswith(".png"))
    text = json.dumps(doc)
    for k in keys[1:]:                       # every model names the first image
        text = text.replace(f'"{k}"', f'"{keys[0]}"')
        del members[k]
    write_zip(path, {"scene.json": text, **members})
    decodes = []
    real = scene_file._Reader._image
    monkeypatch.setattr(scene_file._Reader, "_image", lambda self, name: decodes.append(name) or real(self, name))
    loaded = Scene.load(path)
    assert decodes == [keys[0]] and all(np.array_equal(m.texture, tex) for m in loaded.models)
    # the machine has little memory free: refused from the headers, naming the part and its references
    monkeypatch.setattr(scene_file, "available_memory", lambda: 300 * 2**20)   # 150 MB for the file
    t0 = time.perf_counter()
    with pytest.raises(SceneFileError, match=f"{keys[0]} \\(16 MB, named 12 times\\)"):
        Scene.load(path)
    assert time.perf_counter() - t0 < 5
