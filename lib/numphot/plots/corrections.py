"""Pictures of the numerical corrections of a single model and their accuracy (chapter 05, Hallert 11-14).

Presentation only: the numbers come from :mod:`numphot.corrections`; every function draws
into matplotlib axes that the caller made.
"""
from __future__ import annotations

import numpy as np

from numphot._validate import positive_lengths
from numphot.conventions import hallert_xy
from numphot.corrections import CONTROL_POINTS, standard_error_h

__all__ = [
    "plot_model_correction",
    "plot_standard_error_h",
]


def plot_model_correction(axes, result, *, scale=None, shared=False):
    """Draw the deformation and the residual after correction of a :class:`ModelCorrection`.

    Two panels: the elevation error as colour and the plane error as arrows,
    before (``axes[0]``) and after (``axes[1]``) the correction.  Each panel has
    its own colour bar and its own arrow key (the residual is some hundred times
    smaller than the deformation and would be blank on a shared scale); the
    titles give the largest errors so the two can be compared by number.

    Parameters
    ----------
    axes : sequence of 2 Axes
    result : ModelCorrection
    scale : float, optional
        Arrow length per mm of plane error in the first panel (default: largest = a
        fifth of ``b``); the second panel scales its own largest arrow the same way.
    shared : bool
        One colour and arrow scale for both panels instead (the second then looks empty).

    Returns
    -------
    list of matplotlib artists (the two scatter plots)

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from numphot.corrections import simulate_model
    >>> r = simulate_model(100, 100, 150, [0.5, 0.3, 4e-3, -3e-3, 2e-3])
    >>> art = plot_model_correction(Figure().subplots(1, 2), r)
    >>> len(art)
    2
    """
    axes = list(np.ravel(axes))
    if len(axes) != 2:
        raise ValueError(f"need 2 axes (before, after); got {len(axes)}.")
    D, R = result.deformation, result.residual
    g = result.ground
    out = []
    ref = None
    for ax, E, title in ((axes[0], D, "model before correction"), (axes[1], R, "after (11), (13), (14)")):
        if ref is None or not shared:
            vmax = float(np.abs(E[:, 2]).max()) or 1.0
            plane = float(np.hypot(E[:, 0], E[:, 1]).max()) or 1.0
            sc_arrow = 0.2 * result.b / plane if (scale is None or ref is not None) else float(scale)
            ref = (vmax, plane, sc_arrow)
        vmax, plane, sc_arrow = ref
        sc = ax.scatter(g[:, 0], g[:, 1], c=E[:, 2], cmap="RdBu_r", vmin=-vmax, vmax=vmax, s=40)
        q = ax.quiver(g[:, 0], g[:, 1], E[:, 0] * sc_arrow, E[:, 1] * sc_arrow, angles="xy",
                      scale_units="xy", scale=1, width=0.004)
        key = float(f"{plane:.1g}")
        label = f"{key:g} mm" if key >= 0.1 else f"{key * 1000:g} µm"
        ax.quiverkey(q, 0.8, 1.02, key * sc_arrow, f"plane error {label}", labelpos="W",
                     coordinates="axes", fontproperties={"size": 8})
        ax.set_title(f"{title}\nmax |dx|, |dy|, |dz| = "
                     + ", ".join(f"{v * 1000:.0f}" for v in np.abs(E).max(axis=0)) + " µm", fontsize=9, pad=18)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        out.append(sc)
        if not shared:
            ax.figure.colorbar(sc, ax=ax, label="elevation error (mm)", shrink=0.8)
    axes[0].set_ylabel("y (mm)")
    if shared:
        axes[1].figure.colorbar(out[0], ax=axes, label="elevation error (mm)", shrink=0.8)
    return out


def plot_standard_error_h(ax, b, d, h, mu=1.0, mu_x=None, *, n=41, levels=12):
    """Contour map of ``M_h`` (:func:`standard_error_h`) over the neat model, control points marked.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    b, d, h : float
        mm.
    mu : float
        y-parallax standard error (mm); 1 draws ``M_h / mu``.
    mu_x : float, optional
        x-parallax standard error, default ``mu``.
    n : int
        Grid points per side.
    levels : int
        Number of contour levels.

    Returns
    -------
    matplotlib.contour.QuadContourSet

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> cs = plot_standard_error_h(Figure().add_subplot(), 92, 92, 150)
    >>> round(float(cs.get_array().max()), 1) >= 2.5
    True
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    X, Y = np.meshgrid(np.linspace(0, b, int(n)), np.linspace(-d, d, int(n)))
    M = standard_error_h(X.ravel(), Y.ravel(), b, d, h, mu, mu_x).reshape(X.shape)
    cs = ax.contourf(X, Y, M, levels=levels, cmap="viridis")
    ax.figure.colorbar(cs, ax=ax, label="M_h" + (" / mu" if mu == 1.0 else " (mm)"))
    xc, yc = hallert_xy(list(CONTROL_POINTS), b, d).T
    ax.plot(xc, yc, "w^", ms=9, mec="k", clip_on=False, zorder=5, label="control points 11, 51, 33")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.legend(loc="upper center", fontsize=8, bbox_to_anchor=(0.5, -0.15))
    return cs
