"""Point layouts of relative orientation and their geometric weights ``Q_vv``.

Molnár (2.2.3.1.1) prints the cofactor matrix of the residuals ``Q_vv`` (his
"geometric weight coefficient matrix", VIII.2) for seven point distributions
A, B, C, D, E, F1 and F2 of analytical relative orientation, but the figures
with the point positions are lost from the transcript.  This module gives the
layouts back, reconstructed from the point numbers and the printed matrices,
together with Hallert's 6-, 9- and 15-point layouts and the one function a
layout needs for its geometric weights, :func:`qvv_summary`.

The normal case
---------------
For a vertical pair over flat ground the right image coordinates of a point
are ``x'' = x' - b`` and ``y'' = y'``; then the row of Molnár (1.21) in the
unknowns ``(domega, dphi, dkappa, tan_tau, tan_nu)`` is

    ``[c + y^2/c, -x'' y/c, x'', (x' y'' - x'' y')/c, x' - x'']``
    ``= [c + y^2/c, -(x - b) y/c, x - b, b y/c, b]``

(:func:`normal_case_design_matrix`).  Its columns span the same space as the
five functions ``1, x, y, x y, y^2`` of the left image coordinates.  ``Q_vv``
depends on the design matrix only through that space, so

* ``Q_vv`` of a layout does **not** depend on ``c``, nor on ``b`` and ``d``
  once the points are given as fractions of ``b`` and ``d``: the principal
  distance cannot be recovered from Molnár's matrices, and any ``c`` (152 mm,
  or 100 mm) gives the same numbers;
* it is unchanged by ``x -> alpha x + beta`` and ``y -> gamma y + delta``;
* with only two columns (A, C, D) each column may even slide along ``y`` on
  its own without changing ``Q_vv``;
* Hallert's y-parallax model of the dependent pair (elements ``dby2, dbz2,
  dkappa2, dphi2, domega2``) has the same column space, so the von Gruber
  points give the same ``Q_vv`` in both papers (:func:`hallert`).

Numbering (Molnár)
------------------
``10r0``: left column (``x = 0``, through the left principal point);
``20r0``: right column (``x = b``); ``10r1``: the intermediate column
(``x = b/2``).  Row ``r = 1 … 5`` runs from ``y = +d`` to ``y = -d`` in equal
steps (:func:`grid_xy`).

Reconstruction
--------------
Starting from the nominal grid, each point was moved by a small offset
``(dx, dy)`` found with :func:`scipy.optimize.least_squares`: residuals were
the differences between the computed and every legible printed cell of
``Q_vv`` (diagonal cells weighted 3), plus a penalty ``0.1 |offset|^2`` that
keeps the layout close to the grid; the fitted coordinates were rounded to
0.01 b and 0.01 d (about 1 mm for b = d = 90 mm).  The nominal grids come within
0.02-0.06 of the printed diagonals (A: 0.10), but they are mirror symmetric
and so cannot show the small left/right and top/bottom differences of
Molnár's matrices, which evidently came from a slightly irregular layout.

===== =================== =========== ============= ===============
case  points              largest     rms, all      largest offset
                          diag. diff. cells         from the grid
===== =================== =========== ============= ===============
A     6  (von Gruber)     0.006       0.004         0.09
B     15 (3 x 5 grid)     0.023       0.012         0.08
C     10 (2 x 5 grid)     0.011       0.017         0.09
D     10 (corners double) 0.006       0.004         0.03
E     8                   0.004       0.003         0.02
F1    7  (A + 1031)       0.053 (*)   0.015         0 (nominal)
F2    7  (E without 1011) 0.004       0.004         0.02
===== =================== =========== ============= ===============

(rms of rounding printed numbers to two decimals alone: 0.003.)

Findings:

* **D** is not a grid: rows 1010 and 1020 of the printed matrix agree in
  every off-diagonal cell and ``q_1010,1010 - q_1010,1020 = 0.52 + 0.48 = 1``,
  which happens only for two observations with identical rows of ``A``.  So
  1010/1020, 1040/1050, 2010/2020 and 2040/2050 are *pairs of points at the
  same corner* of the von Gruber layout (the digits ``20``/``40`` are just
  numbers here).  Then the eight corner points lie on ``y^2 = d^2``, a
  function of the model, and the 2 x 2 submatrix 1030-2030 is singular.
* **F2** is E without point 1011 (same positions fit both).
* **F1** is A with the centre point 1031 added; the nominal layout is the best
  fit.  (*) The printed ``q_1031 = 0.72`` cannot be reached: every layout near
  the nominal one gives 2/3, and with 0.72 the printed row would sum to +0.04
  instead of 0 (``Q_vv 1 = 0`` because a constant is one of the functions),
  so the cell is taken as misprinted.
* **C** keeps a misfit of up to 0.045 in off-diagonal cells of the right
  column (2020, 2050) that no nearby layout removes; its diagonal matches.
* Relief instead of irregular positions: keeping the exact grid but letting
  the x-parallax of each point vary by a few per cent (terrain heights, so
  ``x'' != x' - b``) fits B and C better (rms 0.006 and 0.008).  Only then
  does ``Q_vv`` depend on ``c``, and weakly: for C, c = 88 / 152 / 210 mm give
  rms 0.011 / 0.008 / 0.008.  The printed matrices therefore do not fix ``c``;
  the flat-ground reconstruction kept here needs none.
* Garbled cells of the transcript (missing diagonals of A, C, F1, a lost
  minus sign in A, a wrong diagonal of F2) are listed in
  ``numphot/data/molnar/README.md`` and are kept as missing values by
  :func:`printed_qvv`.

Examples
--------
>>> names, xy = molnar("E")
>>> names[:3], xy[3].round(1).tolist()
(('1010', '1030', '1050'), [45.0, 90.0])
>>> s = qvv_summary(xy, b=90.0, c=152.0, names=names)
>>> s.r, round(s.trace, 10)
(3, 3.0)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from numphot._validate import cofactor_matrix, count, names_arg, positive, positive_lengths, real_array, seed_arg

#: Largest image coordinate (mm) the layouts accept: beyond any photograph format.
XY_MAX = 1e4

from numphot.adjust import adjust
from numphot.data import molnar_qvv_examples

__all__ = [
    "MOLNAR_LAYOUTS",
    "normal_case_design_matrix",
    "grid_xy",
    "molnar",
    "printed_qvv",
    "printed_sqrt_qii",
    "hallert",
    "QvvSummary",
    "qvv_summary",
    "PrintedComparison",
    "compare_with_printed",
    "simulate_parallaxes",
    "simulate_residuals",
]

#: Unknowns of Molnár (1.21), in the order of the design-matrix columns.
UNKNOWNS = ("domega", "dphi", "dkappa", "tan_tau", "tan_nu")

#: Reconstructed layouts: point number, x / b, y / d (see the module docstring).
MOLNAR_LAYOUTS = {
    "A": (("1010", 0.00, 1.07), ("1030", 0.01, -0.01), ("1050", -0.01, -1.06),
          ("2010", 1.00, 0.91), ("2030", 0.98, 0.04), ("2050", 1.01, -0.95)),
    "B": (("1010", 0.03, 1.04), ("1020", -0.06, 0.45), ("1030", -0.03, -0.01),
          ("1040", 0.02, -0.48), ("1050", 0.04, -1.00), ("1011", 0.52, 0.99),
          ("1021", 0.51, 0.54), ("1031", 0.49, 0.04), ("1041", 0.50, -0.53),
          ("1051", 0.52, -0.99), ("2010", 1.04, 0.95), ("2020", 0.92, 0.52),
          ("2030", 1.06, 0.00), ("2040", 0.97, -0.51), ("2050", 0.98, -1.00)),
    "C": (("1010", 0.04, 1.02), ("1020", -0.04, 0.47), ("1030", -0.01, -0.02),
          ("1040", 0.01, -0.51), ("1050", 0.02, -0.99), ("2010", 1.07, 0.96),
          ("2020", 0.91, 0.57), ("2030", 1.03, 0.01), ("2040", 0.96, -0.54),
          ("2050", 1.02, -0.97)),
    "D": (("1010", -0.01, 1.01), ("1020", -0.01, 1.01), ("1030", 0.00, 0.00),
          ("1040", 0.01, -1.01), ("1050", 0.01, -1.01), ("2010", 1.01, 1.00),
          ("2020", 1.01, 1.00), ("2030", 1.00, -0.03), ("2040", 1.00, -0.98),
          ("2050", 0.99, -0.98)),
    "E": (("1010", 0.00, 1.02), ("1030", 0.00, 0.00), ("1050", 0.01, -1.01),
          ("1011", 0.50, 1.00), ("1051", 0.50, -0.99), ("2010", 1.00, 0.99),
          ("2030", 1.00, -0.01), ("2050", 0.99, -0.98)),
    "F1": (("1010", 0.0, 1.0), ("1030", 0.0, 0.0), ("1050", 0.0, -1.0),
           ("1031", 0.5, 0.0), ("2010", 1.0, 1.0), ("2030", 1.0, 0.0),
           ("2050", 1.0, -1.0)),
    "F2": (("1010", 0.00, 1.01), ("1030", 0.00, 0.01), ("1050", 0.01, -1.02),
           ("1051", 0.50, -0.99), ("2010", 1.00, 1.00), ("2030", 1.00, -0.02),
           ("2050", 0.99, -0.98)),
}

#: Hallert's layouts (names row 1-5, column 1-3): 6 = von Gruber, 9 (eq. 8), 15.
HALLERT_NAMES = {
    6: ("11", "13", "31", "33", "51", "53"),
    9: ("11", "12", "13", "31", "32", "33", "51", "52", "53"),
    15: tuple(f"{r}{c}" for r in range(1, 6) for c in range(1, 4)),
}

#: q_ii below this: the observation is not checked at all (its residual is 0).
UNCHECKABLE_Q = 1e-9


def _sigma(sigma):
    """A standard error in mm: finite and >= 0 (0 gives error-free data)."""
    if isinstance(sigma, bool):
        raise TypeError(f"sigma must be a standard error in mm, not a bool; got {sigma!r}.")
    try:
        value = float(sigma)
    except (TypeError, ValueError):
        raise TypeError(f"sigma must be a number (standard error in mm); got {sigma!r}.") from None
    if not np.isfinite(value) or value < 0:
        raise ValueError(f"sigma must be a finite standard error >= 0 (mm); got {sigma!r}.")
    return value


def _psd_qvv(Qvv, tol=1e-9):
    """A cofactor matrix of the residuals: square, finite, symmetric and positive semi-definite."""
    Q = cofactor_matrix(Qvv, hint="Recompute it with qvv_summary().")
    scale = max(1.0, float(np.abs(Q).max()))
    w_min = float(np.linalg.eigvalsh((Q + Q.T) / 2).min())
    if w_min < -tol * scale * Q.shape[0]:
        raise ValueError(
            f"Qvv must be positive semi-definite (a cofactor matrix of residuals is); its smallest eigenvalue "
            f"is {w_min:.3g}. Recompute it with qvv_summary()."
        )
    return Q


def _as_xy(xy, names=None, name="xy"):
    arr = real_array(xy, name, "array (n, 2) of point coordinates x, y in mm")
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] == 0:
        raise ValueError(f"{name}: point coordinates must be an (n, 2) array of x, y in mm with n >= 1; got "
                         f"shape {arr.shape}.")
    if np.abs(arr).max() > XY_MAX:
        raise ValueError(f"{name}: point coordinates of {np.abs(arr).max():.3g} mm lie outside any photograph "
                         f"(|x|, |y| <= {XY_MAX:g} mm); give them in mm.")
    if names is not None and len(names) != arr.shape[0]:
        raise ValueError(f"got {len(names)} names but {arr.shape[0]} points; give one name per point.")
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if bad.size:
        who = f"point {names[bad[0]]!r}" if names is not None else f"row {bad[0]}"
        raise ValueError(f"{name}: {who} has a NaN or infinite coordinate; remove the point or give its position.")
    return arr


def normal_case_design_matrix(left_xy, b, c):
    """Design matrix of relative orientation in the normal case, Molnár (1.21).

    For a vertical pair over flat ground the right image coordinates are
    ``x'' = x' - b``, ``y'' = y'``; with them
    :func:`numphot.stereogram.observation_equations` gives row ``i`` of (1.21),
    ``[c + y^2/c, -x'' y/c, x'', (x' y'' - x'' y')/c, x' - x'']`` in the
    unknowns ``(domega, dphi, dkappa, tan_tau, tan_nu)`` (radians; the
    observation is the y-parallax ``y' - y''`` in mm).

    Parameters
    ----------
    left_xy : array_like, shape (n, 2)
        Left image coordinates ``(x', y')`` in mm.
    b : float
        Image base in mm (> 0).
    c : float
        Principal distance in mm (> 0).

    Returns
    -------
    ndarray, shape (n, 5)

    Raises
    ------
    ValueError
        For a wrong shape, NaN/inf coordinates, or non-positive ``b``/``c``.

    Examples
    --------
    >>> normal_case_design_matrix([[0.0, 90.0], [90.0, 0.0]], b=90.0, c=152.0).round(2)
    array([[205.29,  53.29, -90.  ,  53.29,  90.  ],
           [152.  ,  -0.  ,   0.  ,   0.  ,  90.  ]])
    """
    from numphot.stereogram import observation_equations

    xy = _as_xy(left_xy, name="left_xy")
    b, c = positive_lengths(b=b, c=c)
    right = xy - np.array([b, 0.0])          # normal case, flat ground
    A, _ = observation_equations(xy, right, c)
    return A


def grid_xy(names, b=90.0, d=90.0):
    """Nominal positions of Molnár point numbers (module docstring, "Numbering").

    ``10r0`` at ``x = 0``, ``10r1`` at ``x = b/2``, ``20r0`` at ``x = b``;
    row ``r = 1 … 5`` at ``y = d (3 - r) / 2`` (``+d`` … ``-d``). Left image, mm.

    Parameters
    ----------
    names : sequence of str
        Point numbers such as ``"1010"``, ``"1031"``, ``"2050"``.
    b, d : float
        Image base and half-width of the model area in mm (> 0).

    Returns
    -------
    ndarray, shape (n, 2)

    Raises
    ------
    ValueError
        For a name that is not ``10r0``, ``10r1`` or ``20r0`` with ``r`` in 1-5.

    Examples
    --------
    >>> grid_xy(["1010", "1031", "2050"]).tolist()
    [[0.0, 90.0], [45.0, 0.0], [90.0, -90.0]]
    """
    from numphot.simulate import nominal_positions

    b, d = positive_lengths(b=b, d=d)
    for n in names_arg(names):
        s = str(n)
        ok = len(s) == 4 and s.isdigit() and s[2] in "12345" and (s[:2], s[3]) in {("10", "0"), ("10", "1"), ("20", "0")}
        if not ok:
            raise ValueError(
                f"{n!r} is not a point number of one model: use 10r0 (left column), 10r1 "
                "(intermediate column) or 20r0 (right column) with row r = 1..5, e.g. '1030'."
            )
    # the numbering of one model is that of the first model of a simulated strip
    return np.asarray(nominal_positions([str(n) for n in names], b=b, d=d), dtype=float).reshape(-1, 2)


def _layout_key(name):
    key = str(name).strip().upper()
    if key == "F":
        key = "F1"
    if key not in MOLNAR_LAYOUTS:
        raise ValueError(
            f"name: unknown Molnár point distribution {name!r}; use one of {', '.join(MOLNAR_LAYOUTS)}."
        )
    return key


def molnar(name, b=90.0, d=90.0):
    """Reconstructed point distribution of Molnár (2.2.3.1.1), left image, mm.

    Parameters
    ----------
    name : {'A', 'B', 'C', 'D', 'E', 'F1', 'F2'}
        The example ('F' means 'F1', the one of table 2.6).
    b : float
        Image base in mm: the right column lies near ``x = b``.
    d : float
        Half-width of the model area in mm: rows from ``+d`` to ``-d``.

    Returns
    -------
    names : tuple of str
        Molnár's point numbers, in the order of his tables.
    xy : ndarray, shape (n, 2)
        Left image coordinates ``(x', y')`` in mm.

    Raises
    ------
    ValueError
        For an unknown example name or non-positive ``b``/``d``.

    Notes
    -----
    How the layouts were reconstructed, and how well they reproduce the
    printed ``Q_vv``, is told in the module docstring.  ``Q_vv`` of the layout
    does not depend on ``b``, ``d`` or ``c``.

    Examples
    --------
    >>> names, xy = molnar("D")
    >>> names[:2], xy[0].tolist() == xy[1].tolist()   # two points at one corner
    (('1010', '1020'), True)
    """
    key = _layout_key(name)
    b, d = positive_lengths(b=b, d=d)
    rows = MOLNAR_LAYOUTS[key]
    names = tuple(r[0] for r in rows)
    xy = np.array([(b * r[1], d * r[2]) for r in rows], dtype=float)
    return names, xy


def _examples():
    return molnar_qvv_examples()


def printed_qvv(name):
    """Molnár's printed ``Q_vv`` of example A–F2 (2.2.3.1.1) as a full symmetric matrix.

    Cells lost or garbled in the transcript are NaN (see
    ``numphot/data/molnar/README.md``).

    Parameters
    ----------
    name : {'A', 'B', 'C', 'D', 'E', 'F1', 'F2'}

    Returns
    -------
    names : tuple of str
    Q : ndarray, shape (n, n)
        Two-decimal values as printed; NaN where unknown.

    Examples
    --------
    >>> names, Q = printed_qvv("D")
    >>> float(Q[2, 7]), names[2], names[7]
    (-0.4, '1030', '2030')
    >>> int(np.isnan(printed_qvv("C")[1][0, 0]))   # blank in the transcript
    1
    """
    key = _layout_key(name)
    ex = _examples()["examples"][key]
    names = tuple(ex["names"])
    n = len(names)
    Q = np.full((n, n), np.nan)
    for i, row in enumerate(ex["upper"]):
        for k, v in enumerate(row):
            if v is not None:
                Q[i, i + k] = Q[i + k, i] = v
    return names, Q


def printed_sqrt_qii(name):
    """Three-digit ``sqrt(q_ii)`` of Molnár's tables 2.4 (B), 2.7 (C), 2.8 (D), 2.5 (E).

    Examples
    --------
    >>> names, s = printed_sqrt_qii("C")
    >>> names[0], float(s[0])
    ('1010', 0.481)
    """
    key = _layout_key(name)
    tab = _examples()["sqrt_qii_tables"]
    if key not in tab:
        raise ValueError(f"Molnár prints three-digit sqrt(q_ii) only for {', '.join(tab)}; got {name!r}.")
    names = tuple(_examples()["examples"][key]["names"])
    return names, np.array(tab[key]["sqrt_qii"], dtype=float)


def hallert(n, b=90.0, d=90.0):
    """Hallert's 6 (von Gruber), 9 or 15 orientation points, left image, mm.

    Names ``"11"`` … ``"53"`` (row 1-5 from ``+d`` to ``-d``, column 1-3 at
    ``x = 0, b/2, b``); positions from :func:`numphot.parallax.point_xy`.

    Parameters
    ----------
    n : {6, 9, 15}
    b, d : float
        Base and half-width in mm (> 0).

    Returns
    -------
    names : tuple of str
    xy : ndarray, shape (n, 2)

    Raises
    ------
    ValueError
        For another number of points.

    Examples
    --------
    >>> names, xy = hallert(6, b=90, d=80)
    >>> names
    ('11', '13', '31', '33', '51', '53')
    >>> xy[0].tolist(), xy[-1].tolist()
    ([0.0, 80.0], [90.0, -80.0])
    """
    try:
        key = int(n) if not isinstance(n, bool) else None
    except (TypeError, ValueError, OverflowError):
        key = None
    if key not in HALLERT_NAMES:
        raise ValueError(f"n must be a number of points of one of Hallert's layouts, 6, 9 or 15; got {n!r}.")
    from numphot.parallax import point_xy

    names = HALLERT_NAMES[key]
    return names, np.asarray(point_xy(names, b, d), dtype=float)


@dataclass(frozen=True)
class QvvSummary:
    """Geometric weights of a layout (result of :func:`qvv_summary`).

    Attributes
    ----------
    names : tuple of str
    Qvv : ndarray (n, n)
        Cofactor matrix of the residuals, Molnár (VIII.2) with ``Q_ll = I``.
    n, u, r : int
        Observations, unknowns (5), redundancy ``n - u``.
    trace : float
        ``trace(Qvv)``; equals ``r`` (2.21).
    sqrt_qii : ndarray (n,)
        The scheme of Molnár's figures: ``sqrt(q_ii)``.
    uncheckable : tuple of int
        Points with ``q_ii ≈ 0``: their residual stays 0 whatever the error.
    weak : tuple of int
        Checkable points with ``q_ii < q_min`` (poorly checked; the smallest
        blunder that (2.14) can detect is ``3 sigma / sqrt(q_ii)``).
    dependent_pairs : tuple of (int, int, float)
        Pairs ``(i, j, rho)`` whose 2 x 2 submatrix is nearly singular,
        ``det / (q_ii q_jj) = 1 - rho^2 < det_min``: a blunder in one cannot be
        told from a blunder in the other.
    """

    names: tuple
    Qvv: np.ndarray
    n: int
    u: int
    r: int
    trace: float
    sqrt_qii: np.ndarray
    uncheckable: tuple
    weak: tuple
    dependent_pairs: tuple

    @property
    def qii(self):
        """Diagonal of ``Qvv`` (the geometric weight coefficients)."""
        return np.diag(self.Qvv).copy()

    def warnings(self):
        """Plain-language warnings about points that cannot be checked or told apart.

        Examples
        --------
        >>> names, xy = molnar("D")
        >>> print(qvv_summary(xy, names=names).warnings()[0])
        nearly singular 2x2 submatrix 1030-2030 (residual correlation -1.00): a blunder in one of these points cannot be told from a blunder in the other.
        """
        out = []
        nm = self.names
        if self.r == 0:
            out.append("r = 0: the five orientation elements absorb every error; no point is checked. Add points.")
        elif self.uncheckable:
            out.append("cannot be checked (q_ii = 0): " + ", ".join(nm[i] for i in self.uncheckable)
                       + ". A blunder there leaves no residual; add a point near it.")
        if self.weak:
            out.append("poorly checked (small q_ii): " + ", ".join(f"{nm[i]} ({self.Qvv[i, i]:.2f})" for i in self.weak)
                       + ". Only large blunders there can be detected.")
        if self.r == 1:
            out.append("r = 1: all residuals are proportional; a blunder can be detected but not located.")
        elif self.dependent_pairs:
            for i, j, rho in self.dependent_pairs[:4]:
                out.append(f"nearly singular 2x2 submatrix {nm[i]}-{nm[j]} (residual correlation {rho:+.2f}): "
                           "a blunder in one of these points cannot be told from a blunder in the other.")
            if len(self.dependent_pairs) > 4:
                out.append(f"... and {len(self.dependent_pairs) - 4} more such pairs.")
        return out


def qvv_summary(xy, b=90.0, c=152.0, *, names=None, q_min=0.1, det_min=0.05):
    """Geometric weights ``Q_vv`` of a point layout in the normal case, Molnár (2.1)-(2.21).

    Builds the design matrix (1.21) with :func:`normal_case_design_matrix`,
    adjusts with unit weights (:func:`numphot.adjust.adjust`) and reports
    ``Q_vv = I - A Qxx A^T`` (VIII.2), ``r = n - 5``, ``trace(Q_vv) = r``
    (2.21), ``sqrt(q_ii)``, the points that cannot be checked (``q_ii ≈ 0``),
    the weakly checked ones (``q_ii < q_min``) and the nearly singular 2 x 2
    submatrices (``(q_ii q_jj - q_ij^2) / (q_ii q_jj) < det_min``).

    Parameters
    ----------
    xy : array_like, shape (n, 2)
        Left image coordinates of the orientation points (mm).
    b, c : float
        Image base and principal distance (mm). ``Q_vv`` does not depend on
        them in the normal case (module docstring); they are there for the
        design matrix.
    names : sequence of str, optional
        Point names (default ``"P1"``, ``"P2"``, …), used in messages.
    q_min : float
        Threshold of a weakly checked point.
    det_min : float
        Threshold of the relative determinant of a 2 x 2 submatrix.

    Returns
    -------
    QvvSummary

    Raises
    ------
    ValueError
        Fewer than 6 points (5 unknowns leave nothing to check), NaN/inf or
        wrongly shaped coordinates, or a singular configuration (e.g. all
        points in one column) where the elements cannot be separated.

    Examples
    --------
    >>> names, xy = molnar("A")
    >>> s = qvv_summary(xy, names=names)
    >>> s.r, s.sqrt_qii.round(2).tolist()
    (1, [0.24, 0.5, 0.24, 0.34, 0.66, 0.29])
    >>> qvv_summary(xy[:5])
    Traceback (most recent call last):
    ...
    ValueError: relative orientation has 5 unknowns; geometric weights need at least 6 points to check anything, got 5. Add a point.
    """
    if names is not None:
        names = tuple(names_arg(names))
    xy = _as_xy(xy, names)
    n = xy.shape[0]
    if names is None:
        names = tuple(f"P{i + 1}" for i in range(n))
    if n < 6:
        raise ValueError(
            f"relative orientation has 5 unknowns; geometric weights need at least 6 points to check "
            f"anything, got {n}. Add a point."
        )
    q_min = positive(q_min, "q_min", "fraction (0 < q_min <= 1)")
    det_min = positive(det_min, "det_min", "fraction (0 < det_min <= 1)")
    A = normal_case_design_matrix(xy, b, c)
    try:
        res = adjust(A, np.zeros(n), names=UNKNOWNS)
    except ValueError as exc:
        raise ValueError(
            f"singular configuration: these {n} points (xy) cannot separate the five orientation elements "
            f"({exc}). Spread the points over both columns and at least three rows."
        ) from None
    Q = res.Qvv
    q = np.clip(np.diag(Q), 0.0, None)
    unc = np.flatnonzero(q < UNCHECKABLE_Q)
    weak = np.flatnonzero((q >= UNCHECKABLE_Q) & (q < q_min))
    ok = q >= UNCHECKABLE_Q
    qq = np.outer(q, q)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(qq > 0, (qq - Q**2) / qq, 1.0)
        rho = np.where(qq > 0, Q / np.sqrt(qq), 0.0)
    iu, ju = np.triu_indices(n, 1)
    sel = (rel[iu, ju] < det_min) & ok[iu] & ok[ju]
    order = np.argsort(rel[iu, ju][sel], kind="stable")
    pairs = tuple((int(iu[sel][k]), int(ju[sel][k]), float(rho[iu[sel][k], ju[sel][k]])) for k in order)
    return QvvSummary(names=names, Qvv=Q, n=n, u=A.shape[1], r=n - A.shape[1], trace=float(np.trace(Q)),
                      sqrt_qii=np.sqrt(q), uncheckable=tuple(int(i) for i in unc),
                      weak=tuple(int(i) for i in weak), dependent_pairs=pairs)


# --------------------------------------------------------------------------- comparison, simulation, drawing
@dataclass(frozen=True)
class PrintedComparison:
    """Printed against reconstructed ``Q_vv`` of one of Molnár's examples.

    Attributes
    ----------
    name : str
    names : tuple of str
    printed : ndarray (n, n)
        Printed matrix (NaN where the transcript is garbled).
    reconstructed : ndarray (n, n)
        ``Q_vv`` of :func:`molnar` ``(name)``.
    diag_diff : ndarray (n,)
        ``reconstructed - printed`` on the diagonal (NaN where not printed).
    max_diag_diff, rms_all, max_all : float
        Largest absolute diagonal difference; rms and largest absolute
        difference over all legible cells.
    """

    name: str
    names: tuple
    printed: np.ndarray
    reconstructed: np.ndarray
    diag_diff: np.ndarray
    max_diag_diff: float
    rms_all: float
    max_all: float

    def table(self):
        """The diagonal side by side as text (one line per point).

        Examples
        --------
        >>> print(compare_with_printed("E").table().splitlines()[1])
          1010   0.24   0.241  +0.001
        """
        lines = [" point  print  reconstr.  diff"]
        for n, p, q, dq in zip(self.names, np.diag(self.printed), np.diag(self.reconstructed), self.diag_diff, strict=True):
            ps = "   -- " if np.isnan(p) else f"{p:6.2f}"
            ds = "   -- " if np.isnan(dq) else f"{dq:+.3f}"
            lines.append(f"{n:>6} {ps}  {q:6.3f}  {ds}")
        return "\n".join(lines)


def compare_with_printed(name):
    """Compare the reconstructed layout's ``Q_vv`` with Molnár's printed one (2.2.3.1.1).

    Examples
    --------
    >>> cmp = compare_with_printed("D")
    >>> round(cmp.max_diag_diff, 3), cmp.rms_all < 0.005
    (0.006, True)
    """
    names, xy = molnar(name)
    _, P = printed_qvv(name)
    Q = qvv_summary(xy, names=names).Qvv
    dd = np.diag(Q) - np.diag(P)
    e = (Q - P)[np.triu_indices(len(names))]
    e = e[~np.isnan(e)]
    return PrintedComparison(name=_layout_key(name), names=names, printed=P, reconstructed=Q, diag_diff=dd,
                             max_diag_diff=float(np.nanmax(np.abs(dd))), rms_all=float(np.sqrt(np.mean(e**2))),
                             max_all=float(np.abs(e).max()))


def simulate_parallaxes(xy, b=90.0, c=152.0, *, elements=(0.002, -0.003, 0.001, 0.01, -0.02),
                        sigma=0.01, seed=0, blunder=None):
    """Simulated y-parallaxes ``l = A x + e`` of the normal case, Molnár (1.21).

    Parameters
    ----------
    xy : array_like, shape (n, 2)
        Left image coordinates (mm).
    b, c : float
        Image base and principal distance (mm).
    elements : sequence of 5 float
        True ``(domega, dphi, dkappa, tan_tau, tan_nu)`` (radians / tangents).
    sigma : float
        Standard error of the y-parallaxes (mm), normally distributed errors
        from ``np.random.default_rng(seed)``.
    blunder : (int, float) or None
        ``(index, size in mm)`` added to one observation.

    Returns
    -------
    A : ndarray (n, 5)
    l : ndarray (n,)
        Observed y-parallaxes (mm).
    e : ndarray (n,)
        The true errors (including the blunder) so that ``l = A x + e``.

    Examples
    --------
    >>> names, xy = molnar("C")
    >>> A, l, e = simulate_parallaxes(xy, seed=1, blunder=(0, 0.05))
    >>> A.shape, round(float(e[0]), 3)
    ((10, 5), 0.053)
    """
    A = normal_case_design_matrix(_as_xy(xy), b, c)
    x = np.asarray(elements, dtype=float)
    if x.shape != (5,):
        raise ValueError(f"elements must be the 5 values (domega, dphi, dkappa, tan_tau, tan_nu); got shape {x.shape}.")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"elements must be finite; got {tuple(x)}.")
    rng = np.random.default_rng(seed_arg(seed))
    e = rng.normal(0.0, _sigma(sigma), A.shape[0])
    if blunder is not None:
        try:
            i, size = blunder
            i_int, size = int(i), float(size)
        except (TypeError, ValueError):
            raise ValueError(f"blunder must be (index, size in mm); got {blunder!r}.") from None
        if i_int != i or not 0 <= i_int < A.shape[0]:
            raise ValueError(f"blunder index must be an integer 0..{A.shape[0] - 1}; got {i!r}.")
        if not np.isfinite(size):
            raise ValueError(f"blunder size must be finite (mm); got {size!r}.")
        e[i_int] += size
    return A, A @ x + e, e


def simulate_residuals(Qvv, sigma=0.01, n_sim=2000, seed=0):
    """Residuals of ``n_sim`` simulated adjustments by Molnár (2.2), ``v = -Q_vv W e`` (W = I).

    Parameters
    ----------
    Qvv : array_like (n, n)
        Cofactor matrix of the residuals (symmetric, positive semi-definite).
    sigma : float
        Standard error of the observations (mm, >= 0).
    n_sim : int
        Number of simulated sets of errors (>= 1).
    seed : int
        Seed of ``np.random.default_rng``.

    Raises
    ------
    ValueError
        For a ``Qvv`` that is not square, finite, symmetric and PSD, a negative
        or NaN ``sigma``, or ``n_sim`` < 1.

    Returns
    -------
    V : ndarray (n_sim, n)
        One row of residuals per simulated set of errors (mm).

    Examples
    --------
    >>> names, xy = molnar("B")
    >>> V = simulate_residuals(qvv_summary(xy).Qvv, n_sim=500, seed=2)
    >>> V.shape
    (500, 15)
    """
    Q = _psd_qvv(Qvv)
    sigma = _sigma(sigma)
    n_sim = count(n_sim, "n_sim", maximum=max(1, 10 ** 8 // Q.shape[0]))
    rng = np.random.default_rng(seed_arg(seed))
    E = rng.normal(0.0, sigma, (int(n_sim), Q.shape[0]))
    return -E @ Q.T
