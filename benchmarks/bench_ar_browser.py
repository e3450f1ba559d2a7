"""Benchmark (prints figures, asserts nothing): an animated model walking in a photo, in the browser.

A real JupyterLab in headless Chromium (the e2e harness of ``tests/e2e``) runs
``notebooks/ar_view.ipynb`` (a synthetic room photo with a depth map); for models of several sizes
the selected model walks a path clicked on the floor and this prints

1. **mixer fps**: frames per second in which WebGL drew the walking model while the walk plays
   in the browser (pythreejs ``AnimationMixer``; the kernel sends nothing), with the depth-only
   occluder mesh on and off;
2. the reference, **kernel-driven playback**: the kernel computes the walk's pose
   (:func:`creator_nb.pipelines.ar.walk.placement_at`) and sends the mesh's position and quaternion every
   frame; poses sent per second and frames drawn per second (what a slider-driven animation gets);
3. **model-viewer fps**: the same scene exported by :func:`creator_nb.pipelines.ar.export.export_model_viewer`
   (the GLB's ``walk`` animation, three.js in Google's model-viewer, WebGL2), served from 127.0.0.1;
4. the machine, the load average before and after, and Chromium's WebGL renderer.

Frames are counted by a WebGL hook: each ``requestAnimationFrame`` tick gets a number, and a frame
counts when a draw call with exactly the model's index count ran in it (shadow passes and copies
in the same frame count once). Software WebGL (SwiftShader) in headless Chromium: absolute rates
are low and depend on the load; the ratios are what matters. Run::

    python benchmarks/bench_ar_browser.py
    python benchmarks/bench_ar_browser.py --seconds 6 --subdivisions 0 3 5
"""
from __future__ import annotations

import argparse
import contextlib
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

#: Counts animation frames in which the model (``window.__drawCount`` indices) was drawn.
FRAME_HOOK = """
(() => {
  const now = () => performance.timeOrigin + performance.now();
  window.__drawCount = -1;
  window.__frame = 0;
  window.__frames = [];          // [frame number, time in ms since the epoch] of frames drawing the model
  const tick = () => { window.__frame += 1; requestAnimationFrame(tick); };
  requestAnimationFrame(tick);
  const hit = (count) => {
    if (count !== window.__drawCount) return;
    const f = window.__frames;
    if (!f.length || f[f.length - 1][0] !== window.__frame) f.push([window.__frame, now()]);
  };
  for (const C of [window.WebGLRenderingContext, window.WebGL2RenderingContext]) {
    if (!C) continue;
    const de = C.prototype.drawElements, da = C.prototype.drawArrays;
    C.prototype.drawElements = function (mode, count) { hit(count); return de.apply(this, arguments); };
    C.prototype.drawArrays = function (mode, first, count) { hit(count); return da.apply(this, arguments); };
    const dei = C.prototype.drawElementsInstanced;
    if (dei) C.prototype.drawElementsInstanced = function (mode, count) { hit(count); return dei.apply(this, arguments); };
  }
})();
"""

RENDERER = """() => { const gl = document.createElement('canvas').getContext('webgl');
  const ext = gl && gl.getExtension('WEBGL_debug_renderer_info');
  return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : (gl ? gl.getParameter(gl.RENDERER) : 'no WebGL'); }"""

KERNEL_SETUP = """
import time as _bt
import trimesh as _tm
from creator_nb.pipelines.ar.walk import placement_at as _b_at
from creator_nb.pipelines.ar.export import export_model_viewer as _b_export

_B_PATH = [(120, 300), (240, 290), (360, 300)]
_B_KEEP = []  # the view caches geometry by model identity: keep replaced models alive

def _b_load(subdivisions):
    # a red sphere (an icosphere) walking the path; returns the index count the hook looks for
    view.stop_walks()
    s = _tm.creation.icosphere(subdivisions=subdivisions) if subdivisions >= 0 else _tm.creation.box()
    V = np.asarray(s.vertices) * [0.5, 1.0, 0.5]
    tex = np.zeros((4, 4, 4), np.uint8); tex[...] = (230, 20, 20, 255)
    m = Model(name=f"walker{subdivisions}", V=V, F=np.asarray(s.faces), UV=np.full((len(V), 2), 0.5), texture=tex)
    _B_KEEP.extend(scene.models)
    scene.models = [m]
    scene.ar.placements = []
    scene.ar.click(_B_PATH[0], 0, m.V)
    view.path_pixels = list(_B_PATH)
    return [len(V), int(m.F.size)]

def _b_stream(seconds):
    # the kernel poses the model every frame (what a slider-driven animation does) and sends it
    clip = view.walks[0]
    view.stop_walks()
    mesh = view.instance_meshes()[0]
    p, V = scene.ar.placements[0], scene.models[0].V
    t0 = _bt.time(); n = 0
    while _bt.time() - t0 < seconds:
        q = _b_at(p, clip, (_bt.time() - t0) % clip.end_time)
        with mesh.hold_sync():
            mesh.position = tuple(q.matrix(V)[:3, 3])
            mesh.quaternion = tuple(q.quaternion())
        n += 1
        _bt.sleep(0.001)
    return [t0, _bt.time(), n]
"""


