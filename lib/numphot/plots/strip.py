"""Pictures of strip formation and homogenization (chapters 09-10, Molnár 1.23-1.27).

Presentation only: the numbers come from :mod:`numphot.strip`; every function draws
into matplotlib axes that the caller made.
"""
from __future__ import annotations

import numpy as np

from numphot.homogenization import Homogenization
from numphot.strip import StripFormation

__all__ = [
    "plot_discrepancies",
    "plot_strip_plan",
]


def plot_discrepancies(ax, strip: StripFormation, homogenization: Homogenization | None = None,
                       component="Z"):
    """Bar chart of the pass-point discrepancies of every zone (before, and after if given).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    strip : StripFormation
    homogenization : Homogenization, optional
    component : {"X", "Y", "Z"}

    Returns
    -------
    dict with the bar containers ``"before"`` and (optionally) ``"after"``.
    """
    if component not in ("X", "Y", "Z"):
        raise ValueError(f"component must be 'X', 'Y' or 'Z'; got {component!r}.")
    comp = "XYZ".index(component)
    before = np.concatenate([d[:, comp] for d in strip.discrepancies]) * 1000
    labels = [n for z in strip.zones for n in z]
    x = np.arange(len(before))
    out = {"before": ax.bar(x - 0.2, before, 0.4, label="after connection (1.23)")}
    if homogenization is not None and component in "YZ":
        ci = "YZ".index(component)
        after = np.concatenate([a[:, ci] for a in homogenization.after]) * 1000
        out["after"] = ax.bar(x + 0.2, after, 0.4, label=f"after homogenization ({homogenization.method})")
    ax.set_xticks(x)
    ax.set_xticklabels(labels, rotation=90, fontsize=7)
    ax.set_ylabel(f"Δ{component} (µm)")
    ax.axhline(0, color="k", lw=0.5)
    ax.legend(fontsize=8)
    return out


def plot_strip_plan(ax, formation: StripFormation):
    """Plan view of a formed strip: all points, pass points ringed, model origins as triangles.

    Returns a dict of the artists.
    """
    pts = formation.points()
    xyz = np.array(list(pts.values()))
    passes = {n for z in formation.zones for n in z}
    pp = np.array([pts[n] for n in pts if n in passes]) if passes else np.zeros((0, 3))
    o = formation.origins
    out = {
        "points": ax.plot(xyz[:, 0], xyz[:, 1], ".", color="0.4", label="model points")[0],
        "pass": ax.plot(pp[:, 0], pp[:, 1], "o", mfc="none", mec="tab:red", ms=9, label="pass points")[0],
        "origins": ax.plot(o[:, 0], o[:, 1], "^", color="tab:blue", label="projection centres")[0],
    }
    ax.set_aspect("equal")
    ax.set_xlabel("X (mm)")
    ax.set_ylabel("Y (mm)")
    ax.legend(fontsize=8, loc="upper right")
    return out
