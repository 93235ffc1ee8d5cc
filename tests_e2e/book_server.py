"""The web edition for the browser test: built by ``make book``, served on 127.0.0.1.

``ensure_book()`` runs ``make book`` (incremental: a few seconds when nothing changed,
every notebook executed when the cache is cold) and fails with the build's last lines
when the build fails -- the test never runs against a missing or stale site. Set
``BOOK_SITE`` to the folder of a site built beforehand to test that one as it is.

``StaticServer`` serves a folder over HTTP on a free port of 127.0.0.1 in a thread:
the pages are opened as a reader opens them from a web host, not as ``file://``
(where browsers treat scripts and search differently).
"""
from __future__ import annotations

import functools
import http.server
import os
import subprocess
import threading
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEFAULT_SITE = REPO / "build" / "book" / "html"


def ensure_book(timeout=3600):
    """Path of the built site; builds it with ``make book`` unless ``BOOK_SITE`` is set."""
    site = os.environ.get("BOOK_SITE")
    if site:
        site = Path(site)
        if not (site / "index.html").exists():
            raise RuntimeError(f"BOOK_SITE={site} has no index.html; build the book with `make book` first.")
        return site
    proc = subprocess.run(["make", "--no-print-directory", "book"], cwd=REPO, capture_output=True, text=True,
                          timeout=timeout, stdin=subprocess.DEVNULL)
    if proc.returncode != 0:
        lines = [ln for ln in (proc.stdout + proc.stderr).splitlines() if "IPKernelApp" not in ln]
        tail = "\n".join(lines[-40:])
        raise RuntimeError(f"`make book` failed (exit {proc.returncode}); its last lines:\n{tail}")
    if not (DEFAULT_SITE / "index.html").exists():
        raise RuntimeError(f"`make book` succeeded but wrote no {DEFAULT_SITE / 'index.html'}")
    return DEFAULT_SITE


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):
        pass


class StaticServer:
    """``with StaticServer(folder) as s: s.url("index.html")`` -- a threaded static server."""

    def __init__(self, root):
        handler = functools.partial(_QuietHandler, directory=str(root))
        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        self.port = self.httpd.server_address[1]
        self.base = f"http://127.0.0.1:{self.port}/"
        self.thread = threading.Thread(target=self.httpd.serve_forever, name="book-server", daemon=True)

    def url(self, path=""):
        return self.base + path.lstrip("/")

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.httpd.shutdown()
        self.httpd.server_close()
        self.thread.join(timeout=10)
