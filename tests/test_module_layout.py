"""The shape of the library: one home for each kind of code.

* the import graph of ``numphot`` (every ``import`` statement, also those inside
  functions) has no cycles;
* no numerical module imports the presentation layer (``numphot.plots``) or the
  widgets (``numphot.widgets``);
* importing a numerical module in a fresh interpreter leaves ``matplotlib`` and
  ``IPython`` out of ``sys.modules`` (and the blunder modules leave out
  ``scipy.stats``, which costs seconds on a busy machine);
* no module is longer than 1,000 lines.
"""
from __future__ import annotations

import ast
import functools
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import numphot

PACKAGE = Path(numphot.__file__).resolve().parent
PRESENTATION = ("numphot.plots", "numphot.widgets")
MAX_LINES = 1000
#: Modules that must not import scipy.stats when they are imported (it is deferred into the tests).
NO_SCIPY_STATS = ("numphot.blunders", "numphot.significance", "numphot.tolerances", "numphot.experiments",
                  "numphot.blunder_tables", "numphot.pipeline")


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
NUMERICAL = sorted(m for m in MODULES if not m.startswith(PRESENTATION))


def _resolve(name: str) -> str | None:
    """The numphot module that ``name`` refers to (a module, or the package that defines it)."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _imports(module: str) -> set[str]:
    """All numphot modules imported anywhere in ``module`` (module level and inside functions)."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ""
            names = [f"{prefix}.{a.name}" for a in node.names] + [prefix]
        else:
            continue
        for n in names:
            if n == "numphot" or n.startswith("numphot."):
                target = _resolve(n)
                if target and target != module:
                    out.add(target)
    return out


GRAPH = {m: _imports(m) for m in MODULES}


def _external_imports(module: str) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(MODULES[module].read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            out.add(node.module.split(".")[0])
    return out


def test_the_walk_sees_the_package():
    # the graph is not vacuous: known edges are found, relative imports included
    assert "numphot.adjust" in GRAPH["numphot.blunders"]
    assert "numphot.rotation" in GRAPH["numphot.stereogram"]  # `from .rotation import ...`
    assert "numphot.experiments" in GRAPH["numphot.plots.blunders"]
    assert len(NUMERICAL) >= 20


def test_import_graph_has_no_cycles():
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for n in sorted(GRAPH[m]):
            if state.get(n) == "open":
                cycle = stack[stack.index(n):] + [n]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = "done"

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)


@pytest.mark.parametrize("module", NUMERICAL)
def test_numerics_do_not_import_presentation(module):
    bad = sorted(n for n in GRAPH[module] if n.startswith(PRESENTATION))
    assert not bad, f"{module} imports {bad}; pictures and widgets import the numerics, not the other way round"
    ext = _external_imports(module) & {"matplotlib", "IPython", "ipywidgets", "ipympl", "bqplot"}
    assert not ext, f"{module} imports {sorted(ext)}; move the drawing into numphot.plots"


#: One interpreter imports numpy and the parts of scipy that load none of the watched packages, then
#: forks a child per module: the child imports that module and reports which watched packages it
#: brought in (milliseconds a module, instead of a fresh interpreter each). Where fork is missing,
#: a fresh interpreter per module.
_PROBE = r"""
import importlib, json, os, sys
WATCH = ("matplotlib", "IPython", "scipy.stats")
import numpy, scipy.linalg, scipy.optimize, scipy.special, scipy.sparse
assert not [m for m in WATCH if m in sys.modules], "the probe's own imports load a watched package"
out = {}
for name in sys.argv[1:]:
    if not hasattr(os, "fork"):
        import subprocess
        code = f"import importlib, json, sys; importlib.import_module({name!r}); print(json.dumps([m for m in {WATCH!r} if m in sys.modules]))"
        out[name] = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
        continue
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        try:
            importlib.import_module(name)
            msg = json.dumps([m for m in WATCH if m in sys.modules])
        except BaseException as exc:
            msg = json.dumps({"error": repr(exc)})
        os.write(w, msg.encode())
        os._exit(0)
    os.close(w)
    with os.fdopen(r) as fh:
        out[name] = json.loads(fh.read())
    os.waitpid(pid, 0)
print(json.dumps(out))
"""


@functools.cache
def _loaded_by_import(modules=tuple(NUMERICAL)) -> dict:
    """module -> the watched packages importing it loads (or {"error": ...}), from one probe run."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, "-c", _PROBE, *modules], capture_output=True, text=True, env=env,
                          timeout=600, check=True)
    return json.loads(proc.stdout)


def test_the_import_probe_sees_a_heavy_import():
    # the probe itself: a module known to bring in matplotlib is reported so, and scipy.stats too
    seen = _loaded_by_import(("numphot.plots.drawing", "scipy.stats"))
    assert "matplotlib" in seen["numphot.plots.drawing"]
    assert seen["scipy.stats"] == ["scipy.stats"]


@pytest.mark.parametrize("module", NUMERICAL)
def test_importing_numerics_leaves_out_matplotlib_and_ipython(module):
    loaded = _loaded_by_import()[module]
    assert not isinstance(loaded, dict), f"importing {module} failed: {loaded['error']}"
    loaded = set(loaded)
    assert not loaded & {"matplotlib", "IPython"}, f"importing {module} loads {sorted(loaded)}"
    if module in NO_SCIPY_STATS:
        assert "scipy.stats" not in loaded, f"importing {module} loads scipy.stats; import it inside the function"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_modules_are_short(module):
    n = len(MODULES[module].read_text(encoding="utf-8").splitlines())
    assert n <= MAX_LINES, f"{module} has {n} lines; split it by concern (limit {MAX_LINES})"


def test_presentation_is_really_separate():
    # the presentation modules do import numerics (otherwise the split would be cosmetic)
    drawn = {n for m in MODULES if m.startswith("numphot.plots.") for n in GRAPH[m]}
    assert {"numphot.experiments", "numphot.parallax", "numphot.strip"} <= drawn
