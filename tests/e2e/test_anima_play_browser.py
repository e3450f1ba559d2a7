"""End-to-end: a prompt animation made in the app's Open mesh tab plays with *play* in the browser.

What only a browser proves: the solved ANIMA frames reach three.js as morph targets
on the shown mesh and an AnimationMixer plays them at display rate (the viewport's
pixels change between screenshots while a kernel cell sleeps), the timeline's time
label advances while it plays (the ipywidgets Play ticker runs in the page), and after
*pause* the handle markers sit on the frame shown.
"""
from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pytest

from .app_page import fresh_person, no_kernel_tracebacks
from .conftest import NotebookRun, changed_fraction, on_screen, screenshot, wait_until

pytestmark = pytest.mark.e2e

PLAY_SETUP = """
from creator_nb.model.deform_clip import DeformClip as _DC
"""

_TIME = re.compile(r"([0-9.]+) s / ([0-9.]+) s")


@pytest.fixture(scope="module")
def play_run(anima_page: NotebookRun) -> NotebookRun:
    """The session's ANIMA page (conftest.anima_page) with a fresh person in."""
    anima_page.kernel.run(PLAY_SETUP)
    return fresh_person(anima_page, scroll_to=".creator-anima textarea")


def _label_time(page) -> float:
    text = on_screen(page, ".creator-timeline-time").inner_text()
    m = _TIME.search(text)
    assert m, f"unexpected time label {text!r}"
    return float(m.group(1))


def test_a_prompt_animation_plays_in_the_browser(play_run: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = play_run.page, play_run.kernel
    canvas = ".creator-viewport canvas"
    # the person types a prompt and presses Act it out (offline planner)
    on_screen(page, ".creator-anima textarea").fill("nod the head and wave the right hand")
    on_screen(page, ".creator-anima button", has_text="Act it out").click()
    wait_until(lambda: kernel.eval("any(isinstance(c, _DC) for c in app.scene.clips)"), 120, 0.3,
               "the prompt's frames to be solved into a clip")
    status = kernel.eval("_panel.status_text")
    assert "plan:" in status and "frames" in status, status
    assert kernel.eval("isinstance(app.timeline.clip, _DC)")
    on_screen(page, ".creator-timeline-play").scroll_into_view_if_needed()
    page.wait_for_timeout(800)
    rest = screenshot(page, canvas, screenshot_dir / "anima-play-rest.png")
    assert rest.reshape(-1, 3).std(axis=0).max() > 5, "the viewport is blank"
    assert _label_time(page) == 0.0

    on_screen(page, ".creator-timeline-play").click()
    wait_until(lambda: kernel.eval("app.scene.playing and len(app.timeline._actions) == 1"), 20, 0.1,
               "the timeline to play")
    assert "in the browser" in kernel.eval("app.timeline.status.value")
    wait_until(lambda: _label_time(page) > 0.0, 20, 0.1, "the time label to advance")
    # a cell sleeps: whatever moves now moves without the kernel
    kernel.kc.execute("import time as _t; _t.sleep(5)", silent=True, store_history=False)
    t0 = time.monotonic()
    shots, stamps = [], []
    while len(shots) < 4 and time.monotonic() - t0 < 30:     # bounded; a screenshot can take a while
        shots.append(screenshot(page, canvas))
        stamps.append(time.monotonic() - t0)
        page.wait_for_timeout(500)
    kernel.eval("1", timeout=30)
    diffs = [changed_fraction(a, b) for a, b in zip(shots, shots[1:])]
    print(f"\n{len(shots)} screenshots at {np.round(stamps, 2).tolist()} s while playing: "
          f"changed {np.round(diffs, 4).tolist()}")
    screenshot(page, canvas, screenshot_dir / "anima-play-playing.png")
    assert sum(d > 0.001 for d in diffs) >= max(1, len(diffs) // 2), "the mesh did not move between shots"
    # the label moves once the kernel is free again (it follows the page's ticker)
    first = _label_time(page)
    wait_until(lambda: _label_time(page) != first, 10, 0.1, "the time label to move while playing")
    ticks = kernel.eval("app.timeline.ticks")
    assert ticks >= 3, f"only {ticks} ticks reached the kernel"

    # pause: the time stays where the browser was, the markers sit on the frame shown
    on_screen(page, ".creator-timeline-play").click()
    wait_until(lambda: not kernel.eval("app.scene.playing"), 20, 0.1, "the pause")
    # (the page's slider snaps the paused time to its frame step and may echo it back once)
    wait_until(lambda: abs(_label_time(page) - kernel.eval("app.scene.current_time")) < 0.006, 10, 0.2,
               "the label to show the paused time")
    t = kernel.eval("app.scene.current_time")
    assert 0.0 < t <= 2.0 + 1e-9
    off = kernel.eval(
        "float(max(_np.linalg.norm(_np.asarray(_panel.drag.handles[l].position) - _panel._to_world("
        "app.timeline.clip.vertices_at(app.scene.current_time)[_m.handles.vertices(l)].mean(0))) "
        "for l in _m.handles.labels))".replace("_np", "__import__('numpy')"))
    assert off < 1e-6, f"a marker is {off:.3g} from its handle in the shown frame"
    paused = screenshot(page, canvas, screenshot_dir / "anima-play-paused.png")
    page.wait_for_timeout(700)
    again = screenshot(page, canvas)
    assert changed_fraction(paused, again) < 0.002, "the mesh still moves after pause"
    play_run.errors.check()
    no_kernel_tracebacks(kernel)
