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


def test_every_path_click_arrives_even_on_one_pixel_and_redraws_only_the_path():
    sc = make_scene(depth=True)
    view = ARView(sc, width=W)
    view.handle_event({"type": "click", "pixel": (160, 200)})
    view.path_mode.value = True
    occluder = _occluder(view)
    for x, y in [(100, 200), (100, 200), (150, 190), (150, 190), (220, 185)]:
        view._on_dom({"type": "click", "relativeX": x, "relativeY": y, "timeStamp": 5000.0 + x})
    assert len(sc.ar.path) == 5                   # a Picker's uv would not change for a repeated pixel
    assert _occluder(view) is occluder            # nothing else was rebuilt for a path click
    assert sum(getattr(c, "name", "") == "path" for c in view.root.children) == 1


def test_a_double_click_is_timed_by_the_browser_not_by_a_busy_kernel():
    sc = make_scene(depth=False)
    view = ARView(sc, width=W)
    view._on_dom({"type": "click", "relativeX": 160, "relativeY": 200, "timeStamp": 1000.0})
    first = sc.ar.placements[0].position.copy()
    # the browser's click, click, dblclick within 0.2 s, reaching the kernel seconds later
    for kind, t in (("click", 9000.0), ("click", 9100.0), ("dblclick", 9150.0)):
        view._on_dom({"type": kind, "relativeX": 240, "relativeY": 190, "timeStamp": t})
    assert len(sc.ar.placements) == 2 and np.allclose(sc.ar.placements[0].position, first)


def test_view_pixels_map_onto_photo_pixels_with_an_off_centre_principal_point():
    from creator_nb.algorithms.camera import pinhole as cam
    from creator_nb.pipelines.ar.view import camera_setup, view_to_photo
    sc = make_scene(depth=False)
    plane = sc.ar.plane
    plane.K = cam.intrinsic_matrix(310.0, 290.0, 171.0, 108.0)
    c = camera_setup(plane, 2 * W)
    t = np.tan(np.radians(c["fov"]) / 2)
    sx, sy = c["photo_size"]
    ox, oy = c["photo_offset"]
    rng = np.random.default_rng(0)
    for u, v in rng.uniform([-0.5, -0.5], [W - 0.5, H - 0.5], (20, 2)):
        # where pixel (u, v) of the photo rectangle is drawn by the centred three.js camera
        X, Y = ox + ((u + 0.5) / W - 0.5) * sx, oy + (0.5 - (v + 0.5) / H) * sy
        x = (X / (c["distance"] * t * c["aspect"]) + 1) / 2 * c["width"]
        y = (1 - Y / (c["distance"] * t)) / 2 * c["height"]
        assert np.allclose(view_to_photo(plane, c, x, y), (u, v), atol=1e-9)
