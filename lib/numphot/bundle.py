"""Rigorous (collinearity) relative orientation of one pair, for comparison with Molnár 1.2.2.

The same unknowns as the normal-stereogram method -- the right photograph's
``omega, phi, kappa`` (Molnár 1.1) and the base direction ``tan_tau = Bz/Bx``,
``tan_nu = By/Bx`` (1.3), (1.4) -- plus the model coordinates of every point, are
estimated from all four image coordinates ``x', y', x'', y''`` of each point by
minimizing the sum of squared collinearity residuals (a bundle adjustment of two
photographs with the left one fixed and ``Bx`` fixed). It uses
``scipy.optimize.least_squares`` and nothing from :mod:`numphot.stereogram`.

Conventions as in :mod:`numphot.rotation`: image vector ``(x, y, -c)``, radians,
``A`` maps the right image vector into the model (= left photograph) system;
the image of a model point ``X`` in a photograph with centre ``S`` and rotation ``A``
is ``-c (V_x, V_y) / V_z`` with ``V = A^T (X - S)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ._stereo_checks import _validate as _check_pair
from ._validate import principal_distance, standard_error
from .rotation import rotation_matrix

__all__ = ["BundleRelativeOrientation", "bundle_relative_orientation", "compare_with_bundle"]


@dataclass(frozen=True)
class BundleRelativeOrientation:
    """Result of :func:`bundle_relative_orientation`.

    Attributes
    ----------
    omega, phi, kappa, tan_tau, tan_nu : float
        Elements of relative orientation (radians; ratios).
    points : ndarray (n, 3)
        Model coordinates (left-photograph system, scale given by ``Bx``), mm.
    residuals : ndarray (n, 4)
        Observed minus computed ``x', y', x'', y''`` (mm).
    sigma0 : float
        ``sqrt(r^T r / (4n - 3n - 5))`` (mm).
    Qxx : ndarray (5, 5)
        Cofactor matrix of ``(omega, phi, kappa, tan_tau, tan_nu)`` (unit weights, per mm^2).
    Bx : float
    nfev : int
    """

    omega: float
    phi: float
    kappa: float
    tan_tau: float
    tan_nu: float
    points: np.ndarray
    residuals: np.ndarray
    sigma0: float
    Qxx: np.ndarray
    Bx: float
    nfev: int

    @property
    def elements(self):
        """``(omega, phi, kappa, tan_tau, tan_nu)``."""
        return np.array([self.omega, self.phi, self.kappa, self.tan_tau, self.tan_nu])

    def std(self, sigma=None):
        """Standard deviations of the five elements for image-coordinate standard
        deviation ``sigma`` (mm; default the estimated ``sigma0``)."""
        s = self.sigma0 if sigma is None else float(sigma)
        return s * np.sqrt(np.diag(self.Qxx))


def _collinearity(X, S, A, c):
    V = (X - S) @ A
    return -c * V[:, :2] / V[:, 2:3]


def bundle_relative_orientation(left, right, c, *, initial=None, Bx=None, tol=1e-15):
    """Relative orientation by the collinearity condition, solved with scipy least_squares.

    Unknowns: ``omega, phi, kappa`` of the right photograph, ``By, Bz`` (``Bx`` fixed) and
    the ``3 n`` model coordinates; observations: the ``4 n`` image coordinates with unit
    weights; redundancy ``n - 5`` as for the coplanarity solution. Starting values:
    ``initial`` angles (default zero), zero ``By, Bz`` and points intersected as in a
    normal stereogram.

    Parameters
    ----------
    left, right : array_like (n, 2)
        Image coordinates (mm), ``n >= 5``.
    c : float
        Principal distance (mm).
    initial : sequence of 3 floats, optional
        Starting ``(omega, phi, kappa)`` (radians).
    Bx : float, optional
        Fixed base component (mm); default the mean x-parallax ``mean(x' - x'')``. The
        elements do not depend on it.
    tol : float
        ``ftol = xtol = gtol`` of least_squares.

    Returns
    -------
    BundleRelativeOrientation

    Raises
    ------
    ValueError
        For bad shapes, non-finite values, ``c <= 0``, fewer than 5 points, points with
        no x-parallax, or a failed optimization.

    Examples
    --------
    >>> from numphot.simulate import pair
    >>> p = pair(seed=4, omega=0.03, phi=0.02, kappa=-0.04, By=2.0, Bz=3.0)
    >>> b = bundle_relative_orientation(p.left, p.right, p.c)
    >>> [round(float(e), 9) for e in b.elements]
    [0.03, 0.02, -0.04, 0.033333333, 0.022222222]
    """
    left, right, c, _ = _check_pair(left, right, c, None)
    if left.ndim != 2 or left.shape[1] != 2 or right.shape != left.shape:
        raise ValueError(f"left and right must both have shape (n, 2) (mm); got {left.shape} and {right.shape}.")
    if not (np.all(np.isfinite(left)) and np.all(np.isfinite(right))):
        raise ValueError("bundle_relative_orientation: coordinates left, right contain NaN/inf; remove those points.")
    n = len(left)
    if n < 5:
        raise ValueError(f"relative orientation needs at least 5 points; got {n}.")
    c = principal_distance(c)
    px = left[:, 0] - right[:, 0]
    if np.any(px <= 0):
        raise ValueError("every point needs a positive x-parallax x' - x''; are left and right swapped?")
    Bx = float(np.mean(px)) if Bx is None else float(Bx)
    ang0 = np.zeros(3) if initial is None else np.asarray(initial, float).ravel()[:3]
    # starting points: intersection in a normal stereogram with base Bx
    Z0 = -c * Bx / px
    X0 = np.column_stack([-left[:, 0] * Z0 / c, -(left[:, 1] + right[:, 1]) / 2 * Z0 / c, Z0])
    p0 = np.concatenate([ang0, [0.0, 0.0], X0.ravel()])
    obs = np.concatenate([left, right], axis=1)                # (n, 4)

    def residuals(p):
        A = rotation_matrix(p[0], p[1], p[2])
        X = p[5:].reshape(n, 3)
        S2 = np.array([Bx, p[3], p[4]])
        comp = np.concatenate([_collinearity(X, np.zeros(3), np.eye(3), c),
                               _collinearity(X, S2, A, c)], axis=1)
        return (obs - comp).ravel()

    sol = least_squares(residuals, p0, jac="3-point", method="lm", ftol=tol, xtol=tol, gtol=tol,
                        x_scale="jac", max_nfev=2000)
    if sol.status <= 0:
        raise ValueError(f"the bundle solution failed: {sol.message}")
    p = sol.x
    r = sol.fun.reshape(n, 4)
    dof = n - 5
    sigma0 = float(np.sqrt(np.sum(r ** 2) / dof)) if dof > 0 else float("nan")
    J = sol.jac
    Q = np.linalg.inv(J.T @ J)[:5, :5]
    # (omega, phi, kappa, By, Bz) -> (omega, phi, kappa, tan_tau = Bz/Bx, tan_nu = By/Bx)
    T = np.zeros((5, 5))
    T[0, 0] = T[1, 1] = T[2, 2] = 1.0
    T[3, 4] = 1.0 / Bx
    T[4, 3] = 1.0 / Bx
    Qxx = T @ Q @ T.T
    return BundleRelativeOrientation(float(p[0]), float(p[1]), float(p[2]), float(p[4] / Bx),
                                     float(p[3] / Bx), p[5:].reshape(n, 3), r, sigma0, Qxx, Bx,
                                     int(sol.nfev))


def compare_with_bundle(left, right, c, *, sigma=None):
    """Molnár's normal-stereogram orientation next to the bundle solution of the same points.

    Parameters
    ----------
    left, right : array_like (n, 2)
        Image coordinates (mm).
    c : float
        Principal distance (mm).
    sigma : float, optional
        Standard deviation of an image coordinate (mm) for the bundle's standard
        deviations; default its estimated ``sigma0``.

    Returns
    -------
    dict
        ``"stereogram"`` and ``"bundle"`` (arrays of ``omega, phi, kappa, tan_tau, tan_nu``),
        ``"std"`` (bundle standard deviations) and ``"difference_in_std"``
        (``(stereogram - bundle) / std``).

    Examples
    --------
    >>> from numphot.simulate import pair
    >>> p = pair(seed=1, sigma_x=0.005, sigma_y=0.005)
    >>> d = compare_with_bundle(p.left, p.right, p.c, sigma=0.005)
    >>> bool(np.all(np.abs(d["difference_in_std"]) < 0.2))
    True
    """
    from .orientation import relative_orientation

    if sigma is not None:
        sigma = standard_error(sigma, "sigma")
    r = relative_orientation(left, right, c)
    b = bundle_relative_orientation(left, right, c)
    std = b.std(sigma)
    return {"stereogram": r.elements, "bundle": b.elements, "std": std,
            "difference_in_std": (r.elements - b.elements) / std}
