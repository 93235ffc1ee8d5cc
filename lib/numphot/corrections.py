"""Numerical corrections of a single model and their accuracy (Hallert, section 2 and appendix).

A model whose relative orientation is off by the five elements
``(dby, dbz, dkappa, dphi, domega)`` (the values that :mod:`numphot.parallax`
computes from y-parallaxes, Hallert (1)–(5)) is deformed.  Instead of setting
the instrument again, the deformation is removed numerically: every model point
gets the corrections ``dx, dy, dh`` of Hallert (11), (13), (14), either from the
elements or directly from the measured parallaxes (``F @ p``).  Because the
corrections are linear in the parallaxes, their accuracy follows from the law of
error propagation, ``Q = F Qll F^T``.

Frame and signs
---------------
The course uses one convention for Hallert's chapters (:mod:`numphot.conventions`):
row 1 at ``y = -d`` (rows 1 … 5 at ``y = -d … +d``), column 1 at ``x = 0``; the
left projection centre at ``(0, 0, h)``, the right one at ``(b, 0, h)``; ground
``z = 0``; lengths in mm at model scale, angles in radians.  In this frame
every printed formula holds as printed: the elements from (1)–(5), the
corrections (11), (13), (14), the levelled elevations (12) (with the factor
``h`` that our transcript lost) and the strip formulas (34)–(36) of
:mod:`numphot.accumulation`.

The signs are not taken on trust: :func:`exact_model` intersects the two rays
of a pair whose right projector is really displaced and turned, and the tests
differentiate that intersection.  In the course frame the projector is moved
by ``-dby, +dbz`` along y, z and turned by ``-dkappa`` about z, ``+dphi`` about
y and ``+domega`` about x (right-hand rule); its y-parallaxes ``p = y'' - y'``
are then, to first order, :func:`numphot.conventions.design_row` and the
corrections are the printed ones:

``dh = yh/b dkappa - (h² + (x-b)²)/b dphi + (x-b)/b dbz + (x-b)y/b domega``   (11)

``convention="mirrored"`` puts row 1 at ``y = +d`` instead.  The elements of
named points are the same numbers, but in ``x, y`` every ``dphi`` and ``dbz``
term changes sign; mixing the two (mirrored coordinates with the printed
formulas, or the reverse) makes a model worse instead of better, which
:func:`simulate_model` can show (``correct_with``).  Variances (``M_h``,
``M_phi``, ``M_omega``) are the same in both frames.

Contents
--------
- :func:`exact_model` -- the rays of a mis-oriented pair intersected exactly.
- :func:`dh`, :func:`dx`, :func:`dy` -- Hallert (11), (13), (14).
- :func:`element_coefficients`, :func:`correction_matrix` -- the linear maps
  elements -> corrections and parallaxes -> corrections.
- :func:`dh_absolute`, :func:`absolute_correction_matrix` -- Hallert (12).
- :func:`elevation_error_matrices`, :func:`standard_error_h`,
  :func:`standard_error_h_general`, :func:`standard_error_h_printed`, :func:`mean_square_h`,
  :func:`mean_square_h_printed` -- the elevation accuracy of the appendix.
- :func:`tilt_error_matrices`, :func:`tilt_standard_errors`,
  :func:`tilt_standard_errors_printed` -- ``M_phi1 = M_phi2, M_omega1, M_omega2``.
- :func:`wide_angle_geometry`, :func:`worked_figures` -- the appendix numbers.
- :func:`simulate_model`, :func:`plot_model_correction` -- a model with a known
  deformation, corrected.
- :func:`plot_standard_error_h` -- ``M_h`` over the model area.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from numphot._validate import SIGMA_RANGE, finite, seed_arg, named_vector, positive_lengths, real_number
from numphot.adjust import adjust

from numphot.conventions import CONVENTION, check_convention, hallert_xy, row_sign
from numphot.parallax import ELEMENTS, POINTS6, design_matrix, six_point_coefficients, six_point_solution

__all__ = [
    "CONTROL_POINTS",
    "exact_model",
    "ExactModel",
    "dh",
    "dx",
    "dy",
    "element_coefficients",
    "correction_matrix",
    "dh_absolute",
    "absolute_correction_matrix",
    "plane_weights",
    "elevation_error_matrices",
    "standard_error_h",
    "standard_error_h_general",
    "standard_error_h_printed",
    "mean_square_h",
    "mean_square_h_printed",
    "tilt_error_matrices",
    "tilt_standard_errors",
    "tilt_standard_errors_printed",
    "wide_angle_geometry",
    "worked_figures",
    "ModelCorrection",
    "simulate_model",
]

#: The three elevation control points of Hallert (12) and of the appendix accuracy formulas.
CONTROL_POINTS = ("11", "51", "33")

#: Multiplying Hallert's elements by this gives the right projector's real
#: (right-handed) displacement in the order of ELEMENTS (module docstring),
#: in the course frame and in the mirrored one.
_PHYSICAL = {"hallert": np.array([-1.0, 1.0, -1.0, 1.0, 1.0]),
             "mirrored": np.array([-1.0, -1.0, -1.0, -1.0, 1.0])}


# ------------------------------------------------------------------------ checks


def _xy(x, y):
    x = finite("x", x)
    y = finite("y", y)
    try:
        x, y = np.broadcast_arrays(x, y)
    except ValueError:
        raise ValueError(f"x and y must have the same shape (or broadcast); got {x.shape} and {y.shape}.") from None
    return x, y


def _elements(value, name="elements"):
    return named_vector(value, ELEMENTS, name, "five elements", kind="element",
                        hint="give finite values (mm or radians) or drop the point")


def _parallaxes6(p):
    """The six y-parallaxes of POINTS6 as an array (..., 6) from a mapping or an array."""
    if isinstance(p, dict):
        missing = [n for n in POINTS6 if n not in p]
        if missing:
            raise ValueError(f"the six-point correction needs the y-parallaxes of {', '.join(POINTS6)}; "
                             f"missing {', '.join(missing)}. Measure them.")
        p = np.stack([finite(f"p[{n!r}]", p[n]) for n in POINTS6], axis=-1)
    arr = finite("p", p)
    if arr.shape[-1:] != (6,):
        raise ValueError(f"p must hold the y-parallaxes of {', '.join(POINTS6)} (last axis 6); "
                         f"got shape {arr.shape}.")
    return arr


# ---------------------------------------------------------------- exact geometry
@dataclass(frozen=True)
class ExactModel:
    """Model points of :func:`exact_model` (mm, model scale).

    Attributes
    ----------
    x, y, z : ndarray
        The model point: x and z where the two rays meet in the x-z plane,
        y halfway between the rays there.
    p : ndarray
        y-parallax ``y'' - y'`` (right ray minus left ray) at that point.
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    p: np.ndarray


