"""The marks: nbgrader source notebooks with one hidden test per answer, and the judge that reads them.

The round trip through nbgrader itself is in ``test_nbgrader_*.py``; here the pieces, fast.
"""
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from numphot.checks import _expected_values, grading

ROOT = Path(__file__).resolve().parent.parent
spec = importlib.util.spec_from_file_location("make_exercises", ROOT / "tools" / "make_exercises.py")
mx = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mx)
SOLUTIONS = sorted((ROOT / "solutions").glob("*.ipynb"))


def _src(cell):
    return "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]


def _gid(cell):
    return cell.get("metadata", {}).get("nbgrader", {}).get("grade_id", "")


def test_the_committed_nbgrader_metadata_is_current():
    assert not mx.stale_metadata(ROOT), "run `python tools/make_exercises.py --metadata`"


@pytest.mark.parametrize("sol", SOLUTIONS, ids=lambda p: p.name[:2])
def test_one_hidden_test_per_answer_after_each_check_cell(sol):
    nb = mx.nbgrader_source(json.loads(sol.read_text(encoding="utf-8")))
    cells = nb["cells"]
    for k, cell in enumerate(cells):
        call = mx._check_call(_src(cell)) if cell["cell_type"] == "code" else None
        if not call:
            continue
        task, answers = call
        # the check is feedback: locked, worth nothing
        assert cell["metadata"]["nbgrader"] == {"grade": False, "grade_id": "check-" + task.replace(".", "-"),
                                                "locked": True, "schema_version": 3, "solution": False}
        marks = cells[k + 1:k + 1 + len(answers)]
        assert [_gid(c) for c in marks] == [grading.grade_id(task, name) for name, _ in answers]
        assert [name for name, _ in answers] == list(_expected_values(task)), f"{task}: the check names other answers"
        for c, (name, expr) in zip(marks, answers, strict=True):
            ng = c["metadata"]["nbgrader"]
            assert ng["grade"] and ng["locked"] and ng["points"] == 1 and not ng["solution"]
            lines = _src(c).splitlines()
            assert lines[1] == "### BEGIN HIDDEN TESTS" and lines[-1] == "### END HIDDEN TESTS"
            context = ", ".join(f'"{n}": lambda: {e}' for n, e in answers if n != name)
            assert lines[2].endswith(f'.mark("{task}", "{name}", {expr}, {{{context}}})')
    graded = [c for c in cells if c["metadata"].get("nbgrader", {}).get("grade")]
    assert all(_gid(c).startswith(("mark-", "written-")) for c in graded)


def test_an_answer_given_as_an_expression_is_graded_as_that_expression():
    nb = mx.nbgrader_source(json.loads((ROOT / "solutions" / "08-solving-relative-orientation.ipynb").read_text()))
    src = next(_src(c) for c in nb["cells"] if _gid(c) == "mark-08-2-elements")
    assert '.mark("08.2", "elements", [omega, phi, kappa, tan_tau, tan_nu], {"n_iter": lambda: n_iter})' in src


def test_a_check_cell_holds_its_check_alone():
    nb = {"cells": [{"cell_type": "code", "metadata": {}, "outputs": [], "execution_count": None,
                     "source": 'check("01.1", sigma0=sigma0, std_x=std_x)\nprint(sigma0)'}],
          "metadata": {}, "nbformat": 4, "nbformat_minor": 5}
    with pytest.raises(mx.MarkerError, match="a check cell holds its check\\(\\) call alone"):
        mx.nbgrader_metadata(nb)
    nb["cells"][0]["source"] = 'check("01.1", sigma0)'
    with pytest.raises(mx.MarkerError, match="answers by name"):
        mx.nbgrader_metadata(nb)


def test_nbgrader_source_writes_one_notebook_and_refuses_an_unknown_exercise(tmp_path):
    spec = importlib.util.spec_from_file_location("nbgrader_source", ROOT / "tools" / "nbgrader_source.py")
    ns = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ns)
    assert ns.main(["ex01", str(tmp_path / "ex01")]) == 0
    assert [p.name for p in (tmp_path / "ex01").iterdir()] == ["01-least-squares-refresher.ipynb"]
    with pytest.raises(ValueError, match="exercise='x1' is not an exercise"):
        ns.solution_of("x1")
    assert ns.main(["99", str(tmp_path / "ex99")]) == 2


# ----------------------------------------------------------------------------- plain data
@pytest.mark.parametrize("value", [
    0.5, np.float32(0.25), 3, np.int64(4), True, "1010", None, ..., [1, 2.5], (1, "a"), {"a", "b"},
    {"k": [1.0, ...]}, np.arange(6.0).reshape(2, 3), np.array([True, False]), np.array(2.5), [np.nan, np.inf],
])
def test_an_answer_survives_its_trip_as_plain_data(value):
    text = json.dumps(grading.encode(value))
    back = grading.decode(json.loads(text))
    if isinstance(value, np.ndarray):
        assert isinstance(back, np.ndarray) and back.shape == value.shape and back.dtype.kind == value.dtype.kind
        np.testing.assert_array_equal(back, value)
    elif isinstance(value, list) and value and isinstance(value[0], float) and np.isnan(value[0]):
        assert np.isnan(back[0]) and np.isinf(back[1])
    else:
        assert back == value and type(back) is type(value) or isinstance(value, (np.floating, np.integer))


