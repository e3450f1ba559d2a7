"""End-to-end: the AR view in a real JupyterLab with headless Chromium (software WebGL).

What only a browser proves: a click on the photo reaches the kernel through a pythreejs Picker and
places the model where the pixel's ray meets the plane (and WebGL draws it there); the depth-only
occluder mesh really hides, in the pixels, a model standing behind the synthetic room's wall, and
the model shows again when occlusion is turned off. Uses ``notebooks/ar_view.ipynb``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from .conftest import NotebookRun, notebook_session, screenshot, on_screen, wait_until

pytestmark = pytest.mark.e2e

NOTEBOOK = "ar_view.ipynb"
CANVAS = ".creator-ar-view canvas"


@pytest.fixture(scope="module")
def ar_run(browser: Any, lab_server: Any) -> Iterator[NotebookRun]:
    with notebook_session(browser, lab_server, NOTEBOOK, visible=(CANVAS,), scroll_to=CANVAS) as run:
        yield run


def red_mask(img: np.ndarray) -> np.ndarray:
    r, g, b = (img[..., i].astype(int) for i in range(3))
    return (r > 90) & (r > 2 * g + 20) & (r > 2 * b + 20)


def shot(run: NotebookRun, path: Path | None = None) -> np.ndarray:
    return screenshot(run.page, CANVAS, path)


def wait_red(run: NotebookRun, more_than: int | None = None, less_than: int | None = None,
             timeout: float = 45) -> np.ndarray:
    def ok():
        img = shot(run)
        n = int(red_mask(img).sum())
        good = (more_than is None or n > more_than) and (less_than is None or n < less_than)
        return (img,) if good else None
    return wait_until(ok, timeout, 0.5, f"red pixels in ({more_than}, {less_than})")[0]


def test_click_places_the_model_where_the_ray_meets_the_plane(ar_run: NotebookRun, screenshot_dir: Path) -> None:
    run = ar_run
    assert run.kernel.eval("len(scene.ar.placements)") == 0
    w, h = run.kernel.eval("scene.ar.plane.size")
    box = on_screen(run.page, CANVAS).bounding_box()
    assert abs(box["width"] - w) < 1.5, "the view is drawn at the photo's size"
    u, v = 240, 280  # photo pixel centre (u, v) is CSS pixel (u + 0.5, v + 0.5) on the canvas
    on_screen(run.page, CANVAS).click(position={"x": u + 0.5 * box["width"] / w, "y": v + 0.5 * box["height"] / h})
    wait_until(lambda: run.kernel.eval("len(scene.ar.placements)") == 1, 30, 0.2, "a placement")
    err = run.kernel.eval(f"float(np.linalg.norm(scene.ar.placements[0].position - scene.ar.plane.hit(({u}, {v}))))")
    dist = run.kernel.eval(f"float(np.linalg.norm(scene.ar.plane.camera_pose[:3, 3] - scene.ar.plane.hit(({u}, {v}))))")
    # within about a pixel's footprint on the floor at that distance
    assert err < 1.5 * dist / run.kernel.eval("float(scene.ar.plane.K[0, 0])") / np.cos(np.radians(55)) + 1e-3
    img = wait_red(run, more_than=100)
    shot(run, screenshot_dir / "ar_placed.png")
    ys, xs = np.nonzero(red_mask(img))
    # WebGL draws the cube where the kernel's camera model projects it
    uv = np.array(run.kernel.eval("scene.ar.plane.project(scene.ar.placements[0].world_vertices("
                                  "scene.models[0].V))[0].tolist()"))
    sx, sy = img.shape[1] / w, img.shape[0] / h
    assert abs(xs.min() / sx - uv[:, 0].min()) < 3 and abs(xs.max() / sx - uv[:, 0].max()) < 3
    assert abs(ys.min() / sy - uv[:, 1].min()) < 3 and abs(ys.max() / sy - uv[:, 1].max()) < 3


def test_a_model_behind_the_depth_wall_is_hidden(ar_run: NotebookRun, screenshot_dir: Path) -> None:
    run = ar_run
    if run.kernel.eval("len(scene.ar.placements)") == 0:
        run.kernel.run("scene.ar.click((240, 280), 0, scene.models[0].V)")
    # in the open the cube shows
    n_open = int(red_mask(wait_red(run, more_than=100)).sum())
    # behind the wall (the floor beyond it, straight ahead)
    run.kernel.run("scene.ar.update(0, scene.models[0].V, position=scene.ar.plane.hit((240, 169)))")
    hidden = wait_red(run, less_than=max(10, n_open // 20))
    shot(run, screenshot_dir / "ar_hidden.png")
    n_hidden = int(red_mask(hidden).sum())
    run.kernel.run("view.occlusion.value = False")
    shown = wait_red(run, more_than=max(30, 10 * n_hidden))
    shot(run, screenshot_dir / "ar_no_occlusion.png")
    assert int(red_mask(shown).sum()) > 10 * max(n_hidden, 3)
    run.kernel.run("view.occlusion.value = True")
    wait_red(run, less_than=max(10, n_open // 20))
    assert not run.kernel.errors()


def test_the_model_walks_its_path_in_the_browser(ar_run: NotebookRun, screenshot_dir: Path) -> None:
    """The walk plays in the browser (AnimationMixer) while the kernel does nothing."""
    run = ar_run
    run.kernel.run("view.occlusion.value = False\n"
                   "scene.ar.placements = []\n"
                   "scene.ar.click((120, 300), 0, scene.models[0].V)\n"
                   "view.path_pixels = [(120, 300), (240, 290), (360, 300)]\n"
                   "view.start_walk(duration=3.0)")
    assert run.kernel.eval("len(view.actions)") == 1
    centres = []
    for k in range(4):
        img = wait_red(run, more_than=50)
        ys, xs = np.nonzero(red_mask(img))
        centres.append(float(xs.mean()))
        if k == 0:
            shot(run, screenshot_dir / "ar_walk.png")
        run.page.wait_for_timeout(600)
    # it moves (left to right along the path, looping) without any kernel message
    assert np.ptp(centres) > 20, centres
    run.kernel.run("view.stop_walks()\nview.occlusion.value = True")


def test_a_path_drawn_in_the_air_with_the_mouse(ar_run: NotebookRun, screenshot_dir: Path) -> None:
    """Draw in the air: real clicks above the placed model draw CREATOR's motion path in the air, on
    the upright plane through the model facing the camera; Walk flies it, higher where clicked higher."""
    run, page = ar_run, ar_run.page
    run.kernel.run("view.stop_walks(clear=True)\nview.occlusion.value = False\nscene.ar.placements = []")
    w, h = run.kernel.eval("scene.ar.plane.size")
    box = on_screen(page, CANVAS).bounding_box()

    def at(u, v):
        return {"x": (u + 0.5) * box["width"] / w, "y": (v + 0.5) * box["height"] / h}
    canvas = on_screen(page, CANVAS)
    canvas.click(position=at(200, 300))
    wait_until(lambda: run.kernel.eval("len(scene.ar.placements)") == 1, 30, 0.2, "a placement")
    on_screen(page, ".creator-ar-air").click()
    wait_until(lambda: run.kernel.eval("view.path_air.value and view.path_mode.value"), 30, 0.2, "air mode")
    clicks = [(200, 250), (250, 200), (300, 160), (350, 220), (390, 320)]   # up, over, down to the ground
    for u, v in clicks:
        canvas.click(position=at(u, v))
        page.wait_for_timeout(150)
    wait_until(lambda: run.kernel.eval("len(scene.ar.path)") == len(clicks), 30, 0.2, "five path points")
    path = run.kernel.eval("[list(q) for q in scene.ar.path]")
    heights = [q[2] if len(q) == 3 else 0.0 for q in path]
    assert heights[0] < heights[1] < heights[2] > heights[3] > heights[4] == 0.0, heights
    on_screen(page, ".creator-ar-walk").click()
    wait_until(lambda: run.kernel.eval("scene.ar.placements[0].walk is not None"), 30, 0.2, "the walk")
    top = run.kernel.eval("float(scene.ar.placements[0].walk.model_position[:, 1].max())")
    assert 0.5 * heights[2] < top <= heights[2] + 1e-6
    assert run.kernel.eval("[list(q) for q in scene.ar.placements[0].walk_path]") == path   # the scene keeps it
    img = wait_red(run, more_than=50)
    shot(run, screenshot_dir / "ar_air_path.png")
    assert run.kernel.eval("any(c.name == 'walk path 0' for c in view.root.children)")
    assert img is not None and not run.kernel.errors()
    run.kernel.run("view.stop_walks(clear=True)\nview.occlusion.value = True")


def test_a_sheet_s_characters_are_placed_over_the_drawing_and_moved_one_by_one(ar_run: NotebookRun,
                                                                               screenshot_dir: Path) -> None:
    """The drawing's own photo (a sheet seen from above, two characters drawn on it): *Place drawing*
    lays each character over its drawing, at its size, as a group of its own; a click moves the
    selected character only (MagicToon's models registered on the card, each moved on its own)."""
    run, page = ar_run, ar_run.page
    repo = str(Path(__file__).resolve().parents[2])
    run.kernel.run(f"import sys as _sys\n_sys.path.insert(0, {repo!r})\n"
                   "from tests.pipelines.ar.test_drawing import sheet_scene as _sheet\n"
                   "_sc, _boxes = _sheet(80.0, 0.0, 0)\n"
                   "scene.set_models(list(_sc.models))\nscene.drawing = _sc.drawing\nscene.ar = _sc.ar\n"
                   "view.occlusion.value = False")
    before = shot(run)
    on_screen(page, ".creator-ar-place-drawing").click()
    wait_until(lambda: run.kernel.eval("len(scene.ar.placements)") == 3, 30, 0.2, "the characters placed")
    assert run.kernel.eval("sorted({p.group for p in scene.ar.placements})") == [0, 1]
    assert "over the drawing" in run.kernel.eval("view.status.value")
    w, h = run.kernel.eval("scene.ar.plane.size")
    sx, sy = before.shape[1] / w, before.shape[0] / h

    def changed_in_boxes(img):
        out = []
        for _, (cu, cv), (bw, bh) in run.kernel.eval("[(c, list(map(float, x)), list(map(float, s))) "
                                                     "for c, x, s in _boxes]"):
            ys = slice(int((cv - bh / 4) * sy), int((cv + bh / 4) * sy))
            xs = slice(int((cu - bw / 4) * sx), int((cu + bw / 4) * sx))
            out.append(float(np.abs(img[ys, xs].astype(int) - before[ys, xs].astype(int)).max(axis=2).mean()))
        return out
    placed = wait_until(lambda: (lambda im: (im,) if min(changed_in_boxes(im)) > 20 else None)(shot(run)),
                        45, 0.5, "the models drawn over each drawing")[0]
    shot(run, screenshot_dir / "ar_sheet_characters.png")
    assert placed is not None
    # the second character selected (its only model): a real click moves its group, not the first
    run.kernel.run("scene.selection = 2")
    first = run.kernel.eval("[p.position.tolist() for p in scene.ar.placements[:2]]")
    box = on_screen(page, CANVAS).bounding_box()
    u, v = 250, 200
    on_screen(page, CANVAS).click(position={"x": (u + 0.5) * box["width"] / w, "y": (v + 0.5) * box["height"] / h})
    wait_until(lambda: run.kernel.eval(f"float(np.linalg.norm(scene.ar.placements[2].position - "
                                       f"scene.ar.plane.hit(({u}, {v}), on_grid=False)))") < 0.01,
               30, 0.2, "the second character moved")
    assert run.kernel.eval("[p.position.tolist() for p in scene.ar.placements[:2]]") == first
    assert not run.kernel.errors()