def exact_model(x, y, b, h, elements, z=0.0, *, convention=CONVENTION):
    """Intersect the rays of a dependent pair whose right projector is mis-oriented.

    The left projector is exact at ``(0, 0, h)``.  The right one, nominally at
    ``(b, 0, h)``, is displaced and turned so that, to first order, its
    y-parallaxes are ``design_row @ elements`` (module docstring: in the course
    frame moved by ``-dby, +dbz``, turned by ``-dkappa`` about z, ``+dphi``
    about y and ``+domega`` about x).  Each ground point ``(x, y, z)`` is imaged exactly by both
    photographs; the two rays are then intersected in the x-z plane as in a
    plotter whose x-parallax is set.  No linearisation: this is the truth
    against which Hallert (11)–(14) are checked.

    Parameters
    ----------
    x, y : array_like
        Ground coordinates (mm, model scale), same shape.
    b, h : float
        Base and projection distance in mm.
    elements : array_like, shape (5,) or dict
        ``(dby, dbz, dkappa, dphi, domega)`` in Hallert's sign (mm, radians).
    z : float or array_like
        Ground elevation (mm), default 0 (Hallert's flat ground).
    convention : {"hallert", "mirrored"}
        Row 1 at ``y = -d`` (default, the printed formulas hold) or at ``y = +d``.

    Returns
    -------
    ExactModel

    Examples
    --------
    >>> m = exact_model([0.0, 100.0], [100.0, 0.0], 100, 150, [0, 0, 1e-3, 0, 0])
    >>> [round(float(v), 4) for v in m.p]      # dkappa alone: p = (b - x) dkappa
    [0.1, 0.0]
    >>> round(float(m.z[0]), 3)                # too low by y h / b dkappa: (11) gives +0.15
    -0.15
    """
    if check_convention(convention) == "hallert":
        # the mirror image y -> -y of the mirrored frame: p and y change sign, the elements too
        m = exact_model(x, -finite("y", y), b, h, -_elements(elements), z, convention="mirrored")
        return ExactModel(x=m.x, y=-m.y, z=m.z, p=-m.p)
    from numphot.rotation import rotation_matrix

    b, h = positive_lengths(b=b, h=h)
    x, y = _xy(x, y)
    z = np.broadcast_to(finite("z", z), x.shape)
    e = _elements(elements) * _PHYSICAL["mirrored"]
    if e.ndim != 1:
        raise ValueError("exact_model takes one set of five elements; loop over models outside.")
    if np.any(np.abs(e[2:]) > 0.2):
        raise ValueError("the rotations must be small (|angle| < 0.2 rad) for a near-vertical pair; "
                         f"got {e[2:].tolist()}.")
    R = rotation_matrix(e[4], e[3], e[2])  # omega, phi, kappa
    P = np.stack([x, y, z], axis=-1)
    O1 = np.array([0.0, 0.0, h])
    O2 = np.array([b, 0.0, h])
    O2e = O2 + np.array([0.0, e[0], e[1]])
    r1 = P - O1
    r2 = (P - O2) @ R.T
    # O1 + s r1 = O2e + t r2 in x and z
    det = -r1[..., 0] * r2[..., 2] + r2[..., 0] * r1[..., 2]
    if np.any(np.abs(det) < 1e-9 * b * h):
        raise ValueError("the two rays are parallel for some point; the pair cannot intersect there "
                         "(critical configuration). Check b, h and the elements.")
    cx, cz = O2e[0] - O1[0], O2e[2] - O1[2]
    s = (-cx * r2[..., 2] + r2[..., 0] * cz) / det
    t = (r1[..., 0] * cz - r1[..., 2] * cx) / det
    y1 = s * r1[..., 1]
    y2 = O2e[1] + t * r2[..., 1]
    return ExactModel(x=s * r1[..., 0], y=(y1 + y2) / 2, z=h + s * r1[..., 2], p=y2 - y1)


# ------------------------------------------------------------------ (11)-(14)
def _unpack(elements):
    e = _elements(elements)
    return [e[..., j] for j in range(5)]


