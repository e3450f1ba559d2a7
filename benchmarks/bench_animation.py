"""Benchmark (prints figures, asserts nothing): animation export and playback.

Kernel side, for rigged figures of ~10k and ~50k vertices with a built-in clip:

- GLB export (mesh, skin, the clip) time and size, against trimesh's GLB export of the
  same mesh without skin or animation (the reference in the same run);
- numpy skinning of one frame (LBS), the cost the kernel would pay per frame to stream
  vertices, and the clip's frame cache (computed once, then reused).

Browser side (``--browser``; a real JupyterLab in headless Chromium, the e2e harness):

- playback frames per second with the timeline's ``AnimationMixer`` (the kernel sends
  nothing while it plays) against streaming the skinned vertices from the kernel
  (``model.V`` assigned per frame, positions and normals sent) for the same clip;
- scrub latency: from setting the time in the kernel (``action.time``: one number per
  model) to the next WebGL draw of the model.

Frames are counted by a WebGL hook (draw calls with at least 80 % of the model's
indices). Software WebGL in headless Chromium: absolute rates are low; the ratio is
what matters. Run::

    python benchmarks/bench_animation.py                 # kernel side only
    python benchmarks/bench_animation.py --browser       # and the browser side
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


REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from creator_nb.algorithms.rig.skinning import forward_kinematics, lbs  # noqa: E402
from creator_nb.io.gltf import export_glb  # noqa: E402
from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure  # noqa: E402
from creator_nb.model.scene import Scene  # noqa: E402

#: detail of stick_figure for ~10k and ~50k vertices
DETAILS = {10_000: 24, 50_000: 54}


def _median_time(fn, repeats):
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts), out


def bench_kernel(repeats, details=None):
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())}; python {platform.python_version()}")
    print(f"{'vertices':>9} {'clip':>5} {'keys':>5} | {'GLB export':>10} {'GLB size':>9} | "
          f"{'trimesh GLB':>11} {'size':>8} | {'LBS/frame':>9} {'bake 1st':>8} {'bake again':>10}")
    tmp = Path(tempfile.mkdtemp())
    for n, detail in (details or DETAILS).items():
        m = stick_figure(detail=detail)
        for name in ("run", "jump"):
            clip = builtin_motion(name, m.skeleton)
            clip.target = m.name
            s = Scene()
            s.models = [m]
            s.clips = [clip]
            t_glb, p = _median_time(lambda: export_glb(s, tmp / "a.glb"), repeats)
            tm = m.to_trimesh()
            t_ref, data = _median_time(lambda: tm.export(file_type="glb"), repeats)
            pose = clip.sample(0.3)

            def skin():
                R, t = forward_kinematics(m.skeleton.J, m.skeleton.P, pose.rotations, pose.root_translation)
                return lbs(m.V, m.W, R, t)
            t_lbs, _ = _median_time(skin, repeats)
            clip._invalidate()
            t0 = time.perf_counter()
            clip.bake()
            t_bake = time.perf_counter() - t0
            t0 = time.perf_counter()
            clip.bake()
            t_again = time.perf_counter() - t0
            print(f"{m.n_vertices:>9} {name:>5} {clip.n_keys:>5} | {t_glb * 1e3:8.1f}ms {p.stat().st_size / 1024:7.0f}KB | "
                  f"{t_ref * 1e3:9.1f}ms {len(data) / 1024:6.0f}KB | {t_lbs * 1e3:7.1f}ms {t_bake * 1e3:6.2f}ms "
                  f"{t_again * 1e6:8.1f}us")
    print("(GLB export includes the skin, weights and every key; trimesh's has the mesh only.)")


DRAW_HOOK = """
(() => {
  const now = () => performance.timeOrigin + performance.now();
  window.__drawMin = Infinity;
  window.__draws = [];
  for (const C of [window.WebGLRenderingContext, window.WebGL2RenderingContext]) {
    if (!C) continue;
    const de = C.prototype.drawElements, da = C.prototype.drawArrays;
    C.prototype.drawElements = function (mode, count, type, offset) {
      if (count >= window.__drawMin) window.__draws.push(now());
      return de.apply(this, arguments);
    };
    C.prototype.drawArrays = function (mode, first, count) {
      if (count >= window.__drawMin) window.__draws.push(now());
      return da.apply(this, arguments);
    };
  }
})();
"""

KERNEL_SETUP = """
import time as _bt
import numpy as _np
from creator_nb.pipelines.animate.motions import builtin_motion as _bm, stick_figure as _sf
from creator_nb.model.scene import Model as _Model
from creator_nb.algorithms.rig.skinning import forward_kinematics as _fk, lbs as _lbs

def _b_load(detail, rigged=True):
    m = _sf(height=1.6, detail=detail, name="bench")
    m.set_geometry(m.V - [0.0, 0.8, 0.0], m.F, m.UV, m.W)
    m.skeleton = m.skeleton.transformed(offset=(0.0, -0.8, 0.0))
    c = _bm("run", m.skeleton)
    c.target = m.name
    if not rigged:
        plain = _Model(name="bench")
        plain.set_geometry(m.V, m.F, m.UV)
        plain.texture = _np.full((4, 4, 4), 230, _np.uint8)
        global _b_rig
        _b_rig = m
        m = plain
    app.scene.clips = []
    app.scene.models = [m]
    app.scene.clips = [c]
    return [m.n_vertices, int(m.F.size)]

