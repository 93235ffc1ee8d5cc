"""Systematic image errors: film deformation, radial distortion, refraction (Molnár App. I).

Before a relative orientation the comparator readings are turned into image
coordinates that are free of the known systematic errors.  This module holds
the three corrections of Molnár's Appendix I and their inverses (the inverses
put the errors *into* ideal coordinates, which is what a simulation needs).

Sign convention (the same for every correction of this module)
----------------------------------------------------------------
Every ``*_correction`` function returns the amount that is **added** to the
measured coordinates::

    corrected = measured + correction

The ``correct_*`` functions do exactly that, and the ``add_*`` functions are
their inverses: ``correct_x(add_x(xy)) == xy`` to 1e-12 mm.

Units: image coordinates in mm, reduced to the principal point for the
distortion and the refraction; angles in radians; flying height and terrain
height in km (the refraction formula (I.6) is written for km).

Contents
--------
- :func:`affine_fiducial_transformation` -- side fiducials, linear affine
  transformation (least squares when redundant).
- :func:`hyperbolic_fiducial_transformation` -- four corner fiducials, the
  hyperbolic ("bilinear") affine transformation (I.1), applied in the two stages
  of (I.2); statistics (I.3), (I.4); its torsion part alone
  (:meth:`HyperbolicTransformation.torsion_part`).
- :func:`film_deformation_grid` -- the deformation on a grid (for pictures).
- :func:`strip_deformation_statistics` -- systematic, standard and maximal
  random part of a deformation figure over the photographs of a strip.
- :func:`radial_distortion_correction` (I.5), :func:`correct_radial_distortion`,
  :func:`add_radial_distortion`.
- :func:`refraction_constant`, :func:`refraction_correction` (I.6),
  :func:`correct_refraction`, :func:`add_refraction`.

What distortion does to a relative orientation (Hallert 4) is in
:mod:`numphot.distortion_effects`; the pictures in :mod:`numphot.plots.systematic`.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from numphot._validate import MAGNITUDE_MAX, count, finite, positive_lengths, real_array, real_number, seed_arg
from numphot.adjust import NothingCheckedWarning, adjust

__all__ = [
    "AffineTransformation",
    "HyperbolicTransformation",
    "affine_fiducial_transformation",
    "hyperbolic_fiducial_transformation",
    "film_deformation_grid",
    "strip_deformation_statistics",
    "strip_film_statistics",
    "radial_distortion_correction",
    "correct_radial_distortion",
    "add_radial_distortion",
    "refraction_constant",
    "refraction_correction",
    "correct_refraction",
    "add_refraction",
    "random_film_deformation",
    "image_error_hook",
    "correct_image_coordinates",
]


# ---------------------------------------------------------------- helpers
def _points(value, name, min_rows=1):
    """Return ``value`` as a finite float array of shape (n, 2)."""
    arr = real_array(value, name, "array of image coordinates (mm) of shape (n, 2)")
    if arr.ndim == 1 and arr.shape == (2,):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{name} must have shape (n, 2) (one x, y row per point, mm); got shape {arr.shape}.")
    if arr.shape[0] < min_rows:
        raise ValueError(f"{name}: need at least {min_rows} points; got {arr.shape[0]}.")
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise ValueError(
            f"{name} has a non-finite value (NaN or inf) in row {i} ({'xy'[j]}). "
            "Measure that point again or leave it out."
        )
    if arr.size and np.abs(arr).max() > MAGNITUDE_MAX:
        raise ValueError(f"{name} has a coordinate above {MAGNITUDE_MAX:g} mm; give image coordinates in mm.")
    return arr


def _pair(measured, calibrated, min_rows, what):
    m = _points(measured, "measured fiducials (measured)", min_rows)
    k = _points(calibrated, "calibrated fiducials (calibrated)", min_rows)
    if m.shape != k.shape:
        raise ValueError(
            f"measured and calibrated fiducials must match row by row; got {m.shape[0]} measured and "
            f"{k.shape[0]} calibrated. Give the same fiducials in the same order."
        )
    if m.shape[0] < min_rows:
        raise ValueError(f"the {what} needs at least {min_rows} fiducials; got {m.shape[0]}.")
    for arr, name in ((m, "measured"), (k, "calibrated")):
        if np.ptp(arr, axis=0).max() < 1e-6:
            raise ValueError(f"the {name} fiducials coincide (they span less than 1e-6 mm); give their "
                             "coordinates in mm.")
    return m, k


def _fit(A, L, names):
    """Least squares of both coordinates with the same design matrix (two adjustments)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NothingCheckedWarning)
        fx = adjust(A, L[:, 0], names=[f"{n}(x)" for n in names])
        fy = adjust(A, L[:, 1], names=[f"{n}(y)" for n in names])
    return fx, fy


