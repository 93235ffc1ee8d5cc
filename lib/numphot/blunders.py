"""Blunder detection and location: Molnár part 2.2 in code.

A blunder in one observation spreads over all residuals, ``v = -Qvv W eps``
(Molnár 2.2), and points with a large *geometric weight* (small ``q_ii``) keep
only a small part of their own error.  This module turns the indicators and
strategies of Molnár 2.2 into functions:

* the three indicators of 2.2.2 -- the largest absolute residual ``max|v|``
  (2.15), the largest absolute scaled residual ``max|v_bar|`` (2.13) with
  ``v_bar = v / sqrt(q_ii)`` (2.4), and the largest absolute leave-one-out
  residual ``max|v_minus|`` (2.16) with ``v_minus = v / q_ii`` (2.6) -- for one
  :class:`~numphot.adjust.Adjustment` and batched for arrays of many
  adjustments (``v`` of shape (m, n), ``Qvv`` of shape (m, n, n));
* the iterative "error and trial" search (2.2.2), for linear models and for
  Molnár's relative orientation;
* Stefanovic's group test (2.17) for k = 1, 2 blunders;
* Baarda's w-test (data snooping), the minimal detectable blunder and
  Molnár's 3-sigma version (2.14), and the F test of ``sigma0**2 / sigma**2``
  printed under tables 2.2-2.5;
* the tolerance system of programs PHOTO and MODEL (2.2.3.2: ``3t``, (2.18),
  (2.19) of that section);
* Table 2.6 re-run at any sample size (:func:`table_2_6`), with Wilson
  confidence intervals (:func:`wilson_interval`, :func:`table_2_6_intervals`),
  the printed table as data (:func:`printed_table_2_6`), the large-blunder
  plateaus that ``Qvv`` alone predicts (:func:`asymptotic_mistake_rates`), and
  single experiments laid out like tables 2.2-2.5, 2.7 and 2.8
  (:func:`blunder_table`, :func:`printed_table`).

Sign convention: ``v = A x - l`` (computed minus observed, as in
:mod:`numphot.adjust`); in relative orientation ``l = y' - y''`` (Molnár 1.21),
so a blunder ``+nabla`` added to the right-image ``y''`` of point ``j`` makes
``v`` approximately ``nabla * Qvv[:, j]`` (positive in point ``j``).  Lengths in
mm, blunder sizes either in mm or in units of ``sigma``.

Printed formula corrected: (2.12) is printed as ``|v^-| <= delta (Q^+)^(1/2)``;
with (2.6), ``v^- = (Q^+)^(-1/2) v_bar``, the bound that is equivalent to
(2.13) is ``|v^-| <= delta (Q^+)^(-1/2)`` (and (2.14) carries that exponent).
:func:`error_and_trial` uses the corrected form.
"""
from __future__ import annotations

import csv
import html
import itertools
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Sequence

import numpy as np
from scipy import stats

from numphot import layouts as layouts_module
from numphot import stereogram
from numphot._validate import positive
from numphot.adjust import Adjustment, adjust

__all__ = [
    "INDICATORS",
    "scaled_residuals_batch",
    "leave_one_out_residuals_batch",
    "max_abs_v",
    "max_abs_scaled",
    "max_abs_loo",
    "indicate",
    "max_abs_v_batch",
    "max_abs_scaled_batch",
    "max_abs_loo_batch",
    "indicate_batch",
    "ErrorAndTrial",
    "error_and_trial",
    "error_and_trial_relative_orientation",
    "StefanovicResult",
    "stefanovic",
    "baarda_delta0",
    "WTest",
    "w_test",
    "minimal_detectable_blunder",
    "FTest",
    "f_test_sigma0",
    "tolerance_relative_orientation",
    "mu_xy",
    "mu_z",
    "normal_case_pair",
    "LocationExperiment",
    "location_experiment",
    "table_2_6",
    "asymptotic_mistake_rates",
    "probability_of_printed",
    "wilson_interval",
    "printed_p_values",
    "table_2_6_intervals",
    "table_2_6_html",
    "minimal_detectable_blunders_by_layout",
    "plot_mdb",
    "printed_table_2_6",
    "BlunderTable",
    "blunder_table",
    "PRINTED_TABLES",
    "printed_table",
    "comparison_html",
    "indication_frequencies",
    "plot_layout_weights",
    "layout_qvv",
    "most_dependent_pair",
    "plot_table_2_6",
    "plot_f_test_versus_location",
]

#: Names of the three indicators of Molnár 2.2.2, in the column order of Table 2.6.
INDICATORS = ("max_abs_scaled", "max_abs_loo", "max_abs_v")

#: Human-readable labels of the indicators (for tables and plots).
INDICATOR_LABELS = {
    "max_abs_scaled": "max|v̄| (2.13)",
    "max_abs_loo": "max|v⁻| (2.16)",
    "max_abs_v": "max|v| (2.15)",
}

#: ``q_ii`` below this is taken as zero: the observation is not checked at all.
Q_TOL = 1e-10
#: Two absolute indicator values that agree to this relative tolerance are a tie: the
#: indicator cannot tell the points apart (to three digits, as printed, they look equal;
#: exactly dependent residuals -- singular 2x2 blocks of Qvv -- differ only by rounding
#: or by second-order effects of the nonlinear orientation).
TIE_RTOL = 1e-3

#: A group whose correlation matrix (from Qvv) has a singular value below this is
#: treated as singular: for a pair, ``1 - |rho| < 1e-3``.  Such residuals are
#: dependent for every practical purpose (Molnár's "D": 1030-2030); a blunder in
#: one cannot be told from one in the other, whatever the blunder size.
SINGULAR_RTOL = 1e-3

_LAYOUT_ORDER = ("A", "B", "C", "D", "E", "F1", "F2")


# --------------------------------------------------------------------------- helpers


def _probability(value, name):
    value = float(value)
    if not 0.0 < value < 1.0:
        raise ValueError(f"{name} must lie strictly between 0 and 1; got {value!r}.")
    return value


def _batch_arrays(v, Qvv=None):
    """Validate ``v`` (m, n) [or (n,)] and ``Qvv`` (m, n, n) [or (n, n)]; return 2-D/3-D views."""
    v = np.asarray(v, dtype=float)
    single = v.ndim == 1
    if single:
        v = v[None, :]
    if v.ndim != 2:
        raise ValueError(f"v must have shape (m, n) (m adjustments of n residuals); got {v.shape}.")
    if not np.all(np.isfinite(v)):
        m, i = np.argwhere(~np.isfinite(v))[0]
        raise ValueError(
            f"v has a non-finite value (NaN or inf) in adjustment {m}, residual {i}. "
            "Remove that adjustment or repeat it."
        )
    if Qvv is None:
        return v, None, single
    Q = np.asarray(Qvv, dtype=float)
    if Q.ndim == 2:
        Q = Q[None, :, :]
    if Q.ndim != 3 or Q.shape[1:] != (v.shape[1], v.shape[1]) or Q.shape[0] not in (1, v.shape[0]):
        raise ValueError(
            f"Qvv must have shape (m, n, n) or (n, n) matching v of shape {v.shape}; got {np.shape(Qvv)}."
        )
    return v, Q, single


def _diag_q(Q, v_shape):
    q = np.diagonal(Q, axis1=1, axis2=2)
    q = np.broadcast_to(q, v_shape)
    bad = ~(q > Q_TOL)
    if bad.any():
        m, i = np.argwhere(bad)[0]
        raise ValueError(
            f"q_ii = {q[m, i]:.3g} for residual {i} (adjustment {m}): that observation is not checked "
            "(no redundancy in its area), so its residual cannot be scaled and a blunder in it cannot be "
            "located. Add points near it."
        )
    return q


# --------------------------------------------------------------------------- residual forms
def scaled_residuals_batch(v, Qvv):
    """Scaled residuals ``v_bar = v / sqrt(q_ii)`` of many adjustments, Molnár (2.4).

    Parameters
    ----------
    v : array_like, shape (m, n) or (n,)
        Residuals ``A x - l`` of m adjustments with unit weights (mm).
    Qvv : array_like, shape (m, n, n) or (n, n)
        Their cofactor matrices (one shared matrix is allowed).

    Returns
    -------
    ndarray, same shape as ``v`` (mm).

    Raises
    ------
    ValueError
        For mismatched shapes, non-finite residuals or ``q_ii`` ~ 0.

    Examples
    --------
    >>> import numpy as np
    >>> scaled_residuals_batch([0.004, -0.002], np.diag([0.25, 0.64])).round(4)
    array([ 0.008 , -0.0025])
    """
    v2, Q, single = _batch_arrays(v, Qvv)
    out = v2 / np.sqrt(_diag_q(Q, v2.shape))
    return out[0] if single else out


def leave_one_out_residuals_batch(v, Qvv):
    """Residuals of each point as if it alone were left out, ``v_minus = v / q_ii``, Molnár (2.6).

    ``v_minus_i = (Q^+)^-1/2 v_bar_i = v_i / q_ii`` for unit weights; by (2.8)
    this is the discrepancy ``A_i x_(i) - l_i`` of point i against the solution
    ``x_(i)`` of the other points.

    Parameters
    ----------
    v : array_like, shape (m, n) or (n,)
        Residuals (mm), unit weights.
    Qvv : array_like, shape (m, n, n) or (n, n)

    Returns
    -------
    ndarray, same shape as ``v`` (mm).

    Examples
    --------
    >>> import numpy as np
    >>> leave_one_out_residuals_batch([0.004, -0.002], np.diag([0.25, 0.64])).round(5)
    array([ 0.016  , -0.00312])
    """
    v2, Q, single = _batch_arrays(v, Qvv)
    out = v2 / _diag_q(Q, v2.shape)
    return out[0] if single else out


