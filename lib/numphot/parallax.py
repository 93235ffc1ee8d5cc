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
- :func:`point_xy`, :func:`design_matrix`, :func:`design_matrix_xy` -- the model.
- :func:`relative_orientation` -- the general least-squares solution;
  :func:`inseparable_elements` -- which elements a point set cannot separate.
- :func:`six_point_solution` (1)–(7), :func:`nine_point_solution` (8)–(10),
  :func:`fifteen_point_solution` and the closed forms of ``[vv]``.
- :func:`solution_coefficients`, :func:`six_point_coefficients`,
  :func:`weight_numbers` -- Hallert's weight and correlation numbers.
- :func:`symbolic_design_matrix`, :func:`symbolic_normal_equations`,
  :func:`symbolic_solution`, :func:`printed_formulas` -- sympy versions.
- :func:`rounding_bound`, :func:`smallest_parallax_change` -- how far printed
  results may lie from values recomputed from rounded parallaxes.
- :func:`recompute_appendix`, :func:`format_comparison` -- Hallert's appendix,
  printed versus recomputed.
- :func:`symmetry_components`, :func:`symmetry_rms`, :func:`distortion_parallaxes`
  -- reading distortion from the symmetry of the residuals.
- :func:`plot_residuals`, :func:`plot_correlation` -- pictures.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from numphot._validate import positive_lengths
from numphot.adjust import Adjustment, NothingCheckedWarning, adjust

