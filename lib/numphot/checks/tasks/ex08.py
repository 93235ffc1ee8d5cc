"""Exercise 08 · solving the relative orientation: Molnár's iteration (1.21), the model (1.22), Q_vv."""
from functools import cache

import numpy as np

from numphot import stereogram as st
from numphot.orientation import relative_orientation, relor_sample
from numphot.rotation import project, rotation_matrix
from numphot.checks._core import Expect, Mistake, register
from numphot.checks._lsq import qvv as _qvv


@cache
def data():
    d = relor_sample()
    names, left, right, c = d["names"], d["left"], d["right"], d["c"]
    ro = relative_orientation(left, right, c, names=names, method="molnar")   # the iteration of Tasks 1-2
    return list(names), np.asarray(left, float), np.asarray(right, float), float(c), ro


#: Task 1: the angles (omega, phi, kappa; rad) the operator set before the first iteration
START = (0.005, -0.005, 0.010)


@register("08.1")
def _t1():
    names, left, right, c, ro = data()
    rt1 = project(rotation_matrix(*START), right, c)
    A, l = st.observation_equations(left, rt1, c)
    A0, l0 = st.observation_equations(left, right, c)
    x1 = np.linalg.lstsq(A, l, rcond=None)[0]
    v1 = A @ x1 - l
    # (1.9) itself after the increments are added: the nonlinear misfit, not the step's residuals
    rt2 = project(rotation_matrix(*(np.asarray(START) + x1[:3])), right, c)
    after = st.residuals_1_9(left, rt2, c, x1[3], x1[4])
    return {
        "A1": Expect(A, "array", rtol=1e-9, atol=1e-12, mistakes=(
            Mistake(A0, "that is (1.21) for the untransformed right photograph; transform it by the start angles first."),
        )),
        "l1": Expect(l, "array", rtol=1e-9, atol=1e-12, mistakes=(
            Mistake(-l, "the absolute term of (1.21) is y' - y''_t (left minus right)."),
            Mistake(l0, "that is y' - y'' of the untransformed right photograph; transform it by the start angles first."),
        )),
        "v1": Expect(v1, "array", rtol=1e-9, atol=1e-13, unit="mm", mistakes=(
            Mistake(A0 @ np.linalg.lstsq(A0, l0, rcond=None)[0] - l0,
                    "those are the residuals of the first step from zero angles; start from the operator's setting."),
            Mistake(after, "those are the y-parallaxes (1.9) left once the increments are added to the start; the "
                           "task asks for the residuals v1 = A1 x1 - l1 of the linear step itself."),
            Mistake(np.asarray(ro.v, float), "those are the residuals at the end of the iteration; the task asks for "
                                             "those of its first step."),
        )),
    }


@register("08.2")
def _t2():
    names, left, right, c, ro = data()
    return {
        "elements": Expect(np.asarray(ro.elements, float), "array", rtol=1e-8, atol=1e-11),
        "n_iter": Expect(int(ro.iterations), "int"),
    }


@register("08.3")
def _t3():
    names, left, right, c, ro = data()
    xy0, rt = st.normal_stereogram(ro, left, right)
    px0 = left[:, 0] - xy0[:, 0]
    m = st.default_Bx(px0) / px0
    py0 = left[:, 1] - xy0[:, 1]
    return {
        "px0": Expect(px0, "array", rtol=1e-9, mistakes=(
            Mistake(left[:, 0] - rt[:, 0], "that is x' - x''_t; the horizontal parallax of the normal stereogram uses x''_0 (1.14)."),
        )),
        "gap": Expect(m * py0, "array", rtol=1e-6, atol=1e-12, unit="mm", mistakes=(
            Mistake(py0, "that is y' - y''_0 in the photograph; in the model it is scaled by m = Bx / px0."),
            Mistake(m * py0 / 2, "the rays pass each other at the whole distance m (y' - y''_0); (1.22) puts the point halfway."),
        )),
    }


#: Task 4: the point read a second time; the new reading joins as a seventh row of (1.21)
READ_AGAIN = "a"


@register("08.4")
def _t4():
    names, left, right, c, ro = data()
    A, _ = st.observation_equations(left, ro.right_t, c)
    k = names.index(READ_AGAIN)
    A7 = np.vstack([A, A[k]])
    n, u = A7.shape
    Q, Q6 = _qvv(A7), _qvv(A)                      # Q6: the library's ro.adjustment.Qvv of the six readings
    rank = int(np.linalg.matrix_rank(Q, tol=1e-10))
    six = (f"that is the redundancy of the six single readings (ro.adjustment.r); the second reading of "
           f"{READ_AGAIN} adds a seventh row.")
    return {
        "predict_rank": Expect(n - u, "int", mistakes=(
            Mistake(n, "Qvv is n x n, but its rank is the redundancy r = n - u."),
            Mistake(u, "that is the number of unknowns u; the rank of Qvv is r = n - u."),
            Mistake(n - 1 - u, six),
        )),
        "q_diag": Expect(np.diag(Q), "array", rtol=1e-6, atol=1e-10, mistakes=(
            Mistake(1 - np.diag(Q), "these are the diagonal elements of the hat matrix H; Qvv = I - H."),
            Mistake(np.append(np.diag(Q6), np.diag(Q6)[k]),
                    "those are the cofactors of the six single readings (ro.adjustment.Qvv) with a's repeated; build "
                    "Qvv from the seven rows."),
        )),
        "rank_Qvv": Expect(rank, "int", mistakes=(
            *(Mistake(r, "with numpy's default tolerance rounding errors count as rank: use tol=1e-10 as the task says.")
              for r in {int(np.linalg.matrix_rank(Q))} - {rank}),
            Mistake(n - 1 - u, six),
        )),
        # the residuals a blunder in the second reading alone leaves, v = nabla Q[:, j] (Molnar 2.2), over its own
        "ratio": Expect(Q[:, -1] / Q[-1, -1], "array", rtol=1e-6, atol=1e-9, mistakes=(
            Mistake(Q[:, k] / Q[k, k], f"that is the column of the first reading of {READ_AGAIN}; the blunder is in "
                                       "the second one, the seventh row."),
            Mistake(-Q[:, -1] / Q[-1, -1], "the residuals of a positive blunder keep the sign of Qvv: v = nabla Q[:, j]."),
        )),
    }
