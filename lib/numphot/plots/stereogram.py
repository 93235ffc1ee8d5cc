"""Pictures of relative orientation by a normal stereogram (chapters 07-08, Molnár 1.1-1.22).

Presentation only: the numbers come from :mod:`numphot.stereogram`; every function draws
into matplotlib axes that the caller made.
"""
from __future__ import annotations

import numpy as np

from numphot.stereogram import normal_image_of_ray

__all__ = [
    "plot_convergence",
    "plot_geometry",
    "plot_x0_errors",
    "plot_ray_depths",
]


def plot_convergence(ax, *results, labels=None):
    """Plot the largest increment and the rms of v per iteration (log scale).

    Parameters
    ----------
    ax : matplotlib Axes
    *results : RelativeOrientation or ConvergenceError
    labels : sequence of str, optional

    Returns
    -------
    list of Line2D
    """
    lines = []
    labels = labels or [getattr(r, "system", "") for r in results]
    for r, lab in zip(results, labels, strict=False):
        it = [h.iteration for h in r.history]
        inc = [max(abs(h.domega), abs(h.dphi), abs(h.dkappa), 1e-17) for h in r.history]
        rms = [max(h.rms_v, 1e-17) for h in r.history]
        lines += ax.semilogy(it, inc, "o-", label=f"{lab} max |increment| [rad]")
        lines += ax.semilogy(it, rms, "s--", label=f"{lab} rms v [mm]")
    ax.set_xlabel("iteration")
    ax.legend(fontsize="small")
    ax.grid(True, which="both", alpha=0.3)
    return lines


def plot_geometry(ax, stereo_pair, point=None, *, photo_scale=0.3, half_format=115.0):
    """Draw Molnár's Fig. 1 in 3-D for a simulated pair (numphot.simulate.StereoPair).

    Shows the left centre ``S'`` (origin of the model system), the right centre
    ``S''``, the intermediate centre ``S''_tau = (Bx, 0, Bz)`` (``S''`` moved by ``-By``),
    the new centre ``S''_0 = (Bx, 0, 0)``, the base components, the photographs (left;
    right tilted; right transformed parallel to the left, (1.2); the constructed normal
    one) and the rays from ``S'``, ``S''`` and ``S''_0`` to the terrain point ``point``.
    The photographs are drawn shrunk by ``photo_scale`` towards their centres (a
    photograph at full size would lie on the ground of a model at photo scale).

    Parameters
    ----------
    ax : matplotlib 3-D Axes (``fig.add_subplot(projection="3d")``)
    stereo_pair : StereoPair
    point : str, optional
        Point number of ``M`` (default: the first point).
    photo_scale : float
        Drawing scale of the photographs (0 < photo_scale <= 1).
    half_format : float
        Half side of the photograph format (mm).

    Returns
    -------
    dict
        The positions drawn (``"S1", "S2", "S2_tau", "S2_0", "M"``), for checks.
    """
    p = stereo_pair
    i = 0 if point is None else p.index(point)
    M = p.ground[i]
    S1 = np.zeros(3)
    S2 = np.array([p.Bx, p.By, p.Bz])
    S2tau = np.array([p.Bx, 0.0, p.Bz])
    S20 = np.array([p.Bx, 0.0, 0.0])
    sq = half_format * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]])

    def photo(S, color, label, A=None, ls="-"):
        A = np.eye(3) if A is None else A
        corners = photo_scale * np.column_stack([sq, np.full(5, -p.c)]) @ A.T + S
        ax.plot(corners[:, 0], corners[:, 1], corners[:, 2], color=color, lw=1.2, ls=ls, label=label)

    photo(S1, "C0", "left photograph")
    photo(S2, "C1", "right photograph (tilted)", p.A)
    photo(S2, "C2", "right photograph transformed, (1.2)", ls="--")
    photo(S20, "C3", "constructed photograph, centre S''_0")
    offsets = {"S'": (-6, 0, 5), "S''": (4, 4, 5), "S''_tau": (4, -10, 4), "S''_0": (4, -4, -9)}
    for S, name, col in ((S1, "S'", "C0"), (S2, "S''", "C1"), (S2tau, "S''_tau", "C4"), (S20, "S''_0", "C3")):
        ax.scatter(*S, color=col, s=25)
        ax.text(*(S + offsets[name]), name, color=col)
    for S, col in ((S1, "C0"), (S2, "C1"), (S20, "C3")):
        ax.plot(*np.column_stack([S, M]), color=col, lw=0.8, ls=":")
    ax.scatter(*M, color="k", s=30)
    ax.text(*(M + [0, 0, -10]), f"M = {p.names[i]}")
    ax.plot(*np.column_stack([S1, S20]), color="k", lw=2)
    ax.plot(*np.column_stack([S20, S2tau]), color="C4", lw=2)
    ax.plot(*np.column_stack([S2tau, S2]), color="C5", lw=2)
    ax.text(*((S1 + S20) / 2 + [0, 0, 4]), "Bx")
    ax.text(*((S20 + S2tau) / 2 + [3, 0, 0]), "Bz")
    ax.text(*((S2tau + S2) / 2 + [3, 0, 3]), "By")
    ax.set_xlabel("X [mm]")
    ax.set_ylabel("Y [mm]")
    ax.set_zlabel("Z [mm]")
    ax.legend(fontsize="x-small", loc="upper left")
    return {"S1": S1, "S2": S2, "S2_tau": S2tau, "S2_0": S20, "M": M}


def plot_x0_errors(ax, names, errors, *, floor=1e-6):
    """Bar chart (log scale) of ``|x''_0 - true x''_0|`` per point for several expressions.

    Parameters
    ----------
    ax : matplotlib Axes
    names : sequence of str
        Point numbers.
    errors : dict
        Method name -> array (n,) of x''_0 errors (mm).
    floor : float
        Errors below this are drawn at ``floor`` (mm) so that the log scale works.

    Returns
    -------
    list of BarContainer
    """
    k = len(errors)
    pos = np.arange(len(names))
    width = 0.8 / max(k, 1)
    bars = []
    for j, (label, err) in enumerate(errors.items()):
        bars.append(ax.bar(pos + (j - (k - 1) / 2) * width, np.maximum(np.abs(err), floor), width,
                           label=label))
    ax.set_yscale("log")
    ax.set_xticks(pos)
    ax.set_xticklabels(names, rotation=90)
    ax.set_ylabel("|error of x''_0| [mm]")
    ax.legend(fontsize="small")
    return bars


def plot_ray_depths(ax, right_t, c, Bx, By, Bz, Z):
    """Plot the normal-photograph image of one right ray against the assumed depth ``Z``.

    Uses :func:`normal_image_of_ray`; a flat line would mean the new photograph could
    be built from the right photograph alone -- it is flat only for ``By = Bz = 0``.

    Returns
    -------
    ndarray (k, 2)
        The plotted ``(x''_0, y''_0)``.
    """
    xy = normal_image_of_ray(right_t, c, Bx, By, Bz, Z)
    ax.plot(Z, xy[:, 0] - xy[0, 0], "o-", label="x''_0 - x''_0(first Z)")
    ax.plot(Z, xy[:, 1] - xy[0, 1], "s-", label="y''_0 - y''_0(first Z)")
    ax.set_xlabel("assumed depth Z of the point [mm]")
    ax.set_ylabel("shift in the normal photograph [mm]")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    return xy