def _linear_statistics(M):
    """Scales, affinity, non-orthogonality and rotation of a 2x2 linear map ``M``."""
    scale_x = float(np.hypot(M[0, 0], M[1, 0]))  # image of a unit step in measured x
    scale_y = float(np.hypot(M[0, 1], M[1, 1]))
    cos_gamma = float(M[:, 0] @ M[:, 1]) / (scale_x * scale_y)
    non_orth = float(np.pi / 2 - np.arccos(np.clip(cos_gamma, -1.0, 1.0)))
    rotation = float(np.arctan2(M[1, 0], M[0, 0]))
    return scale_x, scale_y, non_orth, rotation


def _affine_deformation(M, S):
    """Molnár (I.3): ``(sqrt((a11²+a12²)/(a21²+a22²)) - 1) S`` in mm."""
    return float((np.sqrt((M[0, 0] ** 2 + M[0, 1] ** 2) / (M[1, 0] ** 2 + M[1, 1] ** 2)) - 1.0) * S)


# ------------------------------------------------------- affine (side fiducials)
@dataclass(frozen=True)
class AffineTransformation:
    """Linear affine fiducial transformation ``X = t + M x`` (measured -> corrected).

    Attributes
    ----------
    M : ndarray (2, 2)
        Linear part ``[[a11, a12], [a21, a22]]``.
    t : ndarray (2,)
        Shift in mm.
    residuals : ndarray (n, 2)
        ``v`` on the fiducials (transformed minus calibrated, mm); zeros when r = 0.
    r : int
        Redundancy per coordinate (``n - 3``).
    sigma0 : float
        Standard error of a fiducial coordinate in mm from both coordinates
        (NaN when r = 0).
    """

    M: np.ndarray
    t: np.ndarray
    residuals: np.ndarray
    r: int
    sigma0: float

    def apply(self, xy):
        """Corrected coordinates of measured points ``xy`` (n, 2), mm."""
        xy = _points(xy, "xy")
        return xy @ self.M.T + self.t

    def inverse(self, XY):
        """Measured coordinates that the transformation maps onto ``XY`` (for simulation)."""
        XY = _points(XY, "XY")
        return np.linalg.solve(self.M, (XY - self.t).T).T

    def statistics(self, S=230.0):
        """Deformation figures: see :func:`hyperbolic_fiducial_transformation` (no torsion here)."""
        sx, sy, no, rot = _linear_statistics(self.M)
        return {
            "scale_x": sx,
            "scale_y": sy,
            "affinity": sx / sy - 1.0,
            "non_orthogonality": no,
            "rotation": rot,
            "affine_deformation": _affine_deformation(self.M, S),
            "sigma0": self.sigma0,
        }


def affine_fiducial_transformation(measured, calibrated) -> AffineTransformation:
    """Affine transformation from side (or any >= 3) fiducials, Molnár App. I.1.

    ``X = a13 + a11 x + a12 y``, ``Y = a23 + a21 x + a22 y`` maps measured
    comparator coordinates onto calibrated (laboratory) fiducial coordinates.
    Three fiducials determine it; with four side fiducials there are 2 redundant
    observations per coordinate and the fit is by least squares
    (:func:`numphot.adjust.adjust`) with residuals on the fiducials.

    Parameters
    ----------
    measured, calibrated : array_like, shape (n, 2), n >= 3
        Fiducial coordinates in mm, the same fiducials in the same order.

    Returns
    -------
    AffineTransformation

    Raises
    ------
    ValueError
        Wrong shapes, fewer than 3 fiducials, NaN/inf, or collinear fiducials.

    Examples
    --------
    >>> cal = [[-110.0, 0.0], [0.0, -110.0], [110.0, 0.0], [0.0, 110.0]]
    >>> meas = [[-109.9, 0.0], [0.0, -109.8], [109.9, 0.0], [0.0, 109.8]]
    >>> T = affine_fiducial_transformation(meas, cal)
    >>> T.M.round(5)
    array([[1.00091, 0.     ],
           [0.     , 1.00182]])
    >>> T.r
    1
    """
    m, k = _pair(measured, calibrated, 3, "affine transformation")
    centred = m - m.mean(axis=0)
    s = np.linalg.svd(centred, compute_uv=False)
    if s[1] <= 1e-9 * max(s[0], 1e-300):
        raise ValueError(
            "the fiducials are collinear (or coincide): an affine transformation cannot be determined "
            "from points on one line. Check the fiducial readings and their order."
        )
    A = np.column_stack([m, np.ones(len(m))])
    fx, fy = _fit(A, k, ["a11", "a12", "shift"])
    M = np.array([[fx.x[0], fx.x[1]], [fy.x[0], fy.x[1]]])
    t = np.array([fx.x[2], fy.x[2]])
    residuals = np.column_stack([fx.v, fy.v])
    r = fx.r
    sigma0 = float(np.sqrt((fx.vTPv + fy.vTPv) / (2 * r))) if r > 0 else float("nan")
    return AffineTransformation(M=M, t=t, residuals=residuals, r=r, sigma0=sigma0)


