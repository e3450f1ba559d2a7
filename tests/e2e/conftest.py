"""End-to-end harness: a real JupyterLab server, headless Chromium and a kernel probe.

The pieces are plain classes (usable from ``benchmarks/bench_browser.py`` too) plus
session-scoped pytest fixtures that wrap them:

- :class:`LabServer` starts ``jupyter lab`` on 127.0.0.1, a free port and a fixed token,
  with ``--LabApp.expose_app_in_browser=True`` so a page can drive ``window.jupyterapp``.
  Its root dir is a temporary copy of the repository's ``notebooks/`` folder, and its
  runtime, settings and workspace dirs are temporary too, so nothing lands in the repo
  or in the user's home.  The repository root is put on the kernel's ``PYTHONPATH``.
- :func:`launch_chromium` launches Debian's ``chromium`` through Playwright (never
  ``playwright install``) with the flags measured in shared/docs/widget-stack-facts.md.
- :func:`open_notebook` opens a notebook in the page, runs all cells, waits until the
  kernel is idle and every code cell has run, fails on error outputs, and returns a
  :class:`NotebookRun` holding a :class:`KernelProbe`: a second
  ``jupyter_client.BlockingKernelClient`` on the same kernel, to read kernel state.
- :class:`PageErrors` records uncaught page errors and console errors.
- :func:`watch_requests` (on every page :func:`new_page` makes) records failed requests, responses
  >= 400 and requests to hosts other than 127.0.0.1; the autouse fixture :func:`no_bad_requests`
  fails the test during which any arrived, with the list (an offline classroom has no CDN).

Every wait is bounded by a timeout so nothing hangs CI; teardown shuts the server and
its kernels down and kills, by pid, any of our processes still alive.
"""

from __future__ import annotations

import ast
import contextlib
import io
import json
import math
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np
import pytest
import requests
from PIL import Image

REPO_ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS_DIR = REPO_ROOT / "notebooks"
ENSURE_CHROMIUM = REPO_ROOT / "scripts" / "ensure_chromium.sh"

#: Flags measured to work with Debian's chromium (software WebGL via SwiftShader).
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

#: Console errors that are known to be harmless (offline fetches, favicon, ...).
HARMLESS_CONSOLE = [
    re.compile(p, re.I)
    for p in (
        r"Failed to load resource",  # offline fetches (fonts, news, favicon)
        r"net::ERR_",
        r"favicon",
        r"announcements|news",
        r"lab/api/(translations|listings|extensions)",
    )
]


#: Console errors from known pythreejs 2.4 quirks, with the fix: warned about, not failed on.
KNOWN_QUIRKS = {
    # A DirectionalLight whose `shadow` is left uninitialised fails to set its state
    # (measured: a `target` does not matter, a shadow object removes the error).
    "Error setting state: t.on is not a function": (
        "give every DirectionalLight shadow=DirectionalLightShadow() (or do not put lights"
        " in a camera's children)"
    ),
}


# --------------------------------------------------------------------------- utils


def free_port() -> int:
    """Return a TCP port on 127.0.0.1 that is free right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until(
    predicate: Callable[[], Any], timeout: float, interval: float = 0.1, what: str = "condition"
) -> Any:
    """Poll ``predicate`` until it returns a truthy value; raise ``TimeoutError`` after ``timeout`` s.

    Returns the truthy value.  Exceptions from the predicate count as "not yet" and the
    last one is reported on timeout.
    """
    deadline = time.monotonic() + timeout
    last_exc: BaseException | None = None
    while True:
        try:
            value = predicate()
            if value:
                return value
        except Exception as exc:  # noqa: BLE001 - reported on timeout
            last_exc = exc
        if time.monotonic() > deadline:
            msg = f"timed out after {timeout:.0f} s waiting for {what}"
            if last_exc is not None:
                msg += f" (last error: {last_exc!r})"
            raise TimeoutError(msg)
        time.sleep(interval)


def wait_progressing(
    predicate: Callable[[], Any], progress: Callable[[], Any], stall: float, cap: float,
    interval: float = 0.25, what: str = "condition",
) -> Any:
    """Poll ``predicate`` until truthy, for as long as ``progress()`` keeps changing.

    On a busy machine a notebook may take minutes to run while it is clearly working; a fixed
    clock fails it. This waits until ``stall`` seconds pass with the same ``progress()`` value
    (nothing moved: the kernel used no CPU, no cell started or finished), or ``cap`` seconds in
    all, whichever comes first. ``predicate``'s exceptions propagate (a cell error is final).
    """
    t0 = time.monotonic()
    last, moved = None, t0
    while True:
        value = predicate()
        if value:
            return value
        now = time.monotonic()
        sign = progress()
        if sign != last:
            last, moved = sign, now
        if now - moved > stall or now - t0 > cap:
            why = (f"no progress for {now - moved:.0f} s" if now - moved > stall
                   else f"still working after {cap:.0f} s")
            raise TimeoutError(f"{why} waiting for {what} (last sign of progress: {last!r})")
        time.sleep(interval)


_KERNEL_PIDS: dict[str, list[int]] = {}


def kernel_cpu_seconds(kernel_id: str) -> float:
    """CPU seconds used so far by the kernel process whose connection file names ``kernel_id`` (0 if none).

    The process is looked up in /proc once per kernel (a poll loop calls this four times a second)."""
    total = 0.0
    tick = os.sysconf("SC_CLK_TCK")
    if not _KERNEL_PIDS.get(kernel_id):
        _KERNEL_PIDS[kernel_id] = _pids_with_cmdline(f"kernel-{kernel_id}.json")
    for pid in _KERNEL_PIDS[kernel_id]:
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / tick
        except (OSError, IndexError, ValueError):
            continue
    return total


def find_chromium(install: bool = True) -> str | None:
    """Path of Debian's ``chromium``; run scripts/ensure_chromium.sh once if it is missing."""
    path = shutil.which("chromium")
    if path or not install or not ENSURE_CHROMIUM.exists():
        return path
    try:
        subprocess.run(["bash", str(ENSURE_CHROMIUM)], check=False, timeout=1800)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return shutil.which("chromium")


