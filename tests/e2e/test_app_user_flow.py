"""End-to-end: what a user of the app meets beyond the happy path, in headless Chromium.

What only a browser proves: a model without a texture (a loaded mesh) is drawn by
WebGL in the plain colour, not left out; Export GLB's download link hands the browser
the file; the "In a photo" tab's buttons show their whole labels in the app's pane.
One notebook run serves the module (conftest.shared_app, shared with other modules).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from .app_page import VIEW, fresh_app, open_tab
from .conftest import NotebookRun, on_screen, screenshot, wait_until, wait_visible

pytestmark = pytest.mark.e2e


@pytest.fixture(scope="module")
def app_run(shared_app: NotebookRun) -> NotebookRun:
    """The session's app page (conftest.shared_app) as the notebook left it."""
    return fresh_app(shared_app)


def _hex(color: str) -> np.ndarray:
    return np.array([int(color[i:i + 2], 16) for i in (1, 3, 5)], float)


def test_a_model_without_texture_is_drawn_plain(app_run: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = app_run.page, app_run.kernel
    kernel.run("from creator_nb import Model as _Model\n"
               "_made = app.scene.models[0]\n"
               "app.scene.set_models([_Model(V=_made.V, F=_made.F, name='loaded mesh')])")
    wait_until(lambda: kernel.eval("app.viewport.mesh_of(app.scene.models[0]).material.map is None"),
               30, 0.2, "the plain material")
    from creator_nb.pictures.view_setup import BACKGROUND, PLAIN_COLOR
    bg, plain = _hex(BACKGROUND), _hex(PLAIN_COLOR)

    def drawn():
        img = screenshot(page, VIEW, screenshot_dir / "plain-model.png").astype(float)
        model = np.abs(img - bg).max(axis=2) > 24
        if model.mean() < 0.1:
            return None
        px = img[model]
        return model.mean(), float(np.mean(np.ptp(px, axis=1) < 16)), px.mean(axis=0)

    covered, grey, mean = wait_until(drawn, 30, 0.5, "the untextured model to be drawn")
    print(f"\nplain model covers {covered:.0%} of the view, {grey:.0%} of it grey, mean {mean.round()}")
    assert grey > 0.9, "an untextured model should be drawn in the plain (grey) colour"
    assert np.all(mean < plain + 40), "the plain model is lit, not blank white"
    app_run.errors.check()


def test_export_glb_downloads_the_file(app_run: NotebookRun, tmp_path: Path) -> None:
    import pygltflib

    page, kernel = app_run.page, app_run.kernel
    kernel.run("app.make_3d()")
    on_screen(page, ".creator-export").click()
    wait_visible(page, ".creator-download", timeout=30)
    with page.expect_download(timeout=30_000) as dl:
        on_screen(page, ".creator-download").click()
    out = tmp_path / dl.value.suggested_filename
    dl.value.save_as(out)
    assert out.suffix == ".glb"
    gltf = pygltflib.GLTF2().load(str(out))
    assert len(gltf.meshes) == 1
    assert out.read_bytes() == Path(kernel.eval("str(__import__('pathlib').Path('my_sketch.glb').resolve())")).read_bytes()


def test_the_photo_tab_shows_whole_button_labels(app_run: NotebookRun, screenshot_dir: Path) -> None:
    page = app_run.page
    open_tab(page, "In a photo")
    wait_visible(page, ".creator-ar-view canvas", timeout=30)
    page.wait_for_timeout(500)
    on_screen(page, ".creator-app").screenshot(path=str(screenshot_dir / "photo-tab.png"))
    cut = page.evaluate("""() => {
        const tab = document.querySelector('.creator-ar-view').closest('.widget-vbox');
        return Array.from(tab.querySelectorAll('button'))
            .filter(b => b.offsetParent !== null && b.scrollWidth > b.clientWidth + 1)
            .map(b => b.textContent.trim());
    }""")
    assert cut == [], f"buttons with cut labels: {cut}"
