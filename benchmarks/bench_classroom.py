"""Benchmark (prints figures, asserts nothing): a class on one Voila server.

N students open the classroom app at once: one Voila server started as `make voila` starts it
(classroom/voila.json: preheated kernels, the offline template, culling), one headless Chromium
with N pages of 1024 x 768 (tests/e2e's harness). Each student waits for the app (the 3-D view
and the drawing canvas on screen: *usable*), then clears the example, draws an outline with the
mouse and presses *Make 3D* (*first model*: the status line reports the new model). Then every
page closes as a tab does (its ``beforeunload`` runs, which asks the server to shut its kernel).

Printed per N: time to a usable app and to the first model (median, worst), failures (pages
that never showed the app, or showed the "did not start" notice), bad requests (failed, >= 400,
or leaving 127.0.0.1), the server's memory (server process + kernels) with every page open,
kernels left a few seconds after the pages closed (the preheated pool, refilled, is counted
apart), and who used the CPU meanwhile: the browser (which on a real class runs on the students'
machines, not on the server), the kernels and the Voila server, as shares of the machine.

Reference in the same run (``--reference``): the stock server the project used before,
``voila notebooks/classroom.ipynb`` with Voila's lab template and no configuration (a kernel
started and the notebook run when a page asks; no culling; the CDN font links; the shutdown
request refused).

``--flow`` adds one student's whole drawing-to-animation flow (draw, Make 3D, Rig with the nine
template joints, Make it move, play) and prints that kernel's memory (the README's figure).

Run::

    python benchmarks/bench_classroom.py                    # N = 1, 5, 10
    python benchmarks/bench_classroom.py --n 5 --reference  # with the stock server beside it
    python benchmarks/bench_classroom.py --quick            # N = 1 smoke run
"""
from __future__ import annotations

import argparse
import asyncio
import contextlib
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from tests.e2e.conftest import CHROMIUM_ARGS, INIT_SCRIPT, LOOPBACK_HOSTS, find_chromium  # noqa: E402
from tests.e2e.voila_server import VoilaServer, rss_mb  # noqa: E402

VIEW = ".creator-viewport canvas"
SKETCH = ".creator-sketch"
#: The longest a student waits for the app before the page counts as failed (s).
CAP = 900.0


def machine() -> str:
    """One line about the machine and its load."""
    load = " ".join(Path("/proc/loadavg").read_text().split()[:3]) if Path("/proc/loadavg").exists() else "?"
    return f"{platform.machine()}, {os.cpu_count()} cores, load {load}"


# --------------------------------------------------------------------------- CPU accounting


def _children() -> dict[int, int]:
    """pid -> parent pid of every process."""
    out = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            with contextlib.suppress(OSError, IndexError, ValueError):
                out[int(entry.name)] = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
    return out


def _descendants(root: int, parents: dict[int, int]) -> set[int]:
    kids, frontier = set(), {root}
    while frontier:
        frontier = {p for p, pp in parents.items() if pp in frontier} - kids
        kids |= frontier
    return kids


def _cpu(pid: int) -> float:
    try:
        f = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


class CpuMeter:
    """CPU seconds of the browser, the kernels and the server (sampled: processes come and go)."""

    def __init__(self, server: VoilaServer):
        self.server = server
        self.last: dict[int, float] = {}
        self.used = {"browser": 0.0, "kernels": 0.0, "server": 0.0}
        self.t0 = time.monotonic()
        self._baseline = True

    def sample(self) -> None:
        """Add the CPU used since the last sample; a process born meanwhile counts whole."""
        parents = _children()
        kernels = set(self.server.kernel_pids())
        server_tree = _descendants(self.server.proc.pid, parents) | {self.server.proc.pid}
        for pid in _descendants(os.getpid(), parents):
            kind = "kernels" if pid in kernels else "server" if pid in server_tree else "browser"
            now = _cpu(pid)
            prev = self.last.get(pid, now if self._baseline else 0.0)
            self.used[kind] += max(0.0, now - prev)
            self.last[pid] = now
        self._baseline = False

    def shares(self) -> dict:
        wall = time.monotonic() - self.t0
        cap = wall * (os.cpu_count() or 1)
        return {k: v / cap for k, v in self.used.items()} | {"wall": wall}


# --------------------------------------------------------------------------- one student


