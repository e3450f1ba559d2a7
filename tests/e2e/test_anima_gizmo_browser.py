"""End-to-end: the ANIMA translate gizmo in headless Chromium.

What only a browser proves: the gizmo is drawn at the selected handle in edit mode,
a real mouse press on its Y arrow picks the arrow (not the marker, not the mesh), the
picks on the drag plane that contains the axis reach the kernel, a diagonal mouse
motion moves the handle along world Y only, ARAP runs for every move, the arrow is
highlighted while held, and the positions sent back move the drawn mesh's pixels.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from .app_page import VIEW, fresh_person, no_kernel_tracebacks, page_xy
from .conftest import NotebookRun, changed_fraction, screenshot, on_screen, wait_until

pytestmark = pytest.mark.e2e

CANVAS = VIEW
LABEL = "left hand"


@pytest.fixture(scope="module")
def gizmo_run(anima_page: NotebookRun) -> NotebookRun:
    """The session's ANIMA page (conftest.anima_page) with a fresh person in."""
    return fresh_person(anima_page, scroll_to=CANVAS)


def _yellow(img: np.ndarray) -> int:
    """Pixels of the gizmo's highlight colour."""
    d = np.abs(img.astype(int) - np.array([255, 230, 0])).max(axis=2)
    return int((d < 40).sum())


def test_drag_the_y_arrow_moves_the_handle_along_y_only(gizmo_run: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = gizmo_run.page, gizmo_run.kernel
    page.wait_for_timeout(1000)
    no_gizmo = screenshot(page, CANVAS)
    kernel.run(f"_panel.handle_list.value = {LABEL!r}")
    toggle = on_screen(page, ".creator-viewport-mode")
    toggle.wait_for(state="visible", timeout=20_000)
    toggle.get_by_text("edit", exact=True).click()
    wait_until(lambda: kernel.eval(f"app.viewport.mode.value == 'edit' and _panel.gizmo.label == {LABEL!r} "
                                   "and _panel.gizmo.group.visible"), 20, 0.2, "the gizmo in edit mode")
    page.wait_for_timeout(800)
    box = on_screen(page, CANVAS).bounding_box()
    start = np.asarray(kernel.eval(f"_panel._marker_world({LABEL!r}).tolist()"))
    scale = kernel.eval("_panel.gizmo.scale_for_view()")
    grab = (start + [0.0, 0.6 * scale, 0.0]).tolist()             # on the Y arrow's shaft
    x0, y0 = page_xy(box, kernel.eval(f"_ndc({grab})"))
    before = screenshot(page, CANVAS, screenshot_dir / "gizmo-before.png")
    # the arrow is drawn where the kernel thinks it is
    px, py = int(x0 - box["x"]), int(y0 - box["y"])
    patch = (slice(max(0, py - 6), py + 7), slice(max(0, px - 6), px + 7))
    assert changed_fraction(no_gizmo[patch], before[patch]) > 0.05, "no gizmo drawn at the Y arrow"
    page.mouse.move(x0, y0)
    page.mouse.down()
    wait_until(lambda: kernel.eval("_panel.gizmo.active_part == 'y'"), 20, 0.1, "the press on the Y arrow")
    assert kernel.eval("_panel.drag.active is None"), "the marker's free drag started too"
    page.wait_for_timeout(300)
    dx, dy = 0.08 * box["width"], 0.1 * box["height"]            # diagonal: right and up (the arrow stays in view)
    t0 = time.perf_counter()
    for i in range(1, 13):
        page.mouse.move(x0 + dx * i / 12, y0 - dy * i / 12)
        page.wait_for_timeout(50)
    held = screenshot(page, CANVAS, screenshot_dir / "gizmo-held.png")
    page.mouse.up()
    wait_until(lambda: kernel.eval("_panel.gizmo.active_part is None"), 30, 0.1, "the release")
    seconds = time.perf_counter() - t0
    moves = kernel.eval("_panel.gizmo.controller.n_moves")
    assert moves >= 3, f"only {moves} gizmo moves reached the kernel"
    assert _yellow(held) > _yellow(before) + 10, "the held arrow was not highlighted"
    end = np.asarray(kernel.eval(f"_panel._marker_world({LABEL!r}).tolist()"))
    assert end[1] - start[1] > 0.1, f"the hand rose only {end[1] - start[1]:.3f}"
    np.testing.assert_allclose(end[[0, 2]], start[[0, 2]], atol=1e-6,
                               err_msg="the handle left the Y axis")
    shown = np.asarray(kernel.eval(f"_panel.shown_vertices()[_m.handles.vertices({LABEL!r})].mean(0).tolist()"))
    assert shown[1] > kernel.eval(f"float(_m.handles.centroid({LABEL!r}, rest=True)[1])") + 0.1
    assert "energy:" in kernel.eval("_panel.energy.value")
    follows = kernel.eval(f"bool(_np.allclose(_panel.gizmo.group.position, _panel.drag.handles[{LABEL!r}].position))")
    assert follows, "the gizmo did not follow the handle"
    shots = {}

    def moved() -> bool:
        shots["after"] = screenshot(page, CANVAS, screenshot_dir / "gizmo-after.png")
        return changed_fraction(before, shots["after"]) > 0.005

    wait_until(moved, 30, 0.3, "the deformed mesh to be drawn")
    print(f"\n{moves} gizmo moves in {seconds:.1f} s ({moves / seconds:.1f} live updates/s); handle moved "
          f"{(end - start).round(4).tolist()}; {changed_fraction(before, shots['after']):.1%} of the viewport "
          f"changed; screenshots in {screenshot_dir}")
    kernel.run("app.viewport.mode.value = 'orbit'")
    gizmo_run.errors.check()
    no_kernel_tracebacks(kernel)
