"""Hallert's appendix recomputed: printed versus recomputed results, the rounding of
printed parallaxes, and distortion read from the symmetry of the residuals (chapter 04).

* :func:`rounding_bound`, :func:`smallest_parallax_change` -- how far printed
  results may lie from values recomputed from parallaxes rounded to 3 decimals;
* :func:`recompute_appendix`, :func:`format_comparison` -- every data set of
  the appendix (:mod:`numphot.data`), printed next to recomputed;
  :func:`auxiliary_residuals` -- the six-point solution in the auxiliary points;
* :func:`symmetry_components`, :func:`symmetry_rms`, :func:`distortion_parallaxes`
  -- radial distortion leaves residuals of a particular symmetry.

Units: mm and radians; Hallert's sign convention (:mod:`numphot.parallax`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from numphot._validate import count, positive_lengths, real_array, real_number
from numphot.data import hallert_auxiliary_positions

from numphot.parallax import (
    ELEMENTS,
    POINTS6,
    POINTS9,
    POINTS15,
    _grid,
    _names,
    design_matrix,
    design_matrix_xy,
    point_xy,
    relative_orientation,
    solution_coefficients,
)

__all__ = [
    "rounding_bound",
    "ParallaxChange",
    "smallest_parallax_change",
    "SYMMETRY_CLASSES",
    "symmetry_components",
    "symmetry_rms",
    "AppendixCheck",
    "recompute_appendix",
    "format_comparison",
    "auxiliary_residuals",
    "distortion_parallaxes",
]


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

    for arg, value in (("printed", printed), ("decimals", decimals)):
        if not isinstance(value, dict):
            raise TypeError(f"{arg} must be a dict element -> value, e.g. {{'dkappa': -0.00795}}; got {value!r}.")
    for key, value in printed.items():
        real_number(value, f"printed[{key!r}]", "printed value")
    for key, value in decimals.items():
        count(value, f"decimals[{key!r}]", 0, 15)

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
    new = {n: float(v) for n, v in zip(names, p0 + res.x[:m], strict=True)}
    t = float(np.round(res.x[-1], 12))
    return ParallaxChange(max_change=t, feasible=True, parallaxes=new,
                          solution=relative_orientation(new, b, d, h, use=use))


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
    q = _grid(residuals, POINTS15, "residuals")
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


def _dataset(dataset, needs=("b", "d", "h", "parallaxes", "residuals")):
    """``dataset`` checked to be a Hallert data set (numphot.data.hallert_dataset)."""
    lacking = [a for a in needs if not hasattr(dataset, a)]
    if lacking:
        raise TypeError("dataset must be a Hallert data set such as numphot.data.hallert_dataset('A', 'Dowdy'); "
                        f"got {type(dataset).__name__} (no {', '.join(lacking)}).")
    return dataset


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
    b, d, h = _dataset(dataset).b, dataset.d, dataset.h
    p = dataset.parallaxes()
    r6 = relative_orientation(p, b, d, h, use=POINTS6)
    computed = dict(zip(ELEMENTS, (float(v) for v in r6.x), strict=True))
    computed["mu6"] = r6.mu
    computed["mu9"] = relative_orientation(p, b, d, h, use=POINTS9).mu
    computed["mu15"] = relative_orientation(p, b, d, h, use=POINTS15).mu
    keys = [k for k in _RESULT_ORDER if k in dataset.printed]
    printed = {k: float(dataset.printed[k]) for k in keys}
    diff = {k: computed[k] - printed[k] for k in keys}
    half = {k: 0.5 * 10.0 ** (-int(dataset.decimals[k])) for k in keys}
    agrees = {k: bool(abs(diff[k]) <= half[k] + 1e-9) for k in keys}
    rb = dict(zip(ELEMENTS, rounding_bound(POINTS6, b, d, h), strict=True))
    bound = {k: half[k] + rb[k] for k in keys if k in rb}
    printed_res = dict(dataset.residuals())
    return AppendixCheck(
        label=dataset.label, printed=printed, computed={k: computed[k] for k in keys}, difference=diff,
        decimals={k: int(dataset.decimals[k]) for k in keys}, agrees=agrees, bound=bound,
        residuals={n: r6.residuals[n] for n in printed_res if n in r6.residuals},
        printed_residuals=printed_res, solution6=r6,
    )


def auxiliary_residuals(dataset, solution, positions=None):
    """Residuals of a six-point solution in the auxiliary points 11a ... 53a, next to the printed ones.

    ``v = A(x, y) x6 - p`` (mm; the sign of Hallert's printed residual column,
    :func:`numphot.parallax.relative_orientation`), with the rows of the
    y-parallax model (1)-(5) at the auxiliary positions
    (:func:`numphot.parallax.design_matrix_xy`).  The positions are not printed:
    by default those inferred from the printed residuals
    (:func:`numphot.data.hallert_auxiliary_positions`, as ``(x/b, y/d)``).

    Parameters
    ----------
    dataset : numphot.data.HallertDataset
        Needs ``b, h, d``, ``parallaxes(known_only=False)`` and ``residuals(known_only=False)``.
    solution : RelativeOrientation
        The six-point solution, e.g. ``recompute_appendix(dataset).solution6`` (``.x`` in
        the order of :data:`ELEMENTS`).
    positions : dict, optional
        ``{name: (x/b, y/d)}``.

    Returns
    -------
    names : list of str
    computed : ndarray (k,)
        mm.
    printed : ndarray (k,)
        Hallert's printed residuals (mm; NaN where the cell is empty).

    Raises
    ------
    ValueError
        If the data set lacks a parallax of an auxiliary point or the solution does not
        hold five elements.

    Examples
    --------
    >>> from numphot.data import hallert_dataset
    >>> ds = hallert_dataset("B", "Dowdy")
    >>> names, v, printed = auxiliary_residuals(ds, recompute_appendix(ds).solution6)
    >>> names[0], bool(abs(v[0] - printed[0]) < 0.002)
    ('11a', True)
    """
    if positions is None:
        positions = hallert_auxiliary_positions()
    _dataset(dataset)
    x6 = real_array(getattr(solution, "x", solution), "solution", "set of five elements (or a RelativeOrientation)")
    if x6.shape != (5,) or not np.all(np.isfinite(x6)):
        raise ValueError(f"solution must hold the five elements {ELEMENTS}; got shape {x6.shape}.")
    names = list(positions)
    p_all = dataset.parallaxes(known_only=False)
    missing = [n for n in names if n not in p_all]
    if missing:
        raise ValueError(f"{dataset.label}: no parallax for the auxiliary points {missing}; pass positions=... for "
                         "the points it has.")
    xy = np.array([[positions[n][0] * dataset.b, positions[n][1] * dataset.d] for n in names])
    p_aux = np.array([p_all[n] for n in names])
    printed_all = dataset.residuals(known_only=False)
    printed = np.array([printed_all.get(n, np.nan) for n in names], dtype=float)
    return names, design_matrix_xy(xy, dataset.b, dataset.h) @ x6 - p_aux, printed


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
    if not isinstance(checks, (list, tuple)) or not all(isinstance(c, AppendixCheck) for c in checks):
        raise TypeError(f"checks must be an AppendixCheck or a list of them (recompute_appendix); got {checks!r}.")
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
    k = np.atleast_1d(real_array(k, "k", "sequence of distortion coefficients"))
    if k.ndim != 1 or not np.all(np.isfinite(k)):
        raise ValueError("k must be a sequence of finite distortion coefficients (r**3, r**5, ...).")
    names = _names(names)
    x, y = point_xy(names, b, d).T
    powers = 2 * np.arange(1, k.size + 1)  # delta(r)/r = sum k_i r**(2i)

    def ratio(r2):
        return (k[None, :] * r2[:, None] ** (powers[None, :] / 2)).sum(axis=1)

    p = y * (ratio((x - b) ** 2 + y**2) - ratio(x**2 + y**2))
    return {n: float(v) for n, v in zip(names, p, strict=True)}
