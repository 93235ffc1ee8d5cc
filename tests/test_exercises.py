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
