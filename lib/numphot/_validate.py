"""Input checks shared by the modules (private).

One place for the messages a student sees most often, so that every module
says the same thing in the same words.
"""
from __future__ import annotations

import math

__all__ = ["positive_lengths"]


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
