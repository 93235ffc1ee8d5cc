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

Contents
--------
The formulas; the solvers that use them live in their own modules.

- (1.7) :func:`y0`, (1.13)/(1.14) :func:`x0`, :func:`x0_gain`; :func:`coplanarity_determinant`
  and its sympy derivation :func:`symbolic_coplanarity`.
- (1.9)/(1.21) :func:`observation_equations`, :func:`residuals_1_9`, :func:`jacobian_1_9`.
- App. IV, the second system: :func:`px0_second_system` (IV.20), :func:`x0_second_system`,
  :func:`observation_equations_second_system` (IV.21).
- (1.22) the normal stereogram and the model: :func:`normal_stereogram`,
  :func:`model_coordinates`, :func:`default_Bx`, :func:`normal_image_of_ray`.

Solvers: :mod:`numphot.orientation` (``relative_orientation``), :mod:`numphot.orientation_lsq`
(least squares with several starts), :mod:`numphot.molnar_iteration` (the printed
iteration and its rate), :mod:`numphot.orientation_batch` (many pairs at once); what they
return and raise: :mod:`numphot.orientation_results`.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from ._stereo_checks import (_c_arg, _check_formula_input, _check_tans, _finite_result, _split,
                             _tan, _validate)
from ._validate import finite_number, positive
from .rotation import project, rotation_matrix

__all__ = [
    "symbolic_coplanarity",
    "observation_equations",
    "residuals_1_9",
    "jacobian_1_9",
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
]


UNKNOWNS = ("domega", "dphi", "dkappa", "tan_tau", "tan_nu")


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
        y0_values = finite_number(y0_values, "y0_values", "array of y''_0 (mm)")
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
    rt = finite_number(right_t, "right_t", "point (x''_t, y''_t) in mm")
    if np.shape(rt) != (2,):
        raise ValueError(f"right_t must be one point (x''_t, y''_t) of shape (2,); got shape {np.shape(rt)}.")
    xt, yt = rt
    Bx = positive(Bx, "Bx", "length in mm")
    By = float(finite_number(By, "By", "length in mm"))
    Bz = float(finite_number(Bz, "Bz", "length in mm"))
    Z = np.atleast_1d(finite_number(Z, "Z", "array of model depths (mm, negative)"))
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
    py0 = finite_number(py0, "py0", "array of remainder y-parallaxes (mm)")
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

    Examples
    --------
    After the orientation of an error-free pair no y-parallax is left, ``y''_0 = y'``:

    >>> from numphot.orientation import relative_orientation
    >>> from numphot.simulate import pair
    >>> p = pair(seed=1)
    >>> xy0, rt = normal_stereogram(relative_orientation(p.left, p.right, p.c), p.left, p.right)
    >>> xy0.shape, bool(np.abs(xy0[:, 1] - p.left[:, 1]).max() < 1e-9)
    ((15, 2), True)
    """
    if not all(hasattr(result, a) for a in ("c", "omega", "phi", "kappa", "tan_tau", "tan_nu")):
        raise TypeError(f"result must be a RelativeOrientation (relative_orientation); got {type(result).__name__}.")
    c = result.c if c is None else positive(c, "c", "principal distance in mm")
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
    >>> from numphot.orientation import relative_orientation
    >>> from numphot.simulate import pair
    >>> p = pair(seed=1)
    >>> res = relative_orientation(p.left, p.right, p.c)
    >>> X = model_coordinates(res, p.left, p.right, Bx=p.Bx)
    >>> bool(np.allclose(X, p.ground, atol=1e-8))
    True
    """
    if not all(hasattr(result, a) for a in ("c", "A", "tan_tau", "tan_nu")):
        raise TypeError(f"result must be a RelativeOrientation (relative_orientation); got {type(result).__name__}.")
    c = result.c if c is None else positive(c, "c", "principal distance in mm")
    xy0, _ = normal_stereogram(result, left, right, c)
    left = np.asarray(left, float)
    px0 = left[:, 0] - xy0[:, 0]
    if np.any(px0 <= 0):
        i = int(np.argmax(px0 <= 0))
        raise ValueError(f"point index {i} has horizontal parallax p_x0 = {px0[i]:.4g} mm <= 0; "
                         "it cannot be intersected (left and right coordinates swapped?).")
    if Bx is None:
        Bx = default_Bx(px0)
    Bx = positive(Bx, "Bx", "number (mm)")
    m = Bx / px0
    return np.column_stack([m * left[:, 0], m * (left[:, 1] + xy0[:, 1]) / 2.0, -m * c])


def _rot(a, b, k):
    """``rotation_matrix(a, b, k)`` of (1.1) for floats, without input checks (inner loops)."""
    sa, ca = math.sin(a), math.cos(a)
    sb, cb = math.sin(b), math.cos(b)
    sk, ck = math.sin(k), math.cos(k)
    return np.array((cb * ck, -cb * sk, sb,                    # a flat tuple: faster than nested lists
                     ca * sk + sa * sb * ck, ca * ck - sa * sb * sk, -sa * cb,
                     sa * sk - ca * sb * ck, sa * ck + ca * sb * sk, ca * cb)).reshape(3, 3)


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
