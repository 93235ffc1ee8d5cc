"""Exercise 12 · geometric weights (Molnár 2.1-2.21, App. VIII-X)."""
import numpy as np

from numphot.adjust import adjust
from numphot.checks._core import Expect, Mistake, register
from numphot.layouts import molnar, normal_case_design_matrix, qvv_summary, simulate_parallaxes

b, d, c = 90.0, 90.0, 152.0
sigma = 0.01


def _redundancy_1051(A, i, p):
    """Redundancy number of row i when it has the weight p and every other row the weight 1."""
    P = np.ones(len(A))
    P[i] = p
    Qvv = np.diag(1 / P) - A @ np.linalg.solve(A.T @ (P[:, None] * A), A.T)
    return float(Qvv[i, i] * p)


@register("12.1")
def _t1():
    names, xy = molnar("E", b, d)
    A = normal_case_design_matrix(xy, b, c)
    i = names.index("1051")
    target = _redundancy_1051(A, i, 1.0) / 2
    # r(p) = 1 / (1 + p h) is monotone in p: bisection on the full formula, independent of the short one
    lo, hi = 1.0, 100.0
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if _redundancy_1051(A, i, mid) > target else (lo, mid)
    p_half = (lo + hi) / 2
    return {"p_half": Expect(p_half, rtol=1e-6, mistakes=(
        Mistake(2.0, "with the weight 2 of this task the redundancy number of 1051 drops, but not to half."),
        Mistake(p_half - 2, "that is 1/h; the weight that halves r = 1/(1 + p h) is 2 + 1/h."),
    ))}


#: Task 2: the blunder (mm) that every point of F2 is to reveal
NABLA_F2 = 0.05


@register("12.2")
def _t2():
    names, xy = molnar("F2", b, d)
    res = adjust(normal_case_design_matrix(xy, b, c), np.zeros(len(names)))
    q = res.redundancy_numbers
    right = NABLA_F2 * np.sqrt(q.min()) / 3
    return {
        "sigma_max": Expect(right, rtol=1e-6, unit="mm", mistakes=(
            Mistake(NABLA_F2 * np.sqrt(q.max()) / 3, "that sigma reveals the blunder only in the best-checked point; "
                                                     "every point must reveal it, so the smallest q_ii decides."),
            Mistake(NABLA_F2 * q.min() / 3, "(2.14) has the square root of q_ii."),
            Mistake(NABLA_F2 * np.sqrt(1 - q.max()) / 3, "you used 1 - q_ii (the hat-matrix diagonal) instead of q_ii."),
            Mistake(float(res.minimal_detectable_blunder(sigma, k=3).max()),
                    "that is the largest minimal detectable blunder for sigma = 0.01 mm; the task asks for the sigma "
                    "at which it is 0.05 mm."),
        )),
    }


@register("12.3")
def _t3():
    names, xy = molnar("F2", b, d)
    candidates = {"1021": (45.0, 45.0), "1031": (45.0, 0.0), "1041": (45.0, -45.0),
                  "1020": (0.0, 45.0), "2020": (90.0, 45.0), "2040": (90.0, -45.0)}
    smallest = {k: qvv_summary(np.vstack([xy, p]), b, c).qii.min() for k, p in candidates.items()}
    best = max(smallest, key=smallest.get)
    return {
        "best": Expect(best, "name", mistakes=(
            Mistake(min(smallest, key=smallest.get), "that candidate makes the smallest q_ii smallest, not largest."),
        )),
        "q_min_best": Expect(smallest[best], rtol=1e-6),
    }


@register("12.4")
def _t4():
    names, xy = molnar("C", b, d)
    A, l, _ = simulate_parallaxes(xy, b, c, sigma=sigma, seed=4, blunder=(6, 0.08))
    res = adjust(A, l)
    pair = [5, 6]
    keep = ~np.isin(np.arange(len(names)), pair)
    x_minus = adjust(A[keep], l[keep]).x
    single = res.v[pair] / np.diag(res.Qvv)[pair]
    return {"v_minus_pair": Expect(A[pair] @ x_minus - l[pair], "array", rtol=1e-8, mistakes=(
        Mistake(single, "that is the single-point formula v_i / q_ii for each point; a pair needs the inverse of its 2x2 block of Qvv."),
        Mistake(res.v[pair], "those are the residuals of the full adjustment; both points must be left out."),
        Mistake(np.linalg.solve(res.Qvv[np.ix_(pair, pair)], res.v[pair][::-1]), "the residuals are in the wrong order: v of 2010 first, then 2020."),
    ))}


#: Task 5: the point of layout D moved off the curve y^2 = d^2, to half its y (on its own column)
MOVED_12_5 = "2020"


@register("12.5")
def _t5():
    def rho(layout, moved=None):
        names, xy = molnar(layout, b, d)
        xy = np.array(xy, float)
        if moved is not None:
            xy[names.index(moved), 1] /= 2
        A = normal_case_design_matrix(xy, b, c)
        Q = np.eye(len(names)) - A @ np.linalg.solve(A.T @ A, A.T)
        i, j = names.index("1030"), names.index("2030")
        return float(Q[i, j] / np.sqrt(Q[i, i] * Q[j, j])), float(Q[i, j])

    r, q = rho("D", MOVED_12_5)
    return {"rho_pair": Expect(r, rtol=1e-6, mistakes=(
        Mistake(q, "that is q_ij itself; the correlation divides by sqrt(q_ii q_jj)."),
        Mistake(rho("D")[0], f"that is the pair in layout D as it stands; move {MOVED_12_5} to half its y first."),
        Mistake(rho("C")[0], f"that is the pair in layout C; the task asks for layout D with {MOVED_12_5} moved."),
    ))}
