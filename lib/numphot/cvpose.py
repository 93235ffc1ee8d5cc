"""Computer-vision relative poses ``(R, t)`` in Molnár's elements of relative orientation.

Computer-vision libraries (OpenCV, COLMAP) describe the second camera of a pair by a
pose ``(R, t)``; the course describes the right photograph by ``omega, phi, kappa``
(Molnár 1.1) and the base direction ``tan_tau = Bz / Bx`` (1.3), ``tan_nu = By / Bx``
(1.4). This module converts between the two, so that the estimates of those
libraries can be compared element by element with :mod:`numphot.orientation` and
:mod:`numphot.bundle`.

The two conventions
-------------------
*Photogrammetric* (:mod:`numphot.rotation`): an image point ``(x, y)`` (mm) is the ray
``(x, y, -c)`` from the projection centre; x to the right, y up in the photograph,
z up (the camera looks down the negative z axis). The model system is the system
of the left photograph. The right photograph has its centre at ``S'' = (Bx, By, Bz)``
and its rays are turned into the model system by ``A``:
``X = S'' + lambda A (x'', y'', -c)``.

*Computer vision* (OpenCV, COLMAP): camera axes x to the right, y **down**, z
**forward** along the viewing direction; a normalized image point is
``(x/c, -y/c)`` (the ray ``(x, -y, c)`` divided by ``c``). The pose maps a point
from the first camera's axes into the second camera's: ``X_2 = R X_1 + t``
(OpenCV's ``recoverPose``; COLMAP's ``cam2_from_cam1``). ``t`` is known only in
direction (unit length from an essential matrix).

The axes of the two are related by the reflection-free turn of 180° about x,
``F = diag(1, -1, -1)`` (``F = F^T = F^-1``): ``X_cv = F X_photo``. Then

* ``A = F R^T F`` (a rotation again, ``det A = +1``);
* ``S'' = -F R^T t``, the second centre ``-R^T t`` in the first camera's CV axes,
  turned into photogrammetric axes;
* ``tan_nu = S''_y / S''_x``, ``tan_tau = S''_z / S''_x``: the base is scaled so that
  ``Bx = 1``, which removes the unknown length (and requires ``S''_x > 0``: the right
  photograph lies in the +x direction of the left one, as in every pair of the course).

Angles are radians, the order of the elements is that of
:attr:`numphot.orientation_results.RelativeOrientation.elements`:
``(omega, phi, kappa, tan_tau, tan_nu)``.
"""
from __future__ import annotations

import numpy as np

from numphot._validate import MAGNITUDE_MAX, finite_number, principal_distance, real_array

from .rotation import angles_from_matrix, rotation_matrix

__all__ = ["F", "normalized_coordinates", "elements_from_cv_pose", "cv_pose_from_elements"]

#: Change of camera axes between photogrammetry (x right, y up, z back) and computer
#: vision (x right, y down, z forward): ``X_cv = F @ X_photo``.
F = np.diag([1.0, -1.0, -1.0])

#: ``|S''_x| / |S''|`` below this: the base is (nearly) along the y-z plane, Bx ~ 0.
BX_RTOL = 1e-6


def normalized_coordinates(xy, c):
    """Photogrammetric image coordinates (mm) as computer-vision normalized coordinates.

    ``(x, y)`` with the ray ``(x, y, -c)`` becomes ``(x / c, -y / c)``: the ray
    ``(x, -y, c) / c`` in camera axes x right, y down, z forward (module docstring).
    This is what ``cv2.findEssentialMat`` needs with an identity camera matrix.

    Parameters
    ----------
    xy : array_like, shape (..., 2)
        Image coordinates (mm), principal point at the origin.
    c : float
        Principal distance (mm, > 0).

    Returns
    -------
    ndarray, shape (..., 2)
        Dimensionless normalized coordinates.

    Raises
    ------
    ValueError
        If ``c`` is not a positive number or ``xy`` is not of shape (..., 2) with finite values.

    Examples
    --------
    >>> normalized_coordinates([[15.2, 30.4]], 152.0)
    array([[ 0.1, -0.2]])
    """
    c = principal_distance(c)
    xy = real_array(xy, "xy", "array of image coordinates (mm)")
    if xy.ndim < 1 or xy.shape[-1] != 2:
        raise ValueError(f"image coordinates xy must have shape (..., 2) (x, y in mm); got {xy.shape}.")
    if not np.all(np.isfinite(xy)) or xy.size and np.abs(xy).max() > MAGNITUDE_MAX:
        raise ValueError("image coordinates xy contain NaN/inf (or values above 1e12); remove those points or "
                         "measure them again (in mm).")
    return xy * np.array([1.0, -1.0]) / c


