"""Relative orientation of many pairs at once (Molnár (1.9), (1.21), vectorized).

:func:`relative_orientation_batch` solves ``m`` pairs of the same number of points
together: the Levenberg-Marquardt iteration of :mod:`numphot.orientation_lsq` with the
5 x 5 normal equations of all pairs stacked in arrays (Cholesky by hand, in chunks of
:data:`BATCH_CHUNK` pairs), then ``Qxx`` and, if asked, ``Qvv`` (Molnár (2.2)) for all
of them. A pair that does not reach a stationary point is solved once more by the
single-pair solver, so the batch returns the same answers as a loop of
:func:`numphot.orientation.relative_orientation`, only faster.
"""
from __future__ import annotations

import functools
import math
import warnings

import numpy as np

from ._stereo_checks import _validate_batch
from ._validate import positive
from .molnar_iteration import _solve_molnar
from .orientation import _method_of
from .orientation_lsq import COND_CLEAR, LAMBDA0, MAX_STEP, _LAMBDA_MAX, _S_NOISE
from .orientation_results import (COND_LIMIT, GTOL, SIGMA_PRIOR, TAN_WARN, V_EXACT, BatchRelativeOrientation,
                                  ConvergenceError, ImplausibleOrientationWarning, WeakGeometryError,
                                  _scaled_condition, _weak_geometry_error)

__all__ = [
    "relative_orientation_batch",
]


# ----------------------------------------------------------------------------- batch
def _rowmax(a):
    """``a.max(axis=1)`` of a (k, u) array with few columns, column by column.

    NumPy reduces short rows one by one (about 50 ns a row); the elementwise maximum of
    the columns does the same in a few vector operations. NaN propagates as in ``max``.
    """
    return functools.reduce(np.maximum, a.T)


_ONES5 = np.ones(5)         # sums over the five unknowns as matrix-vector products


def _minus(a, terms):
    """``a - sum(x * y for x, y in terms)`` for arrays, one subtraction per term (no ``0 + ...``)."""
    it = iter(terms)
    x, y = next(it)
    t = a - x * y
    for x, y in it:
        t -= x * y
    return t


def _chol(M, diag=None):
    """Cholesky factors of a stack (k, u, u) of symmetric matrices, entry by entry (u small).

    Reads the upper triangle only (the batch solver fills no more); ``diag`` (k, u), if
    given, replaces the diagonal (the damped normal equations without a copy of ``M``).
    Returns the lower factor as a list of lists of (k,) arrays and a mask of the
    matrices that are positive definite (the others get NaN).
    """
    u = M.shape[-1]
    if diag is None:
        diag = np.einsum("kii->ki", M)
    L = [[None] * u for _ in range(u)]
    ok = np.ones(M.shape[0], bool)
    for j in range(u):
        s = _minus(diag[:, j], ((L[j][p], L[j][p]) for p in range(j))) if j else diag[:, 0]
        good = s > 0
        ok &= good
        d = np.sqrt(np.where(good, s, np.nan))
        L[j][j] = d
        for i in range(j + 1, u):
            t = _minus(M[:, j, i], ((L[i][p], L[j][p]) for p in range(j))) if j else M[:, j, i]
            L[i][j] = t / d
    return L, ok


def _chol_solve(L, b):
    """Solve ``L L^T x = b`` for stacks: L from :func:`_chol`, b (k, u)."""
    u = len(L)
    y = [None] * u
    for i in range(u):
        t = _minus(b[:, i], ((L[i][p], y[p]) for p in range(i))) if i else b[:, i]
        y[i] = t / L[i][i]
    x = [None] * u
    for i in reversed(range(u)):
        t = _minus(y[i], ((L[p][i], x[p]) for p in range(i + 1, u))) if i < u - 1 else y[i]
        x[i] = t / L[i][i]
    return np.stack(x, -1)


def _chol_inv_lower(L):
    """``L^-1`` (k, u, u) of the lower factors of :func:`_chol`."""
    u = len(L)
    k = L[0][0].shape[0]
    X = np.zeros((k, u, u))
    for j in range(u):
        X[:, j, j] = 1.0 / L[j][j]
        for i in range(j + 1, u):
            X[:, i, j] = -sum(L[i][p] * X[:, p, j] for p in range(j, i)) / L[i][i]
    return X


