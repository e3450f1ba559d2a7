"""Benchmark (prints figures, asserts nothing): the Rig click to the rigged model drawn, and posing as bones.

**Rig click** (first): the app's example model (the bear) with the nine template joints
placed, the *Rig* button clicked in the page; it reports the time from the click to the
last draw of the rigged model in the page (the page's WebGL hook, below), beside the
kernel's *compute*: the whole Rig handler (skeleton, weights, building the rig's widgets),
and the weights (bone heat) alone; the *rest* is click->drawn minus the compute (messages,
the page's work, its draws), with rest/compute (the target: at most 1 on an idle machine). A
hook on the page's websocket timestamps the widget messages, so the ones arriving after the
first draw (each a reason for another draw) are listed. ``--rig-runs`` clicks (unrigged
again between them).

**Posing**:

A tube of ~10k and ~50k vertices with a three-joint chain (distance-based weights; the
weights do not matter for the transport) is shown in the app's viewport, in a real
JupyterLab in headless Chromium (the e2e harness of ``tests/e2e/conftest.py``, as
``benchmarks/bench_browser.py`` uses it), two ways:

* **bones**: rigged, drawn as a pythreejs ``SkinnedMesh``; a pose change sends the
  changed bones' quaternions (:class:`creator_nb.widgets.view.rig_view.RigView`);
* **vertices** (the reference): a plain mesh; each pose is skinned in numpy (LBS) and the
  positions and normals are streamed (the viewport replaces both arrays in place, as it
  does for any change of ``model.V``).

For each it measures

1. *burst*: the kernel makes ``--updates`` drag steps of the top joint as fast as it can
   (:func:`creator_nb.pipelines.rig.posing.drag_joint`, then the pose or the vertices); a WebGL hook in
   the page timestamps every draw of the model; updates/s = updates / (time from the first
   send to the last draw);
2. *mouse drag*: Playwright drags the top joint with the mouse for ``--drag-seconds`` in
   the viewport's edit mode; it reports the drag steps that reached the kernel per second
   and the lag from the last mouse move to the model's last draw in the page.

Run::

    python benchmarks/bench_rig_browser.py                 # the Rig click; posing at 10k and 50k vertices
    python benchmarks/bench_rig_browser.py --sizes 10000 --updates 100
    python benchmarks/bench_rig_browser.py --sizes ''      # the Rig click only
"""
from __future__ import annotations

import argparse
import contextlib
from collections import Counter
import os
import platform
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from benchmarks.bench_browser import DRAW_HOOK  # noqa: E402
from tests.e2e.conftest import (  # noqa: E402
    LabServer,
    NOTEBOOKS_DIR,
    find_chromium,
    launch_chromium,
    new_page,
    open_notebook,
    on_screen,
    wait_until,
    wait_visible,
)

