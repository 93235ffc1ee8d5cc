"""The widgets in a real browser: how fast the figure follows the hand (benchmarks/widgets.md).

Usage (from the repository root, with the ``e2e`` extra and Chromium; ``make bench-widgets``)::

    python benchmarks/bench_widgets.py              # 3 runs; writes the widget.* keys of results.json
    python benchmarks/bench_widgets.py --runs 1 --results /tmp/r.json --no-markdown

Each run is one pytest session of the drag tests of ``tests_e2e`` (JupyterLab: the Q_vv
explorer, the parallax sliders, the ipympl baseline; Voilà: the classroom app), with
``E2E_RESULTS`` pointing at a file of this run. The tests assert behaviour only (the
numbers shown are the library's, no move lost); the speed figures they measure are
collected here, the median over the runs is merged into ``results.json`` (only the
``widget.*`` keys are replaced) and set against the targets (:data:`TARGETS`) in a table
that goes into ``widgets.md`` (between the ``bench-widgets`` markers) and into RESULTS.md
(``run.py``). A missed target is reported, not a failure: it says how this machine did.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent

#: The drag tests whose figures make the benchmark.
TESTS = ("tests_e2e/test_lab_widgets.py::test_qvv_explorer_in_lab",
         "tests_e2e/test_lab_widgets.py::test_parallax_sliders_in_lab",
         "tests_e2e/test_lab_widgets.py::test_ipympl_baseline_in_lab",
         "tests_e2e/test_voila_app.py::test_classroom_app",
         "tests_e2e/test_widget_class.py::test_voila_loads_only_what_it_uses")

#: Cases as they are named in the keys (``widget.<case>.<figure>``) and in the table.
CASES = {"explorer_lab": "Q_vv explorer, JupyterLab", "explorer_voila": "Q_vv explorer, Voilà",
         "parallax_lab": "parallax sliders, JupyterLab",
         "ipympl_explorer_lab": "first Q_vv explorer, JupyterLab (ipympl, baseline)",
         "voila": "classroom app, Voilà (the visit of the console-error test)"}

#: figure -> (comparison, target, what it says). The ipympl baseline is measured for comparison only.
TARGETS = {
    "drag_updates_per_s": (">=", 8.0, "figure updates per s during the drag"),
    "updates_per_move": (">=", 0.8, "figure updates per mouse move delivered"),
    "release_to_figure_ms": ("<=", 200.0, "ms from mouse-up to the final figure"),
    # issue 24: the first widget within 3 s on an idle machine; measured in the page from the navigation's start
    # to the explorer's two figures in the DOM, with a pre-heated kernel that has run the app (server start,
    # kernel start, imports and the first computation are done before the visit)
    "first_widget_s": ("<=", 3.0, "s from the request to the first widget (Voilà)"),
}
BEGIN = "<!-- bench-widgets: begin (written by make bench-widgets; do not edit by hand) -->"
END = "<!-- bench-widgets: end -->"


def with_ratio(figures):
    """Add ``widget.<case>.updates_per_move`` (updates / moves) for every case that has both figures."""
    out = dict(figures)
    for case in CASES:
        moves, ups = out.get(f"widget.{case}.drag_moves_per_s"), out.get(f"widget.{case}.drag_updates_per_s")
        if moves and ups is not None:
            out[f"widget.{case}.updates_per_move"] = round(ups / moves, 2)
    return out


def median_figures(runs):
    """Median of each ``widget.<case>.<figure>`` over the runs (each a dict as the tests wrote it)."""
    keys = sorted({k for r in runs for k, v in r.items() if k.split(".")[1] in CASES and isinstance(v, (int, float))})
    return {k: round(statistics.median(r[k] for r in runs if k in r), 2) for k in keys}


def met(figure, value):
    op, target, _ = TARGETS[figure]
    return value >= target if op == ">=" else value <= target


def markdown(data):
    """The table of the widget figures in ``data`` (results.json) with the targets beside them."""
    if not any(k.startswith("widget.") for k in data):
        return "No widget figures yet: run `make bench-widgets` (needs Chromium).\n"
    data = with_ratio(data)
    rows = []
    for case, label in CASES.items():
        for figure, (op, target, what) in TARGETS.items():
            key = f"widget.{case}.{figure}"
            if key not in data:
                continue
            value = data[key]
            verdict = "(baseline)" if case.startswith("ipympl") else ("met" if met(figure, value) else "**missed**")
            rows.append(f"| {label} | {what} | {value:g} | {op} {target:g} | {verdict} |")
    head = (f"Measured {data.get('widget.measured_at', '?')}, median of {data.get('widget.runs', '?')} run(s), "
            f"load average {data.get('widget.load_average', '?')} (2-core machine), "
            f"wait factor of the tests {data.get('widget.load_factor', '?')}.\n\n"
            "| case | figure | measured | target | |\n|---|---|---|---|---|\n")
    return head + "\n".join(rows) + "\n"


def load_results(path=HERE / "results.json"):
    """The contents of results.json ({} if there is none)."""
    path = Path(path)
    return json.loads(path.read_text()) if path.exists() else {}


def merge(path, figures, extra):
    """Replace the ``widget.*`` keys of the JSON file ``path`` by ``figures`` and ``extra``; keep the rest."""
    path = Path(path)
    data = {k: v for k, v in load_results(path).items() if not k.startswith("widget.")}
    data.update(figures)
    data.update(extra)
    path.write_text(json.dumps(dict(sorted(data.items())), indent=2) + "\n")
    return data


def write_markdown(path, table):
    """Put ``table`` between the bench-widgets markers of ``path`` (appended with the markers if absent)."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    block = f"{BEGIN}\n{table}{END}"
    if BEGIN in text and END in text:
        text = text[:text.index(BEGIN)] + block + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n## Latest run of the benchmark\n\n" + block + "\n"
    path.write_text(text, encoding="utf-8")


