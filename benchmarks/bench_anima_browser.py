"""Benchmark (prints figures, asserts nothing): ANIMA's live ARAP drag, in the browser, per second.

ANIMA (Lean and Setiadi) drags labelled handles and deforms the mesh as-rigid-as-possible
live. This measures that loop end to end, in a real JupyterLab in headless Chromium (the
e2e harness of ``tests/e2e/conftest.py``, as ``benchmarks/bench_rig_browser.py`` uses it):

* the app's *Open mesh* tab gets a mesh (the procedural person of
  :mod:`creator_nb.pipelines.anima.examples`, and the Armadillo from the shared data when
  ``$CREATOR_NB_SHARED_DATA`` or ``../shared/data`` has it) and two handles: the feet
  (held) and a hand;
* Playwright presses the hand's marker in the viewport's edit mode and drags it for
  ``--moves`` moves, either with its mouse (each move waits until the page took it, so a busy
  page slows the mouse) or with mousemove events dispatched in the page every 16 ms (a
  60 Hz mouse), then releases it; every drag event reaching the kernel runs the panel's live
  path (``AnimaPanel._on_drag`` -> ``HandleDeformer.solve``, warm started, at most
  ``LIVE_ITERATIONS``) and sends the positions and normals back;
* a WebGL hook in the page timestamps every upload of the mesh's positions (a buffer of
  their size whose first vectors are not unit normals) and every draw of the mesh: a
  *viewport update* is a draw with new positions.

Printed per mesh: drag events handled per second in the kernel, viewport updates per
second seen in the browser, the kernel's time per event (ARAP solve alone, and the whole
handler with normals and messages) against the round trip (interval between events: the
widget protocol sends the next mouse position once the kernel is idle again), and the lag
from the last mouse move to the last update drawn.

Reference, in the same run, on the very frames (handle positions) the drag produced:
the kernel-only rate of :func:`creator_nb.algorithms.deform.arap.solve` with the panel's settings
(warm started, the same iteration cap and tolerance) and of ``igl.arap_solve`` with its
default 10 iterations, each on a fresh precomputation.

Run::

    python benchmarks/bench_anima_browser.py                       # person, and the Armadillo if present
    python benchmarks/bench_anima_browser.py --meshes person --moves 40 --person-vertices 3000
"""
from __future__ import annotations

import argparse
import contextlib
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

#: Where the shared data may be (the first that has the Armadillo wins).
SHARED_CANDIDATES = [os.environ.get("CREATOR_NB_SHARED_DATA"), REPO / ".." / "shared" / "data",
                     REPO / ".." / ".." / "shared" / "data"]

#: The page's hook: timestamps of uploads of the mesh's position/normal buffers and of the mesh's draws.
UPLOAD_HOOK = """
(() => {
  const now = () => performance.timeOrigin + performance.now();
  window.__uploadBytes = -1;   // position / normal buffer size of the benchmarked mesh
  window.__drawMin = Infinity; // index count of the benchmarked mesh (draws of smaller things are ignored)
  window.__uploads = [];
  window.__draws = [];
  for (const C of [window.WebGLRenderingContext, window.WebGL2RenderingContext]) {
    if (!C) continue;
    const bd = C.prototype.bufferData, bs = C.prototype.bufferSubData;
    const de = C.prototype.drawElements;
    // positions and normals have the same size: normals are the buffers whose first vectors are unit
    const isNormals = (d) => {
      for (let i = 0; i < Math.min(12, d.length); i += 3) {
        if (Math.abs(Math.hypot(d[i], d[i + 1], d[i + 2]) - 1) > 1e-3) return false;
      }
      return true;
    };
    const seen = (data) => {
      if (data && data.byteLength === window.__uploadBytes && !isNormals(data)) window.__uploads.push(now());
    };
    C.prototype.bufferData = function (target, data) { seen(data); return bd.apply(this, arguments); };
    C.prototype.bufferSubData = function (target, offset, data) { seen(data); return bs.apply(this, arguments); };
    C.prototype.drawElements = function (mode, count) {
      if (count >= window.__drawMin) window.__draws.push(now());
      return de.apply(this, arguments);
    };
  }
})();
"""