# --------------------------------------------------------------------------- indicators
def _check_adjustment(adjustment):
    if not isinstance(adjustment, Adjustment):
        raise ValueError(
            f"expected a numphot.adjust.Adjustment (the result of adjust(A, l)); got {type(adjustment).__name__}."
        )
    if adjustment.r < 1:
        raise ValueError(
            "the adjustment has no redundancy (r = 0): all residuals are zero and no blunder can be indicated. "
            "Add observations."
        )
    if not np.all(adjustment.checkable):
        i = int(np.argmin(adjustment.checkable))
        raise ValueError(
            f"observation {i} has q_ii ~ 0: it is not checked, so the scaled and leave-one-out residuals are "
            "undefined there. Add observations near it or remove it."
        )


def max_abs_v(adjustment: Adjustment) -> int:
    """Index of the largest absolute residual, the indicator of Molnár (2.15).

    Parameters
    ----------
    adjustment : numphot.adjust.Adjustment

    Returns
    -------
    int
        Row of the observation with ``max |v_i|``.

    Examples
    --------
    >>> import numpy as np
    >>> from numphot.adjust import adjust
    >>> t = np.arange(6.0)
    >>> A = np.column_stack([np.ones(6), t])
    >>> l = 2 * t; l[0] += 1.0            # blunder in the end point
    >>> max_abs_v(adjust(A, l)), max_abs_scaled(adjust(A, l))
    (0, 0)
    """
    _check_adjustment(adjustment)
    return int(np.argmax(np.abs(adjustment.v)))


def max_abs_scaled(adjustment: Adjustment) -> int:
    """Index of the largest absolute scaled residual ``|v_bar|``, Molnár (2.13) with (2.4).

    ``v_bar_i = v_i / sqrt(q_ii)`` has the same variance in every point, so all
    points are "equally well checked" and the largest one indicates the worst
    observation (for weighted observations the adjustment's own scaled
    residuals are used).

    Examples
    --------
    >>> import numpy as np
    >>> from numphot.adjust import adjust
    >>> A = np.column_stack([np.ones(5), np.arange(5.0)])
    >>> l = np.array([0.0, 1.0, 2.0, 3.5, 4.0])
    >>> max_abs_scaled(adjust(A, l))
    3
    """
    _check_adjustment(adjustment)
    return int(np.argmax(np.abs(adjustment.scaled_residuals)))


def max_abs_loo(adjustment: Adjustment) -> int:
    """Index of the largest absolute leave-one-out residual ``|v_minus|``, Molnár (2.16) with (2.6).

    Equivalent to solving the adjustment n times without one point each time
    and taking the largest discrepancy of the left-out point.

    Examples
    --------
    >>> import numpy as np
    >>> from numphot.adjust import adjust
    >>> A = np.column_stack([np.ones(5), np.arange(5.0)])
    >>> l = np.array([0.0, 1.0, 2.0, 3.5, 4.0])
    >>> max_abs_loo(adjust(A, l))   # the weakly checked end point, not the blunder in row 3
    4
    """
    _check_adjustment(adjustment)
    return int(np.argmax(np.abs(adjustment.leave_one_out_residuals())))


def indicate(adjustment: Adjustment) -> dict:
    """The observation each indicator of Molnár 2.2.2 points at.

    Returns
    -------
    dict
        ``{"max_abs_scaled": i, "max_abs_loo": j, "max_abs_v": k}`` (row indices).

    Examples
    --------
    >>> import numpy as np
    >>> from numphot.adjust import adjust
    >>> A = np.column_stack([np.ones(5), np.arange(5.0)])
    >>> indicate(adjust(A, np.array([0.0, 1.0, 2.0, 3.5, 4.0])))   # v_minus is misled by the end point
    {'max_abs_scaled': 3, 'max_abs_loo': 4, 'max_abs_v': 3}
    """
    return {
        "max_abs_scaled": max_abs_scaled(adjustment),
        "max_abs_loo": max_abs_loo(adjustment),
        "max_abs_v": max_abs_v(adjustment),
    }


def max_abs_v_batch(v) -> np.ndarray:
    """Index of ``max|v|`` (2.15) in each of m adjustments.

    Parameters
    ----------
    v : array_like, shape (m, n)

    Returns
    -------
    ndarray of int, shape (m,)

    Examples
    --------
    >>> max_abs_v_batch([[0.1, -0.3, 0.2], [0.0, 0.1, -0.2]])
    array([1, 2])
    """
    v2, _, single = _batch_arrays(v)
    out = np.argmax(np.abs(v2), axis=1)
    return out[0] if single else out


def max_abs_scaled_batch(v, Qvv) -> np.ndarray:
    """Index of ``max|v_bar|`` (2.13) in each of m adjustments (unit weights).

    Examples
    --------
    >>> import numpy as np
    >>> max_abs_scaled_batch([[0.10, 0.12]], np.diag([0.25, 0.64]))
    array([0])
    """
    return np.argmax(np.abs(scaled_residuals_batch(v, Qvv)), axis=-1)


def max_abs_loo_batch(v, Qvv) -> np.ndarray:
    """Index of ``max|v_minus|`` (2.16) in each of m adjustments (unit weights).

    Examples
    --------
    >>> import numpy as np
    >>> max_abs_loo_batch([[0.10, 0.12]], np.diag([0.25, 0.64]))
    array([0])
    """
    return np.argmax(np.abs(leave_one_out_residuals_batch(v, Qvv)), axis=-1)


def indicate_batch(v, Qvv) -> dict:
    """The index each indicator points at, for m adjustments at once.

    Returns
    -------
    dict
        indicator name -> ndarray of int, shape (m,).

    Examples
    --------
    >>> import numpy as np
    >>> out = indicate_batch([[0.10, 0.12], [0.0, -0.3]], np.diag([0.25, 0.64]))
    >>> {k: val.tolist() for k, val in out.items()}
    {'max_abs_scaled': [0, 1], 'max_abs_loo': [0, 1], 'max_abs_v': [1, 1]}
    """
    return {
        "max_abs_scaled": max_abs_scaled_batch(v, Qvv),
        "max_abs_loo": max_abs_loo_batch(v, Qvv),
        "max_abs_v": np.atleast_1d(max_abs_v_batch(v)),
    }


def _mistakes(values, true_index, ties):
    """Mistake weight of each row: 0 if ``true_index`` alone holds max|values|.

    ``ties``: 'share' -- a tie of the true point with k others counts k/(k+1)
    (what breaking the tie at random gives on average); 'mistake' -- any tie is
    a mistake; 'first' -- numpy's argmax decides (first maximum wins).
    """
    a = np.abs(values)
    m = a.shape[0]
    rows = np.arange(m)
    if ties == "first":
        return (np.argmax(a, axis=1) != true_index).astype(float)
    amax = a.max(axis=1, keepdims=True)
    top = a >= amax * (1.0 - TIE_RTOL)
    true_top = top[rows, true_index]
    ntop = top.sum(axis=1)
    if ties == "mistake":
        return (~true_top | (ntop > 1)).astype(float)
    return np.where(true_top, (ntop - 1) / ntop, 1.0)


# --------------------------------------------------------------------------- error and trial
@dataclass
class ErrorAndTrial:
    """Result of the "error and trial" search (Molnár 2.2.2).

    Attributes
    ----------
    adjustment : numphot.adjust.Adjustment or relative-orientation result
        The closing, blunder-free solution.
    accepted : ndarray of bool, shape (n,)
        True for the observations in the closing solution.
    excluded : list of int
        Observations finally rejected (in the order they were taken out).
    readmitted : list of int
        Observations taken out during the search but accepted by the last solution.
    steps : list of tuple (int, float)
        Each exclusion: (row, its scaled residual |v_bar| at that moment).
    test_values : dict
        For each observation excluded during the search, ``|f| / sqrt(Q_ff)``
        against the last solution (compared with ``delta``).
    located : bool
        False if the search had to stop with max|v_bar| > delta (redundancy too
        small, or the next exclusion would make the solution singular).
    message : str
        Why the search stopped.
    names : list of str
    """

    adjustment: object
    accepted: np.ndarray
    excluded: list
    readmitted: list
    steps: list
    test_values: dict
    located: bool
    message: str
    names: list = field(default_factory=list)

    @property
    def excluded_names(self):
        """Names of the finally rejected observations."""
        return [self.names[i] for i in self.excluded]


def _names(names, n):
    if names is None:
        return [str(i) for i in range(n)]
    names = [str(s) for s in names]
    if len(names) != n:
        raise ValueError(f"names must name each of the {n} observations; got {len(names)} names.")
    if len(set(names)) != n:
        raise ValueError("names must be unique; a repeated name cannot tell which point to exclude.")
    return names