def _strip_ansi(text: str) -> str:
    """``text`` without ANSI colour codes (kernel tracebacks)."""
    return re.sub(r"\x1b\[[0-9;]*m", "", text)


def _pids_with_cmdline(fragment: str) -> list[int]:
    """Pids of processes whose command line contains ``fragment`` (a unique temp path)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if fragment in cmd:
            pids.append(int(entry.name))
    return pids


# --------------------------------------------------------------------------- server


class LabServer:
    """A JupyterLab server in a subprocess, on 127.0.0.1 with a fixed token.

    Parameters
    ----------
    notebooks : Path
        Folder copied into a fresh temporary root dir (default: the repo's ``notebooks/``).
    workdir : Path, optional
        Where the temporary root/runtime/settings dirs go (default: a new temp dir).
    extra_files : dict, optional
        ``{relative path: text}`` written into the root dir after the copy.
    """

    def __init__(
        self,
        notebooks: Path = NOTEBOOKS_DIR,
        workdir: Path | None = None,
        extra_files: dict[str, str] | None = None,
    ) -> None:
        self._own_workdir = workdir is None
        self.workdir = Path(workdir or tempfile.mkdtemp(prefix="creator-e2e-"))
        self.root_dir = self.workdir / "root"
        self.runtime_dir = self.workdir / "runtime"
        self.log_path = self.workdir / "jupyter-lab.log"
        self.port = free_port()
        self.token = uuid.uuid4().hex
        self.proc: subprocess.Popen | None = None
        self._log = None
        if Path(notebooks).is_dir():
            shutil.copytree(
                notebooks,
                self.root_dir,
                ignore=shutil.ignore_patterns(".ipynb_checkpoints", "__pycache__"),
            )
        else:
            self.root_dir.mkdir(parents=True)
        for rel, text in (extra_files or {}).items():
            target = self.root_dir / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(text)
        self.runtime_dir.mkdir(parents=True, exist_ok=True)
        # No "get Jupyter news?" toast over the page.
        notif = self.workdir / "lab-settings" / "@jupyterlab" / "apputils-extension"
        notif.mkdir(parents=True, exist_ok=True)
        (notif / "notification.jupyterlab-settings").write_text(
            json.dumps({"fetchNews": "false", "checkForUpdates": False})
        )
        # No autosave: Lab saves an open notebook every 120 s, outputs and all. A notebook open that
        # long (a slow run on a busy machine) was saved with its widget views; the next test that
        # opened it rendered those views before its own run replaced them, and the browser logged
        # "widget model not found" for each (their models lived in the previous kernel).
        docs = self.workdir / "lab-settings" / "@jupyterlab" / "docmanager-extension"
        docs.mkdir(parents=True, exist_ok=True)
        (docs / "plugin.jupyterlab-settings").write_text(json.dumps({"autosave": False}))

    @property
    def base_url(self) -> str:
        """``http://127.0.0.1:<port>/``."""
        return f"http://127.0.0.1:{self.port}/"

    def url(self, path: str = "lab") -> str:
        """Absolute URL of ``path`` with the token as query parameter."""
        sep = "&" if "?" in path else "?"
        return f"{self.base_url}{path}{sep}token={self.token}"

    def api(self, method: str, path: str, **kw: Any) -> requests.Response:
        """Call the server's REST API (``path`` like ``api/sessions``), 10 s timeout."""
        headers = {"Authorization": f"token {self.token}"}
        return requests.request(method, self.base_url + path, headers=headers, timeout=10, **kw)

    def start(self, timeout: float = 90) -> "LabServer":
        """Start the server and wait (bounded) until ``/api/status`` answers."""
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(
            p for p in (str(REPO_ROOT), env.get("PYTHONPATH", "")) if p
        )
        env["JUPYTER_RUNTIME_DIR"] = str(self.runtime_dir)
        env["JUPYTERLAB_SETTINGS_DIR"] = str(self.workdir / "lab-settings")
        env["JUPYTERLAB_WORKSPACES_DIR"] = str(self.workdir / "lab-workspaces")
        env["IPYTHONDIR"] = str(self.workdir / "ipython")
        env["MPLBACKEND"] = "Agg"
        cmd = [
            sys.executable,
            "-m",
            "jupyterlab",
            "--allow-root",
            "--no-browser",
            "--ServerApp.open_browser=False",
            "--ServerApp.ip=127.0.0.1",
            f"--ServerApp.port={self.port}",
            "--ServerApp.port_retries=0",
            f"--IdentityProvider.token={self.token}",
            f"--ServerApp.root_dir={self.root_dir}",
            "--LabApp.expose_app_in_browser=True",
            "--LabApp.news_url=None",
            "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
            "--ServerApp.terminals_enabled=False",
        ]
        self._log = open(self.log_path, "wb")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen(
            cmd,
            cwd=self.root_dir,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )

        def ready() -> bool:
            if self.proc.poll() is not None:
                raise RuntimeError(f"jupyter lab exited early; log:\n{self.log_tail()}")
            return self.api("GET", "api/status").status_code == 200

        try:
            wait_until(ready, timeout, 0.25, "jupyter lab to answer /api/status")
        except Exception:
            self.stop()
            raise
        return self

    def log_tail(self, n: int = 60) -> str:
        """Last ``n`` lines of the server log."""
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-n:])
        except OSError:
            return ""

    def session_for(self, path: str) -> dict | None:
        """The ``/api/sessions`` entry whose notebook path is ``path``, if any."""
        for s in self.api("GET", "api/sessions").json():
            if s.get("path") == path or s.get("notebook", {}).get("path") == path:
                return s
        return None

    def connection_file(self, kernel_id: str) -> Path:
        """Connection file of a kernel of this server (in its private runtime dir)."""
        return self.runtime_dir / f"kernel-{kernel_id}.json"

    def stop(self, timeout: float = 20) -> None:
        """Shut down kernels and server; kill leftovers by pid. Idempotent."""
        if self.proc is not None and self.proc.poll() is None:
            with contextlib.suppress(Exception):
                for s in self.api("GET", "api/sessions").json():
                    self.api("DELETE", f"api/sessions/{s['id']}")
            with contextlib.suppress(Exception):
                self.api("POST", "api/shutdown")
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(self.proc.pid, signal.SIGTERM)
                try:
                    self.proc.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    with contextlib.suppress(ProcessLookupError):
                        os.killpg(self.proc.pid, signal.SIGKILL)
                    self.proc.wait(timeout=5)
        # Kernels run in their own sessions: find ours by the private runtime dir.
        for sig in (signal.SIGTERM, signal.SIGKILL):
            pids = _pids_with_cmdline(str(self.runtime_dir))
            for pid in pids:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.kill(pid, sig)
            if pids:
                time.sleep(1)
        if self._log is not None:
            self._log.close()
            self._log = None

    def cleanup(self) -> None:
        """Stop, then remove the temporary work dir if this object created it."""
        self.stop()
        if self._own_workdir:
            shutil.rmtree(self.workdir, ignore_errors=True)

    def __enter__(self) -> "LabServer":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.cleanup()


