"""The tolerance system of programs PHOTO and MODEL, Molnár 2.2.3.2.

* ``delta = 3t`` for the scaled residuals (2.13) of relative orientation
  (:func:`tolerance_relative_orientation`);
* ``mu_XY`` (2.18) and ``mu_Z`` (2.19), the final tolerances of model-coordinate
  discrepancies in pass points (:func:`mu_xy`, :func:`mu_z`).

``t`` is the standard accuracy of measuring y-parallaxes (mm, photo scale).
"""
from __future__ import annotations

import numpy as np

from numphot._validate import positive, real_array

__all__ = ["tolerance_relative_orientation", "mu_xy", "mu_z"]


def tolerance_relative_orientation(t):
    """Tolerance ``delta = 3t`` for ``|v_bar|`` (2.13) in relative orientation, Molnár 2.2.3.2 c.

    Parameters
    ----------
    t : float
        Standard accuracy of measuring y-parallaxes (mm); in practice 0.010-0.015.

    Returns
    -------
    float (mm)

    Examples
    --------
    >>> round(tolerance_relative_orientation(0.010), 3)
    0.03
    """
    return 3.0 * positive(t, "t")


def mu_xy(t, M):
    """Final tolerance for Y model-coordinate discrepancies in pass points, Molnár 2.2.3.2 (2.18).

    ``mu_XY = 3 t (1 + (M - 3000) / 15000)`` in the scale of the photograph,
    where ``M`` is the photo-scale denominator; ``M < 3000`` is taken as 3000.

    Parameters
    ----------
    t : float
        Standard accuracy of y-parallax measurement (mm).
    M : float or array_like
        Photo-scale denominator (e.g. 10000 for 1:10 000).

    Returns
    -------
    float or ndarray (mm, photo scale)

    Examples
    --------
    >>> round(mu_xy(0.01, 18000), 4), round(mu_xy(0.01, 1000), 4)
    (0.06, 0.03)
    """
    t = positive(t, "t")
    M = real_array(M, "M", "photo-scale denominator")
    if not np.all(np.isfinite(M)) or np.any(M <= 0):
        raise ValueError(f"the photo-scale denominator M must be positive and finite; got {M!r}.")
    out = 3.0 * t * (1.0 + (np.maximum(M, 3000.0) - 3000.0) / 15000.0)
    return float(out) if out.ndim == 0 else out


def mu_z(t, c, p):
    """Final tolerance for Z model-coordinate discrepancies, Molnár 2.2.3.2 (2.19): ``5 (c/p) t``.

    Parameters
    ----------
    t : float
        Standard accuracy of y-parallax measurement (mm).
    c : float
        Principal distance (mm).
    p : float
        Typical horizontal parallax, i.e. the photo base (mm).

    Returns
    -------
    float (mm, photo scale)

    Examples
    --------
    >>> round(mu_z(0.01, 152.0, 90.0), 4)
    0.0844
    """
    return 5.0 * positive(c, "c") / positive(p, "p") * positive(t, "t")