def test_no_code_of_the_student_travels():
    class Sneaky(float):
        def __eq__(self, other):
            return True

    class Weird:
        pass

    assert type(grading.decode(grading.encode(Sneaky(1.0)))) is float
    opaque = grading.decode(grading.encode(Weird()))
    assert type(opaque).__name__ == "Weird" and not hasattr(opaque, "__eq__") or opaque != 1.0
    assert "should be a number; got Weird" in __import__("numphot.checks", fromlist=["judge"]).judge(
        opaque, _expected_values("01.1")["sigma0"], "sigma0")


# ----------------------------------------------------------------------------- the judge
def _out(*lines):
    return [{"output_type": "stream", "name": "stdout", "text": "".join(ln + "\n" for ln in lines)}]


def _payload(task, name, value):
    return grading.PREFIX + json.dumps({"task": task, "answer": name, "value": grading.encode(value)})


def test_the_judge_reads_one_reported_answer():
    r = float(_expected_values("01.2")["r_sum"].value)
    assert grading.verdict("01.2", "r_sum", _out(_payload("01.2", "r_sum", r))) == ""
    assert grading.verdict("01.2", "r_sum", _out("some print", _payload("01.2", "r_sum", np.float32(r)))) == ""
    assert "not right" in grading.verdict("01.2", "r_sum", _out(_payload("01.2", "r_sum", r + 2)))
    assert "was not reported" in grading.verdict("01.2", "r_sum", [])
    assert "reported 2 answers" in grading.verdict(
        "01.2", "r_sum", _out(_payload("01.2", "r_sum", r), _payload("01.2", "r_sum", r + 1)))
    assert "another answer" in grading.verdict("01.2", "r_sum", _out(_payload("01.2", "r_i", r)))
    assert "could not be read" in grading.verdict("01.2", "r_sum", _out(grading.PREFIX + "{not json"))
    assert "no answer nope" in grading.verdict("01.2", "nope", _out(_payload("01.2", "nope", r)))


def test_an_open_task_is_judged_against_the_students_own_construction(capsys):
    # 03.6: any made-up set of parallaxes whose two readings of (8) differ, with the ratio for it
    from numphot.checks.tasks import ex03
    made = {k: (0.02 if k in ("12", "32") else 0.0) for k in ex03.POINTS9}
    literal, correct = ex03._readings(made)
    own, reference = literal / correct, float(_expected_values("03.6")["factor"].value)
    assert not np.isclose(own, reference), "the test needs a construction with another ratio"
    grading.mark("03.6", "factor", own, {"p_made": lambda: made})
    line = capsys.readouterr().out.strip()
    assert grading.verdict("03.6", "factor", _out(line)) == ""
    # without its construction the same ratio cannot be judged right; a wrong ratio is wrong
    assert grading.verdict("03.6", "factor", _out(_payload("03.6", "factor", own))) != ""
    with pytest.raises(Exception, match="not the ratio"):
        grading.mark("03.6", "factor", own * 1.1, {"p_made": lambda: made})
    # an answer the student never defined is left out of the context, not an error of the cell
    grading.mark("03.6", "p_made", made, {"factor": lambda: undefined_name})  # noqa: F821
    assert '"context": {}' in capsys.readouterr().out


def test_the_judge_replaces_the_outputs_of_each_graded_cell_by_its_verdict():
    from nbformat import from_dict

    r = float(_expected_values("01.2")["r_sum"].value)

    def cell(gid, outputs, grade=True):
        return {"cell_type": "code", "source": "", "execution_count": 1, "outputs": outputs,
                "metadata": {"nbgrader": {"grade": grade, "grade_id": gid, "points": 1, "locked": True,
                                          "solution": False, "schema_version": 3}}}

    nb = from_dict({"cells": [
        cell("mark-01-2-r_sum", _out(_payload("01.2", "r_sum", r))),
        cell("mark-01-2-r_i", [{"output_type": "stream", "name": "stdout", "text": "all correct\n"}]),
        cell("check-01-2", _out("left alone"), grade=False),
    ], "metadata": {}, "nbformat": 4, "nbformat_minor": 5})
    nb, _ = grading.judge_answers(nb, {})
    right, missing, other = nb.cells
    assert [o.output_type for o in right.outputs] == ["stream"] and "correct" in right.outputs[0].text
    assert [o.output_type for o in missing.outputs] == ["error"] and "r_i was not reported" in missing.outputs[0].evalue
    assert other.outputs[0].text == "left alone\n"


def test_mark_reports_and_without_the_judge_raises_on_a_wrong_answer(capsys):
    from numphot.checks import NotRightYet

    r = float(_expected_values("01.2")["r_sum"].value)
    grading.mark("01.2", "r_sum", r)
    line = capsys.readouterr().out.strip()
    assert grading.verdict("01.2", "r_sum", _out(line)) == ""
    with pytest.raises(NotRightYet, match="r_sum is not right") as info:
        grading.mark("01.2", "r_sum", r + 2)
    assert info.value.__context__ is None


def test_configure_puts_the_judge_right_after_the_execution():
    from traitlets.config import Config

    c = Config()
    grading.configure(c)
    pre = c.Autograde.autograde_preprocessors
    assert pre[:2] == ["nbgrader.preprocessors.Execute", "numphot.checks.grading.judge_answers"]
    assert pre.index("nbgrader.preprocessors.SaveAutoGrades") > 1
    assert c.ExecutePreprocessor.timeout == 600
