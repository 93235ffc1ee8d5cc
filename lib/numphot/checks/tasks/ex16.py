"""Exercise 16 · a real stereo pair: the right half of the Motorcycle pair, cropped, another rotation.

Task 1 hands over the matches in the pixels of two crops (the calibration is of the whole images), so
``image_coordinates`` of the crops' pixels is wrong by the crops' origins; task 2 counts the mismatches
at a threshold the student derives from the errors themselves (three robust standard deviations) and
asks for what no count of the library returns: how many matches that threshold adds to the 2 px
mismatches, and the share of its mismatches that are wrong along the base only.
"""
from functools import lru_cache

import numpy as np

from numphot.checks._core import Expect, Mistake, register
from numphot.realpair.detect import detect, turn_right
from numphot.realpair.load import CALIBRATION as K
from numphot.realpair.load import image_coordinates, load_pair
from numphot.realpair.match import read_matches
from numphot.realpair.truth import classify

#: The part of the pair (columns of the left image) and the rotation of the exercise.
FIRST_COLUMN = 370
ROTATION = (-0.04, 0.03, -0.06)
#: (row, column) of the first pixel of each crop in the whole image, px.
LEFT_CROP = (0, 370)
RIGHT_CROP = (0, 20)
#: Task 2's threshold: this many robust standard deviations (1.4826 x median) of max(|ex|, |ey|).
K_SIGMA = 3.0
MAD_TO_SIGMA = 1.4826


def _counts(t, threshold):
    m = np.maximum(np.abs(t.ex), np.abs(t.ey))
    bad = m > threshold
    return int(bad.sum()), int((bad & (np.abs(t.ey) <= threshold)).sum()), int((bad & (np.abs(t.ey) > threshold)).sum())


@lru_cache(maxsize=1)
def _data():
    pair = load_pair()
    L, R = read_matches()
    part = L[:, 1] >= FIRST_COLUMN
    L, R = L[part], R[part]
    keep = classify(pair.disparity, L, R).has_truth
    L, R = L[keep], R[keep]
    return pair, L, R, classify(pair.disparity, L, R)


@register("16.1")
def _t1():
    _, L, R, _ = _data()
    left, right = image_coordinates(L), image_coordinates(R, "right")
    Lc, Rc = L - np.array(LEFT_CROP), R - np.array(RIGHT_CROP)
    no_dx = np.column_stack([R[:, 1] - K.col0, K.row0 - R[:, 0]])
    return {
        "left": Expect(left, "array", atol=1e-9, mistakes=(
            Mistake(np.column_stack([L[:, 1] - K.col0, L[:, 0] - K.row0]),
                    "y grows upwards in the image frame, while rows count downwards: y = row0 - row."),
            Mistake(np.column_stack([L[:, 0] - K.row0, L[:, 1] - K.col0]),
                    "the columns are swapped: x comes from the pixel column, y from the row."),
            Mistake(image_coordinates(Lc),
                    "the calibration is of the whole image: in the crop's pixels the principal point lies at "
                    "col0 - 370 (a crop moves the origin of the pixels, not the camera)."),
        )),
        "right": Expect(right, "array", atol=1e-9, mistakes=(
            Mistake(no_dx, "the right camera's principal point lies dx further right: x'' = col - col0 - dx."),
            Mistake(np.column_stack([R[:, 1] - K.col0 + K.dx, K.row0 - R[:, 0]]),
                    "dx has the wrong sign: subtract it (the right principal point is at col0 + dx)."),
            Mistake(image_coordinates(Rc, "right"),
                    "the calibration is of the whole image: in the right crop's pixels the principal point lies at "
                    "col0 + dx - 20 (a crop moves the origin of the pixels, not the camera)."),
            Mistake(image_coordinates(Rc + np.array(LEFT_CROP), "right"),
                    "the right image was cropped from column 20, not 370: undo each crop with its own origin."),
        )),
    }


@register("16.2")
def _t2():
    _, _, _, t = _data()
    m = np.maximum(np.abs(t.ex), np.abs(t.ey))
    n_bad, n_x, n_y = _counts(t, K_SIGMA * MAD_TO_SIGMA * np.median(m))
    d_bad, d_x, _ = _counts(t, 2.0)                                 # the library's default threshold
    r_bad, r_x, _ = _counts(t, K_SIGMA * np.median(m))              # the median taken for a standard deviation
    e_bad, e_x, _ = _counts(t, K_SIGMA * MAD_TO_SIGMA * np.median(np.abs(t.ex)))   # the scatter of ex alone
    raw = "the median is not a standard deviation: multiply it by 1.4826 before taking three of them."
    ex_only = "the scatter is that of max(|ex|, |ey|), the quantity the threshold is applied to, not of ex alone."
    return {
        "n_added": Expect(n_bad - d_bad, "int", mistakes=(
            Mistake(n_bad, "that is every mismatch at t; count only those the 2 px threshold calls correct."),
            Mistake(d_bad, "that is the number of mismatches at 2 px; count the matches t adds to them."),
            Mistake(r_bad - d_bad, raw), Mistake(e_bad - d_bad, ex_only),
        )),
        "share_x_only": Expect(n_x / n_bad, unit="fraction", mistakes=(
            Mistake(n_y / n_bad, "that is the share of the mismatches across the base (|ey| > t); take the others."),
            Mistake(d_x / d_bad, "that is the share at the library's 2 px; the task's threshold is "
                                 "t = 3 x 1.4826 x median(max(|ex|, |ey|))."),
            Mistake(n_x / (n_bad - d_bad), "divide by all mismatches at t, not by those t adds."),
            Mistake(r_x / r_bad, raw), Mistake(e_x / e_bad, ex_only),
        )),
    }


@register("16.3")
def _t3():
    _, L, R, t = _data()
    left = image_coordinates(L)
    right = turn_right(image_coordinates(R, "right"), K.c, *ROTATION)
    det = detect(left, right, K.c, "data snooping")
    tp = int((det.rejected & t.mismatch).sum())
    precision, recall = tp / det.rejected.sum(), tp / t.mismatch.sum()
    err = np.abs(det.orientation.elements[:3] - np.array(ROTATION)).max() * 1e3
    return {
        "precision": Expect(precision, rtol=1e-9, mistakes=(
            Mistake(recall, "that is the recall: precision divides by the number of rejected matches."),)),
        "recall": Expect(recall, rtol=1e-9, mistakes=(
            Mistake(precision, "that is the precision: recall divides by the number of true mismatches."),)),
        "error_mrad": Expect(err, rtol=1e-6, mistakes=(
            Mistake(err / 1e3, "give the error in mrad (multiply radians by 1000)."),)),
    }
