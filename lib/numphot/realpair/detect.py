"""Relative orientation of the real pair and the search for its mismatches (chapter 16).

The pair is rectified, so its true orientation is the normal case (Molnár 1.2.2: all
five elements zero). :func:`turn_right` turns the right photograph about its projection
centre by a known rotation -- exact for a pinhole camera, it only re-projects the rays
(1.1), (1.2) -- so that the orientation to recover is not zero; the base stays along
``x``, so ``tan_tau = tan_nu = 0`` remain true.

Detectors of mismatches, each returning the matches it rejects and the orientation
from the rest (:func:`detect`):

* ``"w-test once"`` -- Baarda's w-test of every y-parallax after one orientation with
  all points (:func:`numphot.significance.w_test`), all rejections at once;
* ``"data snooping"`` -- the same test, one rejection at a time with a new orientation
  after each (Baarda's iterated data snooping);
* ``"max|v|"``, ``"max|v_bar|"``, ``"max|v_minus|"`` -- Molnár's indicators (2.15),
  (2.13), (2.16) (:mod:`numphot.blunders`), each iterated in the same way with the
  tolerance ``3 sigma``;
* ``"error and trial"`` -- Molnár's procedure with the re-admission test (2.12)
  (:func:`numphot.blunders.error_and_trial_relative_orientation`), ``delta = 3 sigma``;
* ``"RANSAC F (skimage)"`` -- ``skimage.measure.ransac`` with the fundamental-matrix
  model, residual threshold ``3 sigma`` (Sampson distance);
* ``"RANSAC E (OpenCV)"`` -- ``cv2.findEssentialMat`` with the calibration, when
  OpenCV is installed (the ``bench`` extra).

Units are those of the image coordinates: px (:mod:`numphot.realpair.load`).
"""
from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np

from numphot._validate import finite, positive_lengths, standard_error
from numphot.orientation import relative_orientation
from numphot.realpair.load import _rows_cols
from numphot.realpair.truth import MatchTruth
from numphot.orientation_results import ImplausibleOrientationWarning
from numphot.rotation import project, rotation_matrix

__all__ = ["SIGMA", "DETECTORS", "turn_right", "Detection", "detect", "orientation_error",
           "detection_table", "depth_errors", "opencv_available", "format_table"]

#: A-priori standard error (px) of a y-parallax of a correct SIFT match (chapter 16
#: measures it on the ground truth: the RMS of ``ey`` of the correct matches).
SIGMA = 0.35

#: The detectors of :func:`detect`, in the order of the table.
DETECTORS = ("w-test once", "data snooping", "max|v|", "max|v_bar|", "max|v_minus|",
             "error and trial", "RANSAC F (skimage)", "RANSAC E (OpenCV)")


def turn_right(right, c, omega, phi, kappa):
    """Image coordinates of the right photograph after turning it about its projection centre.

    The turned photograph is the one whose orientation elements (Molnár 1.1) are
    ``omega, phi, kappa``: transforming it by them (1.1), (1.2) gives back ``right``.
    So its coordinates are ``project(A^T, right, c)`` with ``A = rotation_matrix(omega,
    phi, kappa)``: exact, no approximation, for a pinhole camera.

    Parameters
    ----------
    right : array_like (n, 2)
        Image coordinates of the (normal-case) right photograph.
    c : float
        Principal distance, same unit.
    omega, phi, kappa : float
        Radians.

    Returns
    -------
    ndarray (n, 2)

    Examples
    --------
    >>> xy = np.array([[10.0, -20.0], [-30.0, 5.0]])
    >>> turned = turn_right(xy, 1000.0, 0.02, -0.03, 0.01)
    >>> bool(np.allclose(project(rotation_matrix(0.02, -0.03, 0.01), turned, 1000.0), xy))
    True
    """
    c = positive_lengths(**{"the principal distance c": c})[0]
    right = _rows_cols(right, "right", "image coordinates (x, y)")
    A = rotation_matrix(omega, phi, kappa)
    return project(A.T, right, c)


def opencv_available() -> bool:
    """Whether ``cv2`` (OpenCV, the ``bench`` extra) can be imported.

    Examples
    --------
    >>> opencv_available() in (True, False)
    True
    """
    try:
        import cv2  # noqa: F401
    except ImportError:
        return False
    return True


@dataclass
class Detection:
    """What one detector did.

    Attributes
    ----------
    name : str
    rejected : ndarray of bool (n,)
        The matches it declares mismatches.
    orientation : RelativeOrientation
        Relative orientation (1.21) from the matches it keeps.
    seconds : float
        Time the detector took (including the final orientation).
    """

    name: str
    rejected: np.ndarray
    orientation: object
    seconds: float


