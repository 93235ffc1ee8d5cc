"""Part 5: the course itself -- notebook execution times and the Q_vv explorer's response.

Notebooks: every ``.ipynb`` in notebooks/, solutions/ and exercises/ is executed
top to bottom by ``nbclient`` in a fresh ``python3`` kernel (the interpreter running
the benchmark), working directory the notebook's folder, as ``pytest --nbval-lax``
would: cells tagged ``raises-exception`` (the unanswered exercise cells) may raise,
any other error marks the notebook as failed. The wall time includes the kernel's
start (about what a student waits after "Restart and run all").

Explorer: :class:`numphot.widgets.qvv.QvvExplorer` on the Agg backend with 10, 25
and 50 points; a point is moved ``repeat`` times with ``move_point`` and the
explorer's own ``timings`` are collected: ``recompute``
(:func:`numphot.layouts.qvv_summary`), ``artists`` (updating the artists and the
readout) and ``draw_idle`` (on Agg a full render of the figure; ipympl renders
with Agg in the kernel too, once the kernel is idle, and sends the picture to the
browser, so this is also what a student waits for).
"""
from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np

__all__ = ["FOLDERS", "notebooks", "execute", "explorer_layout", "time_explorer"]

FOLDERS = ("notebooks", "solutions", "exercises")


def notebooks(root):
    """The course notebooks, folder by folder, sorted."""
    root = Path(root)
    return [p for folder in FOLDERS for p in sorted((root / folder).glob("*.ipynb"))]


def execute(path, *, timeout=600, env=None):
    """Execute one notebook; returns (seconds, status) with status "ok" or the error.

    ``env``: the kernel's environment (default: this process's).
    """
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(str(path), as_version=4)
    client = NotebookClient(nb, timeout=timeout, kernel_name="python3",
                            resources={"metadata": {"path": str(Path(path).parent)}})
    t0 = time.perf_counter()
    try:
        client.execute(**({} if env is None else {"env": dict(env)}))
        status = "ok"
    except Exception as exc:  # noqa: BLE001 - report, do not stop the benchmark
        status = f"error: {type(exc).__name__}: {str(exc).strip().splitlines()[-1][:120] if str(exc).strip() else ''}"
    return time.perf_counter() - t0, status


def explorer_layout(n, b=90.0, d=90.0, seed=0):
    """``n`` points spread over the model area: a jittered grid of 3 columns (mm)."""
    rng = np.random.default_rng(seed)
    rows = int(np.ceil(n / 3))
    xs = np.array([0.0, b / 2, b])
    ys = np.linspace(d, -d, rows)
    xy = np.array([(x, y) for x in xs for y in ys])[:n]
    xy = xy + rng.uniform(-0.1 * d, 0.1 * d, xy.shape) * (rows > 1)
    return [f"P{k + 1}" for k in range(n)], xy


def time_explorer(n, *, repeat=100):
    """Median seconds of recompute, artists and draw for ``n`` points."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from numphot.widgets.qvv import QvvExplorer

    names, xy = explorer_layout(n)
    ex = QvvExplorer(names, xy)
    rec, art, drw, tot = [], [], [], []
    for k in range(repeat):
        dx = 2.0 if k % 2 == 0 else -2.0
        p = ex.xy[0]
        t0 = time.perf_counter()
        ex.move_point(names[0], p[0] + dx, p[1])
        tot.append(time.perf_counter() - t0)
        t = ex.timings
        if not t or ex.summary is None or ex.summary.n != n:
            raise RuntimeError(f"the explorer did not update for {n} points: {ex.panel.message}")
        ex.timings = {}
        rec.append(t["recompute"])
        art.append(t["artists"])
        drw.append(t["draw_idle"])
    plt.close(ex.fig)
    med = statistics.median
    return {"n": n, "repeat": repeat, "recompute": med(rec), "artists": med(art), "draw": med(drw),
            "total": med(tot), "recompute_p90": float(np.percentile(rec, 90))}
