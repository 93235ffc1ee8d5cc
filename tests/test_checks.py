"""numphot.checks: every diagnosis of a usual mistake, the report of a task, the task definitions."""
import math
import subprocess
import sys
import re

import numpy as np
import pytest

from numphot.checks import AnswerMissing, Expect, Mistake, NotRightYet, check, judge, task_ids
from numphot.checks import _expected_values as expected_values


# ------------------------------------------------------------------------------ generic diagnoses
@pytest.mark.parametrize(
    "answer, expected, words",
    [
        (0.5, 0.25, "twice"),                          # factor 2
        (0.125, 0.25, "half"),                         # factor 1/2
        (0.25 * math.sqrt(2), 0.25, "is sqrt(2) times the right value"),
        (0.25 / math.sqrt(2), 0.25, "is 1/sqrt(2) times the right value"),
        (0.09, 0.3, "squared"),                        # a variance for a standard error
        (0.3, 0.09, "square root"),                    # a standard error for a variance
        (-0.3, 0.3, "wrong sign"),
        (300.0, 0.3, "millimetres where metres are expected"),  # m vs mm
        (np.degrees(0.0053), 0.0053, "degrees where radians are expected"),
        (np.inf, 0.3, "NaN or infinite"),
    ],
)
def test_generic_diagnoses_never_show_the_value(answer, expected, words):
    msg = judge(answer, Expect(expected, rtol=1e-9), "x")
    assert words in msg
    for text in (f"{expected}", f"{expected:.3g}", f"{expected:.4f}"):
        assert text not in msg


def test_transposed_square_and_rectangular():
    M = np.arange(9.0).reshape(3, 3) + np.eye(3)
    assert "transposed" in judge(M.T, Expect(M, "array"), "Q")
    R = np.arange(6.0).reshape(2, 3)
    assert "transposed" in judge(R.T, Expect(R, "array"), "A")


def test_wrong_shape_and_wrong_entries():
    assert "shape (4,)" in judge([1.0, 2.0, 3.0, 4.0], Expect([[1.0, 2.0], [3.0, 4.0]], "array"), "x")
    assert "shape (3,)" in judge([1.0, 2.0, 3.0], Expect([[1.0], [2.0]], "array"), "x")
    # the same entries with extra axes of length 1 are the same answer
    assert judge([1.0, 2.0], Expect([[1.0], [2.0]], "array"), "x") == ""
    msg = judge([1.0, 2.0, 5.0], Expect([1.0, 2.0, 3.0], "array"), "x")
    assert "1 of 3 entries differ, the first at index [2]" in msg and "3.0" not in msg


def test_index_off_by_one_and_absolute_value():
    spec = Expect(2, "index", mistakes=(Mistake(7, "take the absolute value."),))
    assert "off by one" in judge(3, spec, "i_v") and "off by one" in judge(1, spec, "i_v")
    assert "absolute value" in judge(7, spec, "i_v")
    assert judge(2, spec, "i_v") == "" and judge(np.int64(2), spec, "i_v") == ""
    assert "whole number" in judge(2.5, spec, "i_v")


def test_count_off_by_one():
    assert "off by one" in judge(1538, Expect(1537, "int"), "n")


def test_names_bool_mapping():
    spec = Expect(["dby", "domega"], "names")
    assert judge(["domega", "dby"], spec, "s") == ""
    assert "1 name missing" in judge(["dby"], spec, "s")
    assert "not belong" in judge(["dby", "domega", "dbz"], spec, "s")
    assert "not indices" in judge([0, 4], spec, "s")
    assert "wrong order" in judge(["b", "a"], Expect(["a", "b"], "names", ordered=True), "s")
    assert "True or False" in judge(1, Expect(True, "bool"), "ok")
    assert "not right" in judge(False, Expect(True, "bool"), "ok")
    assert "values are not right" in judge({"a": "x"}, Expect({"a": "y"}, "mapping"), "m")
    assert "not an index" in judge(3, Expect("1010", "name"), "worst")


def test_placeholder_says_no_value_yet():
    for placeholder in (..., None):
        assert judge(placeholder, Expect(1.0), "std_x") == \
            "std_x has no value yet: replace the placeholder ... with your computation."