# --------------------------------------------------------------------------- kernel


class KernelError(RuntimeError):
    """An exception raised inside the kernel while probing it."""


class KernelProbe:
    """A second client on a running kernel, to read its state while a page drives it.

    ``eval(expr)`` evaluates ``expr`` in the kernel's user namespace (silently: no
    execution count, no output in the notebook) and returns it decoded from JSON.
    """

    def __init__(self, connection_file: Path, timeout: float = 30) -> None:
        from jupyter_client import BlockingKernelClient

        self.kc = BlockingKernelClient(connection_file=str(connection_file))
        self.kc.load_connection_file()
        self.kc.start_channels()
        self.kc.wait_for_ready(timeout=timeout)
        self.iopub: list[dict] = []  # status, stream and error messages seen so far
        self._errors_seen = 0

    def eval(self, expr: str, timeout: float = 60) -> Any:
        """Value of ``expr`` (must be JSON-serialisable) evaluated in the kernel."""
        wrapped = f"__import__('json').dumps({expr})"
        reply = self.kc.execute(
            "",
            silent=True,
            store_history=False,
            user_expressions={"r": wrapped},
            reply=True,
            timeout=timeout,
        )
        res = reply["content"]["user_expressions"]["r"]
        if res.get("status") != "ok":
            raise KernelError(f"{expr!r}: {res.get('ename')}: {res.get('evalue')}")
        return json.loads(ast.literal_eval(res["data"]["text/plain"]))

    def run(self, code: str, timeout: float = 120) -> None:
        """Execute ``code`` silently in the kernel; raise :class:`KernelError` on failure."""
        reply = self.kc.execute(
            code, silent=True, store_history=False, reply=True, timeout=timeout
        )
        c = reply["content"]
        if c["status"] != "ok":
            raise KernelError(f"{c.get('ename')}: {c.get('evalue')}\n" + "\n".join(c.get("traceback", [])))

    def drain_iopub(self) -> list[dict]:
        """Fetch and return pending IOPub messages (every client's traffic).

        Status, stream and error messages are also kept in :attr:`iopub`; widget
        comm traffic (which can carry large buffers) is not.
        """
        msgs = []
        while True:
            try:
                msgs.append(self.kc.get_iopub_msg(timeout=0.01))
            except Exception:  # queue.Empty
                break
        self.iopub.extend(m for m in msgs if m["msg_type"] in ("status", "stream", "error"))
        return msgs

    def errors(self) -> list[str]:
        """Tracebacks the kernel published since the last call (e.g. from widget callbacks).

        ipywidgets reports an exception in an ``on_click`` or ``observe`` callback that a
        browser event triggered as an IOPub ``error`` message; the page shows it nowhere.
        """
        self.drain_iopub()
        errs = [m for m in self.iopub if m["msg_type"] == "error"]
        new, self._errors_seen = errs[self._errors_seen :], len(errs)
        out = []
        for m in new:
            c = m["content"]
            tb = "\n".join(c.get("traceback", []))
            out.append(_strip_ansi(f"{c.get('ename')}: {c.get('evalue')}\n{tb}"))
        return out

    def close(self) -> None:
        """Stop the client's channels (the kernel keeps running)."""
        with contextlib.suppress(Exception):
            self.kc.stop_channels()


