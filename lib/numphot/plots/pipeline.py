"""Pictures of the self-checking processing chain of the capstone (chapter 15).

Presentation only: the numbers come from :mod:`numphot.pipeline`; every function draws
into matplotlib axes that the caller made.
"""
from __future__ import annotations

import numpy as np

from numphot.pipeline_report import flagged

__all__ = [
    "plot_strip_layout",
    "plot_discrepancies_before_after",
]


def plot_strip_layout(ax, result, *, format_half=115.0):
    """Plan of the strip with every point flagged at the stage that caught it.

    A photograph whose fiducials failed the torsion check is shaded over its
    whole format, ``centre ± format_half`` at image scale converted to model scale
    (``Bx / p``): every point measured in it is suspect.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    result : numphot.pipeline.StripResult
        From :func:`numphot.pipeline.model`.
    format_half : float
        Half the side of the photograph (mm at image scale, > 0; 23 cm format: 115).

    Returns
    -------
    dict
        The artists; ``"fiducial_bands"`` maps each photograph with a fiducial
        error to the X range ``(low, high)`` of its band (mm, model scale).
    """
    format_half = float(format_half)
    if not np.isfinite(format_half) or format_half <= 0:
        raise ValueError(f"format_half must be half the side of the photograph in mm (e.g. 115); got {format_half!r}.")
    pts = result.final_formation.points()
    names = list(pts)
    xyz = np.array([pts[n] for n in names])
    f = flagged(result.photos, result)
    art = {"points": ax.plot(xyz[:, 0], xyz[:, 1], ".", color="0.55", label="points")[0]}
    o = result.final_formation.origins
    art["centres"] = ax.plot(o[:, 0], o[:, 1], "^", color="tab:blue", label="left projection centres")[0]
    styles = {"readings": ("D", "tab:purple", "repeated readings (PHOTO)"),
              "relative orientation": ("x", "tab:red", "relative orientation (2.13)"),
              "connection": ("s", "tab:orange", "model connection"),
              "final": ("*", "k", "final tolerance")}
    # rejected points are not in the strip: place them from their image coordinates
    scale = result.Bx / result.tolerances["p"]
    base = np.diff(o[:, 0]).mean() if len(o) > 1 else result.Bx
    centres = np.vstack([o, o[-1] + [base, 0.0, 0.0]])
    all_pts = {}
    for i, ph in enumerate(result.photos):
        for n, xy in ph.coords().items():
            all_pts.setdefault(n, centres[i] + scale * np.append(xy, 0.0))
        for r in ph.readings:
            all_pts.setdefault(r.name, centres[i] + scale * np.append(r.readings.mean(axis=0), 0.0))
    all_pts.update({n: v for c in result.final_formation.connections for n, v in zip(c.names, c.xyz, strict=True)})
    for stage, (mk, col, lab) in styles.items():
        nm = sorted({(k[1] if isinstance(k, tuple) else k) for k in f[stage]})
        nm = [n for n in nm if n in all_pts]
        if nm:
            P = np.array([all_pts[n] for n in nm])
            art[stage] = ax.plot(P[:, 0], P[:, 1], mk, ms=11, mfc="none", mec=col, mew=2, label=lab)[0]
            for n, q in zip(nm, P, strict=True):
                ax.annotate(n, q[:2], xytext=(5, 5), textcoords="offset points", fontsize=8, color=col)
    art["fiducial_bands"] = {}
    half_width = format_half * scale                              # the whole format at model scale
    for k, ph in enumerate(result.photos):
        if ph.fiducials.error:
            band = (centres[k, 0] - half_width, centres[k, 0] + half_width)
            art["fiducial_bands"][ph.photo] = band
            ax.axvspan(*band, color="tab:green", alpha=0.2)
            ax.annotate(f"fiducial error\nphoto {ph.photo}", (centres[k, 0], centres[k, 1]), xytext=(0, -30),
                        textcoords="offset points", fontsize=8, color="tab:green", ha="center")
    ax.set_aspect("equal")
    ax.set_xlabel("X (mm, model scale)")
    ax.set_ylabel("Y (mm)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return art


def plot_discrepancies_before_after(axes, result):
    """ΔY and ΔZ of the accepted pass points after connection and after homogenization.

    ``axes``: two matplotlib axes.  Dashed lines mark ``±μ_XY`` and ``±μ_Z`` (model
    scale).  Returns the bar containers.
    """
    before = np.vstack(result.formation.discrepancies)
    after = np.vstack(result.final_formation.discrepancies)
    labels = [n for z in result.formation.zones for n in z]
    x = np.arange(len(labels))
    scale = result.Bx / result.tolerances["p"]
    out = {}
    for ax, comp, key in zip(axes, (1, 2), ("mu_xy", "mu_z"), strict=False):
        out[f"before{comp}"] = ax.bar(x - 0.2, 1000 * before[:, comp], 0.4, label="after connection (1.23)")
        out[f"after{comp}"] = ax.bar(x + 0.2, 1000 * after[:, comp], 0.4, label="after homogenization")
        lim = 1000 * result.tolerances[key] * scale
        for s in (-1, 1):
            ax.axhline(s * lim, ls="--", color="k", lw=0.8)
        ax.set_ylabel(f"Δ{'XYZ'[comp]} (µm)")
        ax.set_xticks(x)
        ax.set_xticklabels(labels, rotation=90, fontsize=7)
        ax.axhline(0, color="k", lw=0.5)
    axes[0].legend(fontsize=8)
    return out