def _rot_stack(q):
    """Rotation matrices (k, 3, 3) of (1.1) for angles q (k, 3), without checks."""
    sn, cs = np.sin(q).T, np.cos(q).T               # one call each for the three angles
    a = _rotation_entries(None, None, None, sc=(*sn, *cs))
    R = np.empty((q.shape[0], 9))
    for i, ai in enumerate(a):
        R[:, i] = ai
    return R.reshape(-1, 3, 3)


def _pair_data(x1, y1, x2, y2, c):
    """What :func:`_eval_batch` reads of every pair, laid out for speed.

    ``Wl`` (4, k, n): the rows ``x', y', x'/c, y'/c`` (contiguous rows: fast elementwise
    arithmetic); ``U`` (k, 3, n): the image vectors ``(x'', y'', -c)`` of the right
    photograph (one stacked product turns them all).
    """
    k, n = x1.shape
    ic = 1.0 / c
    Wl = np.empty((4, k, n))
    Wl[0], Wl[1] = x1, y1
    np.multiply(x1, ic, out=Wl[2])
    np.multiply(y1, ic, out=Wl[3])
    U = np.empty((k, 3, n))
    U[:, 0], U[:, 1], U[:, 2] = x2, y2, -c
    return Wl, U


def _eval_batch(A, Wl, U, c, tt, tn):
    """(1.9) for a stack of rotations, as the single solver's fused evaluation.

    ``Wl, U`` from :func:`_pair_data`; ``A`` None for the unit matrix (every pair at the
    zero start: the rays are the image vectors). Returns ``E`` (6, k, n): the five Jacobian
    columns and ``v``; ``G`` (k, 6, 6) with ``G[k] = E[:, k] E[:, k]^T`` (its upper
    triangle; zeros below), which holds ``N = J^T J``, ``g = J^T v`` and ``v^T v``; the mask of valid rotations (every ray
    downwards) and the best ``tan_tau, tan_nu``.
    """
    x1, y1, x1c, y1c = Wl
    k = x1.shape[0]
    own = A is not None                             # P is a private array (not a view of U)
    if own:
        P = np.empty((3,) + x1.shape)
        np.matmul(A, U, out=P.transpose(1, 0, 2))   # the rays written as contiguous rows
    else:
        P = U.transpose(1, 0, 2)                    # (3, k, n): the rays X, Y, Z (1.2)
    Z = P[2]
    if Z.max() < 0:                                 # the common case: every ray of every pair downwards
        valid = np.ones(k, bool)
    else:
        valid = _rowmax(Z) < 0
        Z = np.where(valid[:, None], Z, -1.0)
        own = False
    # the elementwise passes write into private arrays where they can: fewer temporaries
    if own:
        sc = np.divide(-c, Z, out=Z)                # Z is not needed again
        T = np.multiply(P[:2], sc, out=P[:2])       # rows x''_t, y''_t
    else:
        T = P[:2] * (-c / Z)
    xt, yt = T
    ic = 1.0 / c
    E = np.empty((6,) + x1.shape)                   # rows contiguous: E[i] is (k, n)
    W = np.empty((3,) + x1.shape)                   # scratch rows
    b3, b4, a_ = E[3], E[4], E[5]
    np.multiply(x1c, yt, out=b3)
    b3 -= np.multiply(y1c, xt, out=W[0])            # (x' y''_t - x''_t y') / c
    np.subtract(x1, xt, out=b4)
    np.subtract(yt, y1, out=a_)
    # best tan_tau, tan_nu for this rotation (variable projection, as for one pair)
    n = x1.shape[1]
    ones = np.ones(n)
    prod = np.empty((6,) + x1.shape)                # products of rows, summed over the points by gemv
    g3 = (np.multiply(E[3:], b3, out=prod[3:]).reshape(-1, n) @ ones).reshape(3, k)
    g4 = (np.multiply(E[4:], b4, out=prod[4:]).reshape(-1, n) @ ones).reshape(2, k)
    n11, n12, n22, r1, r2 = g3[0], g3[1], g4[0], -g3[2], -g4[1]
    det = n11 * n22 - n12 * n12
    good = det > 1e-12 * n11 * n22
    with np.errstate(invalid="ignore", divide="ignore"):
        tt = np.where(good, (n22 * r1 - n12 * r2) / det, tt)
        tn = np.where(good, (n11 * r2 - n12 * r1) / det, tn)
    kk = Wl[2:] * tt[:, None]                       # rows k1 = 1 + x' tan_tau / c, k2 = y' tan_tau / c + tan_nu
    kk[0] += 1.0
    kk[1] += tn[:, None]
    SQ = T * ic                                     # rows x''_t / c, y''_t / c ...
    xy = np.multiply(xt, SQ[1], out=W[0])
    SQ *= T
    SQ += c                                         # ... then x''_t^2 / c + c, y''_t^2 / c + c
    E01 = E[:2]
    np.multiply(kk, SQ[::-1], out=E01)              # k1 (c + y''^2/c), k2 (c + x''^2/c)
    E01 -= np.multiply(kk[::-1], xy, out=W[1:])     # ... - k2 x''y''/c, - k1 x''y''/c
    KT = np.multiply(kk, T, out=W[1:])
    np.add(KT[0], KT[1], out=E[2])                  # k1 x''_t + k2 y''_t
    tb = np.multiply(b3, tt[:, None], out=W[1])
    tb += np.multiply(b4, tn[:, None], out=W[2])
    a_ += tb                                        # v = (y''_t - y') + tan_tau b3 + tan_nu b4
    G = np.zeros((k, 6, 6))
    for i in range(3):                              # row i against rows i..5: one product per row
        G[:, i, i:] = (np.multiply(E[i:], E[i], out=prod[i:]).reshape(-1, n) @ ones).reshape(6 - i, k).T
    G[:, 3, 3], G[:, 3, 4], G[:, 4, 4] = n11, n12, n22  # b3, b4 did not change
    gv = (np.multiply(E[3:], a_, out=prod[3:]).reshape(-1, n) @ ones).reshape(3, k)   # v against b3, b4, v
    G[:, 3, 5], G[:, 4, 5], G[:, 5, 5] = gv
    G[~valid, 5, 5] = np.inf
    return E, G, valid, tt, tn


