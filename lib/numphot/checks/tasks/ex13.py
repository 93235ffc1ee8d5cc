"""Exercise 13 · error absorption and scaled residuals (Molnár 2.2.3.1.2, tables 2.2-2.8)."""
import numpy as np

from numphot.blunders import leave_one_out_residuals_batch
from numphot.data import printed_tables
from numphot.distributions import chi2_ppf
from numphot.experiments import layout_qvv
from numphot.significance import f_test_sigma0
from numphot.checks._core import Expect, Mistake, register


def _layout():
    names, Q = layout_qvv("E")
    return list(names), np.asarray(Q, float)


@register("13.1")
def _t1():
    names, Q = _layout()
    j, i = names.index("2010"), names.index("1011")
    q = Q[j, j]
    return {
        "kept": Expect(q, rtol=1e-9, mistakes=(
            Mistake(1 - q, "that is the part swallowed by the adjustment (the hat-matrix diagonal), not the part kept."),
            Mistake(np.sqrt(q), "the share kept in the own residual is q_jj itself (v_j = q_jj x blunder), not its square root."),
        )),
        "absorbed": Expect(1 - q, rtol=1e-9, mistakes=(
            Mistake(q, "that is the part that stays in the residual; the absorbed part is 1 - q_jj."),
        )),
        "kept_1011": Expect(Q[i, j], rtol=1e-9, atol=1e-12, mistakes=(
            Mistake(Q[i, i], "that is the diagonal element of 1011; the effect of a blunder in 2010 on 1011 is q_ij."),
        )),
    }


@register("13.2")
def _t2():
    t = printed_tables()["2.2"]
    v, sq = np.asarray(t["v"], float), np.asarray(t["sqrt_q"], float)
    vbar = v / sq
    vm = leave_one_out_residuals_batch(t["v"], np.diag(np.square(t["sqrt_q"])))
    names = list(t["names"])
    return {
        "v_bar": Expect(vbar, "array", rtol=1e-9, mistakes=(
            Mistake(v / sq**2, "that is v / q: the left-out residual; the scaled residual divides by sqrt(q)."),
            Mistake(v * sq, "(2.4) divides by sqrt(q); you multiplied."),
        )),
        "v_minus": Expect(vm, "array", rtol=1e-9, mistakes=(
            Mistake(vbar, "that is the scaled residual v / sqrt(q) (2.4), not the left-out residual v / q (2.6)."),
        )),
        "worst": Expect(names[int(np.argmax(np.abs(vbar)))], "name", mistakes=(
            Mistake(names[int(np.argmax(np.abs(v)))], "that is the point of the largest |v|, not of the largest |v_bar|."),
        )),
    }


@register("13.3")
def _t3():
    ref = f_test_sigma0(0.023, 0.01, 3)
    return {
        "ratio": Expect(ref.ratio, rtol=1e-9, mistakes=(
            Mistake(0.023 / 0.01, "the F test compares variances: square both standard errors."),
        )),
        "F_crit": Expect(ref.critical, rtol=1e-9, mistakes=(
            Mistake(chi2_ppf(0.95, 3), "that is the chi-square quantile; F with infinite second degrees of freedom is chi2_f / f: divide by f."),
            Mistake(chi2_ppf(0.975, 3) / 3, "the F test of sigma0 is one-sided: use the 95 % quantile."),
            Mistake(chi2_ppf(0.95, 8) / 8, "the degrees of freedom are the redundancy r = 3, not n."),
        )),
        "rejected": Expect(bool(ref.rejected), "bool", hint="Compare the ratio with the critical value."),
    }


@register("13.4")
def _t4():
    names, Q = _layout()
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
