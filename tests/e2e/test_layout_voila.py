"""End-to-end: the classroom app in Voila at 1024 x 768, driven by real mouse events, and its layout in JupyterLab.

In Voila (served as `make voila` serves it: classroom/voila.json, the creator template), a
person clears the example, draws an outline with the mouse, presses *Make 3D*, opens *Rig*,
clicks the nine template joints on the model, presses *Rig*, opens *Animate*, presses
*Make it move* and *play*: the model moves in the 3-D view. All along, the 3-D view and the
timeline stay inside the 1024 x 768 window, beside the tools, and no button, label, menu or
tab title is cut off (an element whose text is wider than its box: scrollWidth > clientWidth).
The same layout checks run in JupyterLab at 1024 px. The page's requests are checked by the
harness (conftest.no_bad_requests): none fails, none leaves 127.0.0.1.
"""
from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from .app_page import (APP_NOTEBOOK, HEIGHT, NDC, VIEW, WIDTH, check_layout, no_kernel_tracebacks, page_kernel,
                       page_xy)
from .conftest import (
    NotebookRun,
    changed_fraction,
    draw_stroke,
    new_page,
    notebook_session,
    on_screen,
    screenshot,
    wait_until,
    wait_visible,
)
from .voila_server import VoilaServer

pytestmark = pytest.mark.e2e


#: Where a person clicks the nine template joints on a drawn oval figure: fractions of the model's
#: half-size from its centre (x to the character's left, y up), away from the thin rim so that the
#: click lands on the model.
CLICKS = {
    "head": (0.0, 0.7), "neck": (0.0, 0.35), "pelvis": (0.0, -0.35),
    "left_shoulder": (0.35, 0.2), "right_shoulder": (-0.35, 0.2),
    "left_hand": (0.6, -0.1), "right_hand": (-0.6, -0.1),
    "left_foot": (0.3, -0.7), "right_foot": (-0.3, -0.7),
}

#: Kernel code: the normalised device coordinates (in the 3-D view) of a template joint's click.
PROJECT = NDC + f"""
_CLICKS = {CLICKS!r}

def _click_ndc(name):
    V = app.scene.models[0].V
    c, h = (V.max(0) + V.min(0)) / 2, (V.max(0) - V.min(0)) / 2
    fx, fy = _CLICKS[name]
    return _ndc([c[0] + fx * h[0], c[1] + fy * h[1], V[:, 2].max()])
"""

JOINTS = tuple(CLICKS)


def test_the_classroom_flow_in_voila_at_1024(browser: Any, voila: VoilaServer, screenshot_dir: Path) -> None:
    context, page, errors = new_page(browser, width=WIDTH, height=HEIGHT)
    kernel = None
    try:
        page.goto(voila.url, timeout=300_000)
        wait_visible(page, VIEW, timeout=300)
        wait_visible(page, ".creator-sketch", timeout=60)
        kernel = page_kernel(page, voila)
        kernel.run(PROJECT)
        page.wait_for_timeout(1000)
        check_layout(page, shots=screenshot_dir, where="voila, at start")

        # clear the example and draw a figure with the mouse (the canvas is scaled to its pane)
        on_screen(page, "button", has_text="Clear drawing").click()
        wait_until(lambda: kernel.eval("len(app.scene.strokes)") == 0, 30, 0.2, "the cleared drawing")
        box = on_screen(page, ".creator-sketch").bounding_box()
        scale = box["width"] / kernel.eval("app.scene.canvas_width")
        t = np.linspace(0, 2 * np.pi, 90)
        pts = np.column_stack([300 + 110 * np.cos(t), 230 + 150 * np.sin(t)]) * scale
        draw_stroke(page, ".creator-sketch", [tuple(p) for p in pts])
        wait_until(lambda: kernel.eval("len(app.scene.strokes)") == 1, 30, 0.2, "the drawn stroke in the kernel")

        # Make 3D: the status line says so, whole, and the view is still beside the tools
        on_screen(page, "button", has_text="Make 3D").click()
        wait_until(lambda: "Made a model" in (on_screen(page, ".creator-status").text_content() or ""),
                   180, 0.5, "Make 3D's status line")
        page.wait_for_timeout(800)
        check_layout(page, shots=screenshot_dir, where="voila, after Make 3D")

        # Rig: the tab is built when opened; nine clicks on the model place the template's joints
        on_screen(page, ".lm-TabBar-tab", has_text="Rig").click()
        wait_visible(page, ".creator-rig-panel", timeout=60)
        wait_until(lambda: kernel.eval("app.rig_panel.next_joint") == "head", 30, 0.2, "the template to wait for the head")
        check_layout(page, shots=screenshot_dir, where="voila, Rig tab")
        mode = page.locator(".creator-viewport-mode >> visible=true")
        if mode.count():
            mode.get_by_text("edit", exact=True).click()
        for k, name in enumerate(JOINTS):
            view = on_screen(page, VIEW).bounding_box()
            x, y = page_xy(view, kernel.eval(f"_click_ndc({name!r})"))
            page.mouse.click(x, y)
            wait_until(lambda: kernel.eval("len(app.rig_panel.placed)") >= k + 1, 90, 0.2, f"the {name} joint")
        on_screen(page, ".creator-rig").click()
        wait_until(lambda: kernel.eval("app.scene.models[0].skeleton is not None and app.scene.models[0].W is not None"),
                   240, 0.5, "the rig (bone heat weights)")

        # Animate: its tab, Make it move (an end copy), then play on the timeline
        on_screen(page, ".lm-TabBar-tab", has_text="Animate").click()
        wait_visible(page, ".creator-animate-panel", timeout=60)
        on_screen(page, ".creator-animate-panel button", has_text="Make it move").click()
        wait_until(lambda: kernel.eval("app.animate_panel.clip is not None"), 60, 0.2, "the two-endpoint clip")
        page.wait_for_timeout(1000)
        check_layout(page, shots=screenshot_dir, where="voila, after Make it move")
        on_screen(page, ".creator-timeline-play").click()
        wait_until(lambda: kernel.eval("app.scene.playing"), 30, 0.2, "the scene to play")
        page.wait_for_timeout(500)
        a = screenshot(page, VIEW)
        page.wait_for_timeout(700)
        b = screenshot(page, VIEW, screenshot_dir / "voila-1024-playing.png")
        moved = changed_fraction(a, b)
        print(f"playing: {moved:.1%} of the view changed in 0.7 s")
        assert moved > 0.002, "the model does not move in the 3-D view while playing"
        check_layout(page, shots=screenshot_dir, where="voila, playing")
        page.screenshot(path=str(screenshot_dir / "voila-1024x768.png"))
        errors.check()
        no_kernel_tracebacks(kernel)
        assert not page.locator("#creator-watchdog >> visible=true").count(), "the page says the app did not start"
    finally:
        if kernel is not None:
            kernel.close()
        with contextlib.suppress(Exception):
            context.close()


