"""Exercise 10 · strip homogenization (Molnár 1.24-1.27)."""
from functools import cache

import numpy as np

from numphot.checks._core import Expect, Mistake, register
from numphot.simulate import strip as simulate_strip
from numphot.homogenization import deformation_1_24, homogenize_strip
from numphot.strip_orientation import orient_strip

N = 6


@cache
def data():
    rng = np.random.default_rng(9)
    injected = {k: (rng.normal(0, 3e-4), rng.normal(0, 3e-4)) for k in range(2, N)}
    sim = simulate_strip(N, seed=40, sigma_x=0.003, sigma_y=0.003)
    strip = orient_strip(sim, sim.c, errors=injected).formation
    weak_sim = simulate_strip(N, seed=40, sigma_x=0.003, sigma_y=0.003, jitter=0.0, base_variation=0.0)
    weak = orient_strip(weak_sim, weak_sim.c, errors=injected).formation
    return strip, weak


@register("10.1")
def _t1():
    Y, Z, B = 80.0, 152.0, 90.0
    dw1, dk1, dw2 = 2e-4, 0.0, -1e-4
    dk2 = dk1 - B * (dw1 + dw2) / Z                   # (1.25) solved for dk''
    return {
        "dk2_zero": Expect(dk2, rtol=1e-6, unit="rad", mistakes=(
            Mistake(dk1 - B * (dw1 - dw2) / Z, "the two omega errors add up in (1.25); they do not cancel."),
            Mistake(dk1 - B * (dw1 + dw2) / (2 * Z), "that kappa error closes the Y discrepancy of (1.24), not the Z one of (1.25)."),
        )),
        "dY_then": Expect(deformation_1_24(Y, Z, B, dw1, dw2, dk1, dk2), rtol=1e-6, unit="mm", mistakes=(
            Mistake(-Y**2 * ((dw1 + dw2) / Z + (dk2 - dk1) / B), "the omega term of (1.24) has the factor 1/(2Z)."),
            Mistake(deformation_1_24(Y, Z, B, dw1, dw2, dk1, 3e-4), "that is (1.24) with another kappa error; use your dk2_zero."),
        )),
    }


@register("10.2")
def _t2():
    strip, _ = data()
    out = {}
    for key, h in (("factor_ok", homogenize_strip(strip, "omega-kappa", sigma_Y=0.004, sigma_Z=0.008)),
                   ("factor_planes", homogenize_strip(strip, "planes", sigma_Z=0.008))):
        f = h.rms_before[1] / h.rms_after[1]
        out[key] = Expect(f, rtol=1e-6, mistakes=(
            Mistake(1 / f, "that is after divided by before; the improvement factor is before / after."),
            Mistake(h.rms_before[0] / h.rms_after[0], "that is the factor of the Y discrepancies; Z is the second column of rms_before/rms_after."),
        ))
    return out


#: Task 3: the weight of the hyperboloids' unknowns the chapter's text proposes (sigma_prior)
SIGMA_PRIOR = 1e-3


def _sigma_prior_at(weak, target, lo=1e-6, hi=1e-1, steps=30):
    """The sigma_prior at which the weighted hyperboloids' condition number is ``target`` (bisection in log)."""
    def cond(s):
        return homogenize_strip(weak, "hyperboloids", sigma_prior=s).condition
    assert cond(lo) < target < cond(hi)
    for _ in range(steps):
        mid = np.sqrt(lo * hi)
        lo, hi = (mid, hi) if cond(mid) < target else (lo, mid)
    return float(np.sqrt(lo * hi))


@register("10.3")
def _t3():
    _, weak = data()
    cw = homogenize_strip(weak, "hyperboloids", sigma_prior=SIGMA_PRIOR).condition
    cok = homogenize_strip(weak, "omega-kappa").condition
    cp = homogenize_strip(weak, "planes").condition
    s_eq = _sigma_prior_at(weak, cok)
    return {
        "predict_weighted_better": Expect(bool(cw < cok), "bool",
                                          hint="Compare the condition numbers of the weighted hyperboloids and of "
                                               "omega-kappa once you have them, and think about why."),
        "sigma_prior_eq": Expect(s_eq, rtol=1e-2, mistakes=(
            Mistake(SIGMA_PRIOR, "that is the sigma_prior of the first run; the task asks where the condition number "
                                 "comes down to that of omega-kappa."),
            Mistake(_sigma_prior_at(weak, cp), "that sigma_prior matches the planes; the task compares with omega-kappa."),
        )),
    }