__all__ = [
    "POINTS15",
    "POINTS9",
    "POINTS6",
    "ELEMENTS",
    "point_xy",
    "design_matrix",
    "design_matrix_xy",
    "distortion_parallaxes",
    "RelativeOrientation",
    "relative_orientation",
    "inseparable_elements",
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
    "parallax_symbols",
    "symbolic_normal_equations",
    "symbolic_solution",
    "printed_formulas",
    "rounding_bound",
    "ParallaxChange",
    "smallest_parallax_change",
    "plot_residuals",
    "plot_correlation",
    "SYMMETRY_CLASSES",
    "symmetry_components",
    "symmetry_rms",
    "AppendixCheck",
    "recompute_appendix",
    "format_comparison",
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
    b, d = positive_lengths(b=b, d=d)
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
    b, d, h = positive_lengths(b=b, d=d, h=h)
    return design_matrix_xy(point_xy(names, b, d), b, h)


def design_matrix_xy(xy, b, h):
    """Design matrix of the y-parallax model for arbitrary model positions ``(x, y)`` (mm).

    The same rows as :func:`design_matrix` (Hallert (1)–(5) sign convention),
    for points that are not among ``11`` … ``53``, e.g. the auxiliary points
    at positions inferred from the appendix (:func:`numphot.data.hallert_auxiliary_positions`).

    Parameters
    ----------
    xy : array_like, shape (n, 2)
        Model coordinates in mm (origin under the left projection centre).
    b, h : float
        Base and projection distance in mm.

    Examples
    --------
    >>> bool(np.allclose(design_matrix_xy([[0, 100]], 100, 150), design_matrix(["11"], 100, 100, 150)))
    True
    """
    b, h = positive_lengths(b=b, h=h)
    xy = np.asarray(xy, dtype=float)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(f"xy must have shape (n, 2) (x and y in mm); got {xy.shape}.")
    if not np.all(np.isfinite(xy)):
        raise ValueError("xy contains NaN or infinite coordinates; give finite positions in mm.")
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


def _rref_rows(M, tol=1e-9):
    """Rows of the reduced row echelon form of M (numpy, partial pivoting)."""
    M = np.array(M, dtype=float)
    rows, cols = M.shape
    r = 0
    for c in range(cols):
        if r == rows:
            break
        piv = r + int(np.argmax(np.abs(M[r:, c])))
        if abs(M[piv, c]) <= tol:
            continue
        M[[r, piv]] = M[[piv, r]]
        M[r] /= M[r, c]
        for i in range(rows):
            if i != r:
                M[i] -= M[i, c] * M[r]
        r += 1
    return M[:r]


def inseparable_elements(names, b, d, h):
    """Groups of elements that a set of points cannot tell apart (empty list if none).

    Each group is a tuple of element names whose effects on the y-parallaxes
    of these points are linearly dependent (a null vector of the design
    matrix, brought to its sparsest form by row reduction), e.g. five points
    in column 1 give ``[("dby", "dkappa"), ("dbz", "dphi")]``; an element
    that changes none of the parallaxes is a group of its own.

    Examples
    --------
    >>> inseparable_elements(["11", "21", "31", "41", "51"], 100, 100, 150)
    [('dby', 'dkappa'), ('dbz', 'dphi')]
    >>> inseparable_elements(POINTS6, 100, 100, 150)
    []
    """
    A = design_matrix(names, b, d, h)
    col = np.linalg.norm(A, axis=0)
    groups = [(ELEMENTS[j],) for j in np.flatnonzero(col <= 1e-12 * max(col.max(), 1.0))]
    keep = np.flatnonzero(col > 1e-12 * max(col.max(), 1.0))
    As = A[:, keep] / col[keep]
    _, sv, Vt = np.linalg.svd(As, full_matrices=True)
    sfull = np.zeros(As.shape[1])
    sfull[: sv.size] = sv
    null = Vt[sfull <= 1e-10 * max(sfull.max(), 1e-300)]
    if null.size:
        for row in _rref_rows(null):
            groups.append(tuple(ELEMENTS[keep[j]] for j in np.flatnonzero(np.abs(row) > 1e-8)))
    return groups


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
    b, d, h = positive_lengths(b=b, d=d, h=h)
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
    groups = inseparable_elements(used, b, d, h)
    if groups:
        parts = []
        for g in groups:
            if len(g) == 1:
                parts.append(f"the parallaxes in these points do not depend on {g[0]} at all")
            else:
                parts.append(f"a combination of {', '.join(g[:-1])} and {g[-1]} leaves every parallax of "
                             "these points unchanged")
        raise ValueError(
            f"the points {', '.join(used)} cannot separate the five elements of the relative orientation: "
            f"{'; '.join(parts)}. Add points in another row or column (e.g. the six points 11, 13, 31, 33, 51, 53)."
        )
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


# ------------------------------------------------------------------ closed forms
@dataclass(frozen=True)
class ClosedFormSolution:
    """Elements, ``[vv]`` and ``mu`` from one of Hallert's closed forms.

    The attributes are floats, or arrays when the parallaxes were arrays
    (one solution per entry).  Units: dby, dbz, mu in mm; the angles in
    radians; vv in mm².  ``n`` is the number of points of the closed form.
    """

    dby: object
    dbz: object
    dkappa: object
    dphi: object
    domega: object
    vv: object
    mu: object
    n: int

    @property
    def x(self) -> np.ndarray:
        """The five elements stacked in the order of :data:`ELEMENTS`."""
        return np.array([self.dby, self.dbz, self.dkappa, self.dphi, self.domega])


def _grid(p, names):
    """Return the parallaxes of ``names`` as a dict of float arrays (checked)."""
    if not isinstance(p, Mapping):
        raise ValueError(
            f"p must map point names to y-parallaxes in mm, e.g. {{'11': 0.34, ...}}; got {type(p).__name__}."
        )
    keys = {str(k): k for k in p}
    missing = [n for n in names if n not in keys]
    if missing:
        raise ValueError(
            f"this closed form needs the y-parallaxes of the points {', '.join(names)}; "
            f"missing: {', '.join(missing)}. Measure them or use relative_orientation()."
        )
    out = {}
    for n in names:
        try:
            v = np.asarray(p[keys[n]], dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"the y-parallax of point {n!r} must be numeric (mm); got {p[keys[n]]!r}.") from None
        if not np.all(np.isfinite(v)):
            raise ValueError(f"the y-parallax of point {n!r} is NaN or infinite; measure it again.")
        out[n] = v
    return out


def _scalar(v):
    v = np.asarray(v, dtype=float)
    return float(v) if v.ndim == 0 else v


def six_point_vv(p):
    """``[vv]`` of the six-point adjustment, Hallert (6).

    ``[vv] = (-2 p31 + 2 p33 + p11 - p13 + p51 - p53)**2 / 12`` (mm²).  The
    redundancy is one, so the residuals are all multiples of the one
    misclosure in the brackets: ``v = -w/12 * (1, -1, -2, 2, 1, -1)`` in the
    points ``11, 13, 31, 33, 51, 53``.

    Examples
    --------
    >>> round(six_point_vv({"11": .340, "13": .816, "31": 0, "33": .802, "51": .384, "53": 1.490}), 8)
    4.033e-05
    """
    q = _grid(p, POINTS6)
    w = -2 * q["31"] + 2 * q["33"] + q["11"] - q["13"] + q["51"] - q["53"]
    return _scalar(w**2 / 12.0)


def six_point_solution(p, b, d, h):
    """Hallert's closed-form solution for the six points 11, 13, 31, 33, 51, 53, eqs. (1)–(7).

    (1) ``dby = -p31 (1/3 + h²/2d²) - p33 (2/3 + h²/2d²) + (p11 + p51)(1/6 + h²/4d²) - (p13 + p53)(1/6 - h²/4d²)``;
    (2) ``dkappa = (p11 - p13 + p31 - p33 + p51 - p53) / 3b``;
    (3) ``dbz = h (p53 - p13) / 2d``;
    (4) ``dphi = h (p51 - p53 - p11 + p13) / 2db``;
    (5) ``domega = h (-2 p31 - 2 p33 + p11 + p13 + p51 + p53) / 4d²``;
    (6) ``[vv]`` (see :func:`six_point_vv`); (7) ``mu = sqrt([vv])`` (redundancy 1).

    Parameters
    ----------
    p : mapping of str to float or array
        y-parallaxes (mm) of at least the six points; other points are ignored.
        Arrays broadcast (many models at once).
    b, d, h : float
        Base, half model width, projection distance (mm).

    Returns
    -------
    ClosedFormSolution
        In Hallert's sign convention (as :func:`relative_orientation`).

    Examples
    --------
    Camera A, Mahoney (appendix 2.1):

    >>> p = {"11": .322, "13": -.304, "31": 0, "33": -.332, "51": .436, "53": .376}
    >>> s = six_point_solution(p, b=100, d=100, h=150)
    >>> round(s.dkappa, 6), round(s.dphi, 6), round(s.dby, 3), round(s.dbz, 3)
    (0.003393, -0.004245, 1.176, 0.51)
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    q = _grid(p, POINTS6)
    H = h**2 / d**2
    dby = (-q["31"] * (1 / 3 + H / 2) - q["33"] * (2 / 3 + H / 2)
           + (q["11"] + q["51"]) * (1 / 6 + H / 4) - (q["13"] + q["53"]) * (1 / 6 - H / 4))
    dkappa = (q["11"] - q["13"] + q["31"] - q["33"] + q["51"] - q["53"]) / (3 * b)
    dbz = h / (2 * d) * (q["53"] - q["13"])
    dphi = h / (2 * d * b) * (q["51"] - q["53"] - q["11"] + q["13"])
    domega = h / (4 * d**2) * (-2 * q["31"] - 2 * q["33"] + q["11"] + q["13"] + q["51"] + q["53"])
    vv = six_point_vv(p)
    return ClosedFormSolution(
        dby=_scalar(dby), dbz=_scalar(dbz), dkappa=_scalar(dkappa), dphi=_scalar(dphi),
        domega=_scalar(domega), vv=vv, mu=_scalar(np.sqrt(vv)), n=6,
    )


def _second_differences(q, rows):
    """Row second differences ``s_r = p_r1 - 2 p_r2 + p_r3`` (zero for a straight row)."""
    return [q[r + "1"] - 2 * q[r + "2"] + q[r + "3"] for r in rows]


def nine_point_vv(p):
    """``[vv]`` of the nine-point adjustment, Hallert (8) in its corrected reading.

    ``[vv] = (1/12)(-2 p31 + 2 p33 + p11 - p13 + p51 - p53)**2
    + (1/6){(p11 + p13 - 2 p12)**2 + (p31 + p33 - 2 p32)**2 + (p51 + p53 - 2 p52)**2}``.

    The OCR of the paper prints the braces garbled; read literally (the 1/6
    on the first square only, see :func:`nine_point_vv_as_printed`) the
    expression disagrees with the least-squares ``[vv]``.  With the factor
    1/6 on all three second differences it is exact: the model is linear in
    ``x`` along each row, so the middle point of a row is checked only through
    the row's second difference (weight 1/6), and the six outer points through
    the misclosure of (6).

    Examples
    --------
    >>> p = dict(zip(POINTS9, [.340, .590, .816, 0, .382, .802, .384, .936, 1.490]))
    >>> round(nine_point_vv(p), 8)
    0.00037767
    """
    q = _grid(p, POINTS9)
    w = -2 * q["31"] + 2 * q["33"] + q["11"] - q["13"] + q["51"] - q["53"]
    s = _second_differences(q, "135")
    return _scalar(w**2 / 12.0 + (s[0] ** 2 + s[1] ** 2 + s[2] ** 2) / 6.0)


def nine_point_vv_as_printed(p):
    """Hallert (8) read literally from the OCR: ``1/6`` on the first square only.

    ``[vv] = (1/12)(...)**2 + (1/6)(p11 + p13 - 2 p12)**2 + (p31 + p33 - 2 p32)**2
    + (p51 + p53 - 2 p52)**2``.  This reading is **wrong** (it is not the
    least-squares [vv]); it is kept to show that, see :func:`nine_point_vv`.

    Examples
    --------
    >>> p = dict(zip(POINTS9, [0, 0, 0, 0, 0.006, 0, 0, 0, 0]))  # one blunder in 32
    >>> round(nine_point_vv(p) * 1e6, 3), round(nine_point_vv_as_printed(p) * 1e6, 3)
    (24.0, 144.0)
    """
    q = _grid(p, POINTS9)
    w = -2 * q["31"] + 2 * q["33"] + q["11"] - q["13"] + q["51"] - q["53"]
    s = _second_differences(q, "135")
    return _scalar(w**2 / 12.0 + s[0] ** 2 / 6.0 + s[1] ** 2 + s[2] ** 2)


def nine_point_solution(p, b, d, h):
    """Closed-form solution for the nine points 11 … 53 of Fig. 1, Hallert (8)–(10).

    ``dkappa`` and ``dphi`` are (2) and (4) unchanged (the middle column does
    not depend on them beyond the outer ones); the others are::

        dby    = [d² (p11 - p13 - p31 - 2 p32 - 3 p33 + p51 - p53) + h² (R1 - 2 R3 + R5)] / 6d²
        dbz    = h (-p51 + 5 p53 + p11 - 5 p13 + 2 p52 - 2 p12) / 12d          (10)
        domega = h (R1 - 2 R3 + R5) / 6d²

    with the row sums ``R_r = p_r1 + p_r2 + p_r3``; ``[vv]`` is (8) (see
    :func:`nine_point_vv`) and ``mu = sqrt([vv]) / 2`` (9), redundancy 4.
    (10) is Hallert's corrected form; it agrees with the normal equations.

    Examples
    --------
    >>> p = dict(zip(POINTS9, [.340, .590, .816, 0, .382, .802, .384, .936, 1.490]))
    >>> s = nine_point_solution(p, b=100, d=100, h=150)
    >>> round(s.mu, 3), round(s.dbz, 4)   # camera A, Dowdy: mu9 = 0.010 printed
    (0.01, 0.5022)
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    q = _grid(p, POINTS9)
    R = {r: q[r + "1"] + q[r + "2"] + q[r + "3"] for r in "135"}
    dby = (d**2 * (q["11"] - q["13"] - q["31"] - 2 * q["32"] - 3 * q["33"] + q["51"] - q["53"])
           + h**2 * (R["1"] - 2 * R["3"] + R["5"])) / (6 * d**2)
    dbz = h / (12 * d) * (-q["51"] + 5 * q["53"] + q["11"] - 5 * q["13"] + 2 * q["52"] - 2 * q["12"])
    dkappa = (q["11"] - q["13"] + q["31"] - q["33"] + q["51"] - q["53"]) / (3 * b)
    dphi = h / (2 * d * b) * (q["51"] - q["53"] - q["11"] + q["13"])
    domega = h / (6 * d**2) * (R["1"] - 2 * R["3"] + R["5"])
    vv = nine_point_vv(p)
    return ClosedFormSolution(
        dby=_scalar(dby), dbz=_scalar(dbz), dkappa=_scalar(dkappa), dphi=_scalar(dphi),
        domega=_scalar(domega), vv=vv, mu=_scalar(np.sqrt(vv) / 2.0), n=9,
    )


#: Orthogonal contrasts of five equally spaced rows (orders 2, 3, 4) and their squared norms.
_ROW_CONTRASTS = {
    2: (np.array([2.0, -1.0, -2.0, -1.0, 2.0]), 14.0),
    3: (np.array([-1.0, 2.0, 0.0, -2.0, 1.0]), 10.0),
    4: (np.array([1.0, -4.0, 6.0, -4.0, 1.0]), 70.0),
}


def fifteen_point_vv(p):
    """``[vv]`` of the fifteen-point adjustment in closed form (derived with sympy).

    The model is spanned by ``1, x, y, xy, y²`` on the 3 × 5 grid, so ``[vv]``
    is the sum of the squared orthogonal contrasts outside that span (ten, one
    per degree of freedom), independent of b, d, h::

        [vv] = (1/6) sum_r s_r**2
             + (-R1 + 2 R2 - 2 R4 + R5)**2 / 30 + (R1 - 4 R2 + 6 R3 - 4 R4 + R5)**2 / 210
             + (2 T1 - T2 - 2 T3 - T4 + 2 T5)**2 / 28 + (-T1 + 2 T2 - 2 T4 + T5)**2 / 20
             + (T1 - 4 T2 + 6 T3 - 4 T4 + T5)**2 / 140

    with row second differences ``s_r = p_r1 - 2 p_r2 + p_r3``, row sums
    ``R_r = p_r1 + p_r2 + p_r3`` and row differences ``T_r = p_r3 - p_r1``.
    ``mu15 = sqrt([vv] / 10)``.

    Examples
    --------
    >>> p = {n: 0.0 for n in POINTS15}
    >>> p["22"] = 0.010                     # a single error in the model centre row 2
    >>> round(fifteen_point_vv(p) * 1e6, 4) # 1e-4 * (1 - q) where q = 1 - 368/420
    87.619
    """
    q = _grid(p, POINTS15)
    rows = "12345"
    s = np.array(np.broadcast_arrays(*_second_differences(q, rows)))
    R = np.array(np.broadcast_arrays(*[q[r + "1"] + q[r + "2"] + q[r + "3"] for r in rows]))
    T = np.array(np.broadcast_arrays(*[q[r + "3"] - q[r + "1"] for r in rows]))
    vv = (s**2).sum(axis=0) / 6.0
    for k in (3, 4):
        c, nn = _ROW_CONTRASTS[k]
        vv = vv + np.tensordot(c, R, axes=1) ** 2 / (3 * nn)
    for k in (2, 3, 4):
        c, nn = _ROW_CONTRASTS[k]
        vv = vv + np.tensordot(c, T, axes=1) ** 2 / (2 * nn)
    return _scalar(vv)


def fifteen_point_solution(p, b, d, h):
    """Closed-form solution for all fifteen points 11 … 53 (derived with sympy).

    With ``R_r``, ``T_r`` as in :func:`fifteen_point_vv`, ``D_r = p_r1 - p_r3``,
    row heights ``eta = (2, 1, 0, -1, -2)`` and ``zeta = (2, -1, -2, -1, 2)``::

        dkappa = sum_r D_r / 5b
        dphi   = -h sum_r eta_r D_r / 5bd
        dbz    = h sum_r eta_r (p_r1 - 2 p_r2 - 5 p_r3) / 30d
        domega = 2h sum_r zeta_r R_r / 21d²
        dby    = [d² sum_rc K_rc p_rc + 20 h² sum_r zeta_r R_r] / 210d²,
                 K_rc = a_r - 21 (c - 1),  a = (27, -3, -13, -3, 27)

    ``[vv]`` from :func:`fifteen_point_vv`, ``mu = sqrt([vv] / 10)``.

    Examples
    --------
    >>> import numpy as np
    >>> p = dict(zip(POINTS15, design_matrix(POINTS15, 90, 90, 153) @ [0.1, 0.2, 1e-3, 2e-3, 3e-3]))
    >>> s = fifteen_point_solution(p, 90, 90, 153)
    >>> np.round(s.x, 9).tolist(), round(s.vv, 15)
    ([0.1, 0.2, 0.001, 0.002, 0.003], 0.0)
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    q = _grid(p, POINTS15)
    eta = np.array([2.0, 1.0, 0.0, -1.0, -2.0])
    zeta = np.array([2.0, -1.0, -2.0, -1.0, 2.0])
    a = np.array([27.0, -3.0, -13.0, -3.0, 27.0])
    P = np.array(np.broadcast_arrays(*[q[n] for n in POINTS15]))
    P = P.reshape((5, 3) + P.shape[1:])
    R = P.sum(axis=1)
    D = P[:, 0] - P[:, 2]
    K = a[:, None] - 21.0 * np.arange(3)[None, :]
    dkappa = D.sum(axis=0) / (5 * b)
    dphi = -h * np.tensordot(eta, D, axes=1) / (5 * b * d)
    dbz = h * np.tensordot(eta, P[:, 0] - 2 * P[:, 1] - 5 * P[:, 2], axes=1) / (30 * d)
    domega = 2 * h * np.tensordot(zeta, R, axes=1) / (21 * d**2)
    dby = (d**2 * np.tensordot(K, P, axes=2) + 20 * h**2 * np.tensordot(zeta, R, axes=1)) / (210 * d**2)
    vv = fifteen_point_vv(p)
    return ClosedFormSolution(
        dby=_scalar(dby), dbz=_scalar(dbz), dkappa=_scalar(dkappa), dphi=_scalar(dphi),
        domega=_scalar(domega), vv=vv, mu=_scalar(np.sqrt(np.asarray(vv) / 10.0)), n=15,
    )


# ---------------------------------------------------- weight and correlation numbers
def six_point_coefficients(b, d, h):
    """Coefficients of Hallert's printed solution formulas (1)–(5), a 5 × 6 matrix.

    Row ``j`` holds the coefficients of ``p11, p13, p31, p33, p51, p53``
    (:data:`POINTS6`) in the formula for element ``ELEMENTS[j]``, typed from
    the paper, so that ``x = G @ p``.

    Examples
    --------
    >>> G = six_point_coefficients(100, 100, 150)
    >>> G[2] * 300                       # (2): dkappa = (p11 - p13 + p31 - p33 + p51 - p53) / 3b
    array([ 1., -1.,  1., -1.,  1., -1.])
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    H = h**2 / d**2
    return np.array([
        [1 / 6 + H / 4, -(1 / 6 - H / 4), -(1 / 3 + H / 2), -(2 / 3 + H / 2), 1 / 6 + H / 4, -(1 / 6 - H / 4)],
        [0.0, -h / (2 * d), 0.0, 0.0, 0.0, h / (2 * d)],
        np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0]) / (3 * b),
        np.array([-1.0, 1.0, 0.0, 0.0, 1.0, -1.0]) * h / (2 * d * b),
        np.array([1.0, 1.0, -2.0, -2.0, 1.0, 1.0]) * h / (4 * d**2),
    ])


