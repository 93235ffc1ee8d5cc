"""Exercise 13 · error absorption and scaled residuals (Molnár 2.2.3.1.2, tables 2.2-2.8)."""
from functools import cache

import numpy as np

from numphot.adjust import adjust
from numphot.blunders import leave_one_out_residuals_batch
from numphot.distributions import chi2_ppf
from numphot.experiments import layout_qvv
from numphot.layouts import molnar, simulate_parallaxes
from numphot.significance import f_test_sigma0
from numphot.checks._core import Expect, Mistake, register

#: Task 3: an orientation on layout B (15 points, r = 10)
SIGMA0, SIGMA, R = 0.0127, 0.01, 10


def _layout(name="C"):
    names, Q = layout_qvv(name)
    return list(names), np.asarray(Q, float)


@cache
def _table():
    """Task 2: one orientation of layout C, a blunder in one point, columns printed to 0.001 mm."""
    names, xy = molnar("C", 90.0, 90.0)
    res = adjust(*simulate_parallaxes(xy, 90.0, 152.0, sigma=0.01, seed=12, blunder=(3, 0.06))[:2])
    return list(names), np.round(res.v, 3), np.round(np.sqrt(res.redundancy_numbers), 3), res


@register("13.1")
def _t1():
    names, Q = _layout()
    j, i = names.index("2050"), names.index("2040")
    q = Q[j, j]
    return {
        "kept": Expect(q, rtol=1e-9, mistakes=(
            Mistake(1 - q, "that is the part swallowed by the adjustment (the hat-matrix diagonal), not the part kept."),
            Mistake(np.sqrt(q), "the share kept in the own residual is q_jj itself (v_j = q_jj x blunder), not its square root."),
        )),
        "absorbed": Expect(1 - q, rtol=1e-9, mistakes=(
            Mistake(q, "that is the part that stays in the residual; the absorbed part is 1 - q_jj."),
        )),
        "kept_2040": Expect(Q[i, j], rtol=1e-9, atol=1e-12, mistakes=(
            Mistake(Q[i, i], "that is the diagonal element of 2040; the effect of a blunder in 2050 on 2040 is q_ij."),
        )),
    }


@register("13.2")
def _t2():
    names, v, sq, res = _table()
    vbar = v / sq
    vm = leave_one_out_residuals_batch(v, np.diag(np.square(sq)))
    unrounded = "those are the values of an adjustment of your own; compute them from the printed (rounded) columns of table."
    return {
        "v_bar": Expect(vbar, "array", rtol=1e-9, mistakes=(
            Mistake(v / sq**2, "that is v / q: the left-out residual; the scaled residual divides by sqrt(q)."),
            Mistake(v * sq, "(2.4) divides by sqrt(q); you multiplied."),
            Mistake(res.scaled_residuals, unrounded),
        )),
        "v_minus": Expect(vm, "array", rtol=1e-9, mistakes=(
            Mistake(vbar, "that is the scaled residual v / sqrt(q) (2.4), not the left-out residual v / q (2.6)."),
            Mistake(res.leave_one_out_residuals(), unrounded),
        )),
    }


@register("13.3")
def _t3():
    ref = f_test_sigma0(SIGMA0, SIGMA, R)
    r_min = next(r for r in range(1, 1000) if f_test_sigma0(SIGMA0, SIGMA, r).rejected)
    return {
        "sigma0_max": Expect(SIGMA * np.sqrt(ref.critical), rtol=1e-6, unit="mm", mistakes=(
            Mistake(SIGMA * ref.critical, "the test compares variances: sigma0_max^2 / sigma^2 = F, so take the square root."),
            Mistake(SIGMA * np.sqrt(chi2_ppf(0.95, R)), "that is sigma sqrt(chi2_f); F with infinite second degrees of freedom is chi2_f / f: divide by f."),
            Mistake(SIGMA * np.sqrt(chi2_ppf(0.975, R) / R), "the F test of sigma0 is one-sided: use the 95 % quantile."),
        )),
        "r_min": Expect(r_min, "int", mistakes=(
            Mistake(R, "with r = 10 the test does not reject; look for the smallest r at which it does."),
        )),
    }


@register("13.4")
def _t4():
    names, Q = _layout("F2")
    sq = np.sqrt(np.diag(Q))
    wrong_v, wrong_vbar = [], []
    for j, name in enumerate(names):
        col = np.abs(Q[:, j])
        if np.argmax(col) != j:
            wrong_v.append(name)
        vb = col / sq
        if np.sum(vb >= vb[j] * (1 - 1e-3)) > 1:
            wrong_vbar.append(name)
    return {
        "wrong_v": Expect(wrong_v, "names"),
        "wrong_vbar": Expect(wrong_vbar, "names"),
    }
