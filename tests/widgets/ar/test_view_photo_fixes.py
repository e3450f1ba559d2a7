"""The AR view's depth-hole filling, first size and orientation, through its widgets."""
from __future__ import annotations

import numpy as np

from creator_nb.widgets.ar import ARView
from tests.widgets.ar.test_view import H, W, make_scene


def _occluder(view):
    return next(c for c in view.root.children if getattr(c, "name", "") == "occluder")


def test_the_fill_holes_toggle_is_the_scene_s_and_changes_the_occluder():
    sc = make_scene(depth=True)
    d = np.array(sc.ar.plane.depth)
    d[100:130, 150:190] = 0                       # no depth on a patch of the wall in front
    sc.ar.plane.depth = d.astype(np.float32)
    view = ARView(sc, width=W)
    assert view.fill_holes.value and sc.ar.plane.fill_holes
    filled = len(_occluder(view).geometry.attributes["position"].array)
    view.fill_holes.value = False
    assert sc.ar.plane.fill_holes is False       # scene state: saved, shown by every view
    holed = len(_occluder(view).geometry.attributes["position"].array)
    assert holed < filled
    other = ARView(sc, width=W)                   # a second view shows the same
    assert other.fill_holes.value is False
    assert len(_occluder(other).geometry.attributes["position"].array) == holed


def test_a_click_places_a_model_that_reads_in_the_photo_facing_the_camera():
    sc = make_scene(depth=False)
    view = ARView(sc, width=W)
    p = view.handle_event({"type": "click", "pixel": (250, 200)})
    uv, _ = sc.ar.plane.project(p.world_vertices(sc.models[0].V))
    assert np.ptp(uv[:, 1]) > 0.2 * H             # not a speck at "Size 1.00"
    assert view.size.value == 1.0
    to_cam = sc.ar.plane.camera_pose[:3, 3] - p.position
    front = p.rotation() @ [0, 0, 1]
    assert front @ to_cam > 0.9 * np.linalg.norm(to_cam[[0, 2]]) * np.hypot(front[0], front[2])