def solution_coefficients(names, b, d, h):
    """Coefficients ``G`` of the linear solution formulas ``x = G p`` for any point set.

    ``G = (A^T A)^-1 A^T`` (computed by least squares with the identity as
    right-hand side, i.e. without forming ``Qxx``).  For the six points it is
    :func:`six_point_coefficients`, Hallert (1)–(5).

    Parameters
    ----------
    names : sequence of str
        At least five points that separate the five elements.
    b, d, h : float
        mm.

    Returns
    -------
    ndarray, shape (5, len(names))

    Raises
    ------
    ValueError
        Unknown names, fewer than five points, or a point set that cannot
        separate the elements.

    Examples
    --------
    >>> G = solution_coefficients(POINTS6, 100, 100, 150)
    >>> bool(np.allclose(G, six_point_coefficients(100, 100, 150)))
    True
    """
    names = _names(names)
    if len(names) < 5:
        raise ValueError(f"the five elements need at least 5 points; got {len(names)}. Add points.")
    A = design_matrix(names, b, d, h)
    col = np.linalg.norm(A, axis=0)
    col[col == 0] = 1.0
    G, _, rank, _ = np.linalg.lstsq(A / col, np.eye(len(names)), rcond=None)
    if rank < 5:
        relative_orientation(dict.fromkeys(names, 0.0), b, d, h)  # raises with the inseparable elements
    return G / col[:, None]


