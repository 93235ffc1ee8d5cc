"""The one sign convention of the Hallert chapters (02–06): row 1 at ``y = -d``.

Hallert prints no figure we can read, so the frame is fixed by the printed
formulas themselves.  Under this frame *every* printed formula holds as
printed: the orientation (1)–(10), the corrections of a model (11)–(14) and
the corrections of a strip's models (34)–(36).

The frame
---------
* ``x`` along the base, ``0 <= x <= b`` (column 1, 2, 3 at ``x = 0, b/2, b``);
* ``y`` across it, ``-d <= y <= d``, **row 1 at y = -d** (rows 1 … 5 at
  ``y = -d, -d/2, 0, d/2, d``); ``z`` up, ground at ``z = 0``, both projection
  centres at height ``h``; a right-handed frame;
* the y-parallax is ``p = y'' - y'`` (right ray minus left ray), and the five
  elements ``(dby, dbz, dkappa, dphi, domega)`` enter it as

  .. math::

      p = -db_y + \\frac{y}{h}\\,db_z + (b - x)\\,d\\kappa
          + \\frac{(b - x)\\,y}{h}\\,d\\varphi + h\\Big(1 + \\frac{y^2}{h^2}\\Big)\\,d\\omega .

For the named points this is exactly the design matrix of
:func:`numphot.parallax.design_matrix` (which writes the same rows with row 1
at ``y = +d`` and the opposite signs of the ``y``-odd terms), so the elements
computed from named parallaxes are the same numbers in both frames.  Only the
*position* of a point changes, and with it the sign of the ``dphi`` and ``dbz``
terms in any formula written in ``x, y``; the mirror frame (row 1 at ``y = +d``)
is available as ``convention="mirrored"`` in :mod:`numphot.corrections` to
show what goes wrong when the two are mixed.

Contents
--------
- :data:`CONVENTION`, :data:`CONVENTIONS`, :func:`check_convention`, :func:`row_sign`
- :func:`hallert_xy` -- positions of the named points in this frame.
- :func:`design_row` -- the y-parallax model above, in ``x, y``.
- :func:`label_course_frame` -- show a figure drawn with row 1 on top in the course frame.
"""
from __future__ import annotations

import numpy as np

from numphot._validate import finite, positive_lengths
from numphot.parallax import point_xy

__all__ = ["CONVENTION", "CONVENTIONS", "check_convention", "row_sign", "hallert_xy", "design_row"]

#: The convention of the course: row 1 at ``y = -d``, every formula as printed.
CONVENTION = "hallert"
#: Accepted names: ``"hallert"`` (row 1 at ``y = -d``) and ``"mirrored"`` (row 1 at ``y = +d``).
CONVENTIONS = ("hallert", "mirrored")


def check_convention(convention):
    """Return ``convention`` if it is one of :data:`CONVENTIONS`, else raise a clear ValueError.

    Examples
    --------
    >>> check_convention("hallert")
    'hallert'
    """
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be 'hallert' (row 1 at y = -d, the formulas as printed) or "
                         f"'mirrored' (row 1 at y = +d); got {convention!r}.")
    return convention


def row_sign(convention=CONVENTION):
    """``-1`` for the Hallert frame (row 1 at ``y = -d``), ``+1`` for the mirrored one.

    Examples
    --------
    >>> row_sign(), row_sign("mirrored")
    (-1.0, 1.0)
    """
    return -1.0 if check_convention(convention) == "hallert" else 1.0


def hallert_xy(names, b, d, convention=CONVENTION):
    """Model coordinates ``(x, y)`` of Hallert's points ``"11"`` … ``"53"`` in the course frame.

    Row 1 at ``y = -d`` … row 5 at ``y = +d``; column 1, 2, 3 at ``x = 0, b/2, b``
    (mm).  ``convention="mirrored"`` gives :func:`numphot.parallax.point_xy`.

    Examples
    --------
    >>> hallert_xy(["11", "33", "53"], b=100, d=90)
    array([[  0., -90.],
           [100.,   0.],
           [100.,  90.]])
    """
    xy = point_xy(names, b, d)
    return xy * np.array([1.0, row_sign(convention)])


def design_row(x, y, b, h):
    """Coefficients of ``(dby, dbz, dkappa, dphi, domega)`` in the y-parallax at ``(x, y)``, course frame.

    ``[-1, y/h, b - x, (b - x) y/h, h (1 + y²/h²)]`` (mm; mm and radians).

    Examples
    --------
    >>> from numphot.parallax import design_matrix
    >>> xy = hallert_xy(["11", "13", "31", "33", "51", "53"], 100, 100)
    >>> bool(np.allclose(design_row(xy[:, 0], xy[:, 1], 100, 150), design_matrix(["11", "13", "31", "33", "51", "53"], 100, 100, 150)))
    True
    """
    b, h = positive_lengths(b=b, h=h)
    x = np.atleast_1d(finite("x", x, "give model coordinates in mm"))
    y = np.atleast_1d(finite("y", y, "give model coordinates in mm"))
    if not x.size or not y.size:
        raise ValueError(f"x and y must hold at least one point; got shapes {x.shape} and {y.shape}.")
    try:
        x, y = np.broadcast_arrays(x, y)
    except ValueError:
        raise ValueError(f"x and y must have the same shape (or broadcast); got {x.shape} and {y.shape}.") from None
    return np.stack([-np.ones_like(x), y / h, b - x, (b - x) * y / h, h * (1 + y**2 / h**2)], axis=-1)
