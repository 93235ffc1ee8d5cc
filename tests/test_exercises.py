"""The exercise generator: exercises/ is current, placeholders raise, answers never leak."""
import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
spec = importlib.util.spec_from_file_location("make_exercises", ROOT / "tools" / "make_exercises.py")
mx = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mx)


def _nb(*cells):
    return {"cells": list(cells), "metadata": {"kernelspec": {"name": "python3"}}, "nbformat": 4, "nbformat_minor": 5}


def _code(src, tags=None):
    c = {"cell_type": "code", "source": src, "metadata": {}, "outputs": [], "execution_count": None}
    if tags:
        c["metadata"]["tags"] = tags
    return c


def _md(src):
    return {"cell_type": "markdown", "source": src, "metadata": {}}


def test_committed_exercises_are_current():
    wanted = mx.generate(ROOT)
    stale = [p.name for p, text in wanted.items() if not p.exists() or p.read_text(encoding="utf-8") != text]
    assert not stale, f"exercises differ from what `make exercises` generates: {stale}"


def test_code_region_becomes_placeholder_and_dependents_are_marked():
    nb = _nb(
        _code("import numpy as np\nA = np.eye(2)"),
        _code("total = 1\n### BEGIN SOLUTION\nanswer = A.sum()\n### END SOLUTION\nprint(answer)"),
        _code("check = answer + 1"),
        _code("later = check * 2"),
        _code("independent = A.trace()"),
    )
    ex = mx.make_exercise(nb)
    cells = ex["cells"]
    assert "".join(cells[1]["source"]) == "total = 1\n# YOUR CODE HERE\nraise NotImplementedError()\nprint(answer)"
    assert "answer = A.sum()" not in json.dumps(ex)
    tags = [c["metadata"].get("tags", []) for c in cells]
    assert tags == [[], ["raises-exception"], ["raises-exception"], ["raises-exception"], []]


def test_indented_region_keeps_indentation():
    nb = _nb(_code("def f(x):\n    ### BEGIN SOLUTION\n    return 2 * x\n    ### END SOLUTION"))
    src = "".join(mx.make_exercise(nb)["cells"][0]["source"])
    assert src == "def f(x):\n    # YOUR CODE HERE\n    raise NotImplementedError()"


def test_markdown_answer_is_replaced():
    nb = _nb(_md("**Why?**\n### BEGIN SOLUTION\nBecause r = 1.\n### END SOLUTION"))
    src = "".join(mx.make_exercise(nb)["cells"][0]["source"])
    assert src == "**Why?**\nYOUR ANSWER HERE"


def test_needs_answer_tag_marks_a_cell_by_hand():
    nb = _nb(_code("x = 1", tags=["needs-answer"]))
    assert mx.make_exercise(nb)["cells"][0]["metadata"]["tags"] == ["raises-exception"]


def test_outputs_and_widget_state_are_dropped():
    cell = _code("1 + 1")
    cell["outputs"] = [{"output_type": "execute_result", "data": {"text/plain": "2"}, "metadata": {}, "execution_count": 1}]
    cell["execution_count"] = 1
    nb = _nb(cell)
    nb["metadata"]["widgets"] = {"state": {}}
    ex = mx.make_exercise(nb)
    assert ex["cells"][0]["outputs"] == [] and ex["cells"][0]["execution_count"] is None
    assert "widgets" not in ex["metadata"]


@pytest.mark.parametrize(
    "src, msg",
    [
        ("### BEGIN SOLUTION\nx = 1", "without END"),
        ("x = 1\n### END SOLUTION", "without BEGIN"),
        ("### BEGIN SOLUTION\n### BEGIN SOLUTION\n### END SOLUTION", "inside another"),
    ],
)
def test_unbalanced_markers_are_errors(src, msg):
    with pytest.raises(mx.MarkerError, match=msg):
        mx.make_exercise(_nb(_code(src)))


