"""Axes in the course frame of Hallert's chapters (row 1 at y = -d; :mod:`numphot.conventions`).

Presentation only: relabels axes that the drawing functions of
:mod:`numphot.plots.drawing` made with row 1 on top.
"""
from __future__ import annotations

__all__ = ["label_course_frame"]


def label_course_frame(ax, label="y (mm)"):
    """Label a figure of Hallert's points drawn with row 1 on top in the course frame.

    The point pictures of :mod:`numphot.plotting` and :mod:`numphot.parallax`
    place row 1 at the top (``y = +d`` of :func:`numphot.parallax.point_xy`).
    In the course frame row 1 is at ``y = -d``, so a 2-D map keeps its picture
    and only its y ticks change sign: ``y`` grows *downwards* on the page, as
    in Hallert's figures with row 1 on top.  A 3-D sketch
    (:func:`numphot.plotting.draw_dependent_pair`) is also mirrored (its y axis
    inverted), so that turns and shifts drawn in it are seen with the senses
    they have in the course frame.

    Parameters
    ----------
    ax : matplotlib Axes or Axes3D
    label : str
        New label of the y axis.

    Returns
    -------
    ax

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> _ = ax.plot([0, 100], [100, -100])
    >>> ax = label_course_frame(ax)
    >>> ax.yaxis.get_major_formatter()(100.0, 0), ax.get_ylabel()
    ('−100', 'y (mm, down)')
    """
    from matplotlib.ticker import FuncFormatter

    def _fmt(v, _pos):
        v = -v + 0.0
        return f"{v:g}".replace("-", "\u2212")

    if getattr(ax, "name", "") == "3d":
        ax.invert_yaxis()
        ax.yaxis.set_major_formatter(FuncFormatter(_fmt))
        ax.set_ylabel(label)
    else:
        ax.yaxis.set_major_formatter(FuncFormatter(_fmt))
        ax.set_ylabel(label.replace("(mm)", "(mm, down)") if "(mm)" in label else label)
    return ax