KERNEL_SETUP = """
import time as _bt
import numpy as _np
import pythreejs as _p3
from scipy.spatial.transform import Rotation as _Rot
from tests.widgets.rig_fixtures import tube as _tube, chain_skeleton as _chain, distance_weights as _dw
from creator_nb.model.scene import Model as _Model
from creator_nb.model.skeleton import Pose as _Pose
from creator_nb.pipelines.rig.posing import drag_joint as _drag, joint_positions as _jp
from creator_nb.algorithms.rig.skinning import forward_kinematics as _fk, lbs as _lbs
from creator_nb.widgets.three import handle_material as _hm
from creator_nb.widgets.view.drag import DragController as _DC
_bench = {}

def _bench_setup(n, rigged):
    old = _bench.get('ctl')
    if old is not None:
        old.close()
        _bench['ctl'] = None
    app.scene.set_models([])
    around = 64
    V, F, UV = _tube(around, max(2, round(n / around)), radius=0.2, height=2.0)
    sk = _chain(2.0)
    W = _dw(V, sk)
    tex = _np.full((16, 16, 4), 255, _np.uint8); tex[..., 0] = 90
    m = _Model(name='bench', V=V, F=F, UV=UV, texture=tex)
    if rigged:
        with m.hold_trait_notifications():
            m.skeleton, m.W, m.pose = sk, W, _Pose.identity(sk)
    _bench.update(m=m, V0=V.copy(), sk=sk, W=W, pose=_Pose.identity(sk), rigged=rigged)
    app.scene.set_models([m])
    if not rigged:   # the reference: a handle of our own, vertices streamed on every step
        h = _p3.Mesh(_p3.SphereBufferGeometry(radius=0.044), _hm('#ff7a00'),
                     position=tuple(float(v) for v in sk.J[2]))
        h.renderOrder = 1001
        def on_drag(j, p):
            _bench['pose'] = _drag(sk, _bench['pose'], 2, p)
            X = _jp(sk, _bench['pose'])
            h.position = tuple(float(v) for v in X[2])
            _bench_stream()
        ctl = _DC(app.viewport, [h], on_drag=on_drag,
                  position_of=lambda j: _jp(sk, _bench['pose'])[2])
        _bench['ctl'] = ctl
    else:
        _bench['ctl'] = None
    return {'nv': int(len(V)), 'nf': int(len(F))}

def _bench_stream():
    R, t = _fk(_bench['sk'].J, _bench['sk'].P, _bench['pose'].rotations, _bench['pose'].root_translation)
    _bench['m'].V = _lbs(_bench['V0'], _bench['W'], R, t)

def _bench_controller():
    return _bench['ctl'] if _bench['ctl'] is not None else app.viewport.rig.controller_of(_bench['m'])

def _bench_burst(count):
    m, sk = _bench['m'], _bench['sk']
    ang = _np.linspace(0.05, 1.2, count)
    targets = _np.stack([_np.sin(ang), -1.0 + 2.0 * _np.cos(ang), _np.zeros(count)], axis=1)
    t0 = _bt.time()
    for p in targets:
        if _bench['rigged']:
            m.set_pose(_drag(sk, m.pose, 2, p), undoable=False)
        else:
            _bench['pose'] = _drag(sk, _bench['pose'], 2, p)
            _bench_stream()
    t1 = _bt.time()
    return [t0, t1]

def _bench_rest():
    if _bench['rigged']:
        _bench['m'].pose = _Pose.identity(_bench['sk'])
    else:
        _bench['pose'] = _Pose.identity(_bench['sk'])
        _bench_stream()

def _bench_ndc(p):
    c = app.viewport.camera
    R = _Rot.from_quat(c.quaternion).as_matrix()
    q = R.T @ (_np.asarray(p, float) - _np.asarray(c.position, float))
    t = _np.tan(_np.radians(c.fov / 2))
    return [float(q[0] / (-q[2] * t * c.aspect)), float(q[1] / (-q[2] * t))]

def _bench_wrap_rig():
    panel = app.rig_panel
    if getattr(panel, '_bench_wrapped', False):
        return
    plain = panel.rig
    def timed():
        _bench['rig_start'] = _bt.time()
        try:
            return plain()
        finally:
            _bench['rig_end'] = _bt.time()
    panel.rig = timed
    panel._bench_wrapped = True

def _bench_unrig():
    _bench_wrap_rig()
    m = app.scene.models[0]
    with m.hold_trait_notifications():
        m.skeleton, m.pose, m.W = None, None, None
    app.rig_panel.clear_placed()
    app.rig_panel.method.value = 'template'
    app.show_tab('Rig')
    app.viewport.mode.value = 'edit'
    app.rig_panel.placing.value = True
    from tests.widgets.rig.test_panel import _click_point
    from creator_nb.pipelines.rig.rigging import PLACED_JOINTS
    for name in PLACED_JOINTS:
        app.rig_panel.on_model_click(_click_point(m, name))
    return {'nv': int(len(m.V)), 'nf': int(len(m.F)), 'placed': len(app.rig_panel.placed)}

def _bench_top_ndc():
    pose = _bench['m'].pose if _bench['rigged'] else _bench['pose']
    return _bench_ndc(_jp(_bench['sk'], pose)[2])
"""


