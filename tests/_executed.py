"""Run a chapter once and share the executed notebook between tests (and with the web edition).

``executed(path)`` is that of ``tools/executed_notebooks.py``: one run of the notebook in a fresh
kernel, kept in ``build/executed/`` (untracked) and keyed by the notebook, the library's sources and
the kernels' start-up file, so a second test, a second pytest-xdist worker, ``make book`` or a
second run reads it. ``output_text(cell)`` is what a code cell showed, as text.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
from executed_notebooks import CACHE, CELL_TIMEOUT, executed  # noqa: E402,F401


def output_text(cell) -> str:
    """All text a code cell showed when it ran: streams, errors, and of each display its markdown,
    else its HTML without tags (never the base64 of an image), else its plain text."""
    parts = []
    for out in cell.get("outputs", []):
        if out.get("output_type") == "stream":
            parts.append(out.get("text", ""))
        elif out.get("output_type") == "error":
            parts.append("\n".join(out.get("traceback", [])))
        else:
            data = out.get("data", {})
            for mime in ("text/markdown", "text/html", "text/plain"):
                if mime in data:
                    text = data[mime] if isinstance(data[mime], str) else "".join(data[mime])
                    if mime == "text/html":
                        text = re.sub(r"<[^>]*>", " ", text)
                    parts.append(text)
                    break
    return "\n".join(parts)