# ----------------------------------------------- hyperbolic (corner fiducials)
@dataclass(frozen=True)
class HyperbolicTransformation:
    """Hyperbolic affine transformation (I.1) of Molnár App. I, measured -> corrected.

    ``[[a11 a12 a13], [a21 a22 a23]] (x - x1, y - y1, (x - x1)(y - y1)) = (X - X1, Y - Y1)``

    Attributes
    ----------
    a : ndarray (2, 3)
        ``[[a11, a12, a13], [a21, a22, a23]]``; a13, a23 in 1/mm.
    x1 : ndarray (2,)
        Measured coordinates of fiducial 1 (mm).
    X1 : ndarray (2,)
        Calibrated coordinates of fiducial 1 (mm).
    residuals : ndarray (n, 2)
        Residuals on the fiducials when more than 4 are given (zeros for 4).
    r : int
        Redundancy per coordinate (``n - 4``).
    sigma0 : float
        Standard error of a fiducial coordinate (NaN for r = 0).
    """

    a: np.ndarray
    x1: np.ndarray
    X1: np.ndarray
    residuals: np.ndarray
    r: int
    sigma0: float

    @property
    def M(self):
        """Linear part ``[[a11, a12], [a21, a22]]``."""
        return self.a[:, :2]

    def apply(self, xy, two_stage=True):
        """Corrected coordinates of measured points ``xy`` (n, 2), mm.

        ``two_stage=True`` follows Molnár (I.2): the linear part gives the
        approximate values ``X0, Y0``; the hyperbolic ("torsion") corrections
        ``dXt = a13 (X0 - X1)(Y0 - Y1)``, ``dYt = a23 (X0 - X1)(Y0 - Y1)`` are then
        added.  ``two_stage=False`` evaluates (I.1) directly with the measured
        product ``(x - x1)(y - y1)``.  The two differ by
        ``a13 [(X0-X1)(Y0-Y1) - (x-x1)(y-y1)]``: micrometres times the film
        deformation, i.e. far below a micrometre for real films.
        """
        xy = _points(xy, "xy")
        d = xy - self.x1
        if two_stage:
            X0 = d @ self.M.T  # relative to X1
            prod = X0[:, 0] * X0[:, 1]
            return self.X1 + X0 + prod[:, None] * self.a[:, 2]
        prod = d[:, 0] * d[:, 1]
        return self.X1 + d @ self.M.T + prod[:, None] * self.a[:, 2]

    def torsion(self, xy, two_stage=True):
        """The hyperbolic corrections ``(dXt, dYt)`` of (I.2) at measured points, mm."""
        xy = _points(xy, "xy")
        d = xy - self.x1
        if two_stage:
            X0 = d @ self.M.T
            prod = X0[:, 0] * X0[:, 1]
        else:
            prod = d[:, 0] * d[:, 1]
        return prod[:, None] * self.a[:, 2]

    def inverse(self, XY, two_stage=True, tol=1e-12, max_iter=50):
        """Measured coordinates that :meth:`apply` maps onto ``XY`` (Newton iteration; for simulation)."""
        XY = _points(XY, "XY")
        Minv = np.linalg.inv(self.M)
        xy = self.x1 + (XY - self.X1) @ Minv.T  # linear start
        for _ in range(max_iter):
            F = self.apply(xy, two_stage=two_stage) - XY
            # Jacobian of apply w.r.t. measured xy, per point (2x2)
            d = xy - self.x1
            if two_stage:
                X0 = d @ self.M.T
                dprod = X0[:, 1:2] * self.M[0] + X0[:, 0:1] * self.M[1]  # d(X0*Y0)/d(xy)
            else:
                dprod = np.column_stack([d[:, 1], d[:, 0]])
            J = self.M[None, :, :] + self.a[None, :, 2, None] * dprod[:, None, :]
            step = np.linalg.solve(J, F[..., None])[..., 0]
            xy = xy - step
            if np.max(np.abs(step)) < tol:
                return xy
        raise ValueError(
            "inverting the hyperbolic transformation did not converge; the torsion coefficients "
            f"a13={self.a[0, 2]:.3g}, a23={self.a[1, 2]:.3g} 1/mm are far too large for a film deformation."
        )

    def torsion_part(self):
        """The torsion part of the transformation alone: (I.1) with ``a13, a23`` and an identity linear part.

        ``[[1, 0, a13], [0, 1, a23]]`` about the calibrated fiducial 1 (``x1 = X1``):
        no scale, shear or rotation, only the hyperbolic corrections
        ``dX = a13 (x - X1)(y - Y1)``, ``dY = a23 (x - X1)(y - Y1)`` of (I.2) (mm;
        added to the measured coordinates, the sign convention of this module).
        Its torsion figures ``torsion_x, torsion_y`` of (I.4) are those of the
        whole transformation.

        Returns
        -------
        HyperbolicTransformation
            Residuals, redundancy and ``sigma0`` are those of ``self`` (the fit they describe).

        Examples
        --------
        >>> T = random_film_deformation(3, torsion_sd=3e-7)
        >>> P = T.torsion_part()
        >>> P.M.tolist(), bool(np.all(P.a[:, 2] == T.a[:, 2]))
        ([[1.0, 0.0], [0.0, 1.0]], True)
        >>> P.statistics()["torsion_x"] == T.statistics()["torsion_x"]
        True
        """
        a = np.array([[1.0, 0.0, self.a[0, 2]], [0.0, 1.0, self.a[1, 2]]])
        return HyperbolicTransformation(a=a, x1=self.X1, X1=self.X1, residuals=self.residuals, r=self.r,
                                        sigma0=self.sigma0)

    def statistics(self, S=230.0):
        """Deformation figures of the photograph (Molnár I.3, I.4 and the linear part).

        Parameters
        ----------
        S : float
            Side length of the photograph in mm (23 cm format: 230).

        Returns
        -------
        dict
            ``scale_x, scale_y`` (factor applied to measured distances in x, y),
            ``affinity`` (scale_x/scale_y - 1), ``non_orthogonality`` (radians: 90°
            minus the angle between the corrected images of the measured x and y
            axes; positive when they enclose less than 90°), ``rotation`` (radians), ``affine_deformation`` (I.3, mm),
            ``torsion_x = a13 S²``, ``torsion_y = a23 S²`` (I.4, mm) and ``sigma0``.
        """
        sx, sy, no, rot = _linear_statistics(self.M)
        return {
            "scale_x": sx,
            "scale_y": sy,
            "affinity": sx / sy - 1.0,
            "non_orthogonality": no,
            "rotation": rot,
            "affine_deformation": _affine_deformation(self.M, S),
            "torsion_x": float(self.a[0, 2] * S**2),
            "torsion_y": float(self.a[1, 2] * S**2),
            "sigma0": self.sigma0,
        }


