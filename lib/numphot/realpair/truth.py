"""Every match classified against the ground truth: disparity and scan line (chapter 16).

The pair is rectified: an object point seen at ``(row, col)`` in the left image lies
in the right image at ``(row, col - d)`` with ``d`` the ground-truth disparity of that
left pixel. A match's *error* is therefore

* ``ex = col_right - (col_left - d)`` -- along the base (an error of the x-parallax,
  i.e. of the depth), and
* ``ey = row_right - row_left`` -- across the base (an error of the y-parallax: the
  scan line).

The ground truth (Scharstein et al. 2014, structured light) is given to a fraction of
a pixel at full resolution; after down-sampling by 4 one disparity value averages 16
full-resolution pixels, and at a depth edge that average belongs to neither surface.
A match is a **mismatch** when ``max(|ex|, |ey|)`` exceeds a threshold (default
``THRESHOLD = 2 px``, see :func:`classify`), **without truth** when the disparity of the
four pixels around it is not all known (occlusions, the image border), and
**correct** otherwise.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from numphot._validate import real_array, real_number
from numphot.realpair.load import _rows_cols

__all__ = ["THRESHOLD", "MatchTruth", "true_disparity", "classify"]

#: Default threshold (px) between a correct match and a mismatch.
THRESHOLD = 2.0


def true_disparity(disparity, left_rc):
    """Ground-truth disparity at sub-pixel left positions (bilinear), NaN without truth.

    NaN when any of the four pixels that the interpolation uses has no truth or lies
    outside the image: near a gap of the map the value would mix a surface with its
    occluded background.

    Parameters
    ----------
    disparity : ndarray (rows, cols)
        Ground-truth disparity of the left image (px), NaN where unknown.
    left_rc : array_like (n, 2)
        (row, column) in the left image, px.

    Returns
    -------
    ndarray (n,)
        px.

    Examples
    --------
    >>> import numpy as np
    >>> disp = np.add.outer(np.zeros(5), np.arange(5.0))   # d = column
    >>> disp[0, 0] = np.nan
    >>> true_disparity(disp, [[2.0, 2.25], [0.5, 0.5]])
    array([2.25,  nan])
    """
    disp = real_array(disparity, "disparity", "disparity map (2-D, px; NaN where unknown)")
    rc = _rows_cols(left_rc, "left_rc")
    if disp.ndim != 2:
        raise ValueError(f"disparity must be a 2-D map; got shape {disp.shape}.")
    if rc.ndim != 2 or rc.shape[1] != 2:
        raise ValueError(f"left_rc must be (n, 2) of (row, column); got shape {rc.shape}.")
    rows, cols = disp.shape
    out = np.full(len(rc), np.nan)
    for i, (r, c) in enumerate(rc):
        ra, ca = int(np.floor(r)), int(np.floor(c))
        if not (0 <= ra < rows - 1 and 0 <= ca < cols - 1):
            continue
        q = disp[ra:ra + 2, ca:ca + 2]
        if not np.all(np.isfinite(q)):
            continue
        fr, fc = r - ra, c - ca
        out[i] = ((1 - fr) * (1 - fc) * q[0, 0] + (1 - fr) * fc * q[0, 1]
                  + fr * (1 - fc) * q[1, 0] + fr * fc * q[1, 1])
    return out


@dataclass(frozen=True)
class MatchTruth:
    """What the ground truth says about each match.

    Attributes
    ----------
    d : ndarray (n,)
        Ground-truth disparity at the left point (px), NaN without truth.
    ex, ey : ndarray (n,)
        Error along the base (x-parallax) and across it (y-parallax, the scan line), px.
    has_truth, correct, mismatch : ndarray of bool (n,)
        ``correct`` and ``mismatch`` are False where ``has_truth`` is False.
    y_visible : ndarray of bool (n,)
        Mismatches with ``|ey| > threshold``: a test of y-parallaxes can see them. The
        other mismatches are wrong along the base only.
    threshold : float
    """

    d: np.ndarray
    ex: np.ndarray
    ey: np.ndarray
    has_truth: np.ndarray
    correct: np.ndarray
    mismatch: np.ndarray
    y_visible: np.ndarray
    threshold: float

    def counts(self) -> dict:
        """Numbers of matches: all, without truth, correct, mismatches, of them y-visible."""
        return {"matches": int(len(self.d)), "no_truth": int((~self.has_truth).sum()),
                "correct": int(self.correct.sum()), "mismatches": int(self.mismatch.sum()),
                "y_visible": int(self.y_visible.sum()),
                "x_only": int((self.mismatch & ~self.y_visible).sum())}


def classify(disparity, left_rc, right_rc, *, threshold=THRESHOLD) -> MatchTruth:
    """Classify matches as correct or mismatch against the ground truth (module docstring).

    The threshold: correct SIFT matches scatter by a few tenths of a pixel about the
    truth (chapter 16 prints the median and RMS), the interpolated truth itself by less
    away from depth edges; 2 px is several times that scatter, so a match beyond it is
    wrong, not imprecise. The errors of the mismatches are spread from about a pixel to
    tens of pixels, so the count depends on the threshold; chapter 16 shows how.

    Parameters
    ----------
    disparity : ndarray
        Ground-truth disparity map of the left image (px).
    left_rc, right_rc : array_like (n, 2)
        Matches (row, column), px.
    threshold : float
        px, > 0.

    Returns
    -------
    MatchTruth

    Examples
    --------
    >>> import numpy as np
    >>> disp = np.full((20, 20), 3.0)
    >>> t = classify(disp, [[5.0, 10.0], [5.0, 10.0], [5.0, 10.0]],
    ...              [[5.2, 7.1], [5.0, 1.0], [9.0, 7.0]])
    >>> t.correct.tolist(), t.mismatch.tolist(), t.y_visible.tolist()
    ([True, False, False], [False, True, True], [False, False, True])
    """
    threshold = real_number(threshold, "threshold", "number of pixels", positive=True)
    L = _rows_cols(left_rc, "left_rc")
    R = _rows_cols(right_rc, "right_rc")
    if L.shape != R.shape:
        raise ValueError(f"left_rc and right_rc must have the same shape; got {L.shape} and {R.shape}.")
    d = true_disparity(disparity, L)
    ex = R[:, 1] - (L[:, 1] - d)
    ey = R[:, 0] - L[:, 0]
    has = np.isfinite(d)
    bad = has & (np.maximum(np.abs(np.where(has, ex, 0.0)), np.abs(ey)) > threshold)
    return MatchTruth(d, ex, ey, has, has & ~bad, bad, bad & (np.abs(ey) > threshold), threshold)