async def student(browser, url: str, i: int, cap: float, first_model: bool, bad: list) -> dict:
    """One student's page: open, wait for the app, draw and Make 3D; returns the times (s from opening)."""
    from urllib.parse import urlsplit

    ctx = await browser.new_context(viewport={"width": 1024, "height": 768}, device_scale_factor=1)
    await ctx.add_init_script(INIT_SCRIPT)
    page = await ctx.new_page()

    def on_request(r):
        u = urlsplit(r.url)
        if u.scheme in ("http", "https", "ws", "wss") and u.hostname not in LOOPBACK_HOSTS:
            bad.append(f"page {i}: leaves 127.0.0.1: {r.url}")
    page.on("request", on_request)
    page.on("requestfailed", lambda r: "ERR_ABORTED" in (r.failure or "") or bad.append(f"page {i}: failed: {r.url} {r.failure}"))
    page.on("response", lambda r: r.status >= 400 and bad.append(f"page {i}: HTTP {r.status} {r.url}"))
    out = {"page": i, "usable": None, "first_model": None, "failure": None, "warned": False, "ctx": ctx,
           "page_obj": page}
    t0 = time.monotonic()
    try:
        await page.goto(url, timeout=cap * 1000, wait_until="commit")
        # the app, or the page's notice that it will not come (a "slow" notice is only a warning)
        app = asyncio.ensure_future(page.wait_for_selector(f"{VIEW} >> visible=true", timeout=cap * 1000))
        failed = asyncio.ensure_future(page.wait_for_selector("#creator-watchdog[data-kind=failed] >> visible=true",
                                                              timeout=cap * 1000))
        await asyncio.wait([app, failed], return_when=asyncio.FIRST_COMPLETED)
        for task in (app, failed):
            task.cancel()
        if await page.locator("#creator-watchdog[data-kind=failed] >> visible=true").count():
            out["failure"] = "the page says: " + (await page.locator(".creator-watchdog-text").text_content()).strip()
            return out
        out["warned"] = await page.evaluate("() => !!document.querySelector('#creator-watchdog[data-kind=slow]')")
        await page.wait_for_selector(f"{SKETCH} >> visible=true", timeout=cap * 1000)
        out["usable"] = time.monotonic() - t0
        if not first_model:
            return out
        status = page.locator(".creator-status >> visible=true").first
        await page.locator("button >> visible=true", has_text="Clear drawing").first.click()
        box = await page.locator(f"{SKETCH} >> visible=true").first.bounding_box()
        scale = box["width"] / 600.0
        t = np.linspace(0, 2 * np.pi, 60)
        pts = np.column_stack([300 + 100 * np.cos(t), 225 + 120 * np.sin(t)]) * scale
        await page.mouse.move(box["x"] + pts[0][0], box["y"] + pts[0][1])
        await page.mouse.down()
        for x, y in pts[1:]:
            await page.mouse.move(box["x"] + x, box["y"] + y)
        await page.mouse.up()
        before = (await status.text_content()) or ""
        await page.wait_for_timeout(300)
        await page.locator("button >> visible=true", has_text="Make 3D").first.click()
        deadline = time.monotonic() + cap
        while time.monotonic() < deadline:
            text = (await status.text_content()) or ""
            if text != before and "Made a model" in text:
                out["first_model"] = time.monotonic() - t0
                break
            if "⚠" in text:
                out["failure"] = f"Make 3D failed: {text.strip()[:120]}"
                break
            await asyncio.sleep(0.25)
        else:
            out["failure"] = "no model after Make 3D"
    except Exception as exc:  # noqa: BLE001 - a failed page is a figure, not a crash
        out["failure"] = f"{type(exc).__name__}: {str(exc).splitlines()[0][:160]}"
    return out


async def _class(url: str, n: int, server: VoilaServer, first_model: bool, cap: float) -> dict:
    from playwright.async_api import async_playwright

    bad: list[str] = []
    meter = CpuMeter(server)
    async with async_playwright() as pw:
        browser = await pw.chromium.launch(executable_path=find_chromium(install=False), args=CHROMIUM_ARGS,
                                           headless=True)
        meter.sample()
        tasks = [asyncio.ensure_future(student(browser, url, i, cap, first_model, bad)) for i in range(n)]
        while not all(t.done() for t in tasks):
            meter.sample()
            await asyncio.sleep(1.0)
        results = [t.result() for t in tasks]
        meter.sample()
        memory_open = server.memory_mb()
        shares = meter.shares()
        # close the pages as tabs close: beforeunload runs (it asks the server to shut the kernel)
        for r in results:
            with contextlib.suppress(Exception):
                await r["page_obj"].close(run_before_unload=True)
        await asyncio.sleep(5.0)
        for r in results:
            with contextlib.suppress(Exception):
                await r["ctx"].close()
        await browser.close()
    return {"results": results, "bad": bad, "memory_open": memory_open, "shares": shares}


