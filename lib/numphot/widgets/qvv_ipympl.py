"""The first Q_vv explorer, drawn with matplotlib/ipympl: kept as the baseline of the widget benchmark.

The course uses :class:`numphot.widgets.qvv.QvvExplorer` (bqplot, drawn in the browser);
this version re-renders the whole figure as an image in the kernel after every mouse
event, and ``make e2e`` measures both in the same run (``benchmarks/widgets.md``).

The left panel shows the model area with the orientation points of a
relative orientation in the normal case.  A student drags a point with the
mouse (ipympl), or picks it in the dropdown and nudges it with the arrow
buttons, adds a point at a typed position or removes the selected one.
After every change :func:`numphot.layouts.qvv_summary` computes the cofactor
matrix of the residuals ``Q_vv`` (Molnár VIII.2, his "geometric weight
coefficient matrix") and the picture follows at once:

* open circles at the points with diameters proportional to ``sqrt(q_ii)``,
  the scheme of Molnár's figures in 2.2.3.1.1 (red: poorly checked or not
  checked at all);
* dashed lines joining pairs of points whose 2 x 2 submatrix is nearly
  singular (a blunder in one cannot be told from one in the other, example D);
* the heat map of ``Q_vv`` (red positive, blue negative);
* the readout: ``n``, ``r = n - 5``, ``trace(Q_vv)`` (= r, Molnár 2.21) and
  ``q_ii``, ``sqrt(q_ii)`` of every point; warnings in orange.

With fewer than 6 points or a singular configuration the message says so and
the last good picture stays; the points stay where the student put them.
Artists are created once and updated (``set_offsets``, ``set_data``), so a
change costs well under a millisecond of computing for 50 points.
"""
from __future__ import annotations

import html

import ipywidgets as w
import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.patches import Rectangle

from numphot.layouts import hallert, molnar, qvv_summary
from numphot.widgets.base import ErrorPanel

__all__ = ["QvvExplorerIpympl"]

_CIRCLE_PT = 42.0  # circle diameter in points for sqrt(q_ii) = 1


def _is_canvas_widget(canvas):
    return isinstance(canvas, w.DOMWidget)


