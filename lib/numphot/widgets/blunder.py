"""Blunder widget: one blunder in a relative orientation, seen through three indicators.

Pick a point distribution of Molnár 2.2.3.1.1, a point, a blunder size (mm or
units of sigma) and a noise seed: the right-image ``y''`` of the point is
distorted, the pair oriented (Molnár 1.21) and the residuals ``v``, the
geometric weight coefficients ``sqrt(q_ii)``, the scaled residuals ``v_bar``
(2.4) and the leave-one-out residuals ``v_minus`` (2.6) are shown side by side
with the point each indicator -- max|v_bar| (2.13), max|v_minus| (2.16),
max|v| (2.15) -- points at, like Molnár's tables 2.2-2.5, 2.7 and 2.8, with
``sigma0`` and its F test.  The computation is
:func:`numphot.blunder_tables.blunder_table`.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> wdg = BlunderWidget(layout="E", point="2010", blunder=0.05, seed=1)
>>> sorted(wdg.indicated)
['max_abs_loo', 'max_abs_scaled', 'max_abs_v']
>>> len(wdg.table)
8
"""
from __future__ import annotations

import ipywidgets as w
import numpy as np

from numphot import blunder_tables, experiments
from numphot.plots.blunders import blunder_table_html
from numphot.widgets.base import ErrorPanel

__all__ = ["BlunderWidget"]

LAYOUTS = ("A", "B", "C", "D", "E", "F1", "F2")


class BlunderWidget:
    """Interactive Molnár table: layout, point, blunder, seed -> v, sqrt(q_ii), v_bar, v_minus.

    Parameters
    ----------
    layout : str
        Initial point distribution.
    point : str, optional
        Initial distorted point (default: the first of the layout).
    blunder : float
        Initial blunder size (in ``unit``).
    unit : {'mm', 'sigma'}
    seed : int
        Noise seed.
    sigma : float
        Standard error of y'' (mm).

    Attributes
    ----------
    widget : ipywidgets.VBox
        Display this.
    result : numphot.blunder_tables.BlunderTable or None
        The last successful computation.
    table : list of dict
        Its rows (N, v, sqrt_q, v_bar, v_minus, distorted, marks).
    indicated : dict
        indicator name -> name of the point it indicates.
    html : ipywidgets.HTML
        The displayed table.
    panel : numphot.widgets.base.ErrorPanel
    """

    def __init__(self, layout="E", point=None, blunder=0.05, unit="mm", seed=0, sigma=0.01):
        import matplotlib.pyplot as plt

        self.panel = ErrorPanel()
        self._recompute = self.panel.guard(self._recompute_unguarded)
        self.result = None
        self.table = []
        self.indicated = {}
        names = self._names(layout)
        self.layout = w.Dropdown(options=LAYOUTS, value=layout, description="layout")
        self.point = w.Dropdown(options=names, value=point if point is not None else names[0], description="point")
        self.blunder = w.FloatText(value=float(blunder), description="blunder", step=0.01)
        self.unit = w.ToggleButtons(options=[("mm", "mm"), ("σ", "sigma")], value=unit, description="unit")
        self.seed = w.IntText(value=int(seed), description="seed")
        self.sigma = w.BoundedFloatText(value=float(sigma), min=1e-4, max=1.0, step=0.001, description="σ (mm)")
        self.html = w.HTML()
        with plt.ioff():
            self.fig, self.ax = plt.subplots(figsize=(4.2, 3.6))
        self._scatter = None
        self._marks = {}
        self._labels = []
        self._busy = False
        for ctrl in (self.point, self.blunder, self.unit, self.seed, self.sigma):
            ctrl.observe(self._update, names="value")
        self.layout.observe(self._on_layout, names="value")
        controls = w.VBox([self.layout, self.point, self.blunder, self.unit, self.seed, self.sigma])
        row = [controls, self.html]
        if isinstance(self.fig.canvas, w.DOMWidget):
            row.append(self.fig.canvas)
        self.widget = w.VBox([w.HBox(row), self.panel.widget])
        self._update()

    @staticmethod
    def _names(layout):
        names, _ = experiments.layout_points(layout)
        return list(names)

    def _on_layout(self, change=None):
        """New layout: new point list (keep the point if it exists there), then recompute."""
        self._busy = True
        try:
            names = self._names(self.layout.value)
            keep = self.point.value if self.point.value in names else names[0]
            self.point.options = names
            self.point.value = keep
        finally:
            self._busy = False
        self._update()

    def _update(self, change=None):
        """Callback of every control: recompute, errors go to the panel."""
        if self._busy:
            return
        self._recompute()

    def _compute(self):
        return blunder_tables.blunder_table(
            self.layout.value, self.point.value, self.blunder.value,
            sigma=self.sigma.value, seed=self.seed.value, unit=self.unit.value,
        )

    def _recompute_unguarded(self):
        res = self._compute()
        self.result = res
        self.table = res.rows
        self.indicated = dict(res.indicated)
        self.html.value = blunder_table_html(res)
        self._draw(res)

    def _draw(self, res):
        names, xy = experiments.layout_points(res.layout)
        keep = [names.index(nm) for nm in res.names]
        xy = xy[keep]
        vb = res.v_bar / res.sigma
        sizes = 40 + 120 * np.abs(vb)
        j = res.names.index(res.point)
        k = res.names.index(res.indicated["max_abs_scaled"])
        if self._scatter is None:
            ax = self.ax
            self._scatter = ax.scatter(xy[:, 0], xy[:, 1], s=sizes, c=vb, cmap="coolwarm", vmin=-4, vmax=4)
            (self._marks["blunder"],) = ax.plot([xy[j, 0]], [xy[j, 1]], "kx", ms=12, label="distorted")
            (self._marks["indicated"],) = ax.plot([xy[k, 0]], [xy[k, 1]], "o", mfc="none", mec="k", ms=18,
                                                  label="max|v̄|")
            ax.set_xlim(-25, 115)
            ax.set_ylim(-115, 115)
            ax.set_aspect("equal")
            ax.set_xlabel("x' (mm)")
            ax.set_ylabel("y' (mm)")
            ax.legend(loc="upper center", fontsize=7, ncol=2)
            self.fig.colorbar(self._scatter, ax=ax, label="v̄ / σ")
        else:
            self._scatter.set_offsets(xy)
            self._scatter.set_sizes(sizes)
            self._scatter.set_array(vb)
            self._marks["blunder"].set_data([xy[j, 0]], [xy[j, 1]])
            self._marks["indicated"].set_data([xy[k, 0]], [xy[k, 1]])
        while len(self._labels) < len(res.names):  # a pool of labels, reused on every update
            self._labels.append(self.ax.annotate("", (0, 0), fontsize=6, xytext=(3, 3), textcoords="offset points"))
        for i, t in enumerate(self._labels):
            if i < len(res.names):
                t.set_text(res.names[i])
                t.xy = tuple(xy[i])
                t.set_visible(True)
            else:
                t.set_visible(False)
        self.ax.set_title(f'"{res.layout}": {res.point} + {res.blunder:.3f} mm', fontsize=9)
        self.fig.canvas.draw_idle()
