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
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.linalg import lapack

from ._validate import positive, principal_distance
from .adjust import Adjustment, adjust
from .adjust import _solve as _adjust_core
from .rotation import angles_from_matrix, project, rotation_matrix

__all__ = [
    "ConvergenceError",
    "WeakGeometryError",
    "IterationStep",
    "RelativeOrientation",
    "BatchRelativeOrientation",
    "symbolic_coplanarity",
    "observation_equations",
    "residuals_1_9",
    "jacobian_1_9",
    "molnar_rate",
    "molnar_iteration_jacobian",
    "METHODS",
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
    attempts : tuple
        ``(start, success, sum of squares, iterations)`` of every start tried.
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
    y_lin = yt + sum(k * d for k, d in zip(coeff, (dw, dp, dk), strict=True))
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
    c = _c_arg(c)
    # a sum of finite numbers is finite (or overflows): only then look point by point
    for arr, side in ((left, "left"), (right, "right")) if not math.isfinite(left.sum() + right.sum()) else ():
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
    close = False
    for arr in (left, right):
        xs = np.sort(arr[:, 0])
        close = close or bool((xs[1:] - xs[:-1]).min(initial=np.inf) < COINCIDENT_TOL)
    dist = ({side: np.linalg.norm(arr[:, None, :] - arr[None, :, :], axis=-1)
             for arr, side in ((left, "left"), (right, "right"))} if close else None)
    for side, other in (("left", "right"), ("right", "left")) if close else ():
        same = np.triu(dist[side] < COINCIDENT_TOL, k=1)
        mixed = same & (dist[other] > REPEAT_TOL)
        if mixed.any():
            i, j = np.argwhere(mixed)[0]
            raise ValueError(f"{_point_label(names, i)} and {_point_label(names, j)} coincide in the "
                             f"{side} photograph but lie {dist[other][i, j]:.3f} mm apart in the {other} "
                             "one: two ground points cannot share an image point. Check the point "
                             "numbers of these measurements.")
    distinct = n - int(np.triu(dist["left"] < COINCIDENT_TOL, k=1).any(axis=0).sum()) if close else n
    if distinct < min_points:
        raise ValueError(f"the {n} points coincide at only {distinct} distinct places; relative "
                         f"orientation needs at least {min_points} different places (a point measured "
                         "twice adds a check, not geometry). Measure further points.")
    for arr, side in ((left, "left"), (right, "right")):
        lo, hi = _spread1(arr)
        if lo <= COLLINEAR_RTOL ** 2 * hi:
            raise ValueError(f"the points are collinear in the {side} photograph; relative orientation "
                             "needs points spread over the model area (e.g. Molnár's 1010 ... 2050 "
                             "in three columns and five rows).")
    return left, right, c, names


def _spread(dxy):
    """Smallest and largest eigenvalue of ``dxy^T dxy`` (squared singular values), closed form.

    ``dxy`` (..., n, 2) holds centred points; works on stacks.
    """
    sxx = np.einsum("...n,...n->...", dxy[..., 0], dxy[..., 0])
    syy = np.einsum("...n,...n->...", dxy[..., 1], dxy[..., 1])
    sxy = np.einsum("...n,...n->...", dxy[..., 0], dxy[..., 1])
    half = 0.5 * (sxx + syy)
    rad = np.sqrt(0.25 * (sxx - syy) ** 2 + sxy ** 2)
    return half - rad, half + rad


def _spread1(arr):
    """:func:`_spread` of one point set (n, 2), centred here; plain floats (fast path)."""
    d = arr - arr.sum(0) * (1.0 / arr.shape[0])
    (sxx, sxy), (_, syy) = (d.T @ d).tolist()
    half = 0.5 * (sxx + syy)
    rad = math.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
    return half - rad, half + rad


# ----------------------------------------------------------------------------- formulas
def _split(xy):
    xy = np.asarray(xy, dtype=float)
    return xy[..., 0], xy[..., 1]


def _points_arg(value, name):
    """An image-coordinate argument as a float array (..., n, 2), checked (formula helpers)."""
    if isinstance(value, str):
        raise TypeError(f"{name} must be image coordinates (n, 2) in mm; got the string {value!r}.")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numbers, image coordinates of shape (n, 2) in mm.") from None
    if arr.ndim < 2 or arr.shape[-1] != 2:
        raise ValueError(f"{name} must have shape (n, 2) (one row x, y in mm per point; for one point "
                         f"write [[x, y]]); got shape {arr.shape}.")
    if not np.all(np.isfinite(arr)):
        i = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(f"{name} contains NaN or inf (at index {tuple(int(k) for k in i)}); remove "
                         "that point or measure it again.")
    return arr


def _check_formula_input(*, c, **points):
    """Check the image-coordinate arguments (same shape) and the principal distance."""
    arrs = [_points_arg(v, k) for k, v in points.items()]
    names = list(points)
    for k, a in zip(names[1:], arrs[1:], strict=True):
        if a.shape != arrs[0].shape:
            raise ValueError(f"{names[0]} and {k} must have the same shape (one row per point); got "
                             f"{arrs[0].shape} and {a.shape}.")
    return (*arrs, _c_arg(c))


#: Smallest plausible principal distance (mm); below it the formulas overflow.
C_MIN = 1e-3


def _c_arg(c):
    c = principal_distance(c)
    if c < C_MIN:
        raise ValueError(f"the principal distance c = {c:g} mm is not plausible (cameras have c of "
                         "about 10-1000 mm); give c in mm.")
    return c


def _number_arg(value, name, what="number"):
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"{name} must be a finite {what}; got {value!r}.")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a finite {what}; got {value!r}.") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite {what}; got {value!r}.")
    return arr if arr.ndim else float(arr)


def _tan(value, name, lead):
    """``tan_tau`` or ``tan_nu``: a number, or one per pair of a stack (shape ``lead``)."""
    what = "number (Bz / Bx, (1.3))" if name == "tan_tau" else "number (By / Bx, (1.4))"
    t = _number_arg(value, name, what)
    if np.ndim(t) and np.shape(t) != tuple(lead):
        raise ValueError(f"{name} must be a {what}, or one per pair of a stack (shape {tuple(lead)}); "
                         f"got shape {np.shape(t)}.")
    return t


def _check_tans(tan_tau, tan_nu, lead=()):
    return _tan(tan_tau, "tan_tau", lead), _tan(tan_nu, "tan_nu", lead)


def _finite_result(out, what, hint):
    """Raise a ValueError naming the first point where a formula is undefined (0/0, x/0)."""
    out = np.asarray(out)
    if not np.all(np.isfinite(out)):
        i = np.argwhere(~np.isfinite(out))[0]
        raise ValueError(f"{what} is undefined for point index {tuple(int(k) for k in i)} (its "
                         f"denominator vanishes); {hint}")
    return out


