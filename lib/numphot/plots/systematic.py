"""Pictures of systematic image errors (chapter 11, Molnár App. I): film deformation, distortion, their effect on orientation.

Presentation only: the numbers come from :mod:`numphot.systematic`; every function draws
into matplotlib axes that the caller made.
"""
from __future__ import annotations

import numpy as np

from numphot.systematic import _points, radial_distortion_correction

__all__ = [
    "plot_film_deformation",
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
    g = np.linspace(-half_size, half_size, n)
    X = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    x = transformation.inverse(X)
    d = x - X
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
