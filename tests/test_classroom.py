"""The classroom server's configuration (classroom/): what `make voila` runs is what the tests and the
benchmark start (tests/e2e/voila_server.py), and its settings keep a class on one server."""
from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from tests.e2e.voila_server import CLASSROOM, REPO_ROOT, voila_command

CONFIG = json.loads((CLASSROOM / "voila.json").read_text())


@pytest.mark.skipif(not shutil.which("make"), reason="make is not installed")
def test_make_voila_runs_the_command_the_tests_start():
    out = subprocess.run(["make", "-n", "-s", "voila", "PYTHON=python3"], cwd=REPO_ROOT, capture_output=True,
                         text=True, check=True).stdout
    line = next(l for l in out.splitlines() if " -m voila " in l)
    ours = voila_command(8888)
    for flag in ours[3:]:
        if flag.startswith("--port"):
            continue
        assert Path(flag).name in line if flag.endswith(".ipynb") else flag in line, (flag, line)
    assert f"JUPYTER_PATH={CLASSROOM / 'jupyter'}" in line


def test_kernels_are_preheated_culled_and_never_cut_short():
    v, km = CONFIG["VoilaConfiguration"], CONFIG["MappingKernelManager"]
    assert v["preheat_kernel"] and v["default_pool_size"] >= 1
    assert v["template"] == "creator" and (CLASSROOM / "jupyter/voila/templates/creator/index.html.j2").exists()
    assert km["cull_idle_timeout"] > 0 and km["cull_interval"] > 0
    assert km["cull_connected"] is False and km["cull_busy"] is False     # an open page keeps its kernel
    # nbclient's default (4 s) lost the app's output on a loaded server
    assert CONFIG["VoilaExecutor"]["iopub_timeout"] > 4


def test_the_template_drops_the_cdn_links_it_inherits():
    voila = pytest.importorskip("voila")
    from jupyter_core.paths import jupyter_path
    lab = next(Path(p) / "lab" / "index.html.j2" for p in jupyter_path("voila", "templates")
               if (Path(p) / "lab" / "index.html.j2").exists())
    ours = (CLASSROOM / "jupyter/voila/templates/creator/index.html.j2").read_text()
    inherited = [l.strip() for l in lab.read_text().splitlines() if "https://" in l and "<link" in l]
    assert inherited, f"voila {voila.__version__}'s lab template links no CDN any more: drop the replace filters"
    for link in inherited:
        assert f"replace('{link}', '')" in ours, f"the creator template keeps {link}"