# --------------------------------------------------------------------------- browser


@dataclass
class PageErrors:
    """Uncaught page errors and console errors of a Playwright page."""

    page_errors: list[str] = field(default_factory=list)
    console_errors: list[str] = field(default_factory=list)
    _checked: tuple[int, int] = (0, 0)

    def attach(self, page: Any) -> "PageErrors":
        """Start recording on ``page``."""
        page.on("pageerror", lambda exc: self.page_errors.append(str(exc)))
        page.on(
            "console",
            lambda msg: self.console_errors.append(msg.text) if msg.type == "error" else None,
        )
        return self

    @staticmethod
    def relevant(console_errors: list[str]) -> list[str]:
        """Console errors minus known harmless ones and known pythreejs quirks."""
        return [
            e
            for e in console_errors
            if not any(p.search(e) for p in HARMLESS_CONSOLE) and not KNOWN_QUIRKS.get(e)
        ]

    @staticmethod
    def quirks(console_errors: list[str]) -> list[str]:
        """Known pythreejs quirks among ``console_errors``, each with its fix."""
        return sorted({f"{e} -> {KNOWN_QUIRKS[e]}" for e in console_errors if KNOWN_QUIRKS.get(e)})

    def check(self) -> None:
        """Fail on an uncaught page error or a console error that is not known harmless.

        Only what arrived since the previous ``check`` counts, so one failure does not
        fail every later test on the same page.  Known quirks (:data:`KNOWN_QUIRKS`) are
        issued as ``UserWarning`` instead.
        """
        import warnings

        n_page, n_console = self._checked
        page_errors, console = self.page_errors[n_page:], self.console_errors[n_console:]
        self._checked = (len(self.page_errors), len(self.console_errors))
        for q in self.quirks(console):
            warnings.warn(f"pythreejs quirk in the page: {q}", UserWarning, stacklevel=2)
        problems = [f"pageerror: {e}" for e in page_errors]
        problems += [f"console.error: {e}" for e in self.relevant(console)]
        if problems:
            raise AssertionError("browser reported errors:\n" + "\n".join(problems))


#: Silence console.debug: pythreejs logs many debug lines, and shipping each to
#: Playwright slows a page several-fold.  Errors and warnings are kept.
INIT_SCRIPT = "console.debug = function () {};"