def _indicator(res, name, sigma):
    """Indicator over its limit (> 1 rejects): |v|, |v_bar| (2.4), |v_minus| (2.6) over 3 sigma; |w| over 3.29.

    ``q_ii = 1 - a_i Qxx a_i^T`` (unit weights) from the rows ``a_i`` of the design
    matrix: the diagonal of ``Q_vv`` (2.3) without forming the n x n matrix, which for
    hundreds of points would cost more than the orientation itself.
    """
    from numphot.significance import baarda_delta0

    adj = res.adjustment
    v = np.asarray(adj.v, dtype=float)
    A = np.asarray(adj.A, dtype=float)
    q = 1.0 - np.einsum("ij,jk,ik->i", A, adj.Qxx, A)
    q = np.where(q > 1e-12, q, np.nan)
    if name == "max|v|":
        return np.abs(v) / (3.0 * sigma)
    if name == "max|v_bar|":
        return np.abs(v) / np.sqrt(q) / (3.0 * sigma)
    if name == "max|v_minus|":
        return np.abs(v) / q / (3.0 * sigma)
    critical, _ = baarda_delta0(0.001, 0.80)
    return np.abs(v) / (sigma * np.sqrt(q)) / critical


def _iterate(left, right, c, name, sigma):
    """Reject the point of the largest indicator while it exceeds its limit; re-orient each time."""
    keep = np.ones(len(left), dtype=bool)
    res = relative_orientation(left, right, c, sigma=sigma)
    while True:
        ratio = _indicator(res, name, sigma)
        ratio = np.where(np.isnan(ratio), -np.inf, ratio)
        k = int(np.argmax(ratio))
        if ratio[k] <= 1.0 or res.adjustment.r < 2:
            return ~keep, res
        keep[np.flatnonzero(keep)[k]] = False
        res = relative_orientation(left[keep], right[keep], c, initial=res, sigma=sigma)


def _ransac_skimage(left, right, sigma, seed):
    from skimage.measure import ransac
    from skimage.transform import FundamentalMatrixTransform

    _, inliers = ransac((left, right), FundamentalMatrixTransform, min_samples=8,
                        residual_threshold=3.0 * sigma, max_trials=2000, rng=seed)
    return ~np.asarray(inliers, dtype=bool)


def _ransac_opencv(left, right, c, sigma, seed):
    import cv2

    cv2.setRNGSeed(seed)
    _, mask = cv2.findEssentialMat(left.astype(np.float64), right.astype(np.float64), focal=c,
                                   pp=(0.0, 0.0), method=cv2.RANSAC, prob=0.999,
                                   threshold=3.0 * sigma)
    return mask.ravel() == 0


def detect(left, right, c, name, *, sigma=SIGMA, seed=0) -> Detection:
    """Run one detector of mismatches (module docstring) and orient with what it keeps.

    Parameters
    ----------
    left, right : array_like (n, 2)
        Image coordinates (px) of the matches.
    c : float
        Principal distance (px).
    name : str
        One of :data:`DETECTORS`.
    sigma : float
        A-priori standard error of a y-parallax (px); tolerances are ``3 sigma``, the
        w-test's critical value is ``3.29`` (alpha = 0.001).
    seed : int
        Seed of the random sampling (RANSAC).

    Returns
    -------
    Detection

    Raises
    ------
    ValueError
        For an unknown detector; ImportError for OpenCV's when OpenCV is missing.

    Examples
    --------
    >>> from numphot.simulate import pair
    >>> p = pair(omega=0.01, phi=0.02, kappa=-0.01, By=0.0, Bz=0.0, sigma_y=0.002,
    ...          blunders={"2030": 0.05}, seed=3)           # one mismatch across the base
    >>> det = detect(p.left, p.right, p.c, "data snooping", sigma=0.002)
    >>> [p.names[i] for i in np.flatnonzero(det.rejected)]
    ['2030']
    """
    if name not in DETECTORS:
        raise ValueError(f"name must be one of {DETECTORS}; got {name!r}.")
    left = _rows_cols(left, "left", "image coordinates (x, y)")
    right = _rows_cols(right, "right", "image coordinates (x, y)")
    sigma = standard_error(sigma, "sigma")
    # a detector orients sets that still hold mismatches, on purpose: the orientation's
    # warning about implausible residuals would only repeat what the detector is for
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImplausibleOrientationWarning)
        return _detect(left, right, c, name, sigma, seed)