KERNEL_SETUP = """
import time as _bt
import numpy as _np
from scipy.spatial.transform import Rotation as _Rot
from creator_nb.pipelines.anima.examples import person_model as _pm
_panel = app.anima
_bench = {}

def _bench_handles(V):
    y = V[:, 1]
    feet = _np.flatnonzero(y < y.min() + 0.05 * _np.ptp(y))
    hand = _np.flatnonzero(V[:, 0] > V[:, 0].max() - 0.04 * _np.ptp(V[:, 0]))
    return feet, hand

def _bench_open(source, n):
    app.viewport.mode.value = 'orbit'
    app.inputs.selected_index = [app.inputs.get_title(i) for i in range(len(app.inputs.children))].index('Open mesh')
    if source == 'person':
        app.scene.set_models([_pm(target_vertices=n)])
    elif not _panel.handle({'type': 'open', 'path': source}):
        raise RuntimeError(_panel.status_text)
    m = _panel.model
    feet, hand = _bench_handles(_np.asarray(m.V))
    for label, verts in (('feet', feet), ('hand', hand)):
        _panel.selection = [int(v) for v in verts]
        assert _panel.add_handle(label), _panel.status_text
    _panel.handle_list.value = 'feet'          # the gizmo sits on the feet, away from the dragged hand
    _bench.update(events=[], frames=[], solves=[])
    d = _panel.deformer
    d.data()                                   # factorise now, not on the first drag event
    solve = d.solve
    def timed_solve(*a, **k):
        t0 = _bt.perf_counter()
        try:
            return solve(*a, **k)
        finally:
            _bench['solves'].append(_bt.perf_counter() - t0)
    d.solve = timed_solve
    ctl = _panel.drag
    on_drag = _panel._on_drag
    def timed_drag(label, point):
        t0 = _bt.time()
        on_drag(label, point)
        _bench['events'].append((t0, _bt.time()))
        _bench['frames'].append(_np.array(m.handles.bc))
    ctl.on_drag = timed_drag
    _bench['restore'] = lambda: (setattr(ctl, 'on_drag', on_drag), setattr(d, 'solve', solve))
    return {'nv': int(m.n_vertices), 'nf': int(m.n_faces), 'nb': int(len(m.handles.b)),
            'name': m.name, 'tol': float(d.tol), 'max_iter': int(d.max_iter)}

def _bench_ndc(p):
    c = app.viewport.camera
    R = _Rot.from_quat(c.quaternion).as_matrix()
    q = R.T @ (_np.asarray(p, float) - _np.asarray(c.position, float))
    t = _np.tan(_np.radians(c.fov / 2))
    return [float(q[0] / (-q[2] * t * c.aspect)), float(q[1] / (-q[2] * t))]

def _bench_hand_ndc():
    return _bench_ndc(_panel._marker_world('hand'))

def _bench_save(path):
    m = _panel.model
    _bench['restore']()
    _np.savez(path, V=_np.asarray(m.V), F=_np.asarray(m.F), b=_np.asarray(m.handles.b),
              frames=_np.asarray(_bench['frames']), events=_np.asarray(_bench['events']).reshape(-1, 2),
              solves=_np.asarray(_bench['solves']))
    return len(_bench['events'])
"""


sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_rig_browser import _box, _wait_quiet, _xy  # noqa: E402  (the viewport's box, page coordinates, quiet wait)


def shared_mesh(name: str = "armadillo.obj") -> Path | None:
    """The shared data's mesh ``name``, or None when no candidate folder has it."""
    for base in SHARED_CANDIDATES:
        if base and (Path(base) / "meshes" / name).exists():
            return (Path(base) / "meshes" / name).resolve()
    return None


def machine() -> str:
    la = " ".join(f"{x:.2f}" for x in os.getloadavg())
    return f"{platform.node()} {platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}, load {la}"


