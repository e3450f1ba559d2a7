"""RigDraft: the Rig step's input kept on the model, validated, and stored in scene files."""
from __future__ import annotations

import numpy as np
import pytest

from creator_nb.algorithms.rig.sqem import SphereMesh
from creator_nb.errors import RigError
from creator_nb.model.rig_draft import RigDraft
from creator_nb.model.scene import Model, Scene


def _spheres(n=5):
    c = np.column_stack([np.arange(n, dtype=float), np.zeros(n), np.zeros(n)])
    return SphereMesh(centers=c, radii=np.full(n, 0.3), edges=np.column_stack([np.arange(n - 1), np.arange(1, n)]),
                      vertex_sphere=np.arange(12) % n)


def test_a_scene_file_keeps_placed_joints_in_order_and_chains_on_their_spheres(tmp_path):
    sc = Scene()
    m = Model(name="m", V=np.eye(3), F=np.array([[0, 1, 2]]))
    m.rig_draft = RigDraft()
    m.rig_draft.set_placed({"neck": (10.0, 20.0), "head": (11.0, 5.5), "pelvis": (10.5, 60.0)}, "photo")
    m.rig_draft.set_spheres(_spheres(), [[0, 1, 2], [1, 4]])
    sc.add_model(m)
    sc.save(tmp_path / "d.creator.zip")
    d = Scene.load(tmp_path / "d.creator.zip").models[0].rig_draft
    assert isinstance(d, RigDraft)
    assert list(d.placed.items()) == [("neck", (10.0, 20.0)), ("head", (11.0, 5.5)), ("pelvis", (10.5, 60.0))]
    assert d.placed_on == "photo" and not d.rigged
    assert d.chains == [[0, 1, 2], [1, 4]]
    for key in ("centers", "radii", "edges", "vertex_sphere"):
        a, b = getattr(d.spheres, key), getattr(m.rig_draft.spheres, key)
        assert a.dtype == b.dtype and np.array_equal(a, b)


@pytest.mark.parametrize("placed, words", [
    ({"tail": (0, 0)}, "not one of the nine"),
    ({"head": (0, 0), "neck": (0, 0, 0)}, "coordinates"),
    ({"head": (0, np.nan)}, "finite"),
    ({"head": "here"}, "point"),
])
def test_bad_placed_joints_are_refused_and_the_old_ones_stay(placed, words):
    d = RigDraft()
    d.set_placed({"head": (1.0, 2.0)}, "photo")
    with pytest.raises(RigError, match=words):
        d.set_placed(placed, "photo")
    assert d.placed == {"head": (1.0, 2.0)} and d.placed_on == "photo"


def test_chains_must_name_existing_spheres():
    d = RigDraft()
    d.set_spheres(_spheres(3), [[0, 1]])
    with pytest.raises(RigError, match="there are 3 spheres"):
        d.chains = [[0, 1, 7]]
    assert d.chains == [[0, 1]]
    with pytest.raises(RigError, match="placed_on"):
        d.placed_on = "table"
    d.set_spheres(None)
    assert d.is_empty


# -- placed joints carried to a model made again (Make 3D, merged regions) ---------------------------
def _rect(x0, y0, x1, y1):
    from creator_nb.pipelines.sketch.modeling import from_strokes
    return from_strokes([np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]], float)],
                        target_vertices=800)


def _on_model(model, px):
    """A joint placed on ``model`` at drawing pixel ``px``, as the Rig step places it (mid-depth)."""
    from creator_nb.pipelines.sketch.modeling import Frame
    from creator_nb.pipelines.rig.draft import mid_depth
    f = Frame(tuple(model.meta["origin_px"]), model.meta["px_per_unit"])
    x, y = f.to_world(np.array([[px[0], px[1], 0.0]]))[0, :2]
    return (x, y, mid_depth(model.V, (x, y)))


def test_placed_joints_keep_their_pixel_on_the_new_model_and_those_off_it_are_named():
    from creator_nb.pipelines.sketch.modeling import Frame
    from creator_nb.pipelines.rig.draft import carry_placed, mid_depth
    old = _rect(100, 100, 300, 300)
    new = _rect(100, 80, 220, 300)            # redrawn narrower and taller: another frame
    pixels = {"head": (160.0, 120.0), "pelvis": (150.0, 250.0), "right_hand": (280.0, 200.0)}
    draft = RigDraft()
    draft.set_placed({n: _on_model(old, px) for n, px in pixels.items()}, "model")
    before = dict(draft.placed)
    carried, dropped = carry_placed(draft, old, new)
    assert dropped == ["right_hand"]                      # x = 280 px is off the narrower drawing
    assert list(carried.placed) == ["head", "pelvis"] and carried.placed_on == "model"
    f = Frame(tuple(new.meta["origin_px"]), new.meta["px_per_unit"])
    for name, p in carried.placed.items():
        assert np.allclose(f.to_pixels(np.array([p]))[0], pixels[name], atol=1e-6)   # same pixel
        assert np.isclose(p[2], mid_depth(new.V, p[:2]))                               # new depth
    assert draft.placed == before and not carried.rigged   # the old draft is left as it was


def test_joints_on_another_drawing_keep_their_world_place_and_photo_joints_stay_for_the_same_photo():
    from creator_nb.pipelines.rig.draft import carry_placed
    old, new = _rect(100, 100, 300, 300), _rect(0, 0, 50, 50)   # the same shape, drawn elsewhere
    draft = RigDraft()
    draft.set_placed({"neck": _on_model(old, (200.0, 130.0))}, "model")
    carried, dropped = carry_placed(draft, old, new, same_drawing=False)
    assert dropped == [] and np.allclose(carried.placed["neck"][:2], draft.placed["neck"][:2])
    photo = RigDraft()
    photo.set_placed({"neck": (10.0, 20.0), "head": (11.0, 5.5)}, "photo")
    carried, dropped = carry_placed(photo, old, new, same_drawing=True)
    assert carried.placed == photo.placed and carried.placed_on == "photo" and dropped == []
    assert carry_placed(RigDraft(), old, new) == (None, [])
