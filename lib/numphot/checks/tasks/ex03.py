"""Exercise 03 · Hallert's closed-form adjustment (Mahoney, camera C, Hallert 1-10)."""
from functools import cache

import math

import numpy as np

from numphot.adjust import adjust
from numphot.checks._core import Expect, Mistake, register
from numphot.data import hallert_dataset
from numphot.parallax import ELEMENTS, POINTS6, POINTS9, design_matrix, nine_point_vv_as_printed, relative_orientation


@cache
def data():
    ds = hallert_dataset("C", "Mahoney")
    p = ds.parallaxes()
    return ds, p, relative_orientation(p, ds.b, ds.d, ds.h, use=POINTS9)


def _second(p):
    """The second differences s_r = p_r1 + p_r3 - 2 p_r2 of the rows 1, 3, 5."""
    return {r: p[r + "1"] + p[r + "3"] - 2 * p[r + "2"] for r in "135"}


@register("03.1")
def _t1():
    ds, p, ro9 = data()
    ro6 = relative_orientation(p, ds.b, ds.d, ds.h, use=POINTS6)
    s = _second(p)
    rows = ro9.vv - ro6.vv                     # least squares: what the middle points add
    literal = float(nine_point_vv_as_printed(p)) - ro6.vv
    ranked = sorted(s, key=lambda r: abs(s[r]))
    return {
        "vv_rows": Expect(rows, rtol=1e-6, mistakes=(
            Mistake(literal, "that is the literal reading of (8); the factor 1/6 belongs to all three squared second differences."),
            Mistake(rows * 6, "each squared second difference has the factor 1/6."),
            Mistake(ro9.vv, "that is the whole [vv] of nine points; the task asks for the part the middle points add."),
        )),
        "worst_row": Expect(ranked[-1], "name", mistakes=(
            Mistake(ranked[0], "that row contributes least."),
        )),
    }


@register("03.2")
def _t2():
    ds, p, _ = data()
    Qxx = adjust(design_matrix(POINTS6, ds.b, ds.d, ds.h), np.zeros(6)).Qxx
    return {"Q6": Expect(Qxx, "array", rtol=1e-9, atol=1e-14, mistakes=(
        Mistake(np.diag(np.diag(Qxx)), "the off-diagonal correlation numbers (product sums of two formulas) are missing."),
    ))}


#: Task 3: point 52 read again, this much larger (mm)
REREAD_52 = 0.010


@register("03.3")
def _t3():
    ds, p, _ = data()
    q = dict(p)
    q["52"] += REREAD_52
    dbz9 = [relative_orientation(x, ds.b, ds.d, ds.h, use=POINTS9).dbz for x in (p, q)]
    dbz6 = [relative_orientation(x, ds.b, ds.d, ds.h, use=POINTS6).dbz for x in (p, q)]
    return {
        "ddbz9": Expect(dbz9[1] - dbz9[0], rtol=1e-6, unit="mm", mistakes=(
            Mistake(dbz9[1], "that is dbz of nine points itself; the task asks for its change."),
            Mistake((dbz9[1] - dbz9[0]) / 2, "p52 enters (10) with the factor 2 h / (12 d)."),
        )),
        "ddbz6": Expect(dbz6[1] - dbz6[0], atol=1e-12, unit="mm", mistakes=(
            Mistake(dbz9[1] - dbz9[0], "that is the change of (10); (3) uses the points 13 and 53 only."),
        )),
    }


#: Task 4: the points read twice, whose means enter the nine-point adjustment with weight 2
READ_TWICE = ("12", "32", "52")


