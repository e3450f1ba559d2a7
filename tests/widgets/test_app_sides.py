"""The app's modelling control for what a model's sides show (no paper on the sides)."""
import numpy as np

from creator_nb.pipelines.sketch.examples import example_strokes
from creator_nb.pipelines.sketch.modeling import SIDES
from creator_nb.widgets.app import CreatorApp


def test_sides_menu_offers_every_choice_and_reaches_the_model():
    app = CreatorApp()
    assert [v for _, v in app.sides.options] == list(SIDES)
    assert app.sides.value == "fill"
    app.scene.set_strokes(example_strokes("bear"))
    textures = {}
    for sides in ("outline", "fill"):
        app.sides.value = sides
        assert app.make_3d()
        m = app.scene.models[-1]
        assert m.meta["options"]["sides"] == sides          # stored with the model (meta is stored)
        textures[sides] = np.asarray(m.texture)
    assert not np.array_equal(textures["outline"], textures["fill"])