def coplanarity_determinant(left, right_t, c, tan_tau, tan_nu):
    """The coplanarity determinant (S'S''M) of Molnár 1.2.2.2.1, divided by ``Bx c``.

    ``det[[1, tan_nu, tan_tau], [x', y', -c], [x''_t, y''_t, -c]] / c`` per point; it is the
    left-hand side of (1.5) and vanishes for error-free, correctly oriented points. mm.

    Examples
    --------
    >>> coplanarity_determinant([[0.0, 10.0]], [[-90.0, 10.0]], 152.0, 0.0, 0.0)
    array([0.])
    """
    l, r, c = _check_formula_input(left=left, right_t=right_t, c=c)
    tan_tau, tan_nu = _check_tans(tan_tau, tan_nu, l.shape[:-2])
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
    left, right_t, c = _check_formula_input(left=left, right_t=right_t, c=c)
    tan_tau, tan_nu = _check_tans(tan_tau, tan_nu, left.shape[:-2])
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
        For "1.13", "unsatisfactory" and "dangerous": inf or NaN exactly at points where
        the expression's denominator vanishes (``y' = 0``, ``y''_t = tan_nu x''_t``,
        ``c tan_nu + tan_tau y''_t = 0``) -- the reason they are warned against.

    Raises
    ------
    ValueError
        For an unknown method, a missing ``tan_nu``, bad coordinates (shape, NaN/inf),
        ``c <= 0``, or (for "1.14") a point where ``c + x''_t tan_tau = 0``.

    Examples
    --------
    >>> L, R = [[0.0, 50.0]], [[-90.0, 50.0]]
    >>> float(x0(L, R, 152.0, 0.0)[0])
    -90.0
    """
    if method not in X0_METHODS:
        raise ValueError(f"unknown method {method!r} for x''_0; use one of {X0_METHODS}.")
    left, right_t, c = _check_formula_input(left=left, right_t=right_t, c=c)
    tan_tau = _tan(tan_tau, "tan_tau", left.shape[:-2])
    if tan_nu is not None:
        tan_nu = _tan(tan_nu, "tan_nu", left.shape[:-2])
    x1, y1 = _split(left)
    xt, yt = _split(right_t)
    tt = np.asarray(tan_tau, float)[..., None]
    what = f"x''_0 by method {method!r}"
    if method == "1.14":
        with np.errstate(divide="ignore", invalid="ignore"):
            return _finite_result(xt * (c + x1 * tt) / (c + xt * tt), what,
                                  "the point lies where c + x''_t tan_tau = 0, far outside any photograph.")
    if tan_nu is None and not (method == "1.13" and y0_values is not None):
        raise ValueError(f"x''_0 by method {method!r} needs tan_nu.")
    if y0_values is not None:
        y0_values = _number_arg(y0_values, "y0_values", "array of y''_0 (mm)")
        if np.shape(y0_values) != x1.shape:
            raise ValueError(f"y0_values must have one y''_0 per point, shape {x1.shape}; got "
                             f"{np.shape(y0_values)}.")
    if y0_values is None and method in ("1.13", "dangerous"):
        y0_values = y0(left, right_t, c, tan_tau, tan_nu)
    with np.errstate(divide="ignore", invalid="ignore"):
        if method == "1.13":
            out = xt * (np.asarray(y0_values, float) / y1) * (c + x1 * tt) / (c + xt * tt)
        else:
            tn = np.asarray(tan_nu, float)[..., None]
            if method == "unsatisfactory":
                out = xt * (y1 - x1 * tn) / (yt - xt * tn)
            else:
                out = xt * (c * tn + np.asarray(y0_values, float) * tt) / (c * tn + yt * tt)
    # the three warned-against expressions are here to show where they blow up: inf/NaN
    # exactly where their denominator vanishes is their documented result
    return out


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
    left, right_t, c = _check_formula_input(left=left, right_t=right_t, c=c)
    left, right_t = left.copy(), right_t.copy()
    dy = positive(dy, "dy", "number of mm")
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
    c = _c_arg(c)
    rt = _number_arg(right_t, "right_t", "point (x''_t, y''_t) in mm")
    if np.shape(rt) != (2,):
        raise ValueError(f"right_t must be one point (x''_t, y''_t) of shape (2,); got shape {np.shape(rt)}.")
    xt, yt = rt
    Bx = positive(Bx, "Bx", "length in mm")
    By = float(_number_arg(By, "By", "length in mm"))
    Bz = float(_number_arg(Bz, "Bz", "length in mm"))
    Z = np.atleast_1d(_number_arg(Z, "Z", "array of model depths (mm, negative)"))
    if Z.ndim != 1 or np.any(Z >= 0):
        raise ValueError("Z must be a 1-D array of negative model depths (mm, below the centres); "
                         f"got {Z!r}.")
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
    left, right_t, c = _check_formula_input(left=left, right_t=right_t, c=c)
    tan_tau = _tan(tan_tau, "tan_tau", left.shape[:-2])
    x1, _ = _split(left)
    xt, _ = _split(right_t)
    tt = np.asarray(tan_tau, float)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        return _finite_result((x1 - xt) / (1 + xt * tt / c), "p_x0 (IV.20)",
                              "the point lies where 1 + x''_t tan_tau / c = 0, outside any photograph.")


def x0_second_system(left, right_t, c, tan_tau):
    """``x''_0 = x''_t (1 + p_x0 tan_tau / c)``, Molnár (IV.19) with (IV.20). mm.

    Examples
    --------
    >>> float(x0_second_system([[0.0, 0.0]], [[-90.0, 0.0]], 152.0, 0.0)[0])
    -90.0
    """
    px0 = px0_second_system(left, right_t, c, tan_tau)
    xt, _ = _split(np.asarray(right_t, float))
    tt = np.asarray(tan_tau, float)[..., None]
    return xt * (1 + px0 * tt / _c_arg(c))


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
    left, right_t, c = _check_formula_input(left=left, right_t=right_t, c=c)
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
    left, right_t, c = _check_formula_input(left=left, right_t=right_t, c=c)
    x1, y1 = _split(left)
    xt, yt = _split(right_t)
    px0 = px0_second_system(left, right_t, c, tan_tau)
    py0 = _number_arg(py0, "py0", "array of remainder y-parallaxes (mm)")
    if np.shape(py0) != x1.shape:
        raise ValueError(f"py0 must have one remainder y-parallax per point, shape {x1.shape}; got "
                         f"{np.shape(py0)}.")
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
    if isinstance(px0, (str, bytes)):
        raise TypeError(f"px0 must be horizontal parallaxes p_x0 (mm); got the string {px0!r}.")
    try:
        px0 = np.asarray(px0, float)
    except (TypeError, ValueError):
        raise TypeError("px0 must be numbers, the horizontal parallaxes p_x0 (mm).") from None
    if px0.size == 0 or not np.all(np.isfinite(px0)):
        raise ValueError("default_Bx needs finite horizontal parallaxes px0 (mm).")
    if np.any(px0 <= 0):
        i = int(np.argmax(px0.ravel() <= 0))
        raise ValueError(f"default_Bx needs positive horizontal parallaxes px0 (mm); px0[{i}] = "
                         f"{px0.ravel()[i]:g}. A point with p_x0 <= 0 is not in front of the base "
                         "(left and right swapped?).")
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
#: Methods of :func:`relative_orientation`.
METHODS = ("lsq", "molnar")
#: Condition number of the column-scaled Jacobian above which the geometry is refused as weak.
COND_LIMIT = 1e6
#: Largest rotation step (radians) of one damped iteration; larger steps are damped further.
MAX_STEP = 0.5
#: Scaled gradient (cosine between v and each column of the Jacobian) of a stationary point.
GTOL = 1e-6
#: Residuals (rms, mm) below which a fit counts as exact: the scaled gradient is measured
#: against ``max(|v|, V_EXACT sqrt(n))``, so that round-off residuals of error-free data
#: (about 1e-13 mm) pass the stationarity test.
V_EXACT = 1e-6
#: Initial Levenberg-Marquardt damping, relative to the diagonal of the normal equations.
LAMBDA0 = 1e-6
_LAMBDA_MAX = 1e10
_posv = lapack.dposv
#: Relative noise of a computed sum of squares near the solution (cancellation in v).
_S_NOISE = 1e-10


def _vfloor(P):
    """:data:`V_EXACT` in the units of the whitened residuals (``sqrt(P) v``)."""
    if P is None:
        return V_EXACT
    Pa = np.asarray(P, float)
    d = Pa if Pa.ndim == 1 else np.diag(Pa)
    return V_EXACT * math.sqrt(float(np.mean(d)))


def _check_tol_iter(tol, max_iter):
    """Validate ``tol`` and ``max_iter`` once (clear messages for strings, NaN, negatives)."""
    if isinstance(tol, bool) or not isinstance(tol, (int, float, np.integer, np.floating)):
        raise TypeError(f"tol must be a positive number (radians); got {tol!r} of type {type(tol).__name__}.")
    tol = float(tol)
    if not np.isfinite(tol) or tol <= 0:
        raise ValueError(f"tol must be a positive finite number (radians); got {tol!r}.")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)):
        raise TypeError(f"max_iter must be a positive integer; got {max_iter!r} of type {type(max_iter).__name__}.")
    if max_iter < 1:
        raise ValueError(f"max_iter must be at least 1; got {max_iter}.")
    return tol, int(max_iter)


def _initial_angles(initial):
    if initial is None:
        return np.zeros(3)
    if isinstance(initial, str):
        raise TypeError(f"initial must be (omega, phi, kappa) in radians, a dict or a result; got the "
                        f"string {initial!r}. Use starts=... to choose named starts.")
    if isinstance(initial, dict):
        try:
            arr = np.array([initial["omega"], initial["phi"], initial["kappa"]], float)
        except KeyError as exc:
            raise ValueError(f"initial needs keys 'omega', 'phi', 'kappa'; {exc} is missing.") from None
        except (TypeError, ValueError):
            raise TypeError(f"initial must hold numbers (radians); got {initial!r}.") from None
    elif hasattr(initial, "omega") and hasattr(initial, "kappa"):
        arr = np.array([initial.omega, initial.phi, initial.kappa], float)
    else:
        try:
            arr = np.asarray(initial, float).ravel()
        except (TypeError, ValueError):
            raise TypeError(f"initial must be (omega, phi, kappa) in radians; got {initial!r}.") from None
        if arr.size not in (3, 5):
            raise ValueError("initial must be (omega, phi, kappa) in radians (optionally followed by "
                             f"tan_tau, tan_nu, which are not needed), a dict or a result; got {initial!r}.")
    if not np.all(np.isfinite(arr[:3])):
        raise ValueError(f"initial must hold finite angles (radians); got {initial!r}.")
    return arr[:3].copy()


def _rot(a, b, k):
    """``rotation_matrix(a, b, k)`` of (1.1) for floats, without input checks (inner loops)."""
    sa, ca = math.sin(a), math.cos(a)
    sb, cb = math.sin(b), math.cos(b)
    sk, ck = math.sin(k), math.cos(k)
    return np.array([[cb * ck, -cb * sk, sb],
                     [ca * sk + sa * sb * ck, ca * ck - sa * sb * sk, -sa * cb],
                     [sa * sk - ca * sb * ck, sa * ck + ca * sb * sk, ca * cb]])


def residuals_1_9(left, right_t, c, tan_tau, tan_nu):
    """Residuals of Molnár's observation equation (1.9), ``v = y''_0 - y'`` (mm).

    ``v = y''_t + (x' y''_t - x''_t y') tan_tau / c + (x' - x''_t) tan_nu - y'``: the
    negative remainder y-parallax (1.8) of each point for the transformed right
    photograph ``right_t`` (1.2). The least-squares solution of relative orientation
    minimizes ``sum(v**2)`` (weighted: ``v^T P v``) over the rotation and ``tan_tau, tan_nu``.

    Parameters
    ----------
    left, right_t : array_like (..., n, 2)
        ``(x', y')`` and ``(x''_t, y''_t)`` in mm.
    c : float
        Principal distance (mm, > 0).
    tan_tau, tan_nu : float or array_like (...)

    Returns
    -------
    ndarray (..., n)

    Examples
    --------
    >>> residuals_1_9([[0.0, 10.0]], [[-90.0, 9.0]], 152.0, 0.0, 1 / 90).round(12) + 0.0
    array([0.])
    """
    left, right_t, c = _check_formula_input(left=left, right_t=right_t, c=c)
    tan_tau, tan_nu = _check_tans(tan_tau, tan_nu, left.shape[:-2])
    return y0(left, right_t, c, tan_tau, tan_nu) - left[..., 1]


def jacobian_1_9(left, right_t, c, tan_tau, tan_nu):
    """Full Jacobian of the residuals (1.9) for a rotation of the transformed photograph.

    The unknowns are small rotations ``(domega, dphi, dkappa)`` of the transformed right
    photograph about the model axes x, y, z (radians; the new rotation is
    ``A <- R(domega, dphi, dkappa) A``) and ``tan_tau, tan_nu``. Unlike the coefficients
    of (1.21) (:func:`observation_equations`), the rotation columns include the change
    of the ``tan_tau`` and ``tan_nu`` terms of (1.9) through ``x''_t`` and ``y''_t``:

    ``dv/dq = (1 + x' tan_tau / c) dy''_t/dq - (y' tan_tau / c + tan_nu) dx''_t/dq``

    with ``dy''_t = (c + y_t^2/c, -x_t y_t/c, x_t)`` and ``dx''_t = (x_t y_t/c, -(c + x_t^2/c),
    -y_t)`` for ``q = domega, dphi, dkappa`` (first-order expansion of (1.1), (1.2)).
    For ``tan_tau = tan_nu = 0`` the rotation columns are those of (1.21). mm per radian.

    Parameters
    ----------
    left, right_t : array_like (n, 2)
        ``(x', y')`` and ``(x''_t, y''_t)`` in mm.
    c : float
        Principal distance (mm, > 0).
    tan_tau, tan_nu : float

    Returns
    -------
    J : ndarray (n, 5)
    v : ndarray (n,)
        The residuals (1.9).

    Examples
    --------
    >>> J, v = jacobian_1_9([[0.0, 0.0]], [[-90.0, 0.0]], 152.0, 0.0, 0.0)
    >>> J.round(6) + 0.0, v
    (array([[152.,   0., -90.,   0.,  90.]]), array([0.]))
    """
    left, right_t, c = _check_formula_input(left=left, right_t=right_t, c=c)
    if left.ndim != 2:
        raise ValueError(f"jacobian_1_9 needs left and right_t of shape (n, 2); got {left.shape}.")
    tan_tau, tan_nu = (float(t) for t in _check_tans(tan_tau, tan_nu))
    return _jac(left[:, 0], left[:, 1], right_t[:, 0], right_t[:, 1], c, tan_tau, tan_nu)


def _jac(x1, y1, xt, yt, c, tt, tn):
    k1 = 1.0 + x1 * (tt / c)
    k2 = y1 * (tt / c) + tn
    xy = xt * yt / c
    J = np.empty((x1.shape[0], 5))
    J[:, 0] = k1 * (c + yt * yt / c) - k2 * xy
    J[:, 1] = k2 * (c + xt * xt / c) - k1 * xy
    J[:, 2] = k1 * xt + k2 * yt
    J[:, 3] = (x1 * yt - xt * y1) / c
    J[:, 4] = x1 - xt
    v = yt * k1 - xt * k2 + x1 * tn - y1
    return J, v


def _jac_second(x1, y1, xt, yt, c, tt, tn):
    """Residuals of (IV.18), ``v / (1 - a^2)`` with ``a = x''_t tan_tau / c``, and their Jacobian."""
    J, v = _jac(x1, y1, xt, yt, c, tt, tn)
    a = xt * (tt / c)
    w = 1.0 / (1.0 - a * a)
    dw = 2.0 * a * w * w * v                        # d(w) / d(a) times v
    # da/dq for the rotations: tan_tau/c dx_t/dq; for tan_tau: x_t / c
    xy = xt * yt / c
    J2 = J * w[:, None]
    J2[:, 0] += dw * (tt / c) * xy
    J2[:, 1] -= dw * (tt / c) * (c + xt * xt / c)
    J2[:, 2] -= dw * (tt / c) * yt
    J2[:, 3] += dw * xt / c
    return J2, v * w


_RESIDUALS = {"first": _jac, "second": _jac_second}


def _transform(A, x2, y2, c):
    """(1.1), (1.2) without checks: transformed coordinates, or None when a ray points up."""
    X = A[0, 0] * x2 + A[0, 1] * y2 - c * A[0, 2]
    Y = A[1, 0] * x2 + A[1, 1] * y2 - c * A[1, 2]
    Z = A[2, 0] * x2 + A[2, 1] * y2 - c * A[2, 2]
    if not (Z.max() < 0):
        return None
    s = -c / Z
    return X * s, Y * s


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
    gn_first: tuple | None = None         # (N, g) of the first iteration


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
        return J, v, xt, yt, Jw.T @ Jw, Jw.T @ vw, float(vw @ vw), tt, tn

    if separable and w is None:                 # the common case, fused (same formulas)
        U = np.array([x2, y2, np.full(len(x2), -c)])
        ic = 1.0 / c
        n_ = len(x1)
        x1c, y1c = x1 * ic, y1 * ic

        def evaluate(A, tt, tn):                # noqa: F811 - replaces the general one
            X, Y, Z = A @ U
            if not Z.max() < 0:
                return None
            s = -c / Z
            xt, yt = X * s, Y * s
            # rows: the five Jacobian columns, then v; one product gives N, g and v.v
            E = np.empty((6, n_))
            b3, b4, a = E[3], E[4], E[5]
            np.subtract(x1c * yt, y1c * xt, out=b3)         # (x' y''_t - x''_t y') / c
            np.subtract(x1, xt, out=b4)
            np.subtract(yt, y1, out=a)
            Bt = E[3:]
            K = Bt @ Bt.T                               # [[b3.b3, b3.b4, b3.a], [., b4.b4, b4.a], ...]
            n11, n12, n22, r1, r2 = K[0, 0], K[0, 1], K[1, 1], -K[0, 2], -K[1, 2]
            det = n11 * n22 - n12 * n12
            if det > 1e-12 * n11 * n22:
                tt, tn = float((n22 * r1 - n12 * r2) / det), float((n11 * r2 - n12 * r1) / det)
            k1 = x1c * tt + 1.0
            k2 = y1c * tt + tn
            xc, yc = xt * ic, yt * ic
            xy = xt * yc
            np.multiply(k1, yt * yc + c, out=E[0])
            E[0] -= k2 * xy
            np.multiply(k2, xt * xc + c, out=E[1])
            E[1] -= k1 * xy
            np.multiply(k1, xt, out=E[2])
            E[2] += k2 * yt
            a += tt * b3 + tn * b4                      # v = (y''_t - y') + tan_tau b3 + tan_nu b4
            G = E @ E.T
            J = E[:5].T
            return J, a, xt, yt, G[:5, :5], G[:5, 5], float(G[5, 5]), tt, tn

    tt = tn = 0.0
    ev = evaluate(A, tt, tn)
    if ev is None:
        return _Run(start, False, A, tt, tn, np.inf, None, None, None, None, 0, [], np.nan,
                    "a ray of the right photograph points upwards at this start", "divergence")
    J, v, xt, yt, N, g, S, tt, tn = ev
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
    for it in range(1, max_iter + 1):
        d = N.diagonal().copy()
        if not d.min() > 0:
            d[d <= 0] = 1e-300
        gnorm = float((np.abs(g) / np.sqrt(d)).max()) / max(math.sqrt(S), floor)
        M = N.copy()
        M.flat[::6] += lam * d
        _, step, info = _posv(M, -g)                      # Cholesky solve (LAPACK)
        if info:
            step = np.full(5, np.inf)
        if it == 1:
            first_system = (N, g)                         # the linearized solution, if needed
        s0, s1, s2, s3, s4 = step.tolist()
        big = max(abs(s0), abs(s1), abs(s2))
        pred = -float(g @ step) + lam * float(d @ (step * step))   # = -(2 g.s + s.N.s)
        stationary = gnorm <= gtol
        biggest = max(big, abs(s3), abs(s4))
        if (stationary and (biggest <= tol or pred <= 1e-15 * max(S, 1e-300))
                or S <= n * vround ** 2 and biggest <= max(tol, 1e-10)):
            history.append(_step(it, np.zeros(3), A, tt, tn, S, n, lam, gnorm, True))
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
            J, v, xt, yt, N, g, S, tt, tn = evn
            lam = lam * max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3) if rho < 0.75 else lam / 10.0
            lam = max(lam, 1e-14)
            history.append(_step(it, step[:3], A, tt, tn, S, n, lam, gnorm, True))
        else:
            if it == 1:
                first_damped = True
            lam = max(lam * 10.0, 1e-8)
            history.append(_step(it, np.zeros(3), A, tt, tn, S, n, lam, gnorm, False))
            if lam > _LAMBDA_MAX:
                return _Run(start, False, A, tt, tn, S, J, v, xt, yt, it, history, gnorm,
                            "every step, however short, raised the sum of squares (the damping "
                            f"reached {lam:.0e}), so no better point could be found from here",
                            "stall", first_damped, first_system)
    return _Run(start, False, A, tt, tn, S, J, v, xt, yt, max_iter, history, gnorm,
                f"no stationary point within max_iter={max_iter} iterations", "iterations",
                first_damped, first_system)


def _angles(A):
    """``angles_from_matrix`` for a rotation known to be valid (inner loops, no checks)."""
    return (math.atan2(-A[1, 2], A[2, 2]), math.asin(max(-1.0, min(1.0, A[0, 2]))),
            math.atan2(-A[0, 1], A[0, 0]))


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


def _step(it, inc, A, tt, tn, S, n, lam, gnorm, accepted):
    om, ph, ka = _angles(A)
    return IterationStep(it, float(inc[0]), float(inc[1]), float(inc[2]), float(om), float(ph),
                         float(ka), float(tt), float(tn), math.sqrt(S / n), float(lam), float(gnorm),
                         bool(accepted))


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
    N, g = run.gn_first
    _, step, info = _posv(N, -g)
    if info or not np.all(np.isfinite(step)):
        return None
    dq = np.clip(step[:3], -MAX_STEP, MAX_STEP)
    return _rot(*dq) @ A0


def _solve_lsq(left, right, c, *, initial, tol, max_iter, P, names, system, starts, cond_limit, gtol):
    left, right, c, names = _validate(left, right, c, names)
    tol, max_iter = _check_tol_iter(tol, max_iter)
    cond_limit = positive(cond_limit, "cond_limit")
    n = len(left)
    w = _whitening(P, n)
    x1, y1 = left[:, 0].copy(), left[:, 1].copy()
    x2, y2 = right[:, 0].copy(), right[:, 1].copy()
    vfloor = _vfloor(P)
    ang0 = _initial_angles(initial)
    first = "initial" if initial is not None else "zero"
    plan = _plan_starts(starts, first)
    A0 = _rot(*ang0)
    runs = []
    for name, ang in plan:
        if name == "linear":
            if not runs:
                continue
            if starts == "auto" and runs[0].ok and not runs[0].first_step_damped:
                continue              # the first start's first step *was* the linearized solution
            A_s = _linear_start(runs[0], A0)
            if A_s is None:
                continue
        elif ang is None:
            A_s = A0
        else:
            A_s = _rot(*ang)
        runs.append(_lm_run(x1, y1, x2, y2, c, w, A_s, name, tol=tol, max_iter=max_iter,
                            system=system, gtol=gtol, vfloor=vfloor))
    good = [r for r in runs if r.ok]
    if not good:
        raise _failure(runs, tol, max_iter)
    # a later start wins only with a clearly lower sum of squares (not by round-off)
    s_round = n * (1e-14 * max(c, float(np.abs(left).max()), float(np.abs(right).max()))) ** 2
    best = good[0]
    for r in good[1:]:
        if r.S < best.S * (1 - _S_NOISE) - s_round:
            best = r
    # v = A x - l at x = (0, 0, 0, tan_tau, tan_nu): l = y' - y''_t for (1.9)
    l = best.J[:, 3] * best.tan_tau + best.J[:, 4] * best.tan_nu - best.v
    try:
        if P is None:                       # checked once above: the core of adjust
            adj = _adjust_core(best.J, l, "none", np.ones(n), None, UNKNOWNS, np.inf, np.inf)
        else:
            adj = adjust(best.J, l, P, names=UNKNOWNS, cond_limit=np.inf, cond_warn=np.inf)
        cond = adj.cond         # |R|_1 |R^-1|_1 of the QR of the scaled (whitened) Jacobian
    except ValueError:          # rank deficient
        adj, cond = None, float("inf")
    if adj is None or not (cond <= cond_limit):
        Jw = best.J if w is None else (w @ best.J if w.ndim == 2 else best.J * w[:, None])
        raise _weak_geometry_error(cond, _scaled_condition(Jw, direction=True)[1], cond_limit,
                                   best.history)
    right_t = np.column_stack([best.xt, best.yt])
    om, ph, ka = _angles(best.A)
    attempts = tuple((r.start, bool(r.ok), float(r.S), int(r.iterations)) for r in runs)
    return RelativeOrientation(om, ph, ka, best.tan_tau, best.tan_nu, best.v.copy(), best.iterations,
                               best.history, adj, c, right_t, names, system, method="lsq",
                               start=best.start, stationary=True, gradient=best.gradient, cond=cond,
                               attempts=attempts)


def _plan_starts(starts, first):
    if starts == "auto":
        return [(first, None), ("linear", None)]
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
            if s not in ("zero", "initial", "linear"):
                raise ValueError(f"unknown start {s!r}; use 'zero', 'initial', 'linear' or "
                                 "(omega, phi, kappa) in radians.")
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
    tried = "; ".join(f"start {r.start!r}: {r.reason or 'converged'}" for r in runs)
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


def _solve_molnar(left, right, c, *, initial, tol, max_iter, P, names, system, update="sum"):
    """Molnár's iteration of 1.2.2.3 exactly as printed (the taught method)."""
    left, right, c, names = _validate(left, right, c, names)
    if update not in ("sum", "compose"):
        raise ValueError(f"update must be 'sum' (Molnár 1.2.2.3) or 'compose'; got {update!r}.")
    tol, max_iter = _check_tol_iter(tol, max_iter)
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
                "(initial=(omega, phi, kappa)) or check for blunders.", history, cause="divergence") from None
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
            ang = np.array(angles_from_matrix(rotation_matrix(dw, dp, dk) @ rotation_matrix(*ang)))
        rms = float(np.sqrt(np.mean(adj.v ** 2)))
        history.append(IterationStep(it, dw, dp, dk, *(float(a) for a in ang), tan_tau, tan_nu, rms))
        change = max(abs(dw), abs(dp), abs(dk))
        if prev_base is None:              # first iteration: tan_tau, tan_nu not yet compared
            change = max(change, 2 * tol)
            dtt = dtn = float("nan")
        else:
            dtt, dtn = abs(tan_tau - prev_base[0]), abs(tan_nu - prev_base[1])
            change = max(change, dtt, dtn)
        if not np.all(np.isfinite(ang)) or max(abs(a) for a in ang) > 1.5:
            raise ConvergenceError(
                f"relative orientation diverged: angles {ang.round(4).tolist()} rad after iteration "
                f"{it}. Molnár's iteration is a fixed-point iteration that diverges when its rate "
                "(molnar_rate) exceeds 1; use method='lsq' or give initial values.", history,
                cause="divergence")
        prev_base = (tan_tau, tan_nu)
        py0 = -adj.v
        if change <= tol:
            rt = project(rotation_matrix(*ang), right, c)
            f = _RESIDUALS[system]
            J, _ = f(left[:, 0], left[:, 1], rt[:, 0], rt[:, 1], c, tan_tau, tan_nu)
            g = J.T @ (adj.v if P is None else adj._Pv)
            col = np.sqrt(np.einsum("ij,ij->j", J, J))
            S = math.sqrt(max(adj.vTPv, 0.0))
            vfloor = _vfloor(P)
            gnorm = float(np.max(np.abs(g) / col) / max(S, vfloor * math.sqrt(len(left))))
            exact = S <= vfloor * math.sqrt(len(left))       # an exact fit: v at round-off level
            return RelativeOrientation(float(ang[0]), float(ang[1]), float(ang[2]), tan_tau, tan_nu,
                                       adj.v.copy(), it, history, adj, c, rt, names, system,
                                       method="molnar", start="initial" if initial is not None else "zero",
                                       stationary=bool(gnorm <= GTOL or exact), gradient=gnorm)
    last = history[-1]
    h2 = history[-2] if len(history) > 1 else last
    raise ConvergenceError(
        f"Molnár's iteration did not converge in {max_iter} iterations (last increments "
        f"{last.domega:.2e}, {last.dphi:.2e}, {last.dkappa:.2e} rad, change of tan_tau "
        f"{abs(last.tan_tau - h2.tan_tau):.2e}, of tan_nu {abs(last.tan_nu - h2.tan_nu):.2e}, "
        f"tolerance {tol:g}); see the attribute .history. A fixed-point iteration converges only "
        "when its rate (molnar_rate) is below 1, and then slowly when the rate is close to 1: "
        "use the least-squares solver (method='lsq') rather than more iterations.", history,
        cause="iterations")


