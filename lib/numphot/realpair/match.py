"""Corresponding points measured automatically: SIFT matches and correlation refinement (chapter 16).

- :func:`match_sift` -- scikit-image's SIFT keypoints of both photographs, matched by their
  descriptors (mutual nearest neighbours with Lowe's ratio test), one match per place;
- :func:`refine_by_correlation` -- least-squares-free sub-pixel refinement of the right
  point by normalized cross-correlation around it, with a parabola through the peak;
- :func:`read_matches`, :func:`write_matches` -- the stored matches
  (``numphot/data/realpair/matches.csv``) that the chapter reads because SIFT on the
  whole pair takes longer than a chapter cell may (``tools/make_realpair_matches.py``
  writes the file).

Positions are pixel ``(row, column)``; :func:`numphot.realpair.load.image_coordinates`
turns them into image coordinates.
"""
from __future__ import annotations

import csv
from importlib import resources

import numpy as np

from numphot._validate import count, real_array
from numphot.realpair.load import _rows_cols

__all__ = ["match_sift", "refine_by_correlation", "read_matches", "write_matches", "MATCHES_FILE"]

#: The stored matches, inside the package.
MATCHES_FILE = "realpair/matches.csv"


def _unique_places(left_rc, right_rc, distance):
    """Keep, among matches sharing a keypoint place in either photograph, the best one."""
    order = np.argsort(distance, kind="stable")
    keep = np.zeros(len(order), dtype=bool)
    seen_l, seen_r = set(), set()
    for i in order:
        kl = tuple(np.round(left_rc[i], 3))
        kr = tuple(np.round(right_rc[i], 3))
        if kl in seen_l or kr in seen_r:
            continue
        seen_l.add(kl)
        seen_r.add(kr)
        keep[i] = True
    return np.flatnonzero(keep)


def _image(img, name):
    """A grey image: a real 2-D array of at least 3 x 3 finite pixels (TypeError/ValueError naming it)."""
    arr = real_array(img, name, "grey image (2-D array)")
    if arr.ndim != 2 or min(arr.shape) < 3:
        raise ValueError(f"{name} must be a 2-D grey image of at least 3 x 3 pixels; got shape {arr.shape}. "
                         "Convert colour images with skimage.color.rgb2gray.")
    if not np.all(np.isfinite(arr)) or np.abs(arr).max() > 1e12:
        raise ValueError(f"{name} has NaN, inf or values above 1e12; give a finite grey image (e.g. 0 ... 1).")
    return arr


def match_sift(left, right, *, max_ratio=0.8):
    """Match SIFT keypoints of two grey images (scikit-image), one match per keypoint place.

    Keypoints and 128-element descriptors come from ``skimage.feature.SIFT``; two
    keypoints are matched when each is the other's nearest descriptor (``cross_check``)
    and the nearest is clearly nearer than the second (distance ratio below
    ``max_ratio``, Lowe's test). SIFT gives several orientations to one place; of
    matches that share a place in either photograph only the one with the smallest
    descriptor distance is kept (a point cannot have two partners). Nothing else is
    filtered: the mismatches are left for the orientation to find. Deterministic
    (SIFT has no random step).

    Parameters
    ----------
    left, right : ndarray (rows, cols)
        Grey images.
    max_ratio : float
        Lowe's ratio in (0, 1].

    Returns
    -------
    left_rc, right_rc : ndarray (n, 2)
        Sub-pixel keypoint positions (row, column) in px, sorted by left row, then column.

    Raises
    ------
    ValueError
        If an image is not 2-D or ``max_ratio`` is not in (0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> from skimage import data
    >>> img = data.camera()[::2, ::2] / 255.0
    >>> shifted = np.roll(img, 3, axis=1)
    >>> L, R = match_sift(img, shifted)
    >>> bool(np.median(R[:, 1] - L[:, 1]) == 3.0)
    True
    """
    from skimage.feature import SIFT, match_descriptors

    for name, img in (("left", left), ("right", right)):
        _image(img, name)
        if np.ndim(img) != 2:
            raise ValueError(f"{name} must be a 2-D grey image; got shape {np.shape(img)}. "
                             "Convert colour images with skimage.color.rgb2gray.")
    if not 0 < max_ratio <= 1:
        raise ValueError(f"max_ratio must be in (0, 1]; got {max_ratio}.")
    found = []
    for name, img in (("left", left), ("right", right)):
        sift = SIFT()
        try:
            sift.detect_and_extract(np.asarray(img, dtype=float))
        except RuntimeError as exc:           # no keypoint at all: a flat or empty image
            raise ValueError(f"{name}: {exc}") from None
        found.append((sift.positions, sift.descriptors))
    (pl, dl), (pr, dr) = found
    m = match_descriptors(dl, dr, cross_check=True, max_ratio=max_ratio)
    L, R = pl[m[:, 0]], pr[m[:, 1]]
    dist = np.linalg.norm(dl[m[:, 0]].astype(float) - dr[m[:, 1]].astype(float), axis=1)
    keep = _unique_places(L, R, dist)
    L, R = L[keep], R[keep]
    order = np.lexsort((L[:, 1], L[:, 0]))
    return L[order], R[order]


def _ncc(a, b):
    a = a - a.mean()
    b = b - b.mean()
    den = np.sqrt((a * a).sum() * (b * b).sum())
    return float((a * b).sum() / den) if den > 0 else np.nan


def _parabola(cm, c0, cp):
    den = cm - 2.0 * c0 + cp
    return 0.0 if den >= 0 else 0.5 * (cm - cp) / den


