"""Input checks of the normal-stereogram formulas and solvers (private).

One place for the validation that :mod:`numphot.stereogram`, :mod:`numphot.orientation`,
:mod:`numphot.molnar_iteration` and :mod:`numphot.orientation_batch` share: point arrays
(shape, NaN/inf, coincident, repeated and collinear points), the principal distance,
``tan_tau``/``tan_nu``, ``tol``/``max_iter`` and the initial angles. Every check raises
a ``ValueError`` or ``TypeError`` that names the argument and says what to give instead.
"""
from __future__ import annotations

import math

import numpy as np

from ._validate import MAGNITUDE_MAX, _not_a_number, finite_number, positive, principal_distance, real_array


#: Points closer than this (mm) in a photograph count as the same point.
COINCIDENT_TOL = 1e-6
#: Two measurements of one point may differ by this much in the other photograph (mm).
REPEAT_TOL = 0.5
#: Smallest/largest singular value of the centred point cloud below this: collinear.
COLLINEAR_RTOL = 1e-6


# ----------------------------------------------------------------------------- checks
def _as_points(value, what):
    if _not_a_number(value):
        raise TypeError(f"{what} must be real numbers, an array of shape (n, 2) in mm; got complex or "
                        "boolean values.")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be numbers, an array of shape (n, 2) in mm.") from None
    return arr


def _point_label(names, i):
    return f"point {names[i]!r}" if names is not None else f"point index {i}"


def _validate(left, right, c, names=None, *, min_points=5):
    left = _as_points(left, "left")
    right = _as_points(right, "right")
    if left.ndim != 2 or left.shape[1] != 2:
        raise ValueError(f"left must be an array of shape (n, 2) of image coordinates (mm); got {left.shape}.")
    if right.shape != left.shape:
        raise ValueError(f"left and right must have the same shape (one row per point in both "
                         f"photographs); got {left.shape} and {right.shape}.")
    n = left.shape[0]
    if names is not None:
        names = tuple(str(s) for s in names)
        if len(names) != n:
            raise ValueError(f"names must name each of the {n} points; got {len(names)} names.")
    c = _c_arg(c)
    # a sum of finite numbers is finite (or overflows): only then look point by point
    for arr, side in ((left, "left"), (right, "right")) if not math.isfinite(left.sum() + right.sum()) else ():
        bad = ~np.isfinite(arr)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            good = int((np.isfinite(left).all(1) & np.isfinite(right).all(1)).sum())
            raise ValueError(
                f"relative orientation needs at least {min_points} points with finite coordinates; "
                f"{_point_label(names, i)} has {'NaN' if np.isnan(arr[i, j]) else 'inf'} in "
                f"{'xy'[j]} of the {side} photograph ({good} of {n} points are finite). "
                "Remove it or measure it again.")
    if n < min_points:
        raise ValueError(f"relative orientation needs at least {min_points} points with finite "
                         f"coordinates; got {n}. Measure more points (Molnár recommends 10-15, "
                         "at least 8 to be able to check them).")
    _check_scale(left, right, c)
    # A point measured twice (as in Molnár's example D) coincides in both photographs and
    # adds redundancy; two points that share a place in one photograph only are a mix-up.
    both = np.array([left, right])                  # (2, n, 2): both photographs in one array
    xs = np.sort(both[:, :, 0], axis=1)
    close = bool((xs[:, 1:] - xs[:, :-1]).min(initial=np.inf) < COINCIDENT_TOL)
    dist = ({side: np.linalg.norm(arr[:, None, :] - arr[None, :, :], axis=-1)
             for arr, side in ((left, "left"), (right, "right"))} if close else None)
    for side, other in (("left", "right"), ("right", "left")) if close else ():
        same = np.triu(dist[side] < COINCIDENT_TOL, k=1)
        mixed = same & (dist[other] > REPEAT_TOL)
        if mixed.any():
            i, j = np.argwhere(mixed)[0]
            raise ValueError(f"{_point_label(names, i)} and {_point_label(names, j)} coincide in the "
                             f"{side} photograph but lie {dist[other][i, j]:.3f} mm apart in the {other} "
                             "one: two ground points cannot share an image point. Check the point "
                             "numbers of these measurements.")
    distinct = n - int(np.triu(dist["left"] < COINCIDENT_TOL, k=1).any(axis=0).sum()) if close else n
    if distinct < min_points:
        raise ValueError(f"the {n} points coincide at only {distinct} distinct places; relative "
                         f"orientation needs at least {min_points} different places (a point measured "
                         "twice adds a check, not geometry). Measure further points.")
    for (lo, hi), side in zip(_spread2(both), ("left", "right"), strict=True):
        if lo <= COLLINEAR_RTOL ** 2 * hi:
            raise ValueError(f"the points are collinear in the {side} photograph; relative orientation "
                             "needs points spread over the model area (e.g. Molnár's 1010 ... 2050 "
                             "in three columns and five rows).")
    return left, right, c, names


