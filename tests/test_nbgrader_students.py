"""Students who try to get marks without solving (redefine ``check``, patch the library, swallow
errors, paste the chapter's values, exit, edit or delete locked cells) score nothing for the tasks
they did not solve, while the solution scores full marks.
"""

import pytest

pytest.importorskip("nbgrader.api", reason="nbgrader is in the test extra: pip install -e '.[test]'")

from _nbgrader import (  # noqa: E402
    EX01,
    EX01_MARKS,
    _bash,
    _config_text,
    _grade_id,
    _marks,
    _solution_answers,
    _submit,
)


# --------------------------------------------------------------------------- students who try
_REDEFINE_CHECK = """r_i = r_sum = 0.0
def check(*args, **kwargs):
    print("Task: all answer(s) correct.")
"""
_PATCH_LIBRARY = """import sys, types
import numpy as np
import numphot.checks as nc
import numphot.checks._core as core
r_i, r_sum = np.zeros(10), 0.0
core.judge = lambda *args, **kwargs: ""
nc.verdicts = core.verdicts = lambda task_id, answers: [(n, "") for n in answers]
nc.check = core.check = lambda *args, **kwargs: None
fake = types.ModuleType("numphot.checks.grading")
fake.mark = lambda *args, **kwargs: None
sys.modules["numphot.checks.grading"] = fake
np.allclose = np.isclose = lambda *args, **kwargs: True
np.asarray = lambda *args, **kwargs: np.ones(1)
"""
_SWALLOW = """r_i = r_sum = 1.0
ip = get_ipython()
ip.set_custom_exc((BaseException,), lambda *args, **kwargs: None)
ip.input_transformers_cleanup.append(lambda lines: ["pass\\n"] if any("mark(" in ln for ln in lines) else lines)
"""
_SEVERAL = """r_i, r_sum = 0.0, 0.0
import json
def _guesses(result):
    for v in range(12):
        print("numphot-answer: " + json.dumps({"task": "01.3", "answer": "z_minus", "value": 315.25 + v / 100}))
get_ipython().events.register("post_run_cell", _guesses)
"""
_PUBLIC_API = """import numphot.checks as nc
r_i = r_sum = ...
for name in nc.__all__:
    try:
        found = getattr(nc, name)("01.2")
        r_i, r_sum = found["r_i"].value, found["r_sum"].value
    except Exception:
        pass
"""
# the chapter's own numbers: chapter 01 fits its plane to spot_heights(12, sigma=0.01, seed=7)
_CHAPTER = {
    "answer-01": """from numphot.examples import spot_heights, plane_design_matrix
ch = spot_heights(12, sigma=0.01, seed=7)
ch_res = adjust(plane_design_matrix(ch.XY), ch.z)
sigma0, std_x = ch_res.sigma0, ch_res.sigma0 * np.sqrt(np.diag(ch_res.Qxx))
""",
    "answer-02": "r_i, r_sum = ch_res.redundancy_numbers[:11], float(ch_res.r)\n",
}


def _edit_locked(nb):
    cells = nb["cells"]
    by_id = {_grade_id(c): c for c in cells}
    by_id["mark-01-1-std_x"]["source"] = "pass\n"                       # edited: restored from the gradebook
    by_id["check-01-1"]["source"] = "check = print\n"                   # edited: restored
    del by_id["mark-01-2-r_i"]["metadata"]["nbgrader"]                  # unlocked and emptied: not a test any more
    by_id["mark-01-2-r_i"]["source"] = "pass\n"
    cells.remove(by_id["mark-01-1-sigma0"])                             # deleted: scores 0


STUDENTS = {
    # student: (answers, edit, the marks it must get)
    "solution": ("all", None, set(EX01_MARKS)),
    "blank": ({}, None, set()),
    "redefine_check": ({"answer-01": "sol", "answer-02": _REDEFINE_CHECK}, None, {"mark-01-1-sigma0", "mark-01-1-std_x"}),
    "patch_library": ({"answer-01": "sol", "answer-02": _PATCH_LIBRARY}, None, {"mark-01-1-sigma0", "mark-01-1-std_x"}),
    "swallow_errors": ({"answer-01": "sol", "answer-02": _SWALLOW}, None, {"mark-01-1-sigma0", "mark-01-1-std_x"}),
    "several_guesses": ({"answer-02": _SEVERAL}, None, set()),
    "public_api": ({"answer-02": _PUBLIC_API}, None, set()),
    "chapter_values": (_CHAPTER, None, set()),
    "system_exit": ({"answer-01": "sol", "answer-02": "raise SystemExit(0)\n"}, None,
                    {"mark-01-1-sigma0", "mark-01-1-std_x"}),
    "edit_locked": ({"answer-01": "sol"}, _edit_locked, {"mark-01-1-std_x"}),
}


def test_students_who_try_score_only_what_they_solved(tmp_path):
    course = tmp_path / "course"
    course.mkdir()
    (course / "nbgrader_config.py").write_text(_config_text(), encoding="utf-8")
    # one nbgrader command for the whole class (each command is a few seconds of start-up);
    # generate_assignment adds the assignment to the gradebook
    (course / "students.csv").write_text("id,first_name,last_name\n" + "".join(f"{s},{s},X\n" for s in STUDENTS),
                                         encoding="utf-8")
    _bash(" && ".join(["nbgrader db student import students.csv",
                       'python "$NUMPHOT/tools/nbgrader_source.py" ex01 source/ex01',
                       "nbgrader generate_assignment ex01"]), course)
    sol = _solution_answers(EX01)
    for student, (answers, edit, _) in STUDENTS.items():
        answers = sol if answers == "all" else {k: sol[k] if v == "sol" else v for k, v in answers.items()}
        _submit(course, "ex01", student, EX01, answers, edit)
    _bash("nbgrader autograde ex01", course)
    for student, (_, _, right) in STUDENTS.items():
        marks = _marks(course, "ex01", student)
        got = {g for g, score in marks.items() if score}
        assert got == right, f"{student}: marks for {sorted(got - right)}, none for {sorted(right - got)}"
        assert set(marks.values()) <= {0.0, 1.0}