def weight_numbers(names, b, d, h):
    """Hallert's weight and correlation numbers of the five elements (5 × 5).

    By Hallert's definition (section 1, after Tienstra): the *weight number* of
    an element is the square sum of the coefficients of the y-parallaxes in its
    linear solution formula, the *correlation number* of two elements the
    product sum of corresponding coefficients, i.e. ``G G^T`` with ``G`` from
    :func:`solution_coefficients`.  Because ``G = (A^T A)^-1 A^T`` this equals
    the cofactor matrix ``Qxx = (A^T A)^-1`` of the least-squares adjustment;
    multiplied by ``mu**2`` it is the covariance matrix of the elements.
    Units: mm-element rows/columns, so ``Q[0, 0]`` is dimensionless
    (mm²/mm²), ``Q[2, 2]`` in 1/mm², ...

    Examples
    --------
    >>> Q = weight_numbers(POINTS6, b=100, d=100, h=150)
    >>> round(float(Q[2, 2]) * 100**2, 4)                  # 2 / (3 b²) for dkappa
    0.6667
    >>> round(float(Q[3, 3]) * 100**4 / 150**2, 4)          # h² / (b² d²) for dphi
    1.0
    """
    G = solution_coefficients(names, b, d, h)
    return G @ G.T


# --------------------------------------------------------------------------- sympy
def _sympy():
    import sympy as sp  # imported here: sympy is slow to import and only the symbolic helpers need it

    return sp


