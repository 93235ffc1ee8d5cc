"""Input checks shared by the modules (private).

One place for the messages a student sees most often, so that every module
says the same thing in the same words.
"""
from __future__ import annotations

import math

__all__ = ["positive_lengths", "principal_distance"]


def positive_lengths(**values):
    """Return the values as floats after checking they are positive finite lengths (mm).

    >>> positive_lengths(b=90, d=80.0)
    [90.0, 80.0]
    >>> positive_lengths(h=-1)
    Traceback (most recent call last):
    ...
    ValueError: h must be a positive finite length in mm; got -1.
    """
    out = []
    for name, value in values.items():
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a number (mm); got {value!r}.") from None
        if not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be a positive finite length in mm; got {value!r}.")
        out.append(v)
    return out


def principal_distance(c):
    """Return the principal distance ``c`` (mm) as a float after checking it is positive.

    >>> principal_distance(152)
    152.0
    >>> principal_distance(0)
    Traceback (most recent call last):
    ...
    ValueError: the principal distance c must be a positive number of mm; got 0.0.
    """
    try:
        c = float(c)
    except (TypeError, ValueError):
        raise ValueError(f"the principal distance c must be a number of mm; got {c!r}.") from None
    if not math.isfinite(c) or c <= 0:
        raise ValueError(f"the principal distance c must be a positive number of mm; got {c}.")
    return c
