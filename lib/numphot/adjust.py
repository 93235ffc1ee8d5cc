"""Least-squares adjustment of indirect observations in Molnár's notation.

The model is Molnár (2.1)

.. math::  A x = l + v ,

with ``n`` observations ``l``, ``u`` unknowns ``x`` and residuals ``v``.  The
residual is *computed minus observed*: ``v = A x - l`` (Molnár App. VIII,
VIII.1).  The observations have the cofactor matrix ``Q_ll`` and the weight
matrix ``P = W = Q_ll^-1``.  From the one adjustment follow

* ``Qxx = (A^T P A)^-1``, the cofactor matrix of the unknowns;
* ``Qvv = Q_ll - A Qxx A^T`` (VIII.2), the cofactor matrix of the residuals,
  which Molnár calls the *geometric weight coefficient matrix*;
* the redundancy ``r = n - u`` and ``trace(Qvv P) = r`` (2.21);
* the scaled residuals ``v_bar = v / sqrt(q_ii)`` (2.4);
* the residual an observation would get if it were left out of the
  adjustment, ``v_minus = v / q_ii`` (2.6) for unit weights, without a second
  adjustment, also for groups (2.6)-(2.9);
* Baarda's normalized residuals and the minimal detectable blunder (2.14).

The solution uses a QR decomposition of the whitened design matrix (no
inverse of the normal equations is formed); the rank is decided on the
column-equilibrated matrix so that unknowns in different units (mm and
radians) are treated alike.

Examples
--------
A straight line ``z = x0 + x1 t`` through four points:

>>> import numpy as np
>>> t = np.array([0.0, 1.0, 2.0, 3.0])
>>> A = np.column_stack([np.ones_like(t), t])
>>> l = np.array([1.0, 3.1, 4.9, 7.0])
>>> res = adjust(A, l)
>>> res.x.round(3)
array([1.03, 1.98])
>>> res.r, round(float(np.trace(res.Qvv)), 12)
(2, 2.0)
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from functools import cached_property
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack

from numphot._validate import positive

__all__ = ["adjust", "Adjustment", "NothingCheckedWarning", "IllConditionedWarning"]

#: Relative size of the smallest singular value of the equilibrated design
#: matrix below which the unknowns are taken as not separable in the description of
#: a null space (:func:`_inseparable`).
RANK_RTOL = 1e-10
#: Default hard limit of the condition number of the column-equilibrated (whitened)
#: design matrix: above it :func:`adjust` refuses the problem as ill-conditioned.
COND_LIMIT = 1e14
#: Default start of the warning band: above it (and below the limit) a warning is given.
COND_WARN = 1e10
_EPS = float(np.finfo(float).eps)
_UPPER = {}          # u -> upper-triangular mask of ones (u, u), to take R out of geqrf's output
#: Geometric weight coefficients ``q_ii`` below this (relative to the
#: cofactor of the observation) mean the observation cannot be checked.
CHECKABLE_TOL = 1e-10


class NothingCheckedWarning(UserWarning):
    """Warned when the redundancy is zero: the residuals check nothing."""


class IllConditionedWarning(UserWarning):
    """Warned when the condition number lies in the warning band ``cond_warn < cond <= cond_limit``."""


def _as_float_array(value, name, ndim):
    if type(value) is np.ndarray and value.dtype == np.float64 and value.ndim == ndim:
        return value
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric; could not convert it to floats ({exc}).") from None
    if arr.ndim != ndim:
        shape = "a vector (n,)" if ndim == 1 else "a matrix (n, u)"
        raise ValueError(f"{name} must be {shape}; got an array of shape {arr.shape}.")
    return arr


#: Largest magnitude of an entry of A, l or P: above it their products overflow.
ENTRY_MAX = 1e100


def _check_finite(arr, name):
    if np.isfinite(arr).all():
        if arr.size and np.abs(arr).max() > ENTRY_MAX:
            raise ValueError(f"{name} has an entry of magnitude {np.abs(arr).max():.3g}, above {ENTRY_MAX:g}: its "
                             "products overflow. Rescale it (other units).")
        return
    bad = ~np.isfinite(arr)
    if bad.any():
        where = np.argwhere(bad)[0]
        idx = ", ".join(str(int(i)) for i in where)
        raise ValueError(
            f"{name} has {int(bad.sum())} non-finite value(s) (NaN or inf), the first at index "
            f"[{idx}]. Remove that observation or measure it again."
        )


def _weights(P, n):
    """Return ('none'|'diag'|'full', weight vector or matrix, upper Cholesky factor)."""
    if P is None:
        return "none", np.ones(n), None
    try:
        P = np.asarray(P, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"weights P must be numbers (a vector of n weights or an n x n matrix); "
                         f"got {P!r}.") from None
    if P.ndim == 1:
        if P.shape != (n,):
            raise ValueError(f"weights P must have one entry per observation ({n}); got {P.shape[0]}.")
        _check_finite(P, "P")
        if np.any(P <= 0):
            i = int(np.argmax(P <= 0))
            raise ValueError(
                f"weights must be positive; P[{i}] = {P[i]:g}. To drop an observation, remove its row instead."
            )
        return "diag", P, None
    if P.ndim == 2:
        if P.shape != (n, n):
            raise ValueError(f"weight matrix P must be ({n}, {n}) for {n} observations; got {P.shape}.")
        _check_finite(P, "P")
        if not np.allclose(P, P.T, rtol=1e-10, atol=1e-12 * np.abs(P).max()):
            raise ValueError("weight matrix P must be symmetric; got an unsymmetric matrix. Use (P + P.T)/2 if that is meant.")
        if np.count_nonzero(P - np.diag(np.diag(P))) == 0:
            return _weights(np.diag(P).copy(), n)
        try:
            R = sla.cholesky(P, lower=False)  # P = R^T R
        except np.linalg.LinAlgError:
            raise ValueError("weight matrix P must be positive definite; its Cholesky factorization failed.") from None
        return "full", P, R
    raise ValueError(f"P must be None, a vector of weights or a matrix; got an array of shape {P.shape}.")


def _inseparable(Aw, names, rtol=RANK_RTOL):
    """Describe which unknowns cannot be separated (from the (near) null space)."""
    col = np.linalg.norm(Aw, axis=0)
    col[col == 0] = 1.0
    _, s, Vt = np.linalg.svd(Aw / col, full_matrices=True)
    u = Aw.shape[1]
    s_full = np.zeros(u)
    s_full[: s.size] = s
    null = Vt[s_full <= max(rtol, RANK_RTOL) * max(s_full.max(), 1e-300)]
    if null.size == 0:
        null = Vt[-1:]
    parts = []
    for vec in null:
        vec = vec / np.abs(vec).max()
        idx = np.flatnonzero(np.abs(vec) > 1e-6)
        parts.append(" with ".join(names[i] for i in idx))
    return "; ".join(parts)


@dataclass(frozen=True)
class Adjustment:
    """Result of :func:`adjust`: Molnár (2.1) ``A x = l + v`` solved.

    Attributes
    ----------
    A : ndarray (n, u)
        Design matrix (coefficients of the unknowns).
    l : ndarray (n,)
        Observations.
    P : ndarray (n,) or (n, n)
        Weights: a vector for uncorrelated observations, else the matrix.
    x : ndarray (u,)
        Adjusted unknowns.
    v : ndarray (n,)
        Residuals ``A x - l`` (computed minus observed).
    Qxx : ndarray (u, u)
        Cofactor matrix of the unknowns, ``(A^T P A)^-1``.
    r : int
        Redundancy ``n - u``.
    names : tuple of str
        Names of the unknowns (used in messages).
    """

    A: np.ndarray
    l: np.ndarray
    P: np.ndarray
    x: np.ndarray
    v: np.ndarray
    Qxx: np.ndarray
    r: int
    names: tuple
    _Q1: np.ndarray = field(repr=False)  # orthonormal basis of the whitened column space
    _Rw: np.ndarray | None = field(repr=False)  # upper Cholesky factor of P (full P only)
    cond: float = float("nan")  # condition number estimate of the equilibrated design matrix

    # ----------------------------------------------------------- sizes
    @property
    def n(self) -> int:
        """Number of observations."""
        return self.A.shape[0]

    @property
    def u(self) -> int:
        """Number of unknowns."""
        return self.A.shape[1]

    @property
    def diagonal_weights(self) -> bool:
        """True when the observations are uncorrelated (P is a vector)."""
        return self.P.ndim == 1

    # ----------------------------------------------------- cofactors
    @cached_property
    def Qll(self) -> np.ndarray:
        """Cofactor matrix of the observations, ``P^-1``."""
        if self.diagonal_weights:
            return np.diag(1.0 / self.P)
        return sla.cho_solve((self._Rw, False), np.eye(self.n))

    @cached_property
    def Qvv(self) -> np.ndarray:
        """Cofactor matrix of the residuals, ``Q_ll - A Qxx A^T`` (Molnár VIII.2).

        Computed as ``W^-1/2 (I - Q1 Q1^T) W^-T/2`` from the QR factor of the
        whitened design matrix, which keeps it symmetric and exactly of rank r.
        """
        n = self.n
        Pw = np.eye(n) - self._Q1 @ self._Q1.T
        if self.diagonal_weights:
            s = 1.0 / np.sqrt(self.P)
            Q = s[:, None] * Pw * s[None, :]
        else:
            Rinv_T = sla.solve_triangular(self._Rw, np.eye(n), trans="T", lower=False)  # R^-T
            Rinv = Rinv_T.T
            Q = Rinv @ Pw @ Rinv.T
        return 0.5 * (Q + Q.T)

    @cached_property
    def _PQvvP(self) -> np.ndarray:
        """``P Qvv P``: cofactor matrix of ``P v`` (Baarda's quantities)."""
        if self.diagonal_weights:
            return self.P[:, None] * self.Qvv * self.P[None, :]
        return self.P @ self.Qvv @ self.P

    @cached_property
    def _Pv(self) -> np.ndarray:
        return self.P * self.v if self.diagonal_weights else self.P @ self.v

    # ------------------------------------------------------ statistics
    @cached_property
    def vTPv(self) -> float:
        """The weighted square sum of the residuals ``v^T P v`` (Hallert's [vv] for unit weights)."""
        return float(self.v @ self._Pv)

    @cached_property
    def sigma0(self) -> float:
        """A-posteriori standard error of unit weight ``sqrt(v^T P v / r)``; NaN when r = 0."""
        if self.r == 0:
            return float("nan")
        return float(np.sqrt(self.vTPv / self.r))

    @cached_property
    def redundancy_numbers(self) -> np.ndarray:
        """Redundancy numbers ``diag(Qvv P)``; they sum to r (Molnár 2.21)."""
        if self.diagonal_weights:
            return np.diag(self.Qvv) * self.P
        return np.einsum("ij,ji->i", self.Qvv, self.P)

    @cached_property
    def checkable(self) -> np.ndarray:
        """Boolean mask: True where ``q_ii`` is not ~0, i.e. the observation is checked."""
        qll = np.diag(self.Qll)
        return np.diag(self.Qvv) > CHECKABLE_TOL * qll

    @cached_property
    def scaled_residuals(self) -> np.ndarray:
        """Scaled residuals ``v_bar = v / sqrt(q_ii)``, Molnár (2.4).

        Each has the variance of unit weight, wherever the point lies.  NaN where
        ``q_ii`` ~ 0 (an observation that cannot be checked).
        """
        q = np.diag(self.Qvv)
        out = np.full(self.n, np.nan)
        ok = self.checkable
        out[ok] = self.v[ok] / np.sqrt(q[ok])
        return out

    def reference_variance_scaled(self) -> float:
        """Reference variance from the scaled residuals, Molnár (2.5): ``mean(v_bar**2)``.

        Its expectation is the variance of unit weight, like ``sigma0**2`` (App. IX).
        For unit weights this is (2.5) as printed, ``v_bar^T W v_bar / n``; with
        weights the scaled residuals already have unit-weight variance, so W is
        not applied again.  Uncheckable observations (``q_ii`` ~ 0) are left out
        of the mean.
        """
        vb = self.scaled_residuals[self.checkable]
        if vb.size == 0:
            return float("nan")
        return float(np.mean(vb**2))

    def sigma0_scaled(self) -> float:
        """Square root of :meth:`reference_variance_scaled`."""
        return float(np.sqrt(self.reference_variance_scaled()))

    def leave_one_out_residuals(self) -> np.ndarray:
        """Residual each observation would get if it alone were left out, Molnár (2.6).

        ``v_minus_i = A_i x_(i) - l_i`` where ``x_(i)`` is the solution without
        observation ``i``.  From the one adjustment: ``v_i / q_ii`` for unit weights,
        ``(P v)_i / (P Qvv P)_ii`` in general (for correlated observations this is
        the estimate of a blunder in observation ``i``).  NaN for observations that
        cannot be checked (``q_ii`` ~ 0: without them the unknowns are not determined).
        """
        d = np.diag(self._PQvvP)
        out = np.full(self.n, np.nan)
        ok = self.checkable
        out[ok] = self._Pv[ok] / d[ok]
        return out

    def leave_out(self, indices: Sequence[int]) -> np.ndarray:
        """Residuals of a group of observations as if the group were left out, (2.6)-(2.9).

        ``v_minus_k = (Q_kk^+)^-1 v_k`` for unit weights, where ``Q_kk^+`` is the
        submatrix of Qvv of the group (2.6); by (2.8)/(2.9), App. X, this equals
        ``A_k x_(k) - l_k`` with the solution ``x_(k)`` of the remaining observations.

        Parameters
        ----------
        indices : sequence of int
            Rows of the group (at most r of them, or the submatrix is singular).

        Raises
        ------
        ValueError
            For repeated or out-of-range indices, or when the group cannot be
            left out (its submatrix of Qvv is singular: more than r observations,
            or observations whose residuals are functionally dependent).
        """
        idx = np.atleast_1d(np.asarray(indices))
        if idx.size == 0 or idx.ndim != 1 or not np.issubdtype(idx.dtype, np.integer):
            raise ValueError("indices must be a non-empty sequence of integer row numbers.")
        if np.any((idx < -self.n) | (idx >= self.n)):
            raise ValueError(f"indices must lie in 0..{self.n - 1}; got {idx.tolist()}.")
        idx = idx % self.n
        if np.unique(idx).size != idx.size:
            raise ValueError(f"indices must not repeat; got {idx.tolist()}.")
        if idx.size > self.r:
            raise ValueError(
                f"cannot leave out {idx.size} observations when the redundancy is only r = {self.r}: "
                "the rest would not determine the unknowns. Leave out at most r."
            )
        S = self._PQvvP[np.ix_(idx, idx)]
        s = np.linalg.svd(S, compute_uv=False)
        if s.min() <= 1e-10 * max(s.max(), 1e-300):
            raise ValueError(
                f"the observations {idx.tolist()} cannot be left out together: their submatrix of Qvv is "
                "singular, so the remaining observations do not determine the unknowns (their residuals are "
                "functionally dependent; a blunder in one cannot be told from one in the other)."
            )
        return np.linalg.solve(S, self._Pv[idx])

    def normalized_residuals(self, sigma: float) -> np.ndarray:
        """Baarda's normalized residuals ``w_i = (P v)_i / (sigma sqrt((P Qvv P)_ii))``.

        With unit weights ``w = v / (sigma sqrt(q_ii))``: the scaled residual
        (2.4) divided by the a-priori standard error ``sigma`` of unit weight.
        Under the null hypothesis each ``w_i`` is standard normal.  NaN where the
        observation cannot be checked.
        """
        sigma = positive(sigma, "sigma")
        d = np.diag(self._PQvvP)
        out = np.full(self.n, np.nan)
        ok = self.checkable
        out[ok] = self._Pv[ok] / (sigma * np.sqrt(d[ok]))
        return out

    def minimal_detectable_blunder(self, sigma: float, k: float = 3.0) -> np.ndarray:
        """Bound of an undetectable blunder in each observation, Molnár (2.14); Baarda's MDB with ``k``.

        ``|nabla_min| = k sigma / sqrt(q_ii)`` for unit weights (in general
        ``k sigma / sqrt((P Qvv P)_ii)``), in the unit of ``sigma``. With ``k = 3``, as in
        the paper, this is Molnár's bound of the blunders the adjustment can *absorb*: a
        blunder of exactly this size gives an expected scaled residual of ``3 sigma`` and is
        therefore found only about half the time by the test ``|v_bar| > 3 sigma``. It is
        not a blunder "sure to show". Baarda's minimal detectable blunder (found with power
        ``beta`` by a test of size ``alpha``) is the same expression with ``k = delta_0``,
        e.g. 4.13 for ``alpha = 0.1 %``, ``beta = 80 %``
        (:func:`numphot.significance.baarda_delta0`). The method keeps its historical name;
        which of the two it returns is decided by ``k``.

        Parameters
        ----------
        sigma : float
            A-priori standard error of an observation of unit weight (> 0).
        k : float
            Multiplier: 3 for Molnár's (2.14), ``delta_0`` for Baarda's MDB (> 0).

        Returns
        -------
        ndarray, shape (n,)
            ``inf`` where the observation cannot be checked (``q_ii`` ~ 0).

        Raises
        ------
        ValueError
            If ``sigma`` or ``k`` is not a positive number.

        Examples
        --------
        >>> import numpy as np
        >>> A = np.column_stack([np.ones(5), np.arange(5.0)])
        >>> res = adjust(A, np.zeros(5))
        >>> res.minimal_detectable_blunder(0.01).round(4)            # (2.14), k = 3
        array([0.0474, 0.0359, 0.0335, 0.0359, 0.0474])
        >>> res.minimal_detectable_blunder(0.01, k=4.13).round(4)    # Baarda, alpha 0.1 %, beta 80 %
        array([0.0653, 0.0494, 0.0462, 0.0494, 0.0653])
        """
        sigma = positive(sigma, "sigma")
        k = positive(k, "k")
        d = np.diag(self._PQvvP)
        out = np.full(self.n, np.inf)
        ok = self.checkable
        out[ok] = k * sigma / np.sqrt(d[ok])
        return out


def adjust(A, l, P=None, *, names: Sequence[str] | None = None, cond_limit: float = COND_LIMIT,
           cond_warn: float = COND_WARN) -> Adjustment:
    """Adjust indirect observations ``A x = l + v`` by least squares, Molnár (2.1).

    Parameters
    ----------
    A : array_like, shape (n, u)
        Design matrix: row ``i`` holds the coefficients of the unknowns in
        observation ``i``.
    l : array_like, shape (n,)
        Observations (any unit; ``v`` has the same unit).
    P : None, array_like (n,) or (n, n), optional
        Weights. None: unit weights.  A vector: uncorrelated observations with
        these weights.  A matrix: the symmetric positive definite weight matrix
        ``W = Q_ll^-1``.
    names : sequence of str, optional
        Names of the unknowns, used in error messages (default ``x0, x1, ...``).
    cond_limit : float
        Largest accepted condition number of the column-equilibrated, whitened design
        matrix (1-norm estimate from the triangular factor of its QR decomposition,
        within a factor ``u`` of the 2-norm one). Above it the problem is refused as
        *ill-conditioned*; a design matrix with an exact null space (a triangular
        diagonal entry at round-off level) is refused as *rank deficient*. Default 1e14:
        problems of condition 1e12 still give about four correct digits and are solved.
    cond_warn : float
        Start of the warning band: for ``cond_warn < cond <= cond_limit`` an
        :class:`IllConditionedWarning` is issued (default 1e10).

    Returns
    -------
    Adjustment
        ``x``, ``v = A x - l``, ``Qxx``, ``Qvv``, ``r``, ``sigma0`` and the
        residual diagnostics of Molnár part 2.

    Raises
    ------
    ValueError
        For mismatched shapes, non-finite values, fewer observations than
        unknowns, bad weights, a rank-deficient design matrix (the message names the
        unknowns that cannot be separated) or an ill-conditioned one (the message gives
        the condition number).

    Warns
    -----
    NothingCheckedWarning
        When ``n == u``: the solution fits exactly and the residuals check nothing.
    IllConditionedWarning
        When the condition number lies between ``cond_warn`` and ``cond_limit``.

    Examples
    --------
    Three measured angles of a plane triangle, each with a blunder-free error,
    adjusted for two unknown angles (the third is 180 deg minus their sum):

    >>> import numpy as np
    >>> A = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, -1.0]])
    >>> l = np.array([60.01, 59.98, 60.03 - 180.0])
    >>> res = adjust(A, l)
    >>> res.v.round(4)
    array([-0.0067, -0.0067, -0.0067])
    >>> res.Qvv.round(3)
    array([[0.333, 0.333, 0.333],
           [0.333, 0.333, 0.333],
           [0.333, 0.333, 0.333]])
    """
    A = _as_float_array(A, "A", 2)
    l = _as_float_array(l, "l", 1)
    n, u = A.shape
    if l.shape[0] != n:
        raise ValueError(
            f"A has {n} rows (observations) but l has {l.shape[0]} entries; give one observation per row of A."
        )
    if u == 0:
        raise ValueError("A has no columns: there is no unknown to determine.")
    if names is None:
        names = tuple(f"x{j}" for j in range(u))
    else:
        names = tuple(str(s) for s in names)
        if len(names) != u:
            raise ValueError(f"names must name each of the {u} unknowns; got {len(names)} names.")
    _check_finite(A, "A")
    _check_finite(l, "l")
    if n < u:
        raise ValueError(
            f"{n} observations cannot determine {u} unknowns; add at least {u - n} more observation(s)."
        )
    kind, Pm, Rw = _weights(P, n)
    cond_limit, cond_warn = _limit(cond_limit, "cond_limit"), _limit(cond_warn, "cond_warn")
    return _solve(A, l, kind, Pm, Rw, names, cond_limit, cond_warn)


def _limit(value, name):
    """A condition-number limit: a number >= 1 (inf allowed)."""
    if isinstance(value, (bool, str, bytes)) or value is None:
        raise TypeError(f"{name} must be a number >= 1 (a condition number, inf allowed); got {value!r}.")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number >= 1 (a condition number, inf allowed); got {value!r}.") from None
    if not v >= 1:
        raise ValueError(f"{name} must be a number >= 1 (a condition number, inf allowed); got {value!r}.")
    return v


def _solve(A, l, kind, Pm, Rw, names, cond_limit=COND_LIMIT, cond_warn=COND_WARN):
    """The adjustment proper, for checked input (``kind, Pm, Rw`` from :func:`_weights`).

    Callers that have validated their design matrix once (numphot.orientation_lsq) call
    this directly instead of :func:`adjust`, or its two halves :func:`_factorize` (the
    condition number, the refusals) and :func:`_finish` (the solution and the result).
    """
    return _finish(_factorize(A, l, kind, Pm, Rw, names, cond_limit, cond_warn))


def _factorize(A, l, kind, Pm, Rw, names, cond_limit=COND_LIMIT, cond_warn=COND_WARN):
    """QR of the column-equilibrated, whitened design matrix and its condition number.

    Raises the ValueError of a zero column, a rank-deficient or an ill-conditioned matrix;
    returns what :func:`_finish` needs, including ``cond``.
    """
    n, u = A.shape
    if kind == "full":
        Aw = Rw @ A
        lw = Rw @ l
    elif kind == "diag":
        s = np.sqrt(Pm)
        Aw = s[:, None] * A
        lw = s * l
    else:
        Aw, lw = A, l

    col = np.sqrt(np.einsum("ij,ij->j", Aw, Aw))
    if not col.all():
        which = ", ".join(names[j] for j in np.flatnonzero(col == 0))
        raise ValueError(
            f"the observations do not depend on {which} at all (zero column in A): it cannot be determined. "
            "Remove it from the unknowns or add observations that depend on it."
        )
    # QR of the column-equilibrated matrix straight from LAPACK (geqrf, orgqr): the same
    # factorization as numpy.linalg.qr without its per-call overhead
    qr, tau, _, info = lapack.dgeqrf(Aw / col)
    mask = _UPPER.get(u)
    if mask is None:
        mask = _UPPER.setdefault(u, np.triu(np.ones((u, u))))
    R = qr[:u] * mask
    dr = np.abs(R.diagonal())
    if dr.min() <= max(n, u) * _EPS * 16 * dr.max():
        detail = _inseparable(Aw, names)
        raise ValueError(
            "the design matrix is rank deficient (a singular or critical configuration): the unknowns "
            f"{detail} cannot be separated by these observations. Add or move observations so that they do."
        )
    # x = D^-1 R^-1 Q1^T lw  with D = diag(col)
    Rinv, info = lapack.dtrtri(R, lower=0)
    cond = float(np.abs(R).sum(axis=0).max() * np.abs(Rinv).sum(axis=0).max())
    if not cond <= cond_limit:
        detail = _inseparable(Aw, names, rtol=1.0 / cond_limit)
        raise ValueError(
            f"the design matrix is ill-conditioned: condition number {cond:.3g} (of the column-"
            f"equilibrated, whitened matrix) exceeds cond_limit={cond_limit:g}"
            + (f"; the nearly dependent unknowns are {detail}" if detail else "")
            + ". Add or move observations, or raise cond_limit if this many lost digits are acceptable."
        )
    if cond > cond_warn:
        warnings.warn(
            f"the design matrix is ill-conditioned: condition number {cond:.3g} > cond_warn={cond_warn:g}; "
            f"about {int(np.log10(cond))} of 16 digits of the unknowns are lost.",
            IllConditionedWarning,
            stacklevel=4,
        )
    return _Factored(A, l, kind, Pm, Rw, names, lw, col, qr, tau, Rinv, cond)


class _Factored(NamedTuple):
    """What :func:`_factorize` found (internal)."""

    A: np.ndarray
    l: np.ndarray
    kind: str
    Pm: np.ndarray
    Rw: np.ndarray | None
    names: tuple
    lw: np.ndarray
    col: np.ndarray
    qr: np.ndarray
    tau: np.ndarray
    Rinv: np.ndarray
    cond: float


def _finish(f, stacklevel=4):
    """The solution ``x, v, Qxx`` and the :class:`Adjustment` of a :func:`_factorize` result."""
    A, l, kind, Pm, Rw, names, lw, col, qr, tau, Rinv, cond = f
    n, u = A.shape
    Q1, _, info = lapack.dorgqr(qr, tau)
    x = (Rinv @ (Q1.T @ lw)) / col
    Qxx = (Rinv @ Rinv.T) / (col[:, None] * col[None, :])
    Qxx = 0.5 * (Qxx + Qxx.T)
    v = A @ x - l
    r = n - u
    if r == 0:
        warnings.warn(
            f"the redundancy is zero ({n} observations for {u} unknowns): the residuals are zero and "
            "nothing is checked. Add observations to detect blunders.",
            NothingCheckedWarning,
            stacklevel=stacklevel,
        )
    Pstore = Pm if kind != "full" else Pm.copy()
    return Adjustment(
        A=A.copy(), l=l.copy(), P=Pstore, x=x, v=v, Qxx=Qxx, r=r, names=names, _Q1=Q1, _Rw=Rw, cond=cond
    )
