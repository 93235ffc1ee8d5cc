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
    "plot_predicted_vs_observed",
    "plot_condition_numbers",
]


def plot_discrepancies(ax, strip: StripFormation, homogenization: Homogenization | None = None,
                       component="Z", *, legend=True):
    """Bar chart of the pass-point discrepancies of every zone (before, and after if given).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    strip : StripFormation
    homogenization : Homogenization, optional
    component : {"X", "Y", "Z"}
    legend : bool
        Draw the legend (False for the lower panels of a stack that share one).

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
    if legend:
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


def plot_predicted_vs_observed(ax, predicted, observed, *, title=None):
    """Discrepancies predicted by a formula against those of a simulated strip, in µm, with the line y = x.

    Points on the diagonal mean the formula (e.g. (1.24), (1.25) through
    :meth:`numphot.homogenization.HomogenizationDesign.without_nuisance`) and the
    pipeline agree in size and sign; a flipped sign puts them on ``y = -x``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    predicted, observed : array_like (n,)
        mm (drawn in µm).
    title : str, optional

    Returns
    -------
    matplotlib.lines.Line2D
        The points.

    Raises
    ------
    ValueError
        If the two do not have the same length or are not finite.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> line = plot_predicted_vs_observed(ax, [0.001, -0.002], [0.0011, -0.0019])
    >>> line.get_xdata().round(6).tolist(), ax.get_xlabel()
    ([1.0, -2.0], '(1.24), (1.25) predicted (µm)')
    """
    predicted = np.asarray(predicted, dtype=float).ravel()
    observed = np.asarray(observed, dtype=float).ravel()
    if predicted.shape != observed.shape or predicted.size == 0:
        raise ValueError(f"predicted and observed must have the same non-zero length; got {predicted.size} and "
                         f"{observed.size}.")
    if not (np.all(np.isfinite(predicted)) and np.all(np.isfinite(observed))):
        raise ValueError("predicted and observed must be finite (mm); got NaN or inf.")
    (line,) = ax.plot(predicted * 1000, observed * 1000, "o")
    lim = np.abs(observed).max() * 1100                 # µm, 10 % beyond the largest
    ax.plot([-lim, lim], [-lim, lim], "k-", lw=0.5)
    ax.set_xlabel("(1.24), (1.25) predicted (µm)")
    ax.set_ylabel("from the simulated strip (µm)")
    if title:
        ax.set_title(title, fontsize=10)
    return line


def plot_condition_numbers(ax, results, *, title=None):
    """Bars of the condition numbers of several homogenizations, on a log scale.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    results : mapping
        ``{(method, sigma_prior): Homogenization}`` (anything with ``.condition``).
    title : str, optional

    Returns
    -------
    matplotlib.container.BarContainer

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> bars = plot_condition_numbers(ax, {("planes", None): SimpleNamespace(condition=3.0)})
    >>> [float(b.get_height()) for b in bars], ax.get_yscale()
    ([3.0], 'log')
    """
    if not results:
        raise ValueError("results is empty; give {(method, sigma_prior): Homogenization}.")
    labels = [f"{m}\nprior={p}" for m, p in results]
    bars = ax.bar(labels, [h.condition for h in results.values()])
    ax.set_yscale("log")
    ax.set_ylabel("condition number")
    if title:
        ax.set_title(title, fontsize=10)
    return bars
