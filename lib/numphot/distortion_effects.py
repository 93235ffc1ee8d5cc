"""What radial distortion does to relative orientation (chapter 11; Hallert 4, Molnár App. I).

The y-parallaxes that the distortion (I.5) of a lens causes in Hallert's
orientation points (:func:`distortion_y_parallaxes`), and the orientation errors
they cause in Hallert's y-parallax solution and in Molnár's normal-stereogram
orientation (:func:`distortion_orientation_errors`).  Units: mm and radians.
"""
from __future__ import annotations

import numpy as np

from numphot._validate import names_arg, positive_lengths
from numphot.systematic import add_radial_distortion, correct_radial_distortion, image_error_hook

__all__ = ["distortion_y_parallaxes", "hallert_to_molnar_name", "distortion_orientation_errors"]


def distortion_y_parallaxes(b, d, c, names=("11", "13", "31", "33", "51", "53"), **coefficients):
    """y-parallaxes that radial distortion causes in Hallert's orientation points.

    A vertical normal pair (base ``b`` along x, principal distance ``c``, photo
    scale) over flat ground: point ``"rc"`` (row r = 1..5 at ``y = d, d/2, 0, -d/2, -d``,
    column c = 1, 2, 3 at ``x = 0, b/2, b``) is imaged at ``(x, y)`` in the left and at
    ``(x - b, y)`` in the right photograph.  The lens moves both images by its
    distortion (the negative of the correction (I.5)); the y-parallax is
    ``p = y'' - y'`` (right minus left, mm): the convention of :mod:`numphot.parallax`,
    where moving the right projection centre by ``+dby`` gives ``p = -dby``.  With it
    Hallert's six-point ``dphi`` and ``dbz`` equal Molnár's ``phi`` and ``Bz`` of the
    same distorted pair (chapter 11).

    Parameters
    ----------
    b, d, c : float
        Base, half model width, principal distance (mm).
    names : sequence of str
        Hallert point names.
    **coefficients
        Of :func:`radial_distortion_correction` (e.g. ``c3=-3e-9``).

    Returns
    -------
    dict
        Point name -> y-parallax (mm).

    Examples
    --------
    >>> p = distortion_y_parallaxes(90.0, 80.0, 152.0, c3=-3e-9)
    >>> {k: round(v * 1000, 2) for k, v in p.items()}   # micrometres
    {'11': 1.94, '13': -1.94, '31': 0.0, '33': 0.0, '51': -1.94, '53': 1.94}
    """
    b, d = positive_lengths(b=b, d=d)
    names = names_arg(names)
    rows = {"1": 1.0, "2": 0.5, "3": 0.0, "4": -0.5, "5": -1.0}
    cols = {"1": 0.0, "2": 0.5, "3": 1.0}
    for n in names:
        if len(str(n)) != 2 or str(n)[0] not in rows or str(n)[1] not in cols:
            raise ValueError(f"unknown Hallert point {n!r}; use names '11' ... '53'.")
    xy = np.array([[cols[str(n)[1]] * b, rows[str(n)[0]] * d] for n in names])
    left = add_radial_distortion(xy, **coefficients)
    right = add_radial_distortion(xy - [b, 0.0], **coefficients)
    return {str(n): float(v) + 0.0 for n, v in zip(names, right[:, 1] - left[:, 1], strict=True)}


def hallert_to_molnar_name(name):
    """Molnár's number of one of Hallert's points: ``"11" -> "1010"``, ``"12" -> "1011"``, ``"13" -> "2010"``.

    Examples
    --------
    >>> [hallert_to_molnar_name(n) for n in ("11", "32", "53")]
    ['1010', '1031', '2050']
    """
    n = str(name)
    if len(n) != 2 or n[0] not in "12345" or n[1] not in "123":
        raise ValueError(f"name {name!r} is no Hallert point; use names '11' ... '53'.")
    r, col = int(n[0]), n[1]
    return str({"1": 1010, "2": 1011, "3": 2010}[col] + 10 * (r - 1))


def distortion_orientation_errors(b=90.0, d=80.0, c=152.0, *, names=("11", "13", "31", "33", "51", "53"),
                                  **coefficients):
    """Errors of relative orientation caused by radial distortion, by Hallert's and Molnár's method.

    Hallert (section 4): the y-parallaxes that the distortion causes
    (:func:`distortion_y_parallaxes`) are absorbed mainly by ``phi`` and ``bz``.  Here
    both methods see the same vertical pair over flat ground:

    * Hallert: :func:`numphot.parallax.relative_orientation` of the distortion
      y-parallaxes (six points: his closed forms (1)-(5));
    * Molnár: :func:`numphot.orientation.relative_orientation` of the simulated
      distorted pair minus that of the undistorted pair, same points.

    Returns
    -------
    dict
        ``"hallert"`` and ``"molnar"``: dicts ``omega, phi, kappa`` (rad), ``by, bz`` (mm,
        Molnár's ``tan_nu b``, ``tan_tau b``); ``"names"`` (Molnár numbers);
        ``"model_error"``: (n, 3) model coordinates of the distorted pair minus the
        truth (mm), ``"model_error_corrected"``: the same after correcting the images
        with (I.5).

    Examples
    --------
    >>> e = distortion_orientation_errors(c3=-3e-9)
    >>> round(e["hallert"]["phi"] * 1e6, 1), round(e["molnar"]["phi"] * 1e6, 1)
    (-82.1, -82.1)
    """
    from numphot import parallax
    from numphot.orientation import relative_orientation
    from numphot.stereogram import model_coordinates
    from numphot.simulate import pair

    names = tuple(str(n) for n in names)
    p = distortion_y_parallaxes(b, d, c, names=names, **coefficients)
    H = parallax.relative_orientation(p, b, d, c)
    mnames = [hallert_to_molnar_name(n) for n in names]
    kw = dict(names=mnames, b=b, d=d, c=c, omega=0.0, phi=0.0, kappa=0.0, By=0.0, Bz=0.0, terrain="flat", seed=0)
    p0 = pair(**kw)
    p1 = pair(image_error=image_error_hook(distortion=coefficients), **kw)
    r0 = relative_orientation(p0.left, p0.right, c)
    r1 = relative_orientation(p1.left, p1.right, c)
    e = r1.elements - r0.elements
    X1 = model_coordinates(r1, p1.left, p1.right, c, Bx=b)
    left_c = correct_radial_distortion(p1.left, **coefficients)
    right_c = correct_radial_distortion(p1.right, **coefficients)
    rc = relative_orientation(left_c, right_c, c)
    Xc = model_coordinates(rc, left_c, right_c, c, Bx=b)
    return {
        "hallert": {"omega": float(H.domega), "phi": float(H.dphi), "kappa": float(H.dkappa),
                    "by": float(H.dby), "bz": float(H.dbz)},
        "molnar": {"omega": float(e[0]), "phi": float(e[1]), "kappa": float(e[2]),
                   "by": float(e[4] * b), "bz": float(e[3] * b)},
        "names": mnames,
        "model_error": X1 - p0.ground,
        "model_error_corrected": Xc - p0.ground,
    }