class QvvExplorerIpympl:
    """Interactive layout of orientation points and its ``Q_vv``.

    Parameters
    ----------
    names : sequence of str
        Point names (e.g. Molnár's ``"1010"`` …).
    xy : array_like, shape (n, 2)
        Left image coordinates in mm.
    b, d, c : float
        Image base, half-width of the model area and principal distance (mm);
        ``b`` and ``d`` draw the model area, ``b`` and ``c`` enter the design
        matrix (``Q_vv`` does not depend on them in the normal case).
    step : float
        Initial nudge step in mm.
    pick_radius : float
        A mouse press within this distance (mm) of a point grabs it.

    Attributes
    ----------
    names : tuple of str
        Current point names.
    xy : ndarray (n, 2)
        Current coordinates (a copy).
    summary : numphot.layouts.QvvSummary
        The last successful computation (what the picture shows).
    readout_text : str
        Plain text of the readout.
    timings : dict
        Seconds of the last update: ``recompute`` (qvv_summary), ``artists``
        (updating the artists and the readout), ``draw_idle``.
    panel : ErrorPanel
        ``panel.message``: the error or warning now shown.
    widget : ipywidgets.Box
        What the notebook displays.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> ex = QvvExplorerIpympl.from_layout("E")
    >>> ex.summary.r, ex.readout_text.splitlines()[0]
    (3, 'n = 8 points, u = 5 unknowns, r = n - u = 3, trace(Qvv) = 3.000')
    >>> ex.select("1051"); ex.nudge(0.0, 10.0)
    >>> round(float(ex.xy[4, 1]), 1)
    -79.1
    """

    def __init__(self, names, xy, b=90.0, d=90.0, c=152.0, *, step=5.0, pick_radius=8.0):
        import matplotlib.pyplot as plt

        self.b, self.d, self.c = float(b), float(d), float(c)
        self.pick_radius = float(pick_radius)
        names = [str(n) for n in names]
        xy = np.array(xy, dtype=float).reshape(-1, 2)
        if len(names) != len(xy):
            raise ValueError(f"got {len(names)} names but {len(xy)} positions; give one x, y pair per name.")
        self._names = names
        self._xy = xy
        self._initial = (list(names), xy.copy())
        self._drag = None
        self._new_count = 0
        self.summary = None
        self.readout_text = ""
        self.timings = {}
        self.panel = ErrorPanel()

        # ---- controls
        self.point = w.Dropdown(options=self._names, value=self._names[0] if self._names else None,
                                description="point", layout=w.Layout(width="170px"))
        self.step = w.BoundedFloatText(value=float(step), min=0.01, max=1000.0, description="step (mm)",
                                       layout=w.Layout(width="170px"))
        self.buttons = {}
        for key, icon, tip in (("left", "arrow-left", "move the point -x"), ("right", "arrow-right", "move the point +x"),
                               ("up", "arrow-up", "move the point +y"), ("down", "arrow-down", "move the point -y")):
            self.buttons[key] = w.Button(icon=icon, tooltip=tip, layout=w.Layout(width="42px"))
        self.remove_button = w.Button(description="remove", icon="trash", tooltip="remove the selected point",
                                      layout=w.Layout(width="100px"))
        self.reset_button = w.Button(description="reset", icon="undo", tooltip="back to the starting layout",
                                     layout=w.Layout(width="100px"))
        self.new_name = w.Text(value="", placeholder="name", description="new", layout=w.Layout(width="170px"))
        self.new_x = w.FloatText(value=round(self.b / 2, 3), description="x (mm)", layout=w.Layout(width="150px"))
        self.new_y = w.FloatText(value=0.0, description="y (mm)", layout=w.Layout(width="150px"))
        self.add_button = w.Button(description="add", icon="plus", tooltip="add a point at (x, y)",
                                   layout=w.Layout(width="80px"))
        self.readout = w.HTML()

        # ---- figure
        with plt.ioff():
            self.fig, (self.ax, self.ax_q) = plt.subplots(1, 2, figsize=(9.6, 4.6),
                                                          gridspec_kw={"width_ratios": [1.0, 1.1]})
        self._build_artists()
        canvas = self.fig.canvas
        if _is_canvas_widget(canvas):
            canvas.header_visible = False
            canvas.toolbar_visible = False
            figure_box = canvas
        else:  # e.g. Agg in tests
            figure_box = w.HTML("<i>(the figure needs the ipympl backend: %matplotlib widget)</i>")
        self._cids = [
            canvas.mpl_connect("button_press_event", self.on_press),
            canvas.mpl_connect("motion_notify_event", self.on_motion),
            canvas.mpl_connect("button_release_event", self.on_release),
        ]

        # ---- callbacks (guarded: errors become messages)
        self.update = self.panel.guard(self._update)
        self.select = self.panel.guard(self._select)
        self.nudge = self.panel.guard(self._nudge)
        self.move_point = self.panel.guard(self._move_point)
        self.add_point = self.panel.guard(self._add_point)
        self.remove_point = self.panel.guard(self._remove_point)
        self.reset = self.panel.guard(self._reset)
        self.point.observe(lambda ch: self._highlight(), names="value")
        moves = {"left": (-1, 0), "right": (1, 0), "up": (0, 1), "down": (0, -1)}
        for key, (sx, sy) in moves.items():
            self.buttons[key].on_click(lambda _b, sx=sx, sy=sy: self.nudge(sx * self.step.value, sy * self.step.value))
        self.remove_button.on_click(lambda _b: self.remove_point())
        self.reset_button.on_click(lambda _b: self.reset())
        self.add_button.on_click(lambda _b: self.add_point(self.new_name.value, self.new_x.value, self.new_y.value))

        pad = w.HBox([self.buttons["left"], self.buttons["up"], self.buttons["down"], self.buttons["right"]])
        controls = w.VBox([
            w.HBox([self.point, self.step, pad, self.remove_button, self.reset_button]),
            w.HBox([self.new_name, self.new_x, self.new_y, self.add_button]),
            self.panel.widget,
            self.readout,
        ])
        self.widget = w.VBox([figure_box, controls])
        self.update()

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_layout(cls, name, b=90.0, d=90.0, c=152.0, **kwargs):
        """Build the explorer on one of Molnár's layouts ``'A'`` … ``'F2'`` or Hallert's ``6``, ``9``, ``15``.

        Examples
        --------
        >>> import matplotlib; matplotlib.use("Agg")
        >>> QvvExplorerIpympl.from_layout(9).summary.r
        4
        """
        key = str(name).strip()
        if key in ("6", "9", "15"):
            names, xy = hallert(int(key), b, d)
        else:
            names, xy = molnar(key, b, d)
        return cls(names, xy, b, d, c, **kwargs)

    # ------------------------------------------------------------------ state
    @property
    def names(self):
        """Current point names."""
        return tuple(self._names)

    @property
    def xy(self):
        """Current coordinates in mm (a copy)."""
        return self._xy.copy()

    def _index(self, name):
        name = str(name)
        if name not in self._names:
            raise ValueError(f"there is no point {name!r}; choose one of {', '.join(self._names)}.")
        return self._names.index(name)

    def _select(self, name):
        """Make ``name`` the selected point (the one the buttons move or remove)."""
        self._index(name)
        self.point.value = str(name)

    def _nudge(self, dx, dy):
        """Move the selected point by ``(dx, dy)`` mm."""
        if self.point.value is None:
            raise ValueError("no point selected; pick one in the dropdown first.")
        i = self._index(self.point.value)
        self._xy[i] += (float(dx), float(dy))
        self._update()

    def _move_point(self, name, x, y):
        """Put point ``name`` at ``(x, y)`` mm."""
        i = self._index(name)
        p = np.array([float(x), float(y)])
        if not np.isfinite(p).all():
            raise ValueError(f"the new position of {name!r} must be finite numbers in mm; got ({x}, {y}).")
        self._xy[i] = p
        self._update()

    def _add_point(self, name, x, y):
        """Add a point ``name`` at ``(x, y)`` mm (an empty name gets one)."""
        name = str(name).strip()
        if not name:
            self._new_count += 1
            name = f"N{self._new_count}"
            while name in self._names:
                self._new_count += 1
                name = f"N{self._new_count}"
        if name in self._names:
            raise ValueError(f"a point {name!r} exists already; type another name or leave it empty.")
        p = np.array([float(x), float(y)])
        if not np.isfinite(p).all():
            raise ValueError(f"the position of the new point must be finite numbers in mm; got ({x}, {y}).")
        self._names.append(name)
        self._xy = np.vstack([self._xy, p])
        self.point.options = list(self._names)
        self.point.value = name
        self.new_name.value = ""
        self._update()

    def _remove_point(self, name=None):
        """Remove point ``name`` (default: the selected one)."""
        name = self.point.value if name is None else str(name)
        if name is None:
            raise ValueError("no point selected; pick one in the dropdown first.")
        i = self._index(name)
        del self._names[i]
        self._xy = np.delete(self._xy, i, axis=0)
        self.point.options = list(self._names)
        self.point.value = self._names[min(i, len(self._names) - 1)] if self._names else None
        self._update()

    def _reset(self):
        names, xy = self._initial
        self._names, self._xy = list(names), xy.copy()
        self.point.options = list(self._names)
        self.point.value = self._names[0]
        self._update()

    # ------------------------------------------------------------------ mouse
    def _nearest(self, x, y):
        if not len(self._xy):
            return None
        dist = np.hypot(self._xy[:, 0] - x, self._xy[:, 1] - y)
        i = int(np.argmin(dist))
        return i if dist[i] <= self.pick_radius else None

    def on_press(self, event):
        """Mouse press: grab the nearest point within ``pick_radius`` mm."""
        if event.inaxes is not self.ax or event.xdata is None:
            return
        i = self._nearest(event.xdata, event.ydata)
        if i is not None:
            self._drag = i
            self.point.value = self._names[i]

    def on_motion(self, event):
        """Mouse move: the grabbed point follows."""
        if self._drag is None or event.inaxes is not self.ax or event.xdata is None:
            return
        self.move_point(self._names[self._drag], event.xdata, event.ydata)

    def on_release(self, event):
        """Mouse release: let the point go."""
        self._drag = None

    # ------------------------------------------------------------------ drawing
    def _build_artists(self):
        ax, axq = self.ax, self.ax_q
        b, d = self.b, self.d
        ax.add_patch(Rectangle((0.0, -d), b, 2 * d, fill=False, ls="--", ec="0.6", lw=1.0, zorder=1))
        self._pairs = LineCollection(
            [], colors="#b35c00", linestyles="--", linewidths=1.5, zorder=2)
        ax.add_collection(self._pairs)
        self._circles = ax.scatter([], [], s=[], facecolors="none", edgecolors="tab:blue", linewidths=1.5, zorder=3)
        self._dots = ax.scatter([], [], s=14, c="0.15", zorder=4)
        self._sel = ax.scatter([], [], s=160, facecolors="none", edgecolors="tab:green", linewidths=2.0, zorder=5)
        self._labels = []
        self._tick_names = None
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x' (mm)")
        ax.set_ylabel("y' (mm)")
        ax.set_title("points; circles: sqrt(q_ii)", fontsize=10)
        self._image = axq.imshow(np.zeros((1, 1)), cmap="RdBu_r", vmin=-1.0, vmax=1.0, interpolation="nearest")
        self.fig.colorbar(self._image, ax=axq, fraction=0.046, pad=0.04)
        axq.set_title("Q_vv", fontsize=10)
        self.fig.tight_layout()

    def _limits(self):
        lo = np.array([-0.25 * self.b, -1.3 * self.d])
        hi = np.array([1.25 * self.b, 1.3 * self.d])
        if len(self._xy):
            lo = np.minimum(lo, self._xy.min(axis=0) - 0.1 * self.d)
            hi = np.maximum(hi, self._xy.max(axis=0) + 0.1 * self.d)
        return lo, hi

    def _highlight(self, draw=True):
        v = self.point.value
        off = self._xy[[self._names.index(v)]] if v in self._names else np.empty((0, 2))
        self._sel.set_offsets(off)
        if draw:
            self.fig.canvas.draw_idle()

    def _redraw(self, s):
        xy = self._xy
        names = self._names
        self._dots.set_offsets(xy)
        self._circles.set_offsets(xy)
        self._circles.set_sizes((_CIRCLE_PT * s.sqrt_qii) ** 2)
        bad = set(s.weak) | set(s.uncheckable)
        self._circles.set_edgecolors(["#b00020" if i in bad else "tab:blue" for i in range(s.n)])
        self._pairs.set_segments([xy[[i, j]] for i, j, _ in s.dependent_pairs])
        # labels: reuse Text artists, make or drop only the difference
        while len(self._labels) < len(names):
            self._labels.append(self.ax.annotate("", (0, 0), xytext=(4, 4), textcoords="offset points",
                                                 fontsize=8, zorder=6))
        while len(self._labels) > len(names):
            self._labels.pop().remove()
        seen = {}
        for t, n, p in zip(self._labels, names, xy, strict=True):
            key = (round(p[0], 1), round(p[1], 1))
            k = seen.get(key, 0)              # stack the names of coincident points
            seen[key] = k + 1
            t.set_text(n)
            t.xy = (p[0], p[1])
            t.xyann = (4, 4 - 10 * k)
        lo, hi = self._limits()
        self.ax.set_xlim(lo[0], hi[0])
        self.ax.set_ylim(lo[1], hi[1])
        # heat map
        n = s.n
        if self._image.get_array().shape != (n, n):
            self._image.set_extent((-0.5, n - 0.5, n - 0.5, -0.5))
        if self._tick_names != tuple(names):
            # names on the axes only while they are legible (text is the costly part of a draw)
            ticks = np.arange(n) if n <= 20 else np.arange(0, n, 5)
            labels = [names[i] for i in ticks] if n <= 20 else [str(i + 1) for i in ticks]
            self.ax_q.set_xticks(ticks, labels, rotation=90, fontsize=7)
            self.ax_q.set_yticks(ticks, labels, fontsize=7)
            self._tick_names = tuple(names)
        self._image.set_data(s.Qvv)
        self._highlight(draw=False)

    def _write_readout(self, s):
        lines = [f"n = {s.n} points, u = {s.u} unknowns, r = n - u = {s.r}, trace(Qvv) = {s.trace:.3f}"]
        i_min = int(np.argmin(s.sqrt_qii))
        lines.append(f"average q_ii = r/n = {s.r / s.n:.3f}; smallest sqrt(q_ii) = {s.sqrt_qii[i_min]:.3f} "
                     f"({s.names[i_min]})")
        lines += [f"{n:>6}  q_ii = {q:.3f}  sqrt(q_ii) = {r:.3f}" for n, q, r in zip(s.names, s.qii, s.sqrt_qii, strict=True)]
        self.readout_text = "\n".join(lines)
        head = html.escape(lines[0]) + "<br>" + html.escape(lines[1])
        rows = "".join(f"<tr><td>{html.escape(n)}</td><td>{q:.3f}</td><td>{r:.3f}</td></tr>"
                       for n, q, r in zip(s.names, s.qii, s.sqrt_qii, strict=True))
        self.readout.value = (
            f"<div style='font-family:monospace'>{head}</div>"
            "<div style='max-height:180px;overflow-y:auto'><table style='font-family:monospace'>"
            "<tr><th>point</th><th>q_ii</th><th>sqrt(q_ii)</th></tr>" + rows + "</table></div>"
        )

    def _update(self, change=None):
        import time

        t0 = time.perf_counter()
        s = qvv_summary(self._xy, self.b, self.c, names=self._names)   # raises -> message, picture kept
        t1 = time.perf_counter()
        self.summary = s
        self._redraw(s)
        self._write_readout(s)
        warn = s.warnings()
        if warn:
            self.panel.show(" | ".join(warn), kind="warning")
        t2 = time.perf_counter()
        self.fig.canvas.draw_idle()   # ipympl: deferred to the browser; Agg: draws now
        t3 = time.perf_counter()
        self.timings = {"recompute": t1 - t0, "artists": t2 - t1, "draw_idle": t3 - t2}

    # ------------------------------------------------------------------ display
    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)
