"""End-to-end: press play on the timeline; the model animates in the browser while the kernel sleeps.

What only a browser proves: the clip reaches three.js as an AnimationMixer on the rig
view's SkinnedMesh, and playing runs at display rate without the kernel (a cell sleeps
while the viewport's pixels keep changing); pausing and scrubbing reach the browser too.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from .app_page import APP_NOTEBOOK, STICK_FIGURE, VIEW, no_kernel_tracebacks
from .conftest import NotebookRun, changed_fraction, notebook_session, screenshot, on_screen, wait_until

pytestmark = pytest.mark.e2e

SETUP = STICK_FIGURE + """
from creator_nb.pipelines.animate.motions import builtin_motion as _bm
_clip = _bm("run", _m.skeleton)
_clip.target = _m.name
app.scene.models = [_m]
app.scene.selection = 0
app.scene.clips = [_clip]
"""


@pytest.fixture(scope="module")
def anim_run(browser: Any, lab_server: Any) -> Iterator[NotebookRun]:
    """The app notebook run in a page, with a rigged figure and a run clip on its timeline."""
    with notebook_session(browser, lab_server, APP_NOTEBOOK, setup=SETUP,
                          ready="type(app.viewport.mesh_of(_m)).__name__ == 'SkinnedMesh'",
                          scroll_to=".creator-timeline-play") as run:
        yield run


def test_play_runs_in_the_browser_while_the_kernel_sleeps(anim_run: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = anim_run.page, anim_run.kernel
    canvas = VIEW
    page.wait_for_timeout(1500)
    rest = screenshot(page, canvas, screenshot_dir / "timeline-rest.png")
    assert rest.reshape(-1, 3).std(axis=0).max() > 5, "the viewport is blank"

    on_screen(page, ".creator-timeline-play").click()
    wait_until(lambda: kernel.eval("app.timeline.playing and len(app.timeline._actions) == 1"), 20, 0.1,
               "the timeline to play")
    page.wait_for_timeout(500)
    # a cell sleeps: the kernel cannot send anything for 4 s
    kernel.kc.execute("import time as _t; _t.sleep(4)", silent=True, store_history=False)
    t0 = time.monotonic()
    shots = []
    while time.monotonic() - t0 < 3.0:
        shots.append(screenshot(page, canvas))
        page.wait_for_timeout(250)
    busy_for = time.monotonic() - t0
    # the kernel was busy throughout: it answers only after the sleep
    kernel.eval("1", timeout=30)
    waited = time.monotonic() - t0
    assert waited > 3.5, f"the kernel answered after {waited:.1f} s: it was not busy"
    diffs = [changed_fraction(a, b) for a, b in zip(shots, shots[1:])]
    moving = sum(d > 0.002 for d in diffs)
    print(f"\n{len(shots)} screenshots in {busy_for:.1f} s while the kernel slept; "
          f"changed fraction between shots: {np.round(diffs, 4).tolist()}")
    assert moving >= len(diffs) // 2, f"the model moved in only {moving} of {len(diffs)} intervals"
    assert max(changed_fraction(rest, s) for s in shots) > 0.005
    screenshot(page, canvas, screenshot_dir / "timeline-playing.png")

    # pause, then scrub: the browser shows the frame the slider asks for
    kernel.run("app.timeline.handle({'type': 'pause'})")
    assert not kernel.eval("app.timeline.playing")
    kernel.run("app.timeline.handle({'type': 'scrub', 'value': 0.0})")
    page.wait_for_timeout(600)
    a = screenshot(page, canvas, screenshot_dir / "timeline-scrub0.png")
    kernel.run("app.timeline.handle({'type': 'scrub', 'value': %f})" % 0.17)
    page.wait_for_timeout(600)
    b = screenshot(page, canvas, screenshot_dir / "timeline-scrub1.png")
    assert changed_fraction(a, b) > 0.002, "scrubbing did not change the drawn pose"
    # (the slider snaps to its frame step in the browser and echoes the frame's time back)
    assert kernel.eval("abs(app.scene.current_time - 0.17) <= 0.5 / app.scene.fps")
    anim_run.errors.check()
    no_kernel_tracebacks(kernel)