def hyperbolic_fiducial_transformation(measured, calibrated) -> HyperbolicTransformation:
    """Hyperbolic affine transformation from corner fiducials, Molnár (I.1).

    Row 0 is fiducial 1, the origin of (I.1): it is mapped exactly onto its
    calibrated position.  (I.1) written for fiducials 2-4, separately in x and
    y, gives two systems of three linear equations for ``a11 a12 a13`` and
    ``a21 a22 a23``.  With more than four fiducials (corner plus side) the
    same equations are solved by least squares and residuals are returned.
    Along every line ``x = const`` or ``y = const`` the transformation is
    linear: it interpolates the film deformation linearly between fiducials.

    Parameters
    ----------
    measured, calibrated : array_like, shape (n, 2), n >= 4
        Fiducial coordinates in mm; row 0 is fiducial 1.

    Returns
    -------
    HyperbolicTransformation

    Raises
    ------
    ValueError
        Wrong shape, fewer than 4 fiducials, NaN/inf, or a layout that does
        not determine the six coefficients (e.g. collinear fiducials).

    Examples
    --------
    >>> cal = [[-106.0, -106.0], [106.0, -106.0], [106.0, 106.0], [-106.0, 106.0]]
    >>> meas = [[-105.95, -105.9], [105.95, -105.9], [105.96, 105.9], [-105.95, 105.9]]
    >>> T = hyperbolic_fiducial_transformation(meas, cal)
    >>> bool(np.allclose(T.apply(meas), cal, atol=1e-12))
    True
    >>> round(T.statistics(S=230)["torsion_x"] * 1000, 1)  # micrometres
    -11.8
    """
    m, k = _pair(measured, calibrated, 4, "hyperbolic transformation")
    d = m[1:] - m[0]
    D = k[1:] - k[0]
    A = np.column_stack([d[:, 0], d[:, 1], d[:, 0] * d[:, 1]])
    col = np.linalg.norm(A, axis=0)
    if np.any(col == 0):
        raise ValueError(
            "the fiducials do not determine the hyperbolic transformation: all of them lie on one "
            "line through fiducial 1. Use four corner fiducials (fiducial 1 first)."
        )
    s = np.linalg.svd(A / col, compute_uv=False)
    if s[-1] <= 1e-8 * s[0]:
        raise ValueError(
            "the fiducials do not determine the hyperbolic transformation (I.1): they are collinear or "
            "three of them lie on a line through fiducial 1. Use four corner fiducials (fiducial 1 first)."
        )
    fx, fy = _fit(A, D, ["a11", "a12", "a13"])
    a = np.vstack([fx.x, fy.x])
    r = fx.r
    residuals = np.vstack([[0.0, 0.0], np.column_stack([fx.v, fy.v])])
    sigma0 = float(np.sqrt((fx.vTPv + fy.vTPv) / (2 * r))) if r > 0 else float("nan")
    return HyperbolicTransformation(a=a, x1=m[0].copy(), X1=k[0].copy(), residuals=residuals, r=r, sigma0=sigma0)


