"""Exercise 05 · model corrections and their accuracy (Dowdy, camera A, Hallert 11-14)."""
import math
from functools import cache

import numpy as np

from numphot import corrections as C
from numphot.checks._core import Expect, Mistake, register
from numphot.data import hallert_dataset
from numphot.conventions import hallert_xy
from numphot.parallax import POINTS6, six_point_solution


@cache
def data():
    ds = hallert_dataset("A", "Dowdy")
    p = {k: ds.parallaxes()[k] for k in POINTS6}
    ro = six_point_solution(p, ds.b, ds.d, ds.h)
    x13, y13 = hallert_xy(["13"], ds.b, ds.d)[0]
    return ds, p, ro, float(x13), float(y13)


def _dh(x, y):
    ds, p, ro, *_ = data()
    return C.dh(x, y, ds.b, ds.h, ro.dkappa, ro.dphi, ro.domega, ro.dbz)


@register("05.1")
def _t1():
    ds, p, ro, x, y = data()
    b, h = ds.b, ds.h
    # (11) at x = b: dh = (y h / b) dkappa - (h^2 / b) dphi; its zero
    right = h * ro.dphi / ro.dkappa
    # the same question on the left edge x = 0, where all four terms stay
    left = ((h**2 + b**2) * ro.dphi + b * ro.dbz) / (h * ro.dkappa - b * ro.domega)
    return {"y_zero": Expect(right, rtol=1e-6, unit="mm", mistakes=(
        Mistake(left, "that is the zero on the left edge x = 0; the task asks for the column of the right projection centre, x = b."),
        Mistake(-right, "that is the mirrored frame (row 1 at y = +d); in the course frame row 1 lies at y = -d."),
    ))}


@register("05.2")
def _t2():
    ds, p, ro, *_ = data()
    b, d = ds.b, ds.d
    (x11, y11), (x13, y13), (x31, y31), (x53, y53) = hallert_xy(["11", "13", "31", "53"], b, d)
    q11, q13, q31, q53 = _dh(np.array([x11, x13, x31, x53]), np.array([y11, y13, y31, y53]))
    # the plane through (13, 53, 31) solved as a 3x3 system, independent of the solution's shortcut
    M = np.array([[1.0, x13, y13], [1.0, x53, y53], [1.0, x31, y31]])
    coef = np.linalg.solve(M, np.array([q13, q53, q31]))
    right = float(q11 - coef @ [1.0, x11, y11])
    return {"dh11_abs": Expect(right, rtol=1e-6, unit="mm", mistakes=(
        Mistake(float(q11), "that is (11) in point 11 before the levelling; subtract the plane through 13, 53 and 31."),
        Mistake(float(C.dh_absolute([x13], [y13], ds.b, ds.d, ds.h, p)[0]),
                "that is (12), Hallert's levelling on 11, 51, 33, in point 13; the control points here are 13, 53 and 31."),
    ))}


@register("05.3")
def _t3():
    ds, p, ro, x, y = data()
    b, d, h, mu = ds.b, ds.d, ds.h, ds.printed["mu6"]
    mc = C.standard_error_h([b / 2], [0.0], b, d, h, mu)[0]
    mk = C.standard_error_h([x], [y], b, d, h, mu)[0]
    return {
        "M_centre": Expect(mc, rtol=1e-9, mistakes=(Mistake(mc * b / h, "the factor h/b in front of the root is missing."),)),
        "M_corner": Expect(mk, rtol=1e-9, mistakes=(Mistake(mk * b / h, "the factor h/b in front of the root is missing."),)),
    }


#: the normal-angle camera of Task 4 (photo scale, mm) and its format
HW, DW, FORMAT = 210.0, 92.0, 230.0


def _base_for(k):
    """The base b with sqrt(7 h^2 / 60 d^2 + 5 h^2 / 3 b^2) = k for the normal-angle camera."""
    return math.sqrt(5 * HW**2 / (3 * (k**2 - 7 * HW**2 / (60 * DW**2))))


@register("05.4")
def _t4():
    ds, *_ = data()
    k_wide = C.mean_square_h_printed(ds.b, ds.d, ds.h, 1.0)
    b_needed = _base_for(k_wide * HW / ds.h)          # the same k mu H / h on the ground
    at_photo_scale = _base_for(k_wide)                # the same k in units of mu, not on the ground
    return {
        "b_needed": Expect(b_needed, rtol=1e-6, unit="mm", mistakes=(
            Mistake(at_photo_scale, "that base gives the same k in units of mu at photo scale; the ground error is k mu H / h, "
                                    "and h differs between the cameras."),
        )),
        "overlap": Expect(1 - b_needed / FORMAT, rtol=1e-6, unit="fraction", mistakes=(
            Mistake(b_needed / FORMAT, "that is b / 230 mm, the part of the format the base covers; the overlap is 1 - b / 230 mm."),
            Mistake(1 - at_photo_scale / FORMAT, "that overlap gives the same k in units of mu at photo scale; the ground error is k mu H / h."),
        )),
    }


@register("05.5")
def _t5():
    ds, *_ = data()
    b, d, h = ds.b, ds.d, ds.h
    Fy, Fx = C.elevation_error_matrices([b / 2], [0.0], b, d, h)
    return {"x_share_centre": Expect(float((Fx[0] ** 2).sum() / ((Fx[0] ** 2).sum() + (Fy[0] ** 2).sum())), rtol=1e-6,
                                     mistakes=(Mistake(float((Fy[0] ** 2).sum() / ((Fx[0] ** 2).sum() + (Fy[0] ** 2).sum())),
                                                       "that is the share of the y-parallaxes; the x-parallax share is wanted."),))}