def dh(x, y, b, h, dkappa, dphi, domega, dbz, *, convention=CONVENTION):
    """Correction of the elevation of a model point, Hallert (11) as printed.

    ``dh = y h/b dkappa - (h² + (x-b)²)/b dphi + (x-b)/b dbz + (x-b) y/b domega``
    in the course frame (row 1 at ``y = -d``), to be *added* to the elevation of
    the point in the model oriented with these element errors.
    ``convention="mirrored"`` (row 1 at ``y = +d``) reverses the dphi and dbz
    terms (module docstring).

    Parameters
    ----------
    x, y : float or array_like
        Model coordinates of the point (mm), broadcast together.
    b, h : float
        Base and projection distance (mm).
    dkappa, dphi, domega : float or array_like
        Elements (radians), e.g. from :func:`numphot.parallax.six_point_solution`.
    dbz : float or array_like
        Element (mm).
    convention : {"hallert", "mirrored"}
        Frame of ``x, y`` (default: the course frame, the formula as printed).

    Returns
    -------
    ndarray
        mm.

    Examples
    --------
    >>> round(float(dh(0.0, 100.0, 100, 150, dkappa=1e-3, dphi=0, domega=0, dbz=0)), 4)
    0.15
    >>> round(float(dh(100.0, 0.0, 100, 150, 0, 1e-3, 0, 0)), 4)         # -h²/b dphi under O''
    -0.225
    >>> round(float(dh(100.0, 0.0, 100, 150, 0, 1e-3, 0, 0, convention="mirrored")), 4)
    0.225
    """
    b, h = positive_lengths(b=b, h=h)
    x, y = _xy(x, y)
    dk, dp, dw, dz = (finite(n, v) for n, v in
                      (("dkappa", dkappa), ("dphi", dphi), ("domega", domega), ("dbz", dbz)))
    s = 1.0 if check_convention(convention) == "hallert" else -1.0
    return (y * h / b * dk - s * (h**2 + (x - b) ** 2) / b * dp + s * (x - b) / b * dz
            + (x - b) * y / b * dw)


def dx(x, y, b, h, dkappa, dphi, domega, dbz, *, convention=CONVENTION):
    """Correction of the x-coordinate of a model point, Hallert (13).

    ``dx = -(x/h) dh`` with ``dh`` of (11): the point slides along the ray of
    the fixed left picture.  Written out (course frame, as printed)
    ``dx = -xy/b dkappa + x(h² + (x-b)²)/(b h) dphi - (x-b) x/(b h) dbz - (x-b) x y/(b h) domega``;
    ``convention="mirrored"`` reverses the dphi and dbz terms.  mm, radians.

    Examples
    --------
    >>> round(float(dx(100.0, 100.0, 100, 150, 1e-3, 0, 0, 0)), 4)       # -x y / b dkappa
    -0.1
    >>> round(float(dx(50.0, 0.0, 100, 150, 0, 0, 0, 0.3)), 4)          # -(x-b) x/(b h) dbz
    0.05
    """
    b, h = positive_lengths(b=b, h=h)
    x, y = _xy(x, y)
    return -x / h * dh(x, y, b, h, dkappa, dphi, domega, dbz, convention=convention)


def dy(x, y, b, h, dby, dkappa, dphi, domega, dbz, *, convention=CONVENTION):
    """Correction of the y-coordinate of a model point, Hallert (14) as printed.

    ``dy = (x-b)/2 dkappa + (x-b)y/(2h) dphi - (1 + y²/h²) h/2 domega - y/(2h) dbz + dby/2 - (y/h) dh``
    (course frame; ``dh`` from (11)).  The first five terms are minus half
    the y-parallax that the elements cause, because the model point lies
    halfway between the two rays; the last moves it along the left ray.
    ``convention="mirrored"``: dphi, dbz reversed (in ``dh`` too).

    Examples
    --------
    >>> round(float(dy(0.0, 0.0, 100, 150, dby=0.2, dkappa=0, dphi=0, domega=0, dbz=0)), 4)
    0.1
    >>> round(float(dy(0.0, 0.0, 100, 150, 0, 0, 0, 1e-3, 0)), 4)         # -h/2 domega
    -0.075
    """
    b, h = positive_lengths(b=b, h=h)
    x, y = _xy(x, y)
    dby = finite("dby", dby)
    dkappa, dphi, domega, dbz = (finite(n, v) for n, v in
                                 (("dkappa", dkappa), ("dphi", dphi), ("domega", domega), ("dbz", dbz)))
    s = 1.0 if check_convention(convention) == "hallert" else -1.0
    return ((x - b) / 2 * dkappa + s * (x - b) * y / (2 * h) * dphi
            - (1 + y**2 / h**2) * h / 2 * domega - s * y / (2 * h) * dbz + dby / 2
            - y / h * dh(x, y, b, h, dkappa, dphi, domega, dbz, convention=convention))


