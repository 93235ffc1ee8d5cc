"""Hallert's relative orientation of a dependent pair from measured y-parallaxes.

The model (Hallert, eqs. 1–10) is the *linear* y-parallax model of a dependent
pair of near-vertical photographs over flat ground, in model scale.  Five
elements of the right picture are determined, always in this order::

    ELEMENTS = ("dby", "dbz", "dkappa", "dphi", "domega")   # mm, mm, rad, rad, rad

The orientation points are named ``"11"`` … ``"53"``: the first digit is the
row (1 … 5 at ``y = d, d/2, 0, -d/2, -d``), the second the column (1, 2, 3 at
``x = 0, b/2, b``); ``"31"`` and ``"33"`` are the principal points.

Sign convention
---------------
The paper prints no figure we can read, so the signs are fixed by the printed
formulas themselves: the design matrix :func:`design_matrix` is the one whose
least-squares solution *is* Hallert (1)–(5) as printed.  In a point
``(x, y)`` the y-parallax caused by the five elements is

.. math::

    p = -db_y - \\frac{y}{h}\\,db_z + (b - x)\\,d\\kappa
        - \\frac{(b - x)\\,y}{h}\\,d\\varphi + h\\left(1 + \\frac{y^2}{h^2}\\right) d\\omega ,

and the residual has the sign of Hallert's printed residual column,
``v = A x - p`` (Molnár's ``A x = l + v`` with ``l = p``).  With these signs the
values computed here are the values printed in the appendix.

Contents
--------
- :data:`POINTS15`, :data:`POINTS9`, :data:`POINTS6`, :data:`ELEMENTS`
- :func:`point_xy`, :func:`design_matrix` -- the model.
- :func:`relative_orientation` -- the general least-squares solution.
- :func:`six_point_solution` (1)–(7), :func:`nine_point_solution` (8)–(10),
  :func:`fifteen_point_solution` and the closed forms of ``[vv]``.
- :func:`solution_coefficients`, :func:`six_point_coefficients`,
  :func:`weight_numbers` -- Hallert's weight and correlation numbers.
- :func:`symbolic_design_matrix`, :func:`symbolic_normal_equations`,
  :func:`symbolic_solution`, :func:`printed_formulas` -- sympy versions.
- :func:`rounding_bound`, :func:`smallest_parallax_change` -- how far printed
  results may lie from values recomputed from rounded parallaxes.
- :func:`plot_residuals` -- residuals drawn at the point positions.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from numphot.adjust import Adjustment, NothingCheckedWarning, adjust

__all__ = [
    "POINTS15",
    "POINTS9",
    "POINTS6",
    "ELEMENTS",
    "point_xy",
    "design_matrix",
    "RelativeOrientation",
    "relative_orientation",
    "ClosedFormSolution",
    "six_point_solution",
    "six_point_vv",
    "nine_point_vv",
    "nine_point_vv_as_printed",
    "nine_point_solution",
    "fifteen_point_vv",
    "fifteen_point_solution",
    "solution_coefficients",
    "six_point_coefficients",
    "weight_numbers",
    "symbolic_design_matrix",
    "symbolic_normal_equations",
    "symbolic_solution",
    "printed_formulas",
    "rounding_bound",
    "ParallaxChange",
    "smallest_parallax_change",
    "plot_residuals",
]

#: Hallert's 15 orientation points, row by row (Fig. 3 of the paper).
POINTS15 = tuple(f"{r}{c}" for r in "12345" for c in "123")
#: The nine points of Fig. 1 / eqs. (8)–(10).
POINTS9 = ("11", "12", "13", "31", "32", "33", "51", "52", "53")
#: The six usual (von Gruber) points of eqs. (1)–(7).
POINTS6 = ("11", "13", "31", "33", "51", "53")
#: The five elements in the column order of :func:`design_matrix`.
ELEMENTS = ("dby", "dbz", "dkappa", "dphi", "domega")

_ROW_Y = {"1": 1.0, "2": 0.5, "3": 0.0, "4": -0.5, "5": -1.0}  # times d
_COL_X = {"1": 0.0, "2": 0.5, "3": 1.0}  # times b


# --------------------------------------------------------------------- input checks
def _check_geometry(**values):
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


def _names(names):
    if isinstance(names, str):
        names = [names]
    try:
        names = [str(n) for n in names]
    except TypeError:
        raise ValueError(f"point names must be a sequence of strings such as ['11', '13']; got {names!r}.") from None
    for n in names:
        if n in POINTS15:
            continue
        if len(n) > 2 and n[:2] in POINTS15:
            raise ValueError(
                f"point {n!r} has no known position: Hallert's additional points (11a, 13a, ...) are not "
                "located in the paper, so they cannot enter the adjustment. Leave them out; "
                f"valid names are {', '.join(POINTS15)}."
            )
        raise ValueError(f"unknown point name {n!r}; valid names are {', '.join(POINTS15)}.")
    return names


def point_xy(names, b, d):
    """Model coordinates ``(x, y)`` of Hallert's orientation points (Fig. 1 and 3).

    Parameters
    ----------
    names : str or sequence of str
        Point names ``"11"`` … ``"53"``: first digit the row 1 … 5 at
        ``y = d, d/2, 0, -d/2, -d``, second digit the column 1, 2, 3 at
        ``x = 0, b/2, b``.  ``"31"`` and ``"33"`` are the principal points.
    b, d : float
        Base and half model width in mm (> 0).

    Returns
    -------
    ndarray, shape (n, 2)
        ``x`` and ``y`` in mm.

    Raises
    ------
    ValueError
        For an unknown name (the message lists the valid ones), for the
        auxiliary points ``"11a"`` … (no known position), or non-positive b, d.

    Examples
    --------
    >>> point_xy(["11", "33", "52"], b=100, d=90)
    array([[  0.,  90.],
           [100.,   0.],
           [ 50., -90.]])
    """
    b, d = _check_geometry(b=b, d=d)
    names = _names(names)
    x = np.array([_COL_X[n[1]] for n in names]) * b
    y = np.array([_ROW_Y[n[0]] for n in names]) * d
    return np.column_stack([x, y]).reshape(len(names), 2)


def design_matrix(names, b, d, h):
    """Design matrix of the dependent-pair y-parallax model, Hallert (1)–(5).

    Row ``i`` holds the coefficients of ``(dby, dbz, dkappa, dphi, domega)``
    in the y-parallax of point ``names[i]`` at ``(x, y)``::

        [-1, -y/h, b - x, -(b - x) y / h, h (1 + y**2 / h**2)]

    so that ``p = A @ [dby, dbz, dkappa, dphi, domega]`` (mm; dby, dbz in mm,
    the angles in radians).  The signs are those for which the least-squares
    solution of ``A x = p`` is Hallert (1)–(5) exactly as printed (see the
    module docstring); residuals ``v = A x - p`` then have the sign of his
    printed residual column.

    Parameters
    ----------
    names : str or sequence of str
        Point names ``"11"`` … ``"53"``.
    b, d, h : float
        Base, half model width and projection distance in mm (all > 0).

    Returns
    -------
    ndarray, shape (len(names), 5)

    Raises
    ------
    ValueError
        For unknown point names or non-positive b, d, h.

    Examples
    --------
    >>> design_matrix(["11", "33"], b=100, d=100, h=150).round(3)
    array([[ -1.   ,  -0.667, 100.   , -66.667, 216.667],
           [ -1.   ,  -0.   ,   0.   ,  -0.   , 150.   ]])
    """
    b, d, h = _check_geometry(b=b, d=d, h=h)
    xy = point_xy(names, b, d)
    x, y = xy[:, 0], xy[:, 1]
    return np.column_stack([-np.ones_like(x), -y / h, b - x, -(b - x) * y / h, h + y**2 / h])


# ---------------------------------------------------------------- general solution
@dataclass(frozen=True)
class RelativeOrientation:
    """Result of :func:`relative_orientation` (Hallert's sign convention).

    Attributes
    ----------
    dby, dbz : float
        Base components, mm.
    dkappa, dphi, domega : float
        Rotations of the right picture, radians.
    mu : float
        Standard error of one y-parallax, ``sqrt([vv] / (n - 5))`` from the
        points used, mm (NaN for exactly five points).
    vv : float
        ``[vv]``, the square sum of the residuals of the points used, mm².
    residuals : dict
        ``v = A x - p`` (mm) for every given point, computed with the solution
        from the points used (the sign of Hallert's residual column).
    used : tuple of str
        The points that entered the adjustment.
    adjustment : numphot.adjust.Adjustment
        The least-squares adjustment of the points used (``Qxx``, ``Qvv``, ...).
    """

    dby: float
    dbz: float
    dkappa: float
    dphi: float
    domega: float
    mu: float
    vv: float
    residuals: dict
    used: tuple
    adjustment: Adjustment = field(repr=False)

    @property
    def x(self) -> np.ndarray:
        """The five elements as an array in the order of :data:`ELEMENTS`."""
        return np.array([self.dby, self.dbz, self.dkappa, self.dphi, self.domega])

    @property
    def n(self) -> int:
        """Number of points used."""
        return len(self.used)


def _parallax_dict(parallaxes):
    if not isinstance(parallaxes, Mapping):
        raise ValueError(
            "parallaxes must map point names to y-parallaxes in mm, e.g. {'11': 0.340, '13': 0.816, ...}; "
            f"got {type(parallaxes).__name__}."
        )
    names = _names(list(parallaxes))
    values = {}
    for n, key in zip(names, parallaxes):
        try:
            values[n] = float(parallaxes[key])
        except (TypeError, ValueError):
            raise ValueError(f"the y-parallax of point {n!r} must be a number in mm; got {parallaxes[key]!r}.") from None
    if len(values) != len(names):
        raise ValueError("a point is given twice in parallaxes; give each point once.")
    return values


def relative_orientation(parallaxes, b, d, h, use=None):
    """Least-squares relative orientation from y-parallaxes, Hallert (1)–(10).

    Solves ``A x = p + v`` (Molnár 2.1) with the design matrix of
    :func:`design_matrix` for the five elements of the right picture of a
    dependent pair, for any set of at least five of the points ``11`` … ``53``.
    With the six, nine or fifteen symmetric points it reproduces Hallert's
    closed forms (1)–(10); the values are in his sign convention, i.e. the
    values printed in his appendix.

    Parameters
    ----------
    parallaxes : mapping of str to float
        Measured y-parallaxes in mm, keyed by point name.
    b, d, h : float
        Base, half model width, projection distance in mm.
    use : sequence of str, optional
        Points that enter the adjustment (default: all given).  The residuals
        are reported for every given point.

    Returns
    -------
    RelativeOrientation
        ``dby, dbz`` (mm), ``dkappa, dphi, domega`` (rad), ``mu`` (mm),
        ``vv`` (mm²), ``residuals`` (dict, mm), ``adjustment``.

    Raises
    ------
    ValueError
        Fewer than five usable points; unknown names or points without a known
        position (``"11a"`` …); a name in ``use`` that has no parallax;
        NaN or inf values; non-positive b, d, h; or points that cannot separate
        the five elements (the message names the elements that go together).

    Examples
    --------
    Camera A, operator Dowdy (Hallert's appendix 2.1):

    >>> p = {"11": .340, "13": .816, "31": 0.0, "33": .802, "51": .384, "53": 1.490}
    >>> ro = relative_orientation(p, b=100, d=100, h=150)
    >>> round(ro.dkappa, 6), round(ro.dphi, 6), round(ro.dbz, 3), round(ro.mu, 3)
    (-0.007947, -0.004725, 0.506, 0.006)
    >>> round(ro.residuals["31"], 3)
    0.004
    """
    b, d, h = _check_geometry(b=b, d=d, h=h)
    p = _parallax_dict(parallaxes)
    bad = [n for n, v in p.items() if not math.isfinite(v)]
    if use is None:
        used = [n for n in p if n not in bad]
        if bad and len(used) < 5:
            raise ValueError(
                f"relative orientation needs at least 5 points with finite y-parallaxes; got {len(used)} "
                f"(point {bad[0]!r} has {p[bad[0]]} as y-parallax). Remove it or measure it again."
            )
        if bad:
            raise ValueError(
                f"point {bad[0]!r} has a non-finite y-parallax ({p[bad[0]]}). Remove it from parallaxes, "
                "leave it out with use=..., or measure it again."
            )
    else:
        used = _names(use)
        if len(set(used)) != len(used):
            dup = next(n for n in used if used.count(n) > 1)
            raise ValueError(f"point {dup!r} appears twice in use; name each point once.")
        missing = [n for n in used if n not in p]
        if missing:
            raise ValueError(
                f"point {missing[0]!r} is in use but has no y-parallax in parallaxes; measure it or drop it from use."
            )
        bad_used = [n for n in used if n in bad]
        if bad_used:
            raise ValueError(
                f"point {bad_used[0]!r} has a non-finite y-parallax ({p[bad_used[0]]}); leave it out of use "
                "or measure it again."
            )
    if len(used) < 5:
        raise ValueError(
            f"relative orientation needs at least 5 points with finite y-parallaxes to determine the five "
            f"elements; got {len(used)} ({', '.join(used) or 'none'}). Add points."
        )
    A = design_matrix(used, b, d, h)
    l = np.array([p[n] for n in used])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NothingCheckedWarning)
            adj = adjust(A, l, names=ELEMENTS)
    except ValueError as exc:
        raise ValueError(
            f"the points {', '.join(used)} cannot separate the five elements of the relative orientation: "
            f"{exc}"
        ) from None
    if adj.r == 0:
        warnings.warn(
            "exactly five points: the solution fits them exactly, mu is undefined (NaN) and nothing is "
            "checked. Measure more points.",
            NothingCheckedWarning,
            stacklevel=2,
        )
    given = [n for n in p if math.isfinite(p[n])]
    v_all = design_matrix(given, b, d, h) @ adj.x - np.array([p[n] for n in given])
    residuals = {n: float(v) for n, v in zip(given, v_all)}
    residuals.update({n: float("nan") for n in p if n not in residuals})
    vv = float(adj.v @ adj.v)
    mu = float(np.sqrt(vv / adj.r)) if adj.r > 0 else float("nan")
    x = adj.x
    return RelativeOrientation(
        dby=float(x[0]), dbz=float(x[1]), dkappa=float(x[2]), dphi=float(x[3]), domega=float(x[4]),
        mu=mu, vv=vv, residuals=residuals, used=tuple(used), adjustment=adj,
    )
