"""Widget: the y-parallax field of the five elements of a dependent pair.

One slider per element of the right photograph (``dby``, ``dbz`` in mm;
``dkappa``, ``dphi``, ``domega`` in milliradians on the sliders, radians in
the library) draws the y-parallax it causes over Hallert's 15 points,
``p = A x`` with ``A`` from :func:`numphot.parallax.design_matrix` (Hallert
1-5).  A table shows the numbers, the points the element last moved does not
affect are ringed, and the button *orient from the 6 points* runs
:func:`numphot.parallax.relative_orientation` on von Gruber's six points to
show that they give back the five slider values (six points, five unknowns:
one redundancy).

The figure is drawn once; moving a slider only changes the arrows
(:meth:`numphot.plotting.ParallaxField.update`).  Changing ``b``, ``d`` or
``h`` moves the points, so then the axes are drawn again.
"""
from __future__ import annotations

import html

import ipywidgets as w
import numpy as np

from numphot.parallax import ELEMENTS, POINTS6, POINTS15, design_matrix, relative_orientation
from numphot.plotting import draw_layout_hallert, draw_parallax_field, format_value
from numphot.widgets.base import ErrorPanel

__all__ = ["ParallaxFieldWidget", "ELEMENTS", "SLIDER_UNITS"]

#: Slider unit and factor to the library unit (mm, rad) for each element.
SLIDER_UNITS = {
    "dby": ("mm", 1.0),
    "dbz": ("mm", 1.0),
    "dkappa": ("mrad", 1e-3),
    "dphi": ("mrad", 1e-3),
    "domega": ("mrad", 1e-3),
}
_RANGES = {"dby": (-1.0, 1.0, 0.01), "dbz": (-2.0, 2.0, 0.01),
           "dkappa": (-10.0, 10.0, 0.1), "dphi": (-10.0, 10.0, 0.1),
           "domega": (-10.0, 10.0, 0.1)}
_SYMBOL = {"dby": "d b<sub>y</sub>", "dbz": "d b<sub>z</sub>", "dkappa": "dκ",
           "dphi": "dφ", "domega": "dω"}


def _is_canvas_widget(canvas):
    return isinstance(canvas, w.DOMWidget)


