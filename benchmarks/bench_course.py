"""Part 5: the course itself -- notebook execution times and the Q_vv explorer's response.

Notebooks: every ``.ipynb`` in notebooks/, solutions/, exercises/ and app/ is executed
top to bottom by ``nbclient`` in a fresh ``python3`` kernel (the interpreter running
the benchmark), working directory the notebook's folder, as ``pytest --nbval-lax``
would: cells tagged ``raises-exception`` (the unanswered exercise cells) may raise,
any other error marks the notebook as failed. The wall time includes the kernel's
start (about what a student waits after "Restart and run all") and its shutdown,
which is immediate, as nbval's is (a graceful shutdown adds about 0.2 s per notebook
and nothing a student waits for).

Explorer: :class:`numphot.widgets.qvv.QvvExplorer` (bqplot) and, for comparison, the
matplotlib baseline :class:`numphot.widgets.qvv_ipympl.QvvExplorerIpympl` on the Agg
backend, with 10, 25 and 50 points; a point is moved ``repeat`` times with ``move_point``
and the explorer's own ``timings`` are collected (:func:`time_explorer`). What the browser
then does is measured by the browser tests (``widget.*`` in results.json).
"""
from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np

__all__ = ["FOLDERS", "FLOOR_CELLS", "notebooks", "execute", "floor", "run_course", "figures", "explorer_layout", "time_explorer"]

FOLDERS = ("notebooks", "solutions", "exercises", "app")


def notebooks(root):
    """The course notebooks, folder by folder, sorted."""
    root = Path(root)
    return [p for folder in FOLDERS for p in sorted((root / folder).glob("*.ipynb"))]


def execute(path, *, timeout=600, env=None, cells=None):
    """Execute one notebook; returns (seconds, status) with status "ok" or the error.

    ``env``: the kernel's environment (default: this process's). ``cells``: a list
    that receives ``(cell index, seconds, first line)`` of every code cell, timed by
    the kernel's own messages (from its execute_input to its reply).
    """
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(str(path), as_version=4)
    client = NotebookClient(nb, timeout=timeout, kernel_name="python3", shutdown_kernel="immediate",
                            record_timing=cells is not None,
                            resources={"metadata": {"path": str(Path(path).parent)}})
    t0 = time.perf_counter()
    try:
        client.execute(**({} if env is None else {"env": dict(env)}))
        status = "ok"
    except Exception as exc:  # noqa: BLE001 - report, do not stop the benchmark
        status = f"error: {type(exc).__name__}: {str(exc).strip().splitlines()[-1][:120] if str(exc).strip() else ''}"
    seconds = time.perf_counter() - t0
    if cells is not None:
        cells.extend(_cell_times(nb))
    return seconds, status


def _cell_times(nb):
    from datetime import datetime

    out = []
    for i, cell in enumerate(nb.cells):
        t = cell.get("metadata", {}).get("execution", {})
        if cell.cell_type == "code" and "iopub.execute_input" in t and "shell.execute_reply" in t:
            a, b = (datetime.fromisoformat(t[k].replace("Z", "+00:00"))
                    for k in ("iopub.execute_input", "shell.execute_reply"))
            out.append((i, (b - a).total_seconds(), cell.source.split("\n", 1)[0][:70]))
    return out


#: What every notebook of a kind pays before its own content: a fresh kernel (start and stop),
#: the imports and, for a chapter, the inline backend and one small figure.
FLOOR_CELLS = {
    "exercise or solution": ["import numpy as np\nfrom numphot.adjust import adjust\nfrom numphot.checks import check"],
    "chapter": ["%matplotlib inline\nimport matplotlib.pyplot as plt\nimport numpy as np\nfrom numphot.adjust import adjust",
                "fig, ax = plt.subplots(figsize=(4, 3))\nax.plot([0, 1], [0, 1])\nplt.show()"],
}


def floor(*, env=None, repeat=3):
    """Median seconds of a notebook that has only the fixed part of each kind (:data:`FLOOR_CELLS`)."""
    import tempfile

    import nbformat
    from nbformat.v4 import new_code_cell, new_notebook

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for kind, cells in FLOOR_CELLS.items():
            path = Path(tmp) / "floor.ipynb"
            nbformat.write(new_notebook(cells=[new_code_cell(c) for c in cells]), str(path))
            out[kind] = statistics.median(execute(path, env=env)[0] for _ in range(repeat))
    return out


def run_course(root, *, env=None, log=print):
    """Execute every course notebook one after another; returns rows and the slowest cells.

    Returns ``{"notebooks": [(path, seconds, status)], "cells": [(path, index, seconds,
    first line)] sorted slowest first, "total": seconds}``.
    """
    root = Path(root)
    rows, cells = [], []
    for path in notebooks(root):
        own = []
        dt, status = execute(path, env=env, cells=own)
        rel = path.relative_to(root).as_posix()
        rows.append((rel, dt, status))
        cells.extend((rel, i, t, src) for i, t, src in own)
        log(f"  {rel}: {dt:.1f} s {status}")
    cells.sort(key=lambda r: -r[2])
    fl = floor(env=env)
    chapters = sum(r[0].startswith("notebooks/") for r in rows)
    fixed = chapters * fl["chapter"] + (len(rows) - chapters) * fl["exercise or solution"]
    return {"notebooks": rows, "cells": cells, "total": sum(dt for _, dt, _ in rows), "floor": fl, "fixed": fixed}


