"""End-to-end: the static renderer draws the model as the live viewport (three.js) does.

The app notebook makes the bear 3D; the browser's WebGL viewport (default camera) is
screenshotted and compared with :func:`creator_nb.pictures.render.render_models` of the same scene
at the same size, rendered in the kernel: the silhouettes agree and the colours are close.
(three.js lights Lambert materials per vertex and antialiases by multisampling; the renderer
lights per pixel and supersamples, so pixels differ slightly, most along the outline.)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy.ndimage import binary_dilation, binary_erosion

from .app_page import VIEW, fresh_app
from .conftest import NotebookRun, on_screen, wait_until

pytestmark = pytest.mark.e2e

BACKGROUND = np.array([246, 245, 239])


@pytest.fixture(scope="module")
def app_run(shared_app: NotebookRun) -> NotebookRun:
    """The session's app page (conftest.shared_app) as the notebook left it: the bear made 3D."""
    run = fresh_app(shared_app)
    wait_until(lambda: run.kernel.eval("len(app.scene.models) == 1"), 60, 0.2, "the notebook's model")
    return run


@pytest.mark.parametrize("shading", ["lambert", "toon"])
def test_static_render_matches_the_webgl_viewport(app_run: NotebookRun, screenshot_dir: Path, shading: str) -> None:
    page = app_run.page
    app_run.kernel.run(f"app.viewport.toon.value = {shading == 'toon'}")
    on_screen(page, VIEW).scroll_into_view_if_needed()
    page.wait_for_timeout(1500)      # let three.js draw the textured model
    # the canvas's own pixels (an element screenshot may take in a row of its neighbour at a fractional offset)
    size = page.evaluate("() => { const c = document.querySelector('.creator-viewport canvas');"
                         " const b = c.getBoundingClientRect(); return [b.x, b.y, c.clientWidth, c.clientHeight]; }")
    x, y, cw, ch = size
    png = screenshot_dir / f"viewport-live-{shading}.png"
    page.screenshot(path=str(png), clip={"x": round(x), "y": round(y), "width": cw, "height": ch})
    live = np.asarray(Image.open(png).convert("RGB"))
    h, w = live.shape[:2]
    out = screenshot_dir / f"viewport-static-{shading}.png"
    app_run.kernel.run(
        "from PIL import Image as _I\n"
        "from creator_nb.pictures.render import render_models as _r\n"
        f"_I.fromarray(_r(app.scene, width={w}, height={h}, supersample=3, shading={shading!r})).save({str(out)!r})\n")
    static = np.asarray(Image.open(out).convert("RGB"))
    assert static.shape == live.shape
    alpha = screenshot_dir / f"viewport-static-{shading}-alpha.png"
    app_run.kernel.run(
        f"_I.fromarray(_r(app.scene, width={w}, height={h}, supersample=1, background=None)).save({str(alpha)!r})\n")
    model_static = np.asarray(Image.open(alpha))[..., 3] == 255
    model_live = np.abs(live.astype(int) - BACKGROUND).max(-1) > 12
    assert model_live.sum() > 0.15 * h * w, "the viewport shows no model"
    interior = binary_erosion(model_static, iterations=3)
    diff = np.abs(live.astype(int) - static.astype(int))[interior]
    iou = (model_live & model_static).sum() / (model_live | model_static).sum()
    print(f"\n{shading}: silhouette IoU {iou:.4f}; colour difference inside the model: mean {diff.mean():.2f}, "
          f"95th percentile {np.percentile(diff, 95):.1f} (0-255)")
    Image.fromarray(np.clip(np.abs(live.astype(int) - static.astype(int)) * 4, 0, 255).astype(np.uint8)).save(
        screenshot_dir / f"viewport-difference-x4-{shading}.png")
    assert diff.mean() < 2.0
    assert np.percentile(diff, 95) < 8
    if shading == "lambert":   # (toon's near-white belly is too close to the background to threshold)
        assert iou > 0.98
        outline = binary_dilation(model_static, iterations=2) & ~binary_erosion(model_static, iterations=2)
        stray = (model_live ^ model_static) & ~outline
        assert stray.sum() <= 0.001 * model_static.sum(), f"{stray.sum()} pixels differ away from the outline"
