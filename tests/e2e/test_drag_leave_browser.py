"""End-to-end: a handle dragged out of the 3-D view and released there stops following the mouse.

What only a browser proves: the pythreejs Pickers never hear a release outside the view,
but ipyevents on the renderer reports the pointer leaving it; the kernel then ends the drag
at the point where the pointer crossed the view's edge (and runs the release's ARAP solve), so when the pointer
comes back over the view with no button held the handle stays put. It also proves that the
kernel's hover ray (ipyevents' ``relativeX``/``relativeY`` through the camera the browser
reported) lands on the marker drawn under the pointer.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from .app_page import VIEW, fresh_person, no_kernel_tracebacks, page_xy
from .conftest import NotebookRun, screenshot, on_screen, wait_until

pytestmark = pytest.mark.e2e

CANVAS = VIEW
LABEL = "left hand"


@pytest.fixture(scope="module")
def leave_run(anima_page: NotebookRun) -> NotebookRun:
    """The session's ANIMA page (conftest.anima_page) with a fresh person in."""
    return fresh_person(anima_page, scroll_to=CANVAS)


def _outside(box: dict, y: float) -> tuple[float, float]:
    """A page point just outside the viewport's element, level with ``y`` (the canvas sits at its left)."""
    if box["x"] > 80:
        return box["x"] - 60, y
    return box["x"] + 0.5 * box["width"], max(5.0, box["y"] - 60)


def test_released_outside_the_view_the_handle_does_not_follow(leave_run: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = leave_run.page, leave_run.kernel
    page.wait_for_timeout(1000)
    toggle = on_screen(page, ".creator-viewport-mode")
    toggle.wait_for(state="visible", timeout=20_000)
    toggle.get_by_text("edit", exact=True).click()
    wait_until(lambda: kernel.eval("app.viewport.mode.value == 'edit'"), 20, 0.2, "edit mode")
    wait_until(lambda: kernel.eval("'mouseleave' in app.viewport._pointer_watch.events.watched_events"),
               20, 0.2, "the pointer watch")
    page.wait_for_timeout(500)                                  # its listeners reach the page
    box = on_screen(page, CANVAS).bounding_box()
    start = np.asarray(kernel.eval(f"_panel._marker_world({LABEL!r}).tolist()"))
    x0, y0 = page_xy(box, kernel.eval(f"_ndc({start.tolist()})"))

    # hovering over the marker lightens it: the kernel's ray meets the marker drawn under the pointer
    k = [0]

    def hovered() -> bool:
        k[0] += 1
        page.mouse.move(x0 + (k[0] % 3) - 1, y0)
        return kernel.eval(f"_panel.drag.hovered == {LABEL!r}")

    wait_until(hovered, 20, 0.2, "the hover highlight of the marker under the pointer")
    assert kernel.eval(f"_panel.drag.handles[{LABEL!r}].material.color != _panel._marker_color[{LABEL!r}]")

    page.mouse.move(x0, y0)
    page.mouse.down()
    wait_until(lambda: kernel.eval(f"_panel.drag.active == {LABEL!r}"), 20, 0.1, "the press on the handle")
    i = [0]

    def moving() -> bool:                                       # the drag plane reaches the page first
        i[0] += 1
        page.mouse.move(x0 + (i[0] % 2), y0 - 2)
        page.wait_for_timeout(60)
        return kernel.eval("_panel.drag.n_moves") > 0

    try:
        wait_until(moving, 20, 0.1, "the first drag move")
    except TimeoutError as exc:
        state = kernel.eval("[_panel.drag.active, _panel.drag.ended_by, _panel.status_text, "
                            "app.viewport._pointer_watch.last_event]")
        raise AssertionError(f"{exc}: active, ended by, status, last pointer event: {state}") from None
    dy = 0.12 * box["height"]
    for j in range(1, 7):
        page.mouse.move(x0, y0 - dy * j / 6)
        page.wait_for_timeout(50)
    out = _outside(box, y0 - dy)
    page.mouse.move(*out, steps=10)                             # off the view, button still held
    wait_until(lambda: kernel.eval("_panel.drag.active is None"), 20, 0.1,
               "the drag to end when the pointer left the view")
    assert kernel.eval("_panel.drag.ended_by") == "leave"
    page.mouse.up()                                             # released out there: no picker hears it
    kept = np.asarray(kernel.eval(f"_panel._marker_world({LABEL!r}).tolist()"))
    assert kept[1] - start[1] > 0.05, f"the drag was lost: the hand rose only {kept[1] - start[1]:.3f}"
    moves = kernel.eval("_panel.drag.n_moves")
    assert "left the view" in kernel.eval("_panel.status_text")
    # it went as far as the pointer did inside the view: to the edge where the pointer crossed it
    ndc = kernel.eval(f"_ndc({kept.tolist()})")
    edge = -ndc[0] if out[0] < box["x"] else ndc[1]
    assert edge > 0.95, f"the handle stopped short of the view's edge (NDC {ndc})"

    # back over the view, no button held: moving around must not drag the handle
    for p in [(x0 + 0.2 * box["width"], y0 + 0.15 * box["height"]), (x0 - 0.1 * box["width"], y0 + 0.2 * box["height"]),
              (x0, y0 + 0.1 * box["height"]), (x0 + 0.1 * box["width"], y0 - 0.2 * box["height"])]:
        page.mouse.move(*p, steps=6)
        page.wait_for_timeout(150)
    page.wait_for_timeout(1500)                                 # anything in flight has arrived
    screenshot(page, CANVAS, screenshot_dir / "drag-leave-after.png")
    now = np.asarray(kernel.eval(f"_panel._marker_world({LABEL!r}).tolist()"))
    np.testing.assert_allclose(now, kept, atol=1e-9, err_msg="the handle followed a pointer with no button held")
    assert kernel.eval("_panel.drag.active is None") and kernel.eval("_panel.drag.n_moves") == moves
    shown = np.asarray(kernel.eval(f"_panel.shown_vertices()[_m.handles.vertices({LABEL!r})].mean(0).tolist()"))
    assert shown[1] > kernel.eval(f"float(_m.handles.centroid({LABEL!r}, rest=True)[1])") + 0.05, \
        "the deformation was not kept"
    events = kernel.eval("app.viewport._pointer_watch.n_events")
    print(f"\nhandle kept at {(kept - start).round(4).tolist()} from its start; {moves} drag moves; "
          f"{events} pointer events reached the kernel (throttled)")
    kernel.run("app.viewport.mode.value = 'orbit'")
    leave_run.errors.check()
    no_kernel_tracebacks(kernel)