# --------------------------------------------------------------------------- JupyterLab


@pytest.fixture(scope="module")
def lab_app(browser: Any, lab_server: Any) -> Iterator[NotebookRun]:
    with notebook_session(browser, lab_server, APP_NOTEBOOK, width=WIDTH, height=HEIGHT) as run:
        yield run


def test_the_layout_holds_in_jupyterlab_at_1024(lab_app: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = lab_app.page, lab_app.kernel
    page.evaluate("""() => { const r = document.querySelector('.creator-right');
                             r.scrollIntoView({block: 'start'}); }""")
    page.wait_for_timeout(600)
    check_layout(page, shots=screenshot_dir, where="lab, at start")
    kernel.run("app.make_3d()")
    page.wait_for_timeout(800)
    check_layout(page, shots=screenshot_dir, where="lab, after Make 3D")
    for title in ("From photo", "Open mesh", "Rig", "Animate", "In a photo", "Sketch"):
        y0 = page.evaluate("() => document.querySelector('.creator-right').getBoundingClientRect().top")
        on_screen(page, ".creator-app .lm-TabBar-tab", has_text=title).click()
        wait_until(lambda: kernel.eval(f"app.tab_titles[app.inputs.selected_index] == {title!r}"
                                       " and app.selected_panel is not None"),
                   60, 0.2, f"the {title} tab")
        page.wait_for_timeout(800)
        y1 = page.evaluate("() => document.querySelector('.creator-right').getBoundingClientRect().top")
        assert abs(y1 - y0) < 2, f"the notebook scrolled when the {title} tab opened ({y0:.0f} -> {y1:.0f} px)"
        # a tab's own wide views (the photo, the mesh) may scroll inside the tab; the right column holds still
        check_layout(page, f"lab, {title} tab", shots=screenshot_dir)
    # Open (a saved scene replaces everything the views show): the notebook holds still
    y0 = page.evaluate("() => document.querySelector('.creator-right').getBoundingClientRect().top")
    kernel.run("import tempfile as _tf, os as _os\n"
               "_p = _os.path.join(_tf.mkdtemp(), 'class.creator.zip')\n"
               "assert app.save_scene(_p), app.status\n"
               "assert app.open_scene(_p), app.status")
    page.wait_for_timeout(1500)
    y1 = page.evaluate("() => document.querySelector('.creator-right').getBoundingClientRect().top")
    assert abs(y1 - y0) < 2, f"the notebook scrolled when a scene was opened ({y0:.0f} -> {y1:.0f} px)"
    check_layout(page, "lab, after Open", shots=screenshot_dir)
    page.screenshot(path=str(screenshot_dir / "lab-1024x768.png"))
    lab_app.errors.check()
