"""Pictures of Hallert's dependent pair (chapters 02-04): residual fields and the correlation of the elements.

Presentation only: the numbers come from :mod:`numphot.parallax`; every function draws
into matplotlib axes that the caller made.
"""
from __future__ import annotations

import numpy as np

from numphot._validate import positive_lengths
from numphot.parallax import ELEMENTS, POINTS15, point_xy
from numphot.plots.drawing import draw_parallax_field, draw_points

__all__ = [
    "plot_residuals",
    "plot_correlation",
]


def plot_residuals(ax, residuals, b, d, *, scale=None, values=True, title=None, symmetry=True):
    """Draw residual y-parallaxes as bars at their point positions (model area b × 2d).

    The dashed lines ``x = b/2`` and ``y = 0`` are the symmetry axes that
    Hallert uses to read distortion from the residuals (appendix, section 1).
    Points without a known position (``"11a"`` …) are skipped.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    residuals : mapping of str to float
        Residuals in mm, e.g. ``RelativeOrientation.residuals``.
    b, d : float
        mm.
    scale : float, optional
        Plot-mm per mm of residual (same for several panels to compare them).
    values : bool
        Write the values (mm) next to the points.
    title : str, optional
    symmetry : bool
        Draw the symmetry axes.

    Returns
    -------
    numphot.plots.drawing.ParallaxField

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> f = plot_residuals(ax, {"11": 0.01, "13": -0.01, "11a": 0.02}, 100, 100, scale=1000)
    >>> f.scale
    1000.0
    """
    b, d = positive_lengths(b=b, d=d)
    names = [n for n in residuals if n in POINTS15]
    if not names:
        raise ValueError("none of the residuals belongs to a point with a known position (11 … 53).")
    xy = point_xy(names, b, d)
    v = np.array([float(residuals[n]) for n in names])
    draw_points(ax, names, xy, outline=(b, d))
    if symmetry:
        ax.axvline(b / 2, color="0.6", ls="--", lw=0.8)
        ax.axhline(0.0, color="0.6", ls="--", lw=0.8)
    field_ = draw_parallax_field(ax, xy, v, scale=scale, style="bars", values=values)
    if title:
        ax.set_title(title)
    ax.set_aspect("equal")
    return field_


def plot_correlation(ax, Q, *, title=None, labels=ELEMENTS, cmap="coolwarm"):
    """Draw the correlation coefficients ``Q_ij / sqrt(Q_ii Q_jj)`` of a weight matrix as an image.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    Q : array_like (5, 5)
        Weight and correlation numbers, e.g. :func:`weight_numbers`.
    title : str, optional
    labels : sequence of str
    cmap : str

    Returns
    -------
    matplotlib.image.AxesImage

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> from numphot.parallax import POINTS6, weight_numbers
    >>> im = plot_correlation(ax, weight_numbers(POINTS6, 100, 100, 150))
    >>> im.get_array().shape
    (5, 5)
    """
    Q = np.asarray(Q, dtype=float)
    if Q.ndim != 2 or Q.shape[0] != Q.shape[1] or Q.shape[0] != len(labels):
        raise ValueError(f"Q must be a square matrix with one row per label ({len(labels)}); got shape {Q.shape}.")
    s = np.sqrt(np.diag(Q))
    if not np.all(np.isfinite(Q)) or np.any(s <= 0):
        raise ValueError("Q must be finite with a positive diagonal (a cofactor matrix).")
    R = Q / np.outer(s, s)
    im = ax.imshow(R, vmin=-1, vmax=1, cmap=cmap)
    ax.set_xticks(range(len(labels)), labels, rotation=45, fontsize=8)
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    for i in range(R.shape[0]):
        for j in range(R.shape[1]):
            ax.text(j, i, f"{R[i, j]:+.2f}", ha="center", va="center", fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    return im