#: Timestamps every kernel message the page receives (its channel, type, and for widget messages the
#: model and the state keys), so a late draw can be matched with the message that caused it.
WS_HOOK = """
(() => {
  const now = () => performance.timeOrigin + performance.now();
  window.__ws = [];
  const text = new TextDecoder();
  const describe = (data) => {
    let channel = '', header = {}, content = {};
    try {
      if (typeof data === 'string') {
        const m = JSON.parse(data); channel = m.channel; header = m.header || {}; content = m.content || {};
      } else {   // the v1 kernel websocket protocol: offsets, then channel, header, parent, metadata, content
        const dv = new DataView(data), n = Number(dv.getBigUint64(0, true));
        const off = []; for (let i = 1; i <= n; i++) off.push(Number(dv.getBigUint64(8 * i, true)));
        const part = (i) => text.decode(new Uint8Array(data, off[i], off[i + 1] - off[i]));
        channel = part(0); header = JSON.parse(part(1)) || {}; content = JSON.parse(part(4)) || {};
      }
    } catch (e) { return ['?', '', '']; }
    header = header || {}; content = content || {};
    const d = content.data || {}, st = d.state || {};
    const what = header.msg_type === 'comm_open' ? (st._model_name || '') :
                 (d.method || '') + ' ' + Object.keys(st).join(',');
    return [channel, header.msg_type || '', what];
  };
  const Native = window.WebSocket;
  window.WebSocket = function (...args) {
    const ws = new Native(...args);
    ws.addEventListener('message', (ev) => {
      const size = typeof ev.data === 'string' ? ev.data.length : ev.data.byteLength;
      window.__ws.push([now(), size, ...describe(ev.data)]);
    });
    return ws;
  };
  window.WebSocket.prototype = Native.prototype;
  Object.assign(window.WebSocket, {CONNECTING: 0, OPEN: 1, CLOSING: 2, CLOSED: 3});
})();
"""


def _draws(page, since_ms: float) -> list[float]:
    return page.evaluate("(t) => window.__draws.filter(d => d[0] >= t).map(d => d[0])", since_ms)


def _wait_quiet(page, quiet: float = 1.5, timeout: float = 120) -> float:
    """Wait until no model draw for ``quiet`` s; return the epoch time (s) of the last draw."""
    t_end = time.monotonic() + timeout
    last_n, last_change = -1, time.monotonic()
    while time.monotonic() < t_end:
        n = page.evaluate("() => window.__draws.length")
        if n != last_n:
            last_n, last_change = n, time.monotonic()
        elif time.monotonic() - last_change > quiet:
            break
        time.sleep(0.1)
    d = page.evaluate("() => window.__draws.length ? window.__draws[window.__draws.length - 1][0] : 0")
    return float(d or 0) / 1000


def _box(page):
    return on_screen(page, ".creator-viewport canvas").bounding_box()


def _xy(box, ndc):
    return box["x"] + (ndc[0] + 1) / 2 * box["width"], box["y"] + (1 - ndc[1]) / 2 * box["height"]


def measure(run, page, n: int, rigged: bool, updates: int, drag_seconds: float) -> dict:
    k = run.kernel
    info = k.eval(f"_bench_setup({n}, {rigged})", timeout=300)
    page.wait_for_timeout(2500)   # the model reaches the browser
    page.evaluate("(m) => { window.__drawMin = m; window.__draws = []; }", 0.8 * 3 * info["nf"])
    # 1. burst
    t0, t1 = k.eval(f"_bench_burst({updates})", timeout=600)
    last = _wait_quiet(page)
    n_draws = len(_draws(page, t0 * 1000))
    burst = updates / (last - t0) if last > t0 else float("nan")
    kernel_rate = updates / (t1 - t0)
    k.run("_bench_rest()")
    _wait_quiet(page, 1.0)
    # 2. mouse drag in edit mode
    k.run("app.viewport.mode.value = 'edit'")
    page.wait_for_timeout(300)
    box = _box(page)
    x0, y0 = _xy(box, k.eval("_bench_top_ndc()"))
    page.mouse.move(x0, y0)
    page.mouse.down()
    wait_until(lambda: k.eval("_bench_controller().active is not None"), 30, 0.05, "the press")
    page.wait_for_timeout(200)
    k.run("_bench_controller().n_moves = 0")
    page.evaluate("() => { window.__draws = []; }")
    start = time.time()
    steps = 0
    while time.time() - start < drag_seconds:
        f = (time.time() - start) / drag_seconds
        page.mouse.move(x0 + 0.35 * box["width"] * f, y0 + 0.25 * box["height"] * f * f)
        page.wait_for_timeout(16)
        steps += 1
    dt = time.time() - start
    t_last_move = time.time()
    page.mouse.up()
    wait_until(lambda: k.eval("_bench_controller().active is None"), 60, 0.05, "the release")
    moves = k.eval("_bench_controller().n_moves")
    lag = _wait_quiet(page) - t_last_move
    k.run("app.viewport.mode.value = 'orbit'")
    per_update = 16 * 5 if rigged else 4 * 3 * 2 * info["nv"]   # quaternion + position msg vs positions+normals
    return {"nv": info["nv"], "burst": burst, "kernel": kernel_rate, "draws": n_draws,
            "moves_s": moves / dt, "lag": lag, "mouse_s": steps / dt, "bytes": per_update}


