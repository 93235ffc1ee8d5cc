"""Rotation of a photograph and its re-projection onto a horizontal plane (Molnár 1.1, 1.2).

Conventions (used by every function of this module and by the modules built on it,
:mod:`numphot.stereogram`, :mod:`numphot.simulate`):

* Coordinate systems are right-handed. An image point ``(x, y)`` (mm) is the image
  vector ``(x, y, -c)`` from the projection centre; ``c > 0`` is the principal
  distance in mm, so the photograph lies in the plane ``z = -c`` (a positive).
* Angles are in radians. ``omega`` turns about the x axis (primary), ``phi`` about the
  y axis (secondary), ``kappa`` about the z axis (tertiary):
  ``A = R_omega(omega) @ R_phi(phi) @ R_kappa(kappa)``; the entries are those printed
  under Molnár (1.1).
* ``A`` maps the image vector of the tilted photograph into the system parallel to
  the left photograph (the model system): ``X_t = A @ (x, y, -c)`` (1.1). The right
  photograph of a pair is therefore described by the ``omega, phi, kappa`` that make
  it parallel to the left one.
* (1.2) intersects the rotated ray with the plane ``z = -c``:
  ``x_t = -c X_t / Z_t``, ``y_t = -c Y_t / Z_t``. This needs ``Z_t < 0`` (the ray
  points downwards, away from the camera on the photograph side).
"""
from __future__ import annotations

import numpy as np

from numphot._validate import finite, principal_distance, real_array

__all__ = ["rotation_matrix", "angles_from_matrix", "project", "elementary_rotations"]


def elementary_rotations(omega, phi, kappa):
    """The three elementary rotations ``R_omega, R_phi, R_kappa`` of Molnár (1.1).

    Parameters
    ----------
    omega, phi, kappa : float or array_like
        Angles in radians (broadcast against each other).

    Returns
    -------
    R_omega, R_phi, R_kappa : ndarray, shape (..., 3, 3)
        Rotations about the x, y and z axis; ``A = R_omega @ R_phi @ R_kappa``.

    Examples
    --------
    >>> Ro, Rp, Rk = elementary_rotations(0.0, 0.0, np.pi / 2)
    >>> (Rk @ [1.0, 0.0, 0.0]).round(12) + 0.0
    array([0., 1., 0.])
    """
    omega, phi, kappa = np.broadcast_arrays(finite("omega", omega),
                                            finite("phi", phi),
                                            finite("kappa", kappa))
    shape = omega.shape + (3, 3)
    one, zero = np.ones_like(omega), np.zeros_like(omega)
    co, so = np.cos(omega), np.sin(omega)
    cp, sp = np.cos(phi), np.sin(phi)
    ck, sk = np.cos(kappa), np.sin(kappa)
    R_omega = np.stack([one, zero, zero, zero, co, -so, zero, so, co], -1).reshape(shape)
    R_phi = np.stack([cp, zero, sp, zero, one, zero, -sp, zero, cp], -1).reshape(shape)
    R_kappa = np.stack([ck, -sk, zero, sk, ck, zero, zero, zero, one], -1).reshape(shape)
    return R_omega, R_phi, R_kappa


def rotation_matrix(omega, phi, kappa):
    """Rotation matrix ``A`` of Molnár (1.1): omega primary, phi secondary, kappa tertiary.

    ``A = R_omega @ R_phi @ R_kappa`` with the printed entries, e.g.
    ``a11 = cos(phi) cos(kappa)``, ``a13 = sin(phi)``, ``a23 = -sin(omega) cos(phi)``,
    ``a33 = cos(omega) cos(phi)``. ``A`` maps an image vector ``(x, y, -c)`` of the tilted
    photograph into the system parallel to the left photograph (module docstring).

    Parameters
    ----------
    omega, phi, kappa : float or array_like
        Angles in radians; arrays broadcast, so a stack of matrices is returned for
        arrays of angles.

    Returns
    -------
    A : ndarray, shape (..., 3, 3)
        Orthogonal matrices with determinant +1.

    Raises
    ------
    ValueError
        If an angle is NaN or infinite.

    Examples
    --------
    >>> A = rotation_matrix(0.01, -0.02, 0.03)
    >>> A.shape, bool(np.allclose(A @ A.T, np.eye(3)))
    ((3, 3), True)
    >>> bool(np.isclose(A[0, 2], np.sin(-0.02)))   # a13 = sin(phi)
    True
    >>> rotation_matrix([0.0, 0.1], 0.0, 0.0).shape
    (2, 3, 3)
    """
    R_omega, R_phi, R_kappa = elementary_rotations(omega, phi, kappa)
    return R_omega @ R_phi @ R_kappa


