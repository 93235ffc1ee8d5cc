"""Exercise 02 · y-parallax and relative orientation (Dowdy's camera C, Hallert 1-7)."""
from functools import cache

import numpy as np

from numphot.checks._core import Expect, Mistake, register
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


@register("02.1")
def _t1():
    ds, p, ro = data()
    b, d, h = ds.b, ds.d, ds.h
    row = design_matrix(["51"], b, d, h)[0]
    A6 = design_matrix(POINTS6, b, d, h)
    rank = int(np.linalg.matrix_rank(A6))
    return {
        "row51": Expect(row, "array", rtol=1e-9, atol=1e-12, mistakes=(
            Mistake(design_matrix(["53"], b, d, h)[0], "that is the row of point 53: the first digit is the row, the second the column (x = 0 in column 1)."),
            Mistake(design_matrix(["11"], b, d, h)[0], "that is the row of point 11: row 5 lies at y = -d."),
            Mistake(design_matrix(["13"], b, d, h)[0], "that is the row of point 13: x and y are both wrong."),
        )),
        "rank6": Expect(rank, "int", mistakes=(Mistake(A6.shape[0], "the rank cannot exceed the number of columns (five elements)."),)),
        "r6": Expect(int(ro.adjustment.r), "int", mistakes=(
            Mistake(A6.shape[0], "that is n; the redundancy is r = n - rank."),
            Mistake(rank, "that is the rank (the number of unknowns); the redundancy is r = n - rank."),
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


@register("02.3")
def _t3():
    ds, p, ro = data()
    w = float(PATTERN @ np.array([p[k] for k in POINTS6]))
    vv = w**2 / 12
    v6 = np.array([ro.residuals[k] for k in POINTS6])
    return {
        "w": Expect(w, rtol=1e-9, atol=1e-12),
        "vv": Expect(ro.vv, rtol=1e-9, mistakes=(
            Mistake(w**2, "Hallert (6) divides the squared misclosure by 12."),
            Mistake(w**2 / 6, "Hallert (6) divides by 12 = [nn], the square sum of the pattern (1, -1, -2, 2, 1, -1)."),
        )),
        "mu": Expect(np.sqrt(vv), rtol=1e-9, mistakes=(
            Mistake(np.sqrt(vv / 6), "you divided [vv] by n = 6; (7) divides by the redundancy r = 1."),
            Mistake(np.sqrt(vv / 5), "you divided [vv] by the number of unknowns; (7) divides by the redundancy r = 1."),
        )),
        "v6": Expect(v6, "array", rtol=1e-9, atol=1e-12, mistakes=(
            Mistake(-w / 6 * PATTERN, "the residuals are w/12 times the pattern, not w/6."),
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
    null = np.linalg.svd(A)[2][-1]
    involved = [e for e, z in zip(ELEMENT_NAMES, null, strict=True) if abs(z) > 1e-9 * np.abs(null).max()]
    return {"confused": Expect(involved, "names", mistakes=(
        Mistake(["dby", "domega"], "that is the pair that points on the two outer rows alone (y = +-d) confuse; "
                "S2 has rows at two other heights: which patterns depend on y only?"),
        Mistake(["dkappa", "dphi"], "dkappa and dphi vary with x, and S2 has points in all three columns; look at the rows."),
    ))}


#: Task 6: point 31 read twice, its mean with the weight 2
WEIGHTS6 = {"31": 2.0}


def _redundancy_numbers(P):
    ds, _, _ = data()
    A = design_matrix(POINTS6, ds.b, ds.d, ds.h)
    Qvv = np.diag(1 / P) - A @ np.linalg.solve(A.T @ (P[:, None] * A), A.T)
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