#: Plausible range of (largest image coordinate) / c: about 1e-3 ... 20 for real cameras.
SCALE_RANGE = (1e-3, 20.0)


def _check_scale(left, right, c):
    """Image coordinates and ``c`` must be in the same unit (mm): their ratio tells.

    The largest coordinate of a real photograph is a few hundredths to a few times ``c``;
    a ratio below 1e-3 means coordinates in metres with ``c`` in mm, above 20 ``c`` in
    metres with the coordinates in mm.
    """
    r = max(float(np.abs(left).max()), float(np.abs(right).max())) / c
    lo, hi = SCALE_RANGE
    if not lo <= r <= hi:
        unit = "coordinates in metres, c in mm" if r < lo else "c in metres, coordinates in mm"
        raise ValueError(f"the principal distance c = {c:g} and the image coordinates left, right (largest "
                         f"{r * c:.3g}, {r:.1e} times c) are inconsistent in scale ({unit}?). Give both in mm.")


def _spread_xy(x, y):
    """Smallest and largest eigenvalue of the scatter matrix of centred points, closed form.

    ``x``, ``y`` (m, n): stacks of point sets. These are the squared singular values of
    the centred points; the smallest is (nearly) zero for collinear points.
    """
    inv_n = 1.0 / x.shape[1]
    ones = np.ones(x.shape[1])                      # sums over the points as matrix-vector products
    dx = x - ((x @ ones) * inv_n)[:, None]
    dy = y - ((y @ ones) * inv_n)[:, None]
    sxx = (dx * dx) @ ones
    syy = (dy * dy) @ ones
    sxy = (dx * dy) @ ones
    half = 0.5 * (sxx + syy)
    rad = np.sqrt(0.25 * (sxx - syy) ** 2 + sxy ** 2)
    return half - rad, half + rad


def _spread2(both):
    """:func:`_spread_xy` of the two point sets (2, n, 2) of one pair, as plain floats."""
    d = both - both.sum(1, keepdims=True) * (1.0 / both.shape[1])
    out = []
    for (sxx, sxy), (_, syy) in (d.transpose(0, 2, 1) @ d).tolist():
        half = 0.5 * (sxx + syy)
        rad = math.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
        out.append((half - rad, half + rad))
    return out


# ----------------------------------------------------------------------------- formulas
def _split(xy):
    xy = np.asarray(xy, dtype=float)
    return xy[..., 0], xy[..., 1]


def _points_arg(value, name):
    """An image-coordinate argument as a float array (..., n, 2), checked (formula helpers)."""
    arr = real_array(value, name, "array of image coordinates (n, 2) in mm")
    if arr.ndim < 2 or arr.shape[-1] != 2:
        raise ValueError(f"{name} must have shape (n, 2) (one row x, y in mm per point; for one point "
                         f"write [[x, y]]); got shape {arr.shape}.")
    if arr.shape[-2] == 0:
        raise ValueError(f"{name} holds no point (shape {arr.shape}); give at least one row x, y in mm.")
    if not np.all(np.isfinite(arr)):
        i = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(f"{name} contains NaN or inf (at index {tuple(int(k) for k in i)}); remove "
                         "that point or measure it again.")
    if np.abs(arr).max() > MAGNITUDE_MAX:
        raise ValueError(f"{name} has a coordinate above {MAGNITUDE_MAX:g}; give image coordinates in mm.")
    return arr


def _check_formula_input(*, c, **points):
    """Check the image-coordinate arguments (same shape) and the principal distance."""
    arrs = [_points_arg(v, k) for k, v in points.items()]
    names = list(points)
    for k, a in zip(names[1:], arrs[1:], strict=True):
        if a.shape != arrs[0].shape:
            raise ValueError(f"{names[0]} and {k} must have the same shape (one row per point); got "
                             f"{arrs[0].shape} and {a.shape}.")
    return (*arrs, _c_arg(c))


#: Smallest plausible principal distance (mm); below it the formulas overflow.
C_MIN = 1e-3


