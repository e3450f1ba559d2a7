"""The viewport's toon material really is toon in three.js (its TOON define survives pythreejs)."""
from __future__ import annotations

import numpy as np
import pythreejs as p3

from creator_nb.model.scene import Model, Scene
from creator_nb.pictures.view_setup import TOON_SHININESS
from creator_nb.widgets import Viewport


def test_toon_material_keeps_the_toon_define():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    m = Model(V=V, F=np.array([[0, 1, 2]]), UV=V[:, :2], texture=np.zeros((2, 2, 4), np.uint8),
              meta={"shading": "toon"})
    sc = Scene()
    sc.models = [m]
    vp = Viewport(sc)
    mat = vp.mesh_of(m).material
    assert isinstance(mat, p3.MeshToonMaterial)
    assert mat.defines == {"TOON": ""} and mat.shininess == TOON_SHININESS
    vp.toon.value = False                     # the model asks for toon: it stays toon
    assert isinstance(vp.mesh_of(m).material, p3.MeshToonMaterial)