def _diagonal_weights(P, n):
    if P is None:
        return np.ones(n)
    P = np.asarray(P, dtype=float)
    if P.ndim == 2:
        if P.shape != (n, n) or np.count_nonzero(P - np.diag(np.diag(P))):
            raise ValueError(
                "error_and_trial needs uncorrelated observations: give P as None, a vector of weights or a "
                "diagonal matrix (excluding one of correlated observations changes the weights of the others)."
            )
        P = np.diag(P).copy()
    if P.shape != (n,):
        raise ValueError(f"weights P must have one entry per observation ({n}); got shape {P.shape}.")
    return P


def error_and_trial(A, l, P=None, *, delta, names=None, max_excluded=None) -> ErrorAndTrial:
    """Iterative blunder search of Molnár 2.2.2 with the test (2.13), linear model ``A x = l + v``.

    1. Adjust; if the largest absolute scaled residual ``|v_bar|`` (2.4) exceeds
       ``delta``, exclude that observation and adjust again; repeat.
    2. Check every excluded observation against the last solution: its
       discrepancy ``f = A_i x - l_i`` has the cofactor ``Q_ff = 1/p_i + A_i Qxx A_i^T``
       (2.7); it is taken back if ``|f| / sqrt(Q_ff) <= delta`` -- this is (2.12)
       in the corrected form ``|v^-| <= delta (Q^+)^(-1/2)``.
    3. Adjust once more with all accepted observations.

    Parameters
    ----------
    A : array_like (n, u)
    l : array_like (n,)
    P : None or array_like (n,) or diagonal (n, n)
        Weights (uncorrelated observations only).
    delta : float
        Tolerance for ``|v_bar|`` in the unit of ``l`` (Molnár uses ``3t``, see
        :func:`tolerance_relative_orientation`).
    names : sequence of str, optional
        Observation names for messages.
    max_excluded : int, optional
        At most this many exclusions (default: as long as r >= 2).

    Returns
    -------
    ErrorAndTrial

    Raises
    ------
    ValueError
        For a non-positive delta, bad shapes or weights, or when even the first
        adjustment has no redundancy.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(8.0)
    >>> A = np.column_stack([np.ones(8), t])
    >>> l = 1.0 + 0.5 * t + np.array([0.01, -0.01, 0.0, 0.01, 0.0, -0.01, 0.01, 0.0])
    >>> l[5] += 0.2                        # one blunder
    >>> res = error_and_trial(A, l, delta=0.03)
    >>> res.excluded, res.adjustment.x.round(2)
    ([5], array([1. , 0.5]))
    """
    delta = positive(delta, "delta")
    A = np.asarray(A, dtype=float)
    l = np.asarray(l, dtype=float)
    if A.ndim != 2 or l.ndim != 1 or A.shape[0] != l.shape[0]:
        raise ValueError(f"A must be (n, u) and l (n,) with the same n; got {A.shape} and {l.shape}.")
    n, u = A.shape
    names = _names(names, n)
    p = _diagonal_weights(P, n)
    if n - u < 1:
        raise ValueError(f"{n} observations for {u} unknowns leave no redundancy: nothing can be checked.")
    limit = n - u - 1 if max_excluded is None else int(max_excluded)
    active = np.ones(n, dtype=bool)
    steps = []
    located, message = True, "all scaled residuals within the tolerance"
    adj = adjust(A, l, p)
    while True:
        vb = np.abs(adj.scaled_residuals)
        vb = np.where(np.isnan(vb), -np.inf, vb)
        k = int(np.argmax(vb))
        if vb[k] <= delta:
            break
        rows = np.flatnonzero(active)
        worst = rows[k]
        if len(steps) >= limit or adj.r < 2:
            located = False
            message = (
                f"max|v_bar| = {vb[k]:.4g} > delta at '{names[worst]}', but the redundancy r = {adj.r} "
                f"(after {len(steps)} exclusion(s)) is too small to locate a further blunder."
            )
            break
        trial = active.copy()
        trial[worst] = False
        try:
            new = adjust(A[trial], l[trial], p[trial])
        except ValueError as exc:
            located = False
            message = f"excluding '{names[worst]}' would leave a singular adjustment ({exc})"
            break
        steps.append((int(worst), float(vb[k])))
        active, adj = trial, new
    # re-admission test of everything excluded, against the last solution
    test_values = {}
    readmitted = []
    for i, _ in steps:
        f = A[i] @ adj.x - l[i]
        qff = 1.0 / p[i] + A[i] @ adj.Qxx @ A[i]
        test_values[i] = float(abs(f) / np.sqrt(qff))
        if test_values[i] <= delta:
            readmitted.append(i)
    if readmitted:
        active[readmitted] = True
        adj = adjust(A[active], l[active], p[active])
    excluded = [i for i, _ in steps if i not in readmitted]
    return ErrorAndTrial(adj, active, excluded, readmitted, steps, test_values, located, message, names)


def error_and_trial_relative_orientation(left, right, c, *, delta, names=None, **kwargs) -> ErrorAndTrial:
    """The "error and trial" search on Molnár's nonlinear relative orientation (1.21), 2.2.2 footnote.

    As in program MODEL: orient with all points, exclude the point of largest
    ``|v_bar|`` if it exceeds ``delta``, orient again without it
    (:func:`numphot.stereogram.relative_orientation` re-iterates the nonlinear
    solution), and repeat.  Finally each excluded point is compared with the
    last orientation: its y-parallax discrepancy ``f`` (the residual of (1.21)
    at the final elements) over ``sqrt(1 + A_i Qxx A_i^T)`` (2.7) must not exceed
    ``delta``; points that pass are taken back for a closing orientation.

    Parameters
    ----------
    left, right : array_like (n, 2)
        Image coordinates x, y (mm) of the left and right photograph.
    c : float
        Principal distance (mm).
    delta : float
        Tolerance in mm for ``|v_bar|``; Molnár: ``3t`` (2.2.3.2 c).
    names : sequence of str, optional
    **kwargs
        Passed to :func:`numphot.stereogram.relative_orientation`.

    Returns
    -------
    ErrorAndTrial
        ``adjustment`` is the final relative-orientation result.

    Examples
    --------
    >>> names, left, right = normal_case_pair("C", seed=1, sigma=0.01, blunder=0.08, point="2020")
    >>> res = error_and_trial_relative_orientation(left, right, 152.0, delta=0.03, names=names)
    >>> res.excluded_names
    ['2020']
    """
    delta = positive(delta, "delta")
    st = stereogram
    left = np.asarray(left, dtype=float)
    right = np.asarray(right, dtype=float)
    if left.shape != right.shape or left.ndim != 2 or left.shape[1] != 2:
        raise ValueError(f"left and right must both be (n, 2) arrays of x, y in mm; got {left.shape} and {right.shape}.")
    n = left.shape[0]
    names = _names(names, n)
    active = np.ones(n, dtype=bool)
    steps = []
    located, message = True, "all scaled residuals within the tolerance"

    def orient(mask):
        return st.relative_orientation(left[mask], right[mask], c, **kwargs)

    res = orient(active)
    while True:
        adj = res.adjustment
        vb = np.abs(adj.scaled_residuals)
        vb = np.where(np.isnan(vb), -np.inf, vb)
        k = int(np.argmax(vb))
        if vb[k] <= delta:
            break
        worst = np.flatnonzero(active)[k]
        if adj.r < 2:
            located = False
            message = (
                f"max|v_bar| = {vb[k]:.4g} > delta at '{names[worst]}', but the redundancy r = {adj.r} "
                "is too small to locate a blunder."
            )
            break
        trial = active.copy()
        trial[worst] = False
        try:
            new = orient(trial)
        except ValueError as exc:
            located = False
            message = f"excluding '{names[worst]}' leaves no valid orientation ({exc})"
            break
        steps.append((int(worst), float(vb[k])))
        active, res = trial, new
    test_values, readmitted = {}, []
    if steps:
        out = np.array([i for i, _ in steps])
        a_rows, f = _ro_rows(st, res, left[out], right[out], c)
        qff = 1.0 + np.einsum("ij,jk,ik->i", a_rows, res.adjustment.Qxx, a_rows)
        for i, fi, qi in zip(out, f, qff):
            test_values[int(i)] = float(abs(fi) / np.sqrt(qi))
            if test_values[int(i)] <= delta:
                readmitted.append(int(i))
    if readmitted:
        active[readmitted] = True
        res = orient(active)
    excluded = [i for i, _ in steps if i not in readmitted]
    return ErrorAndTrial(res, active, excluded, readmitted, steps, test_values, located, message, names)


def _ro_rows(st, res, left, right, c):
    """Rows of (1.21) and residuals of extra points at the final elements of ``res``."""
    from numphot.rotation import project

    right_t = project(res.A, right, c)  # (1.1), (1.2) with the final angles
    A_rows, l_rows = st.observation_equations(left, right_t, c)
    x = np.array([0.0, 0.0, 0.0, res.tan_tau, res.tan_nu])
    return A_rows, A_rows @ x - l_rows


