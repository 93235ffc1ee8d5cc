"""Pictures of an adjustment: the Q_vv heat map and residuals side by side.

Used by the least-squares chapters and the geometric-weight widgets, so that
every chapter draws Q_vv the same way (symmetric colour scale, point names on
both axes).
"""
from __future__ import annotations

import numpy as np

from numphot.layouts import qvv_summary
from numphot.plots.drawing import draw_points

__all__ = ["qvv_heatmap", "residual_bars", "draw_geometric_weights", "plot_qii_grid", "plot_redundancy_numbers"]


def qvv_heatmap(ax, Qvv, names=None, *, annotate=None, cmap="RdBu_r"):
    """Draw the cofactor matrix of the residuals as a heat map (Molnár 2.2.3.1.1).

    Parameters
    ----------
    ax : matplotlib Axes
    Qvv : array_like (n, n)
        Cofactor matrix of the residuals (dimensionless for unit weights).
    names : sequence of str, optional
        Point names for the axes.
    annotate : bool, optional
        Print the values into the cells (default: when n <= 12).
    cmap : str
        A diverging colour map; the scale is symmetric about 0 and runs to +-1.

    Returns
    -------
    matplotlib.image.AxesImage
        Update it with ``im.set_data(new_Qvv)`` for a fast redraw.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> im = qvv_heatmap(ax, [[0.5, -0.5], [-0.5, 0.5]], ["a", "b"])
    >>> im.get_clim()
    (-1.0, 1.0)
    >>> plt.close(fig)
    """
    Q = np.asarray(Qvv, dtype=float)
    if Q.ndim != 2 or Q.shape[0] != Q.shape[1]:
        raise ValueError(f"Qvv must be a square matrix; got shape {Q.shape}.")
    n = Q.shape[0]
    im = ax.imshow(Q, cmap=cmap, vmin=-1.0, vmax=1.0, interpolation="nearest")
    ticks = np.arange(n)
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    if names is not None:
        if len(names) != n:
            raise ValueError(f"got {len(names)} names for a {n} x {n} matrix; give one name per row.")
        ax.set_xticklabels(names, rotation=90, fontsize=8)
        ax.set_yticklabels(names, fontsize=8)
    ax.set_title(r"$Q_{vv}$")
    if annotate is None:
        annotate = n <= 12
    if annotate:
        for i in range(n):
            for j in range(n):
                ax.text(j, i, f"{Q[i, j]:.2f}", ha="center", va="center", fontsize=7,
                        color="white" if abs(Q[i, j]) > 0.6 else "black")
    return im


def residual_bars(ax, names, series, *, unit="mm", highlight=None):
    """Bar chart of several residual series per point, side by side.

    Parameters
    ----------
    ax : matplotlib Axes
    names : sequence of str
        Point names (x axis).
    series : dict of label -> array_like (n,)
        E.g. ``{"v": res.v, "v scaled": res.scaled_residuals}``.
    unit : str
        Unit for the y-axis label.
    highlight : int, optional
        Index of a point to mark (e.g. where a blunder was planted).

    Returns
    -------
    list of BarContainer

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> bars = residual_bars(ax, ["a", "b"], {"v": [0.1, -0.1]})
    >>> len(bars)
    1
    >>> plt.close(fig)
    """
    n = len(names)
    k = len(series)
    if k == 0:
        raise ValueError("series is empty: give at least one residual series to draw.")
    width = 0.8 / k
    x = np.arange(n)
    bars = []
    for j, (label, values) in enumerate(series.items()):
        values = np.asarray(values, dtype=float)
        if values.shape != (n,):
            raise ValueError(f"series {label!r} has shape {values.shape}; expected ({n},), one value per point.")
        bars.append(ax.bar(x + (j - (k - 1) / 2) * width, values, width, label=label))
    ax.axhline(0.0, color="0.3", lw=0.8)
    ax.set_xticks(x)
    ax.set_xticklabels(names, rotation=90 if n > 12 else 0)
    ax.set_ylabel(unit)
    if highlight is not None:
        ax.axvspan(highlight - 0.45, highlight + 0.45, color="0.85", zorder=0)
    ax.legend(fontsize=8)
    return bars


