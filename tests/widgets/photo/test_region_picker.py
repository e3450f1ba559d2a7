"""RegionPicker: fake picker events (as the browser sets them), assertions on the scene and panel."""
from creator_nb.pipelines.photo.drawing import synthetic_drawing
from creator_nb.model.scene import Scene
from creator_nb.widgets import Viewport
from creator_nb.widgets.photo.panel import PhotoPanel
from creator_nb.widgets.photo.region_picker import RegionPicker


def _click(picker, mesh, point=(0.1, 0.2, 0.3)):
    # what the front end sends: the picked object (a widget reference) and the hit point
    picker.set_state({"object": f"IPY_MODEL_{mesh.model_id}" if mesh is not None else None,
                      "point": list(point)})


def test_pick_two_models_and_merge():
    scene = Scene()
    panel = PhotoPanel(scene)
    view = Viewport(scene)
    rp = RegionPicker(view, panel)
    assert rp.picker in view.renderer.controls
    panel.load(synthetic_drawing(0)[0])
    n = len(scene.models)
    lab = panel.result.labels
    h, w = lab.shape
    body, belly = int(lab[int(h * 0.55), int(w * 0.25)]), int(lab[int(h * 0.67), int(w * 0.5)])
    mesh = {i: view.mesh_of(panel.result.models[i - 1]) for i in (body, belly)}
    _click(rp.picker, mesh[body])
    assert rp.picked == [body] and rp.merge_button.disabled
    assert rp.merge() is None and "at least two" in rp.status.value and len(scene.models) == n
    _click(rp.picker, mesh[belly], point=(0.0, -0.3, 0.2))
    assert rp.picked == [body, belly] and not rp.merge_button.disabled
    assert mesh[belly].material.emissive != "#000000"
    _click(rp.picker, None, point=(0, 0, 0))            # a click on empty space changes nothing
    assert rp.picked == [body, belly]
    rp.merge_button.click()
    assert len(scene.models) == n - 1 and len(panel.result.models) == n - 1
    assert rp.picked == [] and "Merged regions" in rp.status.value
    merged = panel.result.masks[min(body, belly) - 1]
    assert merged[lab == body].all() and merged[lab == belly].all()
    # toggling: a second click on a picked model deselects it
    m0 = view.mesh_of(panel.result.models[0])
    _click(rp.picker, m0)
    _click(rp.picker, m0, point=(0.2, 0.2, 0.2))
    assert rp.picked == []


def test_regions_are_picked_on_the_model_in_parts_by_the_picked_triangle():
    scene = Scene()
    panel = PhotoPanel(scene)
    view = Viewport(scene)
    rp = RegionPicker(view, panel)
    panel.load(synthetic_drawing(0)[0])
    n = len(scene.models)
    panel.send_character()                               # one model whose parts are the regions
    m = scene.models[0]
    mesh = view.mesh_of(m)
    first_face = {}
    for rg in m.meta["regions"]:
        first_face[rg["region"]] = int(next(f for f, tri in enumerate(m.F) if rg["start"] <= tri[0] < rg["stop"]))
    a, b = sorted(first_face)[:2]
    for region, point in ((a, (0.1, 0.2, 0.3)), (b, (0.0, -0.3, 0.2))):
        rp.picker.set_state({"object": f"IPY_MODEL_{mesh.model_id}", "faceIndex": first_face[region],
                             "point": list(point)})
    assert rp.picked == [a, b]
    rp.merge_button.click()                              # merged: the regions' models again, one fewer
    assert len(scene.models) == n - 1 and len(panel.result.models) == n - 1