# --------------------------------------------------------------------------- Stefanovic
@dataclass
class StefanovicResult:
    """Result of Stefanovic's group strategy (Molnár 2.2.2, (2.17)).

    Attributes
    ----------
    groups : dict
        k -> list of tuples of row indices tested (all combinations).
    Delta : dict
        k -> ndarray, ``Delta = v_k^T (Q_kk^+)^-1 v_k`` per group (mm²); NaN for
        singular groups.
    rest : dict
        k -> ndarray, ``q_bar^2 = v^T P v - Delta``: the square sum of the
        adjustment without the group (mm²).
    tolerance_Delta, tolerance_rest : dict
        k -> tolerances ``sigma^2 chi2_{1-alpha}(k)`` and ``sigma^2 chi2_{1-alpha}(r-k)``.
    singular : dict
        k -> list of groups whose submatrix of Qvv is singular (cannot be
        separated): the correlation matrix of the group has a singular value
        below ``SINGULAR_RTOL`` (for a pair: ``1 - |rho| < 1e-3``).
    blunders : list of tuple
        The groups of smallest size k with Delta above and rest below tolerance
        (empty if none).
    k : int or None
        The size of those groups.
    messages : list of str
        Explanations (singular groups, k > r).
    names : list of str
    """

    groups: dict
    Delta: dict
    rest: dict
    tolerance_Delta: dict
    tolerance_rest: dict
    singular: dict
    blunders: list
    k: int | None
    messages: list
    names: list

    @property
    def blunder_names(self):
        """The located groups as tuples of observation names."""
        return [tuple(self.names[i] for i in g) for g in self.blunders]


def stefanovic(adjustment: Adjustment, sigma, *, k_max=2, alpha=0.05, names=None) -> StefanovicResult:
    """Stefanovic's blunder strategy for k = 1, 2, ... blunders, Molnár (2.17).

    For every group of k observations (all combinations without repetition)
    the part of the square sum that the group carries,
    ``Delta = v_k^T (Q_kk^+)^-1 v_k`` (2.17, unit weights; in general
    ``(Pv)_k^T ((P Qvv P)_kk)^-1 (Pv)_k``), and the square sum of the rest,
    ``q_bar^2 = v^T P v - Delta`` (what the adjustment without the group would
    give), are compared with tolerances from the chi-square distribution with
    the a-priori ``sigma``: ``Delta > sigma^2 chi2_{1-alpha}(k)`` and
    ``q_bar^2 <= sigma^2 chi2_{1-alpha}(r - k)``; ``chi2(f)/f`` is ``F(f, inf)``.
    The blunders are the members of the groups that pass both tests, taken at
    the least group size k for which any group passes: k runs from 1 to
    ``k_max`` and stops there.

    Parameters
    ----------
    adjustment : numphot.adjust.Adjustment
    sigma : float
        A-priori standard error of unit weight (mm).
    k_max : int
        Largest group size (default 2); must not exceed r.
    alpha : float
        Significance level of both tests.
    names : sequence of str, optional

    Returns
    -------
    StefanovicResult

    Raises
    ------
    ValueError
        If ``k_max > r`` (every group larger than r has a singular submatrix of
        Qvv, Molnár 2.1) or k_max < 1.

    Examples
    --------
    >>> import numpy as np
    >>> from numphot.adjust import adjust
    >>> t = np.arange(8.0)
    >>> A = np.column_stack([np.ones(8), t])
    >>> l = 0.5 * t + np.array([0.01, -0.01, 0.0, 0.01, 0.0, -0.01, 0.01, 0.0])
    >>> l[2] += 0.08; l[6] -= 0.08
    >>> res = stefanovic(adjust(A, l), 0.01)
    >>> res.k, res.blunders
    (2, [(2, 6)])
    """
    _check_adjustment(adjustment)
    sigma = positive(sigma, "sigma")
    alpha = _probability(alpha, "alpha")
    k_max = int(k_max)
    r = adjustment.r
    n = adjustment.n
    names = _names(names, n)
    if k_max < 1:
        raise ValueError(f"k_max must be at least 1; got {k_max}.")
    if k_max > r:
        raise ValueError(
            f"Stefanovic's test for k = {k_max} blunders needs k <= r = {r}: every {k_max}x{k_max} submatrix of "
            f"Qvv is singular when k > r (Molnár 2.1), so the group cannot be left out. Use k_max <= {r} or add points."
        )
    Pv = adjustment._Pv
    S = adjustment._PQvvP
    omega = adjustment.vTPv
    out = dict(groups={}, Delta={}, rest={}, tolerance_Delta={}, tolerance_rest={}, singular={})
    messages, blunders, found_k = [], [], None
    for k in range(1, k_max + 1):
        combos = np.array(list(itertools.combinations(range(n), k)), dtype=int)
        blocks = S[combos[:, :, None], combos[:, None, :]]  # (g, k, k)
        vk = Pv[combos]  # (g, k)
        d = np.sqrt(np.einsum("gii->gi", blocks))
        with np.errstate(divide="ignore", invalid="ignore"):
            corr = blocks / (d[:, :, None] * d[:, None, :])
        sv = np.linalg.svd(np.nan_to_num(corr), compute_uv=False)
        sing = (d.min(axis=1) <= np.sqrt(Q_TOL)) | (sv.min(axis=1) <= SINGULAR_RTOL)
        Delta = np.full(len(combos), np.nan)
        ok = ~sing
        if ok.any():
            sol = np.linalg.solve(blocks[ok], vk[ok][..., None])[..., 0]
            Delta[ok] = np.einsum("gi,gi->g", vk[ok], sol)
        rest = omega - Delta
        tD = sigma**2 * stats.chi2.ppf(1 - alpha, k)
        tR = sigma**2 * stats.chi2.ppf(1 - alpha, r - k) if r > k else 0.0
        groups = [tuple(int(i) for i in g) for g in combos]
        out["groups"][k] = groups
        out["Delta"][k] = Delta
        out["rest"][k] = rest
        out["tolerance_Delta"][k] = tD
        out["tolerance_rest"][k] = tR
        out["singular"][k] = [groups[i] for i in np.flatnonzero(sing)]
        for g in out["singular"][k]:
            messages.append(
                f"group {', '.join(names[i] for i in g)}: its submatrix of Qvv is singular, the residuals are "
                "functionally dependent; a blunder in one of them cannot be told from one in the other."
            )
        with np.errstate(invalid="ignore"):
            hit = ok & (Delta > tD) & (rest <= tR * (1 + 1e-12) + 1e-300)
        if hit.any():
            blunders = [groups[i] for i in np.flatnonzero(hit)]
            found_k = k
            break
    return StefanovicResult(blunders=blunders, k=found_k, messages=messages, names=names, **out)


# --------------------------------------------------------------------------- Baarda, F test
def baarda_delta0(alpha=0.001, beta=0.80):
    """Critical value and non-centrality of Baarda's w-test (data snooping).

    The two-sided test of a standard-normal ``w`` at significance ``alpha``
    rejects beyond ``k = z_{1-alpha/2}``; a blunder is found with probability
    ``beta`` (the power, Baarda's beta_0) when ``E[w] = delta0 = k + z_beta``.

    Parameters
    ----------
    alpha : float
        Significance level (probability of a false alarm per observation).
    beta : float
        Power (probability that a blunder of the minimal detectable size is found).

    Returns
    -------
    (float, float)
        ``(k, delta0)``.

    Examples
    --------
    >>> k, d0 = baarda_delta0(0.001, 0.80)
    >>> round(k, 2), round(d0, 2)
    (3.29, 4.13)
    """
    alpha = _probability(alpha, "alpha")
    beta = _probability(beta, "beta")
    k = float(stats.norm.ppf(1 - alpha / 2))
    return k, float(k + stats.norm.ppf(beta))


@dataclass
class WTest:
    """Result of :func:`w_test`.

    Attributes
    ----------
    w : ndarray (n,)
        Normalized residuals ``w_i = v_i / (sigma sqrt(q_ii))`` (unit weights).
    critical : float
        ``z_{1-alpha/2}``.
    delta0 : float
        Non-centrality for the chosen power.
    rejected : ndarray of bool
        ``|w_i| > critical``.
    indicated : int or None
        Row with the largest ``|w|`` if it is rejected, else None.
    mdb : ndarray (n,)
        Minimal detectable blunder ``delta0 sigma / sqrt(q_ii)`` per observation (mm).
    """

    w: np.ndarray
    critical: float
    delta0: float
    rejected: np.ndarray
    indicated: int | None
    mdb: np.ndarray


def w_test(adjustment: Adjustment, sigma, *, alpha=0.001, beta=0.80) -> WTest:
    """Baarda's data snooping: the w-test of every observation with a-priori ``sigma``.

    ``w_i = v_bar_i / sigma`` -- the scaled residual (2.4) in units of the
    a-priori standard error -- is standard normal without blunders; so the w-test
    is (2.13) with ``delta = k sigma``.  The minimal detectable blunder
    ``nabla_i = delta0 sigma / sqrt(q_ii)`` is (2.14) with Baarda's ``delta0``
    instead of 3.

    Parameters
    ----------
    adjustment : numphot.adjust.Adjustment
    sigma : float
        A-priori standard error of unit weight (mm).
    alpha, beta : float
        Significance level and power (see :func:`baarda_delta0`).

    Returns
    -------
    WTest

    Examples
    --------
    >>> import numpy as np
    >>> from numphot.adjust import adjust
    >>> t = np.arange(8.0)
    >>> A = np.column_stack([np.ones(8), t])
    >>> l = 0.5 * t + np.array([0.01, -0.01, 0.0, 0.01, 0.0, -0.01, 0.01, 0.0])
    >>> l[3] += 0.08
    >>> res = w_test(adjust(A, l), 0.01)
    >>> res.indicated, round(res.critical, 2), res.mdb.round(3)[:2]
    (3, 3.29, array([0.054, 0.048]))
    """
    _check_adjustment(adjustment)
    sigma = positive(sigma, "sigma")
    k, d0 = baarda_delta0(alpha, beta)
    w = adjustment.normalized_residuals(sigma)
    rejected = np.abs(w) > k
    i = int(np.argmax(np.abs(w)))
    mdb = adjustment.minimal_detectable_blunder(sigma, k=d0)
    return WTest(w, k, d0, rejected, i if rejected[i] else None, mdb)