def _lm_out(m, n, A):
    """The result arrays of :func:`_lm_batch` for ``m`` pairs of ``n`` points."""
    return dict(ok=np.zeros(m, bool), A=A.copy(), tt=np.zeros(m), tn=np.zeros(m), S=np.full(m, np.inf),
                J=np.empty((m, 5, n)), N=np.empty((m, 5, 5)), v=np.empty((m, n)),     # NaN unless solved
                iterations=np.zeros(m, int), first_damped=np.zeros(m, bool), G_first=np.full((m, 6, 6), np.nan),
                cause=np.full(m, "", dtype=object), gradient=np.full(m, np.nan))


def _lm_batch(x1, y1, x2, y2, c, A, *, tol, max_iter, gtol, vfloor, out=None):
    """The damped least squares of :func:`_lm_run` for a stack of pairs (unit weights).

    ``out``: result arrays to fill (views into larger ones, :func:`_lm_chunks`); default new ones.
    ``out["N"]`` gets the normal equations ``J^T J`` at the solution (their upper triangle).
    """
    m, n = x1.shape
    if out is None:
        out = _lm_out(m, n, A)
    A = np.array(A)                     # accepted iterates go here, never into the caller's array
    idx = np.arange(m)
    tt, tn = np.zeros(m), np.zeros(m)
    Wl, U = _pair_data(x1, y1, x2, y2, c)
    unit = bool((A == np.eye(3)).all())             # the zero start: no rotation to apply
    E, G, valid, tt, tn = _eval_batch(None if unit else A, Wl, U, c, tt, tn)
    if not valid.all():
        out["cause"][~valid] = "divergence"
        keep = valid
        idx, A, tt, tn, E, G = idx[keep], A[keep], tt[keep], tn[keep], E[:, keep], G[keep]
        x1, x2, Wl, U = x1[keep], x2[keep], Wl[:, keep], U[keep]
    lam = np.full(idx.size, LAMBDA0)
    vf = np.broadcast_to(np.asarray(vfloor, float), (m,))[idx]
    scale = np.maximum(np.maximum(_rowmax(np.abs(x1)), _rowmax(np.abs(x2))), c)
    vr = 1e-14 * scale                      # round-off level of the residuals, as for one pair
    sqn = math.sqrt(n)
    for it in range(1, max_iter + 1):
        if idx.size == 0:
            break
        N, g, S = G[:, :5, :5], G[:, :5, 5], G[:, 5, 5]
        Nd = np.einsum("kii->ki", N)
        d = np.where(Nd > 0, Nd, 1e-300)
        gnorm = _rowmax(np.abs(g) / np.sqrt(d)) / np.maximum(np.sqrt(S), vf * sqn)
        L, okc = _chol(N, Nd + lam[:, None] * d)     # the damped normal equations N + lam D
        step = _chol_solve(L, -g)
        step[~okc] = np.inf
        if it == 1:
            out["G_first"][idx] = G                   # N, g at the start: the linearized solution, if needed
        with np.errstate(invalid="ignore", over="ignore"):
            abs_step = np.abs(step)
            big = _rowmax(abs_step[:, :3])
            # predicted drop of the sum of squares: -(2 g.s + s.N.s) = -g.s + lam s.D.s
            pred = -((g * step) @ _ONES5) + lam * ((d * step * step) @ _ONES5)
            biggest = np.maximum(big, np.maximum(abs_step[:, 3], abs_step[:, 4]))
            done = ((gnorm <= gtol) & ((biggest <= tol) | (pred <= 1e-15 * np.maximum(S, 1e-300)))
                    | (S <= n * vr ** 2) & (biggest <= max(tol, 1e-10)))
        out["iterations"][idx] = it
        out["gradient"][idx] = gnorm
        if done.any():
            sel = slice(None) if done.all() else done     # all: views, not copies
            j = idx[sel]
            out["ok"][j] = True
            for key, val in (("A", A), ("tt", tt), ("tn", tn), ("S", S)):
                out[key][j] = val[sel]
            out["J"][j] = E[:5, sel].transpose(1, 0, 2)
            out["N"][j] = G[sel, :5, :5]
            out["v"][j] = E[5, sel]
            # the converged pairs leave now, before the trial evaluation (one copy of the rest)
            keep = ~done
            idx, A, tt, tn, G, lam, vf, vr, step, big, pred, S = (
                q[keep] for q in (idx, A, tt, tn, G, lam, vf, vr, step, big, pred, S))
            E, Wl, U = E[:, keep], Wl[:, keep], U[keep]
            if idx.size == 0:
                break
        trial = np.isfinite(big) & (big <= MAX_STEP)
        accept = np.zeros(idx.size, bool)
        rho = np.zeros(idx.size)
        if trial.any():
            allt = trial.all()
            t = slice(None) if allt else np.flatnonzero(trial)
            st = step[t]
            An = _rot_stack(st[:, :3]) @ A[t]
            ttn, tnn = tt[t] + st[:, 3], tn[t] + st[:, 4]
            En, Gn, validn, ttn, tnn = _eval_batch(An, Wl[:, t], U[t], c, ttn, tnn)
            Sn = Gn[:, 5, 5]
            pt = pred[t]
            St = S[t]
            with np.errstate(invalid="ignore", divide="ignore"):
                r_ = (St - Sn) / pt
                tiny = pt <= _S_NOISE * St
                acc = (validn & (pt > 0) & ((Sn <= St) | tiny & (Sn <= St * (1 + _S_NOISE)))
                       & ((r_ > 1e-4) | tiny))
            if allt and acc.all():
                accept[:] = True
                rho = r_
                A, tt, tn, E, G = An, ttn, tnn, En, Gn
            else:
                a = np.flatnonzero(trial)[acc] if not allt else np.flatnonzero(acc)
                accept[a] = True
                rho[a] = r_[acc]
                A[a], tt[a], tn[a] = An[acc], ttn[acc], tnn[acc]
                E[:, a], G[a] = En[:, acc], Gn[acc]
        fac = np.where(rho < 0.75, np.maximum(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3), 0.1)
        lam = np.where(accept, np.maximum(lam * fac, 1e-14), lam)
        rej = ~accept
        if it == 1:
            out["first_damped"][idx[rej]] = True
        lam = np.where(rej, np.maximum(lam * 10.0, 1e-8), lam)
        stall = rej & (lam > _LAMBDA_MAX)
        if stall.any():
            out["cause"][idx[stall]] = "stall"
        if it == max_iter:
            out["cause"][idx[~stall]] = "iterations"
        if stall.any():
            keep = ~stall
            idx, A, tt, tn, G, lam, vf, vr = (q[keep] for q in (idx, A, tt, tn, G, lam, vf, vr))
            E, Wl, U = E[:, keep], Wl[:, keep], U[keep]
    bad = ~out["ok"]                    # J, N, v were written for the solved pairs only
    if bad.any():
        out["J"][bad], out["N"][bad], out["v"][bad] = np.nan, np.nan, np.nan
    return out