@pytest.mark.parametrize("path", sorted((ROOT / "exercises").glob("*.ipynb")), ids=lambda p: p.name)
def test_exercise_has_tasks_and_no_solution(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    text = json.dumps(nb)
    assert "BEGIN SOLUTION" not in text and "END SOLUTION" not in text
    placeholders = [c for c in nb["cells"] if "raise NotImplementedError()" in "".join(c["source"])]
    assert len(placeholders) + text.count("YOUR ANSWER HERE") >= 3, "an exercise needs at least three tasks"
    for c in placeholders:
        assert "raises-exception" in c["metadata"].get("tags", [])


# ----------------------------------------------------------------- no answer in sight, placeholders
import ast  # noqa: E402
import contextlib  # noqa: E402
import io  # noqa: E402
import re  # noqa: E402

import numpy as np  # noqa: E402

PAIRS = [(p, ROOT / "exercises" / p.name) for p in sorted((ROOT / "solutions").glob("*.ipynb"))]
TRIVIAL_LINE = re.compile(r"^(#.*|[\w\s,=]*=\s*\.\.\.|else:|try:|break|continue|pass|return\b.*|\)+|\]|\}|.{0,11})$")


def _cells(path):
    return [(c["cell_type"], "".join(c["source"]) if isinstance(c["source"], list) else c["source"])
            for c in json.loads(path.read_text(encoding="utf-8"))["cells"]]


def _regions(src):
    _, chunks = mx.split_solution(src, "cell")
    return chunks


def _number_strings(v: float) -> set[str]:
    a = abs(v)
    if a == round(a):
        return {str(int(round(a)))}
    out = {f"{a:.{k}f}" for k in range(2, 9)} | {f"{a:.{k}g}" for k in range(4, 7)} | {repr(a)}
    # only strings with at least four significant digits say anything about the answer
    return {s for s in out if len(s.replace(".", "").lstrip("0")) >= 4}


def _expected_numbers(spec):
    if spec.kind not in ("number", "array", "int", "index"):
        return []
    arr = np.asarray(spec.value, dtype=float).ravel()
    if spec.kind in ("int", "index"):      # counts and indices: only those that say something
        return [float(v) for v in arr if abs(v) >= 10]
    # integer entries of numbers and arrays are data (b = 90, c = 152), not results
    return [float(v) for v in arr if np.isfinite(v) and abs(v - round(v)) > 1e-9]


@pytest.mark.parametrize("sol, ex", PAIRS, ids=lambda p: p.name[:2] if hasattr(p, "name") else str(p))
def test_no_answer_in_sight(sol, ex):
    """No solution line, expected value or answer name appears in the generated exercise."""
    from numphot.checks import _expected_values as expected_values, task_ids

    ex_cells = _cells(ex)
    ex_text = "\n".join(src for _, src in ex_cells)
    ex_lines = {ln.strip() for _, src in ex_cells for ln in src.splitlines()}
    ex_code = "\n".join(src for kind, src in ex_cells if kind == "code")
    for kind, src in _cells(sol):
        for chunk in _regions(src):
            for ln in chunk.splitlines():
                s = ln.strip()
                if kind == "code" and not TRIVIAL_LINE.match(s):
                    assert s not in ex_lines, f"{ex.name}: the solution line {s!r} is in the exercise"
                    # nor quoted inside a task's text, e.g. as a `hint`
                    assert len(s) < 15 or s not in ex_text, f"{ex.name}: the solution line {s!r} is quoted in the exercise"
                if kind == "markdown" and len(s) > 40:
                    assert s not in ex_text, f"{ex.name}: the written answer {s[:50]!r}... is in the exercise"
    number = ex.name[:2]
    tasks = [t for t in task_ids() if t.startswith(number + ".")]
    assert tasks, f"{ex.name}: no task of numphot.checks belongs to this exercise"
    for t in tasks:
        assert f'check("{t}"' in ex_code, f"{ex.name}: task {t} has no check cell"
        for name, spec in expected_values(t).items():
            for v in _expected_numbers(spec):
                for s in _number_strings(v):
                    hit = re.search(rf"(?<![\d.]){re.escape(s)}(?![\d])", ex_text)
                    assert not hit, f"{ex.name}: the expected value of {name} ({t}) is in sight as {s!r}"
            if spec.kind == "name":
                # a cell may list all the options (a dict of candidates), but not name the answer
                for kind, src in ex_cells:
                    if kind != "code":
                        continue
                    quoted = re.findall(r"[\"']([^\"'\n]+)[\"']", src)
                    if spec.value in quoted:
                        options = [q for q in quoted if len(q) == len(spec.value) and q != spec.value]
                        assert len(set(options)) >= 2, f"{ex.name}: the answer {name} of {t} is written in a code cell"


@pytest.mark.parametrize("sol, ex", PAIRS, ids=lambda p: p.name[:2] if hasattr(p, "name") else str(p))
def test_every_checked_answer_has_a_placeholder(sol, ex):
    """Every answer a check cell passes is assigned earlier in the exercise (a placeholder), never a NameError."""
    defined: set[str] = set()
    for kind, src in _cells(ex):
        if kind != "code":
            continue
        tree = ast.parse(mx._strip_magics(src))
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "check":
                for kw in node.keywords:
                    for n in ast.walk(kw.value):
                        if isinstance(n, ast.Name):
                            assert n.id in defined, f"{ex.name}: {n.id} is checked but never defined before"
        defined |= mx._names(src)[0]


@pytest.mark.parametrize("sol, ex", PAIRS, ids=lambda p: p.name[:2] if hasattr(p, "name") else str(p))
def test_unanswered_exercise_says_no_value_yet(sol, ex, monkeypatch):
    """Run the blank exercise: every check cell fails with 'has no value yet', none with a NameError."""
    import matplotlib

    matplotlib.use("Agg")
    from numphot.checks import AnswerMissing

    monkeypatch.chdir(ROOT)
    ns: dict = {}
    seen = 0
    cells = json.loads(ex.read_text(encoding="utf-8"))["cells"]
    for cell, (kind, src) in zip(cells, _cells(ex), strict=True):
        if kind != "code":
            continue
        shows_answers = "raises-exception" in cell["metadata"].get("tags", []) and not src.startswith("check(")
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                exec(compile(src, ex.name, "exec"), ns)
        except NotImplementedError:
            assert "raise NotImplementedError()" in src
        except AnswerMissing as exc:
            assert "has no value yet: replace the placeholder" in str(exc)
            seen += 1
        except NameError as exc:  # pragma: no cover - the failure this test exists for
            pytest.fail(f"{ex.name}: a cell raises NameError ({exc}); a placeholder is missing")
        except (TypeError, ValueError, IndexError):
            # a cell after a check that shows the answers (formats them) fails on a placeholder
            assert shows_answers, f"{ex.name}: a cell that does not use an answer fails"
    assert seen >= 3


# ------------------------------------------------------------ task contents: open tasks, fair tolerances
def _specs(task_id):
    from numphot.checks import _core
    from numphot.checks.tasks import load_all

    load_all()
    get = getattr(_core, "expected_values", None) or _core._expected_values
    return get(task_id)


def _nine(**errors):
    from numphot.parallax import POINTS9

    return {k: float(errors.get(f"p{k}", 0.0)) for k in POINTS9}


@pytest.mark.parametrize("made, factor", [
    (_nine(p32=0.01), 6.0),             # one error in the centre: (2e)^2 against (2e)^2 / 6
    (_nine(p31=0.02), 8 / 3),           # one error in 31: 16/12 e^2 against 6/12 e^2
    (_nine(p51=-0.005), 13 / 3),        # one error in 51
])
def test_exercise_03_6_accepts_every_valid_construction(made, factor):
    from numphot.checks import judge

    e = _specs("03.6")
    assert judge(made, e["p_made"], "p_made") == ""
    assert judge(factor, e["factor"], "factor", {"p_made": made}) == ""
    assert "other way round" in judge(1 / factor, e["factor"], "factor", {"p_made": made})


def test_exercise_03_6_rejects_a_construction_that_does_not_tell_the_readings_apart():
    from numphot.checks import judge

    e = _specs("03.6")
    same = _nine(p12=0.01)                      # row 1 carries the 1/6 in both readings
    assert "give the same [vv]" in judge(same, e["p_made"], "p_made")
    assert "exactly the nine points" in judge({"11": 0.0}, e["p_made"], "p_made")
    assert "once p_made is a valid" in judge(1.0, e["factor"], "factor", {"p_made": same})
    assert "not the ratio" in judge(6.0, e["factor"], "factor", {"p_made": _nine(p31=0.02)})


def test_counts_are_exact_and_table_values_pass():
    from numphot.checks import judge
    from numphot.distributions import norm_ppf

    n_iter = _specs("08.2")["n_iter"]
    assert judge(n_iter.value, n_iter, "n_iter") == ""
    assert "off by one" in judge(n_iter.value + 1, n_iter, "n_iter")
    assert "whole number" in judge(n_iter.value + 0.5, n_iter, "n_iter")
    # Wilson with z = 1.96, as the setup comment rounds it, finds the same number of orientations
    e = _specs("14.1")["n_below"]
    z = 1.96

    def upper(k, n):
        p = k / n
        return (p + z**2 / (2 * n) + z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2))) / (1 + z**2 / n)

    n = next(n for n in range(4, 10_000, 4) if upper(n // 4, n) < 0.35)
    assert judge(n, e, "n_below") == ""
    # delta0 read from a normal table to three digits (3.29 + 1.28), and the chapter's 80 % named
    d0 = _specs("14.4")["delta0"]
    assert judge(3.29 + 1.28, d0, "delta0") == ""
    assert "80 %" in judge(norm_ppf(1 - 0.001 / 2) + norm_ppf(0.80), d0, "delta0")


def test_a_rank_with_the_default_tolerance_is_named():
    from numphot.checks import judge

    e = _specs("08.4")["rank_Qvv"]
    said = [judge(m.value, e, "rank_Qvv") for m in e.mistakes]
    # numpy's default tolerance counts a rounding error as rank; the six single readings' r is named as such
    assert any("tolerance" in msg for msg in said)
    assert all("tolerance" in msg or "ro.adjustment.r" in msg for msg in said)