def elements_from_cv_pose(R, t):
    """Molnár's elements ``(omega, phi, kappa, tan_tau, tan_nu)`` of a CV relative pose.

    ``A = F R^T F`` gives ``omega, phi, kappa`` (Molnár 1.1, by
    :func:`numphot.rotation.angles_from_matrix`); the right centre
    ``S'' = -F R^T t`` gives ``tan_tau = S''_z / S''_x`` (1.3) and
    ``tan_nu = S''_y / S''_x`` (1.4), i.e. the base scaled to ``Bx = 1``
    (module docstring). The length of ``t`` does not matter; its sign does (the
    cheirality check of ``cv2.recoverPose`` chooses it).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation from the first camera's CV axes into the second's (``X_2 = R X_1 + t``).
    t : array_like, shape (..., 3) or (..., 3, 1)
        Translation of the same pose (any length, e.g. a unit vector).

    Returns
    -------
    ndarray, shape (..., 5)
        ``omega, phi, kappa`` (radians), ``tan_tau``, ``tan_nu``.

    Raises
    ------
    ValueError
        If the shapes do not fit, values are not finite, ``R`` is not a rotation,
        ``t`` is zero, or the base has no positive x component (``S''_x <= 0``: the
        second camera is not to the right of the first; swap the photographs or flip
        the sign of ``t``).

    Examples
    --------
    A pure base along x with no rotation is the normal case:

    >>> elements_from_cv_pose(np.eye(3), [-1.0, 0.0, 0.0]).round(12) + 0.0
    array([0., 0., 0., 0., 0.])

    and the inverse :func:`cv_pose_from_elements` round-trips:

    >>> R, t = cv_pose_from_elements(0.01, -0.02, 0.03, 0.04, -0.05)
    >>> elements_from_cv_pose(R, t).round(12).tolist()
    [0.01, -0.02, 0.03, 0.04, -0.05]
    """
    R = real_array(R, "R", "rotation matrix")
    t = real_array(t, "t", "translation vector")
    if R.shape[-2:] != (3, 3):
        raise ValueError(f"R must be a rotation matrix of shape (..., 3, 3); got {R.shape}.")
    if t.shape[-2:] == (3, 1):
        t = t[..., 0]
    if t.shape[-1:] != (3,) or t.shape[:-1] != R.shape[:-2]:
        raise ValueError(f"t must have shape {R.shape[:-2] + (3,)} (one translation per R); got {t.shape}.")
    if not (np.all(np.isfinite(R)) and np.all(np.isfinite(t))):
        raise ValueError("R or t contains NaN/inf; the pose estimation failed for this pair.")
    off = np.abs(R @ np.swapaxes(R, -1, -2) - np.eye(3)).max() if R.size else 0.0
    if not off <= 1e-6 or not np.all(np.linalg.det(R) > 0):
        raise ValueError(f"R must be a rotation matrix (R R^T = I within 1e-6, det R = +1); |R R^T - I| = {off:.3g}.")
    Rt = np.swapaxes(R, -1, -2)
    A = F @ Rt @ F
    S = -np.einsum("ij,...jk,...k->...i", F, Rt, t)           # S'' = -F R^T t
    norm = np.linalg.norm(S, axis=-1)
    if np.any(norm == 0):
        raise ValueError("t is zero: a pose without base has no relative orientation; "
                         "check the pose estimation (pure rotation?).")
    if np.any(S[..., 0] <= BX_RTOL * norm):
        raise ValueError("the base of the pose has no positive x component (S''_x <= 0): the second "
                         "camera is not to the right of the first. Swap left and right, or flip the "
                         "sign of t if the cheirality check was skipped.")
    omega, phi, kappa = angles_from_matrix(A)                  # checks that A is a rotation
    return np.stack([omega, phi, kappa, S[..., 2] / S[..., 0], S[..., 1] / S[..., 0]], axis=-1)


def cv_pose_from_elements(omega, phi, kappa, tan_tau, tan_nu):
    """The CV relative pose ``(R, t)`` of Molnár's elements (inverse of :func:`elements_from_cv_pose`).

    ``A = rotation_matrix(omega, phi, kappa)`` (1.1), ``S'' = (1, tan_nu, tan_tau)``
    (``Bx = 1``, (1.3), (1.4)); ``R = F A^T F`` and ``t = -R F S''``, returned with
    ``t`` scaled to unit length as an essential-matrix solver would give it.

    Parameters
    ----------
    omega, phi, kappa : float or array_like
        Radians (broadcast against each other and the base ratios).
    tan_tau, tan_nu : float or array_like
        ``Bz / Bx`` and ``By / Bx``.

    Returns
    -------
    R : ndarray, shape (..., 3, 3)
    t : ndarray, shape (..., 3), unit length

    Examples
    --------
    >>> R, t = cv_pose_from_elements(0.0, 0.0, 0.0, 0.0, 0.0)
    >>> R.round(12) + 0.0, t.round(12) + 0.0
    (array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 1.]]), array([-1.,  0.,  0.]))
    """
    omega, phi, kappa, tan_tau, tan_nu = np.broadcast_arrays(
        *(np.asarray(finite_number(v, k, "number (radians or a tangent)")) for k, v in
          (("omega", omega), ("phi", phi), ("kappa", kappa), ("tan_tau", tan_tau), ("tan_nu", tan_nu))))
    if not all(np.all(np.isfinite(v)) for v in (tan_tau, tan_nu)):
        raise ValueError("tan_tau and tan_nu must be finite numbers (Bz/Bx, By/Bx).")
    A = rotation_matrix(omega, phi, kappa)
    R = F @ np.swapaxes(A, -1, -2) @ F
    S = np.stack([np.ones_like(tan_tau), tan_nu, tan_tau], axis=-1)
    t = -np.einsum("...ij,jk,...k->...i", R, F, S)
    return R, t / np.linalg.norm(t, axis=-1, keepdims=True)