def film_deformation_grid(transformation, half_size=110.0, n=9):
    """The film deformation on a square grid: true positions and the displacement measured minus true.

    The grid has ``n x n`` points over ``-half_size <= x, y <= half_size`` (mm,
    image coordinates about the centre of the photograph).  The displacement of
    a point is where the deformed film shows it minus where it is,
    ``transformation.inverse(X) - X`` (mm): the opposite of the correction
    that ``transformation`` adds.

    Parameters
    ----------
    transformation : HyperbolicTransformation or AffineTransformation
        Measured -> corrected (e.g. from a fiducial fit or :func:`random_film_deformation`).
    half_size : float
        Half the side of the grid (mm, > 0).
    n : int
        Grid points per side (>= 2).

    Returns
    -------
    X : ndarray (n*n, 2)
        Grid positions (mm), x varying fastest.
    displacement : ndarray (n*n, 2)
        mm.

    Examples
    --------
    >>> X, dX = film_deformation_grid(random_film_deformation(3, scale_sd=3e-5, shear_sd=2e-5), n=3)
    >>> X.shape, bool(np.abs(dX).max() < 0.05)       # hundredths of a millimetre
    ((9, 2), True)
    """
    if not hasattr(transformation, "inverse"):
        raise TypeError(f"transformation must be a fiducial transformation with an inverse(); got {type(transformation).__name__}.")
    (half_size,) = positive_lengths(half_size=half_size)
    n = count(n, "n", minimum=2, maximum=10_000)
    g = np.linspace(-half_size, half_size, n)
    X = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    return X, transformation.inverse(X) - X


def strip_deformation_statistics(values, photos=None):
    """Systematic, standard and maximal random part of one deformation figure over a strip.

    Program PHOTO reports, for each figure (torsion in x, torsion in y, affine
    deformation), the mean over the photographs of a strip ("systematic"),
    the standard deviation about it ("standard") and the largest deviation
    from the mean with the photograph it occurs on ("maximal random"), see the
    REPORT of Molnár App. II.

    Parameters
    ----------
    values : array_like, shape (n,), n >= 2
        The figure for each photograph (mm).
    photos : sequence, optional
        Photograph names (default 0, 1, ...).

    Returns
    -------
    dict
        ``systematic``, ``standard``, ``maximal_random`` (signed) and ``photo``.

    Examples
    --------
    >>> strip_deformation_statistics([0.004, 0.006, -0.004, 0.014], photos=[61, 62, 63, 64])
    {'systematic': 0.005, 'standard': 0.0073937, 'maximal_random': -0.009, 'photo': 63}
    """
    v = finite("values", values, "a deformation figure is NaN or inf; repeat that fiducial transformation")
    if v.ndim != 1 or v.size < 2:
        raise ValueError(f"values needs one value per photograph for at least 2 photographs; got shape {v.shape}.")
    if photos is not None and (isinstance(photos, (str, bytes, bool, np.bool_)) or np.ndim(photos) != 1):
        raise TypeError(f"photos must be a sequence of photograph names, one per value; got {photos!r}.")
    photos = list(range(v.size)) if photos is None else list(photos)
    if len(photos) != v.size:
        raise ValueError(f"got {v.size} values but {len(photos)} photograph names in photos.")
    mean = float(v.mean())
    dev = v - mean
    i = int(np.argmax(np.abs(dev)))
    return {
        "systematic": round(mean, 7),
        "standard": round(float(v.std(ddof=1)), 7),
        "maximal_random": round(float(dev[i]), 7),
        "photo": photos[i],
    }


def strip_film_statistics(measured_fiducials, calibrated, S=230.0):
    """Fiducial transformations of all photographs of a strip and their statistics (App. I, II).

    Every photograph gets its hyperbolic transformation (I.1); torsion in x and y
    (I.4) and the affine deformation (I.3) are then summarised over the strip by
    :func:`strip_deformation_statistics`, as program PHOTO reports them.

    Parameters
    ----------
    measured_fiducials : mapping photo -> array (n, 2)
        Measured fiducials of each photograph (fiducial 1 first), mm.
    calibrated : array_like (n, 2)
        Calibrated fiducial coordinates (mm).
    S : float
        Side length of the photograph (mm).

    Returns
    -------
    dict
        ``"transformations"`` (photo -> HyperbolicTransformation) and, for
        ``"torsion_x"``, ``"torsion_y"``, ``"affine_deformation"``, the dict of
        :func:`strip_deformation_statistics` (mm).

    Raises
    ------
    ValueError
        Fewer than 2 photographs, or a photograph whose fiducials are unusable
        (the message names it).

    Examples
    --------
    >>> from numphot.simulate import FIDUCIALS
    >>> films = {ph: random_film_deformation(ph, torsion_mean=(1e-7, 0.0)) for ph in (1, 2, 3)}
    >>> meas = {ph: T.inverse(FIDUCIALS, two_stage=False) for ph, T in films.items()}
    >>> st = strip_film_statistics(meas, FIDUCIALS)
    >>> sorted(st), st["torsion_x"]["photo"] in (1, 2, 3)
    (['affine_deformation', 'torsion_x', 'torsion_y', 'transformations'], True)
    """
    if not isinstance(measured_fiducials, dict):
        raise TypeError("measured_fiducials must be a mapping photograph -> measured fiducials (n, 2) in mm; "
                        f"got {type(measured_fiducials).__name__}.")
    photos = list(measured_fiducials)
    if len(photos) < 2:
        raise ValueError(f"strip statistics need at least 2 photographs; got {len(photos)}.")
    trans, figs = {}, {"torsion_x": [], "torsion_y": [], "affine_deformation": []}
    for ph in photos:
        try:
            T = hyperbolic_fiducial_transformation(measured_fiducials[ph], calibrated)
        except ValueError as exc:
            raise ValueError(f"photograph {ph}: {exc}") from None
        trans[ph] = T
        st = T.statistics(S)
        for k in figs:
            figs[k].append(st[k])
    out = {k: strip_deformation_statistics(v, photos) for k, v in figs.items()}
    out["transformations"] = trans
    return out


