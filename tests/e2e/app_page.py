"""What the app's browser tests share: kernel code that projects points into the 3-D view, page
positions, the app's tabs and status line, file choosers, drags that wait for the kernel, and the
kernel behind a Voila page.

Declared once here (the harness itself, servers, pages and waits, is in ``conftest.py``); the test
modules import these instead of each defining its own copy.
"""
from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from .conftest import KernelProbe, NotebookRun, on_screen, wait_until

#: The notebook every app test opens.
APP_NOTEBOOK = "app.ipynb"
#: The app's 3-D view (its WebGL canvas).
VIEW = ".creator-viewport canvas"
#: The AR view's canvas (the *In a photo* tab, ``ar_view.ipynb``).
AR_VIEW = ".creator-ar-view canvas"
#: A classroom laptop's window (the layout tests in Voila and JupyterLab).
WIDTH, HEIGHT = 1024, 768

#: Kernel code: ``_ndc(p)``, the normalised device coordinates in the app's 3-D view of world point
#: ``p`` (3,), through the camera as the browser last synced it (position, quaternion, fov, aspect).
NDC = """
import numpy as _np
from scipy.spatial.transform import Rotation as _Rot

def _ndc(p):
    c = app.viewport.camera
    R = _Rot.from_quat(c.quaternion).as_matrix()
    q = R.T @ (_np.asarray(p, float) - _np.asarray(c.position, float))
    t = _np.tan(_np.radians(c.fov / 2))
    return [float(q[0] / (-q[2] * t * c.aspect)), float(q[1] / (-q[2] * t))]
"""

#: Kernel code (after :data:`NDC`): ``_joint_ndc(j)``, the view position of joint ``j`` of the
#: kernel's rigged model ``_m`` in its current pose.
JOINT_NDC = """
from creator_nb.pipelines.rig.posing import joint_positions as _jp

def _joint_ndc(j):
    return _ndc(_jp(_m.skeleton, _m.pose)[j])
"""


#: Kernel code: ``_m``, a rigged stick figure 1.6 tall centred on the origin (built in, not a drawing).
STICK_FIGURE = """
from creator_nb.pipelines.animate.motions import stick_figure as _sf
_m = _sf(height=1.6, detail=10, name="figure")
_m.V = _m.V - [0.0, 0.8, 0.0]
_m.skeleton = _m.skeleton.transformed(offset=(0.0, -0.8, 0.0))
"""

#: Kernel code: the example person ``_m`` with its six labelled handles as the app's model, the
#: Open mesh tab shown (``_panel``: the ANIMA panel), and :data:`NDC`.
ANIMA_PERSON = """
from creator_nb.pipelines.anima.examples import person_model as _pm, label_person as _lp
_m = _pm(target_vertices=1500)
_lp(_m)
app.inputs.selected_index = [app.inputs.get_title(i) for i in range(len(app.inputs.children))].index("Open mesh")
app.scene.set_models([_m])
_panel = app.anima
""" + NDC

#: Kernel expression: the :data:`ANIMA_PERSON` is drawn with its handles.
ANIMA_READY = "len(_panel.drag.handles) == 6"


def page_xy(box: dict, ndc: Any) -> tuple[float, float]:
    """Page position (CSS px) of normalised device coordinates ``ndc`` (2,) on an element's ``box``."""
    return box["x"] + (ndc[0] + 1) / 2 * box["width"], box["y"] + (1 - ndc[1]) / 2 * box["height"]


def open_tab(page: Any, title: str) -> None:
    """Click the app's tab titled ``title`` (the visible one: a person's click)."""
    page.locator(".creator-app .lm-TabBar-tab").filter(has_text=title).filter(visible=True).first.click(
        no_wait_after=True)


def status_line(page: Any) -> str:
    """The text of the app's status line, as the page shows it."""
    return on_screen(page, ".creator-status").inner_text()


def choose_file(page: Any, selector: str, path: Path, keyboard: bool = False) -> None:
    """Press an upload button (a click, or Enter on it when ``keyboard``) and pick ``path`` in the file
    chooser it opens."""
    button = on_screen(page, selector)
    with page.expect_file_chooser(timeout=30_000) as chooser:
        if keyboard:
            button.focus()
            page.keyboard.press("Enter")
        else:
            button.click()
    chooser.value.set_files(str(path))


def until_moves_arrive(page: Any, kernel: Any, x: float, y: float, moves: str, timeout: float = 30) -> None:
    """Nudge the held mouse by a pixel at ``(x, y)`` until the kernel expression ``moves`` (a count of
    drag moves heard) is positive.

    The drag plane appears in the page only after the press went to the kernel and the plane's
    update came back; on a loaded machine that takes a while, and moves before it hit nothing.
    """
    t_end = time.monotonic() + timeout
    i = 0
    while time.monotonic() < t_end:
        i += 1
        page.mouse.move(x + (i % 2), y)
        page.wait_for_timeout(100)
        if kernel.eval(moves) > 0:
            return
    raise TimeoutError("no drag move reached the kernel")


def kernel_wait(run: NotebookRun, expr: str, timeout: float = 60) -> Any:
    """Poll ``expr`` in the kernel until truthy (bounded); return its value."""
    return wait_until(lambda: run.kernel.eval(expr), timeout, 0.2, f"kernel: {expr}")


def no_kernel_tracebacks(kernel: KernelProbe) -> None:
    """Fail with the tracebacks the kernel published since the last look (widget callbacks)."""
    tracebacks = kernel.errors()
    assert not tracebacks, "kernel raised:\n" + "\n\n".join(tracebacks)