def _symbols():
    sp = _sympy()
    return sp.symbols("b d h", positive=True)


def symbolic_design_matrix(names):
    """The design matrix of :func:`design_matrix` as a sympy Matrix in ``b, d, h``.

    Examples
    --------
    >>> symbolic_design_matrix(["11"])
    Matrix([[-1, -d/h, b, -b*d/h, d**2/h + h]])
    """
    sp = _sympy()
    b, d, h = _symbols()
    names = _names(names)
    rows = []
    for n in names:
        x = sp.Rational(_COL_X[n[1]]).limit_denominator(2) * b
        y = sp.Rational(_ROW_Y[n[0]]).limit_denominator(2) * d
        rows.append([-1, -y / h, b - x, -(b - x) * y / h, h + y**2 / h])
    return sp.Matrix(rows)


def parallax_symbols(names):
    """sympy symbols ``p11, p13, ...`` for the y-parallaxes of ``names``.

    Examples
    --------
    >>> parallax_symbols(["11", "53"])
    Matrix([
    [p11],
    [p53]])
    """
    sp = _sympy()
    return sp.Matrix([sp.Symbol("p" + n) for n in _names(names)])


def symbolic_normal_equations(names):
    """Normal equations ``N x = n`` of the y-parallax adjustment, symbolic.

    Returns ``(N, n)`` with ``N = A^T A`` (5 × 5) and ``n = A^T p`` (5 × 1) in the
    symbols ``b, d, h`` and ``p11`` … (see :func:`parallax_symbols`); the
    unknowns are in the order of :data:`ELEMENTS`.

    Examples
    --------
    >>> N, n = symbolic_normal_equations(POINTS6)
    >>> N[2, 2], n[2]
    (3*b**2, b*p11 + b*p31 + b*p51)
    """
    A = symbolic_design_matrix(names)
    p = parallax_symbols(names)
    return A.T * A, A.T * p


def symbolic_solution(names):
    """Symbolic least-squares solution for a point set: elements, ``[vv]`` and ``Qxx``.

    Returns a dict with the keys of :data:`ELEMENTS` (expressions in b, d, h and
    the parallaxes), ``"vv"`` (the square sum of the residuals), ``"r"``
    (redundancy), ``"Qxx"`` (sympy Matrix) and ``"v"`` (residual vector
    ``A x - p``).  For 15 points this takes about two seconds.

    Examples
    --------
    >>> s = symbolic_solution(POINTS6)
    >>> s["dkappa"]
    (p11 - p13 + p31 - p33 + p51 - p53)/(3*b)
    """
    sp = _sympy()
    A = symbolic_design_matrix(names)
    p = parallax_symbols(names)
    N, n = A.T * A, A.T * p
    Qxx = N.inv().applyfunc(sp.simplify)
    x = (Qxx * n).applyfunc(sp.factor)
    v = (A * x - p).applyfunc(sp.cancel)
    vv = sp.factor(sp.expand((p.T * p)[0] - (n.T * x)[0]))  # v'v = p'p - n'x (normal equations)
    out = {name: x[j] for j, name in enumerate(ELEMENTS)}
    out.update(vv=vv, Qxx=Qxx, v=v, r=A.shape[0] - 5)
    return out


def printed_formulas():
    """Hallert's printed formulas as sympy expressions, keyed by equation number.

    Keys: ``"(1)"`` dby, ``"(2)"`` dkappa, ``"(3)"`` dbz, ``"(4)"`` dphi,
    ``"(5)"`` domega, ``"(6)"`` [vv] (six points); ``"(8) as printed"`` (the
    OCR's braces read literally), ``"(8)"`` (the reading with 1/6 on all three
    second differences), ``"(10)"`` dbz (nine points).  Compare them with
    :func:`symbolic_solution`.

    Examples
    --------
    >>> f = printed_formulas()
    >>> f["(3)"]
    h*(-p13 + p53)/(2*d)
    """
    sp = _sympy()
    b, d, h = _symbols()
    P = {n: sp.Symbol("p" + n) for n in POINTS15}
    H = h**2 / d**2
    r = sp.Rational
    w = -2 * P["31"] + 2 * P["33"] + P["11"] - P["13"] + P["51"] - P["53"]
    s1 = P["11"] + P["13"] - 2 * P["12"]
    s3 = P["31"] + P["33"] - 2 * P["32"]
    s5 = P["51"] + P["53"] - 2 * P["52"]
    return {
        "(1)": (-P["31"] * (r(1, 3) + H / 2) - P["33"] * (r(2, 3) + H / 2)
                + (P["11"] + P["51"]) * (r(1, 6) + H / 4) - (P["13"] + P["53"]) * (r(1, 6) - H / 4)),
        "(2)": (P["11"] - P["13"] + P["31"] - P["33"] + P["51"] - P["53"]) / (3 * b),
        "(3)": h / (2 * d) * (P["53"] - P["13"]),
        "(4)": h / (2 * d * b) * (P["51"] - P["53"] - P["11"] + P["13"]),
        "(5)": h / (4 * d**2) * (-2 * P["31"] - 2 * P["33"] + P["11"] + P["13"] + P["51"] + P["53"]),
        "(6)": w**2 / 12,
        "(8) as printed": w**2 / 12 + r(1, 6) * s1**2 + s3**2 + s5**2,
        "(8)": w**2 / 12 + r(1, 6) * (s1**2 + s3**2 + s5**2),
        "(10)": h / (12 * d) * (-P["51"] + 5 * P["53"] + P["11"] - 5 * P["13"] + 2 * P["52"] - 2 * P["12"]),
    }


# ------------------------------------------------------------ printed vs recomputed
def rounding_bound(names, b, d, h, delta=0.0005):
    """Largest change of each element when every y-parallax may be off by ``delta``.

    ``|dx_j| <= delta * sum_i |G_ji|`` with ``G`` from :func:`solution_coefficients`:
    the bound on how far results computed from unrounded parallaxes can lie
    from results recomputed from parallaxes printed to 3 decimals (delta = 0.0005 mm).

    Returns
    -------
    ndarray, shape (5,)
        In the units of :data:`ELEMENTS` (mm, mm, rad, rad, rad).

    Examples
    --------
    >>> round(float(rounding_bound(POINTS6, 90, 90, 153)[2]) * 1e6, 4)   # dkappa: 6 * 0.0005 / 270 rad
    11.1111
    """
    delta = float(delta)
    if not math.isfinite(delta) or delta < 0:
        raise ValueError(f"delta must be a non-negative number of mm; got {delta!r}.")
    return delta * np.abs(solution_coefficients(names, b, d, h)).sum(axis=1)