def run_once(k, artifacts, pytest_args):
    """One pytest session of :data:`TESTS`; returns the figures it wrote (a dict, maybe empty)."""
    out = Path(artifacts) / f"run{k}"
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, E2E_RESULTS=str(out / "widget-figures.json"), E2E_ARTIFACTS=str(out))
    cmd = [sys.executable, "-m", "pytest", *TESTS, "-q", "-p", "no:randomly", *pytest_args]
    print(f"bench-widgets: run {k}: {' '.join(cmd)}", flush=True)
    res = subprocess.run(cmd, cwd=REPO, env=env)
    if res.returncode != 0:
        print(f"bench-widgets: run {k}: a browser test failed (exit {res.returncode}); its figures are "
              "still used where it measured them, see the test output above", file=sys.stderr)
    path = out / "widget-figures.json"
    return (json.loads(path.read_text()) if path.exists() else {}), res.returncode


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=3, help="pytest sessions; the median is kept (default 3)")
    p.add_argument("--results", type=Path, default=HERE / "results.json", help="JSON file for the widget.* keys")
    p.add_argument("--markdown", type=Path, default=HERE / "widgets.md", help="file that gets the table")
    p.add_argument("--no-markdown", dest="markdown", action="store_const", const=None)
    p.add_argument("pytest_args", nargs="*", help="more options for pytest (after --)")
    args = p.parse_args(argv)
    artifacts = Path(tempfile.mkdtemp(prefix="numphot-bench-widgets-"))
    runs, codes = [], []
    for k in range(1, args.runs + 1):
        figures, code = run_once(k, artifacts, args.pytest_args)
        runs.append(figures)
        codes.append(code)
    figures = with_ratio(median_figures([r for r in runs if r]))
    if not figures:
        print(f"bench-widgets: no run measured anything (logs in {artifacts})", file=sys.stderr)
        return 1
    extra = {"widget.measured_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
             "widget.runs": len([r for r in runs if r]),
             "widget.load_average": round(os.getloadavg()[0], 1),
             "widget.load_factor": max(r.get("widget.load_factor", 1.0) for r in runs if r)}
    data = merge(args.results, figures, extra)
    table = markdown(data)
    if args.markdown:
        write_markdown(args.markdown, table)
    print(table)
    print(f"bench-widgets: wrote the widget.* keys of {args.results}"
          + (f" and the table in {args.markdown}" if args.markdown else "") + f"; logs in {artifacts}")
    return 0 if all(c == 0 for c in codes) else 2


if __name__ == "__main__":
    sys.exit(main())