# ------------------------------------------------------------ radial distortion
def _coeffs(c1, c3, c5, c7, a, b):
    return np.array([real_number(v, k, "distortion coefficient") for k, v in
                     zip(("c1", "c3", "c5", "c7", "a", "b"), (c1, c3, c5, c7, a, b), strict=True)])


def radial_distortion_correction(xy, c1=0.0, c3=0.0, c5=0.0, c7=0.0, a=0.0, b=0.0):
    """Correction for radial distortion, Molnár (I.5); to be ADDED to the measured coordinates.

    With ``r = sqrt(x² + y²)``,

    ``dr = r (c1 + c3 r² + c5 r⁴ + c7 r⁶ + a y + b x)``,  ``r_c = r + dr``,

    and the point moves along its radius, so the correction of the
    coordinates is ``(dx, dy) = (x, y) dr / r``.  The coefficients describe the
    *correction*; the distortion of the lens is ``-dr``.  The ``a y + b x`` term
    (``r (a sin α + b cos α)``, α the direction angle from the x axis) makes the
    radial correction depend on the direction: an asymmetric part.

    Parameters
    ----------
    xy : array_like, shape (n, 2)
        Image coordinates in mm, reduced to the principal point.
    c1 : float
        Dimensionless (a scale change of the image).
    c3, c5, c7 : float
        In mm⁻², mm⁻⁴, mm⁻⁶.
    a, b : float
        In mm⁻¹.

    Returns
    -------
    ndarray, shape (n, 2)
        ``(dx, dy)`` in mm.

    Examples
    --------
    >>> radial_distortion_correction([[100.0, 0.0]], c3=-1e-9).round(6)
    array([[-0.001,  0.   ]])
    """
    xy = _points(xy, "xy")
    c1, c3, c5, c7, a, b = _coeffs(c1, c3, c5, c7, a, b)
    r2 = np.sum(xy**2, axis=1)
    factor = c1 + r2 * (c3 + r2 * (c5 + r2 * c7)) + a * xy[:, 1] + b * xy[:, 0]
    return xy * factor[:, None]


def correct_radial_distortion(xy, **coefficients):
    """Measured coordinates corrected for radial distortion: ``xy + correction`` (I.5).

    Examples
    --------
    >>> correct_radial_distortion([[60.0, 80.0]], c3=-1e-9).round(6)
    array([[59.9994, 79.9992]])
    """
    xy = _points(xy, "xy")
    return xy + radial_distortion_correction(xy, **coefficients)


def add_radial_distortion(XY, tol=1e-12, max_iter=100, **coefficients):
    """Distorted (as-measured) coordinates whose correction (I.5) gives back ``XY``.

    The inverse of :func:`correct_radial_distortion`, found by fixed-point
    iteration ``x <- XY - correction(x)``; used to simulate a lens.

    Raises
    ------
    ValueError
        If the iteration does not converge (distortion unrealistically large).

    Examples
    --------
    >>> xy = add_radial_distortion([[100.0, 0.0]], c3=-1e-9)
    >>> xy.round(6)
    array([[100.001,   0.   ]])
    >>> correct_radial_distortion(xy, c3=-1e-9).round(9)
    array([[100.,   0.]])
    """
    XY = _points(XY, "XY")
    radial_distortion_correction(XY, **coefficients)  # validates the coefficients
    xy = XY.copy()
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(max_iter):
            try:
                new = XY - radial_distortion_correction(xy, **coefficients)
            except ValueError:               # the iterate left the range of image coordinates
                break
            if not np.all(np.isfinite(new)):
                break
            if np.max(np.abs(new - xy)) < tol:
                return new
            xy = new
    raise ValueError(
        "adding the radial distortion did not converge: the correction changes too fast with r "
        f"(|d(correction)/dr| >= 1). Check the units of the coefficients {coefficients} (mm^-2, mm^-4, mm^-6)."
    )


