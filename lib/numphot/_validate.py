"""Input checks shared by the modules (private).

One place for the messages a student sees most often, so that every module
says the same thing in the same words.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

__all__ = ["positive", "positive_lengths", "principal_distance", "finite", "named_vector"]


def positive(value, name, what="number"):
    """Return ``value`` as a float after checking it is a positive finite number.

    ``what`` names the kind of quantity in the message (e.g. ``"length in mm"``).

    >>> positive(3, "sigma")
    3.0
    >>> positive(float("nan"), "sigma")
    Traceback (most recent call last):
    ...
    ValueError: sigma must be a positive finite number; got nan.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive finite {what}; got {value!r}.") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be a positive finite {what}; got {value!r}.")
    return v


def positive_lengths(**values):
    """Return the values as floats after checking they are positive finite lengths (mm).

    >>> positive_lengths(b=90, d=80.0)
    [90.0, 80.0]
    >>> positive_lengths(h=-1)
    Traceback (most recent call last):
    ...
    ValueError: h must be a positive finite length in mm; got -1.
    """
    return [positive(value, name, "length in mm") for name, value in values.items()]


def principal_distance(c):
    """Return the principal distance ``c`` (mm) as a float after checking it is positive.

    >>> principal_distance(152)
    152.0
    >>> principal_distance(0)
    Traceback (most recent call last):
    ...
    ValueError: the principal distance c must be a positive finite number of mm; got 0.
    """
    return positive(c, "the principal distance c", "number of mm")


def finite(name, value, hint="give finite values"):
    """Return ``value`` as a float array after checking it holds no NaN or inf.

    >>> finite("x", [1, 2]).tolist()
    [1.0, 2.0]
    >>> finite("x", [1, float("inf")], "drop the point")
    Traceback (most recent call last):
    ...
    ValueError: x must be finite but contains NaN or inf; drop the point.
    """
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite but contains NaN or inf; {hint}.")
    return arr


def finite_number(value, name, what="number"):
    """``value`` as a float (a scalar) or a float array, after checking that it is numeric and finite.

    A string, ``None`` or anything that is not a number raises ``TypeError``, NaN or
    inf ``ValueError``; both name the argument and what it should be.

    >>> finite_number(2, "B", "length in mm")
    2.0
    >>> finite_number([1, 2], "Y", "array of pass-point Y coordinates (mm)").tolist()
    [1.0, 2.0]
    >>> finite_number("1", "B", "length in mm")
    Traceback (most recent call last):
    ...
    TypeError: B must be a finite length in mm; got '1'.
    """
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"{name} must be a finite {what}; got {value!r}.")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a finite {what}; got {value!r}.") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite {what}; got {value!r}.")
    return arr if arr.ndim else float(arr)


def named_vector(value, keys: Sequence[str], name, what, *, kind="key", batch=True, hint="give finite values"):
    """A vector of the quantities ``keys`` from a mapping (missing keys are 0) or an array.

    With ``batch`` the array may have leading axes (shape ``(..., len(keys))``);
    without, it must be exactly ``(len(keys),)``.

    >>> named_vector({"b": 2.0}, ("a", "b"), "x", "elements").tolist()
    [0.0, 2.0]
    >>> named_vector({"c": 1.0}, ("a", "b"), "x", "elements")
    Traceback (most recent call last):
    ...
    ValueError: unknown key(s) ['c'] in x; use ['a', 'b'].
    """
    if isinstance(value, Mapping):
        unknown = set(value) - set(keys)
        if unknown:
            raise ValueError(f"unknown {kind}(s) {sorted(unknown)} in {name}; use {list(keys)}.")
        value = [value.get(k, 0.0) for k in keys]
    arr = finite(name, value, hint)
    k = len(keys)
    ok = arr.shape[-1:] == (k,) if batch else arr.shape == (k,)
    if not ok:
        axis = f" (last axis {k})" if batch else ""
        raise ValueError(f"{name} must hold the {what} {list(keys)}{axis}; got shape {arr.shape}.")
    return arr
