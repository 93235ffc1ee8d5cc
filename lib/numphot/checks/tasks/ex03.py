"""Exercise 03 · Hallert's closed-form adjustment (Mahoney, camera A, Hallert 1-10)."""
from functools import cache

import numpy as np

from numphot.adjust import adjust
from numphot.checks._core import Expect, Mistake, register
from numphot.data import hallert_dataset
from numphot.parallax import POINTS6, POINTS9, design_matrix, nine_point_vv_as_printed, relative_orientation


@cache
def data():
    ds = hallert_dataset("A", "Mahoney")
    p = ds.parallaxes()
    return ds, p, relative_orientation(p, ds.b, ds.d, ds.h, use=POINTS9)


@register("03.1")
def _t1():
    ds, p, ro9 = data()
    literal = float(nine_point_vv_as_printed(p))
    return {
        "vv9": Expect(ro9.vv, rtol=1e-9, mistakes=(
            Mistake(literal, "that is the literal reading of (8); the factor 1/6 belongs to all three squared second differences."),
        )),
        "mu9": Expect(ro9.mu, rtol=1e-9, mistakes=(
            Mistake(np.sqrt(ro9.vv), "the factor 1/2 of Hallert (9) is missing (1/2 = 1/sqrt(r) with r = 9 - 5 = 4)."),
            Mistake(np.sqrt(ro9.vv / 9), "you divided [vv] by n = 9; (9) divides by the redundancy r = 4."),
            Mistake(np.sqrt(literal) / 2, "(9) is right, but your [vv] is the literal reading of (8)."),
        )),
    }


@register("03.2")
def _t2():
    ds, p, _ = data()
    Qxx = adjust(design_matrix(POINTS6, ds.b, ds.d, ds.h), np.zeros(6)).Qxx
    return {"Q6": Expect(Qxx, "array", rtol=1e-9, atol=1e-14, mistakes=(
        Mistake(np.diag(np.diag(Qxx)), "the off-diagonal correlation numbers (product sums of two formulas) are missing."),
    ))}


@register("03.3")
def _t3():
    ds, p, ro9 = data()
    ro6 = relative_orientation(p, ds.b, ds.d, ds.h, use=POINTS6)
    wrong_pair = ds.h / (2 * ds.d) * (p["51"] - p["11"])
    return {
        "dbz9": Expect(ro9.dbz, rtol=1e-9),
        "dbz6": Expect(ro6.dbz, rtol=1e-9, mistakes=(
            Mistake(wrong_pair, "wrong pair of points: (3) uses the right column, 13 and 53, not the left one."),
            Mistake(-wrong_pair, "wrong pair of points: (3) uses the right column, 13 and 53, not the left one."),
        )),
    }


@register("03.4")
def _t4():
    ds, p, _ = data()
    mu = 0.008
    out = {}
    for key, pts in (("m6", POINTS6), ("m9", POINTS9)):
        A = design_matrix(pts, ds.b, ds.d, ds.h)
        Q = np.linalg.inv(A.T @ A)
        out[key] = Expect(mu * np.sqrt(np.diag(Q)), "array", rtol=1e-9, mistakes=(
            Mistake(mu * np.diag(Q), "take the square root of the weight numbers: m = mu sqrt(Q_ii)."),
            Mistake(mu * np.sqrt(np.diag(A.T @ A)), "that is the diagonal of the normal-equation matrix A^T A; the weight numbers are those of its inverse."),
        ))
    return out


@register("03.5")
def _t5():
    return {"same": Expect(["dkappa", "dphi"], "names", mistakes=(
        Mistake(["dby", "dbz", "domega"], "those are the three that gain from the middle column."),
    ))}


@register("03.6")
def _t6():
    return {"factor": Expect(6.0, rtol=1e-9, mistakes=(
        Mistake(1 / 6, "that is the ratio the other way round: literal reading divided by the correct one."),
        Mistake(4.0, "that is the literal [vv] in units of e^2; divide by the correct [vv]."),
    ))}
