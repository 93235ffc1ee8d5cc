#!/usr/bin/env python3
"""Execute a notebook once and keep the run: what the tests and the web edition share.

``executed(path)`` runs the notebook with nbclient in a fresh kernel (working directory: the
notebook's folder) and keeps the result in ``build/executed/`` (untracked), keyed by a hash of the
notebook, of the library's sources and of the kernel's start-up file, so that a second test, a
second pytest-xdist worker, ``make book`` or a second run reads it instead of running the notebook
again. Processes that want the same notebook at the same time wait on one lock file; the run is
written to a temporary name and renamed, so no reader ever sees half of it. Nothing tracked is
written.

The kernel runs with an IPython profile of its own (in ``build/executed/ipython``) whose start-up
file is ``docs/_kernel/static_widgets.py``: every displayed widget gets, beside its live view, a
static HTML picture, which the web edition shows and JupyterLab ignores. The tests therefore read
exactly the outputs the web edition shows.

Usage (runs the given notebooks, or reports the one that fails)::

    python tools/executed_notebooks.py notebooks/01-least-squares-refresher.ipynb
"""
from __future__ import annotations

import argparse
import functools
import hashlib
import os
import shutil
import sys
import tempfile
from pathlib import Path

import nbformat

try:  # POSIX; elsewhere two processes may both execute a notebook, which is slower but still right
    import fcntl
except ImportError:  # pragma: no cover
    fcntl = None

ROOT = Path(__file__).resolve().parent.parent
CACHE = ROOT / "build" / "executed"
STARTUP = ROOT / "docs" / "_kernel" / "static_widgets.py"
CELL_TIMEOUT = 300  # s, as for nbval in pyproject.toml


def _key(path: Path) -> str:
    digest = hashlib.sha256(path.read_bytes())
    for source in [STARTUP, Path(__file__).resolve(), *sorted((ROOT / "lib" / "numphot").rglob("*.py"))]:
        digest.update(source.relative_to(ROOT).as_posix().encode())
        digest.update(source.read_bytes())
    return digest.hexdigest()[:20]


def _kernel_env() -> dict:
    """The environment of the kernels: the start-up profile, matplotlib's cache, one BLAS thread."""
    startup = CACHE / "ipython" / "profile_default" / "startup"
    startup.mkdir(parents=True, exist_ok=True)
    target = startup / "00-static-widgets.py"
    if not target.exists() or target.read_bytes() != STARTUP.read_bytes():
        fd, tmp = tempfile.mkstemp(dir=startup, suffix=".tmp")
        os.close(fd)
        shutil.copyfile(STARTUP, tmp)
        os.replace(tmp, target)
    env = dict(os.environ, IPYTHONDIR=str(CACHE / "ipython"))
    env.setdefault("MPLCONFIGDIR", str(CACHE / "mplconfig"))
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(var, "1")
    return env


def _execute(path: Path) -> nbformat.NotebookNode:
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    # no saved widget state: nothing reads it, and a static page cannot use it
    client = NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3", store_widget_state=False,
                            resources={"metadata": {"path": str(path.parent)}})
    client.execute(env=_kernel_env())
    return nb


@functools.cache
def _executed(path: Path, key: str) -> nbformat.NotebookNode:
    CACHE.mkdir(parents=True, exist_ok=True)
    target = CACHE / f"{path.stem}-{key}.ipynb"
    with open(CACHE / f"{path.stem}.lock", "w") as lock:
        if fcntl is not None:
            fcntl.flock(lock, fcntl.LOCK_EX)
        if not target.exists():
            nb = _execute(path)
            fd, tmp = tempfile.mkstemp(dir=CACHE, suffix=".tmp")
            with os.fdopen(fd, "w", encoding="utf-8") as out:
                nbformat.write(nb, out)
            os.replace(tmp, target)
            for old in CACHE.glob(f"{path.stem}-*.ipynb"):  # earlier versions of this notebook
                if old != target:
                    old.unlink(missing_ok=True)
    return nbformat.read(target, as_version=4)


def executed(path) -> nbformat.NotebookNode:
    """The notebook at ``path`` with the outputs of one run from a fresh kernel (kept in ``build/executed``)."""
    path = Path(path).resolve()
    return _executed(path, _key(path))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("notebooks", nargs="+", type=Path)
    for path in ap.parse_args(argv).notebooks:
        executed(path)
        print(f"{path}: executed (build/executed)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
