import json
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import creator_nb
from creator_nb.errors import SceneFileError
from creator_nb.pipelines.sketch.examples import example_strokes
from creator_nb.model.scene import Model, Scene, Stroke


def same_scene(a: Scene, b: Scene):
    assert a.strokes == b.strokes
    assert len(a.models) == len(b.models)
    for m, n in zip(a.models, b.models):
        assert m.name == n.name and m.meta == n.meta
        for key in ("V", "F", "UV", "texture", "W"):
            x, y = getattr(m, key), getattr(n, key)
            assert (x is None and y is None) or (np.array_equal(x, y) and x.dtype == y.dtype)
    for k in Scene.stored_traits():
        if k not in ("strokes", "models"):
            assert getattr(a, k) == getattr(b, k), k


def test_round_trip_of_a_real_scene(tmp_path):
    sc = Scene()
    sc.set_strokes(example_strokes("fish"))
    model = creator_nb.from_strokes(sc.strokes)
    model.W = np.random.default_rng(0).dirichlet(np.ones(3), size=model.n_vertices)
    sc.add_model(model)
    sc.pen_color = "#123456"
    sc.clips = [{"name": "hop", "keys": [[0, 0.0], [1, 0.5]]}]
    path = sc.save(tmp_path / "s.creator.zip") or tmp_path / "s.creator.zip"
    same_scene(sc, Scene.load(path))
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        assert "scene.json" in names and "images/0.png" in names
        assert all(n.endswith(".npy") for n in names - {"scene.json", "images/0.png"})
        assert "pickle" not in z.read("scene.json").decode()


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.integers(1, 30), st.sampled_from(["pen", "fill"]),
                          st.floats(0.5, 20, allow_nan=False)), max_size=6),
       st.integers(0, 1000))
def test_round_trip_of_generated_scenes(tmp_path, spec, seed):
    rng = np.random.default_rng(seed)
    sc = Scene()
    sc.set_strokes([Stroke(rng.normal(200, 50, (1 if tool == "fill" else k, 2)), "#%06x" % rng.integers(0, 2**24),
                           w, tool) for k, tool, w in spec])
    if seed % 2:
        V = rng.normal(size=(5, 3))
        sc.add_model(Model(name="m", V=V, F=[[0, 1, 2], [2, 3, 4]], UV=rng.random((5, 2)),
                           texture=rng.integers(0, 256, (3, 4, 4), dtype=np.uint8), meta={"a": [1, 2.5]}))
    path = tmp_path / f"g{seed}.creator.zip"
    sc.save(path)
    same_scene(sc, Scene.load(path))


def test_bad_files_give_scene_file_errors(tmp_path):
    with pytest.raises(SceneFileError, match="no file"):
        Scene.load(tmp_path / "missing.zip")
    (tmp_path / "junk.zip").write_bytes(b"not a zip")
    with pytest.raises(SceneFileError, match="not a creator_nb scene"):
        Scene.load(tmp_path / "junk.zip")
    with zipfile.ZipFile(tmp_path / "other.zip", "w") as z:
        z.writestr("scene.json", json.dumps({"format": "something-else"}))
        z.writestr("arrays.npz", b"")
    with pytest.raises(SceneFileError):
        Scene.load(tmp_path / "other.zip")


def test_save_is_atomic_and_keeps_the_old_file_on_failure(tmp_path):
    sc = Scene()
    sc.add_stroke([[0, 0], [1, 1]])
    path = tmp_path / "s.zip"
    sc.save(path)
    before = path.read_bytes()
    sc.clips = [{"bad": object()}]  # not storable: refused, old file untouched
    with pytest.raises(SceneFileError, match=r"clips\[0\]\['bad'\].*object"):
        sc.save(path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["s.zip"]
