"""Pictures of systematic image errors (chapter 11, Molnár App. I): film deformation, distortion, their effect on orientation.

Presentation only: the numbers come from :mod:`numphot.systematic`; every function draws
into matplotlib axes that the caller made.
"""
from __future__ import annotations

import numpy as np

from numphot.systematic import _points, film_deformation_grid, radial_distortion_correction

__all__ = [
    "plot_film_deformation",
    "plot_film_deformation_keyed",
    "plot_radial_correction",
    "plot_orientation_errors",
]


def plot_film_deformation(ax, transformation, half_size=110.0, n=9, exaggeration=2000.0, fiducials=None):
    """Arrows of the film deformation over the photograph (measured minus corrected).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    transformation : HyperbolicTransformation or AffineTransformation
    half_size : float
        Half the side of the drawn area (mm).
    n : int
        Grid points per side.
    exaggeration : float
        Arrow length factor (the deformation is a few micrometres).
    fiducials : array_like (k, 2), optional
        Drawn as red crosses.

    Returns
    -------
    matplotlib.quiver.Quiver
    """
    X, d = film_deformation_grid(transformation, half_size, n)
    q = ax.quiver(X[:, 0], X[:, 1], d[:, 0], d[:, 1], angles="xy", scale_units="xy",
                  scale=1.0 / exaggeration, color="tab:blue")
    if fiducials is not None:
        f = _points(fiducials, "fiducials")
        ax.plot(f[:, 0], f[:, 1], "r+", ms=12, mew=2)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"film deformation, arrows x{exaggeration:g}", fontsize=10)
    return q


def plot_film_deformation_keyed(ax, transformation, label, *, fiducials=None, arrow=20.0, half_size=110.0, n=9,
                                extent=135.0):
    """Arrows of a film deformation scaled to a readable length, with a key that gives it in µm.

    The exaggeration is chosen so that the largest arrow is about ``arrow`` mm of
    the drawn photograph: ``arrow / largest displacement`` rounded to hundreds
    (to two significant digits if that would be zero).  A quiver key above the
    axes shows an arrow of ``arrow`` mm on the page and the true length it
    stands for (µm); the title names ``label`` and the exaggeration.  The arrows
    are those of :func:`plot_film_deformation` (measured minus corrected,
    :func:`numphot.systematic.film_deformation_grid`).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    transformation : HyperbolicTransformation or AffineTransformation
        E.g. a fiducial fit, or its :meth:`~numphot.systematic.HyperbolicTransformation.torsion_part`.
    label : str
        What is drawn, e.g. ``"whole deformation"``.
    fiducials : array_like (k, 2), optional
        Drawn as red crosses.
    arrow : float
        Length of the largest arrow on the page (mm of the drawing, > 0).
    half_size, n
        The grid (see :func:`plot_film_deformation`).
    extent : float
        The axes show ``-extent ... extent`` mm in x and y.

    Returns
    -------
    quiver : matplotlib.quiver.Quiver
    exaggeration : float

    Raises
    ------
    ValueError
        If ``arrow`` is not positive or the transformation does not deform the grid.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from numphot.systematic import random_film_deformation
    >>> q, ex = plot_film_deformation_keyed(Figure().add_subplot(), random_film_deformation(3), "film")
    >>> ex
    100.0
    """
    arrow = float(arrow)
    if not np.isfinite(arrow) or arrow <= 0:
        raise ValueError(f"arrow must be a positive length on the page in mm; got {arrow!r}.")
    _, d = film_deformation_grid(transformation, half_size, n)
    largest = np.hypot(*d.T).max()                                    # mm
    if not largest > 0:
        raise ValueError("the transformation does not move any grid point; there is no deformation to draw.")
    ex = float(round(arrow / largest, -2)) or float(f"{arrow / largest:.2g}")
    q = plot_film_deformation(ax, transformation, half_size=half_size, n=n, exaggeration=ex, fiducials=fiducials)
    ax.quiverkey(q, 0.8, 1.03, arrow / ex, f"{arrow / ex * 1000:.0f} µm", labelpos="W", coordinates="axes")
    ax.set_title(f"{label}: arrows x{ex:g}", fontsize=10, pad=16)
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    return q, ex


def plot_radial_correction(ax, r_max=150.0, **coefficients):
    """The radial correction ``dr(r)`` of (I.5) along the x axis, in micrometres.

    Returns the Line2D.
    """
    r = np.linspace(0.0, r_max, 151)
    xy = np.column_stack([r, np.zeros_like(r)])
    dr = radial_distortion_correction(xy, **coefficients)[:, 0]
    (line,) = ax.plot(r, dr * 1000.0)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("r (mm)")
    ax.set_ylabel("correction dr (µm), added to r")
    return line


def plot_orientation_errors(ax, errors, scale=None):
    """Bars of the orientation errors of :func:`distortion_orientation_errors` for both methods.

    Every element is drawn as the largest y-parallax (µm) it causes at the model
    corners (photo scale, ``b = 90``, ``d = 80``, ``c = 152`` mm), so that angles and
    base components compare: ``omega: c (1 + d²/c²)``, ``phi: b d / c``,
    ``kappa: b``, ``by: 1``, ``bz: d / c``.

    Returns a dict of the two bar containers.
    """
    b, d, c = 90.0, 80.0, 152.0
    lever = {"omega": c * (1 + d**2 / c**2), "phi": b * d / c, "kappa": b, "by": 1.0, "bz": d / c}
    keys = list(lever)
    x = np.arange(len(keys))
    out = {}
    for off, method in ((-0.2, "hallert"), (0.2, "molnar")):
        vals = [abs(errors[method][k]) * lever[k] * 1000.0 for k in keys]
        out[method] = ax.bar(x + off, vals, 0.4, label=f"{method.capitalize()}")
    ax.set_xticks(x)
    ax.set_xticklabels(keys)
    ax.set_ylabel("largest y-parallax caused (µm)")
    ax.legend()
    return out
