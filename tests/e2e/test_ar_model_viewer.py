"""End-to-end: the exported model-viewer page, served from 127.0.0.1, in headless Chromium.

What only a browser proves: the page works offline with the bundle the export copied beside it
(every request outside the local server is refused and none is made), model-viewer loads the AR
GLB and draws the placed models (red pixels in the page), and the ``walk`` animation of the GLB
plays: its time advances, and at two times the walking model is drawn in two places while the
others stay put. Chromium's software WebGL (SwiftShader) provides the WebGL2 that model-viewer's
three.js needs.
"""
from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from .conftest import new_page, screenshot, wait_until
from .http_folder import serve_folder
from .test_ar_browser import red_mask

from tests.widgets.ar.test_view import make_scene  # noqa: E402

from creator_nb.pipelines.ar.walk import walk_clip  # noqa: E402
from creator_nb.pipelines.ar.export import (  # noqa: E402
    WALK_ANIMATION,
    export_model_viewer,
    find_model_viewer_js,
)

pytestmark = pytest.mark.e2e

STATE = """() => { const m = document.querySelector('model-viewer');
  return m && {defined: customElements.get('model-viewer') !== undefined, loaded: m.loaded,
               visible: m.modelIsVisible, animations: m.availableAnimations, paused: m.paused,
               time: m.currentTime, posterShown: !!m.shadowRoot.querySelector('.slot.poster.show')}; }"""


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    if find_model_viewer_js() is None:
        pytest.fail("the npm package @google/model-viewer is missing: run `make install` (npm ci)")
    sc = make_scene()
    tex = np.zeros((4, 4, 4), np.uint8)
    tex[...] = (230, 20, 20, 255)
    sc.models[0].texture = tex
    for u in (100, 160, 220):
        sc.ar.click((u, 200), 0, sc.models[0].V, copy=True)
    walks = {0: walk_clip(sc.ar, [(80, 215), (140, 205), (200, 215)], duration=2.5)}
    folder = tmp_path_factory.mktemp("model-viewer-site")
    export_model_viewer(sc.ar, sc.models, folder, walks=walks)
    return folder


@pytest.fixture(scope="module")
def mv_page(browser: Any, site: Path) -> Iterator[tuple[Any, Any, list, list]]:
    with serve_folder(site) as (base, failed):
        context, page, errors = new_page(browser, width=800, height=600)
        outside = []

        def only_local(route):
            if route.request.url.startswith(base):
                route.continue_()
            else:  # offline: nothing may be fetched from anywhere else
                outside.append(route.request.url)
                route.abort()
        try:
            context.route("**/*", only_local)
            page.goto(base + "index.html", timeout=60_000)
            yield page, errors, failed, outside
        finally:
            with contextlib.suppress(Exception):
                context.close()


def state(page: Any) -> dict:
    return page.evaluate(STATE)


def test_the_page_loads_and_draws_the_models_offline(mv_page, screenshot_dir: Path) -> None:
    page, errors, failed, outside = mv_page
    st = wait_until(lambda: (lambda s: s if s and s["loaded"] and s["visible"] else None)(state(page)),
                    120, 0.5, "model-viewer to load the GLB")
    assert st["defined"], "the bundle beside the page defined <model-viewer>"
    wait_until(lambda: not state(page)["posterShown"], 30, 0.2, "the poster to give way to the model")
    page.evaluate("document.querySelector('model-viewer').pause()")
    img = wait_until(lambda: (lambda im: (im,) if red_mask(im).sum() > 300 else None)(screenshot(page, "model-viewer")),
                     30, 0.5, "the red models drawn by WebGL")[0]
    screenshot(page, "model-viewer", screenshot_dir / "model_viewer.png")
    ys, xs = np.nonzero(red_mask(img))
    assert np.ptp(xs) > 0.3 * img.shape[1], "three copies side by side"
    assert not outside, f"the page fetched from outside: {outside}"
    assert not [f for f in failed if "favicon" not in f[1]], failed
    errors.check()


def test_the_walk_animation_plays(mv_page, screenshot_dir: Path) -> None:
    page, errors, failed, outside = mv_page
    wait_until(lambda: state(page)["loaded"], 120, 0.5, "model-viewer to load the GLB")
    st = state(page)
    assert st["animations"] == [WALK_ANIMATION]
    page.evaluate("document.querySelector('model-viewer').play()")
    t0 = state(page)["time"]
    wait_until(lambda: state(page)["time"] > t0 + 0.2 or state(page)["time"] < t0, 30, 0.1,
               "the walk's time to advance (autoplay, looping)")
    masks = []
    for t in (0.1, 2.4):
        page.evaluate(f"(() => {{ const m = document.querySelector('model-viewer'); m.pause(); m.currentTime = {t}; }})()")
        page.wait_for_timeout(400)
        prev = None

        def settled():  # two equal screenshots in a row: the frame for that time is drawn
            nonlocal prev
            m = red_mask(screenshot(page, "model-viewer"))
            same = prev is not None and (m != prev).sum() == 0
            prev = m
            return (m,) if same else None
        masks.append(wait_until(settled, 30, 0.3, f"the frame at t = {t}")[0])
        screenshot(page, "model-viewer", screenshot_dir / f"model_viewer_walk_{t}.png")
    a, b = masks
    assert abs(int(a.sum()) - int(b.sum())) < 0.5 * a.sum()   # the same models ...
    assert (a != b).sum() > 0.1 * a.sum()                      # ... one of them elsewhere
    assert not outside
    errors.check()


def test_the_page_s_menu_plays_each_clip(browser: Any, tmp_path: Path) -> None:
    """A model with two clips: the GLB holds both, and picking one in the page's menu plays it."""
    from creator_nb.pipelines.animate.clips import two_endpoint_clip
    sc = make_scene()
    tex = np.zeros((4, 4, 4), np.uint8)
    tex[...] = (230, 20, 20, 255)
    sc.models[0].texture = tex
    sc.ar.click((160, 200), 0, sc.models[0].V)
    slide = two_endpoint_clip((0.8, 0, 0), model=sc.models[0], name="slide")
    hop = two_endpoint_clip((0, 0.8, 0), model=sc.models[0], name="hop")
    export_model_viewer(sc.ar, sc.models, tmp_path, clip=slide, more_clips=[slide, hop])
    with serve_folder(tmp_path) as (base, failed):
        context, page, errors = new_page(browser, width=800, height=600)
        try:
            page.goto(base + "index.html", timeout=60_000)
            wait_until(lambda: (state(page) or {}).get("loaded"), 120, 0.5, "model-viewer to load the GLB")
            assert sorted(state(page)["animations"]) == ["hop", "slide"]
            name = "() => document.querySelector('model-viewer').animationName"
            assert page.evaluate(name) == "slide"
            page.select_option("#animation", "hop")        # a real choice in the page's menu
            wait_until(lambda: page.evaluate(name) == "hop" and not state(page)["paused"], 30, 0.2, "hop to play")
            t0 = state(page)["time"]
            wait_until(lambda: state(page)["time"] != t0, 30, 0.1, "hop's time to advance")
            errors.check()
        finally:
            with contextlib.suppress(Exception):
                context.close()
