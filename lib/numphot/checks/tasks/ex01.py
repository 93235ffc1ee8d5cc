"""Exercise 01 · least squares refresher (a plane through ten spot heights, Molnár 2.1-2.14)."""
from functools import cache

import numpy as np

from numphot.adjust import adjust
from numphot.checks._core import Expect, Mistake, register
from numphot.checks._lsq import redundancy_numbers, sigma0 as sigma0_of, weighted_solution
from numphot.examples import plane_design_matrix, spot_heights


@cache
def data():
    """The field of the exercise: ten spot heights, a 5 cm blunder in P03."""
    d = spot_heights(10, sigma=0.01, seed=3, blunder=(2, 0.05))
    A = plane_design_matrix(d.XY)
    return d, A, adjust(A, d.z)


#: Task 1: P01 and P10 were levelled with half the standard error of the others: the weight 4
PRECISE = (("P01", "P10"), 4.0)


def _weighted(A, z, P):
    """v, Qxx and sqrt([pvv]/r) of the weighted plane A x = z + v, from the normal equations."""
    _, v, Qxx = weighted_solution(A, z, P)
    return v, Qxx, sigma0_of(v, P, len(z) - A.shape[1])


@register("01.1")
def _t1():
    d, A, res = data()
    n = len(d.z)
    names, p = PRECISE
    P = np.array([p if k in names else 1.0 for k in d.names])
    v, Qxx, sigma0 = _weighted(A, d.z, P)
    pvv = float(v @ (P * v))
    sq = np.sqrt(np.diag(Qxx))
    _, _, upside_down = _weighted(A, d.z, np.array([1 / p if k in names else 1.0 for k in d.names]))
    equal = "that is sigma0 of the ten equal readings (the setup's v, or adjust(A, data.z).sigma0); P01 and P10 carry the weight 4."
    return {
        "sigma0": Expect(sigma0, rtol=1e-8, mistakes=(
            Mistake(np.sqrt(pvv / n), "you divided [pvv] by n, the number of observations; divide by the redundancy r = n - u."),
            Mistake(np.sqrt(pvv / (n - 1)), "you divided [pvv] by n - 1; the plane has u = 3 unknowns, so r = n - 3."),
            Mistake(res.sigma0, equal),
            Mistake(float(np.sqrt(v @ v / res.r)), "the weights belong in the square sum too: [pvv], not [vv]."),
            Mistake(upside_down, "half the standard error means four times the weight (p = sigma_ref^2 / sigma^2), not 1/4."),
        )),
        "std_x": Expect(sigma0 * sq, "array", rtol=1e-6, mistakes=(
            Mistake(sigma0 * np.diag(Qxx), "take the square root of the diagonal of Qxx (a cofactor is a squared quantity)."),
            Mistake(sq, "the square roots of the cofactors must still be multiplied by sigma0."),
            Mistake(np.sqrt(pvv / n) * sq, "sigma0 is [pvv]/r under the root, not [pvv]/n."),
            Mistake(sigma0 * np.sqrt(np.diag(res.Qxx)), "that Qxx is the one of equal weights (the setup's); with the "
                                                        "weights it is (A^T P A)^-1."),
            Mistake(res.sigma0 * np.sqrt(np.diag(res.Qxx)), "those are the standard errors of the ten equal readings; "
                                                            "P01 and P10 carry the weight 4."),
        )),
    }


@register("01.2")
def _t2():
    d, A, res = data()
    A2 = np.vstack([A, A[2]])                  # P03 read twice: its second reading is an eleventh row
    q = redundancy_numbers(A2)
    return {
        "r_i": Expect(q, "array", rtol=1e-8, mistakes=(
            Mistake(1 - q, "these are the diagonal elements of the hat matrix H = A (A^T A)^-1 A^T; Qvv is I - H."),
        )),
        "r_sum": Expect(float(len(A2) - A2.shape[1]), rtol=1e-9, mistakes=(
            Mistake(float(res.r), "that is the redundancy of the ten single readings; the second reading of P03 "
                                  "adds an observation and no unknown."),
            Mistake(3.0, "that is the number of unknowns u (the trace of H); the trace of Qvv is r = n - u."),
            Mistake(float(len(A2)), "that is n; the trace of Qvv is the redundancy r = n - u."),
        )),
    }


