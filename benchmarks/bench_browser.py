"""Benchmark (prints figures, asserts nothing): kernel compute vs. browser draw.

For outlines that give ~3k, ~10k and ~50k-vertex models it prints

1. the kernel-side compute of ``creator_nb.pipelines.sketch.modeling.from_strokes`` on the app's strokes,
   per step (contour, triangulate, inflate, smooth, texture) and in total;
2. the browser side, in a real JupyterLab in headless Chromium (the e2e harness of
   ``tests/e2e/conftest.py``):

   - *set -> drawn*: from assigning the precomputed model to ``app.scene`` in the kernel
     to the first WebGL draw call that draws it (and the animation frame after it),
     split into the kernel's own share (building and sending the widgets' messages)
     and the rest (transfer, deserialisation, upload, draw);
   - *click -> drawn*: from the Make 3D click in the page to the same point, with the
     kernel's busy time for the click taken from its IOPub status messages
     (only when the app lets the kernel set the model size; see ``--size-expr``).

"Drawn" is detected by a WebGL hook injected before the page's scripts: it records the
time of every ``drawElements``/``drawArrays`` call with at least ``0.8 * n_vertices``
elements, and the next ``requestAnimationFrame`` after the first one.  A screenshot of
the viewport then confirms the model is visible.  All times are wall-clock epoch times
on one machine, so kernel and page clocks agree.

Target: at every size up to 50k vertices the compute from strokes to a textured model
takes at most half the time the browser needs to receive and draw it (compute/browser
<= 0.5); the last table prints each step's time and that ratio per size.

Run::

    python benchmarks/bench_browser.py                  # sizes 3000,10000,25000,50000
    python benchmarks/bench_browser.py --sizes 10000 --repeats 9
    python benchmarks/bench_browser.py --notebooks /some/dir   # another app.ipynb
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from tests.e2e.conftest import (  # noqa: E402
    LabServer,
    NOTEBOOKS_DIR,
    changed_fraction,
    draw_stroke,
    find_chromium,
    launch_chromium,
    new_page,
    open_notebook,
    screenshot,
    shape_points,
    on_screen,
    wait_until,
    wait_visible,
)

STEPS = ("image", "contour", "triangulate", "inflate", "smooth", "texture")

#: Records big WebGL draws (count >= window.__drawMin) with epoch-ms timestamps.
DRAW_HOOK = """
(() => {
  const now = () => performance.timeOrigin + performance.now();
  window.__drawMin = Infinity;
  window.__draws = [];
  window.__frameAfter = null;
  window.__clicks = [];
  const note = (count) => {
    if (count < window.__drawMin) return;
    window.__draws.push([now(), count]);
    if (window.__draws.length === 1) {
      requestAnimationFrame(() => { window.__frameAfter = now(); });
    }
  };
  for (const C of [window.WebGLRenderingContext, window.WebGL2RenderingContext]) {
    if (!C) continue;
    const de = C.prototype.drawElements, da = C.prototype.drawArrays;
    C.prototype.drawElements = function (mode, count, type, offset) {
      note(count); return de.apply(this, arguments);
    };
    C.prototype.drawArrays = function (mode, first, count) {
      note(count); return da.apply(this, arguments);
    };
  }
  document.addEventListener('click', (ev) => {
    // count only the draws after the click (a late frame of the cleared view is not the new model)
    if (ev.target.closest && ev.target.closest('.creator-make3d')) {
      window.__clicks.push(now()); window.__draws = []; window.__frameAfter = null;
    }
  }, true);
})();
"""

KERNEL_SETUP = """
import time as _bt, json as _bj
from creator_nb.pipelines.sketch.modeling import from_strokes as _b_from_strokes
_bench = {}
def _bench_kwargs():
    # the arguments the app's Make 3D passes to from_strokes (as far as it has them)
    kw = {}
    if hasattr(app, 'sketch') and hasattr(app.sketch, 'image'):
        kw['image'] = app.sketch.image()
    else:
        kw['canvas_size'] = (app.scene.canvas_width, app.scene.canvas_height)
    for name in ('inflation', 'thickness', 'holes', 'sides'):
        if hasattr(getattr(app, name, None), 'value'):
            kw[name] = getattr(app, name).value
    return kw