def _c_arg(c):
    c = principal_distance(c)
    if c < C_MIN:
        raise ValueError(f"the principal distance c = {c:g} mm is not plausible (cameras have c of "
                         "about 10-1000 mm); give c in mm.")
    return c


def _tan(value, name, lead):
    """``tan_tau`` or ``tan_nu``: a number, or one per pair of a stack (shape ``lead``)."""
    what = "number (Bz / Bx, (1.3))" if name == "tan_tau" else "number (By / Bx, (1.4))"
    t = finite_number(value, name, what)
    if np.ndim(t) and np.shape(t) != tuple(lead):
        raise ValueError(f"{name} must be a {what}, or one per pair of a stack (shape {tuple(lead)}); "
                         f"got shape {np.shape(t)}.")
    return t


def _check_tans(tan_tau, tan_nu, lead=()):
    return _tan(tan_tau, "tan_tau", lead), _tan(tan_nu, "tan_nu", lead)


def _finite_result(out, what, hint):
    """Raise a ValueError naming the first point where a formula is undefined (0/0, x/0)."""
    out = np.asarray(out)
    if not np.all(np.isfinite(out)):
        i = np.argwhere(~np.isfinite(out))[0]
        raise ValueError(f"{what} is undefined for point index {tuple(int(k) for k in i)} (its "
                         f"denominator vanishes); {hint}")
    return out


def _check_tol_iter(tol, max_iter):
    """Validate ``tol`` and ``max_iter`` once (clear messages for strings, NaN, negatives)."""
    if isinstance(tol, bool) or not isinstance(tol, (int, float, np.integer, np.floating)):
        raise TypeError(f"tol must be a positive number (radians); got {tol!r} of type {type(tol).__name__}.")
    tol = float(tol)
    if not np.isfinite(tol) or tol <= 0:
        raise ValueError(f"tol must be a positive finite number (radians); got {tol!r}.")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)):
        raise TypeError(f"max_iter must be a positive integer; got {max_iter!r} of type {type(max_iter).__name__}.")
    if max_iter < 1:
        raise ValueError(f"max_iter must be at least 1; got {max_iter}.")
    return tol, int(max_iter)


def _initial_angles(initial, name="initial"):
    if initial is None:
        return np.zeros(3)
    if name != "initial":
        try:
            return _initial_angles(initial)
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"{name}: {exc}") from None
    if isinstance(initial, str):
        raise TypeError(f"initial must be (omega, phi, kappa) in radians, a dict or a result; got the "
                        f"string {initial!r}. Use starts=... to choose named starts.")
    if isinstance(initial, dict):
        try:
            arr = np.array([initial["omega"], initial["phi"], initial["kappa"]], float)
        except KeyError as exc:
            raise ValueError(f"initial needs keys 'omega', 'phi', 'kappa'; {exc} is missing.") from None
        except (TypeError, ValueError):
            raise TypeError(f"initial must hold numbers (radians); got {initial!r}.") from None
    elif hasattr(initial, "omega") and hasattr(initial, "kappa"):
        arr = np.array([initial.omega, initial.phi, initial.kappa], float)
    else:
        try:
            arr = np.asarray(initial, float).ravel()
        except (TypeError, ValueError):
            raise TypeError(f"initial must be (omega, phi, kappa) in radians; got {initial!r}.") from None
        if arr.size not in (3, 5):
            raise ValueError("initial must be (omega, phi, kappa) in radians (optionally followed by "
                             f"tan_tau, tan_nu, which are not needed), a dict or a result; got {initial!r}.")
    if not np.all(np.isfinite(arr[:3])):
        raise ValueError(f"initial must hold finite angles (radians); got {initial!r}.")
    return arr[:3].copy()


def _dist2(pts):
    """Squared distances (k, n, n) between the points of each of k point sets (k, n, 2)."""
    x, y = pts[..., 0], pts[..., 1]
    dx = x[:, :, None] - x[:, None]
    dy = y[:, :, None] - y[:, None]
    dx *= dx
    dy *= dy
    dx += dy
    return dx


