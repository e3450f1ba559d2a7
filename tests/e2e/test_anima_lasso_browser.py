"""End-to-end: a lasso drawn with the mouse on the real viewport selects the vertices the user sees.

What only a browser proves: the camera pose the kernel reads after a real orbit is the one
the user sees (pythreejs syncs position, quaternion and target when the orbit ends), the
lasso toggle stops the orbit, ipyevents' pointer positions on the renderer reach the kernel
in the drawing buffer's pixels, the outline is drawn while dragging, and the region
selected is the one drawn around: the visible vertices of one end of a bar, and with
*through* the hidden ones too.
"""
from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from .app_page import APP_NOTEBOOK, VIEW, no_kernel_tracebacks, page_xy
from .conftest import NotebookRun, notebook_session, screenshot, on_screen, wait_until

pytestmark = pytest.mark.e2e

#: Kernel code: a subdivided bar, stored far from the origin and large, opened in the Open mesh tab.
SETUP = """
import os as _os, tempfile as _tf
import numpy as _np, trimesh as _tm
from scipy.spatial import ConvexHull as _Hull
from scipy.spatial.transform import Rotation as _Rot
_b = _tm.creation.box(extents=(2.0, 0.4, 0.4))
for _ in range(3):
    _b = _b.subdivide()
_V0, _F0 = _np.asarray(_b.vertices) * 10.0 + (50.0, 0.0, 0.0), _np.asarray(_b.faces)
_path = _os.path.join(_tf.mkdtemp(), "bar.obj")
with open(_path, "w") as _f:
    _f.write("".join(f"v {x!r} {y!r} {z!r}\\n" for x, y, z in _V0.tolist()))
    _f.write("".join(f"f {a + 1} {b + 1} {c + 1}\\n" for a, b, c in _F0.tolist()))
app.inputs.selected_index = [app.inputs.get_title(i) for i in range(len(app.inputs.children))].index("Open mesh")
_panel = app.anima
_panel.open_mesh(_path)
_m = _panel.model

def _ndc(X):
    # three.js's Vector3.project with the camera as the browser last synced it (quaternion, not lookAt)
    c, r = app.viewport.camera, app.viewport.renderer
    R = _Rot.from_quat(c.quaternion).as_matrix()
    q = (_np.asarray(X, float) - _np.asarray(c.position, float)) @ R
    t = _np.tan(_np.radians(c.fov / 2)) / c.zoom
    return _np.stack([q[:, 0] / (-q[:, 2] * t * r.width / r.height), q[:, 1] / (-q[:, 2] * t)], axis=1)

def _outline(mask, margin=6.0):
    # a lasso in NDC: the convex hull of the masked vertices' projections, grown by `margin` pixels
    r = app.viewport.renderer
    px = (_ndc(_panel._to_world(_m.V[mask])) + 1) / 2 * [r.width, r.height]
    hull = px[_Hull(px).vertices]
    c = hull.mean(0)
    d = hull - c
    hull = hull + margin * d / _np.linalg.norm(d, axis=1, keepdims=True)
    return (hull / [r.width, r.height] * 2 - 1).tolist()

def _seen_from_camera():
    # a box is convex: a vertex is seen when one of its faces turns towards the camera
    X = _panel._to_world(_m.V)
    n = _np.cross(X[_m.F[:, 1]] - X[_m.F[:, 0]], X[_m.F[:, 2]] - X[_m.F[:, 0]])
    eye = _np.asarray(app.viewport.camera.position, float)
    front = _np.einsum("ij,ij->i", n, eye - X[_m.F[:, 0]]) > 1e-9
    seen = _np.zeros(len(X), bool)
    seen[_m.F[front].ravel()] = True
    return seen

_END = _m.V[:, 0] >= 55.0 - 1e-9
"""


@pytest.fixture(scope="module")
def lasso_run(browser: Any, lab_server: Any) -> Iterator[NotebookRun]:
    with notebook_session(browser, lab_server, APP_NOTEBOOK, setup=SETUP, ready="_panel.model is not None",
                          scroll_to=VIEW) as run:
        yield run