@dataclass(frozen=True)
class ParallaxChange:
    """Result of :func:`smallest_parallax_change`.

    Attributes
    ----------
    max_change : float
        Smallest possible largest change of one y-parallax (mm), or ``inf``.
    feasible : bool
        False when no change reproduces the printed values.
    parallaxes : dict
        One set of changed parallaxes that reproduces them (empty if infeasible).
    solution : RelativeOrientation or None
        The adjustment of the changed parallaxes.
    """

    max_change: float
    feasible: bool
    parallaxes: dict
    solution: object


def smallest_parallax_change(parallaxes, b, d, h, printed, decimals, residuals=None,
                             residual_decimals=3, use=None, mu=None, mu_decimals=3, vary=None):
    """Smallest change of the y-parallaxes that reproduces printed results (a linear programme).

    Finds parallaxes ``p + delta`` with the smallest ``max |delta|`` whose
    least-squares solution (points ``use``) rounds to every ``printed`` element
    and whose residuals (all points) round to the ``printed`` residuals.  If
    ``max |delta|`` is below the rounding of the printed parallaxes (0.0005 mm
    for 3 decimals), the printed results are consistent with the printed
    parallaxes: they were computed from unrounded values.

    Parameters
    ----------
    parallaxes : mapping of str to float
        y-parallaxes (mm) as printed.
    b, d, h : float
        mm.
    printed : mapping of str to float
        Printed elements, keys from :data:`ELEMENTS` (any subset).
    decimals : mapping of str to int
        Printed decimals of each element in ``printed``.
    residuals : mapping of str to float, optional
        Printed residuals (mm); NaN entries are ignored.
    residual_decimals : int
        Decimals of the printed residuals.
    use : sequence of str, optional
        Points of the adjustment (default all given).
    mu : float, optional
        Printed ``mu`` of the points used; only for redundancy one (six
        points), where ``mu = |u^T p|`` with the unit residual direction ``u``
        is linear in the parallaxes (its sign kept as recomputed).
    mu_decimals : int
        Printed decimals of ``mu``.
    vary : sequence of str, optional
        Only these parallaxes may change (default all), e.g. ``["33"]`` to ask
        whether one misprinted cell explains the printed results.

    Returns
    -------
    ParallaxChange

    Examples
    --------
    >>> p = {"11": .322, "13": -.304, "31": 0, "33": -.332, "51": .436, "53": .376}
    >>> c = smallest_parallax_change(p, 100, 100, 150, {"dkappa": 0.003393}, {"dkappa": 6})
    >>> c.feasible, c.max_change
    (True, 0.0)
    """
    from scipy.optimize import linprog

    ro = relative_orientation(parallaxes, b, d, h, use=use)
    names = list(ro.residuals)
    used = list(ro.used)
    m = len(names)
    p0 = np.array([float(parallaxes[n]) for n in names])
    S = np.zeros((len(used), m))
    S[np.arange(len(used)), [names.index(n) for n in used]] = 1.0
    G = solution_coefficients(used, b, d, h) @ S  # elements from all parallaxes
    rows, lo, hi = [], [], []
    for key, value in printed.items():
        if key not in ELEMENTS:
            raise ValueError(f"printed keys must be among {ELEMENTS}; got {key!r}.")
        if key not in decimals:
            raise ValueError(f"give the number of printed decimals of {key!r} in decimals.")
        half = 0.5 * 10.0 ** (-int(decimals[key]))
        j = ELEMENTS.index(key)
        rows.append(G[j]); lo.append(float(value) - half); hi.append(float(value) + half)
    if residuals is not None:
        V = design_matrix(names, b, d, h) @ G - np.eye(m)
        half = 0.5 * 10.0 ** (-int(residual_decimals))
        for i, n in enumerate(names):
            val = residuals.get(n, float("nan"))
            if val is not None and math.isfinite(float(val)):
                rows.append(V[i]); lo.append(float(val) - half); hi.append(float(val) + half)
    if mu is not None:
        if ro.adjustment.r != 1:
            raise ValueError(
                f"mu can be matched by a linear programme only for redundancy 1 (six points); the points used "
                f"give r = {ro.adjustment.r}. Leave mu out."
            )
        Qvv = ro.adjustment.Qvv
        u = Qvv[:, int(np.argmax(np.diag(Qvv)))]
        u = u / np.linalg.norm(u)  # Qvv = u u^T for r = 1
        cu = u @ S  # acts on all parallaxes
        sign = 1.0 if cu @ p0 >= 0 else -1.0
        half = 0.5 * 10.0 ** (-int(mu_decimals))
        rows.append(sign * cu); lo.append(max(float(mu) - half, 0.0)); hi.append(float(mu) + half)
    M = np.array(rows).reshape(-1, m)
    L, U = np.array(lo), np.array(hi)
    # variables: delta (m), t ;  L <= M (p0 + delta) <= U ; |delta| <= t
    z = np.zeros((len(M), 1))
    I = np.eye(m)
    one = np.ones((m, 1))
    A_ub = np.vstack([np.hstack([M, z]), np.hstack([-M, z]), np.hstack([I, -one]), np.hstack([-I, -one])])
    b_ub = np.concatenate([U - M @ p0, M @ p0 - L, np.zeros(m), np.zeros(m)])
    c = np.zeros(m + 1)
    c[-1] = 1.0
    free = set(names) if vary is None else set(_names(vary))
    unknown = free - set(names)
    if unknown:
        raise ValueError(f"vary names points without a parallax: {', '.join(sorted(unknown))}.")
    bounds = [(None, None) if n in free else (0.0, 0.0) for n in names] + [(0, None)]
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")
    if res.status != 0:
        return ParallaxChange(max_change=float("inf"), feasible=False, parallaxes={}, solution=None)
    new = {n: float(v) for n, v in zip(names, p0 + res.x[:m])}
    t = float(np.round(res.x[-1], 12))
    return ParallaxChange(max_change=t, feasible=True, parallaxes=new,
                          solution=relative_orientation(new, b, d, h, use=use))