def element_coefficients(x, y, b, h, *, convention=CONVENTION):
    """Coefficients of the five elements in the corrections (11), (13), (14).

    Parameters
    ----------
    x, y : array_like
        Model coordinates (mm) of ``m`` points (flattened).
    b, h : float
        mm.
    convention : {"hallert", "mirrored"}
        Frame of ``x, y`` (default: the course frame, row 1 at ``y = -d``).

    Returns
    -------
    dict of ndarray, each shape (m, 5)
        ``"x"``, ``"y"``, ``"h"``: rows of coefficients of
        ``(dby, dbz, dkappa, dphi, domega)`` so that e.g. ``dh = C["h"] @ elements``.

    Examples
    --------
    >>> C = element_coefficients([100.0], [0.0], 100, 150)
    >>> C["h"].round(3)
    array([[   0.,    0.,    0., -225.,    0.]])
    """
    x, y = _xy(x, y)
    x, y = x.ravel(), y.ravel()
    eye = np.eye(5)
    out = {}
    for key, f in (("x", dx), ("h", dh)):
        out[key] = np.column_stack([f(x, y, b, h, *_reorder(eye[j]), convention=convention) for j in range(5)])
    out["y"] = np.column_stack([dy(x, y, b, h, eye[j][0], *_reorder(eye[j]), convention=convention)
                                for j in range(5)])
    return out


def _reorder(e):
    """(dby, dbz, dkappa, dphi, domega) -> (dkappa, dphi, domega, dbz) as the formulas take them."""
    return e[2], e[3], e[4], e[1]


def correction_matrix(x, y, b, d, h, *, convention=CONVENTION):
    """Corrections of model points as linear functions of the six y-parallaxes.

    Substituting Hallert (1)–(5) into (11), (13), (14): ``dh = F["h"] @ p`` with
    ``p`` the y-parallaxes of 11, 13, 31, 33, 51, 53 (mm).  With uncorrelated
    parallaxes of standard error ``mu`` the covariance of the corrections is
    ``mu**2 * F F^T`` (the special law of error propagation).

    Returns
    -------
    dict of ndarray, each shape (m, 6)
        Keys ``"x"``, ``"y"``, ``"h"``.

    Examples
    --------
    >>> F = correction_matrix([0.0], [-100.0], 100, 100, 150)
    >>> F["h"].round(4)          # the correction of point 11 from p11 ... p53
    array([[ 2.3125, -0.8125, -1.25  , -0.25  , -2.5625,  2.5625]])
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    G = six_point_coefficients(b, d, h)
    return {k: C @ G for k, C in element_coefficients(x, y, b, h, convention=convention).items()}


# ------------------------------------------------------------------------ (12)
def plane_weights(x, y, b, d, *, convention=CONVENTION):
    """Weights of the control points 11, 51, 33 in the plane through them.

    A quantity known at the three control points 11, 51, 33 at ``(0, -d), (0, d), (b, 0)``
    (course frame) is interpolated linearly to ``(x, y)`` as
    ``w11 q11 + w51 q51 + w33 q33`` with ``w33 = x/b``,
    ``w11 = (1 - x/b)/2 - y/(2d)``, ``w51 = (1 - x/b)/2 + y/(2d)``
    (``convention="mirrored"``: 11 at ``(0, d)``, the signs of ``y`` reversed).

    Returns
    -------
    ndarray, shape (m, 3)
        Columns for 11, 51, 33.

    Examples
    --------
    >>> plane_weights([0.0, 50.0], [-100.0, 0.0], 100, 100)
    array([[1.  , 0.  , 0.  ],
           [0.25, 0.25, 0.5 ]])
    """
    b, d = positive_lengths(b=b, d=d)
    x, y = _xy(x, y)
    x, y = x.ravel(), y.ravel()
    s = row_sign(convention)
    return np.column_stack([(1 - x / b) / 2 + s * y / (2 * d), (1 - x / b) / 2 - s * y / (2 * d), x / b])


def absolute_correction_matrix(x, y, b, d, h, *, convention=CONVENTION):
    """Hallert (12) as a matrix: elevation corrections after absolute orientation on 11, 51, 33.

    The elevation corrections (11) minus the plane through their values at the
    control points 11, 51, 33 (the absolute orientation absorbs that plane),
    as linear functions of the six y-parallaxes:

    ``dh = (x² - bx) h/(2b²d) (p11 + p53 - p51 - p13) + x y h/(4 b d²) (-2p31 - 2p33 + p11 + p13 + p51 + p53)``

    in the course frame: the printed (12) with the factor ``h`` of the first
    term, which our transcript lost (without it the term is not a length).
    ``convention="mirrored"`` reverses the sign of the first term.

    Returns
    -------
    ndarray, shape (m, 6)
        Columns 11, 13, 31, 33, 51, 53.

    Examples
    --------
    >>> absolute_correction_matrix([50.0], [50.0], 100, 100, 150).round(4)
    array([[-0.0938,  0.2812, -0.1875, -0.1875,  0.2812, -0.0938]])
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    x, y = _xy(x, y)
    x, y = x.ravel(), y.ravel()
    F = correction_matrix(x, y, b, d, h, convention=convention)["h"]
    xc, yc = hallert_xy(list(CONTROL_POINTS), b, d, convention).T
    Fc = correction_matrix(xc, yc, b, d, h, convention=convention)["h"]
    return F - plane_weights(x, y, b, d, convention=convention) @ Fc