def browser_rates(events, uploads, draws, t_first_move: float, t_last_move: float) -> dict:
    """Rates of one drag from kernel event times and page timestamps (all epoch seconds).

    Parameters
    ----------
    events : (e, 2) float
        (start, end) of every drag event the kernel handled.
    uploads, draws : sequence of float
        Times of uploads of the mesh's vertex buffers and of the mesh's draws in the page.
    t_first_move, t_last_move : float
        The first and the last mouse move.

    Returns
    -------
    dict
        ``events_s`` (kernel events per second, first move -> end of the last event),
        ``updates`` and ``updates_s`` (draws showing new vertices, per second from the first
        move to the last such draw), ``handler_ms`` (median kernel time per event),
        ``interval_ms`` (median time between event starts: the round trip) and ``lag_ms``
        (last mouse move -> last update drawn).
    """
    events = np.asarray(events, dtype=float).reshape(-1, 2)
    uploads, draws = np.sort(np.asarray(uploads, float)), np.sort(np.asarray(draws, float))
    # a draw shows new vertices when an upload happened since the previous draw
    prev = np.concatenate([[-np.inf], draws[:-1]])
    fresh = draws[[bool(((uploads > a) & (uploads <= b)).any()) for a, b in zip(prev, draws)]]
    fresh = fresh[fresh >= t_first_move]
    out = {"events": len(events), "updates": len(fresh)}
    end = events[-1, 1] if len(events) else float("nan")
    out["events_s"] = len(events) / (end - t_first_move) if len(events) else 0.0
    out["updates_s"] = len(fresh) / (fresh[-1] - t_first_move) if len(fresh) else 0.0
    out["handler_ms"] = 1000 * float(np.median(events[:, 1] - events[:, 0])) if len(events) else float("nan")
    out["interval_ms"] = 1000 * float(np.median(np.diff(events[:, 0]))) if len(events) > 1 else float("nan")
    out["lag_ms"] = 1000 * (fresh[-1] - t_last_move) if len(fresh) else float("nan")
    return out


def reference_rates(V, F, b, frames, tol: float, max_iter: int, igl_iter: int = 10) -> dict:
    """Kernel-only solves per second on ``frames`` (k handle positions each), warm started frame to frame.

    ``ours``: :func:`creator_nb.algorithms.deform.arap.solve` (iterative, ``tol``, ``max_iter``: the panel's
    live settings); ``igl``: ``igl.arap_solve`` with ``igl_iter`` iterations. Precomputation times
    are reported apart (``*_pre_s``).
    """
    import igl

    from creator_nb.algorithms.deform import arap
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    b = np.ascontiguousarray(b, dtype=np.int64)
    out = {}
    t0 = time.perf_counter()
    data = arap.precompute(V, F, b)
    out["ours_pre_s"] = time.perf_counter() - t0
    U, times = V.copy(), []
    for bc in frames:
        t0 = time.perf_counter()
        U = arap.solve(data, bc, initial=U, mode="iterative", tol=tol, max_iter=max_iter)
        times.append(time.perf_counter() - t0)
    out["ours_s"] = len(times) / sum(times) if times else float("nan")
    out["ours_ms"] = 1000 * statistics.median(times) if times else float("nan")
    out["ours_energy"] = float(arap.energy(data, U)) if len(frames) else float("nan")
    t0 = time.perf_counter()
    d = igl.ARAPData()
    d.max_iter = igl_iter
    igl.arap_precomputation(V, F, 3, b, d)
    out["igl_pre_s"] = time.perf_counter() - t0
    U, times = V.copy(), []
    for bc in frames:
        t0 = time.perf_counter()
        U = igl.arap_solve(np.ascontiguousarray(bc, dtype=np.float64), d, U.copy())
        times.append(time.perf_counter() - t0)
    out["igl_s"] = len(times) / sum(times) if times else float("nan")
    out["igl_ms"] = 1000 * statistics.median(times) if times else float("nan")
    out["igl_energy"] = float(arap.energy(data, U)) if len(frames) else float("nan")
    return out


#: Page code: ``n`` mousemove events on the viewport's canvas, ``ms`` apart (a 60 Hz mouse the page need not acknowledge).
IN_PAGE_MOVES = """
async ([sel, x0, y0, dx, dy, n, ms]) => {
  const el = document.querySelector(sel);
  const now = () => performance.timeOrigin + performance.now();
  const t0 = now();
  for (let i = 1; i <= n; i++) {
    const f = i / n;
    el.dispatchEvent(new MouseEvent('mousemove', {clientX: x0 + dx * f, clientY: y0 + dy * f,
                                                  bubbles: true, buttons: 1}));
    await new Promise((r) => setTimeout(r, ms));
  }
  return [t0 / 1000, now() / 1000];
}
"""