# -------------------------------------------------------- atmospheric refraction
def refraction_constant(H, h=0.0):
    """Refraction constant K of Molnár (I.6) in radians (negative).

    ``K = -(2410 H / (H² - 6 H + 250) - 2410 h / (h² - 6 h + 250) · h / H) · 10⁻⁶``

    with the flying height ``H`` and the terrain height ``h`` in km above sea
    level.  The OCR of (I.6) lost the bracket: the factor 10⁻⁶ and the leading
    minus belong to the whole difference (the second term is the part of the
    refraction that the air below the terrain would cause and that does not
    happen).  K < 0 because refraction displaces image points *outwards*; the
    correction K r (1 + r²/c²) is therefore negative and is added to r.

    Examples
    --------
    >>> round(refraction_constant(3.5, 0.6) * 1e6, 3)  # micro-radians, App. II flight
    -33.959
    """
    H = real_number(H, "flying height H", "height in km")
    h = real_number(h, "terrain height h", "height in km")
    if H <= 0:
        raise ValueError(f"flying height H must be positive (km above sea level); got {H}. Metres? Divide by 1000.")
    if H > 50:
        raise ValueError(f"flying height H = {H} km is outside the validity of (I.6); give H in km, not metres.")
    if h >= H:
        raise ValueError(f"terrain height h = {h} km must lie below the flying height H = {H} km.")
    k = 2410.0 * H / (H * H - 6.0 * H + 250.0) - 2410.0 * h / (h * h - 6.0 * h + 250.0) * h / H
    return -k * 1e-6


def refraction_correction(xy, c, H, h=0.0):
    """Correction for atmospheric refraction, Molnár (I.6); to be ADDED to the coordinates.

    A ray at the angle θ to the camera axis (``tan θ = r / c``) is bent by
    ``dθ = K tan θ``; in the image this moves the point radially by
    ``dr = c d(tan θ) = c (1 + tan² θ) dθ = K r (1 + r²/c²)``.  The printed
    ``r_c = K (1 + r²/c²)`` lost the factor ``r``: without it the right side
    is an angle, not a length.  ``(dx, dy) = (x, y) K (1 + r²/c²)``.

    Parameters
    ----------
    xy : array_like, shape (n, 2)
        Image coordinates in mm reduced to the principal point.
    c : float
        Principal distance in mm.
    H, h : float
        Flying and terrain height in km above sea level.

    Examples
    --------
    >>> refraction_correction([[100.0, 0.0]], c=152.67, H=3.5, h=0.6).round(5)
    array([[-0.00485,  0.     ]])
    """
    xy = _points(xy, "xy")
    (c,) = positive_lengths(**{"the principal distance c": c})
    K = refraction_constant(H, h)
    r2 = np.sum(xy**2, axis=1)
    return xy * (K * (1.0 + r2 / c**2))[:, None]


def correct_refraction(xy, c, H, h=0.0):
    """Coordinates corrected for refraction: ``xy + refraction_correction(xy, c, H, h)``.

    Examples
    --------
    >>> correct_refraction([[100.0, 0.0]], c=152.67, H=3.5).round(5)
    array([[99.995,  0.   ]])
    """
    xy = _points(xy, "xy")
    return xy + refraction_correction(xy, c, H, h)


def add_refraction(XY, c, H, h=0.0, tol=1e-12, max_iter=100):
    """Refracted (as-imaged) coordinates; the inverse of :func:`correct_refraction`.

    Examples
    --------
    >>> xy = add_refraction([[100.0, 0.0]], c=152.67, H=3.5)
    >>> correct_refraction(xy, c=152.67, H=3.5).round(9)
    array([[100.,   0.]])
    """
    XY = _points(XY, "XY")
    xy = XY.copy()
    for _ in range(max_iter):
        new = XY - refraction_correction(xy, c, H, h)
        if not np.all(np.isfinite(new)):
            break
        if np.max(np.abs(new - xy)) < tol:
            return new
        xy = new
    raise ValueError("adding refraction did not converge; check that c is in mm and H, h in km.")


