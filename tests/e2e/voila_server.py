"""A Voila server as `make voila` starts it (classroom/voila.json, the creator template), for tests and benchmarks.

:class:`VoilaServer` runs ``python -m voila notebooks/classroom.ipynb`` with the classroom's
configuration on 127.0.0.1 and a free port, its kernels' connection files in a private
directory (so its kernels can be counted and measured by their command line), and stops
everything it started by pid.
"""
from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import requests

REPO_ROOT = Path(__file__).resolve().parents[2]
CLASSROOM = REPO_ROOT / "classroom"
NOTEBOOK = REPO_ROOT / "notebooks" / "classroom.ipynb"


def voila_command(port: int, notebook: Path = NOTEBOOK, ip: str = "127.0.0.1", extra: tuple = (),
                  classroom: bool = True) -> list[str]:
    """The Makefile's ``voila`` command (the same flags) for ``port``; without ``classroom``, Voila's stock one."""
    config = [f"--Voila.config_file_paths={CLASSROOM}"] if classroom else []
    return [sys.executable, "-m", "voila", str(notebook), f"--port={port}", f"--Voila.ip={ip}", "--no-browser",
            *config, *extra]


def voila_env(runtime: Path, classroom: bool = True) -> dict:
    """The environment `make voila` gives Voila: the classroom template on JUPYTER_PATH, the repo importable."""
    env = dict(os.environ)
    if classroom:
        env["JUPYTER_PATH"] = os.pathsep.join(p for p in (str(CLASSROOM / "jupyter"), env.get("JUPYTER_PATH", "")) if p)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO_ROOT), env.get("PYTHONPATH", "")) if p)
    env["JUPYTER_RUNTIME_DIR"] = str(runtime)
    env["MPLBACKEND"] = "Agg"
    return env


def _free_port() -> int:
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _pids_with(fragment: str) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if fragment in cmd:
            out.append(int(entry.name))
    return out


def rss_mb(pid: int) -> float:
    """Resident memory of process ``pid`` in MB (0 if it is gone)."""
    try:
        m = re.search(r"VmRSS:\s+(\d+) kB", Path(f"/proc/{pid}/status").read_text())
        return int(m.group(1)) / 1024 if m else 0.0
    except OSError:
        return 0.0


class VoilaServer:
    """The classroom's Voila server in a subprocess.

    Parameters
    ----------
    extra : tuple of str
        More command-line flags (e.g. ``--VoilaConfiguration.default_pool_size=10``).
    workdir : Path, optional
        Where the log, runtime dir and kernels' connection files go (a new temp dir by default).
    classroom : bool
        With the classroom's configuration and template (as `make voila`); False: stock Voila.
    """

    def __init__(self, extra: tuple = (), workdir: Path | None = None, classroom: bool = True):
        self.classroom = classroom
        self.workdir = Path(workdir or tempfile.mkdtemp(prefix="creator-voila-"))
        self.connections = self.workdir / "connections"
        self.connections.mkdir(parents=True, exist_ok=True)
        (self.workdir / "runtime").mkdir(exist_ok=True)
        self.port = _free_port()
        self.extra = tuple(extra) + (f"--Voila.connection_dir_root={self.connections}",)
        self.log_path = self.workdir / "voila.log"
        self.proc: subprocess.Popen | None = None
        self._log = None

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}/"

    def start(self, timeout: float = 120) -> "VoilaServer":
        self._log = open(self.log_path, "wb")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen(voila_command(self.port, extra=self.extra, classroom=self.classroom),
                                     cwd=REPO_ROOT, env=voila_env(self.workdir / "runtime", self.classroom), stdout=self._log,
                                     stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)
        deadline = time.monotonic() + timeout
        while True:
            if self.proc.poll() is not None:
                raise RuntimeError(f"voila exited with {self.proc.returncode}:\n{self.log_tail()}")
            with contextlib.suppress(requests.RequestException):
                if requests.get(self.url + "voila/static/voila.js", timeout=2).status_code == 200:
                    return self
            if time.monotonic() > deadline:
                self.stop()
                raise TimeoutError(f"voila did not answer in {timeout:.0f} s:\n{self.log_tail()}")
            time.sleep(0.5)

    def kernel_pids(self) -> list[int]:
        """The pids of this server's kernels (their connection files are in its private directory)."""
        return [p for p in _pids_with(f"{self.connections}/") if p != (self.proc.pid if self.proc else None)
                and "ipykernel" in Path(f"/proc/{p}/cmdline").read_bytes().decode(errors="replace")]

    def memory_mb(self) -> dict:
        """Resident memory (MB) of the server process and of each of its kernels."""
        kernels = {pid: rss_mb(pid) for pid in self.kernel_pids()}
        return {"server": rss_mb(self.proc.pid) if self.proc else 0.0, "kernels": kernels,
                "total": (rss_mb(self.proc.pid) if self.proc else 0.0) + sum(kernels.values())}

    def log_text(self) -> str:
        try:
            return self.log_path.read_text(errors="replace")
        except OSError:
            return ""

    def log_tail(self, n: int = 40) -> str:
        return "\n".join(self.log_text().splitlines()[-n:])

    def wait_pool(self, timeout: float = 600) -> float:
        """Wait until Voila logs that its pool of preheated kernels is full; return the seconds waited."""
        t0 = time.monotonic()
        while self.log_text().count("is filled with") < 1 and time.monotonic() - t0 < timeout:
            if self.proc.poll() is not None:
                raise RuntimeError(f"voila exited:\n{self.log_tail()}")
            time.sleep(0.5)
        return time.monotonic() - t0

    def stop(self) -> None:
        """Stop the server and every kernel it started (by pid). Idempotent."""
        if self.proc is not None and self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=10)
        for sig in (signal.SIGTERM, signal.SIGKILL):
            pids = _pids_with(f"{self.connections}/")
            for pid in pids:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.kill(pid, sig)
            if pids:
                time.sleep(1)
        if self._log is not None:
            self._log.close()
            self._log = None

    def __enter__(self) -> "VoilaServer":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.stop()
