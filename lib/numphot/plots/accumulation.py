"""Hallert's Diagrams 1-6: standard errors along a strip (chapter 06, Hallert 15-36).

Presentation only: the numbers come from :mod:`numphot.accumulation`; every function draws
into matplotlib axes that the caller made.
"""
from __future__ import annotations

import math

import numpy as np

from numphot.accumulation import ACCUMULATED, UNITS, _n_models, printed_weight_numbers, weight_numbers

__all__ = [
    "plot_standard_errors",
]


def plot_standard_errors(axes, n_max, b, d, h, mu=0.02, *, simulation=None, printed=True):
    """Hallert's Diagrams 1–6 redrawn: standard errors of the accumulated corrections against n.

    Parameters
    ----------
    axes : sequence of 6 Axes
        In the order of ``ACCUMULATED``.
    n_max : int
        Longest strip (models).
    b, d, h : float
        mm.
    mu : float
        Standard error of one y-parallax (mm); Hallert's diagrams use 0.02.
    simulation : StripSimulation, optional
        Drawn as points on top of the curves.
    printed : bool
        Also mark the printed formulas (28)–(33) (open circles).

    Returns
    -------
    dict
        ``ACCUMULATED`` -> the Line2D of the propagated standard error.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> lines = plot_standard_errors(Figure().subplots(2, 3), 10, 92, 92, 150)
    >>> len(lines["dX"].get_xdata())
    10
    """
    axes = list(np.ravel(axes))
    if len(axes) != 6:
        raise ValueError(f"need 6 axes, one per quantity {list(ACCUMULATED)}; got {len(axes)}.")
    n = np.arange(1, _n_models(n_max, "n_max") + 1)
    Q = weight_numbers(n, b, d, h)
    P = printed_weight_numbers(n, b, d, h)
    arcmin = 180 * 60 / math.pi
    lines = {}
    for k, (ax, q) in enumerate(zip(axes, ACCUMULATED, strict=False)):
        f = arcmin if UNITS[q] == "rad" else 1.0
        unit = "arc min" if UNITS[q] == "rad" else "mm"
        (lines[q],) = ax.plot(n, mu * np.sqrt(Q[q]) * f, "-", label="propagation")
        if printed:
            ax.plot(n, mu * np.sqrt(P[q]) * f, "o", mfc="none", label="printed (28)–(33)")
        if simulation is not None:
            m = simulation.n <= n[-1]
            ax.plot(simulation.n[m], simulation.simulated[q][m] * f, "x", label="simulated")
        name = {"dkappa": "Δκ", "dphi": "Δφ", "domega": "Δω", "dby": "Δby", "dbz": "Δbz", "dX": "ΔX"}[q]
        ax.set_title(f"Diagram {k + 1}: m_{name}", fontsize=10)
        ax.set_xlabel("n (models)")
        ax.set_ylabel(unit)
    axes[0].legend(fontsize=8)
    return lines