def minimal_detectable_blunder(Qvv, sigma, *, alpha=None, beta=None, k=3.0):
    """Minimal detectable blunder of each observation from ``Qvv`` alone (unit weights).

    ``nabla_i = k sigma / sqrt(q_ii)``: Molnár (2.14) with ``k = 3``, or
    Baarda's with ``k = delta0(alpha, beta)`` when ``alpha`` and ``beta`` are
    given.  Works for one ``Qvv`` (n, n) or a stack (m, n, n) -- it needs no
    observations, so networks can be compared while planning.

    Parameters
    ----------
    Qvv : array_like (n, n) or (m, n, n)
    sigma : float
        A-priori standard error (mm).
    alpha, beta : float, optional
        If both given, ``k = baarda_delta0(alpha, beta)[1]``.
    k : float
        Multiplier when alpha, beta are not given (Molnár: 3).

    Returns
    -------
    ndarray (n,) or (m, n), mm; ``inf`` where ``q_ii`` ~ 0.

    Examples
    --------
    >>> import numpy as np
    >>> minimal_detectable_blunder(np.diag([0.25, 0.64]), 0.01).round(4)
    array([0.06  , 0.0375])
    >>> minimal_detectable_blunder(np.diag([0.25]), 0.01, alpha=0.001, beta=0.8).round(4)
    array([0.0826])
    """
    sigma = positive(sigma, "sigma")
    if (alpha is None) != (beta is None):
        raise ValueError("give both alpha and beta for Baarda's delta0, or neither for k * sigma / sqrt(q_ii).")
    if alpha is not None:
        k = baarda_delta0(alpha, beta)[1]
    k = positive(k, "k")
    Q = np.asarray(Qvv, dtype=float)
    if Q.ndim not in (2, 3) or Q.shape[-1] != Q.shape[-2]:
        raise ValueError(f"Qvv must be a square matrix (n, n) or a stack (m, n, n); got shape {Q.shape}.")
    q = np.diagonal(Q, axis1=-2, axis2=-1)
    out = np.full(q.shape, np.inf)
    ok = q > Q_TOL
    out[ok] = k * sigma / np.sqrt(q[ok])
    return out


@dataclass
class FTest:
    """Result of :func:`f_test_sigma0`: ``ratio = sigma0**2 / sigma**2`` against ``F_{alpha, r, inf}``."""

    ratio: np.ndarray | float
    critical: float
    rejected: np.ndarray | bool
    r: int
    alpha: float

    def __str__(self):
        rel = ">" if np.all(self.rejected) else "<"
        return (
            f"sigma0²/sigma² {rel} F_{{{self.alpha:g}, {self.r}, inf}} "
            f"({np.round(self.ratio, 1)} {rel} {self.critical:.1f})"
        )


def f_test_sigma0(sigma0, sigma, r, *, alpha=0.05) -> FTest:
    """Global test of the reference variance, as printed under Molnár's tables 2.2-2.5.

    ``sigma0**2 / sigma**2`` is F-distributed with (r, inf) degrees of freedom
    (``chi2(r) / r``) when the a-priori ``sigma`` is right and there is no
    blunder; the test rejects when it exceeds ``F_{1-alpha}(r, inf)``.

    Parameters
    ----------
    sigma0 : float or array_like
        A-posteriori standard error(s) of unit weight (mm).
    sigma : float
        A-priori standard error (mm).
    r : int
        Redundancy (>= 1).
    alpha : float
        Significance level (0.05 in the paper).

    Returns
    -------
    FTest

    Examples
    --------
    >>> res = f_test_sigma0(0.015, 0.01, 12)       # Table 2.4
    >>> round(res.ratio, 2), round(res.critical, 2), bool(res.rejected)
    (2.25, 1.75, True)
    >>> round(f_test_sigma0(0.010, 0.01, 3).critical, 1)   # F_{.05,3,inf} of Table 2.2
    2.6
    """
    sigma = positive(sigma, "sigma")
    alpha = _probability(alpha, "alpha")
    r = int(r)
    if r < 1:
        raise ValueError(f"the F test needs redundancy r >= 1; got r = {r}.")
    s0 = np.asarray(sigma0, dtype=float)
    if not np.all(np.isfinite(s0)) or np.any(s0 < 0):
        raise ValueError("sigma0 must be finite and non-negative.")
    ratio = s0**2 / sigma**2
    crit = float(stats.chi2.ppf(1 - alpha, r) / r)
    rej = ratio > crit
    if s0.ndim == 0:
        return FTest(float(ratio), crit, bool(rej), r, alpha)
    return FTest(ratio, crit, rej, r, alpha)


# --------------------------------------------------------------------------- tolerances 2.2.3.2
def tolerance_relative_orientation(t):
    """Tolerance ``delta = 3t`` for ``|v_bar|`` (2.13) in relative orientation, Molnár 2.2.3.2 c.

    Parameters
    ----------
    t : float
        Standard accuracy of measuring y-parallaxes (mm); in practice 0.010-0.015.

    Returns
    -------
    float (mm)

    Examples
    --------
    >>> round(tolerance_relative_orientation(0.010), 3)
    0.03
    """
    return 3.0 * positive(t, "t")


def mu_xy(t, M):
    """Final tolerance for Y model-coordinate discrepancies in pass points, Molnár 2.2.3.2 (2.18).

    ``mu_XY = 3 t (1 + (M - 3000) / 15000)`` in the scale of the photograph,
    where ``M`` is the photo-scale denominator; ``M < 3000`` is taken as 3000.

    Parameters
    ----------
    t : float
        Standard accuracy of y-parallax measurement (mm).
    M : float or array_like
        Photo-scale denominator (e.g. 10000 for 1:10 000).

    Returns
    -------
    float or ndarray (mm, photo scale)

    Examples
    --------
    >>> round(mu_xy(0.01, 18000), 4), round(mu_xy(0.01, 1000), 4)
    (0.06, 0.03)
    """
    t = positive(t, "t")
    M = np.asarray(M, dtype=float)
    if not np.all(np.isfinite(M)) or np.any(M <= 0):
        raise ValueError(f"the photo-scale denominator M must be positive and finite; got {M!r}.")
    out = 3.0 * t * (1.0 + (np.maximum(M, 3000.0) - 3000.0) / 15000.0)
    return float(out) if out.ndim == 0 else out


def mu_z(t, c, p):
    """Final tolerance for Z model-coordinate discrepancies, Molnár 2.2.3.2 (2.19): ``5 (c/p) t``.

    Parameters
    ----------
    t : float
        Standard accuracy of y-parallax measurement (mm).
    c : float
        Principal distance (mm).
    p : float
        Typical horizontal parallax, i.e. the photo base (mm).

    Returns
    -------
    float (mm, photo scale)

    Examples
    --------
    >>> round(mu_z(0.01, 152.0, 90.0), 4)
    0.0844
    """
    return 5.0 * positive(c, "c") / positive(p, "p") * positive(t, "t")


# --------------------------------------------------------------------------- layouts and simulation


@lru_cache(maxsize=None)
def _layout(name, b=90.0, d=90.0):
    names, xy = layouts_module.molnar(name, b=b, d=d)
    return tuple(str(s) for s in names), np.asarray(xy, dtype=float)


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
    if float(sigma) < 0 or not np.isfinite(sigma):
        raise ValueError(f"sigma must be a non-negative finite number; got {sigma!r}.")
    rng = np.random.default_rng(seed)
    right = xy - np.array([b, 0.0])
    right[:, 1] += rng.normal(0.0, 1.0, len(names)) * sigma
    if point is not None:
        j = _point_index(names, point, layout)
        if not noise_on_blunder:
            right[j, 1] = xy[j, 1]
        right[j, 1] += float(blunder)
    return names, xy.copy(), right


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
    res = stereogram.relative_orientation_batch(left, right, c)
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
        'nonlinear': :func:`numphot.stereogram.relative_orientation_batch`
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
    if ties not in ("share", "mistake", "first"):
        raise ValueError(f"ties must be 'share', 'mistake' or 'first'; got {ties!r}.")
    sigma = positive(sigma, "sigma")
    trials = int(trials)
    if trials < 1:
        raise ValueError(f"trials must be a positive integer; got {trials}.")
    bl = np.atleast_1d(np.asarray(blunders, dtype=float))
    if bl.ndim != 1 or bl.size == 0 or not np.all(np.isfinite(bl)):
        raise ValueError("blunders must be a non-empty sequence of finite sizes (in units of sigma).")
    if layout not in _LAYOUT_ORDER:
        raise ValueError(f"unknown layout {layout!r}; choose one of {', '.join(_LAYOUT_ORDER)}.")
    names, xy = _layout(layout, b, d)
    n = len(names)
    c = C_MM
    Q_lin = layout_qvv(layout, b=b, d=d)[1]
    r = n - 5
    if r < 1:
        raise ValueError(f"layout {layout!r} has {n} points: relative orientation needs at least 6 to check any.")
    rng = np.random.default_rng([int(seed), _LAYOUT_ORDER.index(layout)])
    f_crit = stats.chi2.ppf(1 - alpha, r) / r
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
    Q = np.asarray(Qvv, dtype=float)
    if Q.ndim != 2 or Q.shape[0] != Q.shape[1]:
        raise ValueError(f"Qvv must be a square (n, n) matrix; got shape {Q.shape}.")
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
    for lay in layouts:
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
    for lay, rates in table.items():
        pt = printed[lay]
        n = pt["n"]
        out[lay] = {}
        for k in INDICATORS:
            p = np.clip(np.asarray(rates[k], dtype=float), 0.0, 1.0)
            cnt = np.asarray(pt[k])
            lo = stats.binom.cdf(cnt, n, p)
            hi = stats.binom.sf(cnt - 1, n, p)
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
    for lay, rates in table.items():
        n = int(trials) * len(_layout(lay)[0])
        out[lay] = {k: wilson_interval(np.asarray(r) * n, n, confidence) for k, r in rates.items()}
    return out


