"""End-to-end: the photo and AR flows of the app, driven by a person's mouse and keyboard in a real
JupyterLab (headless Chromium).

What only a browser proves: the Open mesh tab's example menu opens a built-in mesh and a bad path's
error reaches the app's status line; in the *In a photo* tab, clicks on the photo place a model and a
double click a copy, the Clip menu gives the copy a clip of its own; *Draw path* with a *Height*
typed into its slider draws a path in the air that *Walk* walks (its line is drawn in the photo);
*Fill depth holes* is the scene's; a recorded trajectory chosen with *Path file* flies the selected
model; a sheet with two characters chosen in *From photo* makes models of both, the status
saying so; and *From photo*'s sides menu (the sketch's choices) makes the photo's models with the
chosen sides, before the photo is chosen and after; its *One model* button makes the regions the parts
of one model. One notebook run (``app.ipynb``) serves the module; the kernel only sets things up
(a photo, clips) and reads the scene back.
"""
from __future__ import annotations

import contextlib
import re
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from .conftest import NotebookRun, new_page, on_screen, open_notebook, screenshot, wait_until, wait_visible

pytestmark = pytest.mark.e2e

NOTEBOOK = "app.ipynb"
VIEW = ".creator-viewport canvas"
AR = ".creator-ar-view canvas"

SETUP_PHOTO = """
import numpy as np
from creator_nb.algorithms.camera import pinhole as _cam
from creator_nb.io.rgbd import ARPhoto as _ARPhoto
from creator_nb.pipelines.animate.motions import builtin_motion as _motion, stick_figure as _figure
_fig = _figure(height=1.0, detail=6)
_fig.texture = np.full((2, 2, 4), (220, 40, 40, 255), np.uint8)
app.scene.set_models([_fig])
app.scene.clips = [_motion("wave", _fig.skeleton).aim_at(_fig), _motion("jump", _fig.skeleton).aim_at(_fig)]
_W, _H = 480, 360
_depth = np.full((_H, _W), 6.0); _depth[40:70, 200:260] = 0.0      # a wall far behind, with a hole
_photo = _ARPhoto(rgb=np.full((_H, _W, 3), 150, np.uint8), K=_cam.intrinsics_from_fov(_W, _H, 60), depth=_depth)
app.ar_view.load_photo(_photo, clicks=[[140, 230], [340, 230], [440, 340], [40, 340]])
"""


@pytest.fixture(scope="module")
def app_run(browser: Any, lab_server: Any) -> Iterator[NotebookRun]:
    context, page, errors = new_page(browser)
    run = None
    try:
        run = open_notebook(page, lab_server, NOTEBOOK, errors, timeout=150)
        wait_visible(page, VIEW, timeout=60)
        on_screen(page, ".creator-app").scroll_into_view_if_needed()
        yield run
    finally:
        if run is not None:
            run.close()
        with contextlib.suppress(Exception):
            context.close()


def _tab(page: Any, title: str) -> None:
    page.locator(".creator-app .lm-TabBar-tab").filter(has_text=title).filter(visible=True).first.click(no_wait_after=True)


def _status(run: NotebookRun) -> str:
    return on_screen(run.page, ".creator-status").inner_text()


def _photo_px(run: NotebookRun, u: float, v: float) -> dict:
    """CSS position on the AR canvas of photo pixel (u, v)."""
    w, h = run.kernel.eval("app.scene.ar.plane.size")
    box = on_screen(run.page, AR).bounding_box()
    return {"x": (u + 0.5) * box["width"] / w, "y": (v + 0.5) * box["height"] / h}


def _ar_tab(run: NotebookRun) -> Any:
    _tab(run.page, "In a photo")
    wait_visible(run.page, AR, timeout=60)
    on_screen(run.page, AR).scroll_into_view_if_needed()
    return on_screen(run.page, AR)


def test_open_mesh_offers_examples_and_its_errors_reach_the_status_line(app_run: NotebookRun) -> None:
    page, kernel = app_run.page, app_run.kernel
    _tab(page, "Open mesh")
    menu = wait_visible(page, ".anima-example select", timeout=30)
    menu.select_option(label="person")
    wait_until(lambda: kernel.eval("app.scene.selected is not None and app.scene.selected.name == 'person'"),
               90, 0.3, "the example person to open")
    box = on_screen(page, ".creator-anima input[placeholder*='example']")
    box.click()
    box.fill("meshes/spot.obj")
    box.press("Enter")   # the text is sent on Enter (or when the box loses focus)
    wait_until(lambda: kernel.eval("app.anima.path.value") == "meshes/spot.obj", 30, 0.2, "the typed path")
    page.locator(".creator-anima button").filter(has_text=re.compile(r"^\s*Load path\s*$")).filter(visible=True).first.click()
    wait_until(lambda: "spot.obj" in _status(app_run), 30, 0.3, "the error in the app's status line")
    assert on_screen(page, ".creator-status [data-kind=error]").count() == 1
    assert kernel.eval("app.scene.selected.name") == "person"     # the open mesh stays


