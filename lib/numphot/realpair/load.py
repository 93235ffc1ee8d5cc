"""The Motorcycle pair, its calibration and the image coordinates of a pixel (chapter 16).

The frame is Molnár's frame of chapters 07-15 (see :mod:`numphot.rotation`): the
origin of each photograph at its own principal point, ``x`` along the base (to the
right in the picture, i.e. with the pixel column), ``y`` upwards in the picture
(against the pixel row), and the image vector ``(x, y, -c)``. The unit is the **pixel**
of the down-sampled images: the pixel pitch of the camera is not part of the
calibration, and no formula of the course needs it, because every one of them is
homogeneous in ``x, y, c`` (angles are unit-free, ``tan_tau, tan_nu`` too). Where a
function of the course says "mm", read "px" in this chapter.

Calibration (scikit-image's documentation of ``skimage.data.stereo_motorcycle``, valid
for the images down-sampled by 4): focal length ``c = 994.978 px``, principal point of
the left camera ``(311.193, 254.877) px`` (column, row), principal point of the right
camera ``dx = 31.086 px`` further to the right, base ``B = 193.001 mm``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from numphot._validate import MAGNITUDE_MAX, finite, real_array

__all__ = ["Calibration", "CALIBRATION", "StereoPair", "load_pair", "image_coordinates",
           "pixel_coordinates", "depth_from_disparity"]


@dataclass(frozen=True)
class Calibration:
    """Calibration of the rectified pair (pixels of the down-sampled images; base in mm).

    Attributes
    ----------
    c : float
        Principal distance (focal length) in px, the same for both cameras.
    col0, row0 : float
        Principal point of the left camera (column, row) in px.
    dx : float
        The right camera's principal point lies ``dx`` px right of the left one's
        (Middlebury's ``doffs``); its row is the same.
    B : float
        Base (distance of the projection centres) in mm.
    """

    c: float = 994.978
    col0: float = 311.193
    row0: float = 254.877
    dx: float = 31.086
    B: float = 193.001


#: The calibration printed in scikit-image's docstring of ``stereo_motorcycle``.
CALIBRATION = Calibration()


@dataclass(frozen=True)
class StereoPair:
    """The two photographs (grey values in [0, 1]) and the ground-truth disparity.

    Attributes
    ----------
    left, right : ndarray (500, 741)
        Grey images (``skimage.color.rgb2gray``).
    disparity : ndarray (500, 741)
        Ground-truth disparity in px for every pixel of the *left* image: the same
        object point lies in the right image in the same row, ``disparity`` columns to
        the left. NaN where the truth is unknown (occluded or not measured).
    calibration : Calibration
    """

    left: np.ndarray
    right: np.ndarray
    disparity: np.ndarray
    calibration: Calibration = CALIBRATION


def load_pair() -> StereoPair:
    """The Middlebury 2014 *Motorcycle* pair as shipped inside scikit-image (no download).

    Returns
    -------
    StereoPair
        Grey images and the disparity map; inf in the map (none in scikit-image 0.26)
        would be turned into NaN.

    Examples
    --------
    >>> pair = load_pair()
    >>> pair.left.shape, pair.disparity.shape
    ((500, 741), (500, 741))
    """
    from skimage import color, data

    left, right, disp = data.stereo_motorcycle()
    disp = np.asarray(disp, dtype=float)
    disp = np.where(np.isfinite(disp), disp, np.nan)
    return StereoPair(color.rgb2gray(left), color.rgb2gray(right), disp)


def _rows_cols(rc, name, what="(row, column)"):
    """``rc`` as a finite (n, 2) float array of pixel positions, checked (ValueError/TypeError naming it)."""
    rc = real_array(rc, name, f"(n, 2) array of {what} in px")
    if rc.ndim != 2 or rc.shape[1] != 2:
        raise ValueError(f"{name} must be an (n, 2) array of {what} in px; got shape {rc.shape}.")
    if not np.all(np.isfinite(rc)) or rc.size and np.abs(rc).max() > MAGNITUDE_MAX:
        raise ValueError(f"{name} contains NaN, inf or values above {MAGNITUDE_MAX:g}; give finite pixel positions.")
    return rc


def _camera(camera):
    if camera not in ("left", "right"):
        raise ValueError(f"camera must be 'left' or 'right'; got {camera!r}.")
    return camera


def image_coordinates(rc, camera="left", calibration=CALIBRATION):
    """Image coordinates ``(x, y)`` in px of pixel positions ``(row, column)``.

    ``x = column - col0`` (left) or ``column - col0 - dx`` (right), ``y = row0 - row``:
    origin at the camera's principal point, ``x`` to the right along the base, ``y``
    upwards, so that ``(x, y, -c)`` is the image vector of Molnár (1.1).

    Parameters
    ----------
    rc : array_like (n, 2)
        Pixel positions (row, column), sub-pixel allowed; pixel centres are integers.
    camera : {"left", "right"}
    calibration : Calibration

    Returns
    -------
    ndarray (n, 2)
        ``x, y`` in px.

    Raises
    ------
    ValueError
        For a wrong shape, NaN/inf or an unknown camera.

    Examples
    --------
    >>> image_coordinates([[254.877, 311.193], [0.0, 0.0]])
    array([[   0.   ,    0.   ],
           [-311.193,  254.877]])
    >>> image_coordinates([[254.877, 342.279]], camera="right")
    array([[0., 0.]])
    """
    rc = _rows_cols(rc, "rc")
    shift = calibration.col0 + (calibration.dx if _camera(camera) == "right" else 0.0)
    return np.column_stack([rc[:, 1] - shift, calibration.row0 - rc[:, 0]])


def pixel_coordinates(xy, camera="left", calibration=CALIBRATION):
    """Pixel positions ``(row, column)`` of image coordinates ``(x, y)`` in px.

    The inverse of :func:`image_coordinates`.

    Examples
    --------
    >>> pixel_coordinates(image_coordinates([[10.5, 20.25]], "right"), "right")
    array([[10.5 , 20.25]])
    """
    xy = _rows_cols(xy, "xy", "(x, y)")
    shift = calibration.col0 + (calibration.dx if _camera(camera) == "right" else 0.0)
    return np.column_stack([calibration.row0 - xy[:, 1], xy[:, 0] + shift])


def depth_from_disparity(d, calibration=CALIBRATION):
    """Ground-truth depth ``Z = c B / (d + dx)`` in mm of a disparity ``d`` in px.

    ``d + dx`` is the x-parallax ``p_x = x' - x''`` of the normal case in image
    coordinates (:func:`image_coordinates`), so this is (1.22)'s ``Z = B c / p_x``; the
    distance is counted from the projection centres along the viewing direction
    (positive in front of the camera; in the model system of (1.22) the point has
    ``Z_mod = -Z``).

    Examples
    --------
    >>> round(float(depth_from_disparity(40.0)), 1)
    2701.4
    """
    d = finite("d", d, "give disparities in px")
    return calibration.c * calibration.B / (d + calibration.dx)