def draw_geometric_weights(ax, names, xy, summary=None, *, b=None, d=None, title=None, scale=40.0,
                           merge_labels=None):
    """Draw a layout with circles of diameter ``∝ sqrt(q_ii)``, the scheme of Molnár's figures.

    Poorly checked points get red circles; nearly singular pairs are joined by
    a dashed line.  Uses :func:`numphot.plots.drawing.draw_points`.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    names, xy
        The layout (mm).
    summary : QvvSummary, optional
        Default: ``qvv_summary(xy, names=names)``.
    b, d : float, optional
        Draw the model area ``0 <= x <= b``, ``-d <= y <= d``.
    title : str, optional
    scale : float
        Circle diameter in points for ``sqrt(q_ii) = 1``.
    merge_labels : float, optional
        Points closer than this (mm) share one label ``"1010/1020"`` instead of
        overprinting each other (Molnár's layout D has two points at each corner).

    Returns
    -------
    matplotlib.collections.PathCollection
        The circles.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> from numphot.layouts import molnar
    >>> names, xy = molnar("A")
    >>> circles = draw_geometric_weights(ax, names, xy, b=90, d=90)
    >>> len(circles.get_sizes())
    6
    >>> names, xy = molnar("D")
    >>> _ = draw_geometric_weights(ax := Figure().add_subplot(), names, xy, merge_labels=3.0)
    >>> sorted(t.get_text() for t in ax.texts)
    ['1010/1020', '1030', '1040/1050', '2010/2020', '2030', '2040/2050']
    """
    if merge_labels is not None and not (np.isfinite(float(merge_labels)) and float(merge_labels) >= 0):
        raise ValueError(f"merge_labels must be a non-negative distance in mm; got {merge_labels!r}.")
    s = qvv_summary(xy, names=names) if summary is None else summary
    xy = np.asarray(xy, dtype=float)
    outline = (b, d) if b is not None and d is not None else None
    for i, j, _ in s.dependent_pairs:
        ax.plot(xy[[i, j], 0], xy[[i, j], 1], ls="--", color="#b35c00", lw=1.2, zorder=2)
    draw_points(ax, names, xy, outline=outline, size=10, fontsize=7)
    if merge_labels is not None:
        _merge_close_labels(ax, list(names), xy, float(merge_labels))
    bad = set(s.weak) | set(s.uncheckable)
    circles = ax.scatter(xy[:, 0], xy[:, 1], s=(scale * s.sqrt_qii) ** 2, facecolors="none",
                         edgecolors=["#b00020" if i in bad else "tab:blue" for i in range(s.n)],
                         linewidths=1.3, zorder=4)
    ax.margins(0.18)
    if title:
        ax.set_title(title, fontsize=10)
    return circles


def _merge_close_labels(ax, names, xy, within):
    """Join the labels of points closer than ``within`` (mm) into one ``"a/b"`` label."""
    texts = {t.get_text(): t for t in ax.texts if t.get_text() in names}
    for i, a in enumerate(names):
        for j in range(i + 1, len(names)):
            other = names[j]
            if a in texts and other in texts and np.hypot(*(xy[i] - xy[j])) < within:
                texts[a].set_text(f"{texts[a].get_text()}/{other}")
                texts.pop(other).remove()


