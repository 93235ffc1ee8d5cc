"""Friendly answer checks for the exercises.

A check either prints one short line of success or raises an
``AssertionError`` whose message says what is wrong with the answer -- the
wrong shape, the wrong sign, a unit factor (mm instead of m, degrees instead
of radians, ...) or simply a wrong value -- without ever revealing the
expected value.

Examples
--------
>>> check_number(0.0053475, 0.0053475, name="domega")
domega: correct.
>>> check_number(0.30639, 0.0053475, rtol=1e-3, name="domega")
Traceback (most recent call last):
...
AssertionError: domega is off by the factor 180/pi: degrees instead of radians? Convert with np.radians().
>>> check_array([1.0, 2.0], [[1.0], [2.0]], name="x")
Traceback (most recent call last):
...
AssertionError: x has shape (2,), but shape (2, 1) is expected (the number of entries is right: reshape, or check rows/columns).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["check_number", "check_array", "check_true", "AnswerMissing"]


class AnswerMissing(AssertionError):
    """Raised when an answer is still ``None`` or ``...``."""


#: (factor, description, hint) -- the answer equals expected * factor.
_UNIT_FACTORS = [
    (1000.0, "1000: metres where millimetres are expected, or mm where micrometres", "Check the unit of your answer."),
    (1e-3, "1/1000: millimetres where metres are expected, or micrometres where mm", "Check the unit of your answer."),
    (180.0 / math.pi, "180/pi: degrees instead of radians?", "Convert with np.radians()."),
    (math.pi / 180.0, "pi/180: radians instead of degrees?", "Convert with np.degrees()."),
    (200.0 / math.pi, "200/pi: gon instead of radians?", "Convert gon to radians with * np.pi / 200."),
    (10800.0 / math.pi, "10800/pi: minutes of arc instead of radians?", "Convert arc minutes to radians."),
    (100.0, "100: a percentage where a fraction is expected?", "Divide by 100."),
    (0.01, "1/100: a fraction where a percentage is expected?", "Multiply by 100."),
]


def _missing(answer, name):
    if answer is None or answer is Ellipsis:
        raise AnswerMissing(f"{name} has no value yet: replace the placeholder with your computation.")


def _close(a, b, rtol, atol):
    return np.allclose(a, b, rtol=rtol, atol=atol, equal_nan=False)


def _diagnose(a, e, rtol, atol, name):
    """Return a message explaining how ``a`` differs from ``e`` (both arrays of equal shape)."""
    if not np.all(np.isfinite(a)):
        return f"{name} contains NaN or infinite values; look for a division by zero or a missing value."
    if _close(-a, e, rtol, atol) and np.any(np.abs(e) > atol):
        return f"{name} has the wrong sign. Check the sign convention (e.g. v = A x - l)."
    for factor, what, hint in _UNIT_FACTORS:
        if _close(a, e * factor, rtol, atol * abs(factor)) and np.any(np.abs(e) > atol):
            return f"{name} is off by the factor {what} {hint}".replace("  ", " ")
        if _close(-a, e * factor, rtol, atol * abs(factor)) and np.any(np.abs(e) > atol):
            return f"{name} has the wrong sign and is off by the factor {what} {hint}".replace("  ", " ")
    if a.ndim == 2 and a.shape[0] == a.shape[1] and _close(a.T, e, rtol, atol):
        return f"{name} is transposed."
    if a.size > 1:
        wrong = ~np.isclose(a, e, rtol=rtol, atol=atol)
        k = int(wrong.sum())
        first = np.argwhere(wrong)[0]
        idx = ", ".join(str(int(i)) for i in first)
        return f"{name} is not right: {k} of {a.size} entries differ, the first at index [{idx}]."
    return f"{name} is not right (not within the tolerance rtol={rtol:g}, atol={atol:g}). Check your computation."


def check_number(answer, expected, *, rtol: float = 1e-6, atol: float = 0.0, name: str = "your answer") -> None:
    """Check a scalar answer against the expected value.

    Parameters
    ----------
    answer : float
        The student's value.
    expected : float
        The right value (computed by the library or printed in a paper).
    rtol, atol : float
        Relative and absolute tolerance, as in :func:`numpy.isclose`.
    name : str
        How the message names the answer.

    Raises
    ------
    AssertionError
        With a diagnosis (sign, unit factor, NaN, not a number) that never
        shows the expected value.
    """
    _missing(answer, name)
    try:
        a = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        raise AssertionError(f"{name} should be a number; got {type(answer).__name__}.") from None
    if a.size != 1:
        raise AssertionError(f"{name} should be a single number; got an array of shape {a.shape}.")
    e = np.asarray(expected, dtype=float).reshape(a.shape)
    if not _close(a, e, rtol, atol):
        raise AssertionError(_diagnose(a.reshape(1), e.reshape(1), rtol, atol, name))
    print(f"{name}: correct.")


def check_array(answer, expected, *, rtol: float = 1e-6, atol: float = 0.0, name: str = "your answer") -> None:
    """Check an array answer (shape first, then values) against the expected array.

    Parameters
    ----------
    answer, expected : array_like
        The student's array and the right one.
    rtol, atol : float
        Tolerances as in :func:`numpy.allclose`.
    name : str
        How the message names the answer.

    Raises
    ------
    AssertionError
        For a wrong shape (saying which shape is expected, which is not a
        secret), the wrong sign, a unit factor, a transposed matrix, or the
        number and first index of wrong entries.
    """
    _missing(answer, name)
    try:
        a = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        raise AssertionError(f"{name} should be an array of numbers; got {type(answer).__name__}.") from None
    e = np.asarray(expected, dtype=float)
    if a.shape != e.shape:
        hint = ""
        if a.size == e.size:
            hint = " (the number of entries is right: reshape, or check rows/columns)"
        raise AssertionError(f"{name} has shape {a.shape}, but shape {e.shape} is expected{hint}.")
    if not _close(a, e, rtol, atol):
        raise AssertionError(_diagnose(a, e, rtol, atol, name))
    print(f"{name}: correct.")


def check_true(condition, message: str, *, name: str = "your answer") -> None:
    """Check a yes/no property of an answer (e.g. "the matrix is symmetric").

    >>> check_true(True, "Qvv must be symmetric", name="Qvv")
    Qvv: correct.
    """
    _missing(condition, name)
    if not bool(condition):
        raise AssertionError(f"{name}: {message}")
    print(f"{name}: correct.")