def _outline_pixels(shot) -> int:
    """Pixels of the lasso's outline colour in a screenshot."""
    return int((np.abs(shot.astype(int) - [0xD6, 0x33, 0x6C]).max(axis=2) < 40).sum())


def _listening(page, kernel, box) -> None:
    """Hover until the kernel hears the pointer: the lasso's listeners reach the browser after the toggle."""
    start = kernel.eval("_panel.lasso.n_events")
    k = [0]

    def heard() -> bool:
        k[0] += 1
        page.mouse.move(box["x"] + 20 + k[0] % 7, box["y"] + 20)
        return kernel.eval("_panel.lasso.n_events") > start

    wait_until(heard, 20, 0.2, "the lasso's pointer events to reach the kernel")


def _draw(page, box, outline, screenshot_at=None):
    """Press, move around the outline (and back to its start), release; a screenshot mid-way."""
    pts = [page_xy(box, p) for p in outline]
    page.mouse.move(*pts[0])
    page.mouse.down()
    shot = None
    for i, p in enumerate(pts[1:] + pts[:1], start=1):
        page.mouse.move(*p, steps=4)
        page.wait_for_timeout(40)
        if screenshot_at is not None and i == len(pts) - 1:
            def drawn() -> bool:                 # the outline goes to the kernel and back
                nonlocal shot
                shot = screenshot(page, ".creator-viewport canvas", screenshot_at)
                return _outline_pixels(shot) > 50

            try:
                wait_until(drawn, 20, 0.3, "the outline to be drawn")
            except TimeoutError:
                pass                             # the caller reports what the screenshot shows
    page.mouse.up()
    return shot


def test_lasso_after_an_orbit_selects_the_visible_end(lasso_run: NotebookRun, screenshot_dir) -> None:
    page, kernel = lasso_run.page, lasso_run.kernel
    canvas = ".creator-viewport canvas"
    page.wait_for_timeout(1500)
    box = on_screen(page, canvas).bounding_box()
    # orbit with the mouse: the right end's side and the top come into view
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(cx, cy)
    page.mouse.down()
    for i in range(1, 11):
        page.mouse.move(cx - 4 * i, cy + 2.5 * i)
        page.wait_for_timeout(30)
    page.mouse.up()
    wait_until(lambda: kernel.eval("app.viewport.camera.position[0] > 0.5"), 20, 0.2,
               "the orbited camera to reach the kernel")
    pose = kernel.eval("[list(app.viewport.camera.position), list(app.viewport.camera.quaternion)]")
    assert pose[0][1] > 0.2, f"the orbit did not raise the camera: {pose}"
    # the lasso toggle, clicked in the page, stops the orbit
    on_screen(page, ".creator-lasso-toggle").click()
    wait_until(lambda: kernel.eval("_panel.lasso.on and not app.viewport.controls.enableRotate"), 20, 0.2,
               "lasso mode")
    _listening(page, kernel, box)
    outline = kernel.eval("_outline(_END)")
    shot = _draw(page, box, outline, screenshot_at=screenshot_dir / "lasso-drawing.png")
    try:
        wait_until(lambda: kernel.eval("len(_panel.selection) > 0"), 30, 0.2, "the lasso's selection")
    except TimeoutError as exc:
        state = kernel.eval("[_panel.status_text, _panel.lasso.drawing, len(_panel.lasso.points), "
                            "_panel.lasso.events.watched_events]")
        raise AssertionError(f"{exc}; status, drawing, points, events: {state}") from None
    assert kernel.eval("[list(app.viewport.camera.position), list(app.viewport.camera.quaternion)]") == pose, \
        "the camera turned while lassoing"
    # the outline was drawn over the view while dragging
    assert _outline_pixels(shot) > 50, f"no outline on the screen while dragging ({_outline_pixels(shot)} pixels)"
    sel = set(kernel.eval("_panel.selection"))
    expected = set(kernel.eval("_np.flatnonzero(_END & _seen_from_camera()).tolist()"))
    hidden = set(kernel.eval("_np.flatnonzero(_END & ~_seen_from_camera()).tolist()"))
    assert hidden and expected, "the test's view shows no hidden vertices"
    missing, extra = expected - sel, sel - expected
    assert len(missing) <= 0.02 * len(expected) and not (sel & hidden) and len(extra) <= 0.02 * len(expected), (
        f"{len(sel)} selected: {len(missing)} visible ones of the end missing, {len(sel & hidden)} hidden ones "
        f"and {len(extra - hidden)} others selected")
    side = kernel.eval("int((_np.isclose(_m.V[:, 0], 60.0) & _END)[list(_panel.selection)].sum())")
    assert side > 50, "the end face turned to the camera is not in the selection"
    assert "visible only" in kernel.eval("_panel.status_text")

    # through: the hidden side too
    page.get_by_text("also the hidden side", exact=True).filter(visible=True).first.click()
    wait_until(lambda: kernel.eval("_panel.lasso.through.value"), 20, 0.2, "the through box")
    _draw(page, box, outline)
    wait_until(lambda: kernel.eval(f"len(_panel.selection) > {len(sel)}"), 30, 0.2, "the lasso through")
    assert set(kernel.eval("_panel.selection")) == set(kernel.eval("_np.flatnonzero(_END).tolist()"))

    # name it, add the handle; the lasso goes off and the view turns again
    on_screen(page, ".creator-anima input[placeholder^='label']").fill("right end")
    page.get_by_role("button", name="Add handle").filter(visible=True).first.click()
    wait_until(lambda: kernel.eval("_m.handles is not None and 'right end' in _m.handles.labels"), 20, 0.2,
               "the new handle")
    assert kernel.eval("len(_m.handles.vertices('right end'))") == len(kernel.eval("_np.flatnonzero(_END).tolist()"))
    on_screen(page, ".creator-lasso-toggle").click()
    wait_until(lambda: kernel.eval("not _panel.lasso.on and app.viewport.controls.enableRotate"), 20, 0.2,
               "the orbit back")
    lasso_run.errors.check()
    no_kernel_tracebacks(kernel)
    print(f"\nlasso: {len(sel)} of {len(expected)} visible end vertices selected, "
          f"{len(hidden)} hidden left out; screenshot {screenshot_dir / 'lasso-drawing.png'}")