@register("03.4")
def _t4():
    ds, p, _ = data()
    mu = 0.008
    A = design_matrix(POINTS9, ds.b, ds.d, ds.h)
    P = np.array([2.0 if k in READ_TWICE else 1.0 for k in POINTS9])
    Q = np.linalg.inv(A.T @ (P[:, None] * A))
    Q1 = np.linalg.inv(A.T @ A)                         # parallax.weight_numbers(POINTS9, ...): equal weights
    Q_half = np.linalg.inv(A.T @ (A / P[:, None]))
    return {"m9_twice": Expect(mu * np.sqrt(np.diag(Q)), "array", rtol=1e-9, mistakes=(
        Mistake(mu * np.sqrt(np.diag(Q1)), "that is m9 with equal weights (parallax.weight_numbers); the means of the "
                                           "middle column enter with weight 2."),
        Mistake(mu * np.sqrt(np.diag(Q_half)), "a mean of two readings has half the variance, so weight 2, not 1/2."),
        Mistake(mu * np.diag(Q), "take the square root of the weight numbers: m = mu sqrt(Q_ii)."),
        Mistake(mu * np.sqrt(np.diag(A.T @ (P[:, None] * A))),
                "that is the diagonal of the normal-equation matrix A^T P A; the weight numbers are those of its inverse."),
    ))}


def _standard_errors(points, ds, mu=0.008):
    A = design_matrix(list(points), ds.b, ds.d, ds.h)
    return mu * np.sqrt(np.diag(np.linalg.inv(A.T @ A)))


@register("03.5")
def _t5():
    ds, _, _ = data()
    m6, m7, m9 = (_standard_errors(pts, ds) for pts in (POINTS6, list(POINTS6) + ["32"], POINTS9))
    same = [e for e, a, c in zip(ELEMENTS, m6, m7, strict=True) if np.isclose(a, c, rtol=1e-9)]
    same9 = [e for e, a, c in zip(ELEMENTS, m6, m9, strict=True) if np.isclose(a, c, rtol=1e-9)]
    return {"same": Expect(same, "names", mistakes=(
        Mistake(same9, "that is what the whole middle column leaves unchanged (nine points); here only the centre 32 is added."),
        Mistake([e for e in ELEMENTS if e not in same], "those are the elements that gain from point 32."),
    ))}


def _readings(p):
    """(literal, correct) [vv] of (8) for the nine parallaxes ``p``, or None if ``p`` is not such a dict."""
    if not isinstance(p, dict) or set(p) != set(POINTS9):
        return None
    try:
        values = {k: float(v) for k, v in p.items()}
    except (TypeError, ValueError):
        return None
    if not all(math.isfinite(v) for v in values.values()):
        return None
    ds, _, _ = data()
    return float(nine_point_vv_as_printed(values)), float(relative_orientation(values, ds.b, ds.d, ds.h, use=POINTS9).vv)


def _accept_made(answer, answers, name):
    readings = _readings(answer)
    if readings is None:
        return f"{name} should be a dict with exactly the nine points of POINTS9 as keys and finite parallaxes (mm) as values."
    literal, correct = readings
    if math.isclose(literal, correct, rel_tol=1e-9, abs_tol=1e-15):
        return f"{name}: for these parallaxes the two readings of (8) give the same [vv]; change a point that tells them apart."
    return ""


def _accept_factor(answer, answers, name):
    made = answers.get("p_made", _REFERENCE)
    if _accept_made(made, answers, "p_made"):
        return f"{name} can only be checked once p_made is a valid construction."
    literal, correct = _readings(made)
    try:
        f = float(answer)
    except (TypeError, ValueError):
        return f"{name} should be a number; got {type(answer).__name__}."
    if math.isclose(f, literal / correct, rel_tol=1e-6):
        return ""
    if math.isclose(f, correct / literal, rel_tol=1e-6):
        return f"{name} is the ratio the other way round: literal reading divided by the correct one."
    return f"{name} is not the ratio of the two readings of (8) for your p_made. Work out both [vv] on paper."


_REFERENCE = {k: (0.01 if k == "32" else 0.0) for k in POINTS9}


@register("03.6")
def _t6():
    literal, correct = _readings(_REFERENCE)
    return {
        "p_made": Expect(dict(_REFERENCE), "mapping", accept=_accept_made),
        "factor": Expect(literal / correct, accept=_accept_factor),
    }
