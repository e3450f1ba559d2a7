"""In JupyterLab: the canvas' part control starts a part drawn over the body, the canvas outlines it, and
Make 3D gives the part its own surface (Monster Mash's layers)."""
from __future__ import annotations


import pytest

from .app_page import fresh_app, kernel_wait
from .conftest import (
    NotebookRun,
    changed_fraction,
    draw_stroke,
    on_screen,
    screenshot,
    shape_points,
    wait_until,
)

pytestmark = pytest.mark.e2e

@pytest.fixture(scope="module")
def app_run(shared_app: NotebookRun) -> NotebookRun:
    """The session's app page (conftest.shared_app) as the notebook left it."""
    return fresh_app(shared_app, scroll_to=".creator-sketch")


def test_a_part_drawn_in_front_is_outlined_and_made_its_own_surface(app_run: NotebookRun, screenshot_dir) -> None:
    page = app_run.page
    on_screen(page, ".creator-clear").click()
    kernel_wait(app_run, "len(app.scene.strokes) == 0", 30)
    box = on_screen(page, ".creator-sketch").bounding_box()
    w, h = box["width"], box["height"]
    draw_stroke(page, ".creator-sketch", shape_points(w * 0.5, h * 0.5, 0.3 * min(w, h), 60))
    kernel_wait(app_run, "len(app.scene.strokes) == 1", 30)
    before = screenshot(page, ".creator-sketch", screenshot_dir / "parts-before.png")
    page.locator(".creator-part button", has_text="New part: in front").click()
    kernel_wait(app_run, "app.scene.part == 1 and app.scene.part_side == 'front'", 30)
    draw_stroke(page, ".creator-sketch", shape_points(w * 0.5 + 0.3 * min(w, h), h * 0.5, 0.08 * min(w, h), 40))
    kernel_wait(app_run, "len(app.scene.strokes) == 2", 30)
    assert app_run.kernel.eval("(app.scene.strokes[1].part, app.scene.strokes[1].side)") == [1, "front"] or \
        app_run.kernel.eval("(app.scene.strokes[1].part, app.scene.strokes[1].side)") == (1, "front")
    wait_until(lambda: changed_fraction(before, screenshot(page, ".creator-sketch", screenshot_dir / "parts.png"))
               > 0.002, 20, 0.3, "the canvas to show the part and its outline")
    on_screen(page, ".creator-make3d").click()
    kernel_wait(app_run, "len(app.scene.models) == 1 and app.scene.models[0].parts is not None", 120)
    assert app_run.kernel.eval("sorted(set(app.scene.models[0].parts.tolist()))") == [0, 1]
    assert "part 1" in app_run.kernel.eval("app.sketch.part_label.value")