def _detect(left, right, c, name, sigma, seed) -> Detection:
    t0 = time.perf_counter()
    if name == "w-test once":
        from numphot.significance import w_test

        res = relative_orientation(left, right, c, sigma=sigma)
        rejected = np.asarray(w_test(res.adjustment, sigma).rejected, dtype=bool)
    elif name == "data snooping":
        rejected, res = _iterate(left, right, c, "w", sigma)
    elif name.startswith("max|"):
        rejected, res = _iterate(left, right, c, name, sigma)
    elif name == "error and trial":
        from numphot.blunders import error_and_trial_relative_orientation

        et = error_and_trial_relative_orientation(left, right, c, delta=3.0 * sigma)
        rejected = ~np.asarray(et.accepted, dtype=bool)
        res = et.adjustment
    elif name == "RANSAC F (skimage)":
        rejected = _ransac_skimage(left, right, sigma, seed)
    else:
        rejected = _ransac_opencv(left, right, c, sigma, seed)
    if name == "w-test once" or name.startswith("RANSAC"):
        res = relative_orientation(left[~rejected], right[~rejected], c, sigma=sigma)
    return Detection(name, rejected, res, time.perf_counter() - t0)


def orientation_error(res, truth):
    """Errors of the five elements ``(omega, phi, kappa, tan_tau, tan_nu)`` against the truth.

    Parameters
    ----------
    res : RelativeOrientation
    truth : sequence of 5 floats
        The true elements (radians; ``tan_tau, tan_nu`` unit-free).

    Returns
    -------
    ndarray (5,)
        ``res.elements - truth``; multiply by 1000 for mrad.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> r = SimpleNamespace(elements=np.array([0.011, 0.0, 0.0, 0.0, 0.0]))
    >>> orientation_error(r, [0.01, 0, 0, 0, 0]).round(6).tolist()
    [0.001, 0.0, 0.0, 0.0, 0.0]
    """
    if not hasattr(res, "elements"):
        raise TypeError(f"res must be a RelativeOrientation (relative_orientation); got {type(res).__name__}.")
    truth = finite("truth", truth, "give the five true elements")
    if truth.shape != (5,):
        raise ValueError(f"truth must hold the five elements (omega, phi, kappa, tan_tau, tan_nu); got shape "
                         f"{truth.shape}.")
    return np.asarray(res.elements, dtype=float) - truth


def detection_table(left, right, c, truth, true_elements, *, names=DETECTORS, sigma=SIGMA, seed=0):
    """Precision and recall of each detector against the ground truth, and its orientation error.

    Like Molnár's Table 2.6, but for real matches whose status is known from the ground
    truth (:func:`numphot.realpair.truth.classify`); every match given must have truth.

    Parameters
    ----------
    left, right : array_like (n, 2)
        Image coordinates (px).
    c : float
        Principal distance (px).
    truth : MatchTruth
        Classification of the same n matches.
    true_elements : sequence of 5 floats
        The true orientation.
    names : sequence of str
        Detectors to run (default all; OpenCV's is skipped when OpenCV is missing).
    sigma, seed : float, int
        As in :func:`detect`.

    Returns
    -------
    list of dict
        One row per detector: ``detector, rejected, true_rejections, precision, recall,
        recall_y`` (of the mismatches visible in y), ``recall_x`` (of those wrong along
        the base only), ``error_mrad`` (largest angle error), ``error_tan`` (largest of
        ``tan_tau, tan_nu``), ``rms_v`` (px), ``seconds``, and ``detection``.

    Raises
    ------
    ValueError
        If a match has no ground truth.

    Examples
    --------
    A simulated pair with one mismatch across the base (0.1 mm at point 2030), scored
    against the truth it was made with:

    >>> from numphot.simulate import pair
    >>> from numphot.realpair.truth import MatchTruth
    >>> p = pair(omega=0.01, phi=0.02, kappa=-0.01, By=0.0, Bz=0.0, sigma_y=0.002, seed=3,
    ...          blunders={"2030": (0.0, 0.1)})
    >>> bad = np.array([nm == "2030" for nm in p.names]); z = np.zeros(len(bad))
    >>> truth = MatchTruth(z, z, np.where(bad, 0.1, 0.0), ~z.astype(bool), ~bad, bad, bad, 0.05)
    >>> rows = detection_table(p.left, p.right, p.c, truth, (p.omega, p.phi, p.kappa, 0.0, 0.0),
    ...                        names=("data snooping",), sigma=0.002)
    >>> rows[0]["rejected"], rows[0]["true_rejections"], rows[0]["precision"]
    (1, 1, 1.0)
    """
    if not isinstance(truth, MatchTruth):
        raise TypeError(f"truth must be the MatchTruth of the same matches (classify); got {type(truth).__name__}.")
    true_elements = finite("true_elements", true_elements, "give the five true elements")
    if true_elements.shape != (5,):
        raise ValueError(f"true_elements must hold five numbers (omega, phi, kappa, tan_tau, tan_nu); got shape "
                         f"{true_elements.shape}.")
    if isinstance(names, str) or not isinstance(names, (list, tuple)):
        raise TypeError(f"names must be a sequence of detector names from {DETECTORS}; got {names!r}.")
    if not np.all(truth.has_truth):
        raise ValueError("detection_table needs the ground truth of every match; keep only the "
                         "matches with truth.has_truth (the others cannot be scored).")
    rows = []
    for name in names:
        if name == "RANSAC E (OpenCV)" and not opencv_available():
            continue
        det = detect(left, right, c, name, sigma=sigma, seed=seed)
        tp = int((det.rejected & truth.mismatch).sum())
        n_rej = int(det.rejected.sum())
        err = orientation_error(det.orientation, true_elements)
        x_only = truth.mismatch & ~truth.y_visible
        rows.append({
            "detector": name, "rejected": n_rej, "true_rejections": tp,
            "precision": tp / n_rej if n_rej else float("nan"),
            "recall": tp / max(int(truth.mismatch.sum()), 1),
            "recall_y": int((det.rejected & truth.y_visible).sum()) / max(int(truth.y_visible.sum()), 1),
            "recall_x": int((det.rejected & x_only).sum()) / max(int(x_only.sum()), 1),
            "error_mrad": float(np.abs(err[:3]).max() * 1e3),
            "error_tan": float(np.abs(err[3:]).max()),
            "rms_v": float(det.orientation.rms_v),
            "seconds": det.seconds, "detection": det,
        })
    return rows