# ------------------------------------------------------------------------ plotting
def plot_residuals(ax, residuals, b, d, *, scale=None, values=True, title=None, symmetry=True):
    """Draw residual y-parallaxes as bars at their point positions (model area b × 2d).

    The dashed lines ``x = b/2`` and ``y = 0`` are the symmetry axes that
    Hallert uses to read distortion from the residuals (appendix, section 1).
    Points without a known position (``"11a"`` …) are skipped.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    residuals : mapping of str to float
        Residuals in mm, e.g. ``RelativeOrientation.residuals``.
    b, d : float
        mm.
    scale : float, optional
        Plot-mm per mm of residual (same for several panels to compare them).
    values : bool
        Write the values (mm) next to the points.
    title : str, optional
    symmetry : bool
        Draw the symmetry axes.

    Returns
    -------
    numphot.plotting.ParallaxField

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> f = plot_residuals(ax, {"11": 0.01, "13": -0.01, "11a": 0.02}, 100, 100, scale=1000)
    >>> f.scale
    1000.0
    """
    from numphot.plotting import draw_parallax_field, draw_points

    b, d = positive_lengths(b=b, d=d)
    names = [n for n in residuals if n in POINTS15]
    if not names:
        raise ValueError("none of the residuals belongs to a point with a known position (11 … 53).")
    xy = point_xy(names, b, d)
    v = np.array([float(residuals[n]) for n in names])
    draw_points(ax, names, xy, outline=(b, d))
    if symmetry:
        ax.axvline(b / 2, color="0.6", ls="--", lw=0.8)
        ax.axhline(0.0, color="0.6", ls="--", lw=0.8)
    field_ = draw_parallax_field(ax, xy, v, scale=scale, style="bars", values=values)
    if title:
        ax.set_title(title)
    ax.set_aspect("equal")
    return field_