#: Pairs per block of the batch solver: enough to spread numpy's cost per call over many pairs,
#: few enough for the working arrays of a block (about 1.5 MB for 15 points) to stay in the
#: processor's cache. The results do not depend on it (benchmarks/README.md: the choice).
BATCH_CHUNK = 2048


def _lm_chunks(x1, y1, x2, y2, c, A, *, vfloor, **kw):
    """:func:`_lm_batch` block by block (:data:`BATCH_CHUNK` pairs), results concatenated."""
    m, n = x1.shape
    if m <= BATCH_CHUNK:
        return _lm_batch(x1, y1, x2, y2, c, A, vfloor=vfloor, **kw)
    out = _lm_out(m, n, A)
    for s in range(0, m, BATCH_CHUNK):
        sl = slice(s, s + BATCH_CHUNK)
        _lm_batch(x1[sl], y1[sl], x2[sl], y2[sl], c, A[sl], vfloor=vfloor[sl],
                  out={k: a[sl] for k, a in out.items()}, **kw)
    return out


def _finalize(J_all, N_all, ok_all, cond_limit, compute_Qvv):
    """Condition numbers, Qxx and Qvv at the solutions, block by block; clears ``ok_all`` of weak pairs.

    ``J_all`` (m, 5, n): the Jacobians; ``N_all`` (m, 5, 5): ``J J^T`` (the upper triangle is read).
    """
    m, _, n = J_all.shape
    Qxx = np.full((m, 5, 5), np.nan)
    cond = np.full(m, np.nan)
    Qvv = np.empty((m, n, n)) if compute_Qvv else None
    eye5 = np.eye(5)
    for s0 in range(0, m, BATCH_CHUNK):
        sl = slice(s0, s0 + BATCH_CHUNK)
        J, N, ok = J_all[sl], N_all[sl], ok_all[sl]      # ok is a view: updated in place
        col = np.sqrt(np.einsum("kii->ki", N))           # the lengths of the Jacobian's columns
        col[~ok] = 1.0
        col[col == 0] = 1.0
        Js = J / col[:, :, None]
        Js[~ok] = 0.0
        Ns = N / (col[:, :, None] * col[:, None, :])     # the normal equations of the scaled Jacobian
        Ns[~ok] = eye5
        L, okc = _chol(Ns)
        Linv = _chol_inv_lower(L)
        with np.errstate(invalid="ignore"):
            # |R|_1 |R^-1|_1 with R = L^T the triangular factor (as adjust, from its QR)
            rows = [sum(np.abs(L[i][j]) for j in range(i + 1)) for i in range(5)]
            normL = np.maximum.reduce(rows)
            cnd = normL * _rowmax(np.abs(Linv).sum(2))
        cnd[~okc] = np.inf
        weak = ok & ~(cnd <= cond_limit)
        cond[sl] = np.where(ok, cnd, np.nan)
        ok &= ~weak
        Ninv = Linv.transpose(0, 2, 1) @ Linv
        q = Ninv / (col[:, :, None] * col[:, None, :])
        q[~ok] = np.nan
        Qxx[sl] = q
        if compute_Qvv:
            Gt = Linv @ Js                                              # (Js L^-T)^T, contiguous
            Qv = Qvv[sl]
            np.matmul(Gt.transpose(0, 2, 1), np.negative(Gt), out=Qv)   # -Js Ninv Js^T
            Qv.reshape(len(Qv), n * n)[:, ::n + 1] += 1.0               # Qvv = I - Js Ninv Js^T
            Qv[~ok] = np.nan
    return Qxx, cond, Qvv


