"""Take the README's screenshot: the app notebook served by Voila, in headless Chromium.

    python scripts/screenshot_app.py [docs/app.png]

Starts Voila on notebooks/classroom.ipynb (the app with the example bear made 3D), waits for the
viewport, saves a PNG of the app, and stops Voila. Needs Debian's chromium
(scripts/ensure_chromium.sh) and the app extras.
"""
from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

REPO = Path(__file__).resolve().parents[1]
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def main(out: Path) -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    voila = subprocess.Popen([sys.executable, "-m", "voila", "classroom.ipynb", f"--port={port}",
                              "--Voila.ip=127.0.0.1", "--no-browser"], cwd=REPO / "notebooks",
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=shutil.which("chromium"), args=ARGS)
            page = browser.new_page(viewport={"width": 1180, "height": 860})
            deadline = time.time() + 120
            while True:
                try:
                    page.goto(f"http://127.0.0.1:{port}/", timeout=90_000)
                    break
                except Exception:
                    if time.time() > deadline:
                        raise
                    time.sleep(1)
            page.wait_for_selector(".creator-viewport canvas", timeout=120_000)
            page.wait_for_function("document.querySelector('.creator-status') && "
                                   "document.querySelector('.creator-status').innerText.includes('Made a model')",
                                   timeout=120_000)
            time.sleep(3)
            page.locator(".creator-app").first.screenshot(path=str(out))
            browser.close()
    finally:
        voila.terminate()
        voila.wait(20)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "docs" / "app.png")
