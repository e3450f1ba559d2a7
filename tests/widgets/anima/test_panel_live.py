"""AnimaPanel's live drag sends vertices, not new widgets: the material (and its texture) stay."""
from __future__ import annotations

import numpy as np

from creator_nb.pipelines.anima.examples import person_model
from creator_nb.model.scene import Scene
from creator_nb.widgets.anima import AnimaPanel
from creator_nb.widgets.view.viewport import Viewport


def test_drag_events_keep_the_material_until_the_look_changes():
    scene = Scene()
    model = person_model(target_vertices=900)
    scene.add_model(model)
    assert model.texture is not None                  # a textured model: a new material would resend the image
    panel = AnimaPanel(Viewport(scene))
    V = np.asarray(model.V)
    for label, verts in (("feet", np.flatnonzero(V[:, 1] < V[:, 1].min() + 0.05 * np.ptp(V[:, 1]))),
                         ("hand", [int(np.argmax(V[:, 0]))])):
        panel.selection = [int(v) for v in verts]
        assert panel.add_handle(label)
    mesh = panel.viewport.mesh_of(model)
    start = np.asarray(panel._marker_world("hand"))
    panel.drag_to("hand", start + [0, 0.05, 0])
    material, positions = mesh.material, mesh.geometry.attributes["position"]
    for k in range(2, 6):
        panel.drag_to("hand", start + [0, 0.05 * k, 0])
        assert mesh.material is material and mesh.geometry.attributes["position"] is positions
    np.testing.assert_allclose(panel.shown_vertices()[int(np.argmax(V[:, 0]))], V[int(np.argmax(V[:, 0]))] + [0, 0.25, 0],
                               atol=1e-5)
    panel.visual.value = "wireframe"                  # a new look: a new material
    assert mesh.material is not material and mesh.material.wireframe
    wire = mesh.material
    panel.drag_to("hand", start)
    assert mesh.material is wire
    panel.visual.value = "texture"
    assert mesh.material is not wire and mesh.material.map is not None