def measure(run, page, source: str, n: int, moves: int, out_dir: Path, driver: str = "mouse") -> dict:
    """One drag of the hand on mesh ``source``; ``driver``: Playwright's ``mouse`` or ``page`` events at 60 Hz."""
    from tests.e2e.conftest import wait_until
    k = run.kernel
    info = k.eval(f"_bench_open({source!r}, {n})", timeout=600)
    page.wait_for_timeout(2500)            # the mesh reaches the browser
    page.evaluate("([bytes, idx]) => { window.__uploadBytes = bytes; window.__drawMin = idx; }",
                  [4 * 3 * info["nv"], int(0.8 * 3 * info["nf"])])
    k.run("app.viewport.mode.value = 'edit'")
    page.wait_for_timeout(500)
    box = _box(page)
    x0, y0 = _xy(box, k.eval("_bench_hand_ndc()"))
    page.mouse.move(x0, y0)
    page.mouse.down()
    wait_until(lambda: k.eval("_panel.drag.active == 'hand'"), 30, 0.05, "the press on the hand")
    page.wait_for_timeout(300)
    page.evaluate("() => { window.__uploads = []; window.__draws = []; }")
    # up (or down, where the hand is near the top) by 0.3 of the view, a little to the side, inside the
    # canvas: a mouse-up outside it never reaches the pickers
    up = y0 - box["y"] > 0.4 * box["height"]
    dy = (-0.3 if up else 0.3) * box["height"]
    dx = (-0.05 if x0 - box["x"] > 0.5 * box["width"] else 0.05) * box["width"]
    if driver == "mouse":
        t_first = time.time()
        for i in range(1, moves + 1):        # ~60 Hz when the page keeps up
            f = i / moves
            page.mouse.move(x0 + dx * f, y0 + dy * f)
            page.wait_for_timeout(16)
        t_last = time.time()
    else:
        t_first, t_last = page.evaluate(IN_PAGE_MOVES, [".creator-viewport canvas", x0, y0, dx, dy, moves, 16])
        page.mouse.move(x0 + dx, y0 + dy)
    page.mouse.up()
    try:
        wait_until(lambda: k.eval("_panel.drag.active is None"), 300, 0.2, "the release")
    except TimeoutError:
        state = k.eval("[repr(_panel.drag.active), _panel.drag.n_moves, len(_bench['events']), "
                       "list(_panel.drag.up_picker.point), repr(_panel.drag.up_picker.object)]")
        raise RuntimeError(f"no release reached the kernel; state {state}; kernel errors {run.kernel.errors()}") from None
    _wait_quiet(page)
    uploads = page.evaluate("() => window.__uploads")
    draws = page.evaluate("() => window.__draws")
    path = out_dir / f"{info['name']}.npz"
    k.eval(f"_bench_save({str(path)!r})", timeout=120)
    k.run("app.viewport.mode.value = 'orbit'")
    saved = np.load(path)
    r = browser_rates(saved["events"], np.asarray(uploads) / 1000, np.asarray(draws) / 1000, t_first, t_last)
    r.update(info, driver=driver, mouse_s=moves / (t_last - t_first),
             solve_ms=1000 * float(np.median(saved["solves"])) if len(saved["solves"]) else float("nan"))
    r["_ref"] = (saved["V"], saved["F"], saved["b"], saved["frames"])
    return r


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--meshes", default="person,armadillo", help="person and/or armadillo (when the shared data has it)")
    ap.add_argument("--person-vertices", type=int, default=2500)
    ap.add_argument("--moves", type=int, default=60, help="mouse moves of the drag")
    ap.add_argument("--drivers", default="mouse,page",
                    help="mouse: Playwright's mouse (each move waits for the page); page: mousemove events "
                         "dispatched in the page every 16 ms")
    a = ap.parse_args(argv)
    from tests.e2e.conftest import (
        LabServer,
        NOTEBOOKS_DIR,
        find_chromium,
        launch_chromium,
        new_page,
        open_notebook,
        on_screen,
        wait_visible,
    )
    chromium = find_chromium()
    if not chromium:
        sys.exit("chromium not found: run scripts/ensure_chromium.sh")
    sources = []
    for name in a.meshes.split(","):
        if name == "person":
            sources.append(("person", a.person_vertices))
        elif name == "armadillo":
            path = shared_mesh()
            if path is None:
                print("# the Armadillo is not in the shared data (set CREATOR_NB_SHARED_DATA): skipped")
            else:
                sources.append((str(path), 0))
    print(f"# {machine()}; chromium {chromium}", flush=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp, LabServer(notebooks=NOTEBOOKS_DIR) as server, \
            launch_chromium(chromium) as browser:
        context, page, errors = new_page(browser, init_scripts=(UPLOAD_HOOK,))
        run = open_notebook(page, server, "app.ipynb", errors, timeout=180)
        try:
            wait_visible(page, ".creator-viewport canvas", timeout=60)
            on_screen(page, ".creator-viewport canvas").scroll_into_view_if_needed()
            run.kernel.run(KERNEL_SETUP)
            for source, n in sources:
                for driver in a.drivers.split(","):
                    r = measure(run, page, source, n, a.moves, Path(tmp), driver)
                    rows.append(r)
                    print(f"# {r['name']} ({driver}): {r['nv']:,} vertices, {r['events']} drag events, "
                          f"{r['updates']} updates drawn", flush=True)
            tracebacks = run.kernel.errors()
        finally:
            run.close()
            with contextlib.suppress(Exception):
                context.close()
    print(f"\n# reference solves on the same frames (lab stopped); {machine()}", flush=True)
    for r in rows:
        r.update(reference_rates(*r.pop("_ref"), tol=r["tol"], max_iter=r["max_iter"]))
    print(f"\nANIMA live drag in the browser ({a.moves} mouse moves a mesh)")
    print(f"{'mesh':>10} {'driver':>6} {'V':>7} {'handle V':>8} {'mouse/s':>8} {'events/s':>9} {'updates/s':>10} {'solve ms':>9}"
          f" {'handler ms':>11} {'round trip ms':>14} {'lag ms':>7}")
    for r in rows:
        print(f"{r['name']:>10} {r['driver']:>6} {r['nv']:>7,} {r['nb']:>8} {r['mouse_s']:>8.1f} {r['events_s']:>9.1f} {r['updates_s']:>10.1f}"
              f" {r['solve_ms']:>9.0f} {r['handler_ms']:>11.0f} {r['interval_ms']:>14.0f} {r['lag_ms']:>7.0f}")
    print(f"\nKernel-only reference on the same frames (warm started; ours: at most {rows[0]['max_iter'] if rows else '?'}"
          " iterations, relative tol as the panel; igl: 10 iterations)")
    print(f"{'mesh':>10} {'driver':>6} {'ours solves/s':>14} {'ours ms':>8} {'igl solves/s':>13} {'igl ms':>7}"
          f" {'ours pre s':>11} {'igl pre s':>10} {'browser/ours':>13}")
    for r in rows:
        print(f"{r['name']:>10} {r['driver']:>6} {r['ours_s']:>14.1f} {r['ours_ms']:>8.0f} {r['igl_s']:>13.1f} {r['igl_ms']:>7.0f}"
              f" {r['ours_pre_s']:>11.2f} {r['igl_pre_s']:>10.2f} {r['updates_s'] / r['ours_s']:>12.0%}")
    print("\nmouse/s: mouse moves per second (mouse: Playwright's, each waits for the page; page: dispatched in"
          " the page every 16 ms);"
          "\nevents/s: drag events the kernel handled per second (first mouse move -> end of the last one);"
          "\nupdates/s: draws of the mesh with new vertices in the page per second (first move -> last such draw);"
          "\nsolve ms: median ARAP solve per event in the kernel; handler ms: the whole event (solve, normals,"
          " messages);\nround trip ms: median time between drag events (the next mouse position is sent once the"
          " kernel is idle);\nlag: last mouse move -> last update drawn; browser/ours: updates/s over the"
          " kernel-only solve rate.")
    if tracebacks:
        print("\nkernel raised:", *tracebacks, sep="\n")
    if errors.page_errors:
        print("\npage errors:", *errors.page_errors, sep="\n  ")


if __name__ == "__main__":
    main()