def test_a_copy_placed_by_double_click_plays_the_clip_chosen_for_it(app_run: NotebookRun,
                                                                    screenshot_dir: Path) -> None:
    kernel = app_run.kernel
    kernel.run(SETUP_PHOTO)
    canvas = _ar_tab(app_run)
    canvas.click(position=_photo_px(app_run, 200, 300))
    wait_until(lambda: kernel.eval("len(app.scene.ar.placements)") == 1, 30, 0.2, "a placement")
    canvas.dblclick(position=_photo_px(app_run, 300, 300))
    wait_until(lambda: kernel.eval("len(app.scene.ar.placements)") == 2, 30, 0.2, "a copy")
    first = np.array(kernel.eval("app.scene.ar.placements[0].position.tolist()"))
    assert np.allclose(first, kernel.eval("app.scene.ar.plane.hit((200, 300)).tolist()"), atol=0.02), \
        "the double click's own clicks did not move the first one"
    on_screen(app_run.page, ".creator-ar-clip select").select_option(label="jump")
    wait_until(lambda: kernel.eval("app.scene.ar.placements[1].clip") == "jump", 30, 0.2, "the copy's clip")
    assert kernel.eval("app.scene.ar.placements[0].clip") is None
    kernel.run("app.scene.current_time = 0.75")
    img = screenshot(app_run.page, AR, screenshot_dir / "copies.png")
    red = (img[..., 0] > 150) & (img[..., 1] < 110)
    cols = np.flatnonzero(red.any(axis=0)) / img.shape[1]
    assert len(cols) and cols.min() < 0.45 < cols.max(), "both copies are drawn"


