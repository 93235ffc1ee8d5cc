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

Elsewhere: the sympy versions in :mod:`numphot.parallax_symbolic`; the appendix
recomputed, rounding bounds and the symmetry of the residuals in
:mod:`numphot.appendix`; the pictures in :mod:`numphot.plots.parallax`.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from collections.abc import Mapping

import numpy as np

from numphot._validate import MAGNITUDE_MAX, positive_lengths, real_array
from numphot.adjust import Adjustment, NothingCheckedWarning, adjust

__all__ = [
    "POINTS15",
    "POINTS9",
    "POINTS6",
    "ELEMENTS",
    "point_xy",
    "design_matrix",
    "design_matrix_xy",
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
    xy = real_array(xy, "xy", "array of positions (n, 2) in mm")
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(f"xy must have shape (n, 2) (x and y in mm); got {xy.shape}.")
    if not np.all(np.isfinite(xy)) or xy.size and np.abs(xy).max() > MAGNITUDE_MAX:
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
    for n, key in zip(names, parallaxes, strict=True):
        val = parallaxes[key]
        if isinstance(val, (str, bytes, bool, np.bool_, complex, np.complexfloating)):
            raise ValueError(f"the y-parallax of point {n!r} must be a number in mm (in parallaxes); got {val!r}.")
        try:
            values[n] = float(val)
        except (TypeError, ValueError):
            raise ValueError(f"the y-parallax of point {n!r} must be a number in mm (in parallaxes); got {val!r}.") from None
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
    residuals = {n: float(v) for n, v in zip(given, v_all, strict=True)}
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


def _grid(p, names, name="p"):
    """Return the parallaxes of ``names`` as a dict of float arrays (checked); ``name`` is the argument's."""
    if not isinstance(p, Mapping):
        raise ValueError(
            f"{name} must map point names to y-parallaxes in mm, e.g. {{'11': 0.34, ...}}; got {type(p).__name__}."
        )
    keys = {str(k): k for k in p}
    unknown = [k for k in keys if k not in POINTS15]
    if unknown:
        raise ValueError(
            f"unknown point name {unknown[0]!r}; Hallert's points are "
            f"{', '.join(POINTS15)} (auxiliary points such as '11a' have no known position: leave them out)."
        )
    missing = [n for n in names if n not in keys]
    if missing:
        raise ValueError(
            f"this closed form needs the y-parallaxes of the points {', '.join(names)}; "
            f"missing: {', '.join(missing)}. Measure them or use relative_orientation()."
        )
    out = {}
    for n in names:
        try:
            v = real_array(p[keys[n]], f"the y-parallax of point {n!r} in {name}", "number (mm)")
        except TypeError:
            raise ValueError(f"the y-parallax of point {n!r} must be numeric (mm) in {name}; got {p[keys[n]]!r}."
                             ) from None
        if not np.all(np.isfinite(v)) or v.size and np.abs(v).max() > MAGNITUDE_MAX:
            raise ValueError(f"the y-parallax of point {n!r} is NaN or infinite (or above {MAGNITUDE_MAX:g}) in "
                             f"{name}; measure it again (in mm).")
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
        y-parallaxes (mm) of at least the six points; other points of
        Hallert's grid are ignored, unknown names are refused (ValueError).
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
