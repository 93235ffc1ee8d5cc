"""Exercise 07 · the formulas of the normal stereogram: (1.7), (1.8), (1.13), (1.14) (Molnár 1.2.2.2)."""
from functools import cache

import numpy as np

from numphot import stereogram as st
from numphot.orientation import relative_orientation, relor_sample
from numphot.checks._core import Expect, Mistake, register


@cache
def data():
    d = relor_sample()
    names, left, right, c = d["names"], d["left"], d["right"], d["c"]
    ro = relative_orientation(left, right, c, names=names)   # the library's default solver, as in the exercise
    return list(names), np.asarray(left, float), np.asarray(right, float), float(c), ro


@register("07.1")
def _t1():
    names, left, right, c, ro = data()
    xy0, rt = st.normal_stereogram(ro, left, right)
    py0 = left[:, 1] - xy0[:, 1]
    slope = 1 + left[:, 0] / c * ro.tan_tau           # d y''_0 / d y''_t of (1.7)
    return {
        "dyt": Expect(py0 / slope, "array", rtol=1e-6, atol=1e-12, unit="mm", mistakes=(
            Mistake(py0, "that is p_y0 itself; divide it by how much y''_0 moves per mm of y''_t, 1 + x' tan(tau) / c."),
            Mistake(py0 * slope, "you multiplied p_y0 by d y''_0 / d y''_t; divide by it."),
            Mistake(py0 / (1 + rt[:, 0] / c * ro.tan_tau), "the derivative of (1.7) by y''_t has x' (left photograph), not x''_t."),
            Mistake(-py0 / slope, "the sign: y''_0 must grow by p_y0 = y' - y''_0 for the remainder to vanish."),
        )),
    }


@register("07.2")
def _t2():
    names, left, right, c, ro = data()
    args = (left, ro.right_t, c, ro.tan_tau, ro.tan_nu)
    x114 = st.x0(*args, method="1.14")
    x113 = st.x0(*args, method="1.13")
    xy0, _ = st.normal_stereogram(ro, left, right)
    return {
        "x0_114": Expect(x114, "array", rtol=1e-9, mistakes=(
            Mistake(ro.right_t[:, 0], "that is x''_t; (1.14) multiplies it by (c + x' tan tau)/(c + x''_t tan tau)."),
        )),
        "x0_113": Expect(x113, "array", rtol=1e-9, mistakes=(
            Mistake(x114 * left[:, 1] / xy0[:, 1], "the factor of (1.13) is y''_0 / y', not y' / y''_0."),
        )),
        "worst": Expect(names[int(np.argmax(np.abs(x113 - x114)))], "name"),
    }


def _x0_error(method):
    names, left, right, c, ro = data()
    i = names.index("a")
    moved = left.copy()
    moved[i, 1] += 0.010
    a = st.x0(left, ro.right_t, c, ro.tan_tau, ro.tan_nu, method=method)[i]
    b = st.x0(moved, ro.right_t, c, ro.tan_tau, ro.tan_nu, method=method)[i]
    return abs(b - a)


@register("07.3")
def _t3():
    e113 = _x0_error("1.13")
    return {
        "err_113": Expect(e113, rtol=1e-3, mistakes=(
            Mistake(e113 / 0.010, "that is the gain per mm of error; the error is 10 micrometres = 0.010 mm."),
            Mistake(e113 * 100, "the error is 10 micrometres = 0.010 mm, not 1 mm."),
        )),
        "err_114": Expect(_x0_error("1.14"), atol=1e-9),
    }