def plot_qii_grid(ax, xy, qii, *, xlabels=None, ylabels=None, title="q_ii on the grid", colorbar=True, fmt=".2f"):
    """The redundancy numbers ``q_ii`` of a rectangular grid layout as an image, values written in the cells.

    The points are placed by their coordinates: one image column per distinct
    ``x`` (left to right, increasing), one image row per distinct ``y`` (top to
    bottom, decreasing: ``+d`` on top as in the layout drawings).  Colour scale
    ``viridis`` from 0 (not checked) to 1 (fully checked), the diagonal of
    ``Q_vv`` of Molnár (2.3) (dimensionless).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    xy : array_like (n, 2)
        Point positions (mm) on a full rectangular grid (every x with every y, once).
    qii : array_like (n,)
        ``q_ii`` of the points, in the order of ``xy``.
    xlabels, ylabels : sequence of str, optional
        Tick labels of the columns (increasing x) and rows (decreasing y);
        default the coordinates in mm.
    title : str
    colorbar : bool
        Add a colour bar next to ``ax``.
    fmt : str
        Format of the written values.

    Returns
    -------
    matplotlib.image.AxesImage

    Raises
    ------
    ValueError
        If the points do not form a full rectangular grid, or the lengths disagree.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> im = plot_qii_grid(ax, [[0, 1], [1, 1], [0, -1], [1, -1]], [0.1, 0.2, 0.3, 0.4], colorbar=False)
    >>> im.get_array().tolist()
    [[0.1, 0.2], [0.3, 0.4]]
    """
    xy = np.asarray(xy, dtype=float)
    q = np.asarray(qii, dtype=float)
    if xy.ndim != 2 or xy.shape[1] != 2 or not np.all(np.isfinite(xy)):
        raise ValueError(f"xy must be finite point positions of shape (n, 2); got shape {xy.shape}.")
    if q.shape != (len(xy),):
        raise ValueError(f"qii must hold one value per point, shape ({len(xy)},); got shape {q.shape}.")
    xs = np.unique(xy[:, 0])
    ys = np.unique(xy[:, 1])[::-1]
    if len(xs) * len(ys) != len(xy):
        raise ValueError(
            f"the {len(xy)} points are not a full rectangular grid ({len(xs)} distinct x, {len(ys)} distinct y); "
            "draw the layout with draw_geometric_weights instead."
        )
    for labels, n, what in ((xlabels, len(xs), "xlabels"), (ylabels, len(ys), "ylabels")):
        if labels is not None and len(labels) != n:
            raise ValueError(f"{what} must have {n} entries (one per grid {'column' if what == 'xlabels' else 'row'}); "
                             f"got {len(labels)}.")
    grid = np.full((len(ys), len(xs)), np.nan)
    for (x, y), val in zip(xy, q, strict=True):
        i, j = int(np.flatnonzero(ys == y)[0]), int(np.flatnonzero(xs == x)[0])
        if not np.isnan(grid[i, j]):
            raise ValueError(f"two points at ({x:g}, {y:g}); a grid layout has one point per position.")
        grid[i, j] = val
    im = ax.imshow(grid, cmap="viridis", vmin=0, vmax=1)
    for (i, j), val in np.ndenumerate(grid):
        ax.text(j, i, format(val, fmt), ha="center", va="center", color="w")
    ax.set_xticks(range(len(xs)), [f"{x:g}" for x in xs] if xlabels is None else list(xlabels))
    ax.set_yticks(range(len(ys)), [f"{y:g}" for y in ys] if ylabels is None else list(ylabels))
    ax.set_title(title, fontsize=10)
    if colorbar:
        ax.figure.colorbar(im, ax=ax, fraction=0.05)
    return im


def plot_redundancy_numbers(ax, names, XY, r, *, size=900.0, colorbar=True, unit="m"):
    """The redundancy numbers ``r_i = q_ii`` at the points: circle area and colour ``∝ r_i`` (chapter 01).

    Molnár (2.3): ``q_ii`` is the share of an observation's own error that shows
    in its residual, between 0 (not checked at all) and 1 (fully checked).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    names : sequence of str
        Point names, written next to the points.
    XY : array_like (n, 2)
        Point positions (in ``unit``).
    r : array_like (n,)
        Redundancy numbers ``q_ii`` (dimensionless, 0 ... 1).
    size : float
        Circle area in points² for ``r_i = 1`` (> 0).
    colorbar : bool
        Add a colour bar next to ``ax``.
    unit : str
        Unit of the coordinates, for the axis labels.

    Returns
    -------
    matplotlib.collections.PathCollection

    Raises
    ------
    ValueError
        If the lengths disagree, a value is not finite, or ``size`` is not positive.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> sc = plot_redundancy_numbers(Figure().add_subplot(), ["a", "b"], [[0, 0], [1, 1]], [0.5, 1.0])
    >>> sc.get_sizes().tolist()
    [450.0, 900.0]
    """
    XY = np.asarray(XY, dtype=float)
    r = np.asarray(r, dtype=float)
    if XY.ndim != 2 or XY.shape[1] != 2 or not np.all(np.isfinite(XY)):
        raise ValueError(f"XY must be finite positions of shape (n, 2); got shape {XY.shape}.")
    if r.shape != (len(XY),) or len(names) != len(XY):
        raise ValueError(f"give one name and one redundancy number per point: {len(XY)} points, "
                         f"{len(names)} names, r of shape {r.shape}.")
    if not np.all(np.isfinite(r)):
        raise ValueError("r contains NaN or infinite values; redundancy numbers lie between 0 and 1.")
    size = float(size)
    if not np.isfinite(size) or size <= 0:
        raise ValueError(f"size must be a positive circle area in points²; got {size!r}.")
    sc = ax.scatter(*XY.T, s=size * r, c=r, cmap="viridis", vmin=0, vmax=1, edgecolor="k")
    for name, (X, Y) in zip(names, XY, strict=True):
        ax.annotate(name, (X, Y), xytext=(6, 6), textcoords="offset points", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel(f"X [{unit}]")
    ax.set_ylabel(f"Y [{unit}]")
    ax.set_title("redundancy numbers $r_i = q_{ii}$ (circle area)")
    if colorbar:
        ax.figure.colorbar(sc, ax=ax, shrink=0.8)
    return sc
