"""What a relative orientation returns and how it is judged (Molnár 1.2.2).

- :class:`RelativeOrientation` (one pair) and :class:`BatchRelativeOrientation` (many
  pairs): the five elements ``omega, phi, kappa, tan_tau, tan_nu`` (radians; the base
  ratios (1.3), (1.4)), the residuals ``v = y''_0 - y'`` of (1.9) in mm, the adjustment
  (``Qxx``, ``Qvv``) and the iteration history (:class:`IterationStep`,
  :func:`format_history`).
- :class:`ConvergenceError` and :class:`WeakGeometryError`, both subclasses of ``ValueError``.
- The criteria every solver applies: a solution is accepted only at a stationary point
  (scaled gradient below :data:`GTOL`, round-off level :data:`V_EXACT`) whose
  column-scaled Jacobian has a condition number below :data:`COND_LIMIT`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .adjust import Adjustment
from .rotation import rotation_matrix
from .stereogram import UNKNOWNS

__all__ = [
    "Attempt",
    "ImplausibleOrientationWarning",
    "ConvergenceError",
    "WeakGeometryError",
    "IterationStep",
    "RelativeOrientation",
    "BatchRelativeOrientation",
    "format_history",
    "format_attempts",
]


class ConvergenceError(ValueError):
    """Relative orientation found no stationary point (or Molnár's iteration did not converge).

    Attributes
    ----------
    history : list of IterationStep
        What happened in each iteration (increments, tan_tau, tan_nu, rms v).
    cause : str
        "divergence", "stall" (no step lowers the sum of squares), "iterations"
        (``max_iter`` reached) or "" when not known.
    """

    def __init__(self, message, history=(), *, cause=""):
        super().__init__(message)
        self.history = list(history)
        self.cause = cause


class ImplausibleOrientationWarning(UserWarning):
    """The returned minimum is a least-squares solution, but not a plausible orientation.

    Issued by :func:`numphot.orientation.relative_orientation` when the remainder
    y-parallaxes are far above what image measurements give (``sigma0`` above
    :data:`SIGMA_WARN` times the a-priori ``sigma``) or the base direction is far from the
    x axis (``|tan_tau|`` or ``|tan_nu|`` above :data:`TAN_WARN`). The message names the
    likely causes: a blunder, wrong units, another minimum; ``result.attempts`` lists the
    minima found.
    """


class Attempt(NamedTuple):
    """One start of the least-squares solver and where it ended.

    ``start`` names it ("zero", "initial", "linear", "eight-point", "five-point",
    "given"); ``success`` is True when it reached a stationary point, ``S`` is the sum of
    squares ``v^T P v`` there (mm^2), ``iterations`` its iterations, ``stationary`` the same as
    ``success``, ``elements`` the five elements it ended at (radians; NaN when it failed).
    """

    start: str
    success: bool
    S: float
    iterations: int
    stationary: bool = False
    elements: tuple = ()


class WeakGeometryError(ValueError):
    """The points cannot separate two of the five elements (weak or critical geometry).

    Attributes
    ----------
    cond : float
        Condition number of the column-scaled Jacobian (inf when singular).
    pair : tuple of str
        The two unknowns that cannot be separated (largest components of the weakest direction).
    history : list of IterationStep
    """

    def __init__(self, message, history=(), *, cond=float("nan"), pair=()):
        super().__init__(message)
        self.history = list(history)
        self.cond = cond
        self.pair = tuple(pair)


class IterationStep(NamedTuple):
    """One iteration (angles in radians, rms_v in mm).

    For Molnár's iteration the increments are those added to the angles; for the
    least-squares solver they are the rotation of the transformed photograph about the
    model axes (zero for a rejected step), ``damping`` the Levenberg-Marquardt factor
    after the step, ``gradient`` the scaled gradient before it and ``accepted`` whether
    the step lowered the sum of squares.
    """

    iteration: int
    domega: float
    dphi: float
    dkappa: float
    omega: float
    phi: float
    kappa: float
    tan_tau: float
    tan_nu: float
    rms_v: float
    damping: float = float("nan")
    gradient: float = float("nan")
    accepted: bool = True


@dataclass(frozen=True)
class RelativeOrientation:
    """Result of :func:`relative_orientation` (Molnár 1.2.2).

    Attributes
    ----------
    omega, phi, kappa : float
        Rotation of the right photograph (radians, (1.1)), sums of the increments.
    tan_tau, tan_nu : float
        ``Bz / Bx`` (1.3) and ``By / Bx`` (1.4).
    v : ndarray (n,)
        Residuals ``v = y''_0 - y' = -p_y0`` (mm) of the last iteration, (1.8), (1.21).
    iterations : int
    history : list of IterationStep
    adjustment : numphot.adjust.Adjustment
        The linearized problem at the result (``Qvv``, ``Qxx``, ...): for "lsq" the full
        Jacobian of (1.9) (:func:`jacobian_1_9`), for "molnar" the (1.21) of the last
        iteration. Its ``Qxx`` refers to small rotations of the transformed photograph
        about the model axes and ``tan_tau, tan_nu``; for tilts of 0.1 rad the cofactors of
        ``omega, phi, kappa`` (and of the correlated ``tan_tau``) differ from these by up to
        about 10 %.
    c : float
        Principal distance (mm).
    right_t : ndarray (n, 2)
        Right photograph transformed by the final angles, (1.2).
    names : tuple of str or None
    system : str
        "first" (1.9) or "second" (IV.18).
    method : str
        "lsq" (least squares, the default) or "molnar" (Molnár's iteration 1.2.2.3).
    start : str
        Which start gave the result: "zero", "initial", "linear" or "given".
    stationary : bool or None
        True when the result is a least-squares stationary point (always for "lsq";
        for "molnar" it tells whether the fixed point happens to be one).
    gradient : float
        Scaled gradient at the result (cosine between v and the Jacobian's columns).
    cond : float
        Condition number of the column-scaled Jacobian at the result ("lsq").
    attempts : tuple of Attempt
        Every start tried: ``(start, success, S, iterations, stationary, elements)``.
    """

    omega: float
    phi: float
    kappa: float
    tan_tau: float
    tan_nu: float
    v: np.ndarray
    iterations: int
    history: list
    adjustment: Adjustment
    c: float
    right_t: np.ndarray
    names: tuple | None = None
    system: str = "first"
    method: str = "molnar"
    start: str = "zero"
    stationary: bool | None = None
    gradient: float = float("nan")
    cond: float = float("nan")
    attempts: tuple = ()

    @property
    def tau(self):
        """``arctan(tan_tau)`` (radians), Molnár 1.2.2.3."""
        return float(np.arctan(self.tan_tau))

    @property
    def nu(self):
        """``arctan(tan_nu)`` (radians)."""
        return float(np.arctan(self.tan_nu))

    @property
    def A(self):
        """Rotation matrix (1.1) of the right photograph."""
        return rotation_matrix(self.omega, self.phi, self.kappa)

    @property
    def elements(self):
        """``(omega, phi, kappa, tan_tau, tan_nu)`` as an array."""
        return np.array([self.omega, self.phi, self.kappa, self.tan_tau, self.tan_nu])

    @property
    def rms_v(self):
        """Root mean square of the remainder y-parallaxes (mm)."""
        return float(np.sqrt(np.mean(self.v ** 2)))


@dataclass(frozen=True)
class BatchRelativeOrientation:
    """Result of :func:`relative_orientation_batch` for ``m`` pairs of ``n`` points.

    Attributes
    ----------
    omega, phi, kappa, tan_tau, tan_nu : ndarray (m,)
    v : ndarray (m, n)
        Residuals of the last iteration (mm), as in :class:`RelativeOrientation`.
    Qvv : ndarray (m, n, n) or None
        Cofactor matrices of the residuals of the last iteration (unit weights).
    Qxx : ndarray (m, 5, 5)
        Cofactor matrices of ``(domega, dphi, dkappa, tan_tau, tan_nu)``.
    iterations : ndarray (m,) of int
    converged : ndarray (m,) of bool
    cause : ndarray (m,) of str or None
        Why a pair has no solution ("divergence", "stall", "iterations", "weak geometry").
    start : ndarray (m,) of str or None
        Which start gave each result.
    cond : ndarray (m,) or None
        Condition number of the column-scaled Jacobian at each solution.
    """

    omega: np.ndarray
    phi: np.ndarray
    kappa: np.ndarray
    tan_tau: np.ndarray
    tan_nu: np.ndarray
    v: np.ndarray
    Qvv: np.ndarray | None
    Qxx: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    cause: np.ndarray | None = None
    start: np.ndarray | None = None
    cond: np.ndarray | None = None

    @property
    def sigma0(self):
        """``sqrt(v^T v / (n - 5))`` per pair (mm)."""
        n = self.v.shape[1]
        return np.sqrt(np.sum(self.v ** 2, axis=1) / (n - 5))

    @property
    def elements(self):
        """Array (m, 5): ``omega, phi, kappa, tan_tau, tan_nu``."""
        return np.column_stack([self.omega, self.phi, self.kappa, self.tan_tau, self.tan_nu])
#: Default a-priori standard deviation of one y-parallax (mm) when the caller gives none.
SIGMA_PRIOR = 0.02
#: ``sigma0`` above this many a-priori ``sigma``: the residuals are implausible (a warning).
SIGMA_WARN = 5.0
#: ``|tan_tau|`` or ``|tan_nu|`` above this: the base is more than 45 degrees off the x axis.
TAN_WARN = 1.0
#: Condition number of the column-scaled Jacobian above which the geometry is refused as weak.
COND_LIMIT = 1e6
#: Scaled gradient (cosine between v and each column of the Jacobian) of a stationary point.
GTOL = 1e-6
#: Residuals (rms, mm) below which a fit counts as exact: the scaled gradient is measured
#: against ``max(|v|, V_EXACT sqrt(n))``, so that round-off residuals of error-free data
#: (about 1e-13 mm) pass the stationarity test.
V_EXACT = 1e-6


def _vfloor(P):
    """:data:`V_EXACT` in the units of the whitened residuals (``sqrt(P) v``)."""
    if P is None:
        return V_EXACT
    Pa = np.asarray(P, float)
    d = Pa if Pa.ndim == 1 else np.diag(Pa)
    return V_EXACT * math.sqrt(float(np.mean(d)))


def _pair_of_unknowns(vec, names=UNKNOWNS):
    """The two unknowns with the largest components of a (near) null vector."""
    order = np.argsort(-np.abs(vec))
    return names[int(order[0])], names[int(order[1])]


def _scaled_condition(J, direction=False):
    """Condition number of the column-scaled Jacobian (n, 5), and its weakest direction.

    The number is the 1-norm estimate ``|R|_1 |R^-1|_1`` with ``R`` the Cholesky factor
    of the scaled normal matrix (the triangular factor of the QR decomposition of the
    scaled Jacobian, as in :func:`numphot.adjust.adjust` and the batch solver); the
    direction (eigenvector of the smallest eigenvalue) is computed only when asked for.
    """
    col = np.sqrt(np.einsum("ij,ij->j", J, J))
    col[col == 0] = 1.0
    Js = J / col
    N = Js.T @ Js
    try:
        Lc = np.linalg.cholesky(N)
        cond = float(np.abs(Lc).sum(1).max() * np.abs(np.linalg.inv(Lc)).sum(1).max())
    except np.linalg.LinAlgError:
        cond = float("inf")
    if not direction:
        return cond, None
    return cond, np.linalg.eigh(N)[1][:, 0]


def _weak_geometry_error(cond, vec, cond_limit, history=()):
    a, b = _pair_of_unknowns(vec)
    what = "singular" if not np.isfinite(cond) or cond > 1e15 else f"{cond:.3g}"
    return WeakGeometryError(
        "these points cannot determine the five elements of relative orientation reliably (weak "
        f"geometry): the condition number of the scaled normal equations' square root is {what} "
        f"(limit cond_limit={cond_limit:g}); {a} and {b} cannot be separated by these points "
        "(critical configuration). Add points in all three columns and in the top, middle and "
        "bottom rows, or over ground with relief.", history, cond=cond, pair=(a, b))


# ----------------------------------------------------------------------------- display
def format_history(result):
    """The iteration history of a result (or a ConvergenceError) as a text table.

    Examples
    --------
    >>> from numphot.orientation import relative_orientation
    >>> from numphot.simulate import pair
    >>> p = pair(seed=1)
    >>> print(format_history(relative_orientation(p.left, p.right, p.c)).splitlines()[0])
     it      domega        dphi      dkappa     tan_tau      tan_nu    rms v [mm]
    """
    if not hasattr(result, "history"):
        raise TypeError("result must be a RelativeOrientation or a ConvergenceError (with .history); got "
                        f"{type(result).__name__}.")
    hist = result.history
    lines = [f"{'it':>3} {'domega':>11} {'dphi':>11} {'dkappa':>11} {'tan_tau':>11} {'tan_nu':>11}"
             f" {'rms v [mm]':>13}"]
    for h in hist:
        lines.append(f"{h.iteration:>3} {h.domega:>11.3e} {h.dphi:>11.3e} {h.dkappa:>11.3e} "
                     f"{h.tan_tau:>11.7f} {h.tan_nu:>11.7f} {h.rms_v:>13.3e}")
    return "\n".join(lines)


def format_attempts(result):
    """The starts of a least-squares orientation and the minima they reached, as a text table.

    One row per :class:`Attempt`: the start, whether it reached a stationary point, its
    sum of squares ``v^T P v`` (mm^2), iterations, and the elements it ended at (radians).

    Examples
    --------
    >>> from numphot.orientation import relative_orientation
    >>> from numphot.simulate import pair
    >>> p = pair(seed=1)
    >>> print(format_attempts(relative_orientation(p.left, p.right, p.c)).splitlines()[0])
    start         stationary   sum v^2 [mm^2]    it     omega       phi     kappa   tan_tau    tan_nu
    """
    lines = [f"{'start':<13} {'stationary':>10} {'sum v^2 [mm^2]':>16} {'it':>5} {'omega':>9} {'phi':>9} "
             f"{'kappa':>9} {'tan_tau':>9} {'tan_nu':>9}"]
    if not hasattr(result, "attempts"):
        raise TypeError(f"result must be a RelativeOrientation (with .attempts); got {type(result).__name__}.")
    for a in result.attempts:
        el = " ".join(f"{e:>9.5f}" for e in a.elements)
        lines.append(f"{a.start:<13} {str(a.stationary):>10} {a.S:>16.4e} {a.iterations:>5} {el}")
    return "\n".join(lines)