@register("01.3")
def _t3():
    d, A, res = data()
    keep = np.arange(len(d.z)) != 2
    z_minus = float(A[2] @ adjust(A[keep], d.z[keep]).x)
    vm = res.leave_one_out_residuals()
    return {
        "z_minus": Expect(z_minus, unit="m", mistakes=(
            Mistake(float(d.z[2]), "that is the reading of P03 itself; the task asks what the plane of the other nine points gives there."),
            Mistake(float(A[2] @ res.x), "that is the height of the plane of all ten points; P03 must not take part in the fit."),
            Mistake(float(vm[2]), "that is the left-out residual v- = A x- - l of P03; the task asks for the height A x- itself."),
            Mistake(float(d.z[2] - vm[2]), "mind the sign: with v = A x - l the plane's height is l + v, not l - v."),
            Mistake(float(A[1] @ adjust(A[np.arange(10) != 1], d.z[np.arange(10) != 1]).x),
                    "that is P02 left out and evaluated: P03 has index 2 (Python counts from 0)."),
        )),
    }


@register("01.4")
def _t4():
    d, A, res = data()
    v, vb, vm = res.v, res.scaled_residuals, res.leave_one_out_residuals()
    no_abs = "take the absolute value before looking for the largest."
    return {
        "i_v": Expect(int(np.argmax(np.abs(v))), "index", mistakes=(Mistake(int(np.argmax(v)), no_abs),)),
        "i_scaled": Expect(int(np.nanargmax(np.abs(vb))), "index", mistakes=(Mistake(int(np.nanargmax(vb)), no_abs),)),
        "i_loo": Expect(int(np.nanargmax(np.abs(vm))), "index", mistakes=(Mistake(int(np.nanargmax(vm)), no_abs),)),
    }


def _second_reading(A, k):
    """Redundancy numbers of the ten readings with point ``k`` read a second time (its row again, last)."""
    return redundancy_numbers(np.vstack([A, A[k]]))


@register("01.5")
def _t5():
    d, A, res = data()
    q = res.redundancy_numbers
    names = list(d.names)
    k = int(np.argmin(q))                      # the least checked of the ten single readings is read again
    q2 = _second_reading(A, k)
    names2 = [*names, names[k]]
    # (2.14) 3 sigma / sqrt(q): sigma and the factor 3 (or delta0) cancel in the ratio after / before
    ratio = float(np.sqrt(q[k] / q2[k]))
    p03 = 2                                    # the point of Task 2
    two_points = ("that compares the least and the best checked point of the ten single readings; the task "
                  "compares one point with itself, after and before its second reading.")
    return {
        "least_checked": Expect(names2[int(np.argmin(q2))], "name", mistakes=(
            Mistake(names[k], "that point was the least checked of the ten single readings; with its second "
                              "reading it is checked better. Look at the redundancy numbers of the eleven readings."),
            Mistake(names2[int(np.argmax(q2))], "that point has the largest redundancy number: it is the best checked."),
        )),
        "mdb_ratio": Expect(ratio, rtol=1e-6, mistakes=(
            Mistake(float(np.sqrt(q.max() / q.min())), two_points),
            Mistake(float(np.sqrt(q.min() / q.max())), two_points),
            Mistake(1 / ratio, "that is the ratio upside down (before over after)."),
            Mistake(float(q[k] / q2[k]), "(2.14) divides by sqrt(q_ii), not by q_ii."),
            Mistake(float(np.sqrt((1 - q[k]) / (1 - q2[k]))),
                    "these come from the diagonal of the hat matrix H = A (A^T A)^-1 A^T; Qvv is I - H."),
            Mistake(float(np.sqrt(q[p03] / _second_reading(A, p03)[p03])),
                    "that is what the second reading of P03 (Task 2) gives P03; here the least checked point is read again."),
        )),
    }