def angles_from_matrix(A, *, tol=1e-9):
    """Angles ``(omega, phi, kappa)`` of a rotation matrix built as in Molnár (1.1).

    Inverse of :func:`rotation_matrix`: ``phi = arcsin(a13)`` in ``[-pi/2, pi/2]``,
    ``omega = atan2(-a23, a33)``, ``kappa = atan2(-a12, a11)``.

    Parameters
    ----------
    A : array_like, shape (..., 3, 3)
        Rotation matrices (orthogonal, determinant +1).
    tol : float
        ``cos(phi)`` below this value is treated as the singular case.

    Returns
    -------
    omega, phi, kappa : ndarray, shape (...)
        Radians.

    Raises
    ------
    ValueError
        If ``A`` is not a stack of 3x3 rotation matrices, contains NaN/inf, or if
        ``phi`` is within ``tol`` of ``+-pi/2`` (then omega and kappa turn about the same
        axis and only their sum or difference is defined).

    Examples
    --------
    >>> A = rotation_matrix(0.05, -0.08, 0.02)
    >>> [round(float(a), 12) for a in angles_from_matrix(A)]
    [0.05, -0.08, 0.02]
    """
    A = real_array(A, "A", "rotation matrix (3, 3)")
    if A.shape[-2:] != (3, 3):
        raise ValueError(f"angles_from_matrix needs 3x3 matrices A; got shape {A.shape}.")
    if not np.all(np.isfinite(A)):
        raise ValueError("angles_from_matrix: the matrix A contains NaN or inf; "
                         "recompute it from finite angles.")
    eye = np.broadcast_to(np.eye(3), A.shape)
    if not np.allclose(A @ np.swapaxes(A, -1, -2), eye, atol=1e-8) or \
            np.any(np.linalg.det(A) < 0):
        raise ValueError("angles_from_matrix needs a rotation matrix (A A^T = I, det A = +1); "
                         "orthonormalize it first (e.g. by SVD) or check how it was built.")
    a13 = np.clip(A[..., 0, 2], -1.0, 1.0)
    cos_phi = np.hypot(A[..., 0, 0], A[..., 0, 1])
    if np.any(cos_phi < tol):
        raise ValueError("angles_from_matrix: phi is at +-pi/2 (cos phi < "
                         f"{tol:g}); omega and kappa are then not separable in the "
                         "omega-phi-kappa system of Molnár (1.1). Use another rotation "
                         "sequence for such a photograph.")
    phi = np.arcsin(a13)
    omega = np.arctan2(-A[..., 1, 2], A[..., 2, 2])
    kappa = np.arctan2(-A[..., 0, 1], A[..., 0, 0])
    return omega, phi, kappa


def project(A, xy, c):
    """Transform image points by ``A`` and intersect with the plane ``z = -c`` (Molnár 1.1, 1.2).

    ``X_t = A @ (x, y, -c)`` (1.1), then ``x_t = -c X_t / Z_t`` and ``y_t = -c Y_t / Z_t``
    (1.2). The result is the photograph "transformed by omega, phi, kappa": parallel to
    the left photograph, same projection centre, same principal distance. mm.

    Parameters
    ----------
    A : array_like, shape (..., 3, 3)
        Rotation matrix (or a stack that broadcasts against the points, e.g. (m, 3, 3)
        with ``xy`` of shape (m, n, 2)).
    xy : array_like, shape (..., n, 2)
        Image coordinates in mm.
    c : float
        Principal distance in mm (> 0).

    Returns
    -------
    xy_t : ndarray, shape (..., n, 2)
        Transformed image coordinates ``(x_t, y_t)`` in mm.

    Raises
    ------
    ValueError
        If ``c <= 0``, shapes do not fit, values are not finite, or a rotated ray has
        ``Z_t >= 0`` (it is parallel to the photograph plane or points away from it;
        such a point cannot be imaged in the transformed photograph).

    Examples
    --------
    >>> project(np.eye(3), [[10.0, -5.0]], 152.0)
    array([[10., -5.]])
    >>> A = rotation_matrix(0.0, 0.0, np.pi / 2)            # kappa = 90 degrees
    >>> project(A, [[10.0, 0.0]], 152.0).round(9) + 0.0
    array([[ 0., 10.]])
    """
    c = principal_distance(c)
    A = real_array(A, "A", "rotation matrix (3, 3)")
    xy = real_array(xy, "xy", "array of image coordinates (mm)")
    if A.shape[-2:] != (3, 3):
        raise ValueError(f"project needs 3x3 rotation matrices A; got shape {A.shape}.")
    if xy.ndim < 2 or xy.shape[-1] != 2:
        raise ValueError(f"project needs image coordinates xy of shape (..., n, 2); got {xy.shape}.")
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(xy))):
        raise ValueError("project: A or the image coordinates xy contain NaN/inf; "
                         "remove or re-measure those points.")
    # X_t = A @ (x, y, -c) for each point: contract the last axis of A with the vector
    Xt = (A[..., None, :, 0] * xy[..., 0:1]
          + A[..., None, :, 1] * xy[..., 1:2]
          - c * A[..., None, :, 2])
    Zt = Xt[..., 2]
    if np.any(Zt >= 0):
        bad = np.argwhere(Zt >= 0)[0]
        raise ValueError(f"project: the rotated ray of point index {tuple(int(i) for i in bad)} "
                         f"has Z_t = {Zt[tuple(bad)]:.6g} >= 0, so it never meets the plane "
                         "z = -c (the rotation is too large for this point). Check the angles "
                         "(radians, not degrees?) or drop the point.")
    return -c * Xt[..., :2] / Zt[..., None]
