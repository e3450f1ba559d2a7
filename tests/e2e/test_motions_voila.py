"""End-to-end: a motion flow of the classroom app in Voila at 1024 x 768, with real mouse events.

A rigged figure (put in by the kernel, as a finished rig would leave it), the *Animate* tab opened
by its tab title, a move chosen in the moves menu and *Add move* pressed (MagicToon's and
AnimatedDrawings' motions), the clip picked in the timeline's clip menu and *play* pressed: the
figure moves in the 3-D view while everything stays inside the window and no text is cut off.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from .app_page import HEIGHT, VIEW, WIDTH, check_layout, page_kernel
from .conftest import changed_fraction, new_page, on_screen, screenshot, wait_until, wait_visible
from .test_motions import FIGURE

pytestmark = pytest.mark.e2e


def test_add_move_and_play_in_voila_at_1024(browser: Any, voila: Any, screenshot_dir: Path) -> None:
    context, page, errors = new_page(browser, width=WIDTH, height=HEIGHT)
    try:
        page.goto(voila.url, timeout=300_000)
        wait_visible(page, VIEW, timeout=300)
        kernel = page_kernel(page, voila)
        kernel.run(FIGURE)
        wait_until(lambda: kernel.eval("type(app.viewport.mesh_of(_m)).__name__ == 'SkinnedMesh'"), 60, 0.3,
                   "the rigged figure in the 3-D view")
        on_screen(page, ".lm-TabBar-tab", has_text="Animate").click()      # the tab, by a person's click
        panel = wait_visible(page, ".creator-motion-panel", timeout=60)
        panel.locator("select").first.select_option(label="jump")
        on_screen(page, ".creator-add-move").click()
        wait_until(lambda: kernel.eval("len(app.scene.clips) == 1 and app.timeline.clip.name == 'figure jump'"),
                   30, 0.2, "the jump clip")
        on_screen(page, ".creator-timeline select").select_option(index=0)
        wait_until(lambda: kernel.eval("app.scene.clip_index == 0"), 20, 0.2, "the clip menu's pick")
        page.wait_for_timeout(500)
        check_layout(page, shots=screenshot_dir, where="voila, motion added")
        on_screen(page, ".creator-timeline-play").click()
        wait_until(lambda: kernel.eval("app.timeline.playing"), 30, 0.2, "playing")
        a = screenshot(page, VIEW)
        page.wait_for_timeout(600)
        b = screenshot(page, VIEW, screenshot_dir / "voila-motion-playing.png")
        assert changed_fraction(a, b) > 0.002, "the jump does not move in the 3-D view"
        check_layout(page, shots=screenshot_dir, where="voila, motion playing")
        on_screen(page, ".creator-timeline-play").click()
        wait_until(lambda: not kernel.eval("app.timeline.playing"), 20, 0.2, "paused")
        errors.check()
    finally:
        context.close()