@contextlib.contextmanager
def launch_chromium(executable: str | None = None, timeout: float = 60) -> Iterator[Any]:
    """Yield a Playwright ``Browser`` on Debian's chromium; closed (and Playwright stopped) after."""
    from playwright.sync_api import sync_playwright

    executable = executable or find_chromium()
    if not executable:
        raise RuntimeError("chromium not found (run scripts/ensure_chromium.sh)")
    with sync_playwright() as pw:
        browser = pw.chromium.launch(
            executable_path=executable, args=CHROMIUM_ARGS, headless=True, timeout=timeout * 1000
        )
        try:
            yield browser
        finally:
            with contextlib.suppress(Exception):
                browser.close()


def new_page(
    browser: Any, width: int = 1600, height: int = 1100, init_scripts: tuple[str, ...] = ()
) -> tuple[Any, Any, PageErrors]:
    """A fresh context and page with error recording; returns ``(context, page, errors)``.

    ``init_scripts`` run in the page before any of its own scripts (e.g. a WebGL hook).
    """
    context = browser.new_context(viewport={"width": width, "height": height}, device_scale_factor=1)
    context.set_default_timeout(30_000)
    for script in (INIT_SCRIPT, *init_scripts):
        context.add_init_script(script)
    page = context.new_page()
    errors = PageErrors().attach(page)
    watch_requests(page)
    return context, page, errors


# --------------------------------------------------------------------------- requests

#: Hosts a page may talk to: the test's own servers. Anything else is a request leaving the
#: machine (a CDN font, a news feed), which fails offline, in a classroom without internet.
LOOPBACK_HOSTS = {"127.0.0.1", "localhost", "[::1]", "::1"}

#: Every bad request any page saw, in order: "<what>: <method> <url>". The autouse fixture
#: :func:`no_bad_requests` fails the test during which new ones arrived, with the list.
BAD_REQUESTS: list[str] = []


def watch_requests(page: Any, sink: list[str] | None = None) -> list[str]:
    """Record ``page``'s failed requests, its responses >= 400 and its requests to non-loopback hosts.

    A request the page itself cancels (``net::ERR_ABORTED``: a poll cut short when the page or a
    widget goes away) is not a failure. ``sink`` (default :data:`BAD_REQUESTS`) receives one line each.
    """
    from urllib.parse import urlsplit

    out = BAD_REQUESTS if sink is None else sink

    def add(kind, request, detail=""):
        out.append(f"{kind}: {request.method} {request.url}" + (f" ({detail})" if detail else ""))

    def on_request(request):
        url = urlsplit(request.url)
        if url.scheme in ("http", "https", "ws", "wss") and url.hostname not in LOOPBACK_HOSTS:
            add("leaves 127.0.0.1", request)

    def on_failed(request):
        failure = request.failure or ""
        if "ERR_ABORTED" not in failure:
            add("failed", request, failure)

    def on_response(response):
        if response.status >= 400:
            add(f"HTTP {response.status}", response.request)

    page.on("request", on_request)
    page.on("requestfailed", on_failed)
    page.on("response", on_response)
    return out


_REPORTED = [0]   # how many of BAD_REQUESTS a test has already reported


@pytest.fixture(autouse=True)
def no_bad_requests() -> Iterator[None]:
    """Fail the test if a page failed a request, got a response >= 400 or left 127.0.0.1 (since the last test)."""
    yield
    # since the previous test's end: the pages a module's fixture opened for this test count too
    bad, _REPORTED[0] = BAD_REQUESTS[_REPORTED[0]:], len(BAD_REQUESTS)
    if bad:
        pytest.fail("the page made bad requests:\n" + "\n".join(dict.fromkeys(bad)), pytrace=False)


# --------------------------------------------------------------------------- notebook

_JS_PANEL = """
(path) => {
  const app = window.jupyterapp;
  if (!app || !app.shell) return null;
  for (const w of app.shell.widgets('main')) {
    if (w.context && w.context.path === path && w.sessionContext) return w;
  }
  return null;
}
"""

_JS_STATE = (
    "(path) => { const find = " + _JS_PANEL + """;
  const w = find(path);
  if (!w) return {ready: false, why: 'no panel'};
  const sess = w.sessionContext.session;
  const k = sess && sess.kernel;
  if (!k) return {ready: false, why: 'no kernel'};
  const cells = [];
  for (const c of w.content.widgets) {
    const m = c.model;
    if (m.type !== 'code') continue;
    const outs = m.outputs ? m.outputs.toJSON() : [];
    cells.push({
      count: m.executionCount,
      empty: m.sharedModel.getSource().trim() === '',
      running: m.executionState === 'running',
      errors: outs.filter(o => o.output_type === 'error')
                  .map(o => o.ename + ': ' + o.evalue + '\\n' + (o.traceback || []).join('\\n')),
    });
  }
  return {ready: true, status: k.status, connection: k.connectionStatus,
          kernelId: k.id, cells};
}"""
)