# -------------------------------------------------------------------- mistakes of the exercises
@pytest.mark.parametrize(
    "task, name, wrong, words",
    [
        ("01.1", "sigma0", lambda e: e["sigma0"].mistakes[0].value, "divided [pvv] by n"),     # n vs r
        ("01.2", "r_i", lambda e: 1 - e["r_i"].value, "hat matrix"),                          # 1 - q vs q
        ("12.1", "p_half", lambda e: e["p_half"].mistakes[1].value, "2 + 1/h"),
        ("13.1", "absorbed", lambda e: e["kept"].value, "the part that stays"),
        ("01.2", "r_sum", lambda e: e["r_sum"].mistakes[0].value, "ten single readings"),   # P03's second reading left out
        ("01.3", "z_minus", lambda e: e["z_minus"].mistakes[2].value, "left-out residual"),  # v- for the height A x-
        ("13.2", "v_minus", lambda e: e["v_bar"].value, "not the left-out residual"),
        ("01.3", "z_minus", lambda e: e["z_minus"].mistakes[4].value, "index 2"),             # off-by-one point
        ("03.1", "vv_rows", lambda e: e["vv_rows"].mistakes[0].value, "literal reading of (8)"),
        ("03.1", "vv_rows", lambda e: e["vv_rows"].mistakes[1].value, "factor 1/6"),          # the 1/6 left out
        ("03.3", "ddbz6", lambda e: e["ddbz6"].mistakes[0].value, "uses the points 13 and 53 only"),
        ("12.4", "v_minus_pair", lambda e: e["v_minus_pair"].mistakes[0].value, "single-point formula"),
        ("13.3", "sigma0_max", lambda e: e["sigma0_max"].mistakes[1].value, "divide by f"),   # F test, f forgotten
        ("13.3", "sigma0_max", lambda e: e["sigma0_max"].mistakes[0].value, "variances"),     # squared vs not
        ("06.2", "Q5", lambda e: e["Q5"].mistakes[2].value, "off by one"),
        ("06.3", "mu_max", lambda e: e["mu_max"].mistakes[1].value, "square root"),
        ("14.2", "n_needed", lambda e: e["n_needed"].value + 1, "off by one"),
        ("14.2", "n_needed", lambda e: e["n_needed"].mistakes[0].value, "half-width"),
        ("02.6", "r_corner", lambda e: e["r_corner"].mistakes[1].value, "hat matrix"),
        ("02.6", "r_31", lambda e: e["r_31"].mistakes[0].value, "equal weights"),
        ("08.3", "px0", lambda e: e["px0"].value[::-1].copy()[::-1] * 1000, "1000"),   # units
        ("08.1", "A1", lambda e: e["A1"].value.T, "transposed"),
        ("07.1", "dyt", lambda e: e["dyt"].mistakes[0].value, "that is p_y0 itself"),          # no derivative
        ("07.1", "dyt", lambda e: -e["dyt"].value, "y''_0 must grow by p_y0 = y' - y''_0"),       # v for p_y0
        ("07.2", "x0_113", lambda e: e["x0_113"].mistakes[0].value, "not y' / y''_0"),       # factor inverted
        ("15.1", "M", lambda e: e["M"].value / 1000, "1/1000"),
        ("15.1", "H_max", lambda e: e["H_max"].mistakes[0].value, "add the 3000 back"),     # (2.18) without its 1 : 3000
        ("15.1", "p_min", lambda e: e["p_min"].mistakes[0].value, "in the denominator"),     # (2.19) turned round wrong
        ("04.1", "mu15", lambda e: e["mu15"].mistakes[1].value, "divided [pvv] by n"),
        ("04.1", "mu15", lambda e: e["mu15"].mistakes[0].value, "equal weights"),
    ],
)
def test_task_mistakes_are_diagnosed(task, name, wrong, words):
    e = expected_values(task)
    msg = judge(wrong(e), e[name], name)
    assert words in msg, msg


def test_every_registered_mistake_is_recognised_and_differs_from_the_answer():
    for task in task_ids():
        for name, spec in expected_values(task).items():
            assert judge(spec.value, spec, name) == "", (task, name)
            for m in spec.mistakes:
                msg = judge(m.value, spec, name)
                assert msg, f"{task} {name}: a registered mistake equals the right answer"
                assert any(mm.message in msg for mm in spec.mistakes), (task, name, msg)


def _numbers(value):
    try:
        arr = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError):
        return []
    return [float(v) for v in arr if np.isfinite(v) and abs(v) > 1e-12]


def test_no_diagnosis_reveals_an_expected_value():
    for task in task_ids():
        for name, spec in expected_values(task).items():
            values = _numbers(spec.value)
            for m in spec.mistakes:
                msg = judge(m.value, spec, name)
                for v in values:
                    if abs(v - round(v)) < 1e-12 and abs(v) < 10:
                        continue
                    for s in (f"{abs(v):.3g}", f"{abs(v):.4f}"):
                        assert not re.search(rf"(?<![\d.]){re.escape(s)}(?!\d)", msg), (task, name, msg)