def plot_correlation(ax, Q, *, title=None, labels=ELEMENTS, cmap="coolwarm"):
    """Draw the correlation coefficients ``Q_ij / sqrt(Q_ii Q_jj)`` of a weight matrix as an image.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    Q : array_like (5, 5)
        Weight and correlation numbers, e.g. :func:`weight_numbers`.
    title : str, optional
    labels : sequence of str
    cmap : str

    Returns
    -------
    matplotlib.image.AxesImage

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> im = plot_correlation(ax, weight_numbers(POINTS6, 100, 100, 150))
    >>> im.get_array().shape
    (5, 5)
    """
    Q = np.asarray(Q, dtype=float)
    if Q.ndim != 2 or Q.shape[0] != Q.shape[1] or Q.shape[0] != len(labels):
        raise ValueError(f"Q must be a square matrix with one row per label ({len(labels)}); got shape {Q.shape}.")
    s = np.sqrt(np.diag(Q))
    if not np.all(np.isfinite(Q)) or np.any(s <= 0):
        raise ValueError("Q must be finite with a positive diagonal (a cofactor matrix).")
    R = Q / np.outer(s, s)
    im = ax.imshow(R, vmin=-1, vmax=1, cmap=cmap)
    ax.set_xticks(range(len(labels)), labels, rotation=45, fontsize=8)
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    for i in range(R.shape[0]):
        for j in range(R.shape[1]):
            ax.text(j, i, f"{R[i, j]:+.2f}", ha="center", va="center", fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    return im


# ------------------------------------------------------- symmetry of the residuals
_MIRROR_X = {f"{r}{c}": f"{r}{4 - int(c)}" for r in "12345" for c in "123"}  # about x = b/2
_MIRROR_Y = {f"{r}{c}": f"{6 - int(r)}{c}" for r in "12345" for c in "123"}  # about y = 0
#: The four symmetry classes: (behaviour under x -> b - x, under y -> -y).
SYMMETRY_CLASSES = ("even-even", "even-odd", "odd-even", "odd-odd")


def symmetry_components(residuals):
    """Split a residual field on the 15 points into its four symmetry classes.

    Hallert reads distortion from the residuals "in points symmetrical around
    x = b/2 and y = 0" (appendix, section 1).  Every field ``v`` on the
    15 points is the sum of four parts, each even or odd under the mirror
    ``x -> b - x`` (columns 1 <-> 3) and under ``y -> -y`` (rows 1 <-> 5, 2 <-> 4)::

        v_(sx, sy) = (v + sx Mx v + sy My v + sx sy Mx My v) / 4 ,   sx, sy = +1 (even) or -1 (odd).

    A radial distortion common to both pictures causes y-parallaxes
    ``y [delta(r'')/r'' - delta(r')/r']`` that are odd in both (class
    ``"odd-odd"``); its bilinear part ``~ (b/2 - x) y`` is absorbed by dphi and
    dbz, the rest stays in the residuals of rows 2 and 4.

    Parameters
    ----------
    residuals : mapping of str to float
        Residuals (mm) of at least the 15 points 11 … 53 (others ignored).

    Returns
    -------
    dict
        ``{class: {point: value}}`` for the classes in :data:`SYMMETRY_CLASSES`;
        the four parts add up to the field.

    Examples
    --------
    >>> v = {n: 0.0 for n in POINTS15}
    >>> v.update({"21": -0.05, "23": 0.05, "41": 0.05, "43": -0.05})
    >>> parts = symmetry_components(v)
    >>> parts["odd-odd"]["21"], parts["even-even"]["21"]
    (-0.05, 0.0)
    """
    q = _grid(residuals, POINTS15)
    q = {n: float(v) for n, v in q.items()}
    out = {}
    for cls in SYMMETRY_CLASSES:
        sx = 1.0 if cls.startswith("even") else -1.0
        sy = 1.0 if cls.endswith("even") else -1.0
        out[cls] = {
            n: (q[n] + sx * q[_MIRROR_X[n]] + sy * q[_MIRROR_Y[n]] + sx * sy * q[_MIRROR_X[_MIRROR_Y[n]]]) / 4.0
            for n in POINTS15
        }
    return out


def symmetry_rms(residuals):
    """Root mean square (mm) of each symmetry class of :func:`symmetry_components` over the 15 points.

    Examples
    --------
    >>> v = {n: 0.0 for n in POINTS15}
    >>> v.update({"21": -0.05, "23": 0.05, "41": 0.05, "43": -0.05})
    >>> {k: round(x, 4) for k, x in symmetry_rms(v).items()}
    {'even-even': 0.0, 'even-odd': 0.0, 'odd-even': 0.0, 'odd-odd': 0.0258}
    """
    parts = symmetry_components(residuals)
    return {k: float(np.sqrt(np.mean(np.square(list(v.values()))))) for k, v in parts.items()}


# ------------------------------------------------------ the appendix, recomputed
@dataclass(frozen=True)
class AppendixCheck:
    """Printed versus recomputed results of one data set of Hallert's appendix.

    Attributes
    ----------
    label : str
    printed, computed, difference : dict
        Keys ``dkappa, dphi, domega`` (rad), ``dby, dbz, mu6, mu9, mu15`` (mm).
    decimals : dict
        Printed decimals.
    agrees : dict of bool
        ``|computed - printed| <= half a unit of the last printed digit``.
    bound : dict
        For the five elements: half a unit of the last printed digit plus
        :func:`rounding_bound` (parallaxes known to ±0.0005 mm).
    residuals : dict
        Six-point residuals of all 15 points (sign of the printed column).
    printed_residuals : dict
    solution6 : RelativeOrientation
    """

    label: str
    printed: dict
    computed: dict
    difference: dict
    decimals: dict
    agrees: dict
    bound: dict
    residuals: dict
    printed_residuals: dict
    solution6: object = field(repr=False)

    def rows(self):
        """Table rows ``(label, name, printed, computed, difference, agrees)``."""
        return [(self.label, k, self.printed[k], self.computed[k], self.difference[k], self.agrees[k])
                for k in self.printed]


_RESULT_ORDER = ("dkappa", "dphi", "domega", "dby", "dbz", "mu6", "mu9", "mu15")


def recompute_appendix(dataset):
    """Recompute every printed result of one appendix data set (Hallert (1)–(10)).

    Elements and residuals from the six points (as Hallert did), ``mu6``,
    ``mu9``, ``mu15`` from the six-, nine- and fifteen-point adjustments.

    Parameters
    ----------
    dataset : numphot.data.HallertDataset
        Or any object with ``b, d, h, printed, decimals, label``,
        ``parallaxes()`` and ``residuals()``.

    Returns
    -------
    AppendixCheck

    Examples
    --------
    >>> from numphot.data import hallert_dataset
    >>> chk = recompute_appendix(hallert_dataset("A", "Dowdy"))
    >>> all(chk.agrees.values()), round(chk.computed["dkappa"], 7)
    (True, -0.0079467)
    """
    b, d, h = dataset.b, dataset.d, dataset.h
    p = dataset.parallaxes()
    r6 = relative_orientation(p, b, d, h, use=POINTS6)
    computed = dict(zip(ELEMENTS, (float(v) for v in r6.x)))
    computed["mu6"] = r6.mu
    computed["mu9"] = relative_orientation(p, b, d, h, use=POINTS9).mu
    computed["mu15"] = relative_orientation(p, b, d, h, use=POINTS15).mu
    keys = [k for k in _RESULT_ORDER if k in dataset.printed]
    printed = {k: float(dataset.printed[k]) for k in keys}
    diff = {k: computed[k] - printed[k] for k in keys}
    half = {k: 0.5 * 10.0 ** (-int(dataset.decimals[k])) for k in keys}
    agrees = {k: bool(abs(diff[k]) <= half[k] + 1e-9) for k in keys}
    rb = dict(zip(ELEMENTS, rounding_bound(POINTS6, b, d, h)))
    bound = {k: half[k] + rb[k] for k in keys if k in rb}
    printed_res = dict(dataset.residuals())
    return AppendixCheck(
        label=dataset.label, printed=printed, computed={k: computed[k] for k in keys}, difference=diff,
        decimals={k: int(dataset.decimals[k]) for k in keys}, agrees=agrees, bound=bound,
        residuals={n: r6.residuals[n] for n in printed_res if n in r6.residuals},
        printed_residuals=printed_res, solution6=r6,
    )


def format_comparison(checks):
    """A text table of printed versus recomputed results for several :class:`AppendixCheck`.

    Differences are in units of the last printed digit; a ``*`` marks a value
    that does not agree to the printed digits.

    Examples
    --------
    >>> from numphot.data import hallert_dataset
    >>> print(format_comparison([recompute_appendix(hallert_dataset("A", "Dowdy"))]).splitlines()[2])
    A Dowdy    dkappa   -0.007947   -0.0079467    +0.3
    """
    if isinstance(checks, AppendixCheck):
        checks = [checks]
    lines = [f"{'data set':10s} {'result':7s} {'printed':>10s} {'computed':>12s} {'diff/ulp':>7s}", "-" * 52]
    for c in checks:
        for label, k, pr, co, df, ok in c.rows():
            dec = c.decimals[k]
            ulp = 10.0 ** (-dec)
            lines.append(f"{label:10s} {k:7s} {pr:>+10.{dec}f} {co:>+12.{dec + 1}f} {df / ulp:>+7.1f}{'' if ok else ' *'}")
    return "\n".join(lines)


def distortion_parallaxes(names, b, d, k):
    """y-parallaxes caused by the same radial distortion in both pictures (model scale, mm).

    With the distortion ``delta(r) = k[0] r**3 + k[1] r**5 + ...`` (radial
    displacement in mm at the model radius ``r`` in mm) in both pictures,
    centred on the principal points 31 ``(0, 0)`` and 33 ``(b, 0)``, a point
    ``(x, y)`` is displaced across the base by ``y delta(r)/r`` in each
    picture, and the y-parallax is the difference::

        p = y [delta(r'')/r'' - delta(r')/r'],   r' = sqrt(x² + y²),  r'' = sqrt((x - b)² + y²).

    The field is odd about ``x = b/2`` and about ``y = 0`` (class "odd-odd" of
    :func:`symmetry_components`).  Its ``r**3`` part is exactly ``~ (b/2 - x) y``
    and is absorbed by dphi and dbz; higher terms are not.

    Parameters
    ----------
    names : sequence of str
        Points ``11`` … ``53``.
    b, d : float
        mm.
    k : sequence of float
        Coefficients of ``r**3, r**5, ...`` (units mm**-2, mm**-4, ...).

    Returns
    -------
    dict
        ``{point: p}`` in mm.

    Examples
    --------
    >>> p = distortion_parallaxes(POINTS15, 90, 90, [0.0, 1e-9])
    >>> round(p["21"] + p["23"], 12), round(p["32"], 12)     # odd about x = b/2; zero on y = 0
    (0.0, 0.0)
    """
    b, d = positive_lengths(b=b, d=d)
    k = np.atleast_1d(np.asarray(k, dtype=float))
    if k.ndim != 1 or not np.all(np.isfinite(k)):
        raise ValueError("k must be a sequence of finite distortion coefficients (r**3, r**5, ...).")
    names = _names(names)
    x, y = point_xy(names, b, d).T
    powers = 2 * np.arange(1, k.size + 1)  # delta(r)/r = sum k_i r**(2i)

    def ratio(r2):
        return (k[None, :] * r2[:, None] ** (powers[None, :] / 2)).sum(axis=1)

    p = y * (ratio((x - b) ** 2 + y**2) - ratio(x**2 + y**2))
    return {n: float(v) for n, v in zip(names, p)}