def dh_absolute(x, y, b, d, h, p, *, convention=CONVENTION):
    """Elevation corrections directly from the y-parallaxes, Hallert (12).

    Parameters
    ----------
    x, y : array_like
        Model coordinates (mm) of ``m`` points.
    b, d, h : float
        mm.
    p : dict or array_like (..., 6)
        y-parallaxes (mm) of 11, 13, 31, 33, 51, 53.
    convention : {"hallert", "mirrored"}
        Frame of ``x, y`` (module docstring).

    Returns
    -------
    ndarray, shape (..., m)
        mm; zero at the control points 11, 51, 33.

    Examples
    --------
    >>> p = {"11": .340, "13": .816, "31": 0.0, "33": .802, "51": .384, "53": 1.490}
    >>> dh_absolute([0.0, 100.0, 0.0], [-100.0, 0.0, 100.0], 100, 100, 150, p).round(12) + 0.0
    array([0., 0., 0.])
    >>> round(float(dh_absolute([100.0], [-100.0], 100, 100, 150, p)[0]), 3)   # at 13
    -0.535
    """
    return _parallaxes6(p) @ absolute_correction_matrix(x, y, b, d, h, convention=convention).T


# --------------------------------------------------------------- accuracy of h
def elevation_error_matrices(x, y, b, d, h, *, convention=CONVENTION):
    """Errors of the final elevations as linear functions of the measurements.

    The elevation of a model point after the numerical correction (12) and the
    absolute orientation on the control points 11, 51, 33 is wrong by
    ``Fy @ ey + Fx @ ex`` where ``ey`` are the errors of the six y-parallaxes
    and ``ex`` those of the x-parallaxes measured in the point itself and in
    11, 51, 33 (an x-parallax error ``e`` gives the elevation error ``h/b e``).

    Returns
    -------
    Fy : ndarray, shape (m, 6)
        Columns 11, 13, 31, 33, 51, 53.
    Fx : ndarray, shape (m, 4)
        Columns: the point, 11, 51, 33.

    Examples
    --------
    >>> Fy, Fx = elevation_error_matrices([0.0], [-100.0], 100, 100, 150)
    >>> round(float(np.abs(Fy).max()), 12)    # point 11 is a control point: no y-parallax effect
    0.0
    >>> Fx.round(3) + 0.0                     # ... and its own x-parallax error cancels
    array([[ 1.5, -1.5,  0. ,  0. ]])
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    Fy = absolute_correction_matrix(x, y, b, d, h, convention=convention)
    W = plane_weights(x, y, b, d, convention=convention)
    Fx = h / b * np.column_stack([np.ones(len(W)), -W])
    return Fy, Fx


def _mu(mu, mu_x):
    mu = real_number(mu, "mu", "non-negative standard error in mm", lo=0.0, hi=SIGMA_RANGE[1])
    mu_x = mu if mu_x is None else real_number(mu_x, "mu_x", "non-negative standard error in mm", lo=0.0,
                                               hi=SIGMA_RANGE[1])
    return mu, mu_x


def standard_error_h(x, y, b, d, h, mu, mu_x=None):
    """Standard error of the final elevations by general error propagation.

    ``M_h² = mu² Fy Fy^T + mu_x² Fx Fx^T`` (diagonal) with the matrices of
    :func:`elevation_error_matrices`.  Hallert's formula (appendix, from his
    [12]) takes the x-parallax error equal to the y-parallax error
    (``mu_x = mu``, the default); the ratio 1 : 2 assumed for (27) is
    ``mu_x = mu / 2``.

    Parameters
    ----------
    x, y : array_like
        Model coordinates (mm).
    b, d, h : float
        mm.
    mu : float
        Standard error of one y-parallax (mm).
    mu_x : float, optional
        Standard error of one x-parallax (mm), default ``mu``.

    Returns
    -------
    ndarray, shape (m,)
        mm.

    Examples
    --------
    >>> standard_error_h([50.0, 100.0], [0.0, 100.0], 100, 100, 150, mu=0.01).round(5)
    array([0.01798, 0.02704])
    """
    mu, mu_x = _mu(mu, mu_x)
    Fy, Fx = elevation_error_matrices(x, y, b, d, h)
    return np.sqrt(mu**2 * (Fy**2).sum(axis=1) + mu_x**2 * (Fx**2).sum(axis=1))


def standard_error_h_general(x, y, b, d, h, mu, mu_x=None):
    """Standard error of the final elevations the long way: ``Qxx`` of the elements, then (11) and (12).

    The same ``M_h`` as :func:`standard_error_h`, built from its parts instead
    of from the parallax matrices:

    * ``Qxx`` -- the cofactor matrix of the five elements from the six-point
      least-squares adjustment of :mod:`numphot.adjust` (Hallert's weight and
      correlation numbers of (1)-(5));
    * ``D = C(x, y) - W(x, y) C_c`` -- the coefficients of the elements in the
      elevation correction (11) at the point, minus the plane (12) through their
      values at the control points 11, 51, 33 (``W``: :func:`plane_weights`,
      ``C``: :func:`element_coefficients`), which the absolute orientation absorbs;
    * the x-parallax part: an x-parallax error ``e`` moves an elevation by
      ``h/b e`` in the point itself and, through the plane, by ``-W h/b e`` at
      the control points.

    ``M_h² = mu² D Qxx D^T + mu_x² (h/b)² (1 + W_11² + W_51² + W_33²)`` (general
    law of error propagation, uncorrelated parallaxes).  With ``mu_x = mu`` it is
    Hallert's printed appendix formula (:func:`standard_error_h_printed`).

    Parameters
    ----------
    x, y : array_like
        Model coordinates (mm), course frame (row 1 at ``y = -d``); the
        variances are the same in the mirrored frame.
    b, d, h : float
        Base, half model width and projection distance (mm, > 0).
    mu : float
        Standard error of one y-parallax (mm, >= 0).
    mu_x : float, optional
        Standard error of one x-parallax (mm), default ``mu``.

    Returns
    -------
    ndarray, shape (m,)
        mm.

    Raises
    ------
    ValueError
        If ``b, d, h`` are not positive, ``mu`` or ``mu_x`` is negative, or
        ``x, y`` are not finite.

    Examples
    --------
    >>> standard_error_h_general([50.0, 100.0], [0.0, 100.0], 100, 100, 150, mu=0.01).round(5)
    array([0.01798, 0.02704])
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    mu, mu_x = _mu(mu, mu_x)
    x, y = _xy(x, y)
    x, y = x.ravel(), y.ravel()
    Qxx = adjust(design_matrix(POINTS6, b, d, h), np.zeros(6)).Qxx          # weight numbers of (1)-(5)
    xc, yc = hallert_xy(list(CONTROL_POINTS), b, d).T
    W = plane_weights(x, y, b, d)                                          # the plane of (12)
    D = element_coefficients(x, y, b, h)["h"] - W @ element_coefficients(xc, yc, b, h)["h"]   # (11) - plane
    return np.sqrt(mu**2 * np.einsum("ij,jk,ik->i", D, Qxx, D) + mu_x**2 * (h / b) ** 2 * (1 + (W**2).sum(axis=1)))