def relative_orientation_batch(left, right, c, *, initial=None, tol=1e-12, max_iter=50,
                               compute_Qvv=True, on_failure="raise", method="lsq", starts="auto",
                               cond_limit=COND_LIMIT, gtol=GTOL):
    """Many relative orientations (unit weights) at once, vectorized over the pairs.

    The same algorithm and the same input checks as :func:`relative_orientation`: damped
    least squares of (1.9) with the full Jacobian, composed rotation updates, a
    stationarity test before success, a second start from the linearized solution
    for the pairs whose first step had to be damped or whose first start failed, and
    the refusal of weak geometry (condition number above ``cond_limit``). The 5 x 5
    systems of all pairs are factorized together, entry by entry; pairs that have
    converged drop out of the iteration. ``method="molnar"`` is not vectorized: it
    calls :func:`relative_orientation` pair by pair.

    Parameters
    ----------
    left, right : array_like (m, n, 2)
        Image coordinates (mm).
    c : float
        Principal distance (mm).
    initial : array_like (3,) or (m, 3), optional
        Starting ``(omega, phi, kappa)`` (radians); default zeros.
    tol, max_iter, cond_limit, gtol : see :func:`relative_orientation`.
    starts : "auto" or ("initial", "linear")
        "auto" (default): the starts of :func:`relative_orientation` -- ``initial`` (or zero
        angles), the linearized solution, and for every pair not clearly at its global
        minimum the closed-form starts, so each pair gets the answer it gets alone.
        ``("initial", "linear")``: the first two only. That is for simulations around a known
        geometry (the Monte Carlo experiments of chapters 13 and 14), whose start is the truth
        and whose pairs carry blunders on purpose, so that none of them looks clearly global.
    compute_Qvv : bool
        Return ``Qvv`` (m, n, n) at the solution (memory ``8 m n^2`` bytes).
    on_failure : {"raise", "nan"}
        What to do with pairs without a solution (no stationary point, weak geometry):
        raise (:class:`ConvergenceError` or :class:`WeakGeometryError`, naming them), or
        return NaN for them (``converged`` is False, ``cause`` says why).
    method : {"lsq", "molnar"}

    Returns
    -------
    BatchRelativeOrientation

    Raises
    ------
    ValueError
        Bad shapes, NaN/inf, ``n < 5``, ``c <= 0``, collinear or mixed-up points.
    WeakGeometryError, ConvergenceError
        If ``on_failure="raise"`` and some pair has no solution.

    Examples
    --------
    >>> from numphot.simulate import pair
    >>> ps = [pair(seed=s, max_angle=0.1, sigma_y=0.01) for s in range(3)]
    >>> L = np.stack([p.left for p in ps]); R = np.stack([p.right for p in ps])
    >>> b = relative_orientation_batch(L, R, 152.0)
    >>> from numphot.orientation import relative_orientation
    >>> one = relative_orientation(ps[1].left, ps[1].right, 152.0)
    >>> bool(np.allclose(b.elements[1], one.elements, atol=1e-10)), b.Qvv.shape
    (True, (3, 15, 15))
    """
    m_ = _method_of(method, None)
    left, right, c, tol, max_iter, cond_limit, q0 = _validate_batch(
        left, right, c, initial, tol, max_iter, on_failure, cond_limit)
    m, n, _ = left.shape
    if m_ == "molnar":
        return _batch_by_single(left, right, c, q0, tol, max_iter, compute_Qvv, on_failure)
    closed_form = _batch_starts(starts)
    gtol = positive(gtol, "gtol")
    x1, y1 = left[..., 0], left[..., 1]
    x2, y2 = right[..., 0], right[..., 1]
    vfloor = np.full(m, V_EXACT)                            # as for one pair (unit weights)
    A0 = _rot_stack(q0)
    r = _lm_chunks(x1, y1, x2, y2, c, A0, tol=tol, max_iter=max_iter, gtol=gtol, vfloor=vfloor)
    second = (~r["ok"] | r["first_damped"]) & np.isfinite(r["G_first"][:, 0, 0])
    start = np.zeros(m, int)
    if second.any():
        s = np.flatnonzero(second)
        G0 = r["G_first"][s]
        L0, ok0 = _chol(G0[:, :5, :5])
        gf = _chol_solve(L0, -G0[:, :5, 5])
        keep = ok0 & np.all(np.isfinite(gf), axis=1)
        s, gf = s[keep], gf[keep]
        second[:] = False
        second[s] = True
    if second.any():
        dq = np.clip(gf[:, :3], -MAX_STEP, MAX_STEP)
        r2 = _lm_chunks(x1[s], y1[s], x2[s], y2[s], c, _rot_stack(dq) @ A0[s], tol=tol, max_iter=max_iter,
                        gtol=gtol, vfloor=vfloor[s])
        s_round = n * (1e-14 * np.maximum(np.maximum(np.abs(left[s]).max((1, 2)), np.abs(right[s]).max((1, 2))),
                                          c)) ** 2
        better = r2["ok"] & (~r["ok"][s] | (r2["S"] < r["S"][s] * (1 - _S_NOISE) - s_round))
        b = s[better]
        for key in r:
            if key in ("first_damped", "G_first"):
                continue
            r[key][b] = r2[key][better]
        start[b] = 1
    ok = r["ok"].copy()
    Qxx, cond, Qvv = _finalize(r["J"], r["N"], ok, cond_limit, compute_Qvv)      # ok: weak geometry removed
    # the pairs the single solver would give its closed-form starts: the same answer, from it
    redo = ~(_clear(r, n) & (cond <= COND_CLEAR)) & closed_form
    if redo.any():
        _closed_form_pairs(left, right, c, q0, initial, r, ~redo, start, tol=tol, max_iter=max_iter,
                           cond_limit=cond_limit, gtol=gtol)
        s = np.flatnonzero(redo)
        ok_s = r["ok"][s].copy()
        Qxx_s, cond_s, Qvv_s = _finalize(r["J"][s], r["N"][s], ok_s, cond_limit, compute_Qvv)
        Qxx[s], cond[s], ok[s] = Qxx_s, cond_s, ok_s
        if compute_Qvv:
            Qvv[s] = Qvv_s
    cause = r["cause"].copy()
    J = r["J"]
    weak = r["ok"] & ~ok
    cause[weak] = "weak geometry"
    A = r["A"]
    with np.errstate(invalid="ignore"):
        om = np.where(ok, np.arctan2(-A[:, 1, 2], A[:, 2, 2]), np.nan)
        ph = np.where(ok, np.arcsin(np.clip(A[:, 0, 2], -1.0, 1.0)), np.nan)
        ka = np.where(ok, np.arctan2(-A[:, 0, 1], A[:, 0, 0]), np.nan)
    tt = np.where(ok, r["tt"], np.nan)
    tn = np.where(ok, r["tn"], np.nan)
    v = np.where(ok[:, None], r["v"], np.nan)
    iterations = r["iterations"]
    names = np.array(["initial" if initial is not None else "zero", "linear", "eight-point", "five-point",
                      "given"], dtype=object)
    res = BatchRelativeOrientation(om, ph, ka, tt, tn, v, Qvv, Qxx, iterations, ok,
                                   cause=cause, start=names[start],
                                   cond=np.where(ok | weak, cond, np.nan))
    if not ok.all() and on_failure == "raise":
        bad = np.flatnonzero(~ok)
        if weak.any():
            k = int(np.flatnonzero(weak)[0])
            cnd, vec = _scaled_condition(J[k].T, direction=True)
            e = _weak_geometry_error(cnd, vec, cond_limit)
            raise WeakGeometryError(f"{int(weak.sum())} of {m} pairs (pairs {np.flatnonzero(weak)[:10].tolist()}) "
                                    f"were refused; the first, pair {k}: {e}", cond=cnd, pair=e.pair)
        kinds = {str(cz) for cz in cause[bad]}
        raise ConvergenceError(f"{bad.size} of {m} relative orientations did not converge "
                               f"(pairs {bad[:10].tolist()}; causes: {', '.join(sorted(kinds))}) in "
                               f"{max_iter} iterations per start; use on_failure='nan' to keep the "
                               "others, orient these with relative_orientation to see their history, "
                               "or look for blunders.", [], cause=", ".join(sorted(kinds)))
    return res


