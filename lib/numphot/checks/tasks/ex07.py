"""Exercise 07 · relative orientation by constructing a normal stereogram (Molnár 1.1-1.22)."""
from functools import cache

import numpy as np

from numphot import stereogram as st
from numphot.orientation import relative_orientation, relor_sample
from numphot.checks._core import Expect, Mistake, register


@cache
def data():
    d = relor_sample()
    names, left, right, c = d["names"], d["left"], d["right"], d["c"]
    ro = relative_orientation(left, right, c, names=names, method="molnar")   # the iteration of Tasks 1-2
    return list(names), np.asarray(left, float), np.asarray(right, float), float(c), ro


@register("07.1")
def _t1():
    names, left, right, c, ro = data()
    A, l = st.observation_equations(left, right, c)
    h = ro.history[0]
    x1 = np.array([h.domega, h.dphi, h.dkappa, h.tan_tau, h.tan_nu])
    return {
        "A1": Expect(A, "array", rtol=1e-9, atol=1e-12),
        "l1": Expect(l, "array", rtol=1e-9, atol=1e-12, mistakes=(
            Mistake(-l, "the absolute term of (1.21) is y' - y''_t (left minus right)."),
        )),
        "x1": Expect(x1, "array", rtol=1e-9, atol=1e-13),
    }


@register("07.2")
def _t2():
    names, left, right, c, ro = data()
    return {
        "elements": Expect(np.asarray(ro.elements, float), "array", rtol=1e-8, atol=1e-11),
        "n_iter": Expect(float(ro.iterations), atol=1.0, generic=False),
    }


@register("07.3")
def _t3():
    names, left, right, c, ro = data()
    xy0, rt = st.normal_stereogram(ro, left, right)
    px0 = left[:, 0] - xy0[:, 0]
    X = st.model_coordinates(ro, left, right)
    Bx = st.default_Bx(px0)
    m = Bx / px0
    return {
        "y0_17": Expect(xy0[:, 1], "array", rtol=1e-9, mistakes=(
            Mistake(rt[:, 1], "that is y''_t; (1.7) adds the tan(tau) and tan(nu) terms."),
        )),
        "x0_114": Expect(xy0[:, 0], "array", rtol=1e-9, mistakes=(
            Mistake(rt[:, 0], "that is x''_t; (1.14) multiplies it by (c + x' tan tau)/(c + x''_t tan tau)."),
        )),
        "px0": Expect(px0, "array", rtol=1e-9),
        "Bx": Expect(Bx, rtol=1e-12, mistakes=(
            Mistake(float(np.mean(px0)), "that is the plain mean parallax; program MODEL has its own convention for the base (1.2.2.5, st.default_Bx)."),
        )),
        "X_model": Expect(X, "array", rtol=1e-8, mistakes=(
            Mistake(np.column_stack([m * left[:, 0], m * left[:, 1], -m * c]), "Y of (1.22) is the mean of y' and y''_0."),
            Mistake(np.column_stack([m * left[:, 0], m * (left[:, 1] + xy0[:, 1]) / 2, m * c]), "Z is -c times the scale: the model lies below the projection centre."),
        )),
    }


def _x0_error(method):
    names, left, right, c, ro = data()
    i = names.index("a")
    moved = left.copy()
    moved[i, 1] += 0.010
    a = st.x0(left, ro.right_t, c, ro.tan_tau, ro.tan_nu, method=method)[i]
    b = st.x0(moved, ro.right_t, c, ro.tan_tau, ro.tan_nu, method=method)[i]
    return abs(b - a)


@register("07.4")
def _t4():
    e113 = _x0_error("1.13")
    return {
        "err_113": Expect(e113, rtol=1e-3, mistakes=(
            Mistake(e113 / 0.010, "that is the gain per mm of error; the error is 10 micrometres = 0.010 mm."),
            Mistake(e113 * 100, "the error is 10 micrometres = 0.010 mm, not 1 mm."),
        )),
        "err_114": Expect(_x0_error("1.14"), atol=1e-9),
    }


@register("07.5")
def _t5():
    names, left, right, c, ro = data()
    A, _ = st.observation_equations(left, ro.right_t, c)
    Q = np.eye(len(names)) - A @ np.linalg.solve(A.T @ A, A.T)
    return {
        "predict_rank": Expect(1, "int", mistakes=(
            Mistake(6, "Qvv is n x n, but its rank is the redundancy r = n - u."),
            Mistake(5, "that is the number of unknowns u; the rank of Qvv is r = n - u."),
        )),
        "q_diag": Expect(np.diag(Q), "array", rtol=1e-6, atol=1e-10, mistakes=(
            Mistake(1 - np.diag(Q), "these are the diagonal elements of the hat matrix H; Qvv = I - H."),
        )),
        "rank_Qvv": Expect(1, "int"),
        "ratio": Expect(Q[0] / Q[0, 0], "array", rtol=1e-6, atol=1e-9),
    }
