"""Drawing helpers shared by the chapters: point layouts and y-parallax fields.

(Presentation layer: formerly ``numphot.plotting``.)

Everything here draws into an :class:`matplotlib.axes.Axes` that the caller
made, so the helpers work with any backend (ipympl in the notebooks, Agg in
the tests; this module never selects a backend).  Functions that a widget
redraws return an artist object with an ``update`` method, so that a callback
changes the data of existing artists instead of plotting again.

Coordinates are model coordinates in mm: ``x`` along the base, ``y`` across
it.  Hallert's model area is the rectangle ``0 <= x <= b``, ``-d <= y <= d``
with the principal points ``31`` at ``(0, 0)`` and ``33`` at ``(b, 0)``.

Contents
--------
- :func:`draw_points` -- labelled points, optional model-area outline.
- :func:`hallert_layout` -- Hallert's 6, 9 and 15 point layouts by key
  (the 6 points are von Gruber's points).
- :func:`draw_layout_hallert` -- Hallert's layouts, points named ``11`` … ``53``.
- :func:`draw_layout_molnar` -- Molnár's numbering ``1010`` … ``2050``.
- :func:`draw_parallax_field` -- arrows or bars in ``y`` showing a y-parallax
  at each point with a scale bar in mm; returns a :class:`ParallaxField`
  whose :meth:`ParallaxField.update` redraws in place.
- :func:`draw_element_patterns` -- one small panel per orientation element.
- :func:`draw_dependent_pair` -- a 3-D sketch of the dependent pair and of
  its five elements.
- :func:`plot_layouts_overview` -- Hallert's and Molnár's layouts side by side
  on one scale (chapter 00).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from matplotlib import colors as mcolors
from matplotlib.collections import LineCollection
from matplotlib.patches import Rectangle

from numphot import parallax
from numphot._validate import positive, positive_lengths
from numphot.parallax import design_matrix, point_xy

__all__ = [
    "LAYOUT_KEYS",
    "hallert_layout",
    "PointArtists",
    "draw_points",
    "draw_layout_hallert",
    "draw_layout_molnar",
    "ParallaxField",
    "draw_parallax_field",
    "nice_length",
    "format_value",
    "draw_element_patterns",
    "draw_dependent_pair",
    "plot_layouts_overview",
]

#: Keys of :func:`hallert_layout`: Hallert's symmetric layouts, taken from
#: :mod:`numphot.parallax` (``POINTS6`` = von Gruber's points, eqs. 1-7;
#: ``POINTS9``, eqs. 8-10; ``POINTS15``, appendix Fig. 3).
LAYOUT_KEYS = {"6": "POINTS6", "gruber": "POINTS6", "9": "POINTS9", "15": "POINTS15"}

_PRINCIPAL = ("31", "33")


def hallert_layout(layout):
    """Names of one of Hallert's point layouts.

    Parameters
    ----------
    layout : str or sequence of str
        ``"6"`` or ``"gruber"`` (von Gruber's points 11, 13, 31, 33, 51, 53),
        ``"9"`` (eqs. 8-10) or ``"15"`` (appendix); a sequence of names is
        checked and returned as a tuple.

    Returns
    -------
    tuple of str

    Raises
    ------
    ValueError
        For an unknown layout key or a name that is not one of ``11`` … ``53``.

    Examples
    --------
    >>> hallert_layout("gruber")
    ('11', '13', '31', '33', '51', '53')
    >>> len(hallert_layout("15"))
    15
    """
    if isinstance(layout, str):
        key = layout.strip().lower()
        if key in LAYOUT_KEYS:
            return tuple(getattr(parallax, LAYOUT_KEYS[key]))
        if len(key) != 2:
            raise ValueError(
                f"unknown Hallert layout {layout!r}; use '6' (or 'gruber'), '9', "
                "'15', or give a list of point names such as ['11', '13']."
            )
        layout = [layout]
    names = tuple(str(n) for n in layout)
    bad = [n for n in names if n not in parallax.POINTS15]
    if bad:
        raise ValueError(
            f"unknown Hallert point name(s) {bad}; names are row 1-5 followed by "
            "column 1-3, e.g. '11', '32', '53'."
        )
    return names


def _as_xy(names, xy):
    """Validate names and an (n, 2) array of positions; return both."""
    names = [str(n) for n in names]
    xy = np.asarray(xy, dtype=float)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(
            f"xy must have shape (n, 2) (one x, y pair per point in mm); got shape {xy.shape}."
        )
    if len(names) != xy.shape[0]:
        raise ValueError(
            f"got {len(names)} names but {xy.shape[0]} positions; give one x, y pair per name."
        )
    bad = ~np.isfinite(xy).all(axis=1)
    if bad.any():
        which = [names[i] for i in np.flatnonzero(bad)]
        raise ValueError(
            f"point(s) {which} have NaN or infinite coordinates; fix or remove them before drawing."
        )
    return names, xy


@dataclass
class PointArtists:
    """Artists made by :func:`draw_points` (kept so that a caller can restyle them).

    Attributes
    ----------
    points : matplotlib.collections.PathCollection
    labels : list of matplotlib.text.Text
    outline : matplotlib.patches.Rectangle or None
    highlight : matplotlib.collections.PathCollection or None
    """

    points: object
    labels: list = field(default_factory=list)
    outline: object = None
    highlight: object = None

    def set_highlight(self, mask):
        """Ring the points where ``mask`` is true (e.g. points an element does not affect).

        Examples
        --------
        >>> from matplotlib.figure import Figure
        >>> ax = Figure().add_subplot()
        >>> art = draw_points(ax, ["a", "b"], [[0, 0], [1, 0]], highlight=[False, False])
        >>> _ = art.set_highlight([True, False])
        >>> art.highlight.get_sizes().tolist()
        [180.0, 0.0]
        """
        if self.highlight is None:
            raise ValueError("these points were drawn without highlight=...; draw them with "
                             "highlight=[False] * n to be able to ring points later.")
        mask = np.asarray(mask, dtype=bool)
        self.highlight.set_sizes(np.where(mask, 180.0, 0.0))
        return self.highlight


def draw_points(ax, names, xy, *, outline=None, labels=True, highlight=None,
                color="0.15", size=30, marker="o", fontsize=9, label_offset=(4, 4),
                zorder=3):
    """Draw labelled points, optionally with Hallert's model-area outline.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    names : sequence of str
        Point names written next to the points.
    xy : array_like, shape (n, 2)
        Model coordinates in mm.
    outline : (b, d) or None
        Draw the model area ``0 <= x <= b``, ``-d <= y <= d`` (mm).
    labels : bool
        Write the names.
    highlight : array_like of bool or None
        Points ringed in red; pass ``[False] * n`` to be able to ring points
        later with :meth:`PointArtists.set_highlight`.
    color, size, marker, fontsize, label_offset, zorder
        Style; ``label_offset`` in points.

    Returns
    -------
    PointArtists

    Raises
    ------
    ValueError
        If ``xy`` is not (n, 2), its length differs from ``names``, or it holds
        NaN/inf.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> art = draw_points(ax, ["31", "33"], [[0, 0], [100, 0]], outline=(100, 100))
    >>> [t.get_text() for t in art.labels], art.outline.get_height()
    (['31', '33'], 200.0)
    >>> draw_points(ax, ["31"], [[0, 0], [1, 1]])
    Traceback (most recent call last):
    ...
    ValueError: got 1 names but 2 positions; give one x, y pair per name.
    """
    names, xy = _as_xy(names, xy)
    out = None
    if outline is not None:
        b, d = (float(v) for v in outline)
        positive_lengths(b=b, d=d)
        out = Rectangle((0.0, -d), b, 2 * d, fill=False, lw=1.0, ls="--",
                        ec="0.5", zorder=1)
        ax.add_patch(out)
        ax.update_datalim([(0.0, -d), (b, d)])
    pts = ax.scatter(xy[:, 0], xy[:, 1], s=size, c=color, marker=marker, zorder=zorder)
    hl = None
    if highlight is not None:
        mask = np.asarray(highlight, dtype=bool)
        if mask.shape != (len(names),):
            raise ValueError(f"highlight needs one True/False per point ({len(names)}); "
                             f"got shape {mask.shape}.")
        hl = ax.scatter(xy[:, 0], xy[:, 1], s=np.where(mask, 180.0, 0.0),
                        facecolors="none", edgecolors="#b00020", linewidths=1.5,
                        zorder=zorder + 1)
    texts = []
    if labels:
        for name, (x, y) in zip(names, xy, strict=True):
            texts.append(ax.annotate(name, (x, y), xytext=label_offset,
                                     textcoords="offset points", fontsize=fontsize,
                                     zorder=zorder + 1))
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    return PointArtists(points=pts, labels=texts, outline=out, highlight=hl)


def draw_layout_hallert(ax, names, b, d, *, highlight=None, show_all=False,
                        base=True, **kwargs):
    """Draw one of Hallert's point layouts (points ``11`` … ``53``, Fig. 1 and Fig. 3).

    Positions come from :func:`numphot.parallax.point_xy`: row 1 at ``y = d``
    down to row 5 at ``y = -d``, column 1 at ``x = 0``, 2 at ``b/2``, 3 at
    ``x = b``; ``31`` and ``33`` are the principal points (drawn as squares).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    names : str or sequence of str
        ``"6"``/``"gruber"`` (von Gruber's six points), ``"9"``, ``"15"`` or a
        list of names (see :func:`hallert_layout`).
    b, d : float
        Base and half model width in mm (> 0).
    highlight : sequence of str, optional
        Names to ring in red (they must belong to ``names``).
    show_all : bool
        Also draw the other of the 15 points, small and grey, unlabelled.
    base : bool
        Draw the base line from ``31`` to ``33`` and mark it ``b``.
    **kwargs
        Passed to :func:`draw_points`.

    Returns
    -------
    PointArtists

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> art = draw_layout_hallert(ax, "gruber", b=100, d=100, highlight=["31"])
    >>> [t.get_text() for t in art.labels]
    ['11', '13', '31', '33', '51', '53']
    >>> art.highlight.get_sizes().tolist()
    [0.0, 0.0, 180.0, 0.0, 0.0, 0.0]
    """
    names = hallert_layout(names)
    positive_lengths(b=b, d=d)
    xy = np.asarray(point_xy(list(names), b, d), dtype=float)
    if show_all:
        rest = [n for n in hallert_layout("15") if n not in names]
        if rest:
            rxy = np.asarray(point_xy(rest, b, d), dtype=float)
            ax.scatter(rxy[:, 0], rxy[:, 1], s=10, c="0.7", zorder=2)
    mask = None
    if highlight is not None:
        hl = hallert_layout(list(highlight)) if len(highlight) else ()
        missing = [n for n in hl if n not in names]
        if missing:
            raise ValueError(f"cannot highlight {missing}: not in the drawn layout {list(names)}.")
        mask = [n in hl for n in names]
    if base:
        ax.plot([0.0, b], [0.0, 0.0], color="0.5", lw=0.8, zorder=1)
        ax.annotate("b", (b / 4, 0.0), xytext=(0, 3), textcoords="offset points",
                    ha="center", fontsize=9, color="0.4")
    kwargs.setdefault("outline", (b, d))
    art = draw_points(ax, names, xy, highlight=mask, **kwargs)
    prin = [i for i, n in enumerate(names) if n in _PRINCIPAL]
    if prin:
        ax.scatter(xy[prin, 0], xy[prin, 1], s=70, marker="s", facecolors="none",
                   edgecolors="0.15", zorder=3)
    ax.set_xlabel("x (mm, along the base)")
    ax.set_ylabel("y (mm)")
    return art


def draw_layout_molnar(ax, names, xy, *, labels=True, outline=False, **kwargs):
    """Draw points in Molnár's numbering ``1010`` … ``2050``.

    The first two digits give the column: ``10`` the left column (``x = 0``,
    through the left principal point), ``20`` the right column (``x = b``);
    the last two digits give the position along ``y``.  Positions are given,
    so any of Molnár's layouts can be drawn.  Left points are blue circles,
    right points orange squares.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    names : sequence of str
        Four-digit names starting with ``10`` or ``20``.
    xy : array_like, shape (n, 2)
        Model coordinates in mm.
    labels : bool
        Write the names.
    outline : bool
        Draw the bounding rectangle of the points.
    **kwargs
        Passed to :func:`draw_points` (not ``color`` or ``marker``).

    Returns
    -------
    dict
        ``{"10": PointArtists, "20": PointArtists}`` for the columns present.

    Raises
    ------
    ValueError
        For a name that is not four digits starting with ``10`` or ``20``.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> art = draw_layout_molnar(ax, ["1010", "1030", "2010", "2030"],
    ...                          [[0, 90], [0, 0], [90, 90], [90, 0]])
    >>> sorted(art), [t.get_text() for t in art["20"].labels]
    (['10', '20'], ['2010', '2030'])
    >>> draw_layout_molnar(ax, ["3010"], [[0, 0]])
    Traceback (most recent call last):
    ...
    ValueError: Molnár point names have four digits starting with 10 (left column) or 20 (right column); got ['3010'].
    """
    names, xy = _as_xy(names, xy)
    bad = [n for n in names if not (len(n) == 4 and n.isdigit() and n[:2] in ("10", "20"))]
    if bad:
        raise ValueError(
            "Molnár point names have four digits starting with 10 (left column) or "
            f"20 (right column); got {bad}."
        )
    style = {"10": dict(color="tab:blue", marker="o"), "20": dict(color="tab:orange", marker="s")}
    out = {}
    for col, st in style.items():
        idx = [i for i, n in enumerate(names) if n[:2] == col]
        if idx:
            out[col] = draw_points(ax, [names[i] for i in idx], xy[idx], labels=labels,
                                   **st, **kwargs)
    if outline:
        (x0, y0), (x1, y1) = xy.min(axis=0), xy.max(axis=0)
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ls="--",
                               ec="0.5", lw=1.0, zorder=1))
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    return out


def format_value(value, decimals=3):
    """Format a signed number for a readout: ``'+0.250'``; a negative zero prints as ``'+0.000'``.

    Examples
    --------
    >>> format_value(0.25), format_value(-0.0), format_value(-1.23456, 2)
    ('+0.250', '+0.000', '-1.23')
    """
    return f"{float(value) + 0.0:+.{decimals}f}"


def nice_length(value):
    """Round a positive length to 1, 2 or 5 times a power of ten (for scale bars).

    Examples
    --------
    >>> nice_length(0.37), nice_length(0.07), nice_length(1.6)
    (0.5, 0.05, 2.0)
    """
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"a scale-bar length must be positive and finite; got {value!r}.")
    exp = math.floor(math.log10(value))
    frac = value / 10.0 ** exp
    # geometric midpoints: the result is within a factor sqrt(2.5) of value
    step = 1.0 if frac < 2 ** 0.5 else 2.0 if frac < 10 ** 0.5 else 5.0 if frac < 50 ** 0.5 else 10.0
    return float(round(step * 10.0 ** exp, 12))


@dataclass
class ParallaxField:
    """Artists of a y-parallax field; :meth:`update` redraws them in place.

    Attributes
    ----------
    ax : matplotlib.axes.Axes
    xy : ndarray, shape (n, 2)
        Point positions in mm.
    p : ndarray, shape (n,)
        The y-parallaxes now drawn, mm.
    scale : float
        Plot mm per mm of y-parallax (arrow length = ``scale * p``).
    style : str
        ``"arrows"`` or ``"bars"``.
    artist : Quiver or LineCollection
    norm : matplotlib.colors.Normalize
        Colour scale of the values (fixed at drawing time).
    values : list of Text
        The numbers written next to the points (empty unless asked for).
    scalebar : list of artists
        The reference bar and its label.
    """

    ax: object
    xy: np.ndarray
    p: np.ndarray
    scale: float
    style: str
    artist: object
    norm: object
    values: list = field(default_factory=list)
    scalebar: list = field(default_factory=list)
    unit: str = "mm"

    def _segments(self, p):
        tips = self.xy.copy()
        tips[:, 1] += self.scale * p
        return np.stack([self.xy, tips], axis=1)

    def update(self, p):
        """Show new y-parallaxes ``p`` (mm) with the same scale; return the changed artists.

        Examples
        --------
        >>> from matplotlib.figure import Figure
        >>> ax = Figure().add_subplot()
        >>> f = draw_parallax_field(ax, [[0, 0], [100, 0]], [0.1, -0.2], scale=100,
        ...                         values=True)
        >>> arts = f.update([0.3, 0.0])
        >>> f.p.tolist(), [t.get_text() for t in f.values]
        ([0.3, 0.0], ['+0.300', '+0.000'])
        """
        p = np.asarray(p, dtype=float).reshape(-1)
        if p.shape != self.p.shape:
            raise ValueError(f"need one y-parallax per drawn point ({self.p.size}); got {p.size}.")
        if not np.isfinite(p).all():
            raise ValueError("y-parallaxes must be finite numbers (mm); got NaN or inf.")
        self.p = p
        if self.style == "arrows":
            self.artist.set_UVC(np.zeros_like(p), p, p)
        else:
            self.artist.set_segments(self._segments(p))
            self.artist.set_array(p)
        for t, val in zip(self.values, p, strict=True):
            t.set_text(format_value(val))
        return [self.artist, *self.values]


def draw_parallax_field(ax, xy, p, *, scale=None, style="arrows", ref=None,
                        vmax=None, values=False, cmap="coolwarm", width=None,
                        scalebar_xy=None, fontsize=8, scalebar=True):
    """Draw a y-parallax at each point as an arrow or bar along ``y``.

    An arrow (or bar) starts at the point and is ``scale * p`` plot-mm long:
    up for a positive y-parallax, down for a negative one; the colour also
    shows the value (``cmap`` over ``[-vmax, vmax]``).  A scale bar of
    ``ref`` mm of y-parallax is drawn to the right of the points.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    xy : array_like, shape (n, 2)
        Point positions in mm.
    p : array_like, shape (n,)
        y-parallaxes in mm (any sign convention; the arrow follows the sign).
    scale : float, optional
        Plot mm per mm of y-parallax.  Default: the largest ``|p|`` becomes a
        quarter of the extent of the points.  Keep it fixed in a widget.
    style : {"arrows", "bars"}
    ref : float, optional
        Length of the scale bar in mm of y-parallax (default: a round number
        near a fifth of the extent divided by ``scale``).
    vmax : float, optional
        Colour limit in mm (default ``max |p|``, or ``ref`` if all ``p`` are 0).
    values : bool
        Write each value (mm, 3 decimals) next to its point.
    cmap : str
    width : float, optional
        Arrow shaft width in axes-width fractions, or bar line width in points.
    scalebar_xy : (x, y), optional
        Lower end of the scale bar in mm (default right of the points).
    fontsize : float
    scalebar : bool
        Draw the scale bar (False for a pattern without a unit); its place is
        kept free either way, so panels with and without it line up.

    Returns
    -------
    ParallaxField
        Call its ``update(p)`` to redraw without plotting again.

    Raises
    ------
    ValueError
        For mismatched shapes, NaN/inf, a non-positive ``scale`` or ``ref``, or
        an unknown ``style``.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> xy = [[0, 100], [100, 100], [0, -100], [100, -100]]
    >>> f = draw_parallax_field(ax, xy, [0.2, 0.0, -0.1, 0.05], scale=200)
    >>> f.scale, f.style, f.scalebar[1].get_text()
    (200.0, 'arrows', '0.2 mm')
    >>> draw_parallax_field(ax, xy, [1, -1, -1, 1], scalebar=False).scalebar    # a pattern: no mm bar
    []
    >>> bars = draw_parallax_field(ax, xy, [0.2, 0.0, -0.1, 0.05], style="bars")
    >>> round(bars.scale, 1)  # largest |p| drawn as a quarter of the extent
    250.0
    """
    names = [str(i) for i in range(len(np.atleast_2d(np.asarray(xy, dtype=float))))]
    _, xy = _as_xy(names, xy)
    p = np.asarray(p, dtype=float).reshape(-1)
    if p.shape != (xy.shape[0],):
        raise ValueError(f"need one y-parallax per point: {xy.shape[0]} points, {p.size} values.")
    if not np.isfinite(p).all():
        raise ValueError("y-parallaxes must be finite numbers (mm); got NaN or inf. "
                         "Leave such points out of xy and p.")
    if style not in ("arrows", "bars"):
        raise ValueError(f"style must be 'arrows' or 'bars'; got {style!r}.")
    extent = float(np.ptp(xy, axis=0).max()) or 1.0
    pmax = float(np.abs(p).max())
    if scale is None:
        scale = 0.25 * extent / pmax if pmax > 0 else 1000.0
    positive(scale, "scale")
    scale = float(scale)
    if ref is None:
        ref = nice_length(0.2 * extent / scale)
    positive(ref, "ref", "length in mm")
    if vmax is None:
        vmax = pmax if pmax > 0 else ref
    positive(vmax, "vmax", "length in mm")
    norm = mcolors.Normalize(-vmax, vmax)
    if style == "arrows":
        art = ax.quiver(xy[:, 0], xy[:, 1], np.zeros_like(p), p, p, cmap=cmap, norm=norm,
                        angles="xy", scale_units="xy", scale=1.0 / scale,
                        width=width or 0.012, zorder=4)
    else:
        art = LineCollection([], cmap=cmap, norm=norm, linewidths=width or 6.0,
                             capstyle="butt", zorder=4)
        ax.add_collection(art)
    field_ = ParallaxField(ax=ax, xy=xy, p=p, scale=scale, style=style, artist=art, norm=norm)
    if style == "bars":
        art.set_segments(field_._segments(p))
        art.set_array(p)
    if values:
        field_.values = [ax.annotate(format_value(v), (x, y), xytext=(4, -11),
                                     textcoords="offset points", fontsize=fontsize,
                                     color="0.25", zorder=5)
                         for (x, y), v in zip(xy, p, strict=True)]
    if scalebar_xy is None:
        scalebar_xy = (xy[:, 0].max() + 0.15 * extent, xy[:, 1].min())
    sx, sy = scalebar_xy
    if scalebar:
        bar = ax.plot([sx, sx], [sy, sy + scale * ref], color="k", lw=3,
                      solid_capstyle="butt", zorder=4)[0]
        lab = ax.annotate(f"{ref:g} {field_.unit}", (sx, sy + scale * ref / 2), xytext=(5, 0),
                          textcoords="offset points", va="center", fontsize=fontsize)
        field_.scalebar = [bar, lab]
    reach = scale * max(pmax, ref)
    ax.update_datalim(np.vstack([xy + [0, reach], xy - [0, reach], [[sx + 0.05 * extent, sy]]]))
    ax.autoscale_view()
    return field_


#: Element sizes used by :func:`draw_element_patterns`: each gives a y-parallax
#: of about 0.1 mm in a model with b = d = 100 mm, h = 150 mm.
ELEMENT_SIZES = {"dby": 0.1, "dbz": 0.1, "dkappa": 1e-3, "dphi": 1e-3, "domega": 1e-3}

_ELEMENT_TITLES = {
    "dby": r"$db_y$", "dbz": r"$db_z$", "dkappa": r"$d\kappa$",
    "dphi": r"$d\varphi$", "domega": r"$d\omega$",
}


def draw_element_patterns(axes, b, d, h, *, sizes=None, names="15", scale=None):
    """One panel per element: the y-parallax that element alone causes (Hallert 1-5).

    Each panel draws column ``j`` of :func:`numphot.parallax.design_matrix`
    times ``sizes[element]`` over the points, with the same arrow scale in
    every panel so the panels can be compared.  Points the element does not
    affect are ringed in red.

    Parameters
    ----------
    axes : sequence of 5 Axes
        In the order dby, dbz, dkappa, dphi, domega.
    b, d, h : float
        Base, half model width, projection distance in mm (> 0).
    sizes : dict, optional
        Element values (mm for dby, dbz; radians for the angles); default
        :data:`ELEMENT_SIZES` (0.1 mm, 1 mrad).
    names : str or sequence of str
        Layout (see :func:`hallert_layout`), default the 15 points.
    scale : float, optional
        Common arrow scale (default: largest parallax = a quarter of ``2 d``).

    Returns
    -------
    list of ParallaxField

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> axes = Figure().subplots(1, 5)
    >>> fields = draw_element_patterns(axes, b=100, d=100, h=150)
    >>> [round(float(abs(f.p).max()), 3) for f in fields]
    [0.1, 0.067, 0.1, 0.067, 0.217]
    """
    _ELEMENTS = parallax.ELEMENTS
    axes = list(np.ravel(axes))
    if len(axes) != 5:
        raise ValueError(f"need 5 axes, one per element {list(_ELEMENTS)}; got {len(axes)}.")
    names = hallert_layout(names)
    sizes = {**ELEMENT_SIZES, **(sizes or {})}
    unknown = set(sizes) - set(_ELEMENTS)
    if unknown:
        raise ValueError(f"unknown element(s) {sorted(unknown)}; use {list(_ELEMENTS)}.")
    A = np.asarray(design_matrix(list(names), b, d, h), dtype=float)
    xy = np.asarray(point_xy(list(names), b, d), dtype=float)
    P = A * np.array([sizes[e] for e in _ELEMENTS])
    pmax = float(np.abs(P).max()) or 1.0
    if scale is None:
        scale = 0.25 * 2 * d / pmax
    ref = nice_length(pmax / 2)
    fields = []
    for j, (ax, elem) in enumerate(zip(axes, _ELEMENTS, strict=False)):
        zero = np.isclose(A[:, j], 0.0, atol=1e-12 * max(1.0, float(np.abs(A[:, j]).max())))
        draw_points(ax, names, xy, outline=(b, d), highlight=zero, fontsize=7, size=12)
        fields.append(draw_parallax_field(ax, xy, P[:, j], scale=scale, ref=ref, vmax=pmax))
        unit = "mm" if elem in ("dby", "dbz") else "rad"
        ax.set_title(f"{_ELEMENT_TITLES[elem]} = {sizes[elem]:g} {unit}", fontsize=10)
        ax.set_xticks([])
        ax.set_yticks([])
    lims = np.array([[*ax.dataLim.intervalx, *ax.dataLim.intervaly] for ax in axes])
    for ax in axes:  # same window in every panel, so the arrows compare
        ax.update_datalim([(lims[:, 0].min(), lims[:, 2].min()),
                           (lims[:, 1].max(), lims[:, 3].max())])
        ax.autoscale_view()
    return fields


def draw_dependent_pair(ax, b, d, h, *, names="15"):
    """Sketch a dependent pair in 3-D: both projection centres, model area, elements.

    The left photograph is fixed with its projection centre ``O'`` at
    ``(0, 0, h)``; the right one has its centre ``O''`` at ``(b, 0, h)``.
    The model plane is ``z = 0`` with the points of ``names``.  At ``O''``
    arrows show the translations ``by`` (along ``y``) and ``bz`` (along
    ``z``), and circular arrows the rotations of the right bundle
    ``kappa`` (about the vertical axis), ``phi`` (about the ``y`` axis) and
    ``omega`` (about the ``x`` axis), each in its positive sense.

    The senses are those implied by the signs of
    :func:`numphot.parallax.design_matrix` (fixed by Hallert's printed
    formulas) when the y-parallax is read as ``p = y' - y''``, the ``y`` of
    the left ray minus that of the right ray where they meet the model
    plane: ``by``, ``bz`` move ``O''`` along ``+y``, ``+z``; ``kappa`` and
    ``phi`` turn the bundle counter-clockwise seen from the positive end of
    their axes (right-hand rule); ``omega`` turns it clockwise seen from
    ``+x``.  ``tests/test_plotting.py`` checks this by intersecting turned
    rays with the plane.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
        Made with ``fig.add_subplot(projection="3d")``.
    b, d, h : float
        Base, half model width and projection distance in mm (> 0).
    names : str or sequence of str
        Layout drawn in the model plane.

    Returns
    -------
    dict
        Artists by role (``"centres"``, ``"points"``, ``"rays"``, ``"elements"``).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot(projection="3d")
    >>> art = draw_dependent_pair(ax, 100, 100, 150)
    >>> sorted(art), len(art["rays"])
    (['centres', 'elements', 'points', 'rays'], 8)
    """
    positive_lengths(b=b, d=d, h=h)
    names = hallert_layout(names)
    xy = np.asarray(point_xy(list(names), b, d), dtype=float)
    art = {"elements": []}
    # model area and points
    cx, cy = [0, b, b, 0, 0], [-d, -d, d, d, -d]
    ax.plot(cx, cy, [0] * 5, color="0.5", ls="--", lw=0.8)
    art["points"] = ax.scatter(xy[:, 0], xy[:, 1], np.zeros(len(xy)), s=12, c="0.15")
    six = hallert_layout("6")
    for n, (x, y) in zip(names, xy, strict=True):
        if n in six:
            ax.text(x, y, 0, f" {n}", fontsize=7)
    # projection centres, base, rays to the corners
    O1, O2 = np.array([0.0, 0.0, h]), np.array([b, 0.0, h])
    art["centres"] = ax.scatter(*np.array([O1, O2]).T, s=40, c=["tab:blue", "tab:orange"])
    ax.plot([0, b], [0, 0], [h, h], color="k", lw=1.5)
    ax.text(b / 2, 0, h * 1.04, "b", ha="center")
    ax.text(*O1, "  O'", color="tab:blue")
    ax.text(*O2, "  O''", color="tab:orange")
    art["rays"] = []
    for O, col in ((O1, "tab:blue"), (O2, "tab:orange")):
        for x, y in ((0, d), (b, d), (0, -d), (b, -d)):
            art["rays"].append(ax.plot([O[0], x], [O[1], y], [O[2], 0], color=col,
                                       lw=0.5, alpha=0.6)[0])
    # translations by, bz at O''
    L = 0.5 * min(b, d, h)
    for vec, lab in (((0, L, 0), "by"), ((0, 0, L), "bz")):
        art["elements"].append(ax.quiver(*O2, *vec, color="tab:red", lw=1.5,
                                         arrow_length_ratio=0.2))
        ax.text(*(O2 + np.array(vec) * 1.12), lab, color="tab:red")
    # rotations: arcs of 270 degrees about the three axes through O''
    t = np.linspace(0.0, 1.5 * np.pi, 40)
    r = 0.22 * min(b, d, h)
    c, s_ = np.cos(t) * r, np.sin(t) * r
    arcs = {  # (centre offset from O'', arc coordinates, label)
        "kappa": ((0, 0, 1.5 * L), (c, s_, 0 * t), "κ"),     # about z: x -> y
        "phi": ((0, -1.3 * L, 0), (s_, 0 * t, c), "φ"),      # about y: z -> x
        "omega": ((1.0 * L, 0, 0), (0 * t, s_, c), "ω"),     # about x: z -> y (see above)
    }
    for off, (ux, uy, uz), lab in arcs.values():
        centre = O2 + np.array(off, dtype=float)
        line = ax.plot(centre[0] + ux, centre[1] + uy, centre[2] + uz,
                       color="tab:green", lw=1.5)[0]
        art["elements"].append(line)
        tip = centre + np.array([ux[-1], uy[-1], uz[-1]])
        step = np.array([ux[-1] - ux[-4], uy[-1] - uy[-4], uz[-1] - uz[-4]])
        ax.quiver(*tip, *step, color="tab:green", arrow_length_ratio=1.0, lw=1.5)
        ax.text(*(centre + 1.25 * np.array([ux[10], uy[10], uz[10]])), lab,
                color="tab:green", fontsize=12)
        axis = np.array(off, dtype=float) / np.linalg.norm(off)
        ax.plot(*np.array([O2, centre + 0.3 * L * axis]).T, color="tab:green", lw=0.6, ls=":")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.set_box_aspect((b, 2 * d, h))
    return art


def plot_layouts_overview(b=90.0, d=90.0, *, hallert=(6, 9, 15), molnar=("B", "E"), figsize=(15, 5.6)):
    """Hallert's and Molnár's point layouts side by side, on one scale (chapter 00).

    One panel per layout: Hallert's ``n``-point layouts (:func:`numphot.layouts.hallert`,
    points ``11`` … ``53``, course frame with row 1 at ``y = -d`` on top,
    model area outlined) and Molnár's (:func:`numphot.layouts.molnar`, ``1010`` …
    ``2050`` in the left image, ``y'`` up).  Every panel shows
    ``-0.3 b … 1.3 b`` by ``-1.35 d … 1.35 d`` with equal scales; a key below
    explains Molnár's two columns.

    Parameters
    ----------
    b, d : float
        Base and half model width (mm, > 0).
    hallert : sequence of int
        Hallert's layouts (6, 9, 15); 6 is von Gruber's.
    molnar : sequence of str
        Molnár's layouts (``"A"`` … ``"F2"``).
    figsize : (float, float)

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If ``b`` or ``d`` is not positive, or no layout is asked for.

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> fig = plot_layouts_overview(90, 90)
    >>> [ax.get_title() for ax in fig.axes][::4]
    ['Hallert, 6 points (von Gruber)', 'Molnár, example E (8 points)']
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from numphot import layouts
    from numphot.plots.conventions import label_course_frame

    b, d = positive_lengths(b=b, d=d)
    hallert, molnar = tuple(hallert), tuple(molnar)
    if not hallert + molnar:
        raise ValueError("give at least one layout in hallert=(6, 9, 15) or molnar=('B', 'E').")
    fig, axes = plt.subplots(1, len(hallert) + len(molnar), figsize=figsize, squeeze=False)
    axes = list(axes[0])
    for ax, n in zip(axes[:len(hallert)], hallert, strict=True):
        names, xy = layouts.hallert(n, b, d)
        draw_points(ax, names, xy, outline=(b, d))
        ax.set_title(f"Hallert, {n} points" + (" (von Gruber)" if n == 6 else ""))
        label_course_frame(ax, "y (mm)")                    # row 1 on top: y = -d there
    for ax, key in zip(axes[len(hallert):], molnar, strict=True):
        names, xy = layouts.molnar(key, b, d)
        draw_layout_molnar(ax, names, xy)
        ax.set_title(f"Molnár, example {key} ({len(names)} points)")
        ax.set_ylabel("y' (mm)")
    if molnar:
        key_handles = [Line2D([], [], color="tab:blue", marker="o", ls="",
                              label="10… left column (x' = 0) and intermediate"),
                       Line2D([], [], color="tab:orange", marker="s", ls="", label="20… right column (x' = b)")]
        fig.legend(handles=key_handles, loc="lower right", ncol=2, fontsize=8)
    for i, ax in enumerate(axes):
        ax.set_xlim(-0.3 * b, 1.3 * b)
        ax.set_ylim(-1.35 * d, 1.35 * d)
        ax.set_aspect("equal", adjustable="box")           # fixed limits and equal scales, no warnings
        ax.set_xlabel("x (mm)" if i < len(hallert) else "x' (mm)")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig
