"""Scene files written before the stage layout still open, and keep what they held."""
from pathlib import Path

import numpy as np
import pytest

from creator_nb.model.clip import Clip
from creator_nb.model.drawing import DrawingResult
from creator_nb.model.handles import Handles
from creator_nb.model.scene import Scene

OLD = Path(__file__).resolve().parents[1] / "data" / "scenes_0.1"


def names_old_modules(path: Path) -> bool:
    import zipfile
    with zipfile.ZipFile(path) as z:
        doc = z.read("scene.json").decode()
    return any(f'"creator_nb.{m}"' in doc for m in ("scene", "animation", "handles", "placement", "drawing"))


@pytest.mark.parametrize("name", sorted(p.name for p in OLD.glob("*.creator.zip")))
def test_an_old_file_names_old_modules_and_opens(name, tmp_path):
    path = OLD / name
    assert names_old_modules(path), "the fixture should be a file of the old layout"
    scene = Scene.load(path)
    assert scene.models, "every fixture holds a model"
    for clip in scene.clips:
        assert isinstance(clip, Clip)
        assert any(clip.drives(m) for m in scene.models), f"{clip.name} lost its model"
    # saved again, it names the new modules and opens to the same scene
    again = Scene.load(scene.save(tmp_path / name))
    assert not names_old_modules(tmp_path / name)
    assert [m.name for m in again.models] == [m.name for m in scene.models]
    for a, b in zip(again.models, scene.models):
        np.testing.assert_array_equal(a.V, b.V)
        np.testing.assert_array_equal(a.F, b.F)
    assert [c.name for c in again.clips] == [c.name for c in scene.clips]


def test_each_kind_of_old_state_is_kept():
    drawn = Scene.load(OLD / "drawn_two_endpoint.creator.zip")
    assert len(drawn.strokes) > 3 and drawn.clips[0].model_times.shape[0] == 2
    fig = Scene.load(OLD / "figure_jump_path.creator.zip")
    assert fig.models[0].is_rigged and {c.name for c in fig.clips} >= {"jump", "motion path"}
    jump = next(c for c in fig.clips if c.name == "jump")
    assert jump.n_keys > 2 and jump.sample(0.3 * jump.end_time).rotations.shape[0] == fig.models[0].skeleton.k
    anima = Scene.load(OLD / "anima_handles.creator.zip")
    h = anima.models[0].handles
    assert isinstance(h, Handles) and h.labels == ["top", "bottom"] and len(h.key_times) == 2
    assert np.ptp(h.positions_at(0.5)[:, 0]) > 0
    photo = Scene.load(OLD / "photo_regions_placed.creator.zip")
    assert isinstance(photo.drawing, DrawingResult) and len(photo.drawing.masks) == len(photo.models)
    assert len(photo.ar.placements) == 2
    assert photo.ar.placements[0].model == photo.ar.placements[1].model == 0