# ------------------------------------------------------------- whole pipeline
def random_film_deformation(seed, *, scale_sd=2e-4, shear_sd=1e-4, torsion_sd=1e-7, torsion_mean=(0.0, 0.0),
                            fiducials=None):
    """A seeded film deformation, given as its correcting hyperbolic transformation.

    The linear part is ``I`` plus normal scale changes (``scale_sd``), a shear and
    a small rotation (``shear_sd``); ``a13, a23`` are normal with ``torsion_sd`` (1/mm;
    1e-7 gives torsions ``a13 S²`` of about 5 µm on a 23 cm photograph).  Fiducial 1
    is ``fiducials[0]`` (default: the corner fiducials of :mod:`numphot.simulate`).

    Returns
    -------
    HyperbolicTransformation
        Maps measured (deformed) coordinates onto true ones; its :meth:`inverse`
        deforms true coordinates.

    Examples
    --------
    >>> T = random_film_deformation(1)
    >>> bool(abs(T.a[0, 0] - 1) < 1e-3), T.r
    (True, 0)
    """
    from numphot.simulate import FIDUCIALS

    fid = FIDUCIALS if fiducials is None else _points(fiducials, "fiducials", 4)
    rng = np.random.default_rng(seed_arg(seed))
    sx, sy = rng.normal(0, scale_sd, 2)
    g1, g2 = rng.normal(0, shear_sd, 2)
    t1, t2 = rng.normal(0, torsion_sd, 2) + np.asarray(torsion_mean, dtype=float)
    a = np.array([[1.0 + sx, g1, t1], [g2, 1.0 + sy, t2]])
    X1 = fid[0].copy()
    # measured fiducial 1 lies where the deformation put it: pick a small shift
    x1 = X1 + rng.normal(0, 0.01, 2)
    return HyperbolicTransformation(a=a, x1=x1, X1=X1, residuals=np.zeros((len(fid), 2)), r=0,
                                    sigma0=float("nan"))


def image_error_hook(film=None, distortion=None, refraction=None):
    """Build an ``image_error(xy, photo) -> dxy`` callable for :mod:`numphot.simulate`.

    The true image coordinates are disturbed in the order in which nature does it:
    refraction in the air, distortion in the lens, deformation of the film; the
    returned ``dxy`` is *measured minus true* (mm).  :func:`correct_image_coordinates`
    undoes the three in the opposite order.

    Parameters
    ----------
    film : HyperbolicTransformation or AffineTransformation or mapping, optional
        The correcting transformation of the film deformation; a mapping
        ``photo -> transformation`` gives every photograph its own film.
    distortion : mapping, optional
        Keyword arguments of :func:`radial_distortion_correction` (``c3=...``).
    refraction : mapping, optional
        ``{"c": ..., "H": ..., "h": ...}`` for :func:`refraction_correction`.

    Examples
    --------
    >>> hook = image_error_hook(distortion={"c3": -1e-9})
    >>> hook(np.array([[100.0, 0.0]]), "left").round(6)
    array([[0.001, 0.   ]])
    """

    def hook(xy, photo):
        xy = _points(xy, "xy")
        out = xy.copy()
        if refraction is not None:
            out = add_refraction(out, **refraction)
        if distortion is not None:
            out = add_radial_distortion(out, **distortion)
        if film is not None:
            T = film[photo] if isinstance(film, dict) else film
            # deform exactly by (I.1), so that four fiducials recover the film exactly
            out = T.inverse(out, two_stage=False) if isinstance(T, HyperbolicTransformation) else T.inverse(out)
        return out - xy

    return hook


def correct_image_coordinates(xy, film=None, distortion=None, refraction=None, two_stage=True):
    """Correct measured image coordinates for film deformation, distortion and refraction.

    Program PHOTO's order (Molnár 1.1.1, App. I): the fiducial transformation first
    (it also brings the coordinates into the calibrated system, principal point at
    the origin), then radial distortion (I.5), then refraction (I.6).  Every
    correction is added (module docstring).

    Parameters
    ----------
    xy : array_like (n, 2)
        Measured coordinates (mm).
    film : transformation, optional
        From :func:`hyperbolic_fiducial_transformation` or :func:`affine_fiducial_transformation`.
    distortion, refraction : mapping, optional
        As in :func:`image_error_hook`.
    two_stage : bool
        Apply a hyperbolic film transformation in the two stages of (I.2) (default)
        or directly by (I.1).

    Examples
    --------
    >>> hook = image_error_hook(distortion={"c3": -1e-9}, refraction={"c": 152.0, "H": 3.0})
    >>> xy = np.array([[80.0, -60.0]])
    >>> measured = xy + hook(xy, 1)
    >>> correct_image_coordinates(measured, distortion={"c3": -1e-9},
    ...                           refraction={"c": 152.0, "H": 3.0}).round(9)
    array([[ 80., -60.]])
    """
    out = _points(xy, "xy")
    if film is not None:
        if not hasattr(film, "apply"):
            raise TypeError(f"film must be a fiducial transformation (with apply()); got {type(film).__name__}.")
        out = film.apply(out, two_stage=two_stage) if isinstance(film, HyperbolicTransformation) else film.apply(out)
    for name, value, correct in (("distortion", distortion, correct_radial_distortion),
                                 ("refraction", refraction, correct_refraction)):
        if value is None:
            continue
        if not isinstance(value, dict):
            raise TypeError(f"{name} must be a mapping of keyword arguments (e.g. {{'c3': -1e-9}}); got {value!r}.")
        try:
            out = correct(out, **value)
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"{name}: {exc}") from None
    return out