@dataclass
class NotebookRun:
    """A notebook opened and run in a page, with a probe on its kernel."""

    page: Any
    path: str
    kernel_id: str
    kernel: KernelProbe
    errors: PageErrors

    def state(self) -> dict:
        """Kernel status and per-cell execution info as seen by the page."""
        return self.page.evaluate(_JS_STATE, self.path)

    def close(self) -> None:
        """Close the kernel probe."""
        self.kernel.close()


def open_notebook(
    page: Any,
    server: LabServer,
    path: str,
    errors: PageErrors | None = None,
    timeout: float = 120,
) -> NotebookRun:
    """Open ``path`` in JupyterLab, run all cells, wait until done; fail on error outputs.

    The wait ends when the kernel is idle, every non-empty code cell has an execution
    count and none is running, seen on two consecutive polls. It fails when nothing has
    progressed for ``timeout`` seconds (the kernel used no CPU, no cell changed state), or after
    four times that in all: a slow but working notebook on a busy machine is waited for.
    """
    t0 = time.monotonic()
    left = lambda: max(1.0, timeout - (time.monotonic() - t0))  # noqa: E731
    # A workspace of its own: the default one would restore the notebooks earlier tests opened
    # (hidden tabs, each with its kernel and its own copies of the app's views).
    workspace = f"e2e-{uuid.uuid4().hex[:12]}"
    page.goto(server.url(f"lab/workspaces/{workspace}/tree/{path}"), wait_until="domcontentloaded",
              timeout=left() * 1000)
    def kernel_ready() -> bool:
        # A notebook without kernelspec metadata asks for a kernel: take the default.
        accept = page.locator(".jp-Dialog .jp-mod-accept")
        if accept.count():
            accept.first.click()
        s = page.evaluate(_JS_STATE, path)
        return s["ready"] and s["status"] == "idle" and s["connection"] == "connected"

    wait_until(kernel_ready, left(), 0.2, f"{path} to open with an idle kernel")
    run_all = """async () => {
            const app = window.jupyterapp;
            // More room for the notebook: collapse the file browser.
            if (!app.shell.leftCollapsed) app.commands.execute('application:toggle-left-area');
            const cmds = app.commands;
            const id = cmds.hasCommand('notebook:run-all-cells') ? 'notebook:run-all-cells'
                                                                 : 'runmenu:run-all';
            cmds.execute(id);  // not awaited: it resolves only when all cells ran
        }"""
    page.evaluate(run_all)
    stable = [0]
    issued = [time.monotonic()]

    def done() -> bool:
        s = page.evaluate(_JS_STATE, path)
        # on a loaded machine the command can be lost while the notebook settles: nothing
        # started, nothing running, the kernel idle for 30 s: ask once more (once only, so a
        # slow start is never queued twice)
        untouched = all(c["empty"] or (c["count"] is None and not c["running"]) for c in s["cells"])
        if untouched and s["status"] == "idle" and issued[0] is not None and time.monotonic() - issued[0] > 30.0:
            page.evaluate(run_all)
            issued[0] = None
        errs = [e for c in s.get("cells", []) for e in c["errors"]]
        if errs:
            raise AssertionError(f"{path}: cell raised:\n" + _strip_ansi("\n".join(errs)))
        finished = s["ready"] and s["status"] == "idle" and all(
            c["empty"] or (c["count"] is not None and not c["running"]) for c in s["cells"]
        )
        stable[0] = stable[0] + 1 if finished else 0
        return stable[0] >= 2

    def progress():
        st = page.evaluate(_JS_STATE, path)
        cpu = kernel_cpu_seconds(st["kernelId"]) if st.get("kernelId") else 0.0
        return (st.get("status"), tuple((c["count"], c["running"]) for c in st.get("cells", [])), round(cpu, 1))

    try:
        wait_progressing(done, progress, stall=timeout, cap=4 * timeout, what=f"{path} to finish running")
    except TimeoutError as exc:
        raise TimeoutError(f"{exc}; state: {page.evaluate(_JS_STATE, path)}") from None
    kernel_id = page.evaluate(_JS_STATE, path)["kernelId"]
    cf = server.connection_file(kernel_id)
    if not cf.exists():  # fall back to the sessions API
        sess = server.session_for(path)
        cf = server.connection_file(sess["kernel"]["id"]) if sess else cf
    probe = KernelProbe(cf, timeout=min(30, left()))
    return NotebookRun(page=page, path=path, kernel_id=kernel_id, kernel=probe, errors=errors or PageErrors())