def _fps(page, t0, t1):
    n = page.evaluate(f"window.__frames.filter(f => f[1] >= {t0 * 1000} && f[1] <= {t1 * 1000}).length")
    return n / (t1 - t0)


def _load():
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def bench(subdivisions, seconds, timeout):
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
    from tests.e2e.http_folder import serve_folder

    chromium = find_chromium()
    if not chromium:
        sys.exit("chromium not found: run scripts/ensure_chromium.sh")
    print(f"machine: {platform.machine()} {platform.processor() or ''}, {os.cpu_count()} cores, "
          f"load average {_load()}; python {platform.python_version()}", flush=True)
    rows = []
    site_root = Path(tempfile.mkdtemp(prefix="creator-bench-ar-"))
    with LabServer() as server, launch_chromium(chromium) as browser:
        context, page, errors = new_page(browser, init_scripts=(FRAME_HOOK,))
        run = open_notebook(page, server, "ar_view.ipynb", errors, timeout=timeout)
        try:
            canvas = ".creator-ar-view canvas"
            wait_visible(page, canvas, timeout=60)
            on_screen(page, canvas).scroll_into_view_if_needed()
            print(f"chromium {chromium}, WebGL renderer: {page.evaluate(RENDERER)}", flush=True)
            run.kernel.run(KERNEL_SETUP)
            for sub in subdivisions:
                nv, nidx = run.kernel.eval(f"_b_load({sub})")
                page.evaluate(f"window.__drawCount = {nidx}")
                row = {"vertices": nv, "triangles": nidx // 3}
                for occl in (True, False):
                    run.kernel.run(f"view.occlusion.value = {occl}\nview.start_walk(duration=3.0)")
                    page.wait_for_timeout(1500)  # the new meshes reach the page, the walk starts
                    t0 = time.time()
                    page.wait_for_timeout(seconds * 1000)
                    row["mixer occluded" if occl else "mixer"] = _fps(page, t0, time.time())
                # the reference: the kernel poses the model every frame (occlusion on)
                run.kernel.run("view.occlusion.value = True\nview.start_walk(duration=3.0)")
                page.wait_for_timeout(1500)
                k0, k1, sent = run.kernel.eval(f"_b_stream({seconds})", timeout=seconds * 10 + 60)
                page.wait_for_timeout(1500)  # queued messages land
                row["kernel sends/s"] = sent / (k1 - k0)
                row["kernel drawn"] = _fps(page, k0, k1 + 1.5) * (k1 + 1.5 - k0) / (k1 - k0)
                # model-viewer: the exported page of the same scene, the GLB's walk playing
                site = site_root / f"sub{sub}"
                run.kernel.run(f"view.start_walk(duration=3.0)\n"
                               f"_b_export(scene.ar, scene.models, {str(site)!r}, walks=view.walks, poster=False)")
                with serve_folder(site) as (base, _failed):
                    mctx, mpage, _ = new_page(browser, width=800, height=600, init_scripts=(FRAME_HOOK,))
                    try:
                        mpage.goto(base + "index.html", timeout=60_000)
                        wait_until(lambda: mpage.evaluate("(() => { const m = document.querySelector('model-viewer');"
                                                          " return m && m.loaded && !m.paused; })()"),
                                   120, 0.5, "model-viewer playing the walk")
                        mpage.evaluate(f"window.__drawCount = {nidx}")
                        mpage.wait_for_timeout(1500)
                        t0 = time.time()
                        mpage.wait_for_timeout(seconds * 1000)
                        row["model-viewer"] = _fps(mpage, t0, time.time())
                    finally:
                        with contextlib.suppress(Exception):
                            mctx.close()
                run.kernel.run("view.stop_walks()")
                rows.append(row)
                print(f"# {nv} vertices done (load average {_load()})", flush=True)
        finally:
            run.close()
            with contextlib.suppress(Exception):
                context.close()
            shutil.rmtree(site_root, ignore_errors=True)
    cols = ["vertices", "triangles", "mixer occluded", "mixer", "kernel sends/s", "kernel drawn", "model-viewer"]
    print(" | ".join(f"{c:>14}" for c in cols))
    for r in rows:
        print(" | ".join(f"{r[c]:>14d}" if isinstance(r[c], int) else f"{r[c]:>14.1f}" for c in cols))
    print("(frames per second drawing the walking model in headless Chromium, software WebGL. mixer: pythreejs "
          "AnimationMixer in the AR view over the photo, with / without the depth-only occluder; kernel: the "
          "reference, the kernel sends the pose every frame: poses sent per second and frames drawn per second; "
          "model-viewer: the exported page playing the GLB's walk, no photo)")
    print(f"load average after: {_load()}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=int, default=4, help="seconds measured per figure")
    ap.add_argument("--subdivisions", type=int, nargs="+", default=[-1, 3, 5],
                    help="icosphere subdivisions of the walking model (-1: a box)")
    ap.add_argument("--timeout", type=float, default=240, help="seconds to open the notebook")
    a = ap.parse_args(argv)
    bench(a.subdivisions, a.seconds, a.timeout)


if __name__ == "__main__":
    main()
