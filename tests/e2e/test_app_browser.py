"""End-to-end: the app notebook in a real JupyterLab, driven by headless Chromium.

What only a browser proves: the sketch canvas turns real mouse input into a stroke in
the kernel's scene, Make 3D puts a model in the scene, and the pythreejs viewport
actually draws it (its screenshot changes and is not blank); the From-photo path's region
models can be picked by double-clicking them in the WebGL view and merged.  Kernel state is read
through a second kernel client (see ``conftest.KernelProbe``).

Screenshots land in the pytest tmp dir (or ``$CREATOR_E2E_SCREENSHOTS``); their
folder is printed with ``-s``.
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from .app_page import APP_NOTEBOOK, fresh_app, kernel_wait, no_kernel_tracebacks
from .conftest import (
    NotebookRun,
    changed_fraction,
    draw_stroke,
    screenshot,
    shape_points,
    on_screen,
    wait_until,
)

pytestmark = pytest.mark.e2e

# --------------------------------------------------------------------------- helpers


def click(page: Any, css_class: str) -> None:
    """Click the app button carrying ``css_class``."""
    on_screen(page, f".{css_class}").click()


def clear_scene(run: NotebookRun) -> None:
    """Press Clear and wait until the kernel's scene has no strokes."""
    click(run.page, "creator-clear")
    kernel_wait(run, "len(app.scene.strokes) == 0", 30)


# --------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def app_run(shared_app: NotebookRun, lab_server: Any) -> NotebookRun:
    """``notebooks/app.ipynb`` run in a page (conftest.shared_app, shared with other modules), as the
    notebook left it; widgets rendered."""
    assert (lab_server.root_dir / APP_NOTEBOOK).exists(), f"{APP_NOTEBOOK} missing from {lab_server.root_dir}"
    return fresh_app(shared_app, scroll_to=".creator-sketch")


@pytest.fixture(autouse=True)
def no_errors(app_run: NotebookRun) -> Iterator[None]:
    """After each test: fail on uncaught page errors, widget console errors, kernel tracebacks."""
    yield
    app_run.errors.check()
    no_kernel_tracebacks(app_run.kernel)


# --------------------------------------------------------------------------- tests


def test_draw_make3d_shows_model(app_run: NotebookRun, screenshot_dir: Path) -> None:
    """Draw a closed shape, press Make 3D: the kernel has a model and the viewport draws it."""
    page = app_run.page
    clear_scene(app_run)
    # Clear empties the drawing; a model made before may stay: watch for a new one.
    last_model = "(id(app.scene.models[-1]) if app.scene.models else None)"
    model_before = app_run.kernel.eval(last_model)
    page.wait_for_timeout(300)  # let the viewport settle after Clear
    before = screenshot(page, ".creator-viewport", screenshot_dir / "viewport-before.png")

    sketch_before = screenshot(page, ".creator-sketch", screenshot_dir / "sketch-before.png")

    box = on_screen(page, ".creator-sketch").bounding_box()
    pts = shape_points(box["width"] / 2, box["height"] / 2, 0.35 * min(box["width"], box["height"]), 60, star=True)
    draw_stroke(page, ".creator-sketch", pts)
    kernel_wait(app_run, "len(app.scene.strokes) >= 1", 30)
    assert app_run.kernel.eval("len(app.scene.strokes)") == 1
    stroke = np.asarray(app_run.kernel.eval("app.scene.strokes[0].points.tolist()"))
    assert len(stroke) >= 30, f"stroke has only {len(stroke)} points"
    # Page pixels inside the canvas map 1:1 to canvas coordinates.
    err = np.abs(stroke[0] - np.asarray(pts[0])).max()
    assert err <= 2.0, f"stroke starts at {stroke[0]}, the mouse went down at {pts[0]}"
    # The canvas shows the stroke too.
    wait_until(
        lambda: changed_fraction(sketch_before, screenshot(page, ".creator-sketch", screenshot_dir / "sketch.png"))
        > 0.002,
        20,
        0.3,
        "the sketch canvas to show the stroke",
    )

    click(page, "creator-make3d")
    kernel_wait(app_run, f"{last_model} != {model_before!r}", 120)
    assert app_run.kernel.eval("len(app.scene.models)") == 1
    nv = app_run.kernel.eval("int(app.scene.models[-1].V.shape[0])")
    assert nv > 100, f"model has only {nv} vertices"
    status = app_run.kernel.eval("str(app.status)")

    # The viewport must actually draw it: poll (bounded) until its pixels change.
    shots: dict[str, np.ndarray] = {}

    def drawn() -> bool:
        shots["after"] = screenshot(page, ".creator-viewport", screenshot_dir / "viewport-after.png")
        return changed_fraction(before, shots["after"]) > 0.01

    try:
        wait_until(drawn, 60, 0.3, "the viewport to show the model")
    finally:
        page.screenshot(path=str(screenshot_dir / "page-after.png"), full_page=False)
        print(f"\nscreenshots in {screenshot_dir}; model {nv} vertices; status {status!r}")
    after = shots["after"]
    # The status line in the page says what the kernel's app.status says.
    norm = lambda t: " ".join(html.unescape(t).split())  # noqa: E731
    wait_until(
        lambda: norm(on_screen(page, ".creator-status").inner_text()) == norm(status),
        20,
        0.2,
        f"the page's status line to read {status!r}",
    )
    assert after.reshape(-1, 3).std(axis=0).max() > 5, "viewport screenshot is blank (uniform colour)"
    # Not just a colour change: the model covers a bounded region, not the whole viewport.
    frac = changed_fraction(before, after)
    assert 0.01 < frac < 0.98, f"{frac:.1%} of the viewport changed"


