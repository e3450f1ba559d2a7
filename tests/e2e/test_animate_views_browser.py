"""End-to-end: the Animate end copy shows in the 3-D view, marked "end"; two views of one scene play together.

What only a browser proves: the end copy and its label sprite (a texture drawn by the
kernel) are drawn inside the viewport's canvas after pressing Animate; and when the
scene plays, a second view of the same scene plays in the browser too (its own
AnimationMixer) and stops when the other view's timeline pauses.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from .app_page import APP_NOTEBOOK, AR_VIEW, STICK_FIGURE, no_kernel_tracebacks
from .conftest import (
    NotebookRun,
    changed_fraction,
    notebook_session,
    screenshot,
    on_screen,
    wait_until,
    wait_visible,
)

pytestmark = pytest.mark.e2e

FIGURE = STICK_FIGURE + """
from creator_nb.pipelines.animate.motions import builtin_motion as _bm
app.scene.set_models([_m])
"""

SECOND_VIEW = FIGURE + """
import ipywidgets as _W
from creator_nb.widgets.timeline import Timeline as _TL
from creator_nb.widgets.view.viewport import Viewport as _VP
app.scene.add_clip(_bm("run", _m.skeleton), model=_m)
_vp2 = _VP(app.scene, width=300, height=300)
_tl2 = _TL(app.scene, _vp2)
_second = _W.VBox([_vp2, _tl2])
_second.add_class("creator-second-view")
app.children = tuple(app.children) + (_second,)
"""


def _near(img: np.ndarray, rgb, tol: int = 40) -> np.ndarray:
    return np.all(np.abs(img.astype(int) - np.asarray(rgb)) <= tol, axis=2)


@pytest.fixture(scope="module")
def two_views(browser: Any, lab_server: Any) -> Iterator[NotebookRun]:
    with notebook_session(browser, lab_server, APP_NOTEBOOK, setup=SECOND_VIEW,
                          ready="type(_vp2.mesh_of(_m)).__name__ == 'SkinnedMesh'",
                          scroll_to=".creator-second-view") as run:
        wait_visible(run.page, ".creator-second-view canvas", timeout=60)
        yield run


def test_a_second_view_plays_and_pauses_with_the_first(two_views: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = two_views.page, two_views.kernel
    first, second = ".creator-panes .creator-viewport canvas", ".creator-second-view canvas"
    page.wait_for_timeout(1200)
    on_screen(page, ".creator-panes .creator-timeline-play").click()
    wait_until(lambda: kernel.eval("app.scene.playing and len(_tl2._actions) == 1"), 20, 0.1,
               "both timelines to play")
    # the second timeline's button says so too
    button2 = on_screen(page, ".creator-second-view .creator-timeline-play")
    try:
        wait_until(lambda: "pause" in button2.inner_text(), 20, 0.2, "the second play button to show pause")
    finally:
        page.screenshot(path=str(screenshot_dir / "two-views-page.png"), full_page=True)
    playing = _moving(page, [first, second])
    print(f"\nchanging while playing: {playing}")
    assert playing[first] >= 0.5 and playing[second] >= 0.5, f"a view does not play: {playing}"
    screenshot(page, second, screenshot_dir / "second-view-playing.png")
    # pause from the second view: both stop
    on_screen(page, ".creator-second-view .creator-timeline-play").click()
    wait_until(lambda: not kernel.eval("app.scene.playing"), 20, 0.1, "the scene to pause")
    page.wait_for_timeout(800)
    # both come to rest (a frame already on its way may still land in the first interval on a busy machine)
    seen = []
    still = lambda: (seen.append(_moving(page, [first, second], rounds=4)) or  # noqa: E731
                     (seen[-1][first] == 0 and seen[-1][second] == 0))
    try:
        wait_until(still, 15, 0.5, "both views to stand still")
    except TimeoutError:
        raise AssertionError(f"a view still plays: {seen[-1]}") from None
    print(f"changing while paused: {seen}")
    assert not kernel.eval("app.timeline.play_button.value")
    two_views.errors.check()
    no_kernel_tracebacks(kernel)


def test_the_end_copy_is_in_view_and_labelled(two_views: NotebookRun, screenshot_dir: Path) -> None:
    from creator_nb.widgets.animate.panel import END_COLOR

    page, kernel = two_views.page, two_views.kernel
    canvas = ".creator-panes .creator-viewport canvas"
    on_screen(page, ".creator-app .lm-TabBar-tab", has_text="Animate").click()   # its tab is built when opened
    wait_visible(page, ".creator-animate-panel", timeout=60)
    on_screen(page, ".creator-panes .creator-viewport canvas").scroll_into_view_if_needed()
    page.wait_for_timeout(1200)
    before = screenshot(page, canvas, screenshot_dir / "animate-before.png")
    on_screen(page, ".creator-animate-panel button", has_text="Make it move").click()
    wait_until(lambda: kernel.eval("app.animate_panel.clip is not None"), 30, 0.2, "the end copy")
    page.wait_for_timeout(1500)
    after = screenshot(page, canvas, screenshot_dir / "animate-after.png")
    h, w = after.shape[:2]
    label = _near(after, tuple(int(END_COLOR[i:i + 2], 16) for i in (1, 3, 5)))
    ys, xs = np.nonzero(label)
    assert label.sum() > 100, f"the 'end' label is not drawn ({label.sum()} pixels of its colour)"
    # the view was fitted: the model and its copy both show, apart, away from the canvas edges
    bg = np.median(after.reshape(-1, 3), axis=0)
    m = 4                                           # the canvas's own border rows and columns
    drawn = np.any(np.abs(after[m:-m, m:-m].astype(int) - bg) > 30, axis=2)
    cols = np.flatnonzero(drawn.any(axis=0)) + m
    assert cols.min() > 3 * m and cols.max() < w - 3 * m, "something is cut off at the canvas edge"
    model_cols = np.flatnonzero(np.any(np.abs(before.astype(int) - bg) > 30, axis=2).any(axis=0))
    assert xs.mean() > np.median(model_cols), "the label is not to the right, over the copy"
    assert ys.mean() < h / 2, "the label is not above the copy"
    two_views.errors.check()
    no_kernel_tracebacks(kernel)


def _moving(page, selectors, rounds=6):
    """Per selector, the fraction of ``rounds - 1`` intervals in which its canvas changed."""
    shots = {s: [] for s in selectors}
    for _ in range(rounds):
        for s in selectors:
            shots[s].append(screenshot(page, s))
        page.wait_for_timeout(200)
    return {s: float(np.mean([changed_fraction(a, b) > 0.002 for a, b in zip(v, v[1:])]))
            for s, v in shots.items()}

AR_NOTEBOOK = "ar_view.ipynb"
AR_CANVAS = AR_VIEW
AR_SETUP = """
from creator_nb.pipelines.animate.motions import builtin_motion as _bm, stick_figure as _sf
from creator_nb.widgets.timeline import Timeline as _TL
_m = _sf(height=1.6, detail=10, name="figure")
scene.set_models([_m])
scene.ar.placements = []
scene.ar.click((240, 280), 0, _m.V)
scene.ar.update(0, _m.V, scale=2.5 * scene.ar.default_scale(_m.V))
scene.clips = [_bm("run", model=_m)]
_tl = _TL(scene)
"""


@pytest.fixture(scope="module")
def ar_play(browser: Any, lab_server: Any) -> Iterator[NotebookRun]:
    with notebook_session(browser, lab_server, AR_NOTEBOOK, visible=(AR_CANVAS,), setup=AR_SETUP,
                          ready="len(view.instance_meshes()) == 1", scroll_to=AR_CANVAS) as run:
        yield run


def _changed_pixels(a: np.ndarray, b: np.ndarray, tol: int = 24) -> int:
    return int((np.abs(a.astype(int) - b.astype(int)).max(axis=2) > tol).sum())


def test_the_photo_plays_the_clip_while_the_scene_plays(ar_play: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = ar_play.page, ar_play.kernel
    page.wait_for_timeout(1500)
    rest = screenshot(page, AR_CANVAS, screenshot_dir / "ar-play-rest.png")
    kernel.run("_tl.handle({'type': 'play'})")
    wait_until(lambda: kernel.eval("len(view.playing_meshes()) == 1"), 20, 0.2, "the photo to play")
    page.wait_for_timeout(800)
    shots = [screenshot(page, AR_CANVAS) for _ in range(6)]
    screenshot(page, AR_CANVAS, screenshot_dir / "ar-play-playing.png")
    moved = [_changed_pixels(a, b) for a, b in zip(shots, shots[1:])]
    print(f"\nchanged pixels between shots while playing: {moved}")
    assert sum(n > 20 for n in moved) >= 3, f"the placed model does not move: {moved}"
    assert _changed_pixels(rest, shots[-1]) < 0.2 * rest.shape[0] * rest.shape[1], "the photo itself changed"
    kernel.run("_tl.handle({'type': 'pause'})")
    wait_until(lambda: kernel.eval("not view.playing_meshes()"), 20, 0.2, "the photo to pause")
    page.wait_for_timeout(1200)
    still = [screenshot(page, AR_CANVAS) for _ in range(3)]
    assert all(_changed_pixels(a, b) <= 20 for a, b in zip(still, still[1:])), "the model still moves"
    # paused, the photo shows the frame playback got to (the kernel-posed mesh), not the rest pose
    assert kernel.eval("not np.allclose(view.shown_vertices(_m), _m.V, atol=1e-3)")
    ar_play.errors.check()
    no_kernel_tracebacks(kernel)