# -------------------------------------------------------------------------------- the report
def test_check_reports_every_answer_before_failing(capsys):
    e = expected_values("01.4")
    with pytest.raises(AssertionError) as info:
        check("01.4", i_v=e["i_v"].value, i_scaled=e["i_scaled"].value + 1, i_loo=...)
    text = str(info.value)
    assert "2 of 3" in text
    assert "\u2713 i_v: correct." in text
    assert "\u2717 i_scaled is off by one" in text
    assert "\u2717 i_loo has no value yet" in text
    assert not isinstance(info.value, AnswerMissing)


def test_check_all_placeholders_is_answer_missing_and_success_prints(capsys):
    with pytest.raises(AnswerMissing, match="sigma0 has no value yet"):
        check("01.1", sigma0=..., std_x=...)
    e = expected_values("01.1")
    check("01.1", sigma0=e["sigma0"].value, std_x=e["std_x"].value)
    out = capsys.readouterr().out
    assert "all 2 answer(s) correct" in out


def test_a_failed_check_shows_its_report_without_a_library_traceback():
    # IPython renders an exception with _render_traceback_ by that hook alone: the student
    # sees the report, not frames of numphot.checks
    from IPython.core.interactiveshell import InteractiveShell

    e = expected_values("01.4")
    with pytest.raises(NotRightYet) as info:
        check("01.4", i_v=e["i_v"].value, i_scaled=e["i_scaled"].value + 1, i_loo=...)
    lines = info.value._render_traceback_()
    assert "NotRightYet" in lines[0] and "Task 01.4: 2 of 3 answer(s) not right yet." in lines[0]
    assert "\n".join(lines[1:]) == str(info.value).split("\n", 1)[1]
    shell = InteractiveShell.instance()
    shown = []
    shell._showtraceback = lambda etype, evalue, stb: shown.append(stb)
    try:
        shell.run_cell('from numphot.checks import check\ncheck("01.1", sigma0=..., std_x=...)')
    finally:
        InteractiveShell.clear_instance()
    assert shown and "AnswerMissing" in shown[0][0] and "has no value yet" in "\n".join(shown[0])
    assert not any("_core.py" in line or "File " in line for line in shown[0])