def test_a_lasso_drawn_right_after_turning_it_on_is_not_missed(lasso_run: NotebookRun) -> None:
    """The toggle's listeners reach the page one round trip after the click; a press in that moment
    is heard anyway (the press listener is always on, and the kernel hears the toggle first)."""
    page, kernel = lasso_run.page, lasso_run.kernel
    kernel.run("_panel.clear_selection()")
    wait_until(lambda: kernel.eval("not _panel.lasso.on and len(_panel.selection) == 0"), 20, 0.2, "a fresh start")
    box = on_screen(page, ".creator-viewport canvas").bounding_box()
    outline = kernel.eval("_outline(_END)")
    pose = kernel.eval("[list(app.viewport.camera.position), list(app.viewport.camera.quaternion)]")
    on_screen(page, ".creator-lasso-toggle").click()
    _draw(page, box, outline)                                # no waiting for the listeners
    try:
        wait_until(lambda: kernel.eval("len(_panel.selection) > 0"), 30, 0.2, "the lasso's selection")
    except TimeoutError as exc:
        raise AssertionError(f"{exc}; status: {kernel.eval('_panel.status_text')}") from None
    sel = set(kernel.eval("_panel.selection"))
    end = set(kernel.eval("_np.flatnonzero(_END).tolist()"))
    assert len(sel - end) <= 0.02 * len(sel), f"{len(sel - end)} of {len(sel)} selected are outside the end"
    page.wait_for_timeout(1000)                              # a turn's report, and its undoing, arrive
    now = kernel.eval("list(app.viewport.camera.position)")
    undone = kernel.eval("_panel.lasso.n_turned_back")
    print(f"\nlasso right after the toggle: {len(sel)} vertices selected; camera turns undone: {undone}")
    np.testing.assert_allclose(now, pose[0], atol=1e-6, err_msg="the view stayed turned by the early press")
    on_screen(page, ".creator-lasso-toggle").click()
    wait_until(lambda: kernel.eval("not _panel.lasso.on"), 20, 0.2, "the lasso off")
    lasso_run.errors.check()