def refine_by_correlation(left, right, left_rc, right_rc, *, half=5, search=2):
    """Refine matches to sub-pixel by normalized cross-correlation (NCC) in the right image.

    The left point is moved to its nearest pixel centre and a window of
    ``(2 half + 1)^2`` pixels around it is the template. It is correlated with the right
    image at every whole-pixel shift within ``+-search`` px of the right point (rounded);
    a parabola through the best NCC value and its two neighbours, in rows and in columns
    separately, gives the sub-pixel position of the peak. A peak on the border of the
    search area, or a window leaving an image, leaves the match as it was (its
    correlation is returned as NaN).

    Parameters
    ----------
    left, right : ndarray
        Grey images.
    left_rc, right_rc : array_like (n, 2)
        Matches (row, column) in px, e.g. from :func:`match_sift`.
    half, search : int
        Half window size and search radius in px (positive).

    Returns
    -------
    left_rc, right_rc : ndarray (n, 2)
        Refined positions (left at whole pixels where refined).
    ncc : ndarray (n,)
        Correlation at the peak, NaN where the match was left as it was.

    Examples
    --------
    >>> import numpy as np
    >>> yy, xx = np.mgrid[0:40, 0:40]
    >>> img = np.exp(-((yy - 20) ** 2 + (xx - 20) ** 2) / 20.0)
    >>> shifted = np.exp(-((yy - 20) ** 2 + (xx - 17.6) ** 2) / 20.0)
    >>> L, R, r = refine_by_correlation(img, shifted, [[20.0, 20.0]], [[20.0, 18.0]])
    >>> round(float(R[0, 1]), 1), bool(r[0] > 0.9)
    (17.6, True)
    """
    half, search = count(half, "half", 1, 1000), count(search, "search", 1, 1000)
    left, right = _image(left, "left"), _image(right, "right")
    L = _rows_cols(left_rc, "left_rc").copy()
    R = _rows_cols(right_rc, "right_rc").copy()
    if L.shape != R.shape or L.ndim != 2 or L.shape[1] != 2:
        raise ValueError(f"left_rc and right_rc must both be (n, 2); got {L.shape} and {R.shape}.")
    ncc = np.full(len(L), np.nan)
    rows, cols = left.shape
    span = half + search + 1
    for i in range(len(L)):
        r0, c0 = np.rint(L[i]).astype(int)
        r1, c1 = np.rint(R[i]).astype(int)
        if not (half <= r0 < rows - half and half <= c0 < cols - half
                and span <= r1 < rows - span and span <= c1 < cols - span):
            continue
        tpl = left[r0 - half:r0 + half + 1, c0 - half:c0 + half + 1]
        k = 2 * search + 1
        grid = np.full((k + 2, k + 2), np.nan)
        for a in range(-search - 1, search + 2):
            for b in range(-search - 1, search + 2):
                win = right[r1 + a - half:r1 + a + half + 1, c1 + b - half:c1 + b + half + 1]
                grid[a + search + 1, b + search + 1] = _ncc(tpl, win)
        inner = grid[1:-1, 1:-1]
        if np.all(np.isnan(inner)):
            continue
        a, b = np.unravel_index(np.nanargmax(inner), inner.shape)
        if a in (0, k - 1) or b in (0, k - 1):
            continue
        ga, gb = a + 1, b + 1
        da = _parabola(grid[ga - 1, gb], grid[ga, gb], grid[ga + 1, gb])
        db = _parabola(grid[ga, gb - 1], grid[ga, gb], grid[ga, gb + 1])
        L[i] = (r0, c0)
        R[i] = (r1 + a - search + da, c1 + b - search + db)
        ncc[i] = grid[ga, gb]
    return L, R, ncc


def write_matches(path, left_rc, right_rc):
    """Write matches as CSV (``row_left, col_left, row_right, col_right`` in px, 3 decimals).

    Examples
    --------
    >>> import io, numpy as np
    >>> buf = io.StringIO()
    >>> write_matches(buf, np.array([[1.0, 2.0]]), np.array([[1.0, 0.5]]))
    >>> buf.getvalue().splitlines()[1]
    '1.000,2.000,1.000,0.500'
    """
    L, R = _rows_cols(left_rc, "left_rc"), _rows_cols(right_rc, "right_rc")
    if L.shape != R.shape:
        raise ValueError(f"left_rc and right_rc must both be (n, 2); got {L.shape} and {R.shape}.")
    if not hasattr(path, "write") and not isinstance(path, (str, bytes)) and not hasattr(path, "__fspath__"):
        raise TypeError(f"path must be a file name or an open text file; got {path!r}.")

    def _write(fh):
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["row_left", "col_left", "row_right", "col_right"])
        for (a, b), (c, d) in zip(L, R, strict=True):
            w.writerow([f"{a:.3f}", f"{b:.3f}", f"{c:.3f}", f"{d:.3f}"])

    if hasattr(path, "write"):
        _write(path)
    else:
        with open(path, "w", encoding="utf-8", newline="") as fh:
            _write(fh)


def read_matches(path=None):
    """Read matches written by :func:`write_matches`; default: the stored matches of the chapter.

    Returns
    -------
    left_rc, right_rc : ndarray (n, 2)
        (row, column) in px.

    Examples
    --------
    >>> L, R = read_matches()
    >>> L.shape == R.shape and L.shape[0] > 500
    True
    """
    if path is None:
        text = resources.files("numphot.data").joinpath(MATCHES_FILE).read_text(encoding="utf-8")
    else:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    arr = np.loadtxt(text.splitlines(), delimiter=",", skiprows=1, ndmin=2)
    return arr[:, :2].copy(), arr[:, 2:].copy()
