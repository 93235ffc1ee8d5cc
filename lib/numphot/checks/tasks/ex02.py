"""Exercise 02 · y-parallax and relative orientation (Dowdy's camera C, Hallert 1-7)."""
from functools import cache

import numpy as np

from numphot.checks._core import Expect, Mistake, register
from numphot.checks._lsq import qvv
from numphot.data import hallert_dataset
from numphot.parallax import POINTS6, design_matrix, relative_orientation, six_point_coefficients

PATTERN = np.array([1, -1, -2, 2, 1, -1])
ELEMENT_NAMES = ("dby", "dbz", "dkappa", "dphi", "domega")
#: the five-point layouts of Tasks 4 and 5
CANDIDATES = {"S1": ["11", "13", "31", "51", "53"], "S2": ["11", "12", "13", "31", "33"],
              "S3": ["21", "23", "31", "41", "43"]}


@cache
def data():
    ds = hallert_dataset("C", "Dowdy")
    p = ds.parallaxes()
    return ds, p, relative_orientation(p, ds.b, ds.d, ds.h, use=POINTS6)


#: Task 1: a point Q that is not one of Hallert's fifteen: the centre of the square 41, 42, 52, 51, a quarter
#: of the base from column 1 and halfway between rows 4 and 5; (x, y) as fractions of (b, d)
Q_POINT = (0.25, -0.75)
#: the named points around Q
Q_SQUARE = ("41", "42", "51", "52")


def _row(x, y, b, h):
    """The y-parallax coefficients of a point at (x, y) for (dby, dbz, dkappa, dphi, domega), Hallert (1)."""
    return np.array([-1.0, -y / h, b - x, -(b - x) * y / h, h * (1 + y**2 / h**2)])


@register("02.1")
def _t1():
    ds, p, ro = data()
    b, d, h = ds.b, ds.d, ds.h
    fx, fy = Q_POINT
    row = _row(fx * b, fy * d, b, h)
    square = design_matrix(list(Q_SQUARE), b, d, h)
    mean_row = "the mean of the rows of 41, 42, 51, 52; the domega coefficient h (1 + y^2/h^2) is not linear in y."
    return {
        "row_q": Expect(row, "array", rtol=1e-9, atol=1e-12, mistakes=(
            Mistake(square.mean(axis=0), "that is " + mean_row),
            Mistake(_row(fx * b, -fy * d, b, h), "y has the wrong sign: row 1 lies at y = +d, row 5 at y = -d."),
            Mistake(_row((1 - fx) * b, fy * d, b, h), "x is measured from column 1 (x = 0), not from column 3."),
            Mistake(_row(fy * d, fx * b, b, h), "x and y are swapped."),
        )),
        "p_q": Expect(float(row @ ro.x), rtol=1e-6, atol=1e-9, unit="mm", mistakes=(
            Mistake(float(np.mean([p[k] for k in Q_SQUARE])),
                    "that is the mean of the measured parallaxes around Q; the task asks what the six-point solution gives at Q."),
            Mistake(float(square.mean(axis=0) @ ro.x), "that is the solution's parallax with " + mean_row),
            Mistake(float(-(row @ ro.x)), "mind the sign: with v = A x - p the solution's parallax is A x."),
        )),
    }


#: Task 2: point 13 misread; its right parallax is this much smaller (mm)
MISREAD = ("13", -0.010)


@register("02.2")
def _t2():
    ds, p, ro = data()
    k, dp = MISREAD
    G = six_point_coefficients(ds.b, ds.d, ds.h)[ELEMENT_NAMES.index("dkappa")]     # (2), points of POINTS6
    coef = dict(zip(POINTS6, G, strict=True))
    same = [q for q in POINTS6 if q != k and np.isclose(coef[q], coef[k], rtol=1e-12, atol=0.0)]
    opposite = [q for q in POINTS6 if np.isclose(coef[q], -coef[k], rtol=1e-12, atol=0.0)]
    return {
        "ddkappa": Expect(coef[k] * dp, rtol=1e-6, unit="rad", mistakes=(
            Mistake(coef[k] * dp * 3, "(2) divides the sum by 3b, not by b."),
            Mistake(ro.dkappa, "that is dkappa itself; the task asks for its change."),
        )),
        "same_change": Expect(same, "names", mistakes=(
            Mistake(opposite, "those points enter (2) with the opposite sign: the same misreading moves dkappa the other way."),
        )),
    }


#: Task 3: the standard error of one y-parallax that the six points may show at most (mm), and the point
#: whose reading is in doubt
MU_MAX, DOUBT = 0.010, "33"


