"""The relative-orientation methods compared, each as ``f(left, right, c) -> 5 elements``.

Elements in the order of :attr:`numphot.orientation_results.RelativeOrientation.elements`:
``omega, phi, kappa`` (radians, Molnár 1.1), ``tan_tau = Bz/Bx``, ``tan_nu = By/Bx``.
Image coordinates in mm, principal point at the origin, ``(x, y, -c)`` rays.

* ``numphot`` -- :func:`numphot.orientation.relative_orientation`, the normal
  stereogram of Molnár 1.2.2 (y-parallaxes only, unit weights; least squares of (1.9)).
* ``numphot batched`` -- :func:`numphot.orientation_batch.relative_orientation_batch` on
  all pairs at once (same iteration, vectorized); used by :func:`numphot_batch`.
* ``bundle`` -- :func:`numphot.bundle.bundle_relative_orientation`: the rigorous
  collinearity solution (all four image coordinates, ``3n + 5`` unknowns) with
  ``scipy.optimize.least_squares`` (Levenberg-Marquardt, numerical Jacobian).
* ``opencv`` -- ``cv2.findEssentialMat`` on normalized coordinates
  (:func:`numphot.cvpose.normalized_coordinates`, identity camera matrix) with
  ``cv2.USAC_ACCURATE`` (5-point solver, LO-RANSAC with local optimization), then
  ``cv2.recoverPose`` (decomposition and cheirality check) on the inliers.
* ``pycolmap`` -- ``pycolmap.estimate_relative_pose`` (LO-RANSAC with the 5-point
  solver, local refinement of the tangent Sampson error) followed by
  ``pycolmap.refine_relative_pose`` (Ceres, tangent Sampson error over all
  inliers), on a PINHOLE camera in units of 1 µm (``f = c``, principal point 0).

CV poses are converted with :func:`numphot.cvpose.elements_from_cv_pose`. The RANSAC
thresholds are 4 sigma (``INLIER_SIGMAS``) of the simulated image noise: every point
of a blunder-free pair should be an inlier, as a user who knows the noise would set it.
OpenCV and pycolmap are imported only when their methods are used.
"""
from __future__ import annotations

import numpy as np

from numphot.bundle import bundle_relative_orientation
from numphot.cvpose import elements_from_cv_pose, normalized_coordinates
from numphot.orientation import relative_orientation
from numphot.orientation_batch import relative_orientation_batch

__all__ = ["INLIER_SIGMAS", "numphot_single", "numphot_batch", "bundle", "make_opencv",
           "make_pycolmap", "get_method", "METHOD_NOTES", "CV_METHODS"]

#: The methods from computer-vision libraries (optional dependencies).
CV_METHODS = ("opencv", "pycolmap")

#: RANSAC inlier threshold in units of the image noise sigma.
INLIER_SIGMAS = 4.0
#: Pixel size of the pycolmap camera (mm): 1 µm.
PIXEL_MM = 1e-3

METHOD_NOTES = {
    "numphot": "numphot.orientation.relative_orientation (normal stereogram, Molnár 1.2.2; y-parallaxes, unit weights)",
    "numphot batched": "numphot.orientation_batch.relative_orientation_batch (same iteration, all pairs at once)",
    "bundle": "numphot.bundle.bundle_relative_orientation (collinearity, 3n+5 unknowns, scipy least_squares LM, 3-point numerical Jacobian)",
    "opencv": "cv2.findEssentialMat(normalized, K=I, USAC_ACCURATE, prob=0.99999, threshold=4 sigma/c) + cv2.recoverPose",
    "pycolmap": "pycolmap.estimate_relative_pose (LO-RANSAC, max_error=4 sigma) + pycolmap.refine_relative_pose (Ceres, tangent Sampson error)",
}


def numphot_single(left, right, c):
    """Molnár's normal-stereogram orientation of one pair."""
    return relative_orientation(left, right, c).elements


def numphot_batch(L, R, c, *, compute_Qvv=True):
    """All pairs at once; (m, 5) elements and the number that did not converge."""
    b = relative_orientation_batch(L, R, c, compute_Qvv=compute_Qvv, on_failure="nan")
    return b.elements, int(np.count_nonzero(~b.converged))


def bundle(left, right, c):
    """Rigorous collinearity orientation (scipy least_squares)."""
    return bundle_relative_orientation(left, right, c).elements


def make_opencv(sigma, c, *, seed=0):
    """OpenCV's essential-matrix route as a method ``f(left, right, c)``."""
    import cv2

    cv2.setNumThreads(1)
    K = np.eye(3)
    threshold = INLIER_SIGMAS * sigma / c

    def opencv(left, right, c_):
        x1 = normalized_coordinates(left, c_)
        x2 = normalized_coordinates(right, c_)
        cv2.setRNGSeed(int(seed))        # every pair from the same seed: independent of the order
        E, mask = cv2.findEssentialMat(x1, x2, K, method=cv2.USAC_ACCURATE, prob=0.99999,
                                       threshold=threshold)
        if E is None:
            raise ValueError("cv2.findEssentialMat found no essential matrix")
        E = E[:3]                        # several stacked solutions are possible; take the best
        _, Rm, t, _ = cv2.recoverPose(E, x1, x2, K, mask=mask)
        return elements_from_cv_pose(Rm, t.ravel())

    return opencv


def make_pycolmap(sigma, c, *, seed=0):
    """pycolmap's LO-RANSAC + refinement as a method ``f(left, right, c)``."""
    import pycolmap

    f = c / PIXEL_MM
    cam = pycolmap.Camera(model="PINHOLE", width=int(2 * f), height=int(2 * f), params=[f, f, 0.0, 0.0])
    opts = pycolmap.RANSACOptions()
    opts.max_error = INLIER_SIGMAS * sigma / PIXEL_MM
    opts.random_seed = int(seed)
    if hasattr(opts, "num_threads"):
        opts.num_threads = 1

    def to_pixels(xy, c_):
        return normalized_coordinates(xy, c_) * f      # x right, y down, in pixels of 1 µm

    def pycolmap_method(left, right, c_):
        p1, p2 = to_pixels(left, c_), to_pixels(right, c_)
        est = pycolmap.estimate_relative_pose(cam, p1, cam, p2, opts)
        if est is None:
            raise ValueError("pycolmap.estimate_relative_pose failed")
        pose = est["cam2_from_cam1"]
        ref = pycolmap.refine_relative_pose(pose, cam, p1, cam, p2, np.asarray(est["inlier_mask"], bool))
        if ref is not None:
            pose = ref["cam2_from_cam1"]
        return elements_from_cv_pose(pose.rotation.matrix(), np.asarray(pose.translation))

    return pycolmap_method


def get_method(name, sigma, c, *, seed=0):
    """The method ``f(left, right, c)`` called ``name`` (a key of :data:`METHOD_NOTES` but the batch)."""
    if name == "numphot":
        return numphot_single
    if name == "bundle":
        return bundle
    if name == "opencv":
        return make_opencv(sigma, c, seed=seed)
    if name == "pycolmap":
        return make_pycolmap(sigma, c, seed=seed)
    raise ValueError(f"unknown method {name!r}; use numphot, bundle, opencv or pycolmap.")
