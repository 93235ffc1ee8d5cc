"""The least-squares solver of the relative orientation (Molnár (1.9), (1.21)), several starts.

Damped Gauss-Newton (Levenberg-Marquardt) on the observation equation (1.9) of every
point with the full Jacobian of :func:`numphot.stereogram.jacobian_1_9`: the rotation is
updated by turning the transformed photograph, ``A <- R(domega, dphi, dkappa) A``, and
``tan_tau, tan_nu`` enter linearly (for fixed angles they are solved exactly). Each start
(``"zero"``, ``"initial"``, ``"linear"`` -- the Gauss-Newton solution from the first
start --, the closed-form ``"eight-point"`` and ``"five-point"`` solutions of
:mod:`numphot.essential`, or given angles) runs until the scaled gradient vanishes; the
stationary point with the lowest ``v^T P v`` wins. By default the closed-form starts run
only when no earlier start fits the points to measuring precision
(:func:`_clearly_global`). Called through
:func:`numphot.orientation.relative_orientation` with ``method="lsq"``.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from ._stereo_checks import _check_tol_iter, _initial_angles, _validate
from ._validate import positive
from .adjust import Adjustment, _factorize, _finish, adjust
from .essential import _closed_form_rotations
from .orientation_results import (SIGMA_PRIOR, SIGMA_WARN, TAN_WARN, V_EXACT, Attempt, ConvergenceError,
                                  ImplausibleOrientationWarning, IterationStep, RelativeOrientation,
                                  _scaled_condition, _vfloor, _weak_geometry_error)
from .stereogram import UNKNOWNS, _RESIDUALS, _rot, _transform


#: Largest rotation step (radians) of one damped iteration; larger steps are damped further.
MAX_STEP = 0.5
#: Initial Levenberg-Marquardt damping, relative to the diagonal of the normal equations.
LAMBDA0 = 1e-6
_LAMBDA_MAX = 1e10
_posv = lapack.dposv
#: Relative noise of a computed sum of squares near the solution (cancellation in v).
_S_NOISE = 1e-10


@dataclass
class _Run:
    """Outcome of one damped least-squares run (internal)."""

    start: str
    ok: bool
    A: np.ndarray
    tan_tau: float
    tan_nu: float
    S: float
    J: np.ndarray | None
    v: np.ndarray | None
    xt: np.ndarray | None
    yt: np.ndarray | None
    iterations: int
    history: list
    gradient: float
    reason: str = ""
    cause: str = ""
    first_step_damped: bool = False
    gn_first: np.ndarray | None = None    # rows [N | g] of the first iteration


def _lm_run(x1, y1, x2, y2, c, w, A, start, *, tol, max_iter, system, gtol, vfloor, vround=None):
    """Levenberg-Marquardt on (1.9) from the rotation ``A``; ``w`` whitens (vector or matrix)."""
    f = _RESIDUALS[system]
    full = w is not None and w.ndim == 2
    separable = system == "first"

    def evaluate(A, tt, tn):
        t = _transform(A, x2, y2, c)
        if t is None:
            return None
        xt, yt = t
        if separable:
            # (1.9) is linear in tan_tau, tan_nu: take their best values for this rotation
            # (variable projection), which keeps the iteration out of the curved valleys
            tt, tn = _best_tans(x1, y1, xt, yt, c, w, tt, tn)
        J, v = f(x1, y1, xt, yt, c, tt, tn)
        if w is None:
            Jw, vw = J, v
        elif full:
            Jw, vw = w @ J, w @ v
        else:
            Jw, vw = J * w[:, None], v * w
        NG = Jw.T @ np.column_stack([Jw, vw])                 # rows [N | g]
        return J, v, xt, yt, NG, NG.tolist(), float(vw @ vw), tt, tn

    if separable and w is None:                 # the common case, fused (same formulas)
        U = np.array([x2, y2, np.full(len(x2), -c)])
        ic = 1.0 / c
        n_ = len(x1)
        x1c, y1c = x1 * ic, y1 * ic
        XY1C = np.array([x1c, y1c])
        YX1C = XY1C[::-1].copy()                # rows y'/c, x'/c
        KOFF = np.array([[1.0], [0.0]])         # the offsets 1 and tan_nu of k1, k2
        mc = -c

        def evaluate(A, tt, tn):                # noqa: F811 - replaces the general one
            P = A @ U
            Z = P[2]
            if not Z.max() < 0:
                return None
            T = P[:2] * (mc / Z)                        # rows x''_t, y''_t
            xt = T[0]
            yt = T[1]
            # rows: the five Jacobian columns, then v; one product gives N, g and v.v
            E = np.empty((6, n_))
            b3, b4, a = E[3], E[4], E[5]
            YX = YX1C * T                               # rows y' x''_t / c, x' y''_t / c
            np.subtract(YX[1], YX[0], out=b3)           # (x' y''_t - x''_t y') / c
            np.subtract(x1, xt, out=b4)
            np.subtract(yt, y1, out=a)
            Bt = E[3:]
            K = (Bt @ Bt.T).tolist()                    # [[b3.b3, b3.b4, b3.a], [., b4.b4, b4.a], ...]
            (n11, n12, m1), (_, n22, m2) = K[0], K[1]
            r1, r2 = -m1, -m2
            det = n11 * n22 - n12 * n12
            if det > 1e-12 * n11 * n22:
                tt, tn = (n22 * r1 - n12 * r2) / det, (n11 * r2 - n12 * r1) / det
            k = XY1C * tt                               # rows k1 = 1 + x' tan_tau / c, k2 = y' tan_tau / c + tan_nu
            KOFF[1, 0] = tn
            k += KOFF
            TC = T * ic                                 # rows x''_t / c, y''_t / c
            xy = xt * TC[1]
            SQ = T * TC
            SQ += c                                     # rows x''_t^2 / c + c, y''_t^2 / c + c
            E01 = E[:2]
            np.multiply(k, SQ[::-1], out=E01)           # k1 (c + y''^2/c), k2 (c + x''^2/c)
            E01 -= k[::-1] * xy                         # ... - k2 x''y''/c, - k1 x''y''/c
            KT = k * T
            np.add(KT[0], KT[1], out=E[2])              # k1 x''_t + k2 y''_t
            a += tt * b3 + tn * b4                      # v = (y''_t - y') + tan_tau b3 + tan_nu b4
            G = E @ E.T                                 # rows [N | g], then [g^T | v.v]
            rows = G.tolist()
            return E[:5].T, a, xt, yt, G, rows, rows[5][5], tt, tn

    tt = tn = 0.0
    ev = evaluate(A, tt, tn)
    if ev is None:
        return _Run(start, False, A, tt, tn, np.inf, None, None, None, None, 0, [], np.nan,
                    "a ray of the right photograph points upwards at this start", "divergence")
    J, v, xt, yt, NG, rows, S, tt, tn = ev
    lam = LAMBDA0
    history = []
    first_damped = False
    gnorm = np.nan
    n = len(x1)
    floor = vfloor * math.sqrt(n)
    first_system = None
    if vround is None:              # round-off level of the residuals: an exact fit below it
        vround = 1e-14 * max(c, float(np.abs(x1).max()), float(np.abs(x2).max()))
        if w is not None:
            vround *= vfloor / V_EXACT
    sqrt = math.sqrt
    for it in range(1, max_iter + 1):
        # the 5 x 5 bookkeeping in plain floats: numpy calls cost more than the arithmetic
        d0, d1, d2, d3, d4 = d = [r[i] if r[i] > 0 else 1e-300 for i, r in enumerate(rows[:5])]
        g0, g1, g2, g3, g4 = [r[5] for r in rows[:5]]
        gnorm = max(abs(g0) / sqrt(d0), abs(g1) / sqrt(d1), abs(g2) / sqrt(d2), abs(g3) / sqrt(d3),
                    abs(g4) / sqrt(d4)) / max(sqrt(S), floor)
        step = _damped_step(rows, d, lam)
        if it == 1:
            first_system = NG                             # the linearized solution, if needed
        s0, s1, s2, s3, s4 = step if step is not None else (math.inf,) * 5
        big = max(abs(s0), abs(s1), abs(s2))
        # = -(2 g.s + s.N.s)
        pred = (-(g0 * s0 + g1 * s1 + g2 * s2 + g3 * s3 + g4 * s4)
                + lam * (d0 * s0 * s0 + d1 * s1 * s1 + d2 * s2 * s2 + d3 * s3 * s3 + d4 * s4 * s4))
        stationary = gnorm <= gtol
        biggest = max(big, abs(s3), abs(s4))
        if (stationary and (biggest <= tol or pred <= 1e-15 * max(S, 1e-300))
                or S <= n * vround ** 2 and biggest <= max(tol, 1e-10)):
            history.append(_step(it, 0.0, 0.0, 0.0, A, tt, tn, S, n, lam, gnorm, True))
            return _Run(start, True, A, tt, tn, S, J, v, xt, yt, it, history, gnorm,
                        first_step_damped=first_damped, gn_first=first_system)
        accepted = False
        if big <= MAX_STEP:                                # False for NaN, inf
            An = _rot(s0, s1, s2) @ A
            ttn, tnn = tt + s3, tn + s4
            evn = evaluate(An, ttn, tnn)
            # accept a decrease; where the predicted decrease is below the noise of the sum of
            # squares (cancellation in v: about 1e-11 S), a change within that noise too
            tiny = pred <= _S_NOISE * S
            if evn is not None and pred > 0 and (evn[6] <= S or tiny and evn[6] <= S * (1 + _S_NOISE)):
                rho = (S - evn[6]) / pred
                if rho > 1e-4 or tiny:
                    accepted = True
        if accepted:
            A = An
            J, v, xt, yt, NG, rows, S, tt, tn = evn
            lam = lam * max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3) if rho < 0.75 else lam / 10.0
            lam = max(lam, 1e-14)
            history.append(_step(it, s0, s1, s2, A, tt, tn, S, n, lam, gnorm, True))
        else:
            if it == 1:
                first_damped = True
            lam = max(lam * 10.0, 1e-8)
            history.append(_step(it, 0.0, 0.0, 0.0, A, tt, tn, S, n, lam, gnorm, False))
            if lam > _LAMBDA_MAX:
                return _Run(start, False, A, tt, tn, S, J, v, xt, yt, it, history, gnorm,
                            "every step, however short, raised the sum of squares (the damping "
                            f"reached {lam:.0e}), so no better point could be found from here",
                            "stall", first_damped, first_system)
    return _Run(start, False, A, tt, tn, S, J, v, xt, yt, max_iter, history, gnorm,
                f"no stationary point within max_iter={max_iter} iterations", "iterations",
                first_damped, first_system)


def _damped_step(rows, d, lam):
    """The step ``s`` of ``(N + lam D) s = -g`` (5 x 5) by Cholesky, in plain floats; None if not definite.

    ``rows``: the rows ``[N_j0 ... N_j4, g_j]`` of the normal equations (the upper triangle
    of N is read); ``d``: the diagonal D of N. The operations and their order are those of
    the batch solver's :func:`numphot.orientation_batch._chol` and ``_chol_solve``, so one
    pair gets the same steps alone and in a batch; unrolled, because a LAPACK call for a
    5 x 5 system costs more than its arithmetic.
    """
    sqrt = math.sqrt
    (n00, n01, n02, n03, n04, g0), (_, n11, n12, n13, n14, g1), (_, _, n22, n23, n24, g2), \
        (_, _, _, n33, n34, g3), (_, _, _, _, n44, g4) = rows[:5]
    d0, d1, d2, d3, d4 = d
    s = n00 + lam * d0
    if not s > 0:
        return None
    l00 = sqrt(s)
    l10, l20, l30, l40 = n01 / l00, n02 / l00, n03 / l00, n04 / l00
    s = n11 + lam * d1 - l10 * l10
    if not s > 0:
        return None
    l11 = sqrt(s)
    l21 = (n12 - l20 * l10) / l11
    l31 = (n13 - l30 * l10) / l11
    l41 = (n14 - l40 * l10) / l11
    s = n22 + lam * d2 - l20 * l20 - l21 * l21
    if not s > 0:
        return None
    l22 = sqrt(s)
    l32 = (n23 - l30 * l20 - l31 * l21) / l22
    l42 = (n24 - l40 * l20 - l41 * l21) / l22
    s = n33 + lam * d3 - l30 * l30 - l31 * l31 - l32 * l32
    if not s > 0:
        return None
    l33 = sqrt(s)
    l43 = (n34 - l40 * l30 - l41 * l31 - l42 * l32) / l33
    s = n44 + lam * d4 - l40 * l40 - l41 * l41 - l42 * l42 - l43 * l43
    if not s > 0:
        return None
    l44 = sqrt(s)
    y0 = -g0 / l00                                  # forward: L y = -g
    y1 = (-g1 - l10 * y0) / l11
    y2 = (-g2 - l20 * y0 - l21 * y1) / l22
    y3 = (-g3 - l30 * y0 - l31 * y1 - l32 * y2) / l33
    y4 = (-g4 - l40 * y0 - l41 * y1 - l42 * y2 - l43 * y3) / l44
    x4 = y4 / l44                                   # back: L^T s = y
    x3 = (y3 - l43 * x4) / l33
    x2 = (y2 - l32 * x3 - l42 * x4) / l22
    x1 = (y1 - l21 * x2 - l31 * x3 - l41 * x4) / l11
    x0 = (y0 - l10 * x1 - l20 * x2 - l30 * x3 - l40 * x4) / l00
    return x0, x1, x2, x3, x4


def _angles(A):
    """``angles_from_matrix`` for a rotation known to be valid (inner loops, no checks)."""
    (a00, a01, a02), (_, _, a12), (_, _, a22) = A.tolist()      # plain floats: no numpy scalars
    return (math.atan2(-a12, a22), math.asin(max(-1.0, min(1.0, a02))), math.atan2(-a01, a00))


def _best_tans(x1, y1, xt, yt, c, w, tt, tn):
    """Least-squares ``tan_tau, tan_nu`` of (1.9) for fixed transformed coordinates.

    (1.9) reads ``v = (y''_t - y') + tan_tau (x' y''_t - x''_t y')/c + tan_nu (x' - x''_t)``;
    returns the previous values when the two columns are (nearly) dependent.
    """
    b3 = (x1 * yt - xt * y1) * (1.0 / c)
    b4 = x1 - xt
    a = yt - y1
    if w is not None:
        if w.ndim == 2:
            b3, b4, a = w @ b3, w @ b4, w @ a
        else:
            b3, b4, a = b3 * w, b4 * w, a * w
    n11, n12, n22 = float(b3 @ b3), float(b3 @ b4), float(b4 @ b4)
    r1, r2 = -float(b3 @ a), -float(b4 @ a)
    det = n11 * n22 - n12 * n12
    if not det > 1e-12 * n11 * n22:
        return tt, tn
    return (n22 * r1 - n12 * r2) / det, (n11 * r2 - n12 * r1) / det


def _step(it, d0, d1, d2, A, tt, tn, S, n, lam, gnorm, accepted):
    """One :class:`IterationStep` (increments ``d0, d1, d2`` and the other numbers as floats)."""
    (a00, a01, a02), (_, _, a12), (_, _, a22) = A.tolist()
    return IterationStep(it, d0, d1, d2, math.atan2(-a12, a22), math.asin(max(-1.0, min(1.0, a02))),
                         math.atan2(-a01, a00), float(tt), float(tn), math.sqrt(S / n), float(lam),
                         float(gnorm), bool(accepted))


def _whitening(P, n):
    """``None`` (unit weights), sqrt of a weight vector, or the upper Cholesky factor of P."""
    if P is None:
        return None
    Pa = np.asarray(P, float)
    if Pa.ndim == 1:
        if Pa.shape != (n,) or not np.all(np.isfinite(Pa)) or np.any(Pa <= 0):
            adjust(np.eye(n, 1) + 1.0, np.zeros(n), Pa)      # raises the adjust message for P
        return np.sqrt(Pa)
    if Pa.ndim == 2 and Pa.shape == (n, n) and np.all(np.isfinite(Pa)):
        try:
            return np.linalg.cholesky(0.5 * (Pa + Pa.T)).T
        except np.linalg.LinAlgError:
            pass
    adjust(np.eye(n, 1) + 1.0, np.zeros(n), Pa)              # raises the adjust message for P
    raise ValueError("P must be a vector of positive weights or a positive definite matrix (n, n).")


def _linear_start(run, A0):
    """Second start: the undamped Gauss-Newton (linearized) solution from the first start."""
    if run.gn_first is None:
        return None
    NG = run.gn_first
    _, step, info = _posv(NG[:5, :5], -NG[:5, 5])
    if info or not np.all(np.isfinite(step)):
        return None
    dq = np.clip(step[:3], -MAX_STEP, MAX_STEP)
    return _rot(*dq) @ A0


#: Condition number above which the closed-form starts always run: the sum of squares is
#: so flat along one direction (points near a critical surface) that distinct minima can
#: lie within the measuring errors of each other.
COND_CLEAR = 200.0


def _clearly_global(run, n, sigma):
    """The cheap test that spares the closed-form starts (see :func:`_solve_lsq`).

    A stationary point whose ``sigma0 = sqrt(S / (n - 5))`` is at most twice the a-priori
    ``sigma`` of one y-parallax, with a base within 45 degrees of the x axis, fits the
    points to measuring precision: another minimum can be lower only by an amount within
    the errors -- unless the geometry is near-critical, which the caller tests with the
    condition number (:data:`COND_CLEAR`). A worse valley leaves residuals of the size of
    the orientation error.
    """
    if not run.ok or n <= 5:
        return run.ok and n <= 5 and run.S <= 1e-20 * n
    return (run.S <= (n - 5) * (2.0 * sigma) ** 2 and abs(run.tan_tau) <= TAN_WARN
            and abs(run.tan_nu) <= TAN_WARN)


def _run_from(x1, y1, x2, y2, c, w, A_s, name, *, tol, max_iter, system, gtol, vfloor, vround=None):
    """One start; when it runs out of iterations while still descending, up to 9 x more."""
    r = _lm_run(x1, y1, x2, y2, c, w, A_s, name, tol=tol, max_iter=max_iter, system=system, gtol=gtol,
                vfloor=vfloor, vround=vround)
    if r.cause == "iterations" and r.history and np.isfinite(r.S):
        r2 = _lm_run(x1, y1, x2, y2, c, w, r.A, name, tol=tol, max_iter=9 * max_iter, system=system,
                     gtol=gtol, vfloor=vfloor, vround=vround)
        r2.iterations += r.iterations
        r2.history = r.history + r2.history
        r2.first_step_damped, r2.gn_first = r.first_step_damped, r.gn_first
        if r2.cause == "iterations":
            r2.reason = (f"no stationary point within {r2.iterations} iterations (max_iter={max_iter}, "
                         "extended 10 x)")
        r = r2
    return r


def _solve_lsq(left, right, c, *, initial, tol, max_iter, P, names, system, starts, cond_limit, gtol,
               sigma=None):
    left, right, c, names = _validate(left, right, c, names)
    tol, max_iter = _check_tol_iter(tol, max_iter)
    cond_limit = positive(cond_limit, "cond_limit")
    gtol = positive(gtol, "gtol")
    sig = SIGMA_PRIOR if sigma is None else positive(sigma, "sigma", "standard deviation in mm")
    n = len(left)
    w = _whitening(P, n)
    x1, y1 = left[:, 0].copy(), left[:, 1].copy()
    x2, y2 = right[:, 0].copy(), right[:, 1].copy()
    vfloor = _vfloor(P)
    # round-off level of the residuals (an exact fit below it), the same for every start
    vround = 1e-14 * max(c, float(np.abs(x1).max()), float(np.abs(x2).max()))
    if w is not None:
        vround *= vfloor / V_EXACT
    ang0 = _initial_angles(initial)
    first = "initial" if initial is not None else "zero"
    plan = _plan_starts(starts, first)
    A0 = np.eye(3) if initial is None else _rot(*ang0)
    kw = dict(tol=tol, max_iter=max_iter, system=system, gtol=gtol, vfloor=vfloor, vround=vround)
    runs = []
    at_best = None
    for name, ang in plan:
        if name == "linear":
            if not runs:
                continue
            if starts == "auto" and runs[0].ok and not runs[0].first_step_damped:
                continue              # the first start's first step *was* the linearized solution
            A_s = _linear_start(runs[0], A0)
            if A_s is None:
                continue
        elif name == "closed-form":
            # auto: only when the best start so far is not clearly the global minimum
            good = [r for r in runs if r.ok]
            if starts == "auto" and good:
                best = _select(good, n, c, left, right)
                at_best = (best, *_adjust_at(best, P, n))
                if _clearly_global(best, n, sig) and at_best[2] <= COND_CLEAR:
                    continue
            for cname, A_c in _closed_form_rotations(left, right, c):
                runs.append(_run_from(x1, y1, x2, y2, c, w, A_c, cname, **kw))
            continue
        elif ang is None:
            A_s = A0
        else:
            A_s = _rot(*ang)
        runs.append(_run_from(x1, y1, x2, y2, c, w, A_s, name, **kw))
    good = [r for r in runs if r.ok]
    if not good:
        raise _failure(runs, tol, max_iter)
    best = _select(good, n, c, left, right)
    adj, cond = at_best[1:] if at_best is not None and at_best[0] is best else _adjust_at(best, P, n)
    if adj is None or not (cond <= cond_limit):
        Jw = best.J if w is None else (w @ best.J if w.ndim == 2 else best.J * w[:, None])
        raise _weak_geometry_error(cond, _scaled_condition(Jw, direction=True)[1], cond_limit,
                                   best.history)
    right_t = np.column_stack([best.xt, best.yt])
    om, ph, ka = _angles(best.A)
    attempts = tuple(_attempt(r) for r in runs)
    _warn_if_implausible(best, n, sigma, attempts)
    return RelativeOrientation(om, ph, ka, best.tan_tau, best.tan_nu, best.v.copy(), best.iterations,
                               best.history, adj, c, right_t, names, system, method="lsq",
                               start=best.start, stationary=True, gradient=best.gradient, cond=cond,
                               attempts=attempts)


def _select(good, n, c, left, right):
    """The stationary point returned: the lowest sum of squares, a real base preferred.

    A minimum with a base more than 45 degrees off the x axis is no stereo pair: it wins
    only when there is no other (it stays in the attempts); a later start wins only with a
    clearly lower sum of squares (not by round-off).
    """
    real = [r for r in good if abs(r.tan_tau) <= TAN_WARN and abs(r.tan_nu) <= TAN_WARN]
    good = real or good
    best = good[0]
    if len(good) > 1:
        s_round = n * (1e-14 * max(c, float(np.abs(left).max()), float(np.abs(right).max()))) ** 2
        for r in good[1:]:
            if r.S < best.S * (1 - _S_NOISE) - s_round:
                best = r
    return best


def _adjust_at(best, P, n):
    """The linearized adjustment at a stationary point and its condition number (inf: rank deficient).

    With unit weights only the condition number is computed here (the QR of the scaled
    Jacobian); ``x, Qxx``, ``Qvv`` and the rest follow from the same factorization on first
    use (:class:`_LazyAdjustment`), unless the redundancy is zero (its warning comes now).
    """
    # v = A x - l at x = (0, 0, 0, tan_tau, tan_nu): l = y' - y''_t for (1.9)
    l = best.J[:, 3] * best.tan_tau + best.J[:, 4] * best.tan_nu - best.v
    try:
        if P is None:                       # checked once above: the core of adjust
            f = _factorize(best.J, l, "none", np.ones(n), None, UNKNOWNS, np.inf, np.inf)
            return (_LazyAdjustment(f) if n > 5 else _finish(f, stacklevel=5)), f.cond
        adj = adjust(best.J, l, P, names=UNKNOWNS, cond_limit=np.inf, cond_warn=np.inf)
        return adj, adj.cond    # |R|_1 |R^-1|_1 of the QR of the scaled (whitened) Jacobian
    except ValueError:          # rank deficient
        return None, float("inf")


class _LazyAdjustment(Adjustment):
    """An :class:`~numphot.adjust.Adjustment` finished on first use of any of its fields.

    The solver needs only the condition number of the adjustment at its solution; the
    solution, ``Qxx`` and the residual diagnostics come from the same QR factorization
    (:func:`numphot.adjust._finish`) when they are first read, with the same values.
    """

    def __init__(self, factored):           # noqa: D107 - the dataclass's fields come later
        object.__setattr__(self, "_factored", factored)
        object.__setattr__(self, "cond", factored.cond)

    def __getattr__(self, name):            # only for attributes not there yet
        f = self.__dict__.get("_factored")
        if f is None or name.startswith("__"):
            raise AttributeError(name)
        self.__dict__.update(_finish(f).__dict__)
        del self.__dict__["_factored"]
        return getattr(self, name)


def _attempt(r):
    el = (*_angles(r.A), float(r.tan_tau), float(r.tan_nu)) if r.ok else (float("nan"),) * 5
    return Attempt(r.start, bool(r.ok), float(r.S), int(r.iterations), bool(r.ok), el)


def _warn_if_implausible(best, n, sigma, attempts):
    """:class:`ImplausibleOrientationWarning` for residuals or a base no photograph gives."""
    sig = SIGMA_PRIOR if sigma is None else float(sigma)
    s0 = math.sqrt(best.S / (n - 5)) if n > 5 else 0.0
    why = []
    if s0 > SIGMA_WARN * sig:
        why.append(f"sigma0 = {s0:.3g} is {s0 / sig:.0f} times the a-priori sigma = {sig:g} (in the unit of the "
                   "coordinates)"
                   f"{' (the default; give sigma=...)' if sigma is None else ''}")
    if max(abs(best.tan_tau), abs(best.tan_nu)) > TAN_WARN:
        why.append(f"tan_tau = {best.tan_tau:.3g}, tan_nu = {best.tan_nu:.3g}: the base is more than "
                   "45 degrees off the x axis, which no stereo pair has")
    if not why:
        return
    minima = sorted({float(f"{a.S:.3g}") for a in attempts if a.success})  # the distinct minima, as printed
    warnings.warn(
        "the relative orientation is a least-squares minimum but not a plausible one: " + "; ".join(why)
        + ". Likely causes: a blunder (error_and_trial_relative_orientation, data snooping), wrong units "
        "(coordinates, c and sigma must be in one unit: mm unless you say otherwise), mixed-up point numbers, or another minimum (the minima "
        f"found have sum of squares {', '.join(f'{S:.3g}' for S in minima[:5])}; see "
        "result.attempts; try initial=(omega, phi, kappa)).", ImplausibleOrientationWarning,
        stacklevel=4)


def _plan_starts(starts, first):
    if starts == "auto":
        return [(first, None), ("linear", None), ("closed-form", None)]
    if isinstance(starts, str):
        starts = (starts,)
    try:
        items = list(starts)
    except TypeError:
        raise TypeError(f"starts must be 'auto' or a sequence of 'zero', 'initial', 'linear' or "
                        f"(omega, phi, kappa); got {starts!r}.") from None
    plan = []
    for s in items:
        if isinstance(s, str):
            if s not in ("zero", "initial", "linear", "closed-form"):
                raise ValueError(f"unknown start {s!r}; use 'zero', 'initial', 'linear', 'closed-form' "
                                 "or (omega, phi, kappa) in radians.")
            plan.append((s, np.zeros(3) if s == "zero" else None))
        else:
            try:
                plan.append(("given", _initial_angles(s)))
            except (TypeError, ValueError) as exc:
                raise type(exc)(f"each start in starts must be 'zero', 'initial', 'linear' or "
                                f"(omega, phi, kappa) in radians; {exc}") from None
    if not plan:
        raise ValueError("starts must name at least one start.")
    return plan


def _failure(runs, tol, max_iter):
    """The error for a solve in which no start reached a stationary point."""
    last = max(runs, key=lambda r: len(r.history))
    h = last.history
    if len(h) >= 2:
        dtt = abs(h[-1].tan_tau - h[-2].tan_tau)
        dtn = abs(h[-1].tan_nu - h[-2].tan_nu)
    else:
        dtt = dtn = float("nan")
    inc = (f"last increments {h[-1].domega:.2e}, {h[-1].dphi:.2e}, {h[-1].dkappa:.2e} rad, "
           f"change of tan_tau {dtt:.2e}, of tan_nu {dtn:.2e}" if h else "no iteration")
    tried = "; ".join(dict.fromkeys(f"start {r.start!r}: {r.reason or 'converged'}" for r in runs))
    if any(r.cause == "divergence" for r in runs) and all(r.cause in ("divergence", "stall") for r in runs):
        advice = ("Give initial values near the solution (initial=(omega, phi, kappa) in radians) "
                  "or check the point numbers and blunders.")
        kind = "diverged"
    elif last.cause == "stall":
        advice = "Look for blunders (error_and_trial_relative_orientation) or add points."
        kind = "stalled"
    else:
        S = [s.rms_v for s in h[-5:]]
        slow = len(S) >= 2 and S[0] > 0 and (S[0] - S[-1]) / S[0] < 1e-3
        advice = ("The sum of squares hardly changes any more while the gradient is not zero: the "
                  "geometry is weak along one direction; add points or relief rather than "
                  "iterations." if slow else
                  "It was still improving: a larger max_iter may help, or better initial values.")
        kind = "did not converge"
    return ConvergenceError(
        f"relative orientation {kind} ({tried}); {inc}, scaled gradient {last.gradient:.2e} "
        f"(tolerance tol={tol:g}); see the attribute .history. {advice}", h, cause=last.cause)