def standard_error_h_printed(x, y, b, d, h, mu):
    """Hallert's printed formula for the standard error of the final elevations (appendix).

    ``M_h = mu h/b sqrt(x²(x-b)²/(b²d²) + 3x²y²/(4d⁴) + 3x²/(2b²) + y²/(2d²) - x/b + 3/2)``.

    Examples
    --------
    >>> standard_error_h_printed([50.0, 100.0], [0.0, 100.0], 100, 100, 150, mu=0.01).round(5)
    array([0.01798, 0.02704])
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    mu, _ = _mu(mu, None)
    x, y = _xy(x, y)
    return mu * h / b * np.sqrt(x**2 * (x - b) ** 2 / (b**2 * d**2) + 3 * x**2 * y**2 / (4 * d**4)
                                + 3 * x**2 / (2 * b**2) + y**2 / (2 * d**2) - x / b + 1.5)


def mean_square_h(b, d, h, mu, mu_x=None, *, n=8):
    """Root mean square of ``M_h`` over the neat model ``0 <= x <= b, -d <= y <= d``.

    The mean of ``M_h²`` of :func:`standard_error_h` is integrated exactly by an
    ``n``-point Gauss-Legendre rule in x and y (``M_h²`` is a polynomial of degree
    4, so ``n >= 3`` is exact).  With ``mu_x = mu`` this is Hallert's
    ``mu sqrt(7h²/(60d²) + 5h²/(3b²))``; in general
    ``sqrt(7 mu² h²/(60 d²) + 5 mu_x² h²/(3 b²))``.

    Examples
    --------
    >>> round(float(mean_square_h(100, 100, 150, 0.01)), 6)
    0.020031
    >>> round(float(mean_square_h(100, 100, 150, 0.01, mu_x=0.005)), 6)
    0.010954
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    t, w = np.polynomial.legendre.leggauss(int(n))
    X, Y = np.meshgrid((t + 1) * b / 2, t * d)
    W = np.outer(w, w) / 4  # weights of the mean over the rectangle
    M = standard_error_h(X.ravel(), Y.ravel(), b, d, h, mu, mu_x)
    return np.sqrt(float((W.ravel() * M**2).sum()))


def mean_square_h_printed(b, d, h, mu):
    """Hallert's mean square elevation error over the neat model: ``mu sqrt(7h²/(60d²) + 5h²/(3b²))``.

    Examples
    --------
    >>> round(mean_square_h_printed(100, 100, 150, 1.0), 4)
    2.0031
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    mu, _ = _mu(mu, None)
    return mu * math.sqrt(7 * h**2 / (60 * d**2) + 5 * h**2 / (3 * b**2))


# ---------------------------------------------------------- accuracy of phi, omega
def tilt_error_matrices(b, d, h, *, convention=CONVENTION):
    """Errors of the final tilts phi, omega of both pictures as linear functions.

    After the numerical relative orientation the right picture still has the
    element errors ``G @ ey``; the model it forms is deformed by the elevation
    errors of (11) and is levelled on the control points 11, 51, 33, whose
    model elevations also carry the x-parallax errors ``ex``.  The levelling
    turns both pictures by the slopes of the plane through the control points
    (``s_x`` along the base, ``s_y`` across); the right picture keeps its own
    element error on top.  This gives (element errors ``dphi, dbz, dkappa, domega``)

    * ``phi1 = -(dphi + dbz/b)`` and ``phi2 = -dbz/b`` (course frame; plus the
      x-parallax slope),
    * ``omega1 = h/b dkappa - domega`` and ``omega2 = h/b dkappa`` (plus ...).

    Returns
    -------
    Fy : dict of ndarray (6,)
        Coefficients of the six y-parallax errors (11, 13, 31, 33, 51, 53).
    Fx : dict of ndarray (3,)
        Coefficients of the x-parallax errors in 11, 51, 33.
        Keys ``"phi1", "phi2", "omega1", "omega2"`` (1 = left picture).

    Examples
    --------
    >>> Fy, Fx = tilt_error_matrices(100, 100, 150)
    >>> (Fy["phi2"] * 2 * 100 * 100 / 150).round(12) + 0.0      # -dbz/b = -h (p53 - p13) / 2bd
    array([ 0.,  1.,  0.,  0.,  0., -1.])
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    G = six_point_coefficients(b, d, h)
    xc, yc = hallert_xy(list(CONTROL_POINTS), b, d, convention).T
    Ch = element_coefficients(xc, yc, b, h, convention=convention)["h"]  # rows 11, 51, 33
    # slopes of the plane through three values q11, q51, q33 (11 at y = -d in the course frame)
    sx = np.array([-0.5, -0.5, 1.0]) / b
    sy = row_sign(convention) * np.array([1.0, -1.0, 0.0]) / (2 * d)
    # the real (right-handed) error of the right projector is _PHYSICAL * (G @ ey);
    # its elevation effect is -Ch @ (G @ ey) (Ch are corrections)
    slope_x = -(sx @ Ch) @ G
    slope_y = -(sy @ Ch) @ G
    own = _PHYSICAL[convention][:, None] * G
    Fy = {
        "phi1": slope_x,                 # levelling turns about y by +s_x
        "phi2": slope_x + own[3],
        "omega1": -slope_y,              # levelling turns about x by -s_y
        "omega2": -slope_y + own[4],
    }
    ex = h / b
    Fx = {"phi1": ex * sx, "phi2": ex * sx, "omega1": -ex * sy, "omega2": -ex * sy}
    return Fy, Fx