def table_2_6_html(table, *, trials, blunders=(3, 4, 5, 6, 7, 8, 9, 10), printed=None, confidence=0.95):
    """Table 2.6 as HTML: re-run rates with Wilson intervals next to the printed counts.

    Each cell: ``re-run % [low-high]`` and, if given, ``(printed count, %)``.

    Examples
    --------
    >>> t = table_2_6(layouts=("B",), blunders=(10,), trials=2)
    >>> "<table" in table_2_6_html(t, trials=2, blunders=(10,))
    True
    """
    ci = table_2_6_intervals(table, trials=trials, confidence=confidence)
    head = "<tr><th>layout</th><th>n</th><th>blunder</th>" + "".join(
        f"<th>{html.escape(INDICATOR_LABELS[k])}</th>" for k in INDICATORS) + "</tr>"
    rows = []
    for lay, rates in table.items():
        n = len(_layout(lay)[0])
        for ib, size in enumerate(blunders):
            cells = []
            for k in INDICATORS:
                txt = f"{100 * rates[k][ib]:.1f}% [{100 * ci[lay][k][0][ib]:.1f}–{100 * ci[lay][k][1][ib]:.1f}]"
                if printed is not None and lay in printed:
                    pb = list(printed[lay]["blunders"])
                    if float(size) in pb:
                        cnt = printed[lay][k][pb.index(float(size))]
                        txt += f" <i>({cnt}, {int(100 * cnt / printed[lay]['n'])}%)</i>"
                cells.append(f"<td>{txt}</td>")
            first = f"<td>{lay}</td><td>{n}</td>" if ib == 0 else "<td></td><td></td>"
            rows.append(f"<tr>{first}<td>{size:g}σ</td>{''.join(cells)}</tr>")
    note = (f"<p>{trials} trials per point: {trials}·n orientations per cell; brackets: "
            f"{100 * confidence:g}% Wilson interval; italics: printed (count of n, %).</p>")
    return f"<table style='font-size:85%'>{head}{''.join(rows)}</table>{note}"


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
    for lay in layouts:
        names, Q = layout_qvv(lay)
        out[lay] = {
            "names": names,
            "mdb_3sigma": minimal_detectable_blunder(Q, sigma, k=3.0),
            "mdb_baarda": minimal_detectable_blunder(Q, sigma, alpha=alpha, beta=beta),
        }
    return out


def plot_mdb(mdb, *, ax=None):
    """Bar chart of the minimal detectable blunders of :func:`minimal_detectable_blunders_by_layout`.

    Parameters
    ----------
    mdb : dict
        Result of :func:`minimal_detectable_blunders_by_layout`.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> fig = plot_mdb(minimal_detectable_blunders_by_layout(("C", "E")))
    >>> len(fig.axes[0].patches)
    36
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.2))
    x0 = 0
    ticks, labels = [], []
    for lay, m in mdb.items():
        n = len(m["names"])
        x = x0 + np.arange(n)
        ax.bar(x, m["mdb_baarda"], color="C1", label="Baarda δ0 σ/√q" if x0 == 0 else None)
        ax.bar(x, m["mdb_3sigma"], color="C0", label="(2.14): 3σ/√q" if x0 == 0 else None)
        ticks.append(x0 + (n - 1) / 2)
        labels.append(f'"{lay}"')
        x0 += n + 2
    ax.set_xticks(ticks, labels)
    ax.set_ylabel("minimal detectable blunder (mm)")
    ax.legend(fontsize=8)
    return ax.figure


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
    k = np.asarray(successes, dtype=float)
    n = np.asarray(n, dtype=float)
    if np.any(n <= 0) or np.any(k < 0) or np.any(k > n) or not np.all(np.isfinite(k)):
        raise ValueError("wilson_interval needs 0 <= successes <= n and n > 0.")
    z = stats.norm.ppf(0.5 + _probability(confidence, "confidence") / 2)
    p = k / n
    den = 1 + z**2 / n
    mid = (p + z**2 / (2 * n)) / den
    half = z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / den
    return np.clip(mid - half, 0.0, 1.0), np.clip(mid + half, 0.0, 1.0)


_DATA = Path(__file__).with_name("data") / "molnar_table_2_6.csv"


def printed_table_2_6():
    """Molnár's printed Table 2.6: mistakes of the three indicators in 1 round per point.

    Read from ``numphot/data/molnar_table_2_6.csv`` (counts as printed; the
    printed percentages are these over n, truncated).

    Returns
    -------
    dict
        ``{layout: {"n": n, "sqrt_q_min": float, "blunders": ndarray,
        "max_abs_scaled": counts, "max_abs_loo": counts, "max_abs_v": counts}}``.

    Examples
    --------
    >>> t = printed_table_2_6()
    >>> t["E"]["n"], t["E"]["max_abs_scaled"].tolist()
    (8, [6, 4, 2, 1, 1, 0, 0, 0])
    """
    out = {}
    with open(_DATA, newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            lay = row["layout"]
            t = out.setdefault(lay, {"n": int(row["n"]), "sqrt_q_min": float(row["sqrt_q_min"]), "blunders": []})
            t["blunders"].append(float(row["blunder_sigma"]))
            for k in INDICATORS:
                t.setdefault(k, []).append(int(row[k]))
    for t in out.values():
        t["blunders"] = np.array(t["blunders"])
        for k in INDICATORS:
            t[k] = np.array(t[k])
    return out


# --------------------------------------------------------------------------- tables 2.2-2.5, 2.7, 2.8
#: The printed example tables of Molnár 2.2.3.1.2-3 (columns N, v, sqrt(q_ii), v_bar; mm).
#: Table 2.3 names no layout: its sqrt(q_ii) are those of von Gruber's six points, "F1"
#: without its centre point 1031.
PRINTED_TABLES = {
    "2.2": dict(layout="E", point="2010", blunder=0.05,
                names=("1010", "1030", "1050", "1011", "1051", "2010", "2030", "2050"),
                v=(.004, .004, .001, -.013, -.005, .008, -.004, .005),
                sqrt_q=(.49, .56, .50, .82, .82, .50, .59, .51),
                v_bar=(.009, .007, .001, -.016, -.006, .017, -.007, .009),
                sigma0=.010, f_ratio=1.0, f_critical=2.6),
    "2.3": dict(layout="F1", drop=("1031",), point="1010", blunder=0.05,
                names=("1010", "1030", "1050", "2010", "2030", "2050"),
                v=(.004, -.007, .004, -.004, .008, -.004),
                sqrt_q=(.28, .56, .28, .28, .56, .28),
                v_bar=(.013, -.013, .013, -.013, .013, -.013),
                sigma0=.013, f_ratio=1.7, f_critical=3.8),
    "2.4": dict(layout="B", point="1010", blunder=0.05,
                names=("1010", "1020", "1030", "1040", "1050", "1011", "1021", "1031", "1041", "1051",
                       "2010", "2020", "2030", "2040", "2050"),
                v=(.027, -.022, .002, .005, -.003, -.025, -.003, .001, .014, -.002, .003, .013, .003, -.006, -.004),
                sqrt_q=(.619, .831, .848, .849, .631, .842, .948, .924, .942, .841, .643, .876, .834, .857, .647),
                v_bar=(.043, -.026, .003, .005, -.005, -.030, -.004, .001, .015, -.002, .005, .015, .003, -.007, -.006),
                sigma0=.015, f_ratio=2.3, f_critical=1.8),
    "2.5": dict(layout="E", point="1051", blunder=0.05,
                names=("1010", "1030", "1050", "1011", "1051", "2010", "2030", "2050"),
                v=(-.001, -.006, -.012, .008, .031, -.007, .006, -.019),
                sqrt_q=(.494, .561, .498, .816, .817, .500, .591, .511),
                v_bar=(-.002, -.011, -.025, .010, .038, -.014, .010, -.037),
                sigma0=.023, f_ratio=5.3, f_critical=2.6),
    "2.7": dict(layout="C", point="1010", blunder=0.10,
                names=("1010", "1020", "1030", "1040", "1050", "2010", "2020", "2030", "2040", "2050"),
                v=(.029, -.041, -.000, .009, .003, -.016, .007, .015, .015, -.021),
                sqrt_q=(.481, .793, .807, .816, .504, .523, .850, .784, .825, .526),
                v_bar=(.061, -.051, -.000, .012, .006, -.030, .008, .019, .018, -.040),
                sigma0=None, f_ratio=None, f_critical=None),
    "2.8": dict(layout="D", point="2030", blunder=0.040,
                names=("1010", "1020", "1030", "1040", "1050", "2010", "2020", "2030", "2040", "2050"),
                v=(.007, .000, -.014, .008, -.002, -.010, .003, .014, .005, -.014),
                sqrt_q=(.723, .723, .615, .725, .725, .725, .725, .647, .727, .727),
                v_bar=(.009, .000, -.023, .011, -.002, -.014, .004, .022, .007, -.019),
                sigma0=None, f_ratio=None, f_critical=None),
}


@dataclass
class BlunderTable:
    """One relative orientation with one blunder, laid out like Molnár's tables 2.2-2.5, 2.7, 2.8.

    Attributes
    ----------
    layout, point : str
        Layout and distorted point.
    blunder : float
        Blunder in mm.
    names : tuple of str
    v, sqrt_q, v_bar, v_minus : ndarray (n,)
        Residuals (mm), ``sqrt(q_ii)``, scaled (2.4) and leave-one-out (2.6) residuals (mm).
    sigma, sigma0 : float
        A-priori and a-posteriori standard error (mm).
    f_test : FTest
    indicated : dict
        indicator -> name of the point it points at.
    adjustment : numphot.adjust.Adjustment
        The (last linearization of the) orientation, for further tests
        (:func:`w_test`, :func:`stefanovic`).
    """

    layout: str
    point: str
    blunder: float
    names: tuple
    v: np.ndarray
    sqrt_q: np.ndarray
    v_bar: np.ndarray
    v_minus: np.ndarray
    sigma: float
    sigma0: float
    f_test: FTest
    indicated: dict
    adjustment: Adjustment | None = None

    @property
    def rows(self):
        """List of dict rows: N, v, sqrt_q, v_bar, v_minus, distorted, marks (indicators pointing here)."""
        out = []
        for i, nm in enumerate(self.names):
            out.append(
                dict(N=nm, v=float(self.v[i]), sqrt_q=float(self.sqrt_q[i]), v_bar=float(self.v_bar[i]),
                     v_minus=float(self.v_minus[i]), distorted=nm == self.point,
                     marks=[k for k in INDICATORS if self.indicated[k] == nm])
            )
        return out

    def html(self):
        """An HTML table with the ``xxx`` and ``<-- max abs`` markers of the paper."""
        head = "<tr><th></th><th>N</th><th>v</th><th>√q<sub>ii</sub></th><th>v̄</th><th>v⁻</th><th></th></tr>"
        body = []
        for row in self.rows:
            cells = []
            for key in ("v", "v_bar", "v_minus"):
                mark = {"v": "max_abs_v", "v_bar": "max_abs_scaled", "v_minus": "max_abs_loo"}[key]
                val = f"{row[key]:.3f}"
                cells.append(f"<b>{val}</b>" if mark in row["marks"] else val)
            note = "&lt;-- max abs " + ", ".join(INDICATOR_LABELS[k].split()[0] for k in row["marks"]) if row["marks"] else ""
            body.append(
                f"<tr><td>{'xxx' if row['distorted'] else ''}</td><td>{row['N']}</td><td>{cells[0]}</td>"
                f"<td>{row['sqrt_q']:.3f}</td><td>{cells[1]}</td><td>{cells[2]}</td><td>{note}</td></tr>"
            )
        foot = (
            f"<p>σ<sub>0</sub> = ±{self.sigma0:.3f} mm; {html.escape(str(self.f_test))}: "
            f"{'rejected' if self.f_test.rejected else 'not rejected'}</p>"
        )
        return (
            f"<p>Layout \"{self.layout}\": right side y of point {self.point} distorted by {self.blunder:.3f} mm</p>"
            f"<table style='font-family:monospace'>{head}{''.join(body)}</table>{foot}"
        )


def _orientation_adjustment(left, right, c):
    """Molnár's iterated relative orientation of one pair: the Adjustment of its last iteration."""
    return stereogram.relative_orientation(left, right, c).adjustment


