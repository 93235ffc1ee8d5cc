"""The README's instructor steps, run literally, mark each answer of each student (``grades.csv``,
feedback) without a warning.
"""
import csv
import re

import pytest

pytest.importorskip("nbgrader.api", reason="nbgrader is in the test extra: pip install -e '.[test]'")

from _nbgrader import (  # noqa: E402
    EX01,
    EX01_MARKS,
    _bash,
    _marks,
    _readme_steps,
    _solution_answers,
    _submit,
)


# --------------------------------------------------------------------------- the README, literally
def test_the_readme_steps_mark_each_answer_of_each_student(tmp_path):
    before, after = _readme_steps()
    log = _bash(before, tmp_path)
    course = tmp_path / "course"
    sol = _solution_answers(EX01)
    partial = {"answer-01": sol["answer-01"] + "\nstd_x = 2 * std_x\n",      # one right, one wrong
               "answer-04": sol["answer-04"]}
    _submit(course, "ex01", "alice", EX01, sol)
    _submit(course, "ex01", "bob", EX01, partial)
    log += _bash(after, course)
    assert not re.search(r"warn", log, re.I), f"a step prints a warning:\n{log[-4000:]}"
    alice, bob = _marks(course, "ex01", "alice"), _marks(course, "ex01", "bob")
    assert set(alice) == set(EX01_MARKS) and set(alice.values()) == {1.0}, alice
    want_bob = {g: 1.0 if g in ("mark-01-1-sigma0", "mark-01-4-i_v", "mark-01-4-i_scaled", "mark-01-4-i_loo") else 0.0
                for g in EX01_MARKS}
    assert bob == want_bob
    with open(course / "grades.csv", newline="", encoding="utf-8") as f:
        rows = {r["student_id"]: r for r in csv.DictReader(f)}
    assert (rows["alice"]["first_name"], rows["alice"]["last_name"]) == ("Alice", "Ames")
    assert (rows["bob"]["first_name"], rows["bob"]["last_name"]) == ("Bob", "Brown")
    assert float(rows["alice"]["score"]) == 10.0 and float(rows["bob"]["score"]) == 4.0   # the written answer by hand
    feedback = (course / "feedback" / "bob" / "ex01" / EX01.replace(".ipynb", ".html")).read_text(encoding="utf-8")
    assert "std_x is twice the right value" in feedback and "sigma0 (task 01.1): correct" in feedback