@register("02.3")
def _t3():
    ds, p, ro = data()
    w = float(PATTERN @ np.array([p[k] for k in POINTS6]))
    n_k = float(PATTERN[POINTS6.index(DOUBT)])
    # (6), (7): mu = |w| / sqrt(12); a change dp of the doubtful reading moves w by n_k dp
    w_max = MU_MAX * np.sqrt(float(PATTERN @ PATTERN))
    span = np.sort([(-w_max - w) / n_k, (w_max - w) / n_k])
    return {
        "w": Expect(w, rtol=1e-9, atol=1e-12),
        "dp33_range": Expect(span, "array", rtol=1e-6, atol=1e-9, mistakes=(
            Mistake(np.sort([-w_max - w, w_max - w]), f"p{DOUBT} enters the misclosure with the factor {n_k:g}."),
            Mistake(np.array([-w_max, w_max]), "that is the interval of the misclosure itself; the task asks by how much "
                                               f"p{DOUBT} may move from its reading."),
            Mistake(np.sort([(-MU_MAX * 12 - w) / n_k, (MU_MAX * 12 - w) / n_k]),
                    "(6) divides w^2 by 12, so |w| may reach mu sqrt(12), not 12 mu."),
            Mistake(np.sort([(-MU_MAX * np.sqrt(6) - w) / n_k, (MU_MAX * np.sqrt(6) - w) / n_k]),
                    "(7) divides [vv] by the redundancy r = 1, and [vv] = w^2 / 12."),
        )),
    }


@register("02.4")
def _t4():
    ds, p, ro = data()
    ok = [k for k, names in CANDIDATES.items()
          if np.linalg.matrix_rank(design_matrix(names, ds.b, ds.d, ds.h)) == len(ELEMENT_NAMES)]
    return {"usable": Expect(ok, "names", ordered=True, mistakes=(
        Mistake([k for k in CANDIDATES if k not in ok], "those are exactly the layouts that do NOT determine all five elements."),
    ))}


@register("02.5")
def _t5():
    ds, p, ro = data()
    A = design_matrix(CANDIDATES["S2"], ds.b, ds.d, ds.h)
    null = np.linalg.svd(A)[2][-1]          # (dby, dbz, dkappa, dphi, domega), the row of the zero singular value
    i = {e: ELEMENT_NAMES.index(e) for e in ("dby", "dbz", "domega")}
    combo = np.array([null[i["dbz"]], null[i["domega"]]]) / null[i["dby"]]
    return {"combo": Expect(combo, "array", rtol=1e-6, atol=1e-12, mistakes=(
        Mistake(1 / combo, "those are dby per unit of dbz and of domega; the task asks for dbz and domega per unit dby."),
        Mistake(-combo, "mind the signs: put the combination into the row of a point at y = 0 and at y = d."),
        Mistake(np.array([null[i["dbz"]], null[i["domega"]]]),
                "that is the null vector scaled to length 1; scale it so that its dby is 1."),
    ))}


#: Task 6: point 31 read twice, its mean with the weight 2
WEIGHTS6 = {"31": 2.0}


def _redundancy_numbers(P):
    ds, _, _ = data()
    A = design_matrix(POINTS6, ds.b, ds.d, ds.h)
    Qvv = qvv(A, P)
    return Qvv, np.diag(Qvv * P)


@register("02.6")
def _t6():
    P = np.array([WEIGHTS6.get(k, 1.0) for k in POINTS6])
    Qvv, r = _redundancy_numbers(P)
    _, r_equal = _redundancy_numbers(np.ones(6))
    i31, i33 = POINTS6.index("31"), POINTS6.index("33")
    equal = "that is the redundancy number for equal weights; point 31 has the weight 2."
    return {
        "r_corner": Expect(r[0], rtol=1e-9, mistakes=(
            Mistake(r_equal[0], equal),
            Mistake(1 - r[0], "that is 1 - q: the diagonal of the hat matrix, not of Qvv P."),
        )),
        "r_31": Expect(r[i31], rtol=1e-9, mistakes=(
            Mistake(r_equal[i31], equal),
            Mistake(Qvv[i31, i31], "that is the diagonal of Qvv; the redundancy number is the diagonal of Qvv P."),
            Mistake(r[i31] * 2, "the weight divides the share of 31: n_i^2 / p_i."),
        )),
        "r_33": Expect(r[i33], rtol=1e-9, mistakes=(
            Mistake(r_equal[i33], equal),
            Mistake(1 - r[i33], "that is 1 - q: the diagonal of the hat matrix, not of Qvv P."),
        )),
    }
