"""A folder served over HTTP on 127.0.0.1 for a test or benchmark (model-viewer needs HTTP, not file://).

:func:`serve_folder` runs Python's ``http.server`` in a daemon thread on a free port, records every
request that failed (404 and the like), bounds each request with a socket timeout, and shuts the
server down when the ``with`` block ends.
"""
from __future__ import annotations

import contextlib
import functools
import http.server
import threading
from pathlib import Path
from typing import Iterator


class _Quiet(http.server.SimpleHTTPRequestHandler):
    timeout = 30  # seconds a request may stay open

    def log_message(self, format, *args):  # noqa: A002 - the base class's name
        pass

    def log_request(self, code="-", size="-"):
        with contextlib.suppress(ValueError, TypeError):
            if int(code) >= 400:
                self.server.failed.append((int(code), self.path))


@contextlib.contextmanager
def serve_folder(folder: Path) -> Iterator[tuple[str, list]]:
    """Serve ``folder``; yields ``(base url ending in '/', failed requests [(status, path)])``."""
    handler = functools.partial(_Quiet, directory=str(folder))
    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    srv.daemon_threads = True
    srv.failed = []
    th = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.1}, daemon=True)
    th.start()
    try:
        yield f"http://127.0.0.1:{srv.server_address[1]}/", srv.failed
    finally:
        srv.shutdown()
        srv.server_close()
        th.join(timeout=10)
