"""Exercise 09 · model coordinates and strip formation (Molnár 1.22-1.23, App. III, V)."""
from functools import cache

import numpy as np

from numphot.checks._core import Expect, Mistake, register
from numphot.simulate import strip as simulate_strip
from numphot.strip_orientation import orient_strip


@cache
def data():
    sim = simulate_strip(4, seed=30, sigma_x=0.1, sigma_y=0.007, base_variation=0.0, jitter=0.0)
    oriented = orient_strip(sim, sim.c)
    con = oriented.formation.connections[1]
    names, P_strip, _ = oriented.formation.pass_point_table(1)
    model2 = dict(zip(*oriented.models[1], strict=True))
    P_model = np.array([model2[n] for n in names])
    return con, np.asarray(P_strip, float), P_model


def _scale(Ps, Pm, k):
    """The scale of (1.23.b) from coordinate k about the gravity centres."""
    dm, ds = Pm[:, k] - Pm[:, k].mean(), Ps[:, k] - Ps[:, k].mean()
    return float((dm @ ds) / (dm @ dm))


@register("09.1")
def _t1():
    con, Ps, Pm = data()
    dy_m, dy_s = Pm[:, 1] - Pm[:, 1].mean(), Ps[:, 1] - Ps[:, 1].mean()
    D = np.asarray(con.discrepancies)
    return {
        "m": Expect(con.m, rtol=1e-10, mistakes=(
            Mistake(1 / con.m, "that is the scale upside down: m takes model 2 into the strip system."),
            Mistake(float((Pm[:, 1] @ Ps[:, 1]) / (Pm[:, 1] @ Pm[:, 1])), "use the coordinates about the gravity centres, not the raw ones."),
            Mistake(float((dy_m @ dy_s) / (dy_s @ dy_s)), "divide by the square sum of the model-2 coordinates, not of the strip ones."),
        )),
        "X0": Expect(con.shift, "array", rtol=1e-9, atol=1e-9),
        "D": Expect(con.discrepancies, "array", rtol=1e-8, atol=1e-9),
        "rms": Expect(con.rms, "array", rtol=1e-8, mistakes=(
            Mistake(np.sqrt(np.sum(D**2, axis=0)), "divide the square sum by the number of points before the root."),
            Mistake(np.sqrt(np.sum(D**2, axis=0) / (len(D) - 1)), "the RMS divides by n, the number of points, not by n - 1."),
        )),
        "ratio": Expect(con.rms[2] / con.rms[0], rtol=1e-6, mistakes=(
            Mistake(con.rms[0] / con.rms[2], "that is the ratio upside down: RMS dZ over RMS dX."),
        )),
    }


@register("09.2")
def _t2():
    con, Ps, Pm = data()
    m_Z = _scale(Ps, Pm, 2)
    return {"m_Z": Expect(m_Z, rtol=1e-8, mistakes=(
        Mistake(1 / m_Z, "that is the scale upside down: it takes model 2 into the strip system."),
        Mistake(con.m, "that is the scale from Y of (1.23.b); take the same formula on Z."),
    ))}


@register("09.3")
def _t3():
    con, Ps, Pm = data()
    m_Z = _scale(Ps, Pm, 2)
    D = (Ps.mean(axis=0) - m_Z * Pm.mean(axis=0)) + m_Z * Pm - Ps
    return {"rms_Y_mZ": Expect(float(np.sqrt(np.mean(D[:, 1] ** 2))), rtol=1e-6, unit="mm", mistakes=(
        Mistake(float(con.rms[1]), "that is RMS dY of the connection with the scale from Y; connect with m_Z."),
        Mistake(float(np.sqrt(np.mean(D[:, 2] ** 2))), "that is RMS dZ; the task asks for the Y discrepancies."),
    ))}