@contextlib.contextmanager
def notebook_session(
    browser: Any,
    server: LabServer,
    path: str,
    *,
    visible: tuple[str, ...] = (".creator-viewport canvas",),
    setup: str | None = None,
    ready: str | None = None,
    scroll_to: str | None = None,
    width: int = 1600,
    height: int = 1100,
    timeout: float = 150,
) -> Iterator[NotebookRun]:
    """A fresh page with ``path`` opened and run, closed again whatever happens.

    Waits for each selector in ``visible``; then runs ``setup`` in the kernel, waits
    until the kernel expression ``ready`` is true, and scrolls ``scroll_to`` into view.
    """
    notebook_file = Path(server.root_dir) / path
    on_disk = notebook_file.read_bytes() if notebook_file.is_file() else None
    context, page, errors = new_page(browser, width=width, height=height)
    run = None
    try:
        run = open_notebook(page, server, path, errors, timeout=timeout)
        for sel in visible:
            wait_visible(page, sel, timeout=120)   # an event, not a clock: waiting longer costs a passing run nothing
        if setup:
            run.kernel.run(setup)
        if ready:
            wait_until(lambda: run.kernel.eval(ready), 60, 0.2, f"the kernel to see {ready}")
        if scroll_to:
            on_screen(page, scroll_to).scroll_into_view_if_needed()
        yield run
    finally:
        if run is not None:
            run.close()
        with contextlib.suppress(Exception):
            context.close()
    # Reached only when the test passed: the next test must open the notebook as it was.
    if on_disk is not None and notebook_file.read_bytes() != on_disk:
        raise AssertionError(f"{path} was saved during the test (autosave?): the next test that opens it "
                             "would render this run's widget outputs, whose models are gone")


# --------------------------------------------------------------------------- elements


def on_screen(page: Any, selector: str, **filters: Any) -> Any:
    """The first *visible* element that ``selector`` matches, as a Playwright locator.

    A page can hold several matches: a notebook in a hidden tab, a view in a closed
    accordion, pythreejs' spare canvas. ``page.locator(sel).first`` would take the first of
    them in document order, visible or not; this takes the one a person sees. ``filters`` are
    Playwright's locator filters (``has_text=...``).
    """
    return page.locator(f"{selector} >> visible=true", **filters).first


def wait_visible(page: Any, selector: str, timeout: float = 60) -> Any:
    """Wait (at most ``timeout`` s) until an element matching ``selector`` is visible; return it."""
    page.wait_for_selector(f"{selector} >> visible=true", state="visible", timeout=timeout * 1000)
    return on_screen(page, selector)


# --------------------------------------------------------------------------- drawing


def shape_points(cx: float, cy: float, r: float, n: int = 60, star: bool = False) -> list[tuple[float, float]]:
    """``n`` points of a closed circle (or 5-point star) around ``(cx, cy)``, first == last."""
    pts = []
    for i in range(n + 1):
        t = 2 * math.pi * i / n
        rr = r * (0.6 + 0.4 * math.cos(5 * t)) if star else r
        pts.append((cx + rr * math.cos(t), cy + rr * math.sin(t)))
    return pts


def draw_stroke(page: Any, selector: str, points: list[tuple[float, float]]) -> None:
    """Press, move through ``points`` (canvas pixel coords) and release on ``selector``."""
    box = on_screen(page, selector).bounding_box()
    assert box, f"{selector} has no bounding box"
    x0, y0 = box["x"], box["y"]
    page.mouse.move(x0 + points[0][0], y0 + points[0][1])
    page.mouse.down()
    for x, y in points[1:]:
        page.mouse.move(x0 + x, y0 + y)
    page.mouse.up()


def screenshot(page: Any, selector: str, path: Path | None = None) -> np.ndarray:
    """Screenshot of ``selector``'s region (saved to ``path`` if given) as (h, w, 3) uint8."""
    png = on_screen(page, selector).screenshot(
        path=str(path) if path else None, animations="disabled"
    )
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def changed_fraction(a: np.ndarray, b: np.ndarray, tol: int = 24) -> float:
    """Fraction of pixels whose colour differs by more than ``tol`` in some channel."""
    h, w = min(a.shape[0], b.shape[0]), min(a.shape[1], b.shape[1])
    d = np.abs(a[:h, :w].astype(int) - b[:h, :w].astype(int)).max(axis=2)
    return float((d > tol).mean())


# --------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="session")
def chromium_path() -> str:
    """Debian's chromium; installed via scripts/ensure_chromium.sh if missing, else skip."""
    path = find_chromium(install=True)
    if not path:
        pytest.skip("chromium is not installed and scripts/ensure_chromium.sh could not install it")
    return path


