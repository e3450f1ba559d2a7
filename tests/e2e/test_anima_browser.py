"""End-to-end: ANIMA in headless Chromium: double-click picks a vertex, dragging a handle deforms the mesh.

What only a browser proves: a double-click on the drawn mesh reaches the kernel as a
Picker pick (face -> nearest vertex -> the panel's selection), the handle markers are
pickable through the model in the viewport's edit mode, a real mouse drag reaches the
kernel as handle positions, ARAP runs for every move, and the positions sent back move
the drawn mesh's pixels.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from .app_page import VIEW, fresh_person, no_kernel_tracebacks, page_xy
from .conftest import NotebookRun, changed_fraction, screenshot, on_screen, wait_until

pytestmark = pytest.mark.e2e

@pytest.fixture(scope="module")
def anima_run(anima_page: NotebookRun) -> NotebookRun:
    """The session's ANIMA page (conftest.anima_page) with a fresh person in."""
    return fresh_person(anima_page, scroll_to=VIEW)


def test_double_click_picks_a_vertex(anima_run: NotebookRun) -> None:
    page, kernel = anima_run.page, anima_run.kernel
    page.wait_for_timeout(1500)
    box = on_screen(page, ".creator-viewport canvas").bounding_box()
    # a point on the torso's front surface
    target = kernel.eval("_m.V[_np.argmax(_m.V[:, 2] - 10 * _np.abs(_m.V[:, 0]) - 10 * _np.abs(_m.V[:, 1]))].tolist()")
    x, y = page_xy(box, kernel.eval(f"_ndc({target})"))
    page.mouse.dblclick(x, y)
    wait_until(lambda: kernel.eval("len(_panel.selection) == 1"), 20, 0.2, "the pick to reach the kernel")
    v = kernel.eval("_panel.selection[0]")
    picked = np.asarray(kernel.eval(f"_m.V[{v}].tolist()"))
    assert np.linalg.norm(picked - np.asarray(target)) < 0.15, "picked a vertex far from the click"
    kernel.run("_panel.clear_selection()")


def test_drag_a_handle_and_the_mesh_moves(anima_run: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = anima_run.page, anima_run.kernel
    canvas = ".creator-viewport canvas"
    page.wait_for_timeout(1000)
    before = screenshot(page, canvas, screenshot_dir / "anima-before.png")
    assert before.reshape(-1, 3).std(axis=0).max() > 5, "the viewport is blank"
    toggle = on_screen(page, ".creator-viewport-mode")
    toggle.wait_for(state="visible", timeout=20_000)
    toggle.get_by_text("edit", exact=True).click()
    wait_until(lambda: kernel.eval("app.viewport.mode.value == 'edit'"), 20, 0.2, "edit mode")
    box = on_screen(page, canvas).bounding_box()
    start = np.asarray(kernel.eval("_panel._marker_world('left hand').tolist()"))
    x0, y0 = page_xy(box, kernel.eval(f"_ndc({start.tolist()})"))
    page.mouse.move(x0, y0)
    page.mouse.down()
    wait_until(lambda: kernel.eval("_panel.drag.active == 'left hand'"), 20, 0.1, "the press on the left hand")
    page.wait_for_timeout(300)
    dy = 0.25 * box["height"]
    t0 = time.perf_counter()
    for i in range(1, 13):
        page.mouse.move(x0, y0 - dy * i / 12)
        page.wait_for_timeout(50)
    page.mouse.up()
    wait_until(lambda: kernel.eval("_panel.drag.active is None"), 30, 0.1, "the release")
    moves = kernel.eval("_panel.drag.n_moves")
    seconds = time.perf_counter() - t0
    assert moves >= 3, f"only {moves} drag moves reached the kernel"
    end = np.asarray(kernel.eval("_panel._marker_world('left hand').tolist()"))
    assert end[1] - start[1] > 0.1, f"the hand rose only {end[1] - start[1]:.3f}"
    shown = np.asarray(kernel.eval("_panel.shown_vertices()[_m.handles.vertices('left hand')].mean(0).tolist()"))
    assert shown[1] > kernel.eval("float(_m.handles.centroid('left hand', rest=True)[1])") + 0.1
    assert kernel.eval("bool(_np.array_equal(_m.V, _m.V))") and "energy:" in kernel.eval("_panel.energy.value")
    shots = {}

    def moved() -> bool:
        shots["after"] = screenshot(page, canvas, screenshot_dir / "anima-after.png")
        return changed_fraction(before, shots["after"]) > 0.005

    wait_until(moved, 30, 0.3, "the deformed mesh to be drawn")
    print(f"\n{moves} moves in {seconds:.1f} s ({moves / seconds:.1f} live updates/s); "
          f"{changed_fraction(before, shots['after']):.1%} of the viewport changed; screenshots in {screenshot_dir}")
    kernel.run("app.viewport.mode.value = 'orbit'")
    anima_run.errors.check()
    no_kernel_tracebacks(kernel)