def test_unknown_task_loads_every_exercise_and_a_known_one_only_its_own():
    code = ("import sys; from numphot.checks import check\n"
            "try:\n    check('08.1', A1=..., l1=..., v1=...)\nexcept AssertionError:\n    pass\n"
            "print(sorted(m.rsplit('.', 1)[1] for m in sys.modules if m.startswith('numphot.checks.tasks.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "['ex08']"
    assert len({t.split(".")[0] for t in task_ids()}) == 16


def test_check_names_a_forgotten_or_unknown_answer():
    e = expected_values("01.1")
    with pytest.raises(AssertionError, match=r"std_x was not given to check\(\): add std_x=std_x"):
        check("01.1", sigma0=e["sigma0"].value)
    with pytest.raises(TypeError, match="expects sigma0, std_x"):
        check("01.1", sigma=1.0)
    with pytest.raises(ValueError, match="not a task of the exercises"):
        check("99.1", x=1)


def test_every_exercise_has_at_least_three_checked_tasks():
    per = {}
    for t in task_ids():
        per.setdefault(t.split(".")[0], []).append(t)
    assert sorted(per) == [f"{k:02d}" for k in range(1, 17)]
    assert all(len(v) >= 3 for v in per.values()), {k: len(v) for k, v in per.items()}


# ------------------------------------------------------------------ nothing to take from a check
def test_expected_values_are_not_public():
    import numphot.checks as nc
    from numphot.checks import _core, grading

    for module in (nc, _core, grading):
        assert "expected_values" not in module.__all__ and not hasattr(module, "expected_values")
    # no public function hands out the Expect of a task
    for module in (nc, _core, grading):
        for name in module.__all__:
            obj = getattr(module, name)
            if not callable(obj) or isinstance(obj, type):
                continue
            try:
                out = obj("01.1")
            except Exception:  # noqa: BLE001 - most need more arguments
                continue
            values = out.values() if isinstance(out, dict) else [out]
            assert not any(isinstance(v, Expect) for v in values), f"{module.__name__}.{name} returns expected values"


def _wrong_answers(task):
    """Answers that are all wrong (twice the value, or a placeholder), built without keeping a spec."""
    out = {}
    for name, spec in expected_values(task).items():
        out[name] = np.asarray(spec.value, float) * 2 + 1 if spec.kind in ("number", "array") else ...
    return out


def _locals_of(tb):
    """Every local of every frame of the traceback ``tb`` (and the frames they were called from)."""
    while tb is not None:
        yield from tb.tb_frame.f_locals.values()
        tb = tb.tb_next


def _holds_expected(obj, depth=0) -> bool:
    if isinstance(obj, (Expect, Mistake)):
        return True
    if depth < 3 and isinstance(obj, dict):
        return any(_holds_expected(v, depth + 1) for v in obj.values())
    if depth < 3 and isinstance(obj, (list, tuple)):
        return any(_holds_expected(v, depth + 1) for v in obj)
    return False


@pytest.mark.parametrize("task", ["01.1", "01.4", "08.2", "08.4", "14.2"])
def test_no_traceback_of_a_failed_check_holds_an_expected_value(task):
    answers = _wrong_answers(task)
    try:
        check(task, **answers)
    except NotRightYet as exc:
        err = exc
    assert err.__cause__ is None and err.__suppress_context__ and err.__context__ is None
    # %debug and sys.last_traceback see these frames: the library's hold no spec, and no expected value
    library = list(_locals_of(err.__traceback__.tb_next))
    assert library, "the traceback has the library's frames"
    assert not any(_holds_expected(v) for v in library)
    expected = [np.asarray(s.value, float) for s in expected_values(task).values() if s.kind in ("number", "array")]
    for v in library:
        if isinstance(v, (float, np.ndarray)) and not isinstance(v, bool):
            assert not any(np.shape(v) == e.shape and np.allclose(v, e) for e in expected)


# ------------------------------------------------------------------------- fair tolerances
@pytest.mark.parametrize("answer", [
    np.float32(0.123456789), 0.123456789, np.float64(0.123456789), np.array(0.123456789),
    np.array([0.123456789]), [0.123456789], (np.float32(0.123456789),), np.array([[0.123456789]], np.float32),
])
def test_a_number_in_any_type_or_container(answer):
    assert judge(answer, Expect(0.123456789, rtol=1e-9), "x") == ""


@pytest.mark.parametrize("answer", [
    [1.5, 2.25, 3.0], (1.5, 2.25, 3), np.array([1.5, 2.25, 3.0], np.float32), np.array([[1.5], [2.25], [3.0]]),
    [np.float64(1.5), np.array(2.25), np.int64(3)],
])
def test_an_array_in_any_dtype_or_container(answer):
    assert judge(answer, Expect(np.array([1.5, 2.25, 3.0]), "array", rtol=1e-9), "v") == ""


@pytest.mark.parametrize("answer, words", [
    ("0.1234", "should be a number; got str"), (True, "got bool"), ({"x": 1}, "got dict"),
    ([0.1, 0.2], "single number"), (0.2, "not right"), ([0.1234, "a"], "should be a number"),
])
def test_anything_else_is_rejected(answer, words):
    assert words in judge(answer, Expect(0.1234, rtol=1e-9), "x")


def test_precision_is_stated_and_a_short_one_named():
    assert judge(0.1235, Expect(0.123456789), "x") == \
        "x is right to 4 significant digits; the task asks for 6. Keep the full precision (do not round, and compute in float64)."
    assert "right to 4 significant digits; the task asks for 6" in judge(0.9999, Expect(0.99994), "x")
    assert "right to 4 significant digits" in judge([1.0, 2.345], Expect([1.0, 2.34512], "array"), "v")
    assert "right to" not in judge(0.5, Expect(0.55), "x")           # one digit is no precision
    assert judge(0.1235, Expect(0.123456789, rtol=1e-3), "x") == ""  # a task may ask for fewer digits
    e = expected_values("01.1")
    text, outcome = __import__("numphot.checks._core", fromlist=["_report"])._report(
        "01.1", {"sigma0": e["sigma0"].value, "std_x": e["std_x"].value})
    assert outcome == "right" and "\u2713 sigma0: correct (to 6 significant digits)." in text


def test_a_count_is_exact():
    spec = Expect(9, "int")
    for right in (9, 9.0, np.int64(9), np.array(9), np.array([9]), np.float32(9)):
        assert judge(right, spec, "n") == "", right
    assert judge(9.5, spec, "n") == "n should be a whole number (an int); got a fraction."
    assert judge(10, spec, "n") == "n is off by one." and judge(8, spec, "n") == "n is off by one."
    assert "whole number" in judge(True, spec, "n") and "whole number" in judge([9, 9], spec, "n")
    assert judge(11, spec, "n") == "n is not right. Check your computation."


# ------------------------------------------------------------------- diagnoses that are right
def _units():
    from numphot.checks._core import UNITS
    return UNITS


UNIT_PAIRS = [(e, u) for e in _units() for u in _units() if e != u and _units()[e][0] == _units()[u][0]]


@pytest.mark.parametrize("asked, given", UNIT_PAIRS, ids=lambda x: x)
def test_a_unit_slip_is_named_in_its_direction(asked, given):
    units = _units()
    value = 0.0123                                      # the answer in the unit asked for
    in_given = value * units[asked][1] / units[given][1]  # the same quantity in the unit given
    slip = f"{units[given][2]} where {units[asked][2]}"
    exact = judge(in_given, Expect(value, unit=asked), "x")
    assert slip in exact and exact.endswith(".") and " or " not in exact.split(":")[1].split(".")[0], exact
    assert slip in judge(in_given, Expect(value), "x")   # without a stated unit: among the slips of that factor
    back = judge(value, Expect(in_given, unit=given), "x")  # and the other way round
    assert f"{units[asked][2]} where {units[given][2]}" in back, back


def test_an_unknown_unit_is_refused_by_name():
    with pytest.raises(ValueError, match="Expect.unit='inch' is unknown"):
        Expect(1.0, unit="inch")


_BASE = 0.3721
_M = np.array([[4.0, 1.0, 2.0], [0.5, 3.0, 1.5], [2.5, 0.25, 5.0]])
#: (the mistake, the answer it gives, the diagnosis judge must give: exactly this)
DIAGNOSES = [
    ("sign", -_BASE, "x has the wrong sign. Check the sign convention (e.g. v = A x - l)."),
    ("factor 2", 2 * _BASE, "x is twice the right value: a factor 2 too many (or a 1/2 missing)."),
    ("factor 1/2", _BASE / 2, "x is half the right value: a factor 1/2 too many (or a factor 2 missing)."),
    ("sqrt 2", _BASE * math.sqrt(2), "x is sqrt(2) times the right value: a sqrt(2) too many, or a variance doubled."),
    ("1/sqrt 2", _BASE / math.sqrt(2), "x is 1/sqrt(2) times the right value: a sqrt(2) missing."),
    ("squared", _BASE**2, "x looks squared: a variance where a standard error is wanted. Take the square root."),
    ("square root", math.sqrt(_BASE), "x looks like the square root of the right value: a standard error where a variance is wanted."),
    ("rounded", 0.372, "x is right to 3 significant digits; the task asks for 6. Keep the full precision (do not round, and compute in float64)."),
    ("NaN", math.nan, "x contains NaN or infinite values; look for a division by zero or a missing value."),
    ("placeholder", ..., "x has no value yet: replace the placeholder ... with your computation."),
    ("other", 0.9, "x is not right. Check your computation."),
] + [(f"unit {f:.6g}", _BASE * f, f"x {what}") for f, what in __import__("numphot.checks._core", fromlist=["x"]).UNIT_FACTORS]


@pytest.mark.parametrize("mistake, answer, message", DIAGNOSES, ids=[d[0] for d in DIAGNOSES])
def test_every_diagnosis_fires_on_its_mistake_and_no_other(mistake, answer, message):
    assert judge(answer, Expect(_BASE), "x") == message
    assert message.endswith(".")
    others = [m for k, _, m in DIAGNOSES if k != mistake]
    assert message not in others, "two mistakes share one diagnosis"


def test_the_matrix_diagnoses():
    assert judge(_M.T, Expect(_M, "array"), "Q") == "Q is transposed: rows and columns are swapped."
    assert judge(_M[:, :2].T, Expect(_M[:, :2], "array"), "A") == "A is transposed: rows and columns are swapped."
    wrong = _M.copy()
    wrong[1, 2] += 1
    assert judge(wrong, Expect(_M, "array"), "Q") == "Q is not right: 1 of 9 entries differ, the first at index [1, 2]."
    # a count one away is "off by one", without guessing why (a rank with matrix_rank's default
    # tolerance, a point estimate for an upper bound: the task's own Mistake names those)
    assert judge(2, Expect(1, "int"), "rank_Qvv") == "rank_Qvv is off by one."
    spec = Expect(1, "int", mistakes=(Mistake(2, "matrix_rank's default tolerance counts a rounding error as a rank."),))
    assert "default tolerance" in judge(2, spec, "rank_Qvv")