def _bench_compute(n, repeats):
    runs = []
    for _ in range(repeats):
        t = _bt.perf_counter()
        kw = _bench_kwargs()   # rendering the drawing is part of the app's compute
        t_img = _bt.perf_counter() - t
        m = _b_from_strokes(list(app.scene.strokes), target_vertices=n, **kw)
        runs.append((_bt.perf_counter() - t, t_img, m))
    runs.sort(key=lambda r: r[0])
    dt, t_img, m = runs[len(runs) // 2]
    _bench[n] = m
    steps = dict(m.meta.get('timings', {}))
    steps['image'] = t_img
    return {'total': dt, 'steps': steps, 'nv': int(len(m.V)), 'nf': int(len(m.F))}
def _bench_size_expr():
    # a statement template that makes Make 3D build ~{n} vertices, or None
    try:
        from creator_nb.widgets.app import DETAIL_LEVELS  # noqa: F401
    except ImportError:
        return None
    if not hasattr(app, 'detail'):
        return None
    return ("from creator_nb.widgets.app import DETAIL_LEVELS as _BD; "
            "app.detail.value = next(k for k, v in _BD.items() if v == {n})")
def _bench_has_level(n):
    try:
        from creator_nb.widgets.app import DETAIL_LEVELS
    except ImportError:
        return False
    return n in DETAIL_LEVELS.values()
def _bench_set(n):
    t0 = _bt.time()
    app.scene.set_models([_bench[n]])
    return [t0, _bt.time()]
"""


def _page_reset(page: Any, draw_min: float) -> None:
    page.evaluate(
        "(m) => { window.__drawMin = m; window.__draws = []; window.__frameAfter = null;"
        " window.__clicks = []; }",
        draw_min,
    )


def _wait_drawn(page: Any, timeout: float) -> dict:
    """Wait (bounded) for the hook to see the big draw and the frame after it."""
    return wait_until(
        lambda: page.evaluate(
            "() => window.__frameAfter ? {first: window.__draws[0][0], count: window.__draws[0][1],"
            " frame: window.__frameAfter, clicks: window.__clicks} : null"
        ),
        timeout,
        0.01,
        "the model's WebGL draw",
    )


def _clear_viewport(run: Any, page: Any) -> None:
    run.kernel.run("app.scene.set_models([])")
    page.wait_for_timeout(400)


def _kernel_busy(run: Any, since: float, until: float) -> float | None:
    """Longest kernel busy interval for a comm message between two epoch times."""
    msgs = run.kernel.drain_iopub()
    busy: dict[str, float] = {}
    best = None
    for m in msgs:
        if m["msg_type"] != "status" or m["parent_header"].get("msg_type") != "comm_msg":
            continue
        pid = m["parent_header"].get("msg_id")
        t = m["header"]["date"].timestamp()
        if m["content"]["execution_state"] == "busy":
            busy[pid] = t
        elif pid in busy and since - 1 <= busy[pid] <= until:
            dt = t - busy[pid]
            best = dt if best is None or dt > best else best
    return best


def bench(sizes: list[int], repeats: int, notebooks: Path, size_expr: str | None, timeout: float) -> None:
    """Run the benchmark and print its tables."""
    chromium = find_chromium()
    if not chromium:
        sys.exit("chromium not found: run scripts/ensure_chromium.sh")
    t_start = time.monotonic()
    with LabServer(notebooks=notebooks) as server, launch_chromium(chromium) as browser:
        context, page, errors = new_page(browser, init_scripts=(DRAW_HOOK,))
        run = open_notebook(page, server, "app.ipynb", errors, timeout=180)
        try:
            for sel in (".creator-sketch", ".creator-viewport", ".creator-clear"):
                wait_visible(page, sel, timeout=60)
            on_screen(page, ".creator-sketch").scroll_into_view_if_needed()
            on_screen(page, ".creator-clear").click()
            wait_until(lambda: run.kernel.eval("len(app.scene.strokes) == 0"), 30, 0.2, "Clear")
            box = on_screen(page, ".creator-sketch").bounding_box()
            r = 0.4 * min(box["width"], box["height"])
            draw_stroke(page, ".creator-sketch", shape_points(box["width"] / 2, box["height"] / 2, r, 90, star=True))
            wait_until(lambda: run.kernel.eval("len(app.scene.strokes) == 1"), 30, 0.2, "the stroke")
            run.kernel.run(KERNEL_SETUP)
            if size_expr == "auto":
                size_expr = run.kernel.eval("_bench_size_expr()")
                if size_expr is None:
                    print("# the app has no model-size setting: no click->drawn column")
            load = " ".join(f"{x:.1f}" for x in os.getloadavg())
            print(
                f"# harness up in {time.monotonic() - t_start:.1f} s; chromium {chromium};"
                f" {os.cpu_count()} cores, load average {load} (other work skews the figures)",
                flush=True,
            )

            compute: dict[int, dict] = {}
            browser_rows: dict[int, dict] = {}
            for n in sizes:
                compute[n] = c = run.kernel.eval(f"_bench_compute({n}, {repeats})", timeout=600)
                draw_min = 0.8 * c["nv"]
                sets, kshare, counts, visible = [], [], [], True
                for _ in range(repeats):
                    _clear_viewport(run, page)
                    before = screenshot(page, ".creator-viewport")
                    _page_reset(page, draw_min)
                    t0, t1 = run.kernel.eval(f"_bench_set({n})", timeout=timeout)
                    d = _wait_drawn(page, timeout)
                    sets.append(d["frame"] / 1000 - t0)
                    counts.append(d["count"])
                    kshare.append(t1 - t0)
                    page.wait_for_timeout(200)
                    after = screenshot(page, ".creator-viewport")
                    visible = visible and changed_fraction(before, after) > 0.01
                row = {
                    "set_drawn": statistics.median(sets),
                    "kernel_send": statistics.median(kshare),
                    "visible": visible,
                    "draw_count": max(counts),
                }
                if size_expr and run.kernel.eval(f"_bench_has_level({n})"):
                    clicks, busy, click_steps = [], [], []
                    for _ in range(repeats):
                        run.kernel.run(size_expr.format(n=n))
                        _clear_viewport(run, page)
                        run.kernel.drain_iopub()
                        _page_reset(page, draw_min)
                        on_screen(page, ".creator-make3d").click()
                        d = _wait_drawn(page, timeout)
                        t_click = d["clicks"][0] / 1000 if d["clicks"] else None
                        if t_click is None:
                            continue
                        clicks.append(d["frame"] / 1000 - t_click)
                        wait_until(lambda: run.kernel.eval("True"), 60, 0.1, "kernel idle")
                        b = _kernel_busy(run, t_click, d["frame"] / 1000)
                        if b is not None:
                            busy.append(b)
                        click_steps.append(
                            run.kernel.eval("sum(app.scene.models[-1].meta.get('timings', {}).values())")
                        )
                    if clicks:
                        row["click_drawn"] = statistics.median(clicks)
                        row["click_busy"] = statistics.median(busy) if busy else float("nan")
                        row["click_compute"] = statistics.median(click_steps)
                browser_rows[n] = row
                print(f"# size {n}: done ({time.monotonic() - t_start:.0f} s)", flush=True)
        finally:
            run.close()
            with contextlib.suppress(Exception):
                context.close()

    _print_tables(sizes, repeats, compute, browser_rows)
    if errors.page_errors:
        print("\npage errors:", *errors.page_errors, sep="\n  ")


def _print_tables(sizes: list[int], repeats: int, compute: dict, rows: dict) -> None:
    """Print the compute and browser tables and the target check."""
    ms = lambda s: f"{1000 * s:8.0f}"  # noqa: E731
    print(f"\nKernel compute, from_strokes (ms, median of {repeats})")
    print(f"{'target':>7} {'V':>7} {'F':>7} " + " ".join(f"{s:>11}" for s in STEPS) + f" {'total':>8}")
    for n in sizes:
        c = compute[n]
        steps = " ".join(f"{1000 * c['steps'].get(s, float('nan')):11.0f}" for s in STEPS)
        print(f"{n:>7} {c['nv']:>7} {c['nf']:>7} {steps} {ms(c['total'])}")

    print(f"\nBrowser (ms, median of {repeats}): set = kernel assigns the model; drawn = frame after its first WebGL draw")
    head = f"{'V':>7} {'drawn/3F':>8} {'set->drawn':>10} {'kernel send':>11} {'browser':>8} {'visible':>7}"
    with_click = any("click_drawn" in rows[n] for n in sizes)
    if with_click:
        head += f" {'click->drawn':>12} {'kernel busy':>11} {'compute':>8}"
    print(head + f" {'compute/browser':>15}")
    for n in sizes:
        r, c = rows[n], compute[n]
        browser_s = r["set_drawn"] - r["kernel_send"]
        line = (
            f"{c['nv']:>7} {r['draw_count'] / (3 * c['nf']):8.2f} {ms(r['set_drawn']):>10} {ms(r['kernel_send']):>11} {ms(browser_s)}"
            f" {'yes' if r['visible'] else 'NO':>7}"
        )
        if with_click:
            if "click_drawn" in r:
                line += f" {ms(r['click_drawn']):>12} {ms(r['click_busy']):>11} {ms(r['click_compute'])}"
            else:
                line += " " * 34
        ratio = c["total"] / r["set_drawn"] if r["set_drawn"] > 0 else float("nan")
        print(line + f" {ratio:15.2f}")
    print(
        "\ndrawn/3F = elements in the detected WebGL draw call / (3 x triangles): 1.00 = the whole model."
        "\nbrowser = set->drawn minus the kernel's own send time: transfer, deserialise, upload, draw."
        "\ncompute/browser = kernel compute total / (set->drawn); the target is <= 0.5 at every size up to 50k."
    )
    print("\nPer size: each step (ms), compute total, browser (set->drawn), compute/browser")
    print(f"{'V':>7} " + " ".join(f"{s:>11}" for s in STEPS) + f" {'compute':>8} {'browser':>8} {'ratio':>6} {'<=0.5':>6}")
    worst = 0.0
    for n in sizes:
        c, r = compute[n], rows[n]
        ratio = c["total"] / r["set_drawn"] if r["set_drawn"] > 0 else float("nan")
        if c["nv"] <= 50_000 * 1.05:
            worst = max(worst, ratio)
        steps = " ".join(f"{1000 * c['steps'].get(s, float('nan')):11.0f}" for s in STEPS)
        print(f"{c['nv']:>7} {steps} {ms(c['total'])} {ms(r['set_drawn'])} {ratio:6.2f} {'yes' if ratio <= 0.5 else 'NO':>6}")
    verdict = "met" if worst <= 0.5 else "NOT met"
    print(f"target (compute/browser <= 0.5 at every size up to 50k vertices): worst ratio {worst:.2f} -> {verdict}")


def main(argv: list[str] | None = None) -> None:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="3000,10000,25000,50000", help="target vertex counts, comma-separated")
    ap.add_argument("--repeats", type=int, default=5, help="runs per size (median printed)")
    ap.add_argument("--notebooks", type=Path, default=NOTEBOOKS_DIR, help="folder holding app.ipynb")
    ap.add_argument(
        "--size-expr",
        default="auto",
        help="kernel statement that makes Make 3D build ~{n} vertices, e.g. 'app.target_vertices = {n}'"
        " (default: use the app's detail dropdown; 'none' to skip the click->drawn column)",
    )
    ap.add_argument("--timeout", type=float, default=180, help="bound on each wait, seconds")
    a = ap.parse_args(argv)
    size_expr = None if a.size_expr.lower() == "none" else a.size_expr
    bench([int(s) for s in a.sizes.split(",")], a.repeats, a.notebooks, size_expr, a.timeout)


if __name__ == "__main__":
    main()