def _method_of(method, update):
    if method is None:
        return "molnar" if update is not None else "lsq"
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}; got {method!r}.")
    return method


def relative_orientation(left, right, c, *, initial=None, tol=1e-12, max_iter=50, P=None, names=None,
                         update=None, method=None, starts="auto", cond_limit=COND_LIMIT, gtol=GTOL):
    """Relative orientation by constructing a normal stereogram, Molnár 1.2.2 (1.1)-(1.21).

    Two solvers of the same model, the observation equation (1.9) for every point:

    * ``method="lsq"`` (default): the least-squares solution, ``sum(v**2)`` (``v^T P v``)
      minimal. Damped Gauss-Newton (Levenberg-Marquardt) with the full Jacobian
      (:func:`jacobian_1_9`); the rotation is updated by turning the transformed
      photograph, ``A <- R(domega, dphi, dkappa) A``, and the angles are read from ``A``.
      Success is declared only at a stationary point: the scaled gradient (the cosine
      between ``v`` and each column of the Jacobian) is below ``gtol`` and the step or the
      drop of the sum of squares has vanished. Several starts are tried (``starts``) and
      the stationary point with the lowest sum of squares is returned.
    * ``method="molnar"``: Molnár's iteration of 1.2.2.3 as printed: transform the right
      photograph by the accumulated angles, solve the linearized (1.21) for the angle
      increments and the *whole* ``tan_tau, tan_nu``, repeat. (1.21) omits the change of
      the ``tan_tau, tan_nu`` terms with the rotation, so this is a fixed-point
      iteration: with the rate :func:`molnar_rate` near 1 it is slow, above 1 it
      diverges, and when the data have errors its fixed point is close to, but not, the
      least-squares solution (``result.stationary`` says whether it is one).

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
        Iterations per start.
    P : None or array_like, optional
        Weights of the y-parallax observations (numphot.adjust); default unit weights.
    names : sequence of str, optional
        Point numbers, used in error messages.
    update : {"sum", "compose"}, optional
        Molnár's iteration only: "sum" (as printed, ``omega = sum(domega)``) or "compose"
        (the increments turn the transformed photograph). Giving ``update`` without
        ``method`` selects ``method="molnar"``.
    method : {"lsq", "molnar"}, optional
        Default "lsq" (see above).
    starts : "auto" or sequence
        "auto": the given ``initial`` (or zero angles), then the linearized (Gauss-Newton)
        solution from it whenever the first damped step differed from it. A sequence
        may hold "zero", "initial", "linear" and ``(omega, phi, kappa)`` tuples.
    cond_limit : float
        Largest accepted condition number of the column-scaled Jacobian at the solution;
        above it the geometry is refused as weak (:class:`WeakGeometryError`).
    gtol : float
        Scaled-gradient limit of a stationary point.

    Returns
    -------
    RelativeOrientation
        ``omega, phi, kappa, tan_tau, tan_nu, v, iterations, history, adjustment``, and
        ``method``, ``start`` (which start gave the result), ``stationary``, ``gradient``,
        ``cond``, ``attempts`` (start, success, sum of squares, iterations of each start).

    Raises
    ------
    ValueError
        Mismatched shapes, fewer than five points, NaN/inf, coincident or collinear
        points, ``c <= 0``, bad ``tol``/``max_iter``/``initial`` (TypeError for strings).
    WeakGeometryError
        (a ValueError) the points cannot separate two unknowns (named in the message,
        with the condition number).
    ConvergenceError
        (a ValueError) no start reached a stationary point: divergence, a stall, or no
        convergence in ``max_iter``; ``history`` holds the iterations.

    Examples
    --------
    >>> from numphot.simulate import pair
    >>> p = pair(omega=0.02, phi=-0.03, kappa=0.05, By=3.0, Bz=-2.0, seed=1)
    >>> res = relative_orientation(p.left, p.right, p.c)
    >>> [round(float(e), 10) for e in res.elements]
    [0.02, -0.03, 0.05, -0.0222222222, 0.0333333333]
    >>> res.method, res.start, res.stationary, res.iterations < 15, float(abs(res.v).max()) < 1e-9
    ('lsq', 'zero', True, True, True)
    """
    m = _method_of(method, update)
    if m == "molnar":
        return _solve_molnar(left, right, c, initial=initial, tol=tol, max_iter=max_iter, P=P,
                             names=names, system="first", update="sum" if update is None else update)
    if update is not None and update not in ("sum", "compose"):
        raise ValueError(f"update must be 'sum' (Molnár 1.2.2.3) or 'compose'; got {update!r}.")
    return _solve_lsq(left, right, c, initial=initial, tol=tol, max_iter=max_iter, P=P, names=names,
                      system="first", starts=starts, cond_limit=cond_limit, gtol=gtol)