def figures(course):
    """The ``course.*`` keys of results.json."""
    rows = course["notebooks"]
    by_folder = {}
    for rel, dt, _ in rows:
        by_folder[rel.split("/", 1)[0]] = by_folder.get(rel.split("/", 1)[0], 0.0) + dt
    slow = course["cells"][0] if course["cells"] else ("", 0, 0.0, "")
    f = {"course.total_s": round(course["total"], 1), "course.notebooks": len(rows),
         "course.failed": sum(st != "ok" for _, _, st in rows),
         "course.slowest_cell_s": round(slow[2], 2), "course.slowest_cell": f"{slow[0]} [{slow[1]}]",
         "course.cells_over_5s": sum(t > 5 for _, _, t, _ in course["cells"])}
    f.update({f"course.{k}_s": round(v, 1) for k, v in by_folder.items()})
    f["course.floor_chapter_s"] = round(course["floor"]["chapter"], 2)
    f["course.floor_exercise_s"] = round(course["floor"]["exercise or solution"], 2)
    f["course.fixed_s"] = round(course["fixed"], 1)
    f["course.content_s"] = round(course["total"] - course["fixed"], 1)
    return f
def explorer_layout(n, b=90.0, d=90.0, seed=0):
    """``n`` points spread over the model area: a jittered grid of 3 columns (mm)."""
    rng = np.random.default_rng(seed)
    rows = int(np.ceil(n / 3))
    xs = np.array([0.0, b / 2, b])
    ys = np.linspace(d, -d, rows)
    xy = np.array([(x, y) for x in xs for y in ys])[:n]
    xy = xy + rng.uniform(-0.1 * d, 0.1 * d, xy.shape) * (rows > 1)
    return [f"P{k + 1}" for k in range(n)], xy


def time_explorer(n, *, repeat=100, kind="bqplot"):
    """Median seconds of one move of a point for ``n`` points, in the kernel.

    ``kind="bqplot"``: :class:`numphot.widgets.qvv.QvvExplorer` (the course's explorer, drawn
    in the browser): *recompute* (:func:`numphot.layouts.qvv_summary`) and *send* (new values
    for the bqplot marks and the readout; the browser draws them). ``kind="ipympl"``:
    :class:`numphot.widgets.qvv_ipympl.QvvExplorerIpympl` (the baseline drawn by matplotlib)
    on the Agg backend: *recompute*, *artists* and *draw* (a full Agg render, which ipympl also
    does in the kernel before it sends a picture).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if kind == "bqplot":
        from numphot.widgets.qvv import QvvExplorer as Explorer
        parts = ("recompute", "send")
    elif kind == "ipympl":
        from numphot.widgets.qvv_ipympl import QvvExplorerIpympl as Explorer
        parts = ("recompute", "artists", "draw_idle")
    else:
        raise ValueError(f"kind={kind!r}: use 'bqplot' or 'ipympl'.")
    names, xy = explorer_layout(n)
    ex = Explorer(names, xy)
    got = {k: [] for k in parts}
    tot = []
    for k in range(repeat):
        dx = 2.0 if k % 2 == 0 else -2.0
        p = ex.xy[0]
        ex.timings = {}
        t0 = time.perf_counter()
        ex.move_point(names[0], p[0] + dx, p[1])
        tot.append(time.perf_counter() - t0)
        t = ex.timings
        if not t or ex.summary is None or ex.summary.n != n:
            raise RuntimeError(f"the {kind} explorer did not update for {n} points: {ex.panel.message}")
        for key in parts:
            got[key].append(t[key])
    if getattr(ex, "fig", None) is not None and kind == "ipympl":
        plt.close(ex.fig)
    med = statistics.median
    out = {"kind": kind, "n": n, "repeat": repeat, "total": med(tot),
           "recompute_p90": float(np.percentile(got["recompute"], 90))}
    out.update({("draw" if key == "draw_idle" else key): med(v) for key, v in got.items()})
    return out


def main(argv=None):
    """``python benchmarks/bench_course.py``: execute the course, print it, merge ``course.*``
    into results.json."""
    import argparse
    import os
    import sys

    p = argparse.ArgumentParser(description="Execute every course notebook one after another.")
    p.add_argument("--no-write", action="store_true", help="do not update results.json")
    args = p.parse_args(argv)
    root = Path(__file__).resolve().parent.parent
    env = dict(os.environ)
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    course = run_course(root, env=env)
    print(f"total {course['total']:.1f} s for {len(course['notebooks'])} notebooks")
    fl = course["floor"]
    print(f"fixed part: {course['fixed']:.1f} s (a chapter {fl['chapter']:.2f} s, an exercise or solution "
          f"{fl['exercise or solution']:.2f} s before its content); the content: {course['total'] - course['fixed']:.1f} s")
    print("slowest cells:")
    for rel, i, t, src in course["cells"][:10]:
        print(f"  {t:5.2f} s  {rel} [{i}]  {src}")
    if not args.no_write:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from bench_solver import write_results

        write_results(figures(course))
    return 0 if all(st == "ok" for _, _, st in course["notebooks"]) else 1


if __name__ == "__main__":
    raise SystemExit(main())
