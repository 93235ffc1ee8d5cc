"""Part 3: residual diagnostics of numphot.adjust against statsmodels and brute force.

The same linear problems ``A x = l + v`` (unit weights) go to

* numphot: :func:`numphot.adjust.adjust` -> ``redundancy_numbers`` (diag Qvv),
  ``leave_one_out_residuals()`` (Molnár 2.6), ``normalized_residuals(sigma0)``;
* statsmodels: ``OLS(l, A).fit()`` and ``OLSInfluence`` -> ``hat_matrix_diag``,
  ``resid_press``, ``resid_studentized_internal``;
* brute force: ``n`` re-adjustments, each without one observation
  (``numpy.linalg.lstsq``), giving ``v_minus_i = a_i x_(i) - l_i``.

The dictionaries between them (unit weights):

* redundancy number ``r_i = q_ii = 1 - h_ii`` (``h_ii`` the hat-matrix diagonal);
* numphot's residual is ``v = A x - l`` (computed minus observed), statsmodels'
  ``e = l - A x``; so the PRESS residual ``e_i / (1 - h_ii) = -v_minus_i``;
* the internally studentized residual ``e_i / (s sqrt(1 - h_ii))`` with
  ``s = sigma0`` is ``-v_i / (sigma0 sqrt(q_ii))``, i.e. minus numphot's scaled
  residual (2.4) divided by sigma0 = minus ``normalized_residuals(sigma0)``.

Problems: the linearized relative orientations (1.21) of the last iteration of
noisy pairs (``RelativeOrientation.adjustment``), and random Gaussian design matrices.
"""
from __future__ import annotations

import time

import numpy as np

from numphot.adjust import adjust
from numphot.blunders import leave_one_out_residuals_batch, scaled_residuals_batch
from numphot.orientation import relative_orientation
from numphot.orientation_batch import relative_orientation_batch

__all__ = ["ro_problems", "random_problems", "numphot_diagnostics", "statsmodels_diagnostics",
           "brute_force_loo", "compare", "batched_ro"]


def ro_problems(L, R, c):
    """``(A, l)`` of the last iteration of Molnár's orientation of each pair."""
    out = []
    for left, right in zip(L, R, strict=True):
        a = relative_orientation(left, right, c).adjustment
        out.append((np.array(a.A), np.array(a.l)))
    return out


def random_problems(count, n, u, *, seed=0):
    """``count`` random problems: A ~ N(0, 1) (n, u), l = A x + N(0, 0.01)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        A = rng.standard_normal((n, u))
        l = A @ rng.standard_normal(u) + 0.01 * rng.standard_normal(n)
        out.append((A, l))
    return out


def numphot_diagnostics(A, l):
    adj = adjust(A, l)
    return adj.redundancy_numbers, adj.leave_one_out_residuals(), adj.normalized_residuals(adj.sigma0)


def statsmodels_diagnostics(A, l):
    from statsmodels.regression.linear_model import OLS
    from statsmodels.stats.outliers_influence import OLSInfluence

    infl = OLSInfluence(OLS(l, A).fit())
    return (np.asarray(infl.hat_matrix_diag), np.asarray(infl.resid_press),
            np.asarray(infl.resid_studentized_internal))


def brute_force_loo(A, l):
    """``v_minus_i = a_i x_(i) - l_i`` by ``n`` separate adjustments."""
    n = len(l)
    out = np.empty(n)
    keep = np.ones(n, bool)
    for i in range(n):
        keep[i] = False
        x = np.linalg.lstsq(A[keep], l[keep], rcond=None)[0]
        out[i] = A[i] @ x - l[i]
        keep[i] = True
    return out


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def compare(problems, *, brute=True):
    """Largest differences and times per problem of the three routes.

    Differences: redundancy numbers absolute; leave-one-out and studentized residuals
    relative to the largest value of the problem (their units differ between problems).
    """
    d_red = d_loo = d_stud = d_brute = 0.0
    a_loo = a_stud = a_brute = 0.0
    t_np = t_sm = t_bf = 0.0
    numphot_diagnostics(*problems[0])          # warm-up: first calls import and cache
    statsmodels_diagnostics(*problems[0])
    for A, l in problems:
        t0 = time.perf_counter()
        red, loo, w = numphot_diagnostics(A, l)
        t1 = time.perf_counter()
        h, press, stud = statsmodels_diagnostics(A, l)
        t2 = time.perf_counter()
        if brute:
            bf = brute_force_loo(A, l)
        t3 = time.perf_counter()
        t_np += t1 - t0
        t_sm += t2 - t1
        t_bf += t3 - t2
        d_red = max(d_red, float(np.max(np.abs(red - (1.0 - h)))))
        d_loo = max(d_loo, _rel(loo, -press))
        d_stud = max(d_stud, _rel(w, -stud))
        a_loo = max(a_loo, float(np.max(np.abs(loo + press))))
        a_stud = max(a_stud, float(np.max(np.abs(w + stud))))
        if brute:
            d_brute = max(d_brute, _rel(loo, bf))
            a_brute = max(a_brute, float(np.max(np.abs(loo - bf))))
    k = len(problems)
    return {"problems": k, "n": len(problems[0][1]), "u": problems[0][0].shape[1],
            "max_diff_redundancy": d_red, "max_rel_diff_loo_press": d_loo,
            "max_rel_diff_normalized_studentized": d_stud,
            "max_rel_diff_loo_brute": d_brute if brute else None,
            "max_abs_diff_loo_press": a_loo, "max_abs_diff_normalized_studentized": a_stud,
            "max_abs_diff_loo_brute": a_brute if brute else None,
            "t_numphot": t_np / k, "t_statsmodels": t_sm / k, "t_brute": t_bf / k if brute else None}


def batched_ro(L, R, c, problems):
    """numphot's batched route for the same pairs: orient all, then (2.4), (2.6) batched.

    Returns the time per pair (orientation included) and the largest relative
    difference of the batched leave-one-out residuals from statsmodels' PRESS on the
    linearized problems of the one-at-a-time orientations.
    """
    t0 = time.perf_counter()
    b = relative_orientation_batch(L, R, c, compute_Qvv=True)
    loo = leave_one_out_residuals_batch(b.v, b.Qvv)
    scaled_residuals_batch(b.v, b.Qvv)
    red = np.diagonal(b.Qvv, axis1=1, axis2=2)
    dt = (time.perf_counter() - t0) / len(L)
    d_loo = d_red = 0.0
    for k, (A, l) in enumerate(problems):
        h, press, _ = statsmodels_diagnostics(A, l)
        d_loo = max(d_loo, _rel(loo[k], -press))
        d_red = max(d_red, float(np.max(np.abs(red[k] - (1 - h)))))
    return {"t_batched": dt, "max_rel_diff_loo_press": d_loo, "max_diff_redundancy": d_red}
