"""Molnár's relative orientation by constructing a normal stereogram (Molnár 1.2.2, App. IV).

The left photograph stays where it is; its axes are the model system. The right
photograph is first turned parallel to the left one by ``omega, phi, kappa`` (1.1) and
re-projected onto ``z = -c`` (1.2), giving ``(x''_t, y''_t)``. Then its projection centre
is moved by ``-By`` and ``-Bz`` onto the x axis of the model system: the new, computed
right photograph with centre ``S''_0 = (Bx, 0, 0)`` forms a *normal stereogram* with
the left one, so corresponding points have the same y (1.6). The base components
enter only as ``tan_tau = Bz / Bx`` (1.3) and ``tan_nu = By / Bx`` (1.4).

Conventions: those of :mod:`numphot.rotation` (right-handed, image vector
``(x, y, -c)``, radians, ``A`` maps the right photograph's image vector into the model
system). Image coordinates in mm. The residual is Molnár's ``v = y''_0 - y'``, the
negative of the remainder y-parallax ``p_y0 = y' - y''_0`` (1.8), and equals
``A x - l`` of :mod:`numphot.adjust` with ``l = y' - y''_t`` (1.9), (1.21).

Sign fixes found by deriving the formulas (see :func:`symbolic_coplanarity`):

* (1.9) prints ``f``; it is the principal distance ``c``.
* (IV.15) as printed lacks the factor ``1/c`` of the ``tan_tau`` term; the determinant
  gives ``(x''_t y''_0 - x''_0 y''_t) tan_tau / c + (x''_t - x''_0) tan_nu = 0``.
* The "dangerous" expression for ``x''_0`` after (1.14) follows from (IV.15) as
  ``x''_t (c tan_nu + tan_tau y''_0) / (c tan_nu + tan_tau y''_t)``; the printed minus
  signs are wrong (checked numerically on error-free pairs).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ._validate import principal_distance
from .adjust import Adjustment, adjust
from .rotation import project, rotation_matrix

__all__ = [
    "ConvergenceError",
    "IterationStep",
    "RelativeOrientation",
    "BatchRelativeOrientation",
    "symbolic_coplanarity",
    "observation_equations",
    "observation_equations_second_system",
    "coplanarity_determinant",
    "y0",
    "x0",
    "X0_METHODS",
    "x0_gain",
    "X0_GAIN_COORDINATES",
    "normal_image_of_ray",
    "px0_second_system",
    "x0_second_system",
    "default_Bx",
    "model_coordinates",
    "normal_stereogram",
    "relative_orientation",
    "relative_orientation_second_system",
    "relative_orientation_batch",
    "relor_sample",
    "format_history",
]

UNKNOWNS = ("domega", "dphi", "dkappa", "tan_tau", "tan_nu")
#: Points closer than this (mm) in a photograph count as the same point.
COINCIDENT_TOL = 1e-6
#: Two measurements of one point may differ by this much in the other photograph (mm).
REPEAT_TOL = 0.5
#: Smallest/largest singular value of the centred point cloud below this: collinear.
COLLINEAR_RTOL = 1e-6


class ConvergenceError(ValueError):
    """The iteration of Molnár 1.2.2.3 did not converge.

    Attributes
    ----------
    history : list of IterationStep
        What happened in each iteration (increments, tan_tau, tan_nu, rms v).
    """

    def __init__(self, message, history=()):
        super().__init__(message)
        self.history = list(history)


@dataclass(frozen=True)
class IterationStep:
    """One iteration of Molnár 1.2.2.3 (angles in radians, rms_v in mm)."""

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
        The least-squares solution of the last iteration (``Qvv``, ``Qxx``, ...). Its
        ``Qxx`` refers to the unknowns of (1.21): small rotations about the model axes and
        ``tan_tau, tan_nu``; for tilts of 0.1 rad the cofactors of ``omega, phi, kappa``
        (and of the correlated ``tan_tau``) differ from these by up to about 10 %.
    c : float
        Principal distance (mm).
    right_t : ndarray (n, 2)
        Right photograph transformed by the final angles, (1.2).
    names : tuple of str or None
    system : str
        "first" (1.21) or "second" (IV.21).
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

    @property
    def sigma0(self):
        """``sqrt(v^T v / (n - 5))`` per pair (mm)."""
        n = self.v.shape[1]
        return np.sqrt(np.sum(self.v ** 2, axis=1) / (n - 5))

    @property
    def elements(self):
        """Array (m, 5): ``omega, phi, kappa, tan_tau, tan_nu``."""
        return np.column_stack([self.omega, self.phi, self.kappa, self.tan_tau, self.tan_nu])


# ----------------------------------------------------------------------------- sympy
@functools.lru_cache(maxsize=1)
def symbolic_coplanarity():
    """Derive Molnár (1.5)-(1.14), (1.21) and (IV.15)-(IV.20) with sympy.

    Every expression comes from a coplanarity determinant of Fig. 1 or from a
    first-order expansion of (1.2); nothing is typed in from the print. The numerical
    functions of this module are tested against these expressions.

    Returns
    -------
    dict
        ``"symbols"``: dict of the sympy symbols ``x1, y1`` (left ``x', y'``), ``xt, yt``
        (``x''_t, y''_t``), ``x0, y0`` (``x''_0, y''_0``), ``c, tan_tau, tan_nu, Bx, By, Bz``,
        ``domega, dphi, dkappa``; and the expressions

        * ``"det_SSM"`` -- det[[Bx, By, Bz], [x', y', -c], [x''_t, y''_t, -c]];
        * ``"1.5"`` -- det_SSM / (Bx c) with (1.3), (1.4) (``= 0``);
        * ``"1.7"`` -- ``y''_0``; ``"1.9"`` -- ``v`` (``= y''_0 - y'``);
        * ``"1.10"``, ``"1.11"``, ``"1.12"`` -- ``x''_0(x''_tau, y''_tau)``, ``x''_tau``,
          ``y''_tau``; ``"1.13"``, ``"1.14"``, ``"x0_unsatisfactory"``, ``"x0_dangerous"``;
        * ``"1.21"`` -- the linearized observation equation (left-hand side ``= v``);
        * ``"coefficients_1.21"`` -- its coefficients of ``domega, dphi, dkappa,
          tan_tau, tan_nu`` and the absolute term ``l`` (``A x - l = v``);
        * ``"IV.15"``, ``"IV.16"``, ``"IV.19"``, ``"IV.20"``.

    Examples
    --------
    >>> s = symbolic_coplanarity()
    >>> s["coefficients_1.21"][:3]
    [c + y_t**2/c, -x_t*y_t/c, x_t]
    >>> s["x0_dangerous"]
    x_t*(c*tan_nu + tan_tau*y_0)/(c*tan_nu + tan_tau*y_t)
    """
    import sympy as sp

    x1, y1, xt, yt, x0s, y0s = sp.symbols("x' y' x_t y_t x_0 y_0", real=True)
    xtau, ytau = sp.symbols("x_tau y_tau", real=True)
    c = sp.symbols("c", positive=True)
    tt, tn = sp.symbols("tan_tau tan_nu", real=True)
    Bx = sp.symbols("B_x", positive=True)
    By, Bz = sp.symbols("B_y B_z", real=True)
    dw, dp, dk = sp.symbols("domega dphi dkappa", real=True)
    base = {By: tn * Bx, Bz: tt * Bx}

    def det(r0, r1, r2):
        return sp.Matrix([r0, r1, r2]).det()

    def solve_linear(expr, var):        # every equation here is linear in the wanted variable
        expr = sp.expand(expr)
        return sp.factor(sp.cancel(-expr.subs(var, 0) / sp.diff(expr, var)))

    det_SSM = det([Bx, By, Bz], [x1, y1, -c], [xt, yt, -c])
    e15 = sp.expand(det_SSM.subs(base) / (Bx * c))
    # (1.6): normal stereogram det[[Bx,0,0],[x',y',-c],[x0,y0,-c]] = 0  ->  y' = y0
    e16 = solve_linear(det([Bx, 0, 0], [x1, y1, -c], [x0s, y0s, -c]), y0s)
    # (1.5) reads  y' - y_t = T  with T the tan_tau and tan_nu terms; calling the y' on the
    # left y''_0 (1.6) gives (1.7) y''_0 = y_t + T (the y' inside T stays: recursive)
    y0_17 = sp.expand(e15 + y1)
    v_19 = sp.expand(y0_17 - y1)                        # (1.8): v = -(y' - y''_0) = (1.5)
    # (1.10)-(1.12): intermediate photograph "tau" (moved by By only), then by Bz
    x0_110 = solve_linear(det([0, 0, Bz], [xtau, ytau, -c], [x0s, y0s, -c]), x0s)
    xtau_111 = solve_linear(det([0, By, 0], [xt, yt, -c], [xtau, ytau, -c]), xtau)
    ytau_112 = solve_linear(det([Bx, 0, Bz], [x1, y1, -c], [xtau, ytau, -c]).subs(base), ytau)
    x0_113 = sp.factor(x0_110.subs(ytau, ytau_112).subs(xtau, xtau_111))
    x0_114 = sp.factor(x0_113.subs(y0s, y1))
    # the "unsatisfactory" route: move by Bz first (a central scaling s of the bundle), then by By
    s_ = sp.symbols("s", positive=True)
    s_sol = solve_linear(det([Bx, By, 0], [x1, y1, -c], [s_ * xt, s_ * yt, -c]).subs(base), s_)
    x0_unsat = sp.factor(xt * s_sol)
    # (IV.15): det[[0,By,Bz],[xt,yt,-c],[x0,y0,-c]] / (Bx c); solved for x0: the "dangerous" one
    e_iv15 = sp.expand(det([0, By, Bz], [xt, yt, -c], [x0s, y0s, -c]).subs(base) / (Bx * c))
    x0_dangerous = sp.factor(solve_linear(e_iv15, x0s))
    px0, py0 = sp.symbols("p_x0 p_y0", real=True)
    e_iv16 = sp.expand((e15 + e_iv15).subs({x0s: x1 - px0, y0s: y1 - py0}))
    px0_iv20 = sp.factor(x1 - x0_114)
    x0_iv19 = xt * (1 + px0 * tt / c)
    # (1.21): rotate the transformed photograph by small angles (1.1), re-project (1.2) and
    # keep the first-order terms of y''_t; only the term -(y' - y''_t) of (1.9) is linearized
    Rw = sp.Matrix([[1, 0, 0], [0, sp.cos(dw), -sp.sin(dw)], [0, sp.sin(dw), sp.cos(dw)]])
    Rp = sp.Matrix([[sp.cos(dp), 0, sp.sin(dp)], [0, 1, 0], [-sp.sin(dp), 0, sp.cos(dp)]])
    Rk = sp.Matrix([[sp.cos(dk), -sp.sin(dk), 0], [sp.sin(dk), sp.cos(dk), 0], [0, 0, 1]])
    X = Rw * Rp * Rk * sp.Matrix([xt, yt, -c])
    y_new = -c * X[1] / X[2]
    zero = {dw: 0, dp: 0, dk: 0}
    coeff = [sp.expand(sp.diff(y_new, d).subs(zero)) for d in (dw, dp, dk)]
    y_lin = yt + sum(k * d for k, d in zip(coeff, (dw, dp, dk)))
    e121 = sp.expand(v_19 + (y_lin - yt))
    coeff += [sp.factor(sp.diff(v_19, tt)), sp.expand(sp.diff(v_19, tn))]
    l_121 = y1 - yt
    symbols = dict(x1=x1, y1=y1, xt=xt, yt=yt, x0=x0s, y0=y0s, xtau=xtau, ytau=ytau, c=c,
                   tan_tau=tt, tan_nu=tn, Bx=Bx, By=By, Bz=Bz, domega=dw, dphi=dp,
                   dkappa=dk, px0=px0, py0=py0)
    return {
        "symbols": symbols, "det_SSM": det_SSM, "1.5": e15, "1.6": e16, "1.7": y0_17,
        "1.9": v_19, "1.10": x0_110, "1.11": xtau_111, "1.12": ytau_112, "1.13": x0_113,
        "1.14": x0_114, "x0_unsatisfactory": x0_unsat, "x0_dangerous": x0_dangerous,
        "1.21": e121, "coefficients_1.21": coeff, "l_1.21": l_121, "IV.15": e_iv15,
        "IV.16": e_iv16, "IV.19": x0_iv19, "IV.20": px0_iv20,
    }


# ----------------------------------------------------------------------------- checks
def _as_points(value, what):
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be numbers, an array of shape (n, 2) in mm.") from None
    return arr


def _point_label(names, i):
    return f"point {names[i]!r}" if names is not None else f"point index {i}"


def _validate(left, right, c, names=None, *, min_points=5):
    left = _as_points(left, "left")
    right = _as_points(right, "right")
    if left.ndim != 2 or left.shape[1] != 2:
        raise ValueError(f"left must be an array of shape (n, 2) of image coordinates (mm); got {left.shape}.")
    if right.shape != left.shape:
        raise ValueError(f"left and right must have the same shape (one row per point in both "
                         f"photographs); got {left.shape} and {right.shape}.")
    n = left.shape[0]
    if names is not None:
        names = tuple(str(s) for s in names)
        if len(names) != n:
            raise ValueError(f"names must name each of the {n} points; got {len(names)} names.")
    c = principal_distance(c)
    for arr, side in ((left, "left"), (right, "right")):
        bad = ~np.isfinite(arr)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            good = int((np.isfinite(left).all(1) & np.isfinite(right).all(1)).sum())
            raise ValueError(
                f"relative orientation needs at least {min_points} points with finite coordinates; "
                f"{_point_label(names, i)} has {'NaN' if np.isnan(arr[i, j]) else 'inf'} in "
                f"{'xy'[j]} of the {side} photograph ({good} of {n} points are finite). "
                "Remove it or measure it again.")
    if n < min_points:
        raise ValueError(f"relative orientation needs at least {min_points} points with finite "
                         f"coordinates; got {n}. Measure more points (Molnár recommends 10-15, "
                         "at least 8 to be able to check them).")
    # A point measured twice (as in Molnár's example D) coincides in both photographs and
    # adds redundancy; two points that share a place in one photograph only are a mix-up.
    dist = {side: np.linalg.norm(arr[:, None, :] - arr[None, :, :], axis=-1)
            for arr, side in ((left, "left"), (right, "right"))}
    for side, other in (("left", "right"), ("right", "left")):
        same = np.triu(dist[side] < COINCIDENT_TOL, k=1)
        mixed = same & (dist[other] > REPEAT_TOL)
        if mixed.any():
            i, j = np.argwhere(mixed)[0]
            raise ValueError(f"{_point_label(names, i)} and {_point_label(names, j)} coincide in the "
                             f"{side} photograph but lie {dist[other][i, j]:.3f} mm apart in the {other} "
                             "one: two ground points cannot share an image point. Check the point "
                             "numbers of these measurements.")
    distinct = n - int(np.triu(dist["left"] < COINCIDENT_TOL, k=1).any(axis=0).sum())
    if distinct < min_points:
        raise ValueError(f"the {n} points coincide at only {distinct} distinct places; relative "
                         f"orientation needs at least {min_points} different places (a point measured "
                         "twice adds a check, not geometry). Measure further points.")
    for arr, side in ((left, "left"), (right, "right")):
        s = np.linalg.svd(arr - arr.mean(0), compute_uv=False)
        if s[-1] <= COLLINEAR_RTOL * s[0]:
            raise ValueError(f"the points are collinear in the {side} photograph; relative orientation "
                             "needs points spread over the model area (e.g. Molnár's 1010 ... 2050 "
                             "in three columns and five rows).")
    return left, right, c, names


# ----------------------------------------------------------------------------- formulas
def _split(xy):
    xy = np.asarray(xy, dtype=float)
    return xy[..., 0], xy[..., 1]


def coplanarity_determinant(left, right_t, c, tan_tau, tan_nu):
    """The coplanarity determinant (S'S''M) of Molnár 1.2.2.2.1, divided by ``Bx c``.

    ``det[[1, tan_nu, tan_tau], [x', y', -c], [x''_t, y''_t, -c]] / c`` per point; it is the
    left-hand side of (1.5) and vanishes for error-free, correctly oriented points. mm.

    Examples
    --------
    >>> coplanarity_determinant([[0.0, 10.0]], [[-90.0, 10.0]], 152.0, 0.0, 0.0)
    array([0.])
    """
    l = np.asarray(left, float)
    r = np.asarray(right_t, float)
    n = l.shape[:-1]
    one = np.ones(n)
    B = np.stack(np.broadcast_arrays(one, np.asarray(tan_nu, float)[..., None] * one,
                                     np.asarray(tan_tau, float)[..., None] * one), -1)
    U = np.concatenate([l, np.full(n + (1,), -float(c))], -1)
    W = np.concatenate([r, np.full(n + (1,), -float(c))], -1)
    return np.linalg.det(np.stack([B, U, W], -2)) / float(c)


def y0(left, right_t, c, tan_tau, tan_nu):
    """``y''_0`` of the constructed right photograph, Molnár (1.7).

    ``y''_0 = y''_t + (x' y''_t - x''_t y') tan_tau / c + (x' - x''_t) tan_nu`` (mm); for a
    correctly oriented, error-free pair ``y''_0 = y'`` (1.6).

    Parameters
    ----------
    left : array_like (..., n, 2)
        ``(x', y')`` in mm.
    right_t : array_like (..., n, 2)
        ``(x''_t, y''_t)``: right photograph transformed by (1.2), mm.
    c : float
        Principal distance (mm).
    tan_tau, tan_nu : float or array_like (...)
        (1.3), (1.4).

    Returns
    -------
    ndarray (..., n)

    Examples
    --------
    >>> float(y0([[0.0, 10.0]], [[-90.0, 9.0]], 152.0, 0.0, 1 / 90)[0])
    10.0
    """
    x1, y1 = _split(left)
    xt, yt = _split(right_t)
    tt = np.asarray(tan_tau, float)[..., None]
    tn = np.asarray(tan_nu, float)[..., None]
    return yt + (x1 * yt - xt * y1) / c * tt + (x1 - xt) * tn


X0_METHODS = ("1.14", "1.13", "unsatisfactory", "dangerous")


def x0(left, right_t, c, tan_tau, tan_nu=None, *, method="1.14", y0_values=None):
    """``x''_0`` of the constructed right photograph, Molnár (1.13), (1.14) and the two alternatives.

    * ``"1.14"`` (recommended): ``x''_t (c + x' tan_tau) / (c + x''_t tan_tau)``;
    * ``"1.13"``: the same times ``y''_0 / y'`` -- blows up for points near ``y' = 0``;
    * ``"unsatisfactory"``: ``x''_t (y' - tan_nu x') / (y''_t - tan_nu x''_t)`` -- 0/0 near ``y = 0``;
    * ``"dangerous"``: ``x''_t (c tan_nu + tan_tau y''_0) / (c tan_nu + tan_tau y''_t)`` --
      0/0 when the base components are small (sign corrected, module docstring).

    All four agree for an error-free, correctly oriented pair; they differ in how they
    amplify errors of ``y``. mm.

    Parameters
    ----------
    left, right_t, c, tan_tau, tan_nu : see :func:`y0`
        ``tan_nu`` is needed by "unsatisfactory" and "dangerous" (and "1.13" when
        ``y0_values`` is not given).
    method : {"1.14", "1.13", "unsatisfactory", "dangerous"}
    y0_values : array_like (..., n), optional
        ``y''_0`` for "1.13" and "dangerous"; default (1.7).

    Returns
    -------
    ndarray (..., n)

    Raises
    ------
    ValueError
        For an unknown method or a missing ``tan_nu``.

    Examples
    --------
    >>> L, R = [[0.0, 50.0]], [[-90.0, 50.0]]
    >>> float(x0(L, R, 152.0, 0.0)[0])
    -90.0
    """
    if method not in X0_METHODS:
        raise ValueError(f"unknown method {method!r} for x''_0; use one of {X0_METHODS}.")
    x1, y1 = _split(left)
    xt, yt = _split(right_t)
    tt = np.asarray(tan_tau, float)[..., None]
    if method == "1.14":
        return xt * (c + x1 * tt) / (c + xt * tt)
    if tan_nu is None and not (method == "1.13" and y0_values is not None):
        raise ValueError(f"x''_0 by method {method!r} needs tan_nu.")
    if y0_values is None and method in ("1.13", "dangerous"):
        y0_values = y0(left, right_t, c, tan_tau, tan_nu)
    if method == "1.13":
        return xt * (np.asarray(y0_values, float) / y1) * (c + x1 * tt) / (c + xt * tt)
    tn = np.asarray(tan_nu, float)[..., None]
    if method == "unsatisfactory":
        return xt * (y1 - x1 * tn) / (yt - xt * tn)
    return xt * (c * tn + np.asarray(y0_values, float) * tt) / (c * tn + yt * tt)


X0_GAIN_COORDINATES = ("y'", "y''_t", "y''_0")


def x0_gain(left, right_t, c, tan_tau, tan_nu, *, method="1.14", coordinate="y'", dy=1e-3):
    """How much an error in one y coordinate moves ``x''_0`` (dimensionless gain).

    ``(x''_0(y + dy) - x''_0(y)) / dy`` per point for ``y`` one of the coordinates the
    expressions use besides ``x''_t``: the left ``y'``, the transformed right ``y''_t`` or
    the constructed ``y''_0``. The orientation is held fixed and ``y''_0`` is the (1.7)
    value of the unperturbed data unless it is the perturbed coordinate itself. (1.14)
    contains no y at all (gain 0); (1.13) has the gain ``-x''_t / y'`` for an error in
    ``y'`` -- large near the x axis; "unsatisfactory" and "dangerous" blow up where their
    denominators ``y''_t - tan_nu x''_t`` and ``c tan_nu + tan_tau y''_t`` vanish
    (Molnár 1.2.2.2.2).

    Parameters
    ----------
    left, right_t, c, tan_tau, tan_nu : see :func:`x0`
    method : one of :data:`X0_METHODS`
    coordinate : {"y'", "y''_t", "y''_0"}
    dy : float
        Size of the test error (mm).

    Returns
    -------
    ndarray (n,)

    Examples
    --------
    >>> L, R = [[45.0, 1.0]], [[-45.0, 1.0]]
    >>> float(x0_gain(L, R, 152.0, 0.0, 0.0, method="1.14")[0])
    0.0
    >>> round(float(x0_gain(L, R, 152.0, 0.0, 0.0, method="1.13")[0]), 1)
    45.0
    """
    if coordinate not in X0_GAIN_COORDINATES:
        raise ValueError(f"coordinate must be one of {X0_GAIN_COORDINATES}; got {coordinate!r}.")
    left = np.array(left, dtype=float)
    right_t = np.array(right_t, dtype=float)
    y0v = y0(left, right_t, c, tan_tau, tan_nu)
    ref = x0(left, right_t, c, tan_tau, tan_nu, method=method, y0_values=y0v)
    if coordinate == "y'":
        left[..., 1] += dy
    elif coordinate == "y''_t":
        right_t[..., 1] += dy
    else:
        y0v = y0v + dy
    moved = x0(left, right_t, c, tan_tau, tan_nu, method=method, y0_values=y0v)
    return (moved - ref) / dy


def normal_image_of_ray(right_t, c, Bx, By, Bz, Z):
    """Where points of one right ray appear in the normal photograph, for depths ``Z``.

    The ray from ``S'' = (Bx, By, Bz)`` through the transformed image point
    ``(x''_t, y''_t)`` (1.2) meets the plane ``Z`` at ``M``; ``M`` is imaged from
    ``S''_0 = (Bx, 0, 0)`` at ``(x''_0, y''_0) = -c (M_x - Bx, M_y) / M_z``. Different
    ``Z`` give different ``(x''_0, y''_0)`` unless ``By = Bz = 0``: the new photograph can
    only be constructed once the depth is known from the left photograph -- the
    recursivity of Molnár 1.2.2.2.3. mm.

    Parameters
    ----------
    right_t : array_like (2,)
    c, Bx, By, Bz : float
    Z : array_like (k,)
        Model depths (negative, below the centres), mm.

    Returns
    -------
    ndarray (k, 2)

    Examples
    --------
    >>> normal_image_of_ray([-40.0, 20.0], 152.0, 90.0, 0.0, 0.0, [-140.0, -160.0])
    array([[-40.,  20.],
           [-40.,  20.]])
    """
    xt, yt = np.asarray(right_t, float)
    Z = np.asarray(Z, float)
    lam = (Z - Bz) / -c                         # M = S'' + lam (x_t, y_t, -c)
    Mx = Bx + lam * xt
    My = By + lam * yt
    return np.column_stack([-c * (Mx - Bx) / Z, -c * My / Z])


def px0_second_system(left, right_t, c, tan_tau):
    """Horizontal parallax of the normal stereogram, Molnár (IV.20).

    ``p_x0 = (x' - x''_t) / (1 + x''_t tan_tau / c)`` (mm); equals ``x' - x''_0`` with
    ``x''_0`` from (1.14).

    Examples
    --------
    >>> float(px0_second_system([[0.0, 0.0]], [[-90.0, 0.0]], 152.0, 0.0)[0])
    90.0
    """
    x1, _ = _split(left)
    xt, _ = _split(right_t)
    tt = np.asarray(tan_tau, float)[..., None]
    return (x1 - xt) / (1 + xt * tt / c)


def x0_second_system(left, right_t, c, tan_tau):
    """``x''_0 = x''_t (1 + p_x0 tan_tau / c)``, Molnár (IV.19) with (IV.20). mm.

    Examples
    --------
    >>> float(x0_second_system([[0.0, 0.0]], [[-90.0, 0.0]], 152.0, 0.0)[0])
    -90.0
    """
    xt, _ = _split(right_t)
    tt = np.asarray(tan_tau, float)[..., None]
    return xt * (1 + px0_second_system(left, right_t, c, tan_tau) * tt / c)


def observation_equations(left, right_t, c):
    """Coefficients and absolute terms of Molnár's linearized observation equation (1.21).

    Row ``i``: ``(c + y_t^2/c, -x_t y_t / c, x_t, (x' y_t - x_t y')/c, x' - x_t)`` for the
    unknowns ``(domega, dphi, dkappa, tan_tau, tan_nu)`` and ``l = y' - y_t``, so that
    ``A x - l = v`` (numphot.adjust) with ``v = y''_0 - y'`` (1.8), (1.9). Here
    ``x_t, y_t`` are the right-photograph coordinates transformed by the current angles
    (1.2). Works on stacks ``(..., n, 2)``.

    Returns
    -------
    A : ndarray (..., n, 5)
    l : ndarray (..., n)

    Examples
    --------
    >>> A, l = observation_equations([[0.0, 0.0]], [[-90.0, 0.0]], 152.0)
    >>> A, l
    (array([[152.,  -0.,  -90.,   0.,  90.]]), array([0.]))
    """
    x1, y1 = _split(left)
    xt, yt = _split(right_t)
    A = np.stack([c + yt * yt / c, -xt * yt / c, xt, (x1 * yt - xt * y1) / c, x1 - xt], -1)
    return A, y1 - yt


def observation_equations_second_system(left, right_t, c, tan_tau, py0):
    """Coefficients and absolute terms of the second system, Molnár (IV.21).

    Row ``i``: ``(c + y_t^2/c, -x_t y_t/c, x_t, (y_t p_x0 - x_t p_y0)/c, p_x0)`` and
    ``l = p_y = y' - y_t``; ``p_x0`` by (IV.20) from the previous ``tan_tau`` and ``p_y0``
    (``= -v``) from the previous iteration: both make (IV.21) recursive.

    Examples
    --------
    >>> A, l = observation_equations_second_system([[0.0, 0.0]], [[-90.0, 0.0]], 152.0, 0.0, [0.0])
    >>> A[0, 4], l[0]
    (np.float64(90.0), np.float64(0.0))
    """
    x1, y1 = _split(left)
    xt, yt = _split(right_t)
    px0 = px0_second_system(left, right_t, c, tan_tau)
    py0 = np.asarray(py0, float)
    A = np.stack([c + yt * yt / c, -xt * yt / c, xt, (yt * px0 - xt * py0) / c, px0], -1)
    return A, y1 - yt


def default_Bx(px0):
    """Model base ``Bx`` by the convention of program MODEL, Molnár 1.2.2.5.

    ``Bx`` = mean horizontal parallax ``p_x0`` of the (first) model, so that model
    coordinates come out near photo scale; if that mean lies between 80 and 100 mm,
    ``Bx = 100`` mm (then X strip coordinates count models in hundreds of mm).

    Examples
    --------
    >>> default_Bx([88.0, 92.0]), default_Bx([60.0, 62.0])
    (100.0, 61.0)
    """
    px0 = np.asarray(px0, float)
    if px0.size == 0 or not np.all(np.isfinite(px0)):
        raise ValueError("default_Bx needs finite horizontal parallaxes p_x0 (mm).")
    mean = float(np.mean(px0))
    return 100.0 if 80.0 <= mean <= 100.0 else mean


def normal_stereogram(result, left, right, c=None):
    """Coordinates of the constructed normal stereogram after an orientation.

    Returns ``(x''_0, y''_0)`` (n, 2) of the new right photograph (1.14), (1.7) and the
    transformed right photograph ``(x''_t, y''_t)`` (1.2). mm.
    """
    c = result.c if c is None else float(c)
    left, right, c, _ = _validate(left, right, c, min_points=1)
    rt = project(rotation_matrix(result.omega, result.phi, result.kappa), right, c)
    yy = y0(left, rt, c, result.tan_tau, result.tan_nu)
    xx = x0(left, rt, c, result.tan_tau, result.tan_nu, method="1.14")
    return np.column_stack([xx, yy]), rt


def model_coordinates(result, left, right, c=None, *, Bx=None):
    """Model coordinates from the normal stereogram, Molnár (1.22).

    ``X_mod = Bx / p_x0 * (x', (y' + y''_0)/2, -c)`` with ``p_x0 = x' - x''_0``, ``x''_0`` by
    (1.14) and ``y''_0`` by (1.7). The model system is the left-photograph system with
    the scale fixed by ``Bx``.

    Parameters
    ----------
    result : RelativeOrientation
        Output of :func:`relative_orientation` (or anything with ``omega, phi, kappa,
        tan_tau, tan_nu, c``).
    left, right : array_like (n, 2)
        Image coordinates (mm) of the points wanted (need not be the orientation points).
    c : float, optional
        Principal distance; default ``result.c``.
    Bx : float, optional
        Base (mm). Default: :func:`default_Bx` of these points' ``p_x0`` (the convention
        of 1.2.2.5 for the first model of a strip).

    Returns
    -------
    ndarray (n, 3)
        ``X, Y, Z`` in the unit of ``Bx``.

    Raises
    ------
    ValueError
        For bad coordinates or a point with ``p_x0 <= 0`` (in front of the base).

    Examples
    --------
    >>> from numphot.simulate import pair
    >>> p = pair(seed=1)
    >>> res = relative_orientation(p.left, p.right, p.c)
    >>> X = model_coordinates(res, p.left, p.right, Bx=p.Bx)
    >>> bool(np.allclose(X, p.ground, atol=1e-8))
    True
    """
    c = result.c if c is None else float(c)
    xy0, _ = normal_stereogram(result, left, right, c)
    left = np.asarray(left, float)
    px0 = left[:, 0] - xy0[:, 0]
    if np.any(px0 <= 0):
        i = int(np.argmax(px0 <= 0))
        raise ValueError(f"point index {i} has horizontal parallax p_x0 = {px0[i]:.4g} mm <= 0; "
                         "it cannot be intersected (left and right coordinates swapped?).")
    if Bx is None:
        Bx = default_Bx(px0)
    Bx = float(Bx)
    if not np.isfinite(Bx) or Bx <= 0:
        raise ValueError(f"Bx must be a positive number (mm); got {Bx}.")
    m = Bx / px0
    return np.column_stack([m * left[:, 0], m * (left[:, 1] + xy0[:, 1]) / 2.0, -m * c])


# ----------------------------------------------------------------------------- solvers
def _initial_angles(initial):
    if initial is None:
        return np.zeros(3)
    if isinstance(initial, dict):
        try:
            return np.array([initial["omega"], initial["phi"], initial["kappa"]], float)
        except KeyError as exc:
            raise ValueError(f"initial needs keys 'omega', 'phi', 'kappa'; {exc} is missing.") from None
    if hasattr(initial, "omega") and hasattr(initial, "kappa"):
        return np.array([initial.omega, initial.phi, initial.kappa], float)
    arr = np.asarray(initial, float).ravel()
    if arr.size not in (3, 5) or not np.all(np.isfinite(arr)):
        raise ValueError("initial must be (omega, phi, kappa) in radians (optionally followed by "
                         f"tan_tau, tan_nu, which are not needed), a dict or a result; got {initial!r}.")
    return arr[:3].copy()


def _solve(left, right, c, *, initial, tol, max_iter, P, names, system, update="sum"):
    left, right, c, names = _validate(left, right, c, names)
    if update not in ("sum", "compose"):
        raise ValueError(f"update must be 'sum' (Molnár 1.2.2.3) or 'compose'; got {update!r}.")
    if not (max_iter >= 1):
        raise ValueError(f"max_iter must be at least 1; got {max_iter}.")
    ang = _initial_angles(initial)
    history = []
    prev_base = None
    py0 = np.zeros(len(left))
    tan_tau = 0.0
    for it in range(1, int(max_iter) + 1):
        try:
            rt = project(rotation_matrix(*ang), right, c)
        except ValueError as exc:
            raise ConvergenceError(
                f"relative orientation diverged in iteration {it}: {exc} Give better initial values "
                "(initial=(omega, phi, kappa)) or check for blunders.", history) from None
        if system == "first":
            D, l = observation_equations(left, rt, c)
        else:
            D, l = observation_equations_second_system(left, rt, c, tan_tau, py0)
        try:
            adj = adjust(D, l, P, names=UNKNOWNS)
        except ValueError as exc:
            raise ValueError("these points cannot determine the five elements of relative orientation "
                             f"(critical configuration): {exc} Add points in all three columns "
                             "and in the top, middle and bottom rows.") from None
        dw, dp, dk, tan_tau, tan_nu = (float(a) for a in adj.x)
        if update == "sum":
            ang = ang + (dw, dp, dk)
        else:                              # turn the transformed photograph by the increments
            from .rotation import angles_from_matrix
            ang = np.array(angles_from_matrix(rotation_matrix(dw, dp, dk) @ rotation_matrix(*ang)))
        rms = float(np.sqrt(np.mean(adj.v ** 2)))
        history.append(IterationStep(it, dw, dp, dk, *(float(a) for a in ang), tan_tau, tan_nu, rms))
        change = max(abs(dw), abs(dp), abs(dk))
        if prev_base is None:              # first iteration: tan_tau, tan_nu not yet compared
            change = max(change, 2 * tol)
        else:
            change = max(change, abs(tan_tau - prev_base[0]), abs(tan_nu - prev_base[1]))
        if not np.all(np.isfinite(ang)) or max(abs(a) for a in ang) > 1.5:
            raise ConvergenceError(
                f"relative orientation diverged: angles {ang.round(4).tolist()} rad after iteration "
                f"{it}. Give initial values or look for blunders.", history)
        prev_base = (tan_tau, tan_nu)
        py0 = -adj.v
        if change <= tol:
            return RelativeOrientation(float(ang[0]), float(ang[1]), float(ang[2]), tan_tau, tan_nu,
                                       adj.v.copy(), it, history, adj, c,
                                       project(rotation_matrix(*ang), right, c), names, system)
    last = history[-1]
    raise ConvergenceError(
        f"relative orientation did not converge in {max_iter} iterations (last increments "
        f"{last.domega:.2e}, {last.dphi:.2e}, {last.dkappa:.2e} rad, tolerance {tol:g}); see the "
        "attribute .history. Raise max_iter, loosen tol, or look for blunders.", history)


def relative_orientation(left, right, c, *, initial=None, tol=1e-12, max_iter=50, P=None, names=None,
                         update="sum"):
    """Relative orientation by constructing a normal stereogram, Molnár 1.2.2 (1.1)-(1.21).

    Iteration of 1.2.2.3: transform the right photograph by the accumulated angles
    ``omega = sum(domega)`` ... with (1.2); set up (1.21) for every point with these
    transformed coordinates; solve it by least squares (numphot.adjust) for the angle
    increments and for the *whole* ``tan_tau, tan_nu`` (not increments: their
    coefficients change with the transformed coordinates). Stop when the increments and
    the change of ``tan_tau, tan_nu`` are below ``tol``.

    Parameters
    ----------
    left, right : array_like (n, 2)
        Image coordinates (mm) of the same ``n >= 5`` points in the left and right photograph.
    c : float
        Principal distance (mm), the same for both photographs.
    initial : (omega, phi, kappa), dict or result, optional
        Starting angles (radians), e.g. the previous model's; default zeros.
    tol : float
        Convergence limit for the increments (radians) and the change of ``tan_tau``,
        ``tan_nu``.
    max_iter : int
    P : None or array_like, optional
        Weights of the y-parallax observations (numphot.adjust); default unit weights.
    names : sequence of str, optional
        Point numbers, used in error messages.
    update : {"sum", "compose"}
        "sum" (Molnár): ``omega = sum(domega)`` etc. "compose": the increments are a
        rotation of the transformed photograph, ``A <- R(domega, dphi, dkappa) A``, and
        the angles are read from ``A`` (same solution; fewer iterations for large tilts
        with a short By, Bz).

    Returns
    -------
    RelativeOrientation
        ``omega, phi, kappa, tan_tau, tan_nu, v, iterations, history, adjustment``.

    Raises
    ------
    ValueError
        Mismatched shapes, fewer than five points, NaN/inf, coincident or collinear
        points, ``c <= 0``, a critical point configuration (rank).
    ConvergenceError
        (a ValueError) no convergence in ``max_iter`` iterations or divergence; its
        ``history`` attribute holds the iterations.

    Examples
    --------
    >>> from numphot.simulate import pair
    >>> p = pair(omega=0.02, phi=-0.03, kappa=0.05, By=3.0, Bz=-2.0, seed=1)
    >>> res = relative_orientation(p.left, p.right, p.c)
    >>> [round(float(e), 10) for e in res.elements]
    [0.02, -0.03, 0.05, -0.0222222222, 0.0333333333]
    >>> res.iterations < 15, float(abs(res.v).max()) < 1e-9
    (True, True)
    """
    return _solve(left, right, c, initial=initial, tol=tol, max_iter=max_iter, P=P, names=names,
                  system="first", update=update)


def relative_orientation_second_system(left, right, c, *, initial=None, tol=1e-12, max_iter=50,
                                       P=None, names=None):
    """Relative orientation with the second system of formulas, Molnár App. IV (IV.16)-(IV.21).

    As :func:`relative_orientation`, but the observation equation is (IV.21), written
    with the coordinates of the normal stereogram: ``p_x0`` by (IV.20) from the previous
    ``tan_tau`` and ``p_y0 = -v`` of the previous iteration (zero at the start). For
    error-free points both systems give the same elements; with random errors the
    two differ by far less than their standard deviations (the residuals of (IV.18)
    are those of (1.9) divided by ``1 - (x''_t tan_tau / c)^2``, a slightly different
    weighting).

    Returns
    -------
    RelativeOrientation
        with ``system = "second"``.

    Examples
    --------
    >>> from numphot.simulate import pair
    >>> p = pair(seed=2, max_angle=0.08)
    >>> r1 = relative_orientation(p.left, p.right, p.c)
    >>> r2 = relative_orientation_second_system(p.left, p.right, p.c)
    >>> bool(np.allclose(r1.elements, r2.elements, atol=1e-11))
    True
    """
    return _solve(left, right, c, initial=initial, tol=tol, max_iter=max_iter, P=P, names=names,
                  system="second")


def relative_orientation_batch(left, right, c, *, initial=None, tol=1e-12, max_iter=50,
                               compute_Qvv=True, on_failure="raise"):
    """Many relative orientations (Molnár 1.2.2.3, unit weights) at once, vectorized.

    The same iteration as :func:`relative_orientation` for ``m`` pairs of ``n`` points:
    the ``m`` systems (1.21) are solved together through their column-equilibrated 5x5
    normal equations; pairs that have converged drop out of the iteration.

    Parameters
    ----------
    left, right : array_like (m, n, 2)
        Image coordinates (mm).
    c : float
        Principal distance (mm).
    initial : array_like (3,) or (m, 3), optional
        Starting ``(omega, phi, kappa)`` (radians); default zeros.
    tol, max_iter : see :func:`relative_orientation`.
    compute_Qvv : bool
        Return ``Qvv`` (m, n, n) of the last iteration (memory ``8 m n^2`` bytes).
    on_failure : {"raise", "nan"}
        What to do with pairs that do not converge: raise :class:`ConvergenceError`
        (naming them), or return NaN for them (``converged`` is False).

    Returns
    -------
    BatchRelativeOrientation

    Raises
    ------
    ValueError
        Bad shapes, NaN/inf, ``n < 5``, ``c <= 0``, a pair whose normal matrix is singular.
    ConvergenceError
        If ``on_failure="raise"`` and some pair does not converge.

    Examples
    --------
    >>> from numphot.simulate import pair
    >>> ps = [pair(seed=s, max_angle=0.1, sigma_y=0.01) for s in range(3)]
    >>> L = np.stack([p.left for p in ps]); R = np.stack([p.right for p in ps])
    >>> b = relative_orientation_batch(L, R, 152.0)
    >>> one = relative_orientation(ps[1].left, ps[1].right, 152.0)
    >>> bool(np.allclose(b.elements[1], one.elements, atol=1e-10)), b.Qvv.shape
    (True, (3, 15, 15))
    """
    left = np.asarray(left, float)
    right = np.asarray(right, float)
    if left.ndim != 3 or left.shape[-1] != 2:
        raise ValueError(f"left must have shape (m, n, 2) (m pairs of n points, mm); got {left.shape}.")
    if right.shape != left.shape:
        raise ValueError(f"left and right must have the same shape; got {left.shape} and {right.shape}.")
    m, n, _ = left.shape
    c = principal_distance(c)
    if n < 5:
        raise ValueError(f"relative orientation needs at least 5 points per pair; got {n}.")
    bad = ~(np.isfinite(left).all((1, 2)) & np.isfinite(right).all((1, 2)))
    if bad.any():
        raise ValueError(f"pairs {np.flatnonzero(bad)[:10].tolist()} contain NaN/inf coordinates; "
                         "remove those points or pairs.")
    if on_failure not in ("raise", "nan"):
        raise ValueError(f"on_failure must be 'raise' or 'nan'; got {on_failure!r}.")
    ang_out = np.full((m, 3), np.nan)
    base_out = np.full((m, 2), np.nan)
    v = np.full((m, n), np.nan)
    Qxx = np.full((m, 5, 5), np.nan)
    Qvv = np.empty((m, n, n)) if compute_Qvv else None          # NaN-filled below if needed
    iterations = np.zeros(m, int)
    converged = np.zeros(m, bool)
    eye = np.eye(n)
    # working copies of the pairs still iterating (compacted when some converge)
    idx = np.arange(m)
    ang = np.zeros((m, 3)) if initial is None else np.broadcast_to(np.asarray(initial, float), (m, 3)).copy()
    x1, y1 = left[..., 0].copy(), left[..., 1].copy()
    x2, y2 = right[..., 0].copy(), right[..., 1].copy()
    prev = np.full((m, 2), np.nan)
    for it in range(1, int(max_iter) + 1):
        a = _rotation_entries(ang[:, 0], ang[:, 1], ang[:, 2])             # 9 arrays (k,)
        X = a[0][:, None] * x2 + a[1][:, None] * y2 - c * a[2][:, None]    # (1.1)
        Y = a[3][:, None] * x2 + a[4][:, None] * y2 - c * a[5][:, None]
        Z = a[6][:, None] * x2 + a[7][:, None] * y2 - c * a[8][:, None]
        ok = np.all(Z < 0, axis=1) & np.all(np.abs(ang) < 1.5, axis=1)
        if not ok.all():                                   # diverged: drop these pairs
            iterations[idx[~ok]] = it
            keep = ok
            idx, ang, prev = idx[keep], ang[keep], prev[keep]
            x1, y1, x2, y2, X, Y, Z = (q[keep] for q in (x1, y1, x2, y2, X, Y, Z))
            if idx.size == 0:
                break
        xt = -c * X / Z                                                    # (1.2)
        yt = -c * Y / Z
        D = np.stack([c + yt * yt / c, -xt * yt / c, xt, (x1 * yt - xt * y1) / c, x1 - xt], 1)
        l = y1 - yt
        s = np.sqrt(np.einsum("kin,kin->ki", D, D))                        # column norms
        Ds = D / s[:, :, None]
        N = Ds @ Ds.transpose(0, 2, 1)
        if it == 1:
            ev = np.linalg.eigvalsh(N)
            sing = ev[:, 0] <= 1e-20 * ev[:, -1]             # cond(Ds) > 1e10, as numphot.adjust
            if sing.any():
                raise ValueError(f"pairs {idx[sing][:10].tolist()} cannot determine the five elements "
                                 "of relative orientation (singular normal equations: critical point "
                                 "configuration). Add points in all three columns and rows.")
        x = np.linalg.solve(N, (Ds @ l[:, :, None]))[:, :, 0] / s
        ang += x[:, :3]
        change = np.max(np.abs(x[:, :3]), axis=1)
        if it > 1:
            change = np.maximum(change, np.max(np.abs(x[:, 3:] - prev), axis=1))
        else:
            change = np.maximum(change, 2 * tol)
        prev = x[:, 3:]
        iterations[idx] = it
        done = change <= tol
        if done.any():
            j = idx[done]
            converged[j] = True
            ang_out[j] = ang[done]
            base_out[j] = x[done, 3:]
            v[j] = np.einsum("kin,ki->kn", D[done], x[done]) - l[done]     # v = A x - l
            Ninv = np.linalg.inv(N[done])
            sd = s[done]
            Qxx[j] = Ninv / (sd[:, :, None] * sd[:, None, :])
            if compute_Qvv:
                Dd = Ds[done]
                Qvv[j] = eye - np.einsum("kin,kij,kjm->knm", Dd, Ninv, Dd, optimize=True)
            keep = ~done
            idx, ang, prev = idx[keep], ang[keep], prev[keep]
            x1, y1, x2, y2 = (q[keep] for q in (x1, y1, x2, y2))
            if idx.size == 0:
                break
    if not converged.all():
        bad = np.flatnonzero(~converged)
        if compute_Qvv:
            Qvv[bad] = np.nan
        if on_failure == "raise":
            raise ConvergenceError(f"{bad.size} of {m} relative orientations did not converge in "
                                   f"{max_iter} iterations (pairs {bad[:10].tolist()}); use "
                                   "on_failure='nan' to keep the others, give initial values, or "
                                   "look for blunders.", [])
    return BatchRelativeOrientation(ang_out[:, 0].copy(), ang_out[:, 1].copy(), ang_out[:, 2].copy(),
                                    base_out[:, 0].copy(), base_out[:, 1].copy(), v, Qvv, Qxx,
                                    iterations, converged)


def _rotation_entries(omega, phi, kappa):
    """The nine entries a11, a12, ..., a33 of (1.1) as arrays (fast path of the batch solver)."""
    so, co = np.sin(omega), np.cos(omega)
    sp_, cp = np.sin(phi), np.cos(phi)
    sk, ck = np.sin(kappa), np.cos(kappa)
    return (cp * ck, -cp * sk, sp_,
            co * sk + so * sp_ * ck, co * ck - so * sp_ * sk, -so * cp,
            so * sk - co * sp_ * ck, so * ck + co * sp_ * sk, co * cp)


# ----------------------------------------------------------------------------- data
def relor_sample():
    """The six-point classroom data set of B. A. DeWitt's public-domain program relor.c.

    A real pair (points a-f), principal distance 152.113 mm; image coordinates in mm,
    left and right photograph. With six points the redundancy is 1 (Molnár 2.2.3.1.1,
    example A): a blunder can be noticed but not located.

    Returns
    -------
    dict
        ``names`` (list of str), ``left``, ``right`` (ndarray (6, 2)), ``c`` (float).

    Examples
    --------
    >>> d = relor_sample()
    >>> d["names"], d["left"].shape, d["c"]
    (['a', 'b', 'c', 'd', 'e', 'f'], (6, 2), 152.113)
    """
    data = np.array([
        [-4.878, 1.974, -97.920, -2.923],
        [89.307, 2.709, -1.507, -1.856],
        [0.261, 84.144, -90.917, 78.970],
        [90.334, 83.843, -1.571, 79.470],
        [-4.668, -86.821, -100.060, -95.748],
        [88.599, -85.274, -0.965, -94.319]])
    return {"names": list("abcdef"), "left": data[:, :2].copy(), "right": data[:, 2:].copy(),
            "c": 152.113}


# ----------------------------------------------------------------------------- display
def format_history(result):
    """The iteration history of a result (or a ConvergenceError) as a text table.

    Examples
    --------
    >>> from numphot.simulate import pair
    >>> p = pair(seed=1)
    >>> print(format_history(relative_orientation(p.left, p.right, p.c)).splitlines()[0])
     it      domega        dphi      dkappa     tan_tau      tan_nu    rms v [mm]
    """
    hist = result.history
    lines = [f"{'it':>3} {'domega':>11} {'dphi':>11} {'dkappa':>11} {'tan_tau':>11} {'tan_nu':>11}"
             f" {'rms v [mm]':>13}"]
    for h in hist:
        lines.append(f"{h.iteration:>3} {h.domega:>11.3e} {h.dphi:>11.3e} {h.dkappa:>11.3e} "
                     f"{h.tan_tau:>11.7f} {h.tan_nu:>11.7f} {h.rms_v:>13.3e}")
    return "\n".join(lines)