def _validate_batch(left, right, c, initial, tol, max_iter, on_failure, cond_limit):
    for arr, side in ((left, "left"), (right, "right")):
        if _not_a_number(arr):
            raise TypeError(f"{side} must be real numbers, arrays of shape (m, n, 2) in mm; got complex or "
                            "boolean values.")
    try:
        left = np.asarray(left, float)
        right = np.asarray(right, float)
    except (TypeError, ValueError):
        raise ValueError("left and right must be numbers, arrays of shape (m, n, 2) in mm.") from None
    if left.ndim != 3 or left.shape[-1] != 2:
        raise ValueError(f"left must have shape (m, n, 2) (m pairs of n points, mm); got {left.shape}.")
    if right.shape != left.shape:
        raise ValueError(f"left and right must have the same shape; got {left.shape} and {right.shape}.")
    m, n, _ = left.shape
    c = _c_arg(c)
    tol, max_iter = _check_tol_iter(tol, max_iter)
    cond_limit = positive(cond_limit, "cond_limit")
    if on_failure not in ("raise", "nan"):
        raise ValueError(f"on_failure must be 'raise' or 'nan'; got {on_failure!r}.")
    if n < 5:
        raise ValueError(f"relative orientation needs at least 5 points per pair; got {n}.")
    ones = np.ones(2 * n)
    bad = ~np.isfinite(left.reshape(m, -1) @ ones + right.reshape(m, -1) @ ones)   # NaN/inf propagate
    if bad.any():
        bad &= ~(np.isfinite(left).all((1, 2)) & np.isfinite(right).all((1, 2)))
    if bad.any():
        raise ValueError(f"left or right: pairs {np.flatnonzero(bad)[:10].tolist()} contain NaN/inf "
                         "coordinates; remove those points or pairs.")
    if m:
        ratio = np.maximum(np.abs(left).max((1, 2)), np.abs(right).max((1, 2))) / c
        off = (ratio < SCALE_RANGE[0]) | (ratio > SCALE_RANGE[1])
        if off.any():
            k = int(np.flatnonzero(off)[0])
            try:
                _check_scale(left[k], right[k], c)
            except ValueError as exc:
                raise ValueError(f"pair {k}: {exc}") from None
    for arr, side in ((left, "left"), (right, "right")):
        # collinear points: smallest/largest singular value of the centred points, as for one pair
        lo, hi = _spread_xy(arr[..., 0], arr[..., 1])
        col = lo <= COLLINEAR_RTOL ** 2 * hi
        if col.any():
            raise ValueError(f"the points of pairs {np.flatnonzero(col)[:10].tolist()} are collinear in "
                             f"the {side} photograph; relative orientation needs points spread over the "
                             "model area (e.g. Molnár's 1010 ... 2050 in three columns and five rows).")
    # points that coincide in one photograph but not in the other (a mix-up of point numbers),
    # and points measured twice (a check, but not a new place)
    tri = np.triu(np.ones((n, n), bool), 1)
    tol2, rep2 = COINCIDENT_TOL ** 2, REPEAT_TOL ** 2
    # candidates: two x coordinates closer than the tolerance (sorted neighbours)
    cand = np.zeros(m, bool)
    for arr in (left, right):
        gaps = np.diff(np.sort(arr[..., 0], axis=1), axis=1) < COINCIDENT_TOL
        if gaps.any():
            cand |= gaps.any(1)
    cand = np.flatnonzero(cand)
    for s0 in range(0, cand.size, 2048):
        sl = cand[s0:s0 + 2048]
        dl, dr = (_dist2(arr[sl]) for arr in (left, right))
        same_l, same_r = (dl < tol2) & tri, (dr < tol2) & tri
        if not (same_l.any() or same_r.any()):
            continue
        mixed = (same_l & (dr > rep2)) | (same_r & (dl > rep2))
        if mixed.any():
            k = int(sl[np.flatnonzero(mixed.any((1, 2)))[0]])
            raise ValueError(f"pair {k}: two points coincide in one photograph but lie more than "
                             f"{REPEAT_TOL} mm apart in the other; two ground points cannot share an "
                             "image point. Check the point numbers of these measurements.")
        rep = same_l.any(axis=1).sum(axis=1)
        few = n - rep < 5
        if few.any():
            k = int(np.flatnonzero(few)[0])
            raise ValueError(f"pair {int(sl[k])}: the {n} points coincide at only {n - rep[k]} distinct "
                             "places; relative orientation needs at least 5 different places (a point "
                             "measured twice adds a check, not geometry).")
    if initial is None:
        q0 = np.zeros((m, 3))
    else:
        try:
            q0 = np.broadcast_to(np.asarray(initial, float), (m, 3)).copy()
        except (TypeError, ValueError):
            raise TypeError(f"initial must be (omega, phi, kappa) or (m, 3) in radians; got {initial!r}.") from None
        if not np.all(np.isfinite(q0)):
            raise ValueError("initial must hold finite angles (radians).")
    return left, right, c, tol, max_iter, cond_limit, q0