def _b_stream(seconds):
    # the kernel skins each frame with numpy and sends the vertices (positions and normals)
    m, rig, clip = app.scene.models[0], _b_rig, app.scene.clips[0]
    t0 = _bt.time()
    n = 0
    while _bt.time() - t0 < seconds:
        pose = clip.sample(_bt.time() - t0)
        R, t = _fk(rig.skeleton.J, rig.skeleton.P, pose.rotations, pose.root_translation)
        m.V = _lbs(rig.V, rig.W, R, t)
        n += 1
    return [t0, _bt.time(), n]
"""


def _draws_between(page, t0, t1):
    return page.evaluate(f"window.__draws.filter(t => t >= {t0 * 1000} && t <= {t1 * 1000}).length")


def bench_browser(seconds, repeats):
    from tests.e2e.conftest import (
        LabServer,
        find_chromium,
        launch_chromium,
        new_page,
        open_notebook,
        on_screen,
        wait_until,
        wait_visible,
    )

    chromium = find_chromium()
    if not chromium:
        sys.exit("chromium not found: run scripts/ensure_chromium.sh")
    rows = []
    with LabServer() as server, launch_chromium(chromium) as browser:
        context, page, errors = new_page(browser, init_scripts=(DRAW_HOOK,))
        run = open_notebook(page, server, "app.ipynb", errors, timeout=180)
        try:
            wait_visible(page, ".creator-viewport canvas", timeout=60)
            on_screen(page, ".creator-viewport canvas").scroll_into_view_if_needed()
            run.kernel.run(KERNEL_SETUP)
            print(f"# browser: chromium {chromium}; load average "
                  f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}", flush=True)
            for n, detail in DETAILS.items():
                nv, nidx = run.kernel.eval(f"_b_load({detail})")
                wait_until(lambda: run.kernel.eval("type(app.viewport.mesh_of(app.scene.models[0])).__name__"
                                                   " == 'SkinnedMesh'"), 60, 0.2, "the skinned mesh")
                page.evaluate(f"window.__drawMin = {int(0.8 * nidx)}")
                page.wait_for_timeout(1500)
                # 1. mixer playback: the kernel sends nothing while it plays
                run.kernel.run("app.timeline.handle({'type': 'play'})")
                page.wait_for_timeout(500)
                t0 = time.time()
                page.wait_for_timeout(seconds * 1000)
                t1 = time.time()
                mixer_fps = _draws_between(page, t0, t1) / (t1 - t0)
                run.kernel.run("app.timeline.handle({'type': 'pause'})")
                # 2. scrub latency: kernel sets the time -> next draw of the model
                lat = []
                for i in range(repeats):
                    page.wait_for_timeout(300)
                    ts = run.kernel.eval(f"(__import__('time').time(), app.timeline.handle("
                                         f"{{'type': 'scrub', 'value': {0.05 + 0.06 * i:.3f}}}))[0]")
                    got = wait_until(lambda: page.evaluate(
                        f"window.__draws.find(t => t > {ts * 1000}) || 0"), 10, 0.02, "a draw after scrubbing")
                    lat.append(got / 1000 - ts)
                sent = run.kernel.eval("app.timeline.messages")
                # 3. streaming the skinned vertices from the kernel, same clip
                run.kernel.eval(f"_b_load({detail}, rigged=False)")
                page.wait_for_timeout(1500)
                k0, k1, frames = run.kernel.eval(f"_b_stream({seconds})", timeout=seconds * 20 + 60)
                page.wait_for_timeout(1500)   # let queued messages land
                stream_fps = _draws_between(page, k0, k1 + 1.5) / (k1 + 1.5 - k0)
                rows.append((nv, mixer_fps, stream_fps, frames / (k1 - k0), statistics.median(lat) * 1e3,
                             max(lat) * 1e3, sent))
                print(f"# {nv} vertices done", flush=True)
        finally:
            run.close()
            with contextlib.suppress(Exception):
                context.close()
    print(f"{'vertices':>9} | {'mixer fps':>9} | {'streamed draws/s':>16} {'kernel sends/s':>14} "
          f"{'streamed fps':>12} | {'scrub latency':>13} {'(max)':>7}")
    for nv, mf, sf, ks, lm, lx, _ in rows:
        print(f"{nv:>9} | {mf:9.1f} | {sf:16.1f} {ks:14.1f} {min(sf, ks):12.1f} | {lm:11.0f}ms {lx:5.0f}ms")
    print("(mixer fps: frames drawn per second while the timeline plays in the browser, each a new pose, the "
          "kernel idle; streamed: the kernel skins each frame and sends positions and normals: new poses per "
          "second are at most the sends; scrub: one action.time per model, kernel -> next draw)")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--browser", action="store_true", help="also measure playback in headless Chromium")
    ap.add_argument("--seconds", type=int, default=4)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args(argv)
    bench_kernel(a.repeats)
    if a.browser:
        bench_browser(a.seconds, a.repeats)


if __name__ == "__main__":
    main()