class ParallaxFieldWidget:
    """Sliders for the five elements and the y-parallax field they cause.

    Parameters
    ----------
    b, d, h : float
        Base, half model width and projection distance in mm (the text fields
        start with these values; they must stay positive).
    scale : float, optional
        Plot mm per mm of y-parallax (default ``d``: 1 mm of y-parallax is
        drawn as long as half the model width).

    Attributes
    ----------
    sliders : dict of ipywidgets.FloatSlider
        ``dby``, ``dbz`` in mm, ``dkappa``, ``dphi``, ``domega`` in mrad.
    geometry : dict of ipywidgets.FloatText
        ``b``, ``d``, ``h`` in mm.
    values : dict
        Element values in the library's units (mm, radians).
    parallaxes : dict
        Point name -> displayed y-parallax in mm.
    readout_text : str
        The text of the readout (the table and the unaffected points).
    orientation : result of :func:`numphot.parallax.relative_orientation` or None
        The last result of *orient from the 6 points*.
    orientation_text : str
    panel : ErrorPanel
        ``panel.message`` is the error now shown ('' if none).
    widget : ipywidgets.VBox
        What the notebook displays (displaying the object shows it, too).

    Examples
    --------
    >>> wdg = ParallaxFieldWidget(b=100, d=100, h=150)
    >>> wdg.sliders["dkappa"].value = 2.0          # mrad
    >>> wdg.values["dkappa"], round(wdg.parallaxes["11"], 3)
    (0.002, 0.2)
    >>> wdg.geometry["h"].value = -1.0
    >>> wdg.panel.message.startswith("h must be positive")
    True
    """

    def __init__(self, b=100.0, d=100.0, h=150.0, *, scale=None):
        import matplotlib.pyplot as plt

        self.names = tuple(POINTS15)
        self.panel = ErrorPanel()
        self.last_element = None
        self.orientation = None
        self.orientation_text = ""
        self.parallaxes = {}
        self.readout_text = ""
        self._scale = scale
        self._geom = None  # (b, d, h) now drawn
        self._A = None
        self.sliders = {}
        for elem in ELEMENTS:
            lo, hi, step = _RANGES[elem]
            unit = SLIDER_UNITS[elem][0]
            self.sliders[elem] = w.FloatSlider(
                value=0.0, min=lo, max=hi, step=step, description=f"{elem} ({unit})",
                continuous_update=True, readout_format=".2f",
                style={"description_width": "110px"}, layout=w.Layout(width="380px"))
        self.geometry = {
            key: w.FloatText(value=float(val), description=f"{key} (mm)",
                             layout=w.Layout(width="170px"))
            for key, val in (("b", b), ("d", d), ("h", h))
        }
        self.reset_button = w.Button(description="reset", icon="undo",
                                     tooltip="set all five elements to zero")
        self.orient_button = w.Button(description="orient from the 6 points",
                                      layout=w.Layout(width="220px"),
                                      tooltip="relative orientation from 11, 13, 31, 33, 51, 53")
        self.readout = w.HTML()
        self.orient_out = w.HTML()
        with plt.ioff():
            self.fig, self.ax = plt.subplots(figsize=(5.2, 5.6))
        canvas = self.fig.canvas
        if _is_canvas_widget(canvas):
            canvas.header_visible = False
            canvas.toolbar_visible = False
            figure_box = canvas
        else:  # e.g. Agg in tests: nothing to show in the layout
            figure_box = w.HTML("<i>(figure needs the ipympl backend: %matplotlib widget)</i>")
        self._reset_update = False  # True while reset changes several sliders

        self.update = self.panel.guard(self._update)
        self.orient = self.panel.guard(self._orient)
        for elem, s in self.sliders.items():
            s.observe(self._on_slider(elem), names="value")
        for t in self.geometry.values():
            t.observe(self.update, names="value")
        self.reset_button.on_click(lambda _b: self.reset())
        self.orient_button.on_click(lambda _b: self.orient())

        controls = w.VBox([
            w.HTML("<b>Elements of the right photograph</b> "
                   "(angles in milliradians: 1 mrad = 0.001 rad ≈ 63.7 mgon)"),
            *self.sliders.values(),
            w.HBox([self.reset_button, self.orient_button]),
            w.HBox(list(self.geometry.values())),
            self.panel.widget,
            self.readout,
            self.orient_out,
        ])
        self.widget = w.HBox([figure_box, controls])
        self.update()

    # -- state ---------------------------------------------------------------------
    @property
    def values(self):
        """Element values in library units: mm for dby, dbz; radians for the angles."""
        return {e: self.sliders[e].value * SLIDER_UNITS[e][1] for e in ELEMENTS}

    def _x(self):
        return np.array([self.values[e] for e in ELEMENTS])

    def _read_geometry(self):
        vals = {k: self.geometry[k].value for k in ("b", "d", "h")}
        for key, val in vals.items():
            if not (np.isfinite(val) and val > 0):
                raise ValueError(f"{key} must be positive (mm); got {val:g}. "
                                 f"Type a positive {key} in the field '{key} (mm)'.")
        return vals["b"], vals["d"], vals["h"]

    # -- callbacks -----------------------------------------------------------------
    def _on_slider(self, elem):
        def callback(change=None):
            self.last_element = elem
            if not self._reset_update:
                self.update()
        return callback

    def reset(self):
        """Set the five elements to zero (the geometry fields keep what was typed)."""
        self._reset_update = True
        try:
            for s in self.sliders.values():
                s.value = 0.0
        finally:
            self._reset_update = False
        self.last_element = None
        self.update()

    def _draw_axes(self, b, d, h, A):
        """Draw points and arrows afresh (only when b, d or h changed)."""
        ax = self.ax
        ax.clear()
        self._points = draw_layout_hallert(ax, "15", b, d, highlight=[], fontsize=8)
        scale = self._scale if self._scale is not None else d
        self._field = draw_parallax_field(ax, self._points.points.get_offsets(),
                                          np.zeros(len(self.names)), scale=scale,
                                          ref=0.5, vmax=0.5, values=True)
        ax.set_aspect("equal", adjustable="box")  # fixed window: the box adapts
        ax.set_xlim(-0.35 * b, 1.55 * b)
        ax.set_ylim(-1.6 * d, 1.6 * d)
        ax.set_autoscale_on(False)
        ax.set_title("y-parallax p = A x (arrows; numbers in mm)", fontsize=10)
        self._geom, self._A = (b, d, h), A

    def _update(self, change=None):
        b, d, h = self._read_geometry()
        if self._geom != (b, d, h):
            # the library call comes first: if it fails, the old picture stays
            self._draw_axes(b, d, h, design_matrix(list(self.names), b, d, h))
        p = self._A @ self._x()
        self._field.update(p)
        self.parallaxes = dict(zip(self.names, p.tolist(), strict=True))
        unaffected = self.unaffected_points()
        if self.last_element is not None:
            self._points.set_highlight([n in unaffected[self.last_element] for n in self.names])
        else:
            self._points.set_highlight([False] * len(self.names))
        self._write_readout(unaffected)
        if self.orientation is not None:  # the field changed: the old result is stale
            self.orientation, self.orientation_text = None, ""
            self.orient_out.value = ""
        self.fig.canvas.draw_idle()

    def unaffected_points(self):
        """Dict element -> tuple of the points whose y-parallax that element does not change.

        A point is unaffected when its entry in the element's column of the
        design matrix is zero.
        """
        A = self._A
        tol = 1e-12 * np.abs(A).max(axis=0)
        return {e: tuple(n for n, a in zip(self.names, A[:, j], strict=True) if abs(a) <= tol[j])
                for j, e in enumerate(ELEMENTS)}

    def _write_readout(self, unaffected):
        rows = sorted({n[0] for n in self.names})
        cols = sorted({n[1] for n in self.names})
        lines = ["y-parallax (mm) at the 15 points:"]
        cells = []
        for r in rows:
            vals = [self.parallaxes[f"{r}{c}"] for c in cols]
            lines.append("  ".join(f"{r}{c}: {format_value(v)}" for c, v in zip(cols, vals, strict=True)))
            cells.append("<tr>" + "".join(
                f"<td style='padding:1px 8px'><b>{r}{c}</b> {format_value(v)}</td>"
                for c, v in zip(cols, vals, strict=True)) + "</tr>")
        lines.append("points an element does not affect:")
        items = []
        for e in ELEMENTS:
            pts = ", ".join(unaffected[e]) or "none (it moves every point)"
            lines.append(f"  {e}: {pts}")
            mark = " style='color:#b00020'" if e == self.last_element else ""
            items.append(f"<li{mark}>{_SYMBOL[e]}: {html.escape(pts)}</li>")
        self.readout_text = "\n".join(lines)
        self.readout.value = (
            "<table style='font-family:monospace;font-size:90%'>" + "".join(cells)
            + "</table><div>Points an element does not affect "
            "(ringed for the element moved last):</div><ul style='margin:0'>"
            + "".join(items) + "</ul>")

    def _orient(self):
        b, d, h = self._read_geometry()
        if self._geom != (b, d, h):
            self._update()
        self.orientation, self.orientation_text, self.orient_out.value = None, "", ""
        res = relative_orientation(dict(self.parallaxes), b, d, h, use=list(POINTS6))
        true = self.values
        got = {e: float(getattr(res, e)) for e in ELEMENTS}
        self.orientation = res
        lines = ["relative orientation from 11, 13, 31, 33, 51, 53 "
                 "(6 points, 5 unknowns, redundancy 1):"]
        cells = []
        for e in ELEMENTS:
            unit, f = SLIDER_UNITS[e]
            lines.append(f"  {e}: slider {format_value(true[e] / f)} {unit}, "
                         f"recovered {format_value(got[e] / f)} {unit}")
            cells.append(f"<tr><td>{_SYMBOL[e]}</td><td>{format_value(true[e] / f)}</td>"
                         f"<td>{format_value(got[e] / f)}</td><td>{unit}</td></tr>")
        vv = float(res.vv)
        lines.append(f"  [vv] = {vv:.3g} mm^2 (the field is exact, so nothing is left over)")
        self.orientation_text = "\n".join(lines)
        self.orient_out.value = (
            "<b>Orientation from von Gruber's six points</b> (redundancy 1)"
            "<table style='font-family:monospace'><tr><th></th><th>slider</th>"
            "<th>recovered</th><th></th></tr>" + "".join(cells) + "</table>"
            f"[vv] = {vv:.3g} mm²")
        return res

    # -- display -------------------------------------------------------------------
    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)
