"""The first widget of the course: pick a point layout, see its redundancy.

Chapter 00 uses it to introduce the layouts of both papers -- Hallert's 6
(von Gruber), 9 and 15 points named ``11`` … ``53`` and Molnár's distributions
A-F2 numbered ``1010`` … ``2050`` -- and the one number that decides how much an
orientation can check itself: the redundancy ``r = n - 5``.
"""
from __future__ import annotations

import ipywidgets as w
import matplotlib.pyplot as plt
import numpy as np

from numphot import layouts
from numphot.plots.drawing import draw_layout_molnar, draw_points
from numphot.widgets.base import ErrorPanel

__all__ = ["LAYOUTS", "load_layout", "LayoutPicker"]

#: Menu label -> (paper, key) of every layout the picker offers.
LAYOUTS = {
    "Hallert, 6 points (von Gruber)": ("hallert", 6),
    "Hallert, 9 points": ("hallert", 9),
    "Hallert, 15 points": ("hallert", 15),
    **{f"Molnár {k}": ("molnar", k) for k in ("A", "B", "C", "D", "E", "F1", "F2")},
}


def load_layout(label, b=90.0, d=90.0):
    """Names, left-image coordinates (mm) and summary of a layout of :data:`LAYOUTS`.

    Parameters
    ----------
    label : str
        A key of :data:`LAYOUTS`.
    b, d : float
        Base and half-width of the model area in mm.

    Returns
    -------
    names : tuple of str
    xy : ndarray (n, 2)
    summary : numphot.layouts.QvvSummary
        Geometric weights in the normal case (``r``, ``Qvv``, warnings).

    Examples
    --------
    >>> names, xy, s = load_layout("Hallert, 6 points (von Gruber)")
    >>> s.n, s.u, s.r
    (6, 5, 1)
    """
    try:
        paper, key = LAYOUTS[label]
    except KeyError:
        raise ValueError(f"unknown layout {label!r}; choose one of: {', '.join(LAYOUTS)}.") from None
    names, xy = layouts.hallert(key, b, d) if paper == "hallert" else layouts.molnar(key, b, d)
    return names, xy, layouts.qvv_summary(xy, b=b, names=names)


class LayoutPicker:
    """Choose a layout from a menu; the drawing and its redundancy follow.

    Attributes
    ----------
    menu : ipywidgets.Dropdown
    readout : ipywidgets.HTML
        ``n``, ``u``, ``r``, ``r/n`` and what they mean for blunder detection.
    summary : numphot.layouts.QvvSummary
        Of the layout shown.
    panel : ErrorPanel
    widget : ipywidgets.VBox
        Display this.
    """

    def __init__(self, label="Hallert, 6 points (von Gruber)", b=90.0, d=90.0):
        self.b, self.d = float(b), float(d)
        self.panel = ErrorPanel()
        self.menu = w.Dropdown(options=list(LAYOUTS), value=label, description="layout",
                               layout=w.Layout(width="340px"))
        self.readout = w.HTML()
        with plt.ioff():
            self.fig, self.ax = plt.subplots(figsize=(4.6, 4.2))
        self.names, self.xy, self.summary = (), np.empty((0, 2)), None
        self.update = self.panel.guard(self._update)
        self.menu.observe(self.update, names="value")
        self.update()
        canvas = self.fig.canvas
        # with the ipympl backend (%matplotlib widget) the canvas is itself a widget
        figure_widget = canvas if isinstance(canvas, w.DOMWidget) else w.Output()
        if isinstance(canvas, w.DOMWidget):      # no stray "Figure 1" header above a picture that does not move
            canvas.header_visible = False
            canvas.toolbar_visible = False
        self.widget = w.VBox([self.menu, w.HBox([figure_widget, self.readout]), self.panel.widget])

    def _update(self, change=None):
        names, xy, s = load_layout(self.menu.value, self.b, self.d)
        self.names, self.xy, self.summary = names, xy, s
        ax = self.ax
        ax.clear()
        if names[0].isdigit() and len(names[0]) == 4:
            draw_layout_molnar(ax, names, xy, outline=False)
        else:
            draw_points(ax, names, xy, outline=(self.b, self.d))
        ax.set_xlim(-0.25 * self.b, 1.25 * self.b)
        ax.set_ylim(-1.3 * self.d, 1.3 * self.d)
        ax.set_aspect("equal")
        ax.set_xlabel("x' [mm]")
        ax.set_ylabel("y' [mm]")
        ax.set_title(self.menu.value, fontsize=10)
        self.fig.canvas.draw_idle()
        if s.r <= 1:
            meaning = "a blunder can at best be noticed, never located" if s.r == 1 else "nothing is checked"
        else:
            meaning = f"on average each residual keeps {s.r / s.n:.0%} of its own error (trace Q<sub>vv</sub> = r)"
        self.readout.value = (
            f"<b>n</b> = {s.n} points, <b>u</b> = {s.u} elements, <b>r</b> = n &minus; u = {s.r}<br>"
            f"relative redundancy r/n = {s.r / s.n:.2f}<br>{meaning}"
        )
        if s.warnings():
            self.panel.show(" ".join(s.warnings()), kind="warning")

    def _ipython_display_(self):
        from IPython.display import display

        display(self.widget)