def depth_errors(res, left, right, c, truth_depth, B):
    """Model coordinates (1.22) of points against their ground-truth depth.

    The model is scaled by the true base ``Bx = B`` (mm); its depth is ``-Z_mod``
    (:func:`numphot.stereogram.model_coordinates`).

    Parameters
    ----------
    res : RelativeOrientation
    left, right : array_like (n, 2)
        Image coordinates (px) of the points.
    c : float
        Principal distance (px).
    truth_depth : array_like (n,)
        Ground-truth depth (mm), :func:`numphot.realpair.load.depth_from_disparity`.
    B : float
        Base (mm).

    Returns
    -------
    model : ndarray (n, 3)
        ``X, Y, Z`` of (1.22), mm.
    dZ : ndarray (n,)
        Model depth minus true depth, mm.

    Examples
    --------
    On an error-free simulated pair the model of (1.22) at the true base is the ground:

    >>> from numphot.simulate import pair
    >>> p = pair(seed=1)
    >>> res = relative_orientation(p.left, p.right, p.c)
    >>> model, dZ = depth_errors(res, p.left, p.right, p.c, -p.ground[:, 2], p.Bx)
    >>> model.shape, bool(np.abs(dZ).max() < 1e-9)
    ((15, 3), True)
    """
    from numphot.stereogram import model_coordinates

    B = positive_lengths(B=B)[0]
    if not hasattr(res, "tan_tau"):
        raise TypeError(f"res must be a RelativeOrientation (relative_orientation); got {type(res).__name__}.")
    model = model_coordinates(res, left, right, c, Bx=B)
    truth_depth = finite("truth_depth", truth_depth, "give the true depths in mm")
    if truth_depth.shape != (len(model),):
        raise ValueError(f"truth_depth must hold one depth per point, shape ({len(model)},); got shape "
                         f"{truth_depth.shape}.")
    return model, -model[:, 2] - truth_depth


def format_table(rows) -> str:
    """The rows of :func:`detection_table` as a fixed-width text table.

    Examples
    --------
    >>> row = {"detector": "x", "rejected": 2, "true_rejections": 1, "precision": 0.5,
    ...        "recall": 0.25, "recall_y": 1.0, "recall_x": 0.0, "error_mrad": 0.1234,
    ...        "error_tan": 0.001, "rms_v": 0.3, "seconds": 0.01}
    >>> print(format_table([row]).splitlines()[2])
    x                        2     1   0.50   0.25     1.00     0.00     0.12    0.0010   0.30   0.01
    """
    head = (f"{'detector':<20} {'rejected':>9} {'TP':>5} {'prec.':>6} {'recall':>6} {'recall_y':>8} "
            f"{'recall_x':>8} {'err mrad':>8} {'err tan':>9} {'rms v':>6} {'s':>6}")
    lines = [head, "-" * len(head)]
    if not isinstance(rows, (list, tuple)) or not all(isinstance(r, dict) for r in rows):
        raise TypeError(f"rows must be the list of dicts that detection_table returns; got {rows!r}.")
    for r in rows:
        lines.append(f"{r['detector']:<20} {r['rejected']:>9d} {r['true_rejections']:>5d} "
                     f"{r['precision']:>6.2f} {r['recall']:>6.2f} {r['recall_y']:>8.2f} "
                     f"{r['recall_x']:>8.2f} {r['error_mrad']:>8.2f} {r['error_tan']:>9.4f} "
                     f"{r['rms_v']:>6.2f} {r['seconds']:>6.2f}")
    return "\n".join(lines)
