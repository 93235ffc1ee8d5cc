"""Exercise 11 · systematic image errors (Molnár App. I, Hallert 4)."""
from functools import cache

import numpy as np

from numphot.checks._core import Expect, Mistake, register
from numphot.simulate import FIDUCIALS
from numphot.systematic import hyperbolic_fiducial_transformation, radial_distortion_correction, random_film_deformation
from numphot.distortion_effects import distortion_y_parallaxes


@cache
def data():
    film = random_film_deformation(12, torsion_sd=2e-7)
    measured = film.inverse(FIDUCIALS, two_stage=False)
    return measured, hyperbolic_fiducial_transformation(measured, FIDUCIALS)


@register("11.1")
def _t1():
    _, T = data()
    st = T.statistics(S=230.0)
    a, S = np.asarray(T.a), 230.0
    return {
        "a": Expect(a, "array", rtol=1e-9, atol=1e-15),
        "torsion_x": Expect(st["torsion_x"], rtol=1e-9, mistakes=(Mistake(a[0, 2] * S, "(I.4) multiplies a13 by S squared."),)),
        "torsion_y": Expect(st["torsion_y"], rtol=1e-9, mistakes=(Mistake(a[1, 2] * S, "(I.4) multiplies a23 by S squared."),)),
        "affine": Expect(st["affine_deformation"], rtol=1e-9),
    }


#: Task 2: a measured point (comparator system, mm)
POINT = np.array([60.0, -40.0])


@register("11.2")
def _t2():
    measured, T = data()
    a = np.asarray(T.a)
    dx, dy = POINT - measured[0]
    cx, cy = POINT - measured.mean(axis=0)
    return {"torsion_pt": Expect(a[:, 2] * dx * dy, "array", rtol=1e-6, unit="mm", mistakes=(
        Mistake(a[:, 2] * POINT[0] * POINT[1], "(I.1) takes the differences from fiducial 1, not the point's own coordinates."),
        Mistake(a[:, 2] * cx * cy, "(I.1) takes the differences from fiducial 1, not from the centre of the fiducials."),
        Mistake(np.asarray(T.apply(POINT[None, :]))[0] - POINT, "that is the whole correction; the task asks for the part of the xy term."),
    ))}


#: Task 3: the lens and the size of the correction asked for (mm)
C3, SIZE = -4e-9, 0.005


@register("11.3")
def _t3():
    # |c3| r^3 = SIZE, found on the library's correction along a radius (bisection), not by the short formula
    lo, hi = 1.0, 1000.0
    for _ in range(200):
        mid = (lo + hi) / 2
        dr = np.hypot(*radial_distortion_correction([[mid, 0.0]], c3=C3)[0])
        lo, hi = (mid, hi) if dr < SIZE else (lo, mid)
    r = (lo + hi) / 2
    return {"r_5um": Expect(r, rtol=1e-6, unit="mm", mistakes=(
        Mistake((SIZE / abs(C3)) ** 0.5, "the radial correction grows like r^3 (c3 r^3), not r^2."),
        Mistake((0.005e-3 / abs(C3)) ** (1 / 3), "5 micrometres are 0.005 mm."),
    ))}


#: Tasks 4 and 5: a normal-angle pair and its lens (the chapter's pair is b = 90, d = 80, c = 152 mm)
PAIR = (92.0, 92.0, 210.0)
LENS = {"c3": -2e-9}


def _hallert_dbz_dphi(b, d, h):
    p = distortion_y_parallaxes(b, d, h, **LENS)
    return (h / (2 * d) * (p["53"] - p["13"]), h / (2 * d * b) * (p["51"] - p["53"] - p["11"] + p["13"]))


#: Task 4: the dphi that Hallert's (4) is to report (rad)
DPHI_TARGET = -1e-4


def _dphi_of(c3):
    b, d, h = PAIR
    p = distortion_y_parallaxes(b, d, h, c3=c3)
    return h / (2 * d * b) * (p["51"] - p["53"] - p["11"] + p["13"])


@register("11.4")
def _t4():
    lo, hi = -1e-7, 0.0                      # dphi grows with |c3|: bisection on the parallaxes themselves
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if _dphi_of(mid) < DPHI_TARGET else (lo, mid)
    c3 = (lo + hi) / 2
    return {"c3_needed": Expect(c3, rtol=1e-3, mistakes=(
        Mistake(LENS["c3"] * _dphi_of(LENS["c3"]) / DPHI_TARGET, "the ratio is upside down: c3 grows with the dphi it is to cause."),
    ))}


#: Task 5: the pair whose ratio dbz / dphi is asked (b, d, h in mm): a narrower base than PAIR
NARROW = (83.0, 92.0, 210.0)


@register("11.5")
def _t5():
    dbz, dphi = _hallert_dbz_dphi(*NARROW)
    ratio = dbz / dphi
    here = _hallert_dbz_dphi(*PAIR)
    return {"ratio": Expect(ratio, rtol=1e-6, mistakes=(
        Mistake(1 / ratio, "that is dphi / dbz, the ratio upside down."),
        Mistake(here[0] / here[1], f"that is the ratio of the pair of Task 4 (b = d = {PAIR[0]:g} mm); the task asks for "
                                   f"the pair with b = {NARROW[0]:g} mm. Which of b and d does your formula hold?"),
    ))}