def tilt_standard_errors(b, d, h, mu, mu_x=None):
    """Standard errors of the final phi and omega of both pictures (radians), by propagation.

    Uses :func:`tilt_error_matrices`; ``mu_x`` as in :func:`standard_error_h`.

    Returns
    -------
    dict
        ``"phi1", "phi2", "omega1", "omega2"`` in radians.

    Examples
    --------
    >>> M = tilt_standard_errors(100, 100, 150, 0.01)
    >>> {k: round(v * 1e4, 4) for k, v in M.items()}
    {'phi1': 2.1213, 'phi2': 2.1213, 'omega1': 2.0767, 'omega2': 1.6202}
    """
    mu, mu_x = _mu(mu, mu_x)
    Fy, Fx = tilt_error_matrices(b, d, h)
    return {k: float(np.sqrt(mu**2 * Fy[k] @ Fy[k] + mu_x**2 * Fx[k] @ Fx[k])) for k in Fy}


def tilt_standard_errors_printed(b, d, h, mu):
    """Hallert's printed ``M_phi1 = M_phi2``, ``M_omega1``, ``M_omega2`` (appendix, radians).

    The transcript reads "M_phi2 = M_phi2"; propagation (:func:`tilt_standard_errors`)
    shows that the two pictures have the same phi error, so the line means
    ``M_phi1 = M_phi2 = mu h/b sqrt(3/(2b²) + 1/(2d²))``;
    ``M_omega1 = mu h sqrt(2/(3b⁴) + 3/(4d⁴) + 1/(2b²d²))`` (left picture, it
    carries the omega error of the orientation),
    ``M_omega2 = mu h/b sqrt(2/(3b²) + 1/(2d²))``.

    Examples
    --------
    >>> M = tilt_standard_errors_printed(100, 100, 150, 0.01)
    >>> {k: round(v * 1e4, 4) for k, v in M.items()}
    {'phi1': 2.1213, 'phi2': 2.1213, 'omega1': 2.0767, 'omega2': 1.6202}
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    mu, _ = _mu(mu, None)
    phi = mu * h / b * math.sqrt(3 / (2 * b**2) + 1 / (2 * d**2))
    return {
        "phi1": phi,
        "phi2": phi,
        "omega1": mu * h * math.sqrt(2 / (3 * b**4) + 3 / (4 * d**4) + 1 / (2 * b**2 * d**2)),
        "omega2": mu * h / b * math.sqrt(2 / (3 * b**2) + 1 / (2 * d**2)),
    }


# ------------------------------------------------------------ worked figures
def wide_angle_geometry(f=150.0, format=230.0, overlap=0.6, d=None):
    """Model dimensions (at photo scale) of a vertical pair: ``b, d, h`` in mm.

    ``h = f``, ``b = (1 - overlap) * format``; ``d`` defaults to ``b`` (the
    orientation points as far from the base line as the base is long, the
    square layout of Hallert's camera A example).

    Examples
    --------
    >>> [round(v, 1) for v in wide_angle_geometry()]
    [92.0, 92.0, 150.0]
    >>> [round(v, 1) for v in wide_angle_geometry(f=115, format=180)]
    [72.0, 72.0, 115.0]
    """
    f, fmt = positive_lengths(f=f, format=format)
    if not 0 < float(overlap) < 1:
        raise ValueError(f"overlap is a fraction between 0 and 1 (0.6 for 60 %); got {overlap!r}.")
    b = (1 - float(overlap)) * fmt
    d = b if d is None else positive_lengths(d=d)[0]
    return b, d, f


def worked_figures(b, d, h, *, mu=0.01, f=150.0, H=3000.0):
    """Hallert's worked accuracy figures (appendix) for a model ``b, d, h``.

    Returns
    -------
    dict
        ``"Mh_over_mu"`` (mean square elevation error in units of mu, printed 2.1
        for "wide angle, 60 %"), ``"Mh_photo"`` (mm at photo scale for ``mu``),
        ``"Mh_ground"`` (m on the ground for flying height ``H`` m and principal
        distance ``f`` mm, printed 0.42 m), ``"H_over_Mh"`` (printed 7000),
        ``"phi_arcmin"``, ``"omega1_arcmin"``, ``"omega2_arcmin"`` (printed
        "around 1'").

    Examples
    --------
    >>> w = worked_figures(100, 100, 150)
    >>> round(w["Mh_over_mu"], 3), round(w["Mh_ground"], 3)
    (2.003, 0.401)
    """
    k = mean_square_h_printed(b, d, h, 1.0)
    Mh_photo = k * mu
    Mh_ground = Mh_photo * 1e-3 * H / (f * 1e-3)
    M = tilt_standard_errors_printed(b, d, h, mu)
    arcmin = 180 * 60 / math.pi
    return {
        "Mh_over_mu": k, "Mh_photo": Mh_photo, "Mh_ground": Mh_ground, "H_over_Mh": H / Mh_ground,
        "phi_arcmin": M["phi1"] * arcmin, "omega1_arcmin": M["omega1"] * arcmin,
        "omega2_arcmin": M["omega2"] * arcmin,
    }


# ------------------------------------------------------------ simulated model
@dataclass(frozen=True)
class ModelCorrection:
    """A simulated model, its orientation from noisy y-parallaxes and its correction.

    Attributes
    ----------
    b, d, h : float
    truth : ndarray (5,)
        Element errors put into the model (Hallert's sign).
    estimate : ndarray (5,)
        Elements from the six y-parallaxes, Hallert (1)–(5).
    parallaxes : dict
        The noisy y-parallaxes of the six points (mm).
    ground : ndarray (m, 3)
        True points.
    model : ndarray (m, 3)
        Points of the mis-oriented model (:func:`exact_model`).
    corrected : ndarray (m, 3)
        ``model`` plus the corrections (11), (13), (14) from ``estimate``.
    """

    b: float
    d: float
    h: float
    truth: np.ndarray
    estimate: np.ndarray
    parallaxes: dict
    ground: np.ndarray = field(repr=False)
    model: np.ndarray = field(repr=False)
    corrected: np.ndarray = field(repr=False)

    @property
    def deformation(self) -> np.ndarray:
        """``model - ground`` (m, 3), mm."""
        return self.model - self.ground

    @property
    def residual(self) -> np.ndarray:
        """``corrected - ground`` (m, 3), mm."""
        return self.corrected - self.ground

    def max_abs(self, which="deformation") -> np.ndarray:
        """Largest absolute x, y, z of ``"deformation"`` or ``"residual"`` (mm)."""
        return np.abs(getattr(self, which)).max(axis=0)


def simulate_model(b, d, h, elements, *, mu=0.0, seed=0, n=9, convention=CONVENTION, correct_with=None):
    """A model with a known deformation, oriented from noisy parallaxes and corrected.

    1. The exact model (:func:`exact_model`) of an ``n × n`` grid over the neat
       model for the element errors ``elements``;
    2. its y-parallaxes in the six points plus normal noise ``mu`` (seeded);
    3. the elements from Hallert (1)–(5);
    4. the corrections (11), (13), (14) at every model point, added.

    Parameters
    ----------
    b, d, h : float
        mm.
    elements : array_like (5,) or dict
        True element errors (Hallert's sign, mm and radians).
    mu : float
        Standard error of the y-parallax measurements (mm).
    seed : int
        Seed of ``np.random.default_rng``.
    n : int
        Grid points per side (>= 2).
    convention : {"hallert", "mirrored"}
        Frame of the model (default: the course frame, row 1 at ``y = -d``).
    correct_with : {"hallert", "mirrored"}, optional
        Frame of the correction formulas, default ``convention``; the other one
        shows what happens when the two conventions are mixed.

    Returns
    -------
    ModelCorrection

    Examples
    --------
    >>> r = simulate_model(100, 100, 150, [0.5, 0.3, 4e-3, -3e-3, 2e-3], mu=0.002, seed=1)
    >>> bool(r.max_abs("residual").max() < 0.05 * r.max_abs("deformation").max())
    True
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    t = _elements(elements)
    if int(n) < 2:
        raise ValueError(f"n is the number of grid points per side and must be at least 2; got {n!r}.")
    mu, _ = _mu(mu, None)
    X, Y = np.meshgrid(np.linspace(0, b, int(n)), np.linspace(-d, d, int(n)))
    ground = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    m = exact_model(ground[:, 0], ground[:, 1], b, h, t, convention=convention)
    model = np.column_stack([m.x, m.y, m.z])
    xy6 = hallert_xy(list(POINTS6), b, d, convention)
    p6 = exact_model(xy6[:, 0], xy6[:, 1], b, h, t, convention=convention).p
    p6 = p6 + np.random.default_rng(seed_arg(seed)).normal(0.0, mu, 6) if mu > 0 else p6
    parallaxes = dict(zip(POINTS6, p6.tolist(), strict=True))
    est = six_point_solution(parallaxes, b, d, h).x
    correct_with = convention if correct_with is None else check_convention(correct_with)
    C = element_coefficients(m.x, m.y, b, h, convention=correct_with)
    corr = np.column_stack([C["x"] @ est, C["y"] @ est, C["h"] @ est])
    return ModelCorrection(b=b, d=d, h=h, truth=t, estimate=est, parallaxes=parallaxes,
                           ground=ground, model=model, corrected=model + corr)