def measure_rig_click(run, page, runs: int) -> list[dict]:
    """Click *Rig* ``runs`` times (unrigged and the joints placed again between): click -> last draw."""
    k = run.kernel
    out = []
    for _ in range(runs):
        info = k.eval("_bench_unrig()", timeout=300)
        wait_until(lambda: k.eval("type(app.viewport.mesh_of(app.scene.models[0])).__name__ == 'Mesh'"),
                   60, 0.2, "the model unrigged")
        _wait_quiet(page, 1.5)
        page.evaluate("(m) => { window.__drawMin = m; window.__draws = []; window.__ws = []; }",
                      0.8 * 3 * info["nf"])
        button = on_screen(page, ".creator-rig")
        t_click = page.evaluate("() => performance.timeOrigin + performance.now()") / 1000
        button.click()
        wait_until(lambda: k.eval("app.scene.models[0].is_rigged and type(app.viewport.mesh_of("
                                  "app.scene.models[0])).__name__ == 'SkinnedMesh'"), 600, 0.2, "the rig")
        last = _wait_quiet(page, 2.0, timeout=600)
        timing = k.eval("app.rig_panel.last_timing")
        k0, k1 = k.eval("[_bench['rig_start'], _bench['rig_end']]")
        draws = _draws(page, k1 * 1000)
        msgs = [m for m in page.evaluate("() => window.__ws") if m[0] >= t_click * 1000 and m[2] == "iopub"
                and m[3] in ("comm_open", "comm_msg")]
        out.append({"nv": info["nv"], "click_to_drawn": last - t_click, "to_kernel": k0 - t_click,
                    "kernel": k1 - k0, "to_first_draw": (draws[0] / 1000 - k1) if draws else float("nan"),
                    "draws": len(draws), "widget_msgs": len(msgs), "widget_kb": sum(m[1] for m in msgs) / 1024,
                    "last_msg": (msgs[-1][0] / 1000 - t_click) if msgs else float("nan"),
                    **{a.replace("_ms", "_s"): b / 1000 for a, b in timing.items()}})
        all_draws = _draws(page, t_click * 1000)
        print(f"# Rig click: {out[-1]['click_to_drawn']:.2f} s to drawn; handler {k0 - t_click:.2f}-{k1 - t_click:.2f} s;"
              f" the model's draws at (s after the click) " + " ".join(f"{d / 1000 - t_click:.2f}" for d in all_draws)
              + f"; {len(msgs)} widget messages ({out[-1]['widget_kb']:.0f} kB), the last at {out[-1]['last_msg']:.2f} s",
              flush=True)
        if all_draws:   # what arrived after the first draw that followed the handler: what each later draw shows
            first = next((d for d in all_draws if d >= k1 * 1000), all_draws[-1])
            late = [m for m in msgs if m[0] > first]
            if late:
                kinds = Counter(f"{m[3]} {m[4]}".strip() for m in late)
                print(f"#   widget messages after the first draw after the handler ({len(late)},"
                      f" +{late[0][0] / 1000 - t_click:.2f} to +{late[-1][0] / 1000 - t_click:.2f} s): "
                      + "; ".join(f"{n} x {k}" for k, n in kinds.most_common(10)), flush=True)
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="10000,50000")
    ap.add_argument("--updates", type=int, default=60, help="drag steps per burst")
    ap.add_argument("--drag-seconds", type=float, default=4.0)
    ap.add_argument("--rig-runs", type=int, default=2, help="Rig clicks to time (0: none)")
    a = ap.parse_args(argv)
    clicks = []
    chromium = find_chromium()
    if not chromium:
        sys.exit("chromium not found: run scripts/ensure_chromium.sh")
    rows = []
    with LabServer(notebooks=NOTEBOOKS_DIR) as server, launch_chromium(chromium) as browser:
        context, page, errors = new_page(browser, init_scripts=(DRAW_HOOK, WS_HOOK))
        run = open_notebook(page, server, "app.ipynb", errors, timeout=180)
        try:
            wait_visible(page, ".creator-viewport canvas", timeout=60)
            on_screen(page, ".creator-viewport canvas").scroll_into_view_if_needed()
            run.kernel.run(KERNEL_SETUP)
            la = " ".join(f"{x:.1f}" for x in os.getloadavg())
            print(f"# {platform.platform()}; {os.cpu_count()} cores; load average {la}; chromium {chromium}",
                  flush=True)
            if a.rig_runs:
                clicks = measure_rig_click(run, page, a.rig_runs)
            for n in [int(s) for s in a.sizes.split(",") if s.strip()]:
                for rigged in (True, False):
                    r = measure(run, page, n, rigged, a.updates, a.drag_seconds)
                    r["how"] = "bones" if rigged else "vertices"
                    rows.append(r)
                    print(f"# {r['nv']} vertices, {r['how']}: done", flush=True)
        finally:
            run.close()
            with contextlib.suppress(Exception):
                context.close()
    la = " ".join(f"{x:.1f}" for x in os.getloadavg())
    if clicks:
        print(f"\nRig click to the rigged model drawn in the page (the app's bear; load average at the end {la})")
        print("compute = the kernel's whole Rig handler (skeleton + weights + building the rig's widgets);"
              " weights = bone heat alone; rest = click->drawn - compute (messages, the page's work, its draws)")
        print(f"{'V':>7} {'click->drawn s':>15} {'compute s':>10} {'weights s':>10} {'rest s':>8}"
              f" {'rest/compute':>13} {'rest/weights':>13} | {'skeleton s':>11} {'drawing (kernel) s':>19}"
              f" {'click->kernel':>14} {'kernel->1st draw':>17} {'draws':>6} {'widget msgs':>12} {'kB':>6}")
        for r in clicks:
            rest = r["click_to_drawn"] - r["total_s"]
            print(f"{r['nv']:>7} {r['click_to_drawn']:>15.2f} {r['total_s']:>10.2f} {r['weights_s']:>10.2f}"
                  f" {rest:>8.2f} {rest / max(r['total_s'], 1e-9):>13.2f}"
                  f" {(r['click_to_drawn'] - r['weights_s']) / max(r['weights_s'], 1e-9):>13.2f} |"
                  f" {r['skeleton_s']:>11.2f} {r['drawing_s']:>19.2f} {r['to_kernel']:>14.2f}"
                  f" {r['to_first_draw']:>17.2f} {r['draws']:>6} {r['widget_msgs']:>12} {r['widget_kb']:>6.0f}")
        print("rest/compute: the target is <= 1 on an idle machine; rest/weights: (click->drawn - weights) / weights."
              " skeleton and drawing (kernel): the handler's stages; click->kernel: the click reaching the handler;"
              " kernel->1st draw: handler done -> the model's next draw in the page; draws: the model's draws"
              " since; widget msgs / kB: widget messages (comm open and update) the page received after the click.")
    if not rows:
        if errors.page_errors:
            print("\npage errors:", *errors.page_errors, sep="\n  ")
        return
    print(f"\nPose updates reaching the browser (load average at the end {la})")
    print(f"{'V':>7} {'sent as':>9} {'bytes/upd':>10} {'kernel/s':>9} {'burst upd/s':>12} {'draws':>6}"
          f" {'mouse ev/s':>10} {'drag steps/s':>13} {'lag (ms)':>9}")
    for r in rows:
        print(f"{r['nv']:>7} {r['how']:>9} {r['bytes']:>10,} {r['kernel']:>9.0f} {r['burst']:>12.1f} {r['draws']:>6}"
              f" {r['mouse_s']:>10.0f} {r['moves_s']:>13.1f} {1000 * r['lag']:>9.0f}")
    print("\nkernel/s: drag steps the kernel computes and sends per second (burst)."
          "\nburst upd/s: steps / (first send -> last draw of the model in the page)."
          "\ndraws: the model's WebGL draws in the page during the burst (several updates share a frame)."
          "\ndrag steps/s: mouse drag steps that reached the kernel per second (the widget protocol"
          " coalesces moves while one is in flight); lag: last mouse move -> last draw of the model.")
    for n in sorted({r["nv"] for r in rows}):
        b = next(r for r in rows if r["nv"] == n and r["how"] == "bones")
        v = next(r for r in rows if r["nv"] == n and r["how"] == "vertices")
        print(f"{n} vertices: bones/vertices burst {b['burst'] / v['burst']:.1f}x,"
              f" drag steps {b['moves_s'] / max(v['moves_s'], 1e-9):.1f}x, lag {1000 * b['lag']:.0f} vs {1000 * v['lag']:.0f} ms")
    if errors.page_errors:
        print("\npage errors:", *errors.page_errors, sep="\n  ")


if __name__ == "__main__":
    main()