def blunder_table(layout, point, blunder, *, sigma=0.01, seed=0, unit="mm", drop=(), model="nonlinear",
                  noise_on_blunder=True, alpha=0.05, b=90.0, d=90.0) -> BlunderTable:
    """Orient one simulated pair with one blunder and tabulate v, sqrt(q_ii), v_bar, v_minus (tables 2.2-2.8).

    Parameters
    ----------
    layout : str
        Point distribution.
    point : str
        Point whose right-image y'' is distorted.
    blunder : float
        Size of the blunder, in mm or in sigma (see ``unit``).
    sigma : float
        Standard error of the y'' errors (mm).
    seed : int
        Noise seed.
    unit : {'mm', 'sigma'}
    drop : sequence of str
        Points of the layout to leave out (Table 2.3 uses "E" without 1011, 1051).
    model : {'nonlinear', 'linear'}
        'nonlinear': :func:`numphot.stereogram.relative_orientation`;
        'linear': one step of (1.21) from the true normal case.
    noise_on_blunder : bool
        Whether the distorted point also gets a normal error (tables 2.2-2.5: yes).
    alpha : float
        Level of the F test of sigma0.
    b, d : float

    Returns
    -------
    BlunderTable

    Examples
    --------
    >>> t = blunder_table("E", "2010", 8, unit="sigma", seed=0, model="linear")
    >>> t.sqrt_q.round(2)[:3], round(t.blunder, 3)
    (array([0.49, 0.56, 0.5 ]), 0.08)
    >>> t.indicated        # max|v| is drawn to 1011, whose q_ij with 2010 exceeds q_jj
    {'max_abs_scaled': '2010', 'max_abs_loo': '2010', 'max_abs_v': '1011'}
    """
    if unit not in ("mm", "sigma"):
        raise ValueError(f"unit must be 'mm' or 'sigma'; got {unit!r}.")
    if model not in ("nonlinear", "linear"):
        raise ValueError(f"model must be 'nonlinear' or 'linear'; got {model!r}.")
    sigma = positive(sigma, "sigma")
    try:
        blunder = float(blunder)
    except (TypeError, ValueError):
        raise ValueError(f"the blunder must be a number; got {blunder!r}.") from None
    if not np.isfinite(blunder):
        raise ValueError(f"the blunder must be finite; got {blunder!r}.")
    blunder_mm = blunder * sigma if unit == "sigma" else blunder
    if layout not in _LAYOUT_ORDER:
        raise ValueError(f"unknown layout {layout!r}; choose one of {', '.join(_LAYOUT_ORDER)}.")
    names, left, right = normal_case_pair(layout, sigma=sigma, seed=seed, point=point, blunder=blunder_mm,
                                          noise_on_blunder=noise_on_blunder, b=b, d=d)
    keep = np.array([nm not in drop for nm in names])
    for nm in drop:
        _point_index(names, nm, layout)
    if str(point) in drop:
        raise ValueError(f"point '{point}' is distorted but also dropped; choose another point.")
    names = tuple(nm for nm in names if nm not in drop)
    left, right = left[keep], right[keep]
    c = C_MM
    if model == "nonlinear":
        adj = _orientation_adjustment(left, right, c)
    else:
        A, l = stereogram.observation_equations(left, right, c)  # (1.21) at omega = phi = kappa = 0
        adj = adjust(A, l)
    _check_adjustment(adj)
    q = np.diag(adj.Qvv)
    idx = indicate(adj)
    ft = f_test_sigma0(adj.sigma0, sigma, adj.r, alpha=alpha)
    return BlunderTable(layout, str(point), blunder_mm, names, adj.v.copy(), np.sqrt(q), adj.scaled_residuals.copy(),
                        adj.leave_one_out_residuals(), sigma, adj.sigma0, ft,
                        {k: names[i] for k, i in idx.items()}, adj)


def printed_table(table_id, *, seed=0, model="nonlinear"):
    """Re-create one of Molnár's tables 2.2-2.5, 2.7, 2.8 with new random errors.

    The layout, distorted point and blunder are those of the paper (see
    :data:`PRINTED_TABLES`), ``sigma = 0.01`` mm, every y'' with a normal error.

    Parameters
    ----------
    table_id : {'2.2', '2.3', '2.4', '2.5', '2.7', '2.8'}
    seed : int
    model : {'nonlinear', 'linear'}

    Returns
    -------
    BlunderTable

    Examples
    --------
    >>> t = printed_table("2.7", seed=1)
    >>> t.layout, t.point, t.blunder, len(t.names)
    ('C', '1010', 0.1, 10)
    """
    if table_id not in PRINTED_TABLES:
        raise ValueError(f"unknown table {table_id!r}; choose one of {', '.join(PRINTED_TABLES)}.")
    p = PRINTED_TABLES[table_id]
    return blunder_table(p["layout"], p["point"], p["blunder"], sigma=0.01, seed=seed,
                         drop=p.get("drop", ()), model=model)