def _clear(r, n):
    """:func:`numphot.orientation_lsq._clearly_global` for the pairs of a batch run."""
    if n <= 5:
        return r["ok"] & (r["S"] <= 1e-20 * n)
    return (r["ok"] & (r["S"] <= (n - 5) * (2.0 * SIGMA_PRIOR) ** 2) & (np.abs(r["tt"]) <= TAN_WARN)
            & (np.abs(r["tn"]) <= TAN_WARN))


def _batch_starts(starts):
    """True if the batch adds the closed-form starts (``starts="auto"``), False for the batch's two."""
    if isinstance(starts, str):
        if starts == "auto":
            return True
    elif isinstance(starts, (tuple, list)) and tuple(starts) == ("initial", "linear"):
        return False
    raise ValueError(f"starts must be 'auto' or ('initial', 'linear') for a batch; got {starts!r}. Orient "
                     "single pairs with relative_orientation(..., starts=...) for other starts.")


def _closed_form_pairs(left, right, c, q0, initial, r, clear, start, **kw):
    """Pairs that no batch start fits to measuring precision: solved by the single solver.

    Its default starts include the closed-form ones (:mod:`numphot.essential`), so these
    pairs get exactly the answer :func:`relative_orientation` gives them alone; ``r`` and
    ``start`` are updated in place (the batch's own arrays).
    """
    from .orientation import relative_orientation

    codes = {"linear": 1, "eight-point": 2, "five-point": 3}
    for k in np.flatnonzero(~clear).tolist():
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ImplausibleOrientationWarning)
                res = relative_orientation(left[k], right[k], c, initial=None if initial is None else q0[k],
                                           **kw)
        except ConvergenceError as exc:
            r["ok"][k], r["cause"][k] = False, exc.cause or "iterations"
            continue
        except WeakGeometryError:            # refused below (_finalize) with the batch's message
            if not r["ok"][k]:
                r["cause"][k] = "weak geometry"
            continue
        r["ok"][k], r["cause"][k] = True, ""
        r["A"][k], r["tt"][k], r["tn"][k] = res.A, res.tan_tau, res.tan_nu
        r["S"][k], r["J"][k], r["v"][k] = float(res.v @ res.v), res.adjustment.A.T, res.v
        r["N"][k] = res.adjustment.A.T @ res.adjustment.A
        r["iterations"][k] = res.iterations
        start[k] = codes.get(res.start, 0)