def page_kernel(page: Any, server: Any) -> KernelProbe:
    """A probe on the kernel of a Voila page (its id is in the page's config) of ``server``
    (a :class:`tests.e2e.voila_server.VoilaServer`)."""
    kid = page.evaluate("JSON.parse(document.getElementById('jupyter-config-data').textContent).kernelId")
    files = wait_until(lambda: list(server.connections.glob(f"*/kernel-{kid}.json")), 30, 0.2,
                       "the page's kernel connection file")
    return KernelProbe(files[0])


#: Every visible box of the app, and the elements whose text does not fit their box.
JS_LAYOUT = """
() => {
  const box = (sel) => { const e = [...document.querySelectorAll(sel)].find(x => x.offsetParent !== null);
                         if (!e) return null; const b = e.getBoundingClientRect();
                         return {left: b.left, right: b.right, top: b.top, bottom: b.bottom}; };
  const cut = [...document.querySelectorAll(
      '.creator-app button, .creator-app .widget-label, .creator-app label, .creator-app select,' +
      ' .creator-app .lm-TabBar-tabLabel, .creator-app .widget-html-content')]
    .filter(e => e.offsetParent !== null && e.clientWidth > 0 && e.scrollWidth > e.clientWidth + 1)
    .map(e => `${e.tagName.toLowerCase()}.${String(e.className).split(' ')[0]}: "${(e.textContent || '').trim().slice(0, 40)}"` +
              ` (${e.scrollWidth} > ${e.clientWidth} px)`);
  return {view: box('.creator-viewport canvas'), timeline: box('.creator-timeline'),
          tools: box('.creator-left'), tabs: box('.creator-inputs'),
          window: {width: window.innerWidth, height: window.innerHeight}, cut};
}
"""


def check_layout(page: Any, where: str, vertical: bool = True, shots: Path | None = None) -> dict:
    """Assert the 3-D view and the timeline are in the window beside the tools and nothing is cut off."""
    b = page.evaluate(JS_LAYOUT)
    if shots is not None:
        page.screenshot(path=str(shots / f"layout-{where.replace(' ', '_').replace(',', '')}.png"))
    print(f"\n{where}: {json.dumps({k: v for k, v in b.items() if k != 'cut'})}")
    win = b["window"]
    for name in ("view", "timeline"):
        r = b[name]
        assert r is not None, f"{where}: the {name} is not on the page"
        assert r["left"] >= -0.5 and r["right"] <= win["width"] + 0.5, f"{where}: the {name} sticks out sideways: {r}"
        if vertical:
            assert r["top"] >= -0.5 and r["bottom"] <= win["height"] + 0.5, \
                f"{where}: the {name} is not in the window ({win}): {r}"
        assert r["left"] >= b["tools"]["right"] - 0.5, f"{where}: the {name} is not beside the tools: {r}, {b['tools']}"
    assert not b["cut"], f"{where}: text cut off in: " + "; ".join(b["cut"])
    return b


#: Kernel code: what a test may have left in :data:`ANIMA_PERSON`'s app undone, and a new person put
#: in, as a fresh notebook run has it (orbit mode, no clips, time 0, nothing picked, the gizmo on
#: the first handle, the live shape shown).
_FRESH_PERSON = """
app.viewport.mode.value = 'orbit'
app.scene.clips = []
app.scene.current_time = 0.0
""" + ANIMA_PERSON + """
_panel.clear_selection()
_panel._select_handle(None)
_panel._showing_frames = False
"""


def fresh_person(run: NotebookRun, scroll_to: str = VIEW) -> NotebookRun:
    """The session's ANIMA page (conftest ``anima_page``) with a new :data:`ANIMA_PERSON` in, from its
    second user on (the first gets the notebook's own run); ``scroll_to`` scrolled into view."""
    if getattr(run, "users", 0):
        run.kernel.run("_old_person = _m\n" + _FRESH_PERSON)
        wait_until(lambda: run.kernel.eval(f"_m is not _old_person and _panel.model is _m and {ANIMA_READY}"),
                   60, 0.2, "a fresh ANIMA person in the app")
    run.users = getattr(run, "users", 0) + 1
    on_screen(run.page, scroll_to).scroll_into_view_if_needed()
    return run


#: The scene file ``app.ipynb`` saves (its drawing and the model made from it), in the notebook's folder.
APP_SCENE_FILE = "my_sketch.creator.zip"


def fresh_app(run: NotebookRun, scroll_to: str = ".creator-app") -> NotebookRun:
    """The session's app page (conftest ``shared_app``) as the notebook left it, from its second user on
    (the first gets the notebook's own run): orbit mode, the notebook's scene file reopened (its
    drawing and model), the Sketch tab shown; ``scroll_to`` scrolled into view."""
    if getattr(run, "users", 0):
        run.kernel.run("app.viewport.mode.value = 'orbit'\n"
                       f"assert app.open_scene({APP_SCENE_FILE!r}), app.status\n"
                       "app.show_tab('Sketch')")
        wait_until(lambda: run.kernel.eval("len(app.scene.models) == 1 and len(app.scene.strokes) > 0"), 60, 0.2,
                   "the notebook's scene reopened")
        wait_until(lambda: on_screen(run.page, ".creator-sketch").is_visible(), 60, 0.2, "the Sketch tab")
    run.users = getattr(run, "users", 0) + 1
    on_screen(run.page, scroll_to).scroll_into_view_if_needed()
    return run
