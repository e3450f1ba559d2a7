"""binder/ alone builds the environment the classroom app needs, as repo2docker would build it.

repo2docker, given a ``binder/`` folder, uses nothing else of the repository's configuration:
it makes a Python environment, ``pip install -r binder/requirements.txt``, then runs
``binder/postBuild`` from the repository's root. This test does the same in a fresh virtual
environment (no system site-packages: nothing of this machine's installed packages leaks in),
then runs notebooks/classroom.ipynb headless to its end with nbclient, in that environment's
kernel.

What keeps it fast and honest: pip resolves the requirements as it would on Binder, against
the package index, but takes the files from this machine's pip cache and local package index
(pip's own configuration: ``pip config list``) instead of downloading them; only the download
is skipped, not the resolution, the install or the build of creator_nb itself. It is marked
``slow`` (``-m "not slow"`` leaves it out); ``make test`` runs it.
"""
from __future__ import annotations

import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BINDER = REPO / "binder"

pytestmark = pytest.mark.slow

RUN_NOTEBOOK = """
import sys, nbformat
from nbclient import NotebookClient
nb = nbformat.read(sys.argv[1], as_version=4)
NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": sys.argv[2]}}).execute()
errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
print("cells", sum(c.cell_type == "code" for c in nb.cells), "errors", len(errors))
import creator_nb; print("creator_nb from", creator_nb.__file__)
"""


def test_binder_builds_the_classroom_environment(tmp_path):
    assert (BINDER / "requirements.txt").is_file() and (BINDER / "postBuild").is_file()
    env_dir = tmp_path / "env"
    venv.EnvBuilder(with_pip=True, system_site_packages=False).create(env_dir)
    py = env_dir / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PATH"] = f"{env_dir / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["VIRTUAL_ENV"] = str(env_dir)
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"

    def run(*cmd, cwd=REPO):
        r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
        assert r.returncode == 0, f"{' '.join(map(str, cmd))} failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
        return r.stdout

    check = subprocess.run([str(py), "-c", "import numpy"], env=env, capture_output=True)
    assert check.returncode != 0, "the fresh environment already has numpy: it is not fresh"
    run(str(py), "-m", "pip", "install", "--quiet", "-r", str(BINDER / "requirements.txt"))
    run("bash", str(BINDER / "postBuild"))
    out = run(str(py), "-c", RUN_NOTEBOOK, str(REPO / "notebooks" / "classroom.ipynb"), str(tmp_path), cwd=tmp_path)
    assert "errors 0" in out and f"creator_nb from {REPO}" in out
