"""Exercise 06 · error propagation along a strip (Hallert 15-36)."""
import math

import numpy as np

from numphot import accumulation as S
from numphot.checks._core import Expect, Mistake, register
from numphot.parallax import POINTS9, weight_numbers as model_weight_numbers

b, d, h = 92.0, 92.0, 210.0        # a normal-angle camera (the chapter's is a wide-angle one)
mu = 0.015
DPHI = np.array([0.6, -0.4, 0.3, 0.2, -0.5, 0.7]) * 1e-3
DBZ = np.array([0.03, -0.02, 0.05, 0.01, -0.03, 0.02])
KEYS = ("dkappa", "dphi", "domega", "dby", "dbz", "dX")


def _dbz(k_shift=0):
    return np.array([-b * sum((n - i + k_shift) * DPHI[i - 1] for i in range(1, n + 1)) + DBZ[:n].sum()
                     for n in range(1, 7)])


@register("06.1")
def _t1():
    elements = np.zeros((6, 5))
    elements[:, 1], elements[:, 3] = DBZ, DPHI
    return {"Dbz": Expect(S.accumulate(elements, b, h)[:, 4], "array", rtol=1e-9, atol=1e-12, mistakes=(
        Mistake(_dbz(1), "the lever arm is off by one: picture n is reached by the models i < n with arm (n - i)."),
        Mistake(_dbz(-1), "the lever arm is off by one: the arm of model i at picture n is (n - i)."),
    ))}


def _q5(Q, sign=-1.0, factor=2.0, ks=range(5), cross=True):
    Qpp, Qpz, Qzz = Q[3, 3], Q[3, 1], Q[1, 1]
    return float(sum((b * k) ** 2 * Qpp + sign * factor * b * k * Qpz * cross + Qzz for k in ks))


@register("06.2")
def _t2():
    Q9 = model_weight_numbers(POINTS9, b, d, h)
    return {"Q5": Expect(_q5(Q9), rtol=1e-9, mistakes=(
        Mistake(_q5(Q9, sign=+1.0), "the sign of the correlation term: (19) has -b d(phi), so the cross term is -2bk Q_phi,bz."),
        Mistake(_q5(Q9, cross=False), "the correlation term -2bk Q_phi,bz is missing."),
        Mistake(_q5(Q9, ks=range(1, 6)), "k runs from 0 to n - 1 (off by one)."),
        Mistake(_q5(Q9, factor=1.0), "the cross term has the factor 2."),
        Mistake(S.printed_weight_numbers(5, b, d, h)["dbz"], "that is the weight number of six-point models; use the entries of Qxx9."),
    ))}


#: Task 3: the standard error that Delta X of picture 10 may have (mm, photo scale)
LIMIT_X10 = 0.5


@register("06.3")
def _t3():
    Q_X = S.weight_numbers(10, b, d, h)["dX"]
    mu_max = LIMIT_X10 / math.sqrt(Q_X)
    return {"mu_max": Expect(mu_max, rtol=1e-6, unit="mm", mistakes=(
        Mistake(mu * math.sqrt(Q_X), "that is the standard error of Delta X_10 for mu = 0.015 mm; the task asks for the mu "
                                     "at which it reaches 0.5 mm."),
        Mistake(LIMIT_X10 / Q_X, "m = mu sqrt(Q): divide by the square root of the weight number."),
        Mistake(LIMIT_X10 / math.sqrt(S.weight_numbers(9, b, d, h)["dX"]), "that is picture 9: n = 10 (off by one)."),
        Mistake(LIMIT_X10 / math.sqrt(S.weight_numbers(11, b, d, h)["dX"]), "that is picture 11: n = 10 (off by one)."),
    ))}


@register("06.4")
def _t4():
    m = mu * np.sqrt(S.weight_numbers(np.arange(1, 101), b, d, h)["dbz"])
    return {"n_max": Expect(int(np.sum(m <= 1.0)), "int")}


@register("06.6")
def _t6():
    nn = np.arange(2, 11)
    full, diag = S.weight_numbers(nn, b, d, h), S.weight_numbers_without_correlation(nn, b, d, h)
    small = [q for q in KEYS if np.all(diag[q] < full[q] * (1 - 1e-9))]
    large = [q for q in KEYS if np.all(diag[q] > full[q] * (1 + 1e-9))]
    return {
        "too_small": Expect(small, "names", mistakes=(Mistake(large, "those come out too large, not too small."),)),
        "too_large": Expect(large, "names", mistakes=(Mistake(small, "those come out too small, not too large."),)),
    }
