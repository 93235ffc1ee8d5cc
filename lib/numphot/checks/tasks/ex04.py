"""Exercise 04 · Hallert's appendix: three cameras (cameras B and C, distortion)."""
from functools import cache

import numpy as np

from numphot.checks._core import Expect, Mistake, register
from numphot.checks._lsq import sigma0, weighted_solution
from numphot.data import hallert_dataset
from numphot.parallax import ELEMENTS, POINTS6, POINTS15, design_matrix, relative_orientation
from numphot.appendix import distortion_parallaxes, smallest_parallax_change


@cache
def data():
    return hallert_dataset("C", "Dowdy"), hallert_dataset("B", "Mahoney")


#: Task 1: point 13 of camera C read again, 0.003 mm more than printed; the mean of both readings
#: is kept, with the weight 2 of a mean of two readings
REREAD = ("13", 0.003)


def _reread():
    """Camera C's parallaxes with the mean reading of point 13, and the weights of POINTS15."""
    cc, _ = data()
    p = cc.parallaxes()
    p[REREAD[0]] += REREAD[1] / 2
    P = np.array([2.0 if k == REREAD[0] else 1.0 for k in POINTS15])
    return cc, p, P


def _mu(A, l, P, r):
    """sqrt([pvv]/r) of the weighted adjustment A x = l + v, from the normal equations."""
    return sigma0(weighted_solution(A, l, P)[1], P, r)


@register("04.1")
def _t1():
    cc, p, P = _reread()
    b, d, h = cc.b, cc.d, cc.h
    printed = relative_orientation(cc.parallaxes(), b, d, h, use=POINTS6)
    ro6 = relative_orientation(p, b, d, h, use=POINTS6)
    ddphi = ro6.dphi - printed.dphi              # (4) is linear: h / (2 b d) times the change of p13
    A = design_matrix(POINTS15, b, d, h)
    l = np.array([p[k] for k in POINTS15])
    mu15 = _mu(A, l, P, 15 - 5)
    equal = relative_orientation(p, b, d, h, use=POINTS15)
    return {
        "ddphi": Expect(ddphi, rtol=1e-6, unit="rad", mistakes=(
            Mistake(ro6.dphi, "that is dphi itself; the task asks by how much it moves against the solution of the printed parallaxes."),
            Mistake(2 * ddphi, "that is the change for the second reading alone; point 13 keeps the mean of both readings."),
            Mistake(ddphi * b, "(4) divides by 2 d b: the factor 1/b is missing."),
        )),
        "mu15": Expect(mu15, rtol=1e-6, unit="mm", mistakes=(
            Mistake(equal.mu, "that is the adjustment with equal weights; the mean of point 13 has the weight 2 (P15)."),
            Mistake(np.sqrt(mu15**2 * 10 / 15), "you divided [pvv] by n = 15; divide by the redundancy r = 15 - 5."),
            Mistake(np.sqrt(mu15**2 * 10 / 14), "you divided [pvv] by n - 1; the model has five unknowns, r = 15 - 5."),
            Mistake(mu15**2, "take the square root: [pvv]/r is the variance."),
            Mistake(relative_orientation(cc.parallaxes(), b, d, h, use=POINTS15).mu,
                    "that is mu15 of the printed parallaxes; use the mean reading of point 13."),
        )),
    }


#: Task 2: Mahoney doubts his reading of point 51 of camera B (its standard error twice the others'),
#: so 51 carries the weight 1/4 in the six-point solution, every other point the weight 1
DOUBTFUL = ("51", 0.25)


@register("04.2")
def _t2():
    _, cb = data()
    b, d, h = cb.b, cb.d, cb.h
    pb = cb.parallaxes()
    P6 = np.array([DOUBTFUL[1] if k == DOUBTFUL[0] else 1.0 for k in POINTS6])
    A6, l6 = design_matrix(POINTS6, b, d, h), np.array([pb[k] for k in POINTS6])
    x6 = weighted_solution(A6, l6, P6)[0]
    l15 = np.array([pb[k] for k in POINTS15])
    v15 = design_matrix(POINTS15, b, d, h) @ x6 - l15
    ro = relative_orientation(pb, b, d, h, use=POINTS6)
    equal = np.array([ro.residuals[k] for k in POINTS15])
    inverse = weighted_solution(A6, l6, 1 / P6)[0]
    return {
        "v15": Expect(v15, "array", rtol=1e-8, atol=1e-12, mistakes=(
            Mistake(equal, "those are the residuals of the equal-weight six-point solution (relative_orientation's "
                           ".residuals); point 51 carries the weight 1/4."),
            Mistake(-v15, "mind the sign: v = A x - p."),
            Mistake(design_matrix(POINTS15, b, d, h) @ inverse - l15,
                    "the weight multiplies the rows of 51 in A^T P A and A^T P p; you divided by it."),
        )),
    }


@register("04.3")
def _t3():
    _, cb = data()
    printed = {e: cb.printed[e] for e in ELEMENTS}
    ch = smallest_parallax_change(cb.parallaxes(), cb.b, cb.d, cb.h, printed, cb.decimals, use=POINTS6)
    return {
        "max_change": Expect(ch.max_change, rtol=0.02, mistakes=(
            Mistake(ch.max_change * 1000, "the answer is wanted in mm, not in micrometres."),
        )),
        "within_rounding": Expect(bool(ch.max_change < 0.0005), "bool",
                                  hint="Compare max_change with half a unit of the last printed decimal of the parallaxes."),
    }


#: Task 4: the largest standard error (mm) the fifteen points may show, mu15 <= MU15_MAX, and the lens's k1
MU15_MAX = 0.003
K1 = 1e-7


@register("04.4")
def _t4():
    field = distortion_parallaxes(POINTS15, 90, 90, [K1, 1e-11])
    mu6 = relative_orientation(field, 90, 90, 153, use=POINTS6).mu
    # mu is the norm of a linear function of the field, the field is linear in (k1, k2), and (as the run shows)
    # the orientation takes up the r^3 part whole: mu15 is |k2| times that of k2 = 1
    per_k2 = relative_orientation(distortion_parallaxes(POINTS15, 90, 90, [K1, 1e-11]), 90, 90, 153).mu / 1e-11
    k2_max = MU15_MAX / per_k2
    return {
        "predict_mu6_zero": Expect(bool(abs(mu6) < 1e-12), "bool",
                                   hint="Look at the symmetry of a radial distortion field on the six points."),
        "k2_max": Expect(k2_max, rtol=1e-6, mistakes=(
            Mistake(per_k2 / MU15_MAX, "that is the ratio upside down: mu15 grows in proportion to k2."),
            Mistake(np.sqrt(k2_max * 1e-11), "mu15 is proportional to k2 itself, not to its square root."),
            Mistake(-k2_max, "a negative k2 gives the same mu15; the task asks for the largest k2."),
        )),
    }
