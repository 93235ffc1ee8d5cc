"""Answer checks for the exercises that never give the answer away.

A check cell of an exercise calls :func:`check` with the task id and the
student's answers by name::

    check("01.4", i_v=i_v, i_scaled=i_scaled, i_loo=i_loo)

The expected values are computed here, inside the library, from the task's
data (``numphot.checks.tasks``); the notebook never shows them.  Every answer
of the task is reported (✓ or ✗) before one ``AssertionError`` lists all that
are not right yet, each with a diagnosis of the usual mistake -- a factor 2,
1/2 or sqrt 2, squared or not, ``n`` instead of ``r``, ``q`` instead of
``1 - q`` (the hat-matrix diagonal instead of ``I - H``), a transposed matrix,
an index off by one, the other point of a pair, a unit factor -- without the
value.  An answer still at its placeholder ``...`` is reported as "has no value
yet".

Examples
--------
>>> from numphot.checks import Expect, Mistake, judge
>>> spec = Expect(0.25, mistakes=(Mistake(0.75, "that is 1 - q: the hat-matrix diagonal, not Qvv's."),))
>>> judge(0.75, spec, "q_ii")
"q_ii: that is 1 - q: the hat-matrix diagonal, not Qvv's."
>>> judge(-0.25, spec, "q_ii")
'q_ii has the wrong sign. Check the sign convention (e.g. v = A x - l).'
"""
import functools

from numphot.checks import _core
from numphot.checks._core import (
    AnswerMissing,
    Expect,
    Mistake,
    check_array,
    check_number,
    check_true,
    judge,
    register,
)


def _with_tasks(function):
    """``function`` of ``_core``, run after the task modules have registered themselves.

    The tasks import ``_core`` (for ``register``, ``Expect``, ``Mistake``); loading
    them here, on first use, keeps ``_core`` free of imports of its own users.
    """
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        from numphot.checks import tasks  # noqa: F401  (importing registers every task)

        return function(*args, **kwargs)

    return wrapper


check = _with_tasks(_core.check)
expected_values = _with_tasks(_core.expected_values)
task_ids = _with_tasks(_core.task_ids)

__all__ = [
    "check",
    "check_number",
    "check_array",
    "check_true",
    "AnswerMissing",
    "Expect",
    "Mistake",
    "judge",
    "register",
    "task_ids",
    "expected_values",
]