def test_undo_removes_stroke(app_run: NotebookRun) -> None:
    """Undo via the button removes the last stroke from the scene."""
    page = app_run.page
    clear_scene(app_run)
    box = on_screen(page, ".creator-sketch").bounding_box()
    w, h = box["width"], box["height"]
    draw_stroke(page, ".creator-sketch", shape_points(w * 0.3, h * 0.3, 0.15 * min(w, h), 40))
    draw_stroke(page, ".creator-sketch", shape_points(w * 0.7, h * 0.7, 0.15 * min(w, h), 40))
    kernel_wait(app_run, "len(app.scene.strokes) == 2", 30)
    first = app_run.kernel.eval("app.scene.strokes[0].points[:3].tolist()")
    click(page, "creator-undo")
    kernel_wait(app_run, "len(app.scene.strokes) == 1", 30)
    # It was the last stroke that went: the first one is still there.
    assert app_run.kernel.eval("app.scene.strokes[0].points[:3].tolist()") == first
    click(page, "creator-undo")
    kernel_wait(app_run, "len(app.scene.strokes) == 0", 30)


_FRONT_POINT = """
def _front_point(k):
    V = app.scene.models[k].V
    c = app.viewport.camera
    # front-most vertex near the model's middle: (x, y, z), plus the camera's fov, aspect, z
    i = int((V[:, 2] - 0.25 * ((V[:, :2] - V[:, :2].mean(0)) ** 2).sum(1)).argmax())
    return [float(v) for v in V[i]] + [float(c.fov), float(c.aspect), float(c.position[2])]
"""


def _screen_point(run: NotebookRun, box: dict, k: int) -> tuple[float, float]:
    """Page position of model ``k``'s front-most central vertex, through the viewport's camera."""
    x, y, z, fov, aspect, cz = run.kernel.eval(f"_front_point({k})")
    t = np.tan(np.radians(fov / 2))
    d = cz - z
    nx, ny = x / (d * t * aspect), y / (d * t)
    return box["x"] + (nx + 1) / 2 * box["width"], box["y"] + (1 - ny) / 2 * box["height"]


def test_photo_regions_merge_by_double_clicking_them_in_the_viewport(app_run: NotebookRun) -> None:
    """The From-photo path in the browser: regions become toon models; double-click two, merge them."""
    page = app_run.page
    app_run.kernel.run(
        "from creator_nb.pipelines.photo.drawing import synthetic_drawing\n"
        "_img = synthetic_drawing(0)\n"
        "_img = _img[0] if isinstance(_img, tuple) else _img\n"
        "app.photo.load(_img)\n" + _FRONT_POINT)
    n = kernel_wait(app_run, "len(app.scene.models) if len(app.scene.models) > 1 else 0", 60)
    page.get_by_text("From photo", exact=True).filter(visible=True).first.click()
    merge = page.get_by_role("button", name="Merge picked")
    merge.wait_for(state="visible", timeout=30_000)
    page.wait_for_timeout(1500)   # the new meshes reach the browser
    canvas = on_screen(page, ".creator-viewport canvas")
    box = canvas.bounding_box()
    # the two biggest regions (by vertex count) are the easiest to hit
    order = app_run.kernel.eval("sorted(range(len(app.scene.models)), key=lambda i: -app.scene.models[i].n_vertices)")
    for k in order[:2]:
        px, py = _screen_point(app_run, box, k)
        page.mouse.dblclick(px, py)
        page.wait_for_timeout(400)
    picked = kernel_wait(app_run, "len(app.region_picker.picked) >= 2 and list(app.region_picker.picked)", 20)
    assert len(set(picked)) == 2
    merge.click()
    kernel_wait(app_run, f"len(app.scene.models) == {n - 1}", 60)
