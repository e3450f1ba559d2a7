"""End-to-end: the app fits its notebook cell (JupyterLab with the file browser open) and Voila.

At window widths 1024 and 1400 px, with JupyterLab's file browser open beside the
notebook, the 3-D view's canvas and the drawing canvas lie inside the cell's output
area (nothing cut off at the right edge, no horizontal scrolling), and a stroke drawn
on a scaled-down drawing canvas lands where it was drawn. The same in Voila at 1024 px.
Screenshots land in the pytest tmp dir (or ``$CREATOR_E2E_SCREENSHOTS``).
"""

from __future__ import annotations

import contextlib
import time
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from .app_page import APP_NOTEBOOK
from .conftest import (
    NotebookRun,
    draw_stroke,
    new_page,
    notebook_session,
    on_screen,
    wait_until,
    wait_visible,
)

pytestmark = pytest.mark.e2e

TOL = 0.5   # px of rounding in bounding boxes

_JS_BOXES = """
() => {
  const r = (el) => { if (!el) return null; const b = el.getBoundingClientRect();
                      return {left: b.left, right: b.right, top: b.top, bottom: b.bottom, width: b.width}; };
  const app = document.querySelector('.creator-app');
  if (!app) return null;
  const out = app.closest('.jp-OutputArea-output') || app.parentElement;
  const scrollers = [];
  for (let el = app; el && el !== document.body; el = el.parentElement) {
    if (el.scrollWidth > el.clientWidth + 1 && getComputedStyle(el).overflowX !== 'visible')
      scrollers.push((el.className || el.tagName).toString().slice(0, 80));
  }
  const fb = document.querySelector('.jp-FileBrowser');
  return {
    output: r(out), app: r(app),
    viewport: r(document.querySelector('.creator-viewport canvas') || document.querySelector('.creator-viewport')),
    sketch: r(document.querySelector('.creator-sketch')),
    sketchPixels: (() => { const c = document.querySelector('.creator-sketch'); return c ? c.width : null; })(),
    fileBrowser: fb && fb.offsetParent !== null ? r(fb) : null,
    horizontalScroll: scrollers,
    windowWidth: window.innerWidth,
  };
}
"""


def boxes(page: Any) -> dict:
    return page.evaluate(_JS_BOXES)


def assert_inside(inner: dict, outer: dict, what: str) -> None:
    assert inner is not None, f"{what} is not on the page"
    assert inner["left"] >= outer["left"] - TOL and inner["right"] <= outer["right"] + TOL, (
        f"{what} [{inner['left']:.0f}, {inner['right']:.0f}] sticks out of the output area "
        f"[{outer['left']:.0f}, {outer['right']:.0f}]")


def open_file_browser(page: Any) -> None:
    page.evaluate("""() => {
        const app = window.jupyterapp;
        app.commands.execute('filebrowser:activate');
        if (app.shell.leftCollapsed) app.commands.execute('application:toggle-left-area');
    }""")
    wait_visible(page, ".jp-FileBrowser", timeout=20)


@pytest.fixture(scope="module")
def lab_run(browser: Any, lab_server: Any) -> Iterator[NotebookRun]:
    with notebook_session(browser, lab_server, APP_NOTEBOOK, width=1400, height=900) as run:
        open_file_browser(run.page)
        yield run


@pytest.mark.parametrize("width", [1400, 1024])
def test_app_fits_its_cell_with_the_file_browser_open(lab_run: NotebookRun, width: int,
                                                      screenshot_dir: Path) -> None:
    page = lab_run.page
    page.set_viewport_size({"width": width, "height": 900})
    page.wait_for_timeout(600)   # lumino relayout
    on_screen(page, ".creator-app").scroll_into_view_if_needed()
    b = wait_until(lambda: (lambda x: x if x and x["fileBrowser"] and x["viewport"] else None)(boxes(page)),
                   20, 0.2, "the app, its viewport and the file browser")
    page.screenshot(path=str(screenshot_dir / f"lab-{width}.png"))
    print(f"\n{width} px: {b}")
    assert b["windowWidth"] == width
    assert b["fileBrowser"]["width"] > 150, "the file browser is not open"
    assert_inside(b["viewport"], b["output"], "the 3-D view's canvas")
    assert_inside(b["sketch"], b["output"], "the drawing canvas")
    assert_inside(b["app"], b["output"], "the app")
    assert not b["horizontalScroll"], f"horizontal scrolling in {b['horizontalScroll']}"
    lab_run.errors.check()


def test_stroke_on_a_scaled_canvas_lands_where_it_is_drawn(lab_run: NotebookRun) -> None:
    page = lab_run.page
    page.set_viewport_size({"width": 1024, "height": 900})
    page.wait_for_timeout(600)
    on_screen(page, ".creator-sketch").scroll_into_view_if_needed()
    b = boxes(page)
    scale = b["sketchPixels"] / b["sketch"]["width"]      # canvas pixels per page pixel
    lab_run.kernel.run("app.scene.clear_strokes()")
    css = [(80 + 40 * np.cos(t), 90 + 40 * np.sin(t)) for t in np.linspace(0, 2 * np.pi, 40)]
    draw_stroke(page, ".creator-sketch", css)
    wait_until(lambda: lab_run.kernel.eval("len(app.scene.strokes)") == 1, 30, 0.2, "the stroke in the kernel")
    first = np.asarray(lab_run.kernel.eval("app.scene.strokes[0].points[0].tolist()"))
    assert np.abs(first - np.asarray(css[0]) * scale).max() <= 2.5, (first, css[0], scale)


# --------------------------------------------------------------------------- Voila


def test_app_fits_voila_at_1024(browser: Any, voila: Any, screenshot_dir: Path) -> None:
    context, page, errors = new_page(browser, width=1024, height=900)
    try:
        page.goto(voila.url, timeout=120_000)
        wait_visible(page, ".creator-viewport canvas", timeout=120)
        time.sleep(1.0)
        page.screenshot(path=str(screenshot_dir / "voila-1024.png"), full_page=True)
        b = boxes(page)
        print(f"\nvoila 1024 px: {b}")
        page_box = {"left": 0, "right": b["windowWidth"]}
        assert_inside(b["viewport"], page_box, "the 3-D view's canvas")
        assert_inside(b["sketch"], page_box, "the drawing canvas")
        assert page.evaluate("document.documentElement.scrollWidth <= window.innerWidth + 1"), \
            "the Voila page scrolls sideways"
    finally:
        with contextlib.suppress(Exception):
            context.close()
