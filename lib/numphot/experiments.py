"""Simulation experiments with Molnár's point layouts: Table 2.6 and its Monte Carlo re-run.

* the layouts of 2.2.3.1.1 in the normal case: :func:`layout_points`,
  :func:`layout_qvv`, :func:`most_dependent_pair`, and simulated pairs with one
  blunder, :func:`normal_case_pair`;
* the blunder-location experiment of 2.2.3.1.3 (:func:`location_experiment`)
  and Table 2.6 re-run at any sample size (:func:`table_2_6`), compared with the
  printed table (:func:`numphot.data.printed_table_2_6`) by Wilson confidence
  intervals (:func:`wilson_interval`, :func:`table_2_6_intervals`), binomial
  p-values (:func:`printed_p_values`) and :func:`probability_of_printed`;
* the large-blunder plateaus that ``Qvv`` alone predicts
  (:func:`asymptotic_mistake_rates`, from (2.2) and (2.20));
* the minimal detectable blunders of every layout
  (:func:`minimal_detectable_blunders_by_layout`, (2.14) and Baarda's), and how
  often a blunder of exactly that size is found (:func:`detection_rate`).

Every experiment is seeded (``np.random.default_rng``).  Lengths in mm, blunder
sizes in units of ``sigma`` unless stated otherwise.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache

import numpy as np

from numphot import layouts as layouts_module
from numphot.orientation_batch import relative_orientation_batch
from numphot._validate import cofactor_matrix, count, positive, real_array, real_number, seed_arg, SIGMA_RANGE
from numphot.blunders import (
    INDICATORS,
    _check_qvv,
    _check_ties,
    _integer,
    _mistakes,
    _probability,
    leave_one_out_residuals_batch,
    scaled_residuals_batch,
)
from numphot.data import printed_table_2_6
from numphot.distributions import binom_cdf, binom_sf, chi2_ppf, norm_ppf
from numphot.significance import minimal_detectable_blunder

__all__ = [
    "LAYOUTS",
    "C_MM",
    "layout_points",
    "normal_case_right",
    "layout_qvv",
    "most_dependent_pair",
    "normal_case_pair",
    "LocationExperiment",
    "location_experiment",
    "asymptotic_mistake_rates",
    "probability_of_printed",
    "table_2_6",
    "printed_p_values",
    "wilson_interval",
    "table_2_6_intervals",
    "minimal_detectable_blunders_by_layout",
    "DetectionRate",
    "detection_rate",
]

#: Molnár's point layouts of 2.2.3.1.1 (see :func:`numphot.layouts.molnar`).
LAYOUTS = ("A", "B", "C", "D", "E", "F1", "F2")


def _check_layout(layout):
    if layout not in LAYOUTS:
        raise ValueError(f"unknown layout {layout!r}; choose one of {', '.join(LAYOUTS)}.")
    return layout


# --------------------------------------------------------------------------- layouts and simulation
@cache
def _layout_names(layouts, name="layouts"):
    """A sequence of layout names as a tuple of str (TypeError for a single value that is not a name)."""
    if isinstance(layouts, str):
        layouts = (layouts,)
    if not isinstance(layouts, (list, tuple)) or not layouts:
        raise TypeError(f"{name} must be a sequence of layout names such as ('B', 'C'); got {layouts!r}.")
    unknown = [x for x in layouts if x not in LAYOUTS]
    if unknown:
        raise ValueError(f"unknown layout(s) {unknown} in {name}; choose from {', '.join(LAYOUTS)}.")
    return tuple(layouts)


def _table(table, name="table"):
    """A table of :func:`table_2_6` (layout -> rates), checked to be one."""
    if not isinstance(table, dict) or not all(isinstance(v, dict) for v in table.values()):
        raise TypeError(f"{name} must be the dict layout -> rates that table_2_6 returns; got {type(table).__name__}.")
    return table


#: Largest blunder (in units of sigma) the experiments simulate.
BLUNDER_MAX = 1e6


def _layout(name, b=90.0, d=90.0):
    names, xy = layouts_module.molnar(_check_layout(name), b=b, d=d)
    return tuple(str(s) for s in names), np.asarray(xy, dtype=float)


def layout_points(layout, *, b=90.0, d=90.0):
    """Point names and left-image coordinates (mm) of one of Molnár's layouts.

    Parameters
    ----------
    layout : {'A', 'B', 'C', 'D', 'E', 'F1', 'F2'}
    b, d : float
        Base and half model width (mm).

    Returns
    -------
    (tuple of str, ndarray (n, 2))
        A fresh copy of the coordinates (the cache behind it stays intact).

    Raises
    ------
    ValueError
        For an unknown layout or non-positive ``b``, ``d``.

    Examples
    --------
    >>> names, xy = layout_points("E")
    >>> names[:3], xy.shape
    (('1010', '1030', '1050'), (8, 2))
    """
    names, xy = _layout(layout, float(b), float(d))
    return names, xy.copy()


#: Principal distance (mm) of the simulated normal-case pairs.  ``Qvv`` of the
#: normal case does not depend on it (:mod:`numphot.layouts`); 152 mm is the
#: standard wide-angle camera of Molnár 2.2.3.2 d.
C_MM = 152.0


def layout_qvv(layout, *, b=90.0, d=90.0):
    """Names and ``Qvv`` of Molnár's relative orientation (1.21) for a point layout, normal case.

    The right image is the left one shifted by the base ``b``; ``Qvv`` depends
    only on the layout (Molnár 2.2.3.1.1).

    Parameters
    ----------
    layout : str
        'A', 'B', 'C', 'D', 'E', 'F1' or 'F2' (:func:`numphot.layouts.molnar`).
    b, d : float
        Base and half model width (mm).

    Returns
    -------
    (tuple of str, ndarray (n, n))

    Examples
    --------
    >>> names, Q = layout_qvv("E")
    >>> len(names), round(float(np.trace(Q)), 6)
    (8, 3.0)
    """
    names, xy = _layout(layout, b, d)
    return names, layouts_module.qvv_summary(xy, b, C_MM, names=names).Qvv


def most_dependent_pair(layout, *, b=90.0, d=90.0):
    """The two points of a layout whose residuals are most strongly correlated.

    ``rho_ij = q_ij / sqrt(q_ii q_jj)``; ``|rho| = 1`` means a singular 2 x 2
    submatrix of Qvv (Molnár 2.1, 2.2.3.1.1 "D"): the two residuals are
    functionally dependent and a blunder in one cannot be told from one in the
    other.

    Returns
    -------
    (str, str, float)
        The two point names and ``rho``.

    Examples
    --------
    >>> i, j, rho = most_dependent_pair("D")
    >>> i, j, round(rho, 3)
    ('1030', '2030', -1.0)
    """
    names, Q = layout_qvv(layout, b=b, d=d)
    s = np.sqrt(np.diag(Q))
    R = Q / np.outer(s, s)
    np.fill_diagonal(R, 0.0)
    i, j = np.unravel_index(np.argmax(np.abs(R)), R.shape)
    i, j = sorted((int(i), int(j)))
    return names[i], names[j], float(R[i, j])


def normal_case_pair(layout, *, sigma=0.01, seed=0, point=None, blunder=0.0, noise_on_blunder=True, b=90.0, d=90.0):
    """A simulated normal-case stereo pair with an optional blunder, as in Molnár 2.2.3.1.2.

    The right image is the left one shifted by the base: ``x'' = x' - b``,
    ``y'' = y'``; each ``y''`` gets a normal error of ``sigma`` and the ``y''``
    of ``point`` also the ``blunder`` (mm, added).

    Parameters
    ----------
    layout : str
        Point distribution (see :func:`numphot.layouts.molnar`).
    sigma : float
        Standard error of the y'' errors (mm); 0 for error-free data.
    seed : int
        Seed of ``np.random.default_rng``.
    point : str, optional
        Name of the point whose y'' gets the blunder.
    blunder : float
        Blunder in mm.
    noise_on_blunder : bool
        If False the blundered point gets only the blunder (Table 2.6).
    b, d : float
        Base and half width (mm).

    Returns
    -------
    (tuple of str, ndarray (n, 2), ndarray (n, 2))
        names, left and right image coordinates (mm).

    Examples
    --------
    >>> names, left, right = normal_case_pair("E", sigma=0.0, point="2010", blunder=0.05)
    >>> float(round((left - right)[names.index("2010"), 1], 3))
    -0.05
    """
    names, xy = _layout(layout, b, d)
    right = normal_case_right(xy, sigma=sigma, seed=seed, b=b)
    if point is not None:
        j = _point_index(names, point, layout)
        if not noise_on_blunder:
            right[j, 1] = xy[j, 1]
        right[j, 1] += real_number(blunder, "blunder", "blunder in mm")
    return names, xy.copy(), right


def normal_case_right(xy, *, sigma=0.01, seed=0, b=90.0):
    """Right image of the normal case for the left image ``xy``: ``x'' = x' - b``, ``y'' = y'`` plus one
    normal error of ``sigma`` (mm) per point from ``np.random.default_rng(seed)``.

    The noise of :func:`normal_case_pair` (and of the blunder widget, which adds its blunders to it).

    Examples
    --------
    >>> normal_case_right([[0.0, 90.0], [90.0, 0.0]], sigma=0.0)
    array([[-90.,  90.],
           [  0.,   0.]])
    """
    xy = real_array(xy, "xy", "array of left-image coordinates (n, 2) in mm")
    if xy.ndim != 2 or xy.shape[1] != 2 or not len(xy) or not np.all(np.isfinite(xy)) or np.abs(xy).max() > 1e9:
        raise ValueError(f"xy must be finite left-image coordinates of shape (n, 2) in mm, n >= 1; got shape "
                         f"{xy.shape}.")
    sigma = real_number(sigma, "sigma", "non-negative standard error in mm", lo=0.0, hi=SIGMA_RANGE[1])
    rng = np.random.default_rng(seed_arg(seed))
    right = xy - np.array([b, 0.0])
    right[:, 1] += rng.normal(0.0, 1.0, len(xy)) * sigma
    return right


def _point_index(names, point, layout):
    point = str(point)
    if point not in names:
        raise ValueError(f"point '{point}' is not in layout '{layout}'; its points are {', '.join(names)}.")
    return names.index(point)


def _solve_batch(left, right, c, model, Q_lin):
    """v (m, n) and Qvv (m, n, n) (or (1, n, n)) of m relative orientations."""
    if model == "linear":
        v = -np.einsum("ij,mj->mi", Q_lin, left[..., 1] - right[..., 1])
        return v, Q_lin[None]
    # simulated around the normal case with blunders on purpose: the truth is the start, so the
    # closed-form starts (for unknown geometry) are not needed; the counts are the same, 20 x faster
    res = relative_orientation_batch(left, right, c, starts=("initial", "linear"))
    get = (lambda k: res[k]) if isinstance(res, dict) else (lambda k: getattr(res, k))
    return np.asarray(get("v")), np.asarray(get("Qvv"))


# --------------------------------------------------------------------------- Table 2.6
@dataclass
class LocationExperiment:
    """Counts of one blunder-location experiment (one layout of Table 2.6).

    Attributes
    ----------
    layout : str
    names : tuple of str
    blunders : ndarray
        Blunder sizes in units of sigma.
    trials : int
        Repetitions per point and blunder size.
    mistakes : dict
        indicator -> ndarray (len(blunders),): number of wrongly located
        blunders (ties counted as set by ``ties``).
    per_point : dict
        indicator -> ndarray (len(blunders), n): mistakes per blundered point.
    f_rejections : ndarray (len(blunders),)
        How often the F test of sigma0 (alpha = 0.05) rejected.
    orientations : int
        ``trials * n`` per blunder size.
    r : int
        Redundancy ``n - 5``.
    per_trial : dict
        indicator -> ndarray (len(blunders), trials): mistakes in each trial, i.e.
        in each repetition of the paper's round of ``n`` orientations.
    scaled_rejections : ndarray (len(blunders),)
        How often the test (2.13), ``max|v_bar| > delta * sigma``, rejected.
    found_but_f_silent : ndarray (len(blunders),)
        How often max|v_bar| was at the blundered point while the F test did
        not reject (the blunders the global test misses but (2.13) points at).
    delta : float
        Multiplier of sigma in (2.13) (Molnár: 3).
    """

    layout: str
    names: tuple
    blunders: np.ndarray
    trials: int
    mistakes: dict
    per_point: dict
    f_rejections: np.ndarray
    orientations: int
    r: int
    per_trial: dict = field(default_factory=dict)
    scaled_rejections: np.ndarray | None = None
    found_but_f_silent: np.ndarray | None = None
    delta: float = 3.0

    def rates(self):
        """indicator -> fraction of wrongly located blunders per blunder size."""
        return {k: self.mistakes[k] / self.orientations for k in INDICATORS}

    def found_given_f_silent(self):
        """Fraction of the orientations not rejected by the F test in which max|v_bar| is at the blunder."""
        quiet = self.orientations - self.f_rejections
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(quiet > 0, self.found_but_f_silent / np.maximum(quiet, 1), np.nan)

    def intervals(self, confidence=0.95):
        """indicator -> (low, high) Wilson intervals of the rates."""
        return {k: wilson_interval(self.mistakes[k], self.orientations, confidence) for k in INDICATORS}


def location_experiment(
    layout,
    blunders=(3, 4, 5, 6, 7, 8, 9, 10),
    trials=100,
    *,
    sigma=0.01,
    seed=0,
    model="nonlinear",
    ties="share",
    alpha=0.05,
    common_noise=False,
    delta=3.0,
    b=90.0,
    d=90.0,
    chunk=20000,
) -> LocationExperiment:
    """Blunder-location experiment of Molnár 2.2.3.1.3 for one layout (one block of Table 2.6).

    For each blunder size, each of ``trials`` rounds and each point ``j`` of
    the layout: the right-image ``y''`` of ``j`` is distorted by
    ``blunder * sigma`` (and nothing else), every other ``y''`` by a normal
    error of ``sigma``; the pair (normal case, right = left shifted by ``b``)
    is oriented (Molnár 1.21) and the point with ``max|v_bar|`` (2.13),
    ``max|v_minus|`` (2.16) and ``max|v|`` (2.15) compared with ``j``.

    Parameters
    ----------
    layout : str
        Point distribution ('B', 'C', ...).
    blunders : sequence of float
        Blunder sizes in units of sigma.
    trials : int
        Repetitions per point (the paper: 1).
    sigma : float
        Standard error of y'' (mm).
    seed : int
        Seed; each layout draws from ``default_rng([seed, index of layout])``.
    model : {'nonlinear', 'linear'}
        'nonlinear': :func:`numphot.orientation_batch.relative_orientation_batch`
        iterates every orientation; 'linear': one ``Qvv`` of the true geometry,
        ``v = -Qvv l`` (fast check).
    ties : {'share', 'mistake', 'first'}
        How a tie of the true point with k others in ``max|.|`` counts:
        k/(k+1) of a mistake (the average of breaking it at random), a full
        mistake, or as numpy's argmax decides.
    alpha : float
        Level of the F test of sigma0 that is counted alongside.
    delta : float
        Tolerance of (2.13) in units of sigma (Molnár 2.2.3.2 c: 3), for the
        counts ``scaled_rejections`` and ``found_but_f_silent``.
    common_noise : bool
        False: new random errors for every blunder size.  True: the same random
        errors for all sizes of a trial (the rounds of one trial then differ
        only in the blunder, like a program that re-seeds its generator).
    b, d : float
        Base and half width of the layout (mm).
    chunk : int
        Orientations solved at once (memory: chunk * n² floats).

    Returns
    -------
    LocationExperiment

    Examples
    --------
    >>> ex = location_experiment("C", blunders=(10,), trials=2, model="linear")
    >>> ex.orientations, ex.rates()["max_abs_scaled"].tolist()
    (20, [0.0])
    """
    if model not in ("nonlinear", "linear"):
        raise ValueError(f"model must be 'nonlinear' or 'linear'; got {model!r}.")
    _check_ties(ties)
    sigma = positive(sigma, "sigma")
    alpha = _probability(alpha, "alpha")
    trials = _integer(trials, "trials")
    if not 1 <= trials <= 10 ** 6:
        raise ValueError(f"trials must be a positive integer (at most 1000000); got {trials}.")
    bl = np.atleast_1d(real_array(blunders, "blunders", "sequence of blunder sizes (in units of sigma)"))
    if bl.size and np.all(np.isfinite(bl)) and np.abs(bl).max() > BLUNDER_MAX:
        raise ValueError(f"blunders are in units of sigma and at most {BLUNDER_MAX:g}; got {np.abs(bl).max():g}.")
    if bl.ndim != 1 or bl.size == 0 or not np.all(np.isfinite(bl)):
        raise ValueError("blunders must be a non-empty sequence of finite sizes (in units of sigma).")
    if layout not in LAYOUTS:
        raise ValueError(f"unknown layout {layout!r}; choose one of {', '.join(LAYOUTS)}.")
    names, xy = _layout(layout, b, d)
    n = len(names)
    c = C_MM
    Q_lin = layout_qvv(layout, b=b, d=d)[1]
    r = n - 5
    if r < 1:
        raise ValueError(f"layout {layout!r} has {n} points: relative orientation needs at least 6 to check any.")
    rng = np.random.default_rng([seed_arg(seed), LAYOUTS.index(layout)])
    f_crit = chi2_ppf(1 - alpha, r) / r
    m_all = trials * n
    true_idx = np.tile(np.arange(n), trials)  # orientation k distorts point k % n, in trial k // n
    mistakes = {k: np.zeros(bl.size) for k in INDICATORS}
    per_point = {k: np.zeros((bl.size, n)) for k in INDICATORS}
    per_trial = {k: np.zeros((bl.size, trials)) for k in INDICATORS}
    f_rej = np.zeros(bl.size)
    t_rej = np.zeros(bl.size)
    silent = np.zeros(bl.size)
    eye = np.eye(n, dtype=bool)
    chunk = max(n, int(chunk) // n * n)
    delta = positive(delta, "delta")
    for start in range(0, m_all, chunk):
        stop = min(start + chunk, m_all)
        m = stop - start
        j = true_idx[start:stop]
        t = np.arange(start, stop) // n
        left = np.broadcast_to(xy, (m, n, 2))
        right0 = left - np.array([b, 0.0])
        e0 = rng.normal(0.0, sigma, (m, n)) if common_noise else None
        for ib, size in enumerate(bl):
            e = e0.copy() if common_noise else rng.normal(0.0, sigma, (m, n))
            e[eye[j]] = size * sigma
            right = right0.copy()
            right[..., 1] += e
            v, Q = _solve_batch(left, right, c, model, Q_lin)
            q = np.diagonal(Q, axis1=1, axis2=2)
            values = {"max_abs_scaled": v / np.sqrt(q), "max_abs_loo": v / q, "max_abs_v": v}
            for k in INDICATORS:
                w = _mistakes(values[k], j, ties)
                mistakes[k][ib] += w.sum()
                per_point[k][ib] += np.bincount(j, weights=w, minlength=n)
                per_trial[k][ib] += np.bincount(t, weights=w, minlength=trials)
            s0sq = np.einsum("mi,mi->m", v, v) / r
            f_hit = s0sq / sigma**2 > f_crit
            f_rej[ib] += np.count_nonzero(f_hit)
            vb = np.abs(values["max_abs_scaled"])
            t_hit = vb.max(axis=1) > delta * sigma
            t_rej[ib] += np.count_nonzero(t_hit)
            found = np.argmax(vb, axis=1) == j
            silent[ib] += np.count_nonzero(found & ~f_hit)
    return LocationExperiment(layout, names, bl, trials, mistakes, per_point, f_rej, m_all, r, per_trial,
                              t_rej, silent, delta)


def asymptotic_mistake_rates(Qvv, *, ties="share"):
    """Mistake rates of the three indicators for a blunder much larger than the noise.

    When the blunder ``nabla`` in point ``j`` dominates, ``v = nabla Qvv[:, j]``
    (2.2), so the indicators point at ``argmax_i |q_ij|`` (2.15),
    ``argmax_i |q_ij| / q_ii`` (2.16) and ``argmax_i |q_ij| / sqrt(q_ii)`` (2.13)
    -- the last is always ``j`` by (2.20), ``|q_ij| <= sqrt(q_ii q_jj)``, except
    for ties with points whose residuals are fully dependent on ``j``'s.  The
    fraction of points ``j`` with a wrong indication is the plateau that the
    rates of Table 2.6 approach for large blunders.

    Parameters
    ----------
    Qvv : array_like (n, n)
    ties : {'share', 'mistake', 'first'}
        As in :func:`location_experiment`.

    Returns
    -------
    dict
        indicator -> fraction of points wrongly indicated.

    Examples
    --------
    >>> names, Q = layout_qvv("C")
    >>> {k: round(val, 2) for k, val in asymptotic_mistake_rates(Q).items()}
    {'max_abs_scaled': 0.0, 'max_abs_loo': 0.4, 'max_abs_v': 0.4}
    """
    Q = _check_qvv(cofactor_matrix(Qvv))
    _check_ties(ties)
    n = Q.shape[0]
    v = Q.T  # row j: residuals for a unit blunder in point j
    Qs = np.broadcast_to(Q, (n, n, n))
    j = np.arange(n)
    values = {
        "max_abs_scaled": scaled_residuals_batch(v, Qs),
        "max_abs_loo": leave_one_out_residuals_batch(v, Qs),
        "max_abs_v": v,
    }
    return {k: float(_mistakes(values[k], j, ties).mean()) for k in INDICATORS}


def probability_of_printed(experiment, printed, *, from_sigma=5.0):
    """Probability that one of the paper's rounds shows no more mistakes than printed.

    Each trial of ``experiment`` is one repetition of Molnár's round (one
    orientation per point and blunder size).  Returned is, per indicator, the
    fraction of trials whose mistake counts are at most the printed counts for
    every blunder size ``>= from_sigma`` -- how likely the printed row pattern
    is under the simulated design.

    Parameters
    ----------
    experiment : LocationExperiment
    printed : dict
        One layout of :func:`printed_table_2_6`.
    from_sigma : float

    Returns
    -------
    dict
        indicator -> probability.

    Examples
    --------
    >>> ex = location_experiment("B", trials=20, model="linear")
    >>> p = probability_of_printed(ex, printed_table_2_6()["B"])
    >>> 0.0 <= p["max_abs_scaled"] <= 1.0
    True
    """
    if not isinstance(experiment, LocationExperiment):
        raise TypeError(f"experiment must be a LocationExperiment; got {type(experiment).__name__}.")
    if not isinstance(printed, dict) or "blunders" not in printed:
        raise TypeError("printed must be one layout of the printed Table 2.6 (a dict with 'blunders', e.g. "
                        f"printed_table_2_6()['C']); got {type(printed).__name__}.")
    from_sigma = real_number(from_sigma, "from_sigma", "blunder size in units of sigma")
    sel_e = experiment.blunders >= from_sigma
    pb = np.asarray(printed["blunders"], dtype=float)
    out = {}
    for k in INDICATORS:
        counts = np.array([printed[k][np.flatnonzero(pb == s)[0]] for s in experiment.blunders[sel_e]])
        within = experiment.per_trial[k][sel_e] <= counts[:, None] + 1e-9
        out[k] = float(np.all(within, axis=0).mean())
    return out


def table_2_6(layouts=("B", "C", "D", "E", "F1"), blunders=(3, 4, 5, 6, 7, 8, 9, 10), trials=100, sigma=0.01, seed=0, **kwargs):
    """Molnár's Table 2.6 re-run: how often each indicator points at the wrong point.

    For every layout, blunder size (in sigma) and point, ``trials`` relative
    orientations with that point's ``y''`` distorted by the blunder and normal
    errors of ``sigma`` elsewhere (see :func:`location_experiment`).  The paper
    ran ``trials = 1``: 400 orientations for the five layouts; the default is
    100 times that.

    Parameters
    ----------
    layouts : sequence of str
    blunders : sequence of float
        Blunder sizes in units of sigma.
    trials : int
        Repetitions per point and size; each rate rests on ``trials * n`` orientations.
    sigma : float
        Standard error of y'' (mm).
    seed : int
    **kwargs
        Passed to :func:`location_experiment` (``model``, ``ties``, ...).

    Returns
    -------
    dict
        ``{layout: {"max_abs_scaled": rates, "max_abs_loo": rates, "max_abs_v": rates}}``,
        each ``rates`` an ndarray (len(blunders),) of fractions.  Confidence
        intervals: :func:`wilson_interval` with ``n = trials * len(points)``.

    Examples
    --------
    >>> t = table_2_6(layouts=("C",), blunders=(10,), trials=3)
    >>> sorted(t["C"]), t["C"]["max_abs_scaled"].tolist()
    (['max_abs_loo', 'max_abs_scaled', 'max_abs_v'], [0.0])
    """
    out = {}
    for lay in _layout_names(layouts):
        ex = location_experiment(lay, blunders, trials, sigma=sigma, seed=seed, **kwargs)
        out[lay] = ex.rates()
    return out


def printed_p_values(table, printed=None):
    """How surprising each printed count of Table 2.6 is, given the re-run rate.

    For a cell with re-run rate ``p`` and ``n`` points, the printed count ``k``
    of one round is compared with Binomial(n, p): the two-sided p-value
    ``min(1, 2 min(P(X <= k), P(X >= k)))``.  Small values (say < 0.01) mark
    printed counts that the simulated design hardly ever produces.  (The
    rounds of one layout are treated as independent.)

    Parameters
    ----------
    table : dict
        Result of :func:`table_2_6` (with the printed blunder sizes).
    printed : dict, optional
        :func:`printed_table_2_6` (default).

    Returns
    -------
    dict
        ``{layout: {indicator: ndarray of p-values}}``.

    Examples
    --------
    >>> t = table_2_6(layouts=("C",), trials=20, model="linear")
    >>> p = printed_p_values(t)["C"]
    >>> bool(p["max_abs_v"].min() > 0.01)      # max|v|: 4 of 10 is what the design gives
    True
    """
    printed = printed_table_2_6() if printed is None else printed
    out = {}
    for lay, rates in _table(table).items():
        pt = printed[lay]
        n = pt["n"]
        out[lay] = {}
        for k in INDICATORS:
            p = np.clip(np.asarray(rates[k], dtype=float), 0.0, 1.0)
            cnt = np.asarray(pt[k])
            lo = binom_cdf(cnt, n, p)
            hi = binom_sf(cnt - 1, n, p)
            out[lay][k] = np.minimum(1.0, 2 * np.minimum(lo, hi))
    return out


def table_2_6_intervals(table, *, trials, confidence=0.95):
    """Wilson intervals for every rate of :func:`table_2_6`.

    Each rate of layout L rests on ``trials * n_L`` orientations.

    Parameters
    ----------
    table : dict
        Result of :func:`table_2_6`.
    trials : int
        The ``trials`` it was run with.
    confidence : float

    Returns
    -------
    dict
        ``{layout: {indicator: (low, high)}}`` with arrays like the rates.

    Examples
    --------
    >>> t = table_2_6(layouts=("B",), blunders=(10,), trials=10)
    >>> lo, hi = table_2_6_intervals(t, trials=10)["B"]["max_abs_scaled"]
    >>> float(lo[0]), round(float(hi[0]), 3)
    (0.0, 0.025)
    """
    out = {}
    trials = count(trials, "trials", 1, 10 ** 6)
    for lay, rates in _table(table).items():
        n = int(trials) * len(_layout(lay)[0])
        out[lay] = {k: wilson_interval(np.asarray(r) * n, n, confidence) for k, r in rates.items()}
    return out


def minimal_detectable_blunders_by_layout(layouts=("B", "C", "D", "E", "F1"), *, sigma=0.01, alpha=0.001, beta=0.80):
    """Minimal detectable blunder of every point of each layout: (2.14) and Baarda's.

    Parameters
    ----------
    layouts : sequence of str
    sigma : float
        A-priori standard error of y'' (mm).
    alpha, beta : float
        Significance level and power of Baarda's w-test.

    Returns
    -------
    dict
        ``{layout: {"names": names, "mdb_3sigma": ndarray, "mdb_baarda": ndarray}}`` (mm).

    Examples
    --------
    >>> m = minimal_detectable_blunders_by_layout(("C",))
    >>> round(float(m["C"]["mdb_3sigma"].max()), 3), round(float(m["C"]["mdb_baarda"].max()), 3)
    (0.063, 0.087)
    """
    out = {}
    for lay in _layout_names(layouts):
        names, Q = layout_qvv(lay)
        out[lay] = {
            "names": names,
            "mdb_3sigma": minimal_detectable_blunder(Q, sigma, k=3.0),
            "mdb_baarda": minimal_detectable_blunder(Q, sigma, alpha=alpha, beta=beta),
        }
    return out


def wilson_interval(successes, n, confidence=0.95):
    """Wilson score interval of a binomial proportion (e.g. a mistake rate of Table 2.6).

    Parameters
    ----------
    successes : float or array_like
        Number of events (may be fractional when ties are shared), 0 <= k <= n.
    n : int or array_like
        Number of trials (> 0).
    confidence : float
        Two-sided confidence level.

    Returns
    -------
    (ndarray, ndarray)
        Lower and upper bounds of the proportion.

    Examples
    --------
    >>> lo, hi = wilson_interval(2, 15)     # 2 mistakes in 15 (Table 2.6, "B", 3 sigma)
    >>> round(float(lo), 3), round(float(hi), 3)
    (0.037, 0.379)
    >>> [round(float(x), 4) for x in wilson_interval(0, 1500)]
    [0.0, 0.0026]
    """
    k = real_array(successes, "successes", "count (or array of counts)")
    n = real_array(n, "n", "number of trials (or array of them)")
    if not (np.all(np.isfinite(n)) and np.all(np.isfinite(k))) or np.any(n <= 0) or np.any(k < 0) or np.any(k > n):
        raise ValueError("wilson_interval needs finite 0 <= successes <= n and n > 0; got successes = "
                         f"{successes!r}, n = {n!r}.")
    z = norm_ppf(0.5 + _probability(confidence, "confidence") / 2)
    p = k / n
    den = 1 + z**2 / n
    mid = (p + z**2 / (2 * n)) / den
    half = z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / den
    return np.clip(mid - half, 0.0, 1.0), np.clip(mid + half, 0.0, 1.0)



@dataclass(frozen=True)
class DetectionRate:
    """Result of :func:`detection_rate`.

    Attributes
    ----------
    rate : float
        Fraction of the trials in which ``|v_i| / sqrt(q_ii) > k sigma``.
    standard_error : float
        Binomial standard error of ``rate``, ``sqrt(rate (1 - rate) / trials)``.
    trials : int
    found : int
        Number of trials in which the blunder was found (``rate * trials``).
    """

    rate: float
    standard_error: float
    trials: int
    found: int


def detection_rate(Qvv, point, blunder, sigma, *, k=3.0, trials=4000, seed=1) -> DetectionRate:
    """How often a blunder in one observation is found by its scaled residual (Monte Carlo).

    Every trial draws independent normal errors ``e`` of standard deviation
    ``sigma`` for the ``n`` observations, adds ``blunder`` to observation
    ``point`` and forms the residuals by Molnár (2.2), ``v = -Q_vv e`` (unit
    weights; sign: ``v`` = computed minus observed).  The blunder counts as found
    when the scaled residual (2.4), ``|v_i| / sqrt(q_ii)``, exceeds ``k sigma``
    -- the test behind the minimal detectable blunder (2.14),
    ``k sigma / sqrt(q_ii)``.  A blunder of exactly that size gives an expected
    scaled residual of ``k sigma`` and is found about half the time.

    Parameters
    ----------
    Qvv : array_like (n, n)
        Cofactor matrix of the residuals (dimensionless; unit weights).
    point : int
        Index of the blundered observation, ``0 <= point < n``.
    blunder : float
        Size of the blunder, in the unit of the observations (e.g. m or mm).
    sigma : float
        Standard deviation of one observation (same unit, > 0).
    k : float
        Critical value in units of ``sigma`` (default 3, as in (2.14)).
    trials : int
        Number of simulated sets of errors (>= 1).
    seed : int
        Seed of ``np.random.default_rng``.

    Returns
    -------
    DetectionRate

    Raises
    ------
    ValueError
        If ``Qvv`` is not a finite square matrix, ``q_ii`` of ``point`` is zero
        (an uncheckable observation), or ``sigma``, ``k``, ``trials`` are out of range.
    TypeError
        If ``point`` or ``trials`` is not an integer.

    Examples
    --------
    >>> Q = np.eye(4) - np.full((4, 4), 0.25)        # four repeated measurements of one length
    >>> mdb = 3 * 0.01 / np.sqrt(Q[0, 0])            # (2.14) with sigma = 0.01
    >>> result = detection_rate(Q, 0, mdb, 0.01, trials=2000, seed=0)
    >>> 0.45 < result.rate < 0.55, round(result.standard_error, 3)
    (True, 0.011)
    """
    Q = _check_qvv(cofactor_matrix(Qvv))
    n = Q.shape[0]
    point = _integer(point, "point")
    if not 0 <= point < n:
        raise ValueError(f"point must be an observation index 0 ... {n - 1}; got {point}.")
    q = Q[point, point]
    if q <= 0:
        raise ValueError(
            f"observation {point} has q_ii = {q:.3g}: its residual is always zero and no blunder in it can be found. "
            "Choose another point or add observations that check it."
        )
    blunder = real_number(blunder, "blunder", "blunder in mm")
    if not np.isfinite(blunder):
        raise ValueError(f"blunder must be a finite number; got {blunder!r}.")
    sigma = positive(sigma, "sigma", "standard deviation")
    k = positive(k, "k", "critical value in units of sigma")
    trials = count(trials, "trials", 1, 10 ** 7)
    # (2.2), v = -Q_vv (e + blunder u_i): the noise part by layouts.simulate_residuals
    v = layouts_module.simulate_residuals(Q, sigma, trials, seed) - blunder * Q[:, point]
    hits = np.abs(v[:, point]) / np.sqrt(q) > k * sigma             # (2.4) against k sigma
    found = int(hits.sum())
    rate = found / trials
    return DetectionRate(rate=rate, standard_error=float(np.sqrt(rate * (1.0 - rate) / trials)),
                         trials=trials, found=found)