def relative_orientation_second_system(left, right, c, *, initial=None, tol=1e-12, max_iter=50,
                                       P=None, names=None, method="lsq", starts="auto",
                                       cond_limit=COND_LIMIT, gtol=GTOL):
    """Relative orientation with the second system of formulas, Molnár App. IV (IV.16)-(IV.21).

    The residuals of the second system (IV.18) are those of (1.9) divided by
    ``1 - (x''_t tan_tau / c)^2`` (a slightly different weighting). ``method="lsq"``
    (default) minimizes their sum of squares as :func:`relative_orientation` does;
    ``method="molnar"`` iterates (IV.21) as printed, with ``p_x0`` by (IV.20) from the
    previous ``tan_tau`` and ``p_y0 = -v`` of the previous iteration (zero at the
    start): both make (IV.21) recursive. For error-free points both systems give the
    same elements; with random errors they differ by far less than their standard
    deviations.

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
    m = _method_of(method, None)
    if m == "molnar":
        return _solve_molnar(left, right, c, initial=initial, tol=tol, max_iter=max_iter, P=P,
                             names=names, system="second")
    return _solve_lsq(left, right, c, initial=initial, tol=tol, max_iter=max_iter, P=P, names=names,
                      system="second", starts=starts, cond_limit=cond_limit, gtol=gtol)


def molnar_iteration_jacobian(left, right, c, at, *, h=1e-7):
    """Jacobian (3 x 3) of one step of Molnár's iteration (1.2.2.3) with respect to the angles.

    Molnár's iteration maps the angles ``q = (omega, phi, kappa)`` to ``q + dq(q)``, ``dq``
    the angle part of the least-squares solution of (1.21) with the photograph
    transformed by ``q``. This returns ``d(q + dq(q)) / dq`` at ``at`` by central
    differences (step ``h`` radians). Unit weights.

    Parameters
    ----------
    left, right : array_like (n, 2)
        Image coordinates (mm).
    c : float
        Principal distance (mm).
    at : RelativeOrientation or (omega, phi, kappa)
        Where to evaluate; normally the solution.
    h : float
        Difference step (radians).

    Returns
    -------
    ndarray (3, 3)
    """
    left, right, c, _ = _validate(left, right, c)
    h = positive(h, "h")
    q0 = _initial_angles(at)

    def step_map(q):
        rt = _transform(_rot(*q), right[:, 0], right[:, 1], c)
        if rt is None:
            raise ValueError("molnar_iteration_jacobian: a ray points upwards at these angles; "
                             "evaluate nearer the solution.")
        D, l = observation_equations(left, np.column_stack(rt), c)
        x = np.linalg.lstsq(D, l, rcond=None)[0]
        return q + x[:3]

    G = np.empty((3, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        G[:, j] = (step_map(q0 + e) - step_map(q0 - e)) / (2 * h)
    return G


def molnar_rate(left, right, c, at=None):
    """Rate ``rho`` of Molnár's iteration: spectral radius of its step map at the solution.

    Near its fixed point the error of Molnár's iteration is multiplied by the Jacobian
    of the step map (:func:`molnar_iteration_jacobian`) in each iteration, so it shrinks
    like ``rho**k``: ``rho`` near 0 converges in a few iterations (as Gauss-Newton),
    ``rho`` near 1 slowly, ``rho > 1`` not at all. ``rho`` is small when ``tan_tau``
    and ``tan_nu`` are small (then (1.21) is nearly the full Jacobian) and the geometry
    is strong; it grows with the base components and with weak geometry (few points,
    ``omega`` hard to tell from ``tan_nu``).

    Parameters
    ----------
    left, right : array_like (n, 2)
        Image coordinates (mm).
    c : float
        Principal distance (mm).
    at : RelativeOrientation or (omega, phi, kappa), optional
        Where to evaluate; default the least-squares solution (:func:`relative_orientation`).

    Returns
    -------
    float
        ``max |eigenvalue|`` of the 3 x 3 step-map Jacobian (dimensionless).

    Examples
    --------
    >>> from numphot.simulate import pair
    >>> p = pair(seed=1, By=1.0, Bz=1.0)
    >>> molnar_rate(p.left, p.right, p.c) < 0.1
    True
    """
    if at is None:
        at = relative_orientation(left, right, c)
    G = molnar_iteration_jacobian(left, right, c, at)
    return float(np.max(np.abs(np.linalg.eigvals(G))))


# ----------------------------------------------------------------------------- batch
def _chol(M):
    """Cholesky factors of a stack (k, u, u) of symmetric matrices, entry by entry (u small).

    Returns the lower factor as a list of lists of (k,) arrays and a mask of the
    matrices that are positive definite (the others get NaN).
    """
    u = M.shape[-1]
    L = [[None] * u for _ in range(u)]
    ok = np.ones(M.shape[0], bool)
    for j in range(u):
        s = M[:, j, j] - sum(L[j][p] * L[j][p] for p in range(j)) if j else M[:, j, j].copy()
        good = s > 0
        ok &= good
        d = np.sqrt(np.where(good, s, np.nan))
        L[j][j] = d
        for i in range(j + 1, u):
            t = M[:, i, j] - sum(L[i][p] * L[j][p] for p in range(j)) if j else M[:, i, j]
            L[i][j] = t / d
    return L, ok


def _chol_solve(L, b):
    """Solve ``L L^T x = b`` for stacks: L from :func:`_chol`, b (k, u)."""
    u = len(L)
    y = [None] * u
    for i in range(u):
        t = b[:, i] - sum(L[i][p] * y[p] for p in range(i)) if i else b[:, i]
        y[i] = t / L[i][i]
    x = [None] * u
    for i in reversed(range(u)):
        t = y[i] - sum(L[p][i] * x[p] for p in range(i + 1, u)) if i < u - 1 else y[i]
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
    a = _rotation_entries(q[:, 0], q[:, 1], q[:, 2])
    return np.stack(a, -1).reshape(-1, 3, 3)


def _eval_batch(A, x1, y1, x2, y2, c, tt, tn):
    """(1.9) for a stack of rotations, as the single solver's fused evaluation.

    Returns ``E`` (6, k, n): the five Jacobian columns and ``v``; ``G`` (k, 6, 6) with
    ``G[k] = E[:, k] E[:, k]^T``, which holds ``N = J^T J``, ``g = J^T v`` and ``v^T v``; the mask of
    valid rotations (every ray downwards) and the best ``tan_tau, tan_nu``.
    """
    a = [A[:, i, j, None] for i in range(3) for j in range(3)]
    X = a[0] * x2 + a[1] * y2 - c * a[2]
    Y = a[3] * x2 + a[4] * y2 - c * a[5]
    Z = a[6] * x2 + a[7] * y2 - c * a[8]
    valid = Z.max(axis=1) < 0
    if not valid.all():
        Z = np.where(valid[:, None], Z, -1.0)
    s = -c / Z
    xt, yt = X * s, Y * s
    ic = 1.0 / c
    k = x1.shape[0]
    E = np.empty((6,) + x1.shape)                   # rows contiguous: E[i] is (k, n)
    b3, b4, a_ = E[3], E[4], E[5]
    np.subtract(x1 * ic * yt, y1 * ic * xt, out=b3)
    np.subtract(x1, xt, out=b4)
    np.subtract(yt, y1, out=a_)
    # best tan_tau, tan_nu for this rotation (variable projection, as for one pair)
    dot = functools.partial(np.einsum, "kn,kn->k")
    n11, n12, n22, r1, r2 = dot(b3, b3), dot(b3, b4), dot(b4, b4), -dot(b3, a_), -dot(b4, a_)
    det = n11 * n22 - n12 * n12
    good = det > 1e-12 * n11 * n22
    with np.errstate(invalid="ignore", divide="ignore"):
        tt = np.where(good, (n22 * r1 - n12 * r2) / det, tt)
        tn = np.where(good, (n11 * r2 - n12 * r1) / det, tn)
    ttc = tt[:, None]
    k1 = x1 * ic * ttc + 1.0
    k2 = y1 * ic * ttc + tn[:, None]
    xc, yc = xt * ic, yt * ic
    xy = xt * yc
    np.multiply(k1, yt * yc + c, out=E[0])
    E[0] -= k2 * xy
    np.multiply(k2, xt * xc + c, out=E[1])
    E[1] -= k1 * xy
    np.multiply(k1, xt, out=E[2])
    E[2] += k2 * yt
    a_ += ttc * b3 + tn[:, None] * b4                # v = (y''_t - y') + tan_tau b3 + tan_nu b4
    G = np.empty((k, 6, 6))
    for i in range(6):
        for j in range(i, 6):
            G[:, i, j] = G[:, j, i] = dot(E[i], E[j])
    G[~valid, 5, 5] = np.inf
    return E, G, valid, tt, tn


def _lm_out(m, n, A):
    """The result arrays of :func:`_lm_batch` for ``m`` pairs of ``n`` points."""
    return dict(ok=np.zeros(m, bool), A=A.copy(), tt=np.zeros(m), tn=np.zeros(m), S=np.full(m, np.inf),
                J=np.full((m, 5, n), np.nan), v=np.full((m, n), np.nan),
                iterations=np.zeros(m, int), first_damped=np.zeros(m, bool), G_first=np.full((m, 6, 6), np.nan),
                cause=np.full(m, "", dtype=object), gradient=np.full(m, np.nan))


def _lm_batch(x1, y1, x2, y2, c, A, *, tol, max_iter, gtol, vfloor, out=None):
    """The damped least squares of :func:`_lm_run` for a stack of pairs (unit weights).

    ``out``: result arrays to fill (views into larger ones, :func:`_lm_chunks`); default new ones.
    """
    m, n = x1.shape
    if out is None:
        out = _lm_out(m, n, A)
    idx = np.arange(m)
    tt, tn = np.zeros(m), np.zeros(m)
    E, G, valid, tt, tn = _eval_batch(A, x1, y1, x2, y2, c, tt, tn)
    if not valid.all():
        out["cause"][~valid] = "divergence"
        keep = valid
        idx, A, tt, tn, E, G = idx[keep], A[keep], tt[keep], tn[keep], E[:, keep], G[keep]
        x1, y1, x2, y2 = x1[keep], y1[keep], x2[keep], y2[keep]
    lam = np.full(idx.size, LAMBDA0)
    vf = np.broadcast_to(np.asarray(vfloor, float), (m,))[idx]
    scale = np.maximum(np.maximum(np.abs(x1).max(1), np.abs(x2).max(1)), c)
    vr = 1e-14 * scale                      # round-off level of the residuals, as for one pair
    sqn = math.sqrt(n)
    diag = (np.arange(5), np.arange(5))
    for it in range(1, max_iter + 1):
        if idx.size == 0:
            break
        N, g, S = G[:, :5, :5], G[:, :5, 5], G[:, 5, 5]
        d = N[:, diag[0], diag[1]]
        d = np.where(d > 0, d, 1e-300)
        gnorm = np.max(np.abs(g) / np.sqrt(d), axis=1) / np.maximum(np.sqrt(S), vf * sqn)
        M = N.copy()
        M[:, diag[0], diag[1]] += lam[:, None] * d
        L, okc = _chol(M)
        step = _chol_solve(L, -g)
        step[~okc] = np.inf
        if it == 1:
            out["G_first"][idx] = G                   # N, g at the start: the linearized solution, if needed
        with np.errstate(invalid="ignore", over="ignore"):
            big = np.max(np.abs(step[:, :3]), axis=1)
            # predicted drop of the sum of squares: -(2 g.s + s.N.s) = -g.s + lam s.D.s
            pred = -np.einsum("ki,ki->k", g, step) + lam * np.einsum("ki,ki,ki->k", d, step, step)
            biggest = np.max(np.abs(step), axis=1)
            done = ((gnorm <= gtol) & ((biggest <= tol) | (pred <= 1e-15 * np.maximum(S, 1e-300)))
                    | (S <= n * vr ** 2) & (biggest <= max(tol, 1e-10)))
        out["iterations"][idx] = it
        out["gradient"][idx] = gnorm
        if done.any():
            j = idx[done]
            out["ok"][j] = True
            for key, val in (("A", A), ("tt", tt), ("tn", tn), ("S", S)):
                out[key][j] = val[done]
            out["J"][j] = E[:5, done].transpose(1, 0, 2)
            out["v"][j] = E[5, done]
        trial = ~done & np.isfinite(big) & (big <= MAX_STEP)
        accept = np.zeros(idx.size, bool)
        rho = np.zeros(idx.size)
        if trial.any():
            allt = trial.all()
            t = slice(None) if allt else np.flatnonzero(trial)
            st = step[t]
            An = _rot_stack(st[:, :3]) @ A[t]
            ttn, tnn = tt[t] + st[:, 3], tn[t] + st[:, 4]
            En, Gn, validn, ttn, tnn = _eval_batch(An, x1[t], y1[t], x2[t], y2[t], c, ttn, tnn)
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
        rej = ~done & ~accept
        if it == 1:
            out["first_damped"][idx[rej]] = True
        lam = np.where(rej, np.maximum(lam * 10.0, 1e-8), lam)
        stall = rej & (lam > _LAMBDA_MAX)
        if stall.any():
            out["cause"][idx[stall]] = "stall"
        drop = done | stall
        if it == max_iter:
            out["cause"][idx[~drop]] = "iterations"
        if drop.any():
            keep = ~drop
            idx, A, tt, tn, G, lam, vf, vr = (q[keep] for q in (idx, A, tt, tn, G, lam, vf, vr))
            E = E[:, keep]
            x1, y1, x2, y2 = x1[keep], y1[keep], x2[keep], y2[keep]
    return out


#: Pairs per block of the batch solver: blocks of this size stay in the processor's cache.
BATCH_CHUNK = 1024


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


def _finalize(J_all, ok_all, cond_limit, compute_Qvv):
    """Condition numbers, Qxx and Qvv at the solutions, block by block; clears ``ok_all`` of weak pairs."""
    m, _, n = J_all.shape
    Qxx = np.full((m, 5, 5), np.nan)
    cond = np.full(m, np.nan)
    Qvv = np.empty((m, n, n)) if compute_Qvv else None
    eye5 = np.eye(5)
    for s0 in range(0, m, BATCH_CHUNK):
        sl = slice(s0, s0 + BATCH_CHUNK)
        J, ok = J_all[sl], ok_all[sl]                    # ok is a view: updated in place
        col = np.sqrt(np.einsum("kin,kin->ki", J, J))
        col[~ok] = 1.0
        col[col == 0] = 1.0
        Js = J / col[:, :, None]
        Js[~ok] = 0.0
        Ns = Js @ Js.transpose(0, 2, 1)
        Ns[~ok] = eye5
        L, okc = _chol(Ns)
        Linv = _chol_inv_lower(L)
        with np.errstate(invalid="ignore"):
            # |R|_1 |R^-1|_1 with R = L^T the triangular factor (as adjust, from its QR)
            rows = [sum(np.abs(L[i][j]) for j in range(i + 1)) for i in range(5)]
            normL = np.maximum.reduce(rows)
            cnd = normL * np.abs(Linv).sum(2).max(1)
        cnd[~okc] = np.inf
        weak = ok & ~(cnd <= cond_limit)
        cond[sl] = np.where(ok, cnd, np.nan)
        ok &= ~weak
        Ninv = Linv.transpose(0, 2, 1) @ Linv
        q = Ninv / (col[:, :, None] * col[:, None, :])
        q[~ok] = np.nan
        Qxx[sl] = q
        if compute_Qvv:
            G = Js.transpose(0, 2, 1) @ Linv.transpose(0, 2, 1)        # Js L^-T
            Qv = Qvv[sl]
            np.matmul(G, G.transpose(0, 2, 1), out=Qv)
            np.negative(Qv, out=Qv)
            Qv[:, range(n), range(n)] += 1.0                            # Qvv = I - Js Ninv Js^T
            Qv[~ok] = np.nan
    return Qxx, cond, Qvv


def _validate_batch(left, right, c, initial, tol, max_iter, on_failure, cond_limit):
    try:
        left = np.asarray(left, float)
        right = np.asarray(right, float)
    except (TypeError, ValueError):
        raise ValueError("left and right must be numbers, arrays of shape (m, n, 2) in mm.") from None
    if left.ndim != 3 or left.shape[-1] != 2:
        raise ValueError(f"left must have shape (m, n, 2) (m pairs of n points, mm); got {left.shape}.")
    if right.shape != left.shape:
        raise ValueError(f"left and right must have the same shape; got {left.shape} and {right.shape}.")
    m, n, _ = left.shape
    c = _c_arg(c)
    tol, max_iter = _check_tol_iter(tol, max_iter)
    cond_limit = positive(cond_limit, "cond_limit")
    if on_failure not in ("raise", "nan"):
        raise ValueError(f"on_failure must be 'raise' or 'nan'; got {on_failure!r}.")
    if n < 5:
        raise ValueError(f"relative orientation needs at least 5 points per pair; got {n}.")
    bad = ~np.isfinite(left.sum((1, 2)) + right.sum((1, 2)))     # NaN/inf propagate into the sums
    if bad.any():
        bad &= ~(np.isfinite(left).all((1, 2)) & np.isfinite(right).all((1, 2)))
    if bad.any():
        raise ValueError(f"pairs {np.flatnonzero(bad)[:10].tolist()} contain NaN/inf coordinates; "
                         "remove those points or pairs.")
    for arr, side in ((left, "left"), (right, "right")):
        # collinear points: smallest/largest singular value of the centred points, as for one pair
        lo, hi = _spread(arr - arr.mean(1, keepdims=True))
        col = lo <= COLLINEAR_RTOL ** 2 * hi
        if col.any():
            raise ValueError(f"the points of pairs {np.flatnonzero(col)[:10].tolist()} are collinear in "
                             f"the {side} photograph; relative orientation needs points spread over the "
                             "model area (e.g. Molnár's 1010 ... 2050 in three columns and five rows).")
    # points that coincide in one photograph but not in the other (a mix-up of point numbers),
    # and points measured twice (a check, but not a new place)
    tri = np.triu(np.ones((n, n), bool), 1)
    tol2, rep2 = COINCIDENT_TOL ** 2, REPEAT_TOL ** 2
    # candidates: two x coordinates closer than the tolerance (sorted neighbours)
    cand = np.zeros(m, bool)
    for arr in (left, right):
        cand |= (np.diff(np.sort(arr[..., 0], axis=1), axis=1) < COINCIDENT_TOL).any(1)
    cand = np.flatnonzero(cand)
    for s0 in range(0, cand.size, 2048):
        sl = cand[s0:s0 + 2048]
        dl = np.sum((left[sl, :, None] - left[sl, None]) ** 2, axis=-1)
        dr = np.sum((right[sl, :, None] - right[sl, None]) ** 2, axis=-1)
        same_l, same_r = (dl < tol2) & tri, (dr < tol2) & tri
        if not (same_l.any() or same_r.any()):
            continue
        mixed = (same_l & (dr > rep2)) | (same_r & (dl > rep2))
        if mixed.any():
            k = int(sl[np.flatnonzero(mixed.any((1, 2)))[0]])
            raise ValueError(f"pair {k}: two points coincide in one photograph but lie more than "
                             f"{REPEAT_TOL} mm apart in the other; two ground points cannot share an "
                             "image point. Check the point numbers of these measurements.")
        rep = same_l.any(axis=1).sum(axis=1)
        few = n - rep < 5
        if few.any():
            k = int(np.flatnonzero(few)[0])
            raise ValueError(f"pair {int(sl[k])}: the {n} points coincide at only {n - rep[k]} distinct "
                             "places; relative orientation needs at least 5 different places (a point "
                             "measured twice adds a check, not geometry).")
    if initial is None:
        q0 = np.zeros((m, 3))
    else:
        try:
            q0 = np.broadcast_to(np.asarray(initial, float), (m, 3)).copy()
        except (TypeError, ValueError):
            raise TypeError(f"initial must be (omega, phi, kappa) or (m, 3) in radians; got {initial!r}.") from None
        if not np.all(np.isfinite(q0)):
            raise ValueError("initial must hold finite angles (radians).")
    return left, right, c, tol, max_iter, cond_limit, q0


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
    tol, max_iter, starts, cond_limit, gtol : see :func:`relative_orientation`.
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
    if starts != "auto":
        raise ValueError("relative_orientation_batch supports starts='auto' only; orient single pairs "
                         "with relative_orientation(..., starts=...).")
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
    cause = r["cause"].copy()
    J = r["J"]
    Qxx, cond, Qvv = _finalize(J, ok, cond_limit, compute_Qvv)      # ok: weak geometry removed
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
    res = BatchRelativeOrientation(om, ph, ka, tt, tn, v, Qvv, Qxx, iterations, ok,
                                   cause=cause, start=np.where(start == 1, "linear", "initial" if initial is not None
                                                               else "zero").astype(object),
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
