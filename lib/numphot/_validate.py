"""Input checks shared by the modules (private).

One place for the messages a student sees most often, so that every module
says the same thing in the same words.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

__all__ = ["positive", "positive_lengths", "principal_distance", "finite", "named_vector", "real_array",
           "cofactor_matrix", "seed_arg", "count", "names_arg", "standard_error", "real_number", "finite_number"]


def _not_a_number(value):
    """True for what numpy would take as a number but a student did not mean as one.

    ``True``/``False`` (numpy reads them as 1 and 0) and complex values (numpy drops the
    imaginary part with only a ComplexWarning).
    """
    if isinstance(value, (bool, np.bool_, complex, np.complexfloating)):
        return True
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "bc"
    if isinstance(value, (list, tuple)) and value and len(value) < 10_000:
        return any(_not_a_number(v) for v in value)
    return False


def real_array(value, name, what="array of numbers"):
    """``value`` as a float array; TypeError for strings, booleans, complex values and non-numbers.

    >>> real_array([1, 2], "v").tolist()
    [1.0, 2.0]
    >>> real_array([1j], "v")
    Traceback (most recent call last):
    ...
    TypeError: v must be a real array of numbers; got complex or boolean values ([1j]).
    """
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"{name} must be a real {what}; got {value!r}.")
    if _not_a_number(value):
        raise TypeError(f"{name} must be a real {what}; got complex or boolean values ({_short(value)}).")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real {what}; got {_short(value)}.") from None
    return arr


def _short(value):
    r = repr(value)
    return r if len(r) <= 60 else r[:57] + "..."


#: Tolerance of the symmetry and diagonal checks of a cofactor matrix (relative to its largest entry).
Q_SYM_TOL = 1e-9


def cofactor_matrix(Q, name="Qvv", *, stack=False, hint="Recompute it from the design matrix."):
    """A cofactor matrix of residuals, checked: real, square ``(n, n)`` (or ``(m, n, n)`` with
    ``stack``), ``n >= 1``, finite, symmetric, with a diagonal that is not negative.

    >>> cofactor_matrix(np.eye(2) * 0.5).tolist()
    [[0.5, 0.0], [0.0, 0.5]]
    >>> cofactor_matrix([[1.0, 0.5], [0.0, 1.0]])
    Traceback (most recent call last):
    ...
    ValueError: Qvv must be symmetric (a cofactor matrix is); entry (0, 1) is 0.5 but (1, 0) is 0. Recompute it from the design matrix.
    """
    A = real_array(Q, name, "square matrix of numbers")
    shape = "(n, n) or a stack (m, n, n)" if stack else "(n, n)"
    if A.ndim not in ((2, 3) if stack else (2,)) or A.shape[-1] != A.shape[-2] or 0 in A.shape:
        raise ValueError(f"{name} must be a square matrix {shape} with n >= 1; got shape {A.shape}.")
    if not np.all(np.isfinite(A)):
        raise ValueError(f"{name} has a non-finite entry (NaN or inf); a cofactor matrix of the residuals is "
                         f"finite. {hint}")
    scale = max(1.0, float(np.abs(A).max()))
    asym = np.abs(A - np.swapaxes(A, -1, -2))
    if asym.max() > Q_SYM_TOL * scale:
        idx = np.unravel_index(int(np.argmax(asym)), A.shape)
        i, j = idx[-2:]
        other = idx[:-2] + (j, i)
        raise ValueError(f"{name} must be symmetric (a cofactor matrix is); entry {(int(i), int(j))} is "
                         f"{float(A[idx]):.3g} but {(int(j), int(i))} is {float(A[other]):.3g}. {hint}")
    return A


#: Largest count (simulations, trials, points) a function accepts: beyond it memory runs out.
COUNT_MAX = 10 ** 8


def count(value, name, minimum=1, maximum=COUNT_MAX):
    """A whole number ``minimum <= value <= maximum`` (simulations, trials); int.

    >>> count(3.0, "n_sim")
    3
    >>> count(1e300, "n_sim")
    Traceback (most recent call last):
    ...
    ValueError: n_sim must be a whole number from 1 to 100000000; got 1e+300.
    """
    if isinstance(value, (bool, np.bool_, str, bytes)) or value is None:
        raise TypeError(f"{name} must be a whole number from {minimum} to {maximum}; got {value!r}.")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a whole number from {minimum} to {maximum}; got {_short(value)}.") from None
    if not (math.isfinite(v) and v.is_integer() and minimum <= v <= maximum):
        raise ValueError(f"{name} must be a whole number from {minimum} to {maximum}; got {value!r}.")
    return int(v)


def names_arg(names, name="names"):
    """A sequence of point names as a list of str; TypeError for a single value (a bool, a number).

    >>> names_arg(("a", 1))
    ['a', '1']
    >>> names_arg(True)
    Traceback (most recent call last):
    ...
    TypeError: names must be a sequence of point names (str); got True.
    """
    if isinstance(names, (str, bytes, bool, np.bool_)) or not isinstance(names, (Sequence, np.ndarray)):
        raise TypeError(f"{name} must be a sequence of point names (str); got {_short(names)}.")
    return [str(s) for s in names]


def seed_arg(seed, name="seed"):
    """A seed for ``np.random.default_rng``: a whole number >= 0 (or a sequence of them).

    >>> seed_arg(7)
    7
    >>> seed_arg("x")
    Traceback (most recent call last):
    ...
    TypeError: seed must be a whole number >= 0 (or a list of them) for np.random.default_rng; got 'x'.
    """
    msg = f"{name} must be a whole number >= 0 (or a list of them) for np.random.default_rng; got {_short(seed)}."
    if isinstance(seed, (list, tuple)) and seed:
        return [seed_arg(s, name) for s in seed]
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(msg)
    if seed < 0:
        raise ValueError(msg)
    return int(seed)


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
    if _not_a_number(value):
        raise TypeError(f"{name} must be a positive finite {what}; got {value!r}.")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive finite {what}; got {value!r}.") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be a positive finite {what}; got {value!r}.")
    return v


#: Range of a standard error of an image measurement (mm) the tests accept: beyond it
#: its square over- or underflows.
SIGMA_RANGE = (1e-12, 1e6)


def standard_error(value, name="sigma"):
    """A standard error in mm, ``1e-12 <= value <= 1e6`` (its square must stay a number).

    >>> standard_error(0.01)
    0.01
    >>> standard_error(1e300)
    Traceback (most recent call last):
    ...
    ValueError: sigma must be a standard error from 1e-12 to 1e+06 mm; got 1e+300.
    """
    v = positive(value, name, "standard error in mm")
    lo, hi = SIGMA_RANGE
    if not lo <= v <= hi:
        raise ValueError(f"{name} must be a standard error from {lo:g} to {hi:g} mm; got {value!r}.")
    return v


#: Range of a length in mm (a base, a model width, a height, a principal distance) the
#: formulas accept: from a picometre to 1,000 km, so that its powers stay numbers.
LENGTH_RANGE = (1e-9, 1e9)


def positive_lengths(**values):
    """Return the values as floats after checking they are positive lengths (mm) in :data:`LENGTH_RANGE`.

    >>> positive_lengths(b=90, d=80.0)
    [90.0, 80.0]
    >>> positive_lengths(h=-1)
    Traceback (most recent call last):
    ...
    ValueError: h must be a positive finite length in mm; got -1.
    >>> positive_lengths(h=1e300)
    Traceback (most recent call last):
    ...
    ValueError: h must be a length from 1e-09 to 1e+09 mm; got 1e+300. Give it in mm.
    """
    out = []
    lo, hi = LENGTH_RANGE
    for name, value in values.items():
        v = positive(value, name, "length in mm")
        if not lo <= v <= hi:
            raise ValueError(f"{name} must be a length from {lo:g} to {hi:g} mm; got {value!r}. Give it in mm.")
        out.append(v)
    return out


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


#: Largest magnitude of a coordinate, an element or a parallax (mm, radians) the formulas
#: accept: beyond it products of a few of them overflow.
MAGNITUDE_MAX = 1e12


def finite(name, value, hint="give finite values"):
    """Return ``value`` as a float array after checking it holds no NaN or inf (nor a magnitude
    above :data:`MAGNITUDE_MAX`).

    >>> finite("x", [1, 2]).tolist()
    [1.0, 2.0]
    >>> finite("x", [1, float("inf")], "drop the point")
    Traceback (most recent call last):
    ...
    ValueError: x must be finite but contains NaN or inf; drop the point.
    >>> finite("x", [1e300])
    Traceback (most recent call last):
    ...
    ValueError: x has a value of magnitude 1e+300, above 1e+12; give it in mm (radians for angles).
    """
    arr = real_array(value, name)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite but contains NaN or inf; {hint}.")
    _magnitude(arr, name)
    return arr


def _magnitude(arr, name):
    big = float(np.abs(arr).max()) if arr.size else 0.0
    if big > MAGNITUDE_MAX:
        raise ValueError(f"{name} has a value of magnitude {big:.3g}, above {MAGNITUDE_MAX:g}; give it in mm "
                         "(radians for angles).")


def real_number(value, name, what="number", *, lo=-MAGNITUDE_MAX, hi=MAGNITUDE_MAX, positive=False):
    """A real, finite scalar ``lo <= value <= hi`` (``> 0`` with ``positive``) as a float.

    TypeError for a boolean, a complex number, a string or anything that is not a number;
    ValueError for NaN, inf or a value out of range. Both name the argument.

    >>> real_number(2, "k")
    2.0
    >>> real_number(True, "k")
    Traceback (most recent call last):
    ...
    TypeError: k must be a real number; got True.
    >>> real_number(-1, "mu", "standard error in mm", lo=0)
    Traceback (most recent call last):
    ...
    ValueError: mu must be a finite standard error in mm from 0 to 1e+12; got -1.
    """
    if (isinstance(value, (str, bytes, bool, np.bool_)) or value is None or _not_a_number(value)
            or isinstance(value, (list, tuple, dict, np.ndarray)) and np.ndim(value) > 0):
        raise TypeError(f"{name} must be a real {what}; got {_short(value)}.")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real {what}; got {_short(value)}.") from None
    if not (math.isfinite(v) and lo <= v <= hi) or positive and not v > 0:
        rng = "> 0" if positive and lo <= 0 else f"from {lo:g} to {hi:g}"
        if positive and hi < MAGNITUDE_MAX:
            rng = f"> 0 and at most {hi:g}"
        raise ValueError(f"{name} must be a finite {what} {rng}; got {value!r}.")
    return v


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
    if isinstance(value, (str, bytes)) or value is None or _not_a_number(value):
        raise TypeError(f"{name} must be a finite {what}; got {value!r}.")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a finite {what}; got {value!r}.") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite {what}; got {value!r}.")
    _magnitude(arr, name)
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