def _batch_by_single(left, right, c, q0, tol, max_iter, compute_Qvv, on_failure):
    """Molnár's iteration pair by pair, packed as a batch result."""
    m, n, _ = left.shape
    el = np.full((m, 5), np.nan)
    v = np.full((m, n), np.nan)
    Qxx = np.full((m, 5, 5), np.nan)
    Qvv = np.full((m, n, n), np.nan) if compute_Qvv else None
    its = np.zeros(m, int)
    ok = np.zeros(m, bool)
    cause = np.full(m, "", dtype=object)
    for k in range(m):
        try:
            r = _solve_molnar(left[k], right[k], c, initial=q0[k], tol=tol, max_iter=max_iter, P=None,
                              names=None, system="first")
        except ConvergenceError as exc:
            if on_failure == "raise":
                raise ConvergenceError(f"pair {k}: {exc}", exc.history, cause=exc.cause) from None
            cause[k] = exc.cause
            continue
        el[k], v[k], Qxx[k], its[k], ok[k] = r.elements, r.v, r.adjustment.Qxx, r.iterations, True
        if compute_Qvv:
            Qvv[k] = r.adjustment.Qvv
    return BatchRelativeOrientation(*el.T, v, Qvv, Qxx, its, ok, cause=cause)


def _rotation_entries(omega, phi, kappa, *, sc=None):
    """The nine entries a11, a12, ..., a33 of (1.1) as arrays (fast path of the batch solver).

    ``sc``: the sines and cosines ``(so, sp, sk, co, cp, ck)`` if they are known already.
    """
    if sc is None:
        sc = (np.sin(omega), np.sin(phi), np.sin(kappa), np.cos(omega), np.cos(phi), np.cos(kappa))
    so, sp_, sk, co, cp, ck = sc
    return (cp * ck, -cp * sk, sp_,
            co * sk + so * sp_ * ck, co * ck - so * sp_ * sk, -so * cp,
            so * sk - co * sp_ * ck, so * ck + co * sp_ * sk, co * cp)