def comparison_html(table_id, *, seed=0):
    """Our re-run of a printed table next to the printed columns (HTML).

    Columns: N, printed v, our v, printed sqrt(q_ii), ours, printed v_bar, ours,
    and where each indicator points (``<`` for max|v_bar|).

    Examples
    --------
    >>> "printed" in comparison_html("2.2")
    True
    """
    p = PRINTED_TABLES[table_id]
    t = printed_table(table_id, seed=seed)
    printed_max = p["names"][int(np.argmax(np.abs(p["v_bar"])))]
    rows = []
    for i, nm in enumerate(t.names):
        mark_p = "&lt;--" if nm == printed_max else ""
        mark_o = "&lt;--" if nm == t.indicated["max_abs_scaled"] else ""
        rows.append(
            f"<tr><td>{'xxx' if nm == t.point else ''}</td><td>{nm}</td>"
            f"<td>{p['v'][i]:.3f}</td><td>{t.v[i]:.3f}</td>"
            f"<td>{p['sqrt_q'][i]:.3f}</td><td>{t.sqrt_q[i]:.3f}</td>"
            f"<td>{p['v_bar'][i]:.3f} {mark_p}</td><td>{t.v_bar[i]:.3f} {mark_o}</td></tr>"
        )
    head = ("<tr><th></th><th>N</th><th>v printed</th><th>v ours</th><th>√q printed</th><th>√q ours</th>"
            "<th>v̄ printed</th><th>v̄ ours</th></tr>")
    foot = f"<p>ours: σ<sub>0</sub> = ±{t.sigma0:.3f} mm, {html.escape(str(t.f_test))}"
    if p["sigma0"] is not None:
        foot += f"; printed: σ<sub>0</sub> = ±{p['sigma0']:.3f} mm ({p['f_ratio']} vs {p['f_critical']})"
    return (f"<p><b>Table {table_id}</b>: layout \"{t.layout}\", y'' of {t.point} + {t.blunder:.3f} mm "
            f"(seed {seed})</p><table style='font-family:monospace'>{head}{''.join(rows)}</table>{foot}</p>")


def indication_frequencies(table_id, *, trials=1000, seed=0, ties="share"):
    """How often each point is indicated when a printed table's experiment is repeated.

    The experiment of :func:`printed_table` (layout, point, blunder of the
    paper; sigma = 0.01 mm on every y'') is repeated ``trials`` times with the
    batched nonlinear orientation.

    Parameters
    ----------
    table_id : str
    trials : int
    seed : int
    ties : {'share', 'mistake', 'first'}
        A tie among k points gives each 1/k (share), or goes to numpy's argmax.

    Returns
    -------
    dict
        indicator -> {point name: fraction of the trials}.

    Examples
    --------
    >>> f = indication_frequencies("2.4", trials=200)
    >>> max(f["max_abs_scaled"], key=f["max_abs_scaled"].get)
    '1010'
    """
    if table_id not in PRINTED_TABLES:
        raise ValueError(f"unknown table {table_id!r}; choose one of {', '.join(PRINTED_TABLES)}.")
    p = PRINTED_TABLES[table_id]
    trials = int(trials)
    if trials < 1:
        raise ValueError(f"trials must be a positive integer; got {trials}.")
    names, xy = _layout(p["layout"])
    keep = np.array([nm not in p.get("drop", ()) for nm in names])
    names = tuple(nm for nm, k in zip(names, keep) if k)
    xy = xy[keep]
    n = len(names)
    j = names.index(p["point"])
    rng = np.random.default_rng(seed)
    left = np.broadcast_to(xy, (trials, n, 2))
    right = (left - np.array([90.0, 0.0])).copy()
    right[..., 1] += rng.normal(0.0, 0.01, (trials, n))
    right[:, j, 1] += p["blunder"]
    res = stereogram.relative_orientation_batch(left, right, C_MM)
    q = np.diagonal(res.Qvv, axis1=1, axis2=2)
    values = {"max_abs_scaled": res.v / np.sqrt(q), "max_abs_loo": res.v / q, "max_abs_v": res.v}
    out = {}
    for k in INDICATORS:
        a = np.abs(values[k])
        if ties == "first":
            w = np.eye(n)[np.argmax(a, axis=1)]
        else:
            top = a >= a.max(axis=1, keepdims=True) * (1 - TIE_RTOL)
            w = top / top.sum(axis=1, keepdims=True)
        out[k] = dict(zip(names, (w.sum(axis=0) / trials).tolist()))
    return out


def plot_layout_weights(layouts=("B", "C", "D", "E", "F1"), *, axes=None):
    """Scheme of each point distribution with ``sqrt(q_ii)`` written at the points (Molnár 2.2.3.1.1).

    Marker area grows with the geometric weight ``1 - q_ii`` (small ``q_ii``:
    strong absorption of the point's own error).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> len(plot_layout_weights(("D", "E")).axes)
    2
    """
    import matplotlib.pyplot as plt

    if axes is None:
        fig, axes = plt.subplots(1, len(layouts), figsize=(2.4 * len(layouts), 2.9), squeeze=False)
        axes = axes[0]
    for ax, lay in zip(axes, layouts):
        names, xy = _layout(lay)
        _, Q = layout_qvv(lay)
        q = np.diag(Q)
        ax.scatter(xy[:, 0], xy[:, 1], s=20 + 200 * (1 - q), c=np.sqrt(q), cmap="viridis", vmin=0.2, vmax=1.0)
        seen = {}
        for (x, y), s_ in zip(xy, np.sqrt(q)):
            key = (round(x, 6), round(y, 6))
            seen[key] = seen.get(key, []) + [s_]
        for (x, y), vals in seen.items():  # points at one place (layout "D") get one label
            txt = f"{vals[0]:.2f}" + (f" ×{len(vals)}" if len(vals) > 1 else "")
            ax.annotate(txt, (x, y), fontsize=7, xytext=(4, 4), textcoords="offset points")
        ax.set_xlim(-30, 125)
        ax.set_ylim(-110, 110)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f'"{lay}": n = {len(names)}, r = {len(names) - 5}', fontsize=9)
    fig = axes[0].figure
    fig.suptitle("√q_ii at the points (marker size ~ geometric weight 1 − q_ii)", fontsize=9)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------- plots
def plot_table_2_6(table, *, trials, blunders=(3, 4, 5, 6, 7, 8, 9, 10), printed=None, confidence=0.95, axes=None):
    """Plot the rates of :func:`table_2_6` with Wilson intervals, one panel per layout,
    the printed Table 2.6 as open circles.

    Parameters
    ----------
    table : dict
        Result of :func:`table_2_6`.
    trials : int
        The ``trials`` it was run with.
    blunders : sequence of float
        Its blunder sizes (sigma).
    printed : dict, optional
        :func:`printed_table_2_6`.
    confidence : float
    axes : sequence of Axes, optional

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> t = table_2_6(layouts=("B", "E"), blunders=(5, 10), trials=2, model="linear")
    >>> len(plot_table_2_6(t, trials=2, blunders=(5, 10), printed=printed_table_2_6()).axes)
    2
    """
    import matplotlib.pyplot as plt

    lays = list(table)
    if axes is None:
        fig, axes = plt.subplots(1, len(lays), figsize=(3.0 * len(lays), 3.2), sharey=True, squeeze=False)
        axes = axes[0]
    fig = axes[0].figure
    colors = {"max_abs_scaled": "C0", "max_abs_loo": "C1", "max_abs_v": "C2"}
    bl = np.asarray(blunders, dtype=float)
    ci = table_2_6_intervals(table, trials=trials, confidence=confidence)
    for ax, lay in zip(axes, lays):
        for k in INDICATORS:
            ax.fill_between(bl, ci[lay][k][0], ci[lay][k][1], color=colors[k], alpha=0.25)
            ax.plot(bl, table[lay][k], "-", color=colors[k], label=INDICATOR_LABELS[k])
            if printed is not None and lay in printed:
                pt = printed[lay]
                ax.plot(pt["blunders"], pt[k] / pt["n"], "o", color=colors[k], mfc="none")
        ax.set_title(f'"{lay}" (n = {len(_layout(lay)[0])})', fontsize=9)
        ax.set_xlabel("blunder / σ")
    axes[0].set_ylabel("fraction wrongly located")
    axes[0].legend(fontsize=7, title="line: re-run; o: printed", title_fontsize=7)
    fig.tight_layout()
    return fig


def plot_f_test_versus_location(experiment, ax=None):
    """Plot, per blunder size, how often the F test on sigma0 rejects, how often (2.13)
    (``max|v_bar| > 3 sigma``) rejects, and how often max|v_bar| is at the blundered point.

    Parameters
    ----------
    experiment : LocationExperiment
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> ex = location_experiment("E", blunders=(0, 5), trials=3, model="linear")
    >>> len(plot_f_test_versus_location(ex).axes[0].lines)
    4
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(4.8, 3.4))
    ex = experiment
    m = ex.orientations
    ax.plot(ex.blunders, ex.f_rejections / m, "s-", label="F test on σ0 rejects")
    ax.plot(ex.blunders, ex.scaled_rejections / m, "^-", label=f"(2.13): max|v̄| > {ex.delta:g}σ")
    ax.plot(ex.blunders, 1 - ex.rates()["max_abs_scaled"], "o-", label="max|v̄| at the blunder")
    ax.plot(ex.blunders, ex.found_but_f_silent / m, "k:", label="max|v̄| at the blunder, F silent")
    ax.set_xlabel("blunder / σ")
    ax.set_ylabel("fraction of orientations")
    ax.set_ylim(0, 1.02)
    ax.set_title(f'layout "{ex.layout}" (n = {len(ex.names)}, r = {ex.r})')
    ax.legend(fontsize=7)
    return ax.figure