@pytest.fixture(scope="session")
def lab_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LabServer]:
    """A JupyterLab server on a temp copy of notebooks/ (stopped at session end).

    ``CREATOR_E2E_NOTEBOOKS=/some/dir`` serves another folder instead (for debugging
    the harness against a stand-in notebook).
    """
    folder = Path(os.environ.get("CREATOR_E2E_NOTEBOOKS") or NOTEBOOKS_DIR)
    server = LabServer(notebooks=folder, workdir=tmp_path_factory.mktemp("lab"))
    server.start()
    try:
        yield server
    finally:
        server.stop()


@pytest.fixture(scope="session")
def browser(chromium_path: str) -> Iterator[Any]:
    """A headless Chromium (Playwright ``Browser``) for the session."""
    with launch_chromium(chromium_path) as b:
        yield b


@pytest.fixture
def page_and_errors(browser: Any) -> Iterator[tuple[Any, PageErrors]]:
    """A fresh page (own context) and its error recorder; closed after the test."""
    context, page, errors = new_page(browser)
    try:
        yield page, errors
    finally:
        with contextlib.suppress(Exception):
            context.close()


@pytest.fixture(scope="session")
def screenshot_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Where e2e tests save screenshots (printed so a person can look at them)."""
    env = os.environ.get("CREATOR_E2E_SCREENSHOTS")
    if not env:
        return tmp_path_factory.mktemp("screenshots")
    d = Path(env)
    d.mkdir(parents=True, exist_ok=True)
    return d


@pytest.fixture(scope="session")
def voila() -> Iterator[Any]:
    """The classroom's Voila server as `make voila` starts it (tests/e2e/voila_server.py), one preheated
    kernel; started once for the session's Voila tests (each page takes its own kernel from the pool,
    which refills while other tests run: at once, not after the classroom's ``fill_delay``, so the next
    page finds a warm kernel instead of waiting for a cold one)."""
    pytest.importorskip("voila")
    from .voila_server import VoilaServer

    server = VoilaServer(extra=("--VoilaConfiguration.default_pool_size=1", "--VoilaKernelManager.fill_delay=0"))
    server.start()
    try:
        yield server
    finally:
        server.stop()


@pytest.fixture(scope="module")
def app_notebook(browser: Any, lab_server: LabServer) -> Iterator[NotebookRun]:
    """``app.ipynb`` opened and run in a fresh page (1600 x 1100), the app scrolled into view; one per
    module (tests/e2e/app_page.py has the helpers that drive it)."""
    with notebook_session(browser, lab_server, "app.ipynb", scroll_to=".creator-app") as run:
        yield run


def _own_app_copy(server: LabServer, name: str) -> str:
    """A copy of ``app.ipynb`` beside it, ``e2e-<name>.ipynb``, for a page that stays open across modules.

    JupyterLab gives a notebook opened again the running session (kernel) of its path: a module that
    opens ``app.ipynb`` runs it in the kernel the previous module's page used. A page kept open for
    the session needs a path, and so a kernel, of its own, or another module's run would rebind its
    ``app``."""
    shutil.copyfile(server.root_dir / "app.ipynb", server.root_dir / f"e2e-{name}.ipynb")
    return f"e2e-{name}.ipynb"


@pytest.fixture(scope="session")
def anima_page(browser: Any, lab_server: LabServer) -> Iterator[NotebookRun]:
    """``app.ipynb`` (a copy: a kernel of its own, see :func:`_own_app_copy`) run once, with the ANIMA
    example person (tests/e2e/app_page.py ``ANIMA_PERSON``), for the session's ANIMA drag tests; each
    module takes it through ``app_page.fresh_person``, which puts a new person in (the notebook, its
    kernel and the page are opened once, not once per module)."""
    from .app_page import ANIMA_PERSON, ANIMA_READY, VIEW

    with notebook_session(browser, lab_server, _own_app_copy(lab_server, "anima"), setup=ANIMA_PERSON,
                          ready=ANIMA_READY, scroll_to=VIEW) as run:
        run.users = 0
        yield run


@pytest.fixture(scope="session")
def shared_app(browser: Any, lab_server: LabServer) -> Iterator[NotebookRun]:
    """``app.ipynb`` (a copy: a kernel of its own, see :func:`_own_app_copy`) run once (1600 x 1100) for
    the session's modules that drive the app as the notebook leaves it; each module takes it through
    ``app_page.fresh_app``, which reopens the notebook's own scene file (the notebook, its kernel and
    the page are opened once, not once per module)."""
    from .app_page import VIEW

    with notebook_session(browser, lab_server, _own_app_copy(lab_server, "shared"),
                          visible=(VIEW, ".creator-sketch", ".creator-part", ".creator-make3d", ".creator-clear"),
                          scroll_to=".creator-app") as run:
        run.users = 0
        yield run