def _ready_kernels(server: VoilaServer, want: int, cap: float = 1800.0) -> float:
    """Wait until ``want`` kernels hold the notebook's ``app`` (Voila ran the notebook in each: the pool
    is warm); return the seconds waited."""
    from jupyter_client import BlockingKernelClient

    t0, done = time.monotonic(), set()
    while time.monotonic() - t0 < cap and len(done) < want:
        for f in server.connections.glob("*/kernel-*.json"):
            if f in done:
                continue
            kc = BlockingKernelClient(connection_file=str(f))
            try:
                kc.load_connection_file()
                kc.start_channels()
                reply = kc.execute("", silent=True, store_history=False, reply=True, timeout=cap,
                                   user_expressions={"app": "'app' in globals()"})
                if reply["content"]["user_expressions"]["app"].get("data", {}).get("text/plain") == "True":
                    done.add(f)   # the notebook's cell has run (a probe may reach a new kernel before Voila)
            except Exception:  # noqa: BLE001 - not started yet: try again
                pass
            finally:
                kc.stop_channels()
        time.sleep(0.5)
    return time.monotonic() - t0


def run_class(n: int, reference: bool = False, first_model: bool = True, cap: float = CAP,
              pool: int | None = None) -> dict:
    """One class of ``n`` students against a fresh server (ours, or the stock one with ``reference``)."""
    if reference:
        extra = ("--VoilaConfiguration.template=lab", "--VoilaConfiguration.preheat_kernel=False")
        server = VoilaServer(extra=extra, classroom=False)
    else:
        server = VoilaServer(extra=(f"--VoilaConfiguration.default_pool_size={pool if pool is not None else n}",))
    with server:
        warm = _ready_kernels(server, 0 if reference else (pool if pool is not None else n))
        before = len(server.kernel_pids())
        out = asyncio.run(_class(server.url, n, server, first_model, cap))
        left = len(server.kernel_pids())
        out.update(n=n, reference=reference, warm_s=warm, pooled_before=before, kernels_left=left,
                   shutdowns=server.log_text().count("Kernel shutdown"), refused=server.log_text().count("403 POST"),
                   memory_closed=server.memory_mb())
    return out


def report(r: dict) -> str:
    ok = [x for x in r["results"] if x["failure"] is None]
    usable = [x["usable"] for x in r["results"] if x["usable"] is not None]
    model = [x["first_model"] for x in r["results"] if x["first_model"] is not None]
    fails = [f"page {x['page']}: {x['failure']}" for x in r["results"] if x["failure"]]
    med = lambda v: f"{statistics.median(v):6.1f} s / worst {max(v):6.1f} s" if v else "     -"  # noqa: E731
    k = r["memory_open"]["kernels"]
    s = r["shares"]
    lines = [
        f"{'stock voila (reference)' if r['reference'] else 'classroom (make voila)'}: N = {r['n']}"
        + ("" if r["reference"] else f", pool warmed in {r['warm_s']:.0f} s with {r['pooled_before']} kernels"),
        f"  usable app      median {med(usable)}",
        f"  first model     median {med(model)}",
        f"  failures        {len(r['results']) - len(ok)} of {len(r['results'])}" + ("".join(f"\n    {f}" for f in fails))
        + f"; {sum(bool(x.get('warned')) for x in r['results'])} pages said 'taking very long' before the app came",
        f"  bad requests    {len(r['bad'])}" + "".join(f"\n    {b}" for b in sorted(set(r["bad"]))[:8]),
        f"  memory, open    server {r['memory_open']['server']:.0f} MB + {len(k)} kernels "
        f"{sum(k.values()):.0f} MB (median kernel {statistics.median(k.values()) if k else 0:.0f} MB)",
        f"  after closing   {r['kernels_left']} kernels left ({r['shutdowns']} shut down by their pages, "
        f"{r['refused']} shutdown requests refused); memory {r['memory_closed']['total']:.0f} MB",
        f"  CPU over {s['wall']:.0f} s (share of the machine's {os.cpu_count()} cores): browser {s['browser']:.1%}, "
        f"kernels {s['kernels']:.1%}, voila server {s['server']:.1%}; the rest went to other processes",
    ]
    return "\n".join(lines)


# --------------------------------------------------------------------------- one student's whole flow