def test_a_path_in_the_air_drawn_by_clicks_at_a_typed_height(app_run: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = app_run.page, app_run.kernel
    canvas = _ar_tab(app_run)
    on_screen(page, ".creator-ar-draw-path").click()
    wait_until(lambda: kernel.eval("app.ar_view.path_mode.value"), 30, 0.2, "path mode")
    readout = on_screen(page, ".creator-ar-height .widget-readout")
    readout.click()
    page.keyboard.press("Control+A")
    page.keyboard.type("0.4")
    page.keyboard.press("Enter")
    wait_until(lambda: abs(kernel.eval("app.ar_view.path_height.value") - 0.4) < 1e-6, 30, 0.2, "the height")
    for u, v in [(300, 300), (330, 285), (360, 290), (380, 310)]:
        canvas.click(position=_photo_px(app_run, u, v))
    wait_until(lambda: kernel.eval("len(app.scene.ar.path)") == 4, 30, 0.2, "four path points")
    on_screen(page, ".creator-ar-walk").click()
    wait_until(lambda: kernel.eval("app.scene.ar.placements[app.scene.ar.selected].walk is not None"), 30, 0.2,
               "the walk")
    heights = kernel.eval("app.scene.ar.placements[app.scene.ar.selected].walk.model_position[:, 1].tolist()")
    assert np.allclose(heights, 0.4, atol=1e-6)
    assert kernel.eval("any(c.name.startswith('walk path') for c in app.ar_view.root.children)")
    on_screen(page, ".creator-ar-stop").click()      # a still picture: the line stays
    wait_until(lambda: not kernel.eval("app.scene.ar.walking"), 30, 0.2, "the walks to stop")
    img = screenshot(page, AR, screenshot_dir / "air-path.png")
    orange = (img[..., 0] > 200) & (img[..., 1] > 100) & (img[..., 1] < 170) & (img[..., 2] < 110)
    assert orange.sum() > 20, "the walk's line is drawn in the photo"


def test_the_fill_holes_toggle_is_the_scene_s(app_run: NotebookRun) -> None:
    page, kernel = app_run.page, app_run.kernel
    _ar_tab(app_run)
    assert kernel.eval("app.scene.ar.plane.fill_holes") is True
    on_screen(page, ".creator-ar-fill-holes").click()
    wait_until(lambda: kernel.eval("app.scene.ar.plane.fill_holes") is False, 30, 0.2, "holes left open")
    on_screen(page, ".creator-ar-fill-holes").click()
    wait_until(lambda: kernel.eval("app.scene.ar.plane.fill_holes") is True, 30, 0.2, "holes filled")


def test_a_recorded_trajectory_file_flies_the_selected_model(app_run: NotebookRun, tmp_path: Path) -> None:
    page, kernel = app_run.page, app_run.kernel
    _ar_tab(app_run)
    t = np.linspace(0, 2, 21)
    rows = "".join(f"{a:.3f},{0.2 * np.sin(a):.4f},{1.0 + 0.3 * a:.4f},{-0.1 * a:.4f}\n" for a in t)
    csv = tmp_path / "phone.csv"
    csv.write_text("t,x,y,z\n" + rows)
    if kernel.eval("app.scene.ar is None or not app.scene.ar.placements"):   # run on its own
        kernel.run(SETUP_PHOTO + "\napp.ar_view.handle_event({'type': 'click', 'pixel': (200, 300)})")
    with page.expect_file_chooser(timeout=30_000) as chooser:
        on_screen(page, ".creator-ar-path-file").click()
    chooser.value.set_files(str(csv))
    wait_until(lambda: "phone.csv" in on_screen(page, ".creator-ar-status").inner_text(), 30, 0.3, "the file's status")
    top = kernel.eval("float(app.scene.ar.placements[app.scene.ar.selected].walk.model_position[:, 1].max())")
    assert abs(top - 0.6) < 0.05
    on_screen(page, ".creator-ar-stop").click()      # software WebGL: a page playing walks is slow to use
    wait_until(lambda: not kernel.eval("app.scene.ar.walking"), 30, 0.2, "the walks to stop")


def test_a_sheet_with_two_characters_makes_models_of_both(app_run: NotebookRun, tmp_path: Path) -> None:
    from PIL import Image

    from tests.algorithms.test_characters import sheet
    page, kernel = app_run.page, app_run.kernel
    rgb, _ = sheet(2, 7)
    path = tmp_path / "two.png"
    Image.fromarray(rgb).save(path)
    _tab(page, "From photo")
    with page.expect_file_chooser(timeout=30_000) as chooser:
        on_screen(page, ".creator-photo-upload").click()
    chooser.value.set_files(str(path))
    wait_until(lambda: kernel.eval("len({m.meta.get('character') for m in app.scene.models})") == 2, 120, 0.5,
               "models of both characters")
    wait_until(lambda: "2 characters on the sheet" in page.locator(".creator-app").inner_text(), 30, 0.3,
               "the status to say how many")


def test_the_sides_menu_of_from_photo_makes_the_photos_models(app_run: NotebookRun, tmp_path: Path) -> None:
    from PIL import Image

    from creator_nb.pipelines.photo.drawing import synthetic_drawing
    page, kernel = app_run.page, app_run.kernel
    path = tmp_path / "drawing.png"
    Image.fromarray(synthetic_drawing(0)[0]).save(path)
    _tab(page, "From photo")
    menu = wait_visible(page, ".creator-photo-sides select", timeout=30)
    menu.select_option(label="sides: outline rim")            # chosen before the photo: its models get it
    wait_until(lambda: kernel.eval("app.photo.sides.value") == "outline", 30, 0.2, "the choice")
    with page.expect_file_chooser(timeout=30_000) as chooser:
        on_screen(page, ".creator-photo-upload").click()
    chooser.value.set_files(str(path))
    sides = "sorted({m.meta['options']['sides'] for m in app.scene.models})"
    wait_until(lambda: kernel.eval("len(app.scene.models)") >= 5 and kernel.eval(sides) == ["outline"],
               120, 0.5, "the photo's models, with outline rims")
    menu.select_option(label="sides: the drawing, paper too")  # after it: the photo's models are remade
    wait_until(lambda: kernel.eval(sides) == ["drawing"], 120, 0.5, "the models remade with the drawing's sides")
    assert kernel.eval("app.scene.drawing.options['sides']") == "drawing"
    assert kernel.eval("app.sides.value") == "fill"           # the sketch's own choice is its own


def test_one_model_makes_the_photos_regions_the_parts_of_one_model(app_run: NotebookRun, tmp_path: Path) -> None:
    page, kernel = app_run.page, app_run.kernel
    if kernel.eval("app.scene.drawing is None"):          # run on its own
        kernel.run("from creator_nb.pipelines.photo.drawing import synthetic_drawing as _sd\n"
                   "app.photo.load(_sd(0)[0])")
    regions = kernel.eval("len(app.scene.drawing.models)")
    _tab(page, "From photo")
    on_screen(page, ".creator-photo-one-model").click()
    wait_until(lambda: kernel.eval("len(app.scene.models)") == 1, 60, 0.3, "one model")
    assert kernel.eval("len(set(app.scene.models[0].parts.tolist()))") == regions
    wait_until(lambda: "parts" in page.locator(".creator-app").inner_text(), 30, 0.3, "the status to say so")
    wait_visible(page, VIEW, timeout=30)