def flow_memory() -> dict:
    """One student draws, makes 3D, rigs, animates and plays; the kernel's memory before and after (MB)."""
    from tests.e2e.conftest import KernelProbe, draw_stroke, launch_chromium, new_page, on_screen, wait_until, wait_visible
    from tests.e2e.test_layout_voila import JOINTS, PROJECT, _page_xy, page_kernel

    with VoilaServer(extra=("--VoilaConfiguration.default_pool_size=1",)) as server, launch_chromium() as browser:
        _ready_kernels(server, 1)
        ctx, page, _ = new_page(browser, width=1024, height=768)
        page.goto(server.url, timeout=CAP * 1000)
        wait_visible(page, VIEW, timeout=CAP)
        kernel: KernelProbe = page_kernel(page, server)
        pid = kernel.eval("__import__('os').getpid()")
        at_start = rss_mb(pid)
        kernel.run(PROJECT)
        on_screen(page, "button", has_text="Clear drawing").click()
        box = on_screen(page, SKETCH).bounding_box()
        scale = box["width"] / 600.0
        t = np.linspace(0, 2 * np.pi, 90)
        draw_stroke(page, SKETCH, [tuple(p) for p in np.column_stack([300 + 110 * np.cos(t), 230 + 150 * np.sin(t)]) * scale])
        wait_until(lambda: kernel.eval("len(app.scene.strokes)") == 1, 60, 0.2, "the stroke")
        on_screen(page, "button", has_text="Make 3D").click()
        wait_until(lambda: kernel.eval("len(app.scene.models) == 1 and app.scene.models[0].n_vertices != 3043"), 300, 0.5,
                   "the model")
        on_screen(page, ".lm-TabBar-tab", has_text="Rig").click()
        wait_visible(page, ".creator-rig-panel", timeout=120)
        for k, name in enumerate(JOINTS):
            x, y = _page_xy(on_screen(page, VIEW).bounding_box(), kernel.eval(f"_joint_ndc({name!r})"))
            page.mouse.click(x, y)
            wait_until(lambda: kernel.eval("len(app.rig_panel.placed)") >= k + 1, 60, 0.2, name)
        on_screen(page, ".creator-rig").click()
        wait_until(lambda: kernel.eval("app.scene.models[0].W is not None"), 300, 0.5, "the rig")
        on_screen(page, ".lm-TabBar-tab", has_text="Animate").click()
        wait_visible(page, ".creator-animate-panel", timeout=120)
        on_screen(page, ".creator-animate-panel button", has_text="Make it move").click()
        wait_until(lambda: kernel.eval("app.animate_panel.clip is not None"), 120, 0.2, "the clip")
        on_screen(page, ".creator-timeline-play").click()
        wait_until(lambda: kernel.eval("app.scene.playing"), 60, 0.2, "playing")
        page.wait_for_timeout(3000)
        after = rss_mb(pid)
        widgets = kernel.eval("len(__import__('ipywidgets').widgets.widget._instances)")
        kernel.close()
        ctx.close()
    return {"at_start_mb": at_start, "after_flow_mb": after, "widgets_after_flow": widgets}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="*", default=[1, 5, 10], help="class sizes (default 1 5 10)")
    ap.add_argument("--reference", action="store_true", help="also the stock Voila server, same N")
    ap.add_argument("--reference-only", action="store_true", help="only the stock Voila server")
    ap.add_argument("--pool", type=int, default=None, help="preheated kernels (default: N, the class)")
    ap.add_argument("--usable-only", action="store_true", help="do not draw and Make 3D")
    ap.add_argument("--flow", action="store_true", help="one student's full flow and its kernel's memory")
    ap.add_argument("--quick", action="store_true", help="N = 1 smoke run")
    a = ap.parse_args(argv)
    ns = [1] if a.quick else a.n
    print(f"# {machine()}")
    for n in ns:
        if not a.reference_only:
            print(report(run_class(n, first_model=not a.usable_only, pool=a.pool)), flush=True)
        if a.reference or a.reference_only:
            print(report(run_class(n, reference=True, first_model=not a.usable_only)), flush=True)
        print(f"# {machine()}", flush=True)
    if a.flow:
        m = flow_memory()
        print(f"one student's kernel: {m['at_start_mb']:.0f} MB when the app is up, {m['after_flow_mb']:.0f} MB after "
              f"draw, Make 3D, Rig, Make it move and play ({m['widgets_after_flow']} widgets)")
        print(f"# {machine()}")


if __name__ == "__main__":
    main()
