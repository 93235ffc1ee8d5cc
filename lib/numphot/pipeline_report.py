"""What the self-checking chain found: the flagged observations, the comparison with the
simulated truth and the REPORT of programs PHOTO and MODEL (chapter 15, Molnár 1-2).

The chain itself is :mod:`numphot.pipeline`; this module only summarizes its results.
"""
from __future__ import annotations

import numpy as np

from numphot.pipeline import INTERMEDIATE, PhotoResult, StripResult
from numphot.systematic import strip_deformation_statistics

__all__ = ["flagged", "compare_with_truth", "SECTIONS", "report"]


# ----------------------------------------------------------------------------- summary
def flagged(photos, strip=None):
    """Which point or photograph was flagged at which stage.

    Returns
    -------
    dict
        ``"readings"``: set of ``(photo, name)`` with disagreeing repeated readings;
        ``"fiducials"``: set of photographs with a fiducial reading error;
        ``"relative orientation"``: set of ``(model, name)``;
        ``"connection"``: set of ``(zone, name)``; ``"final"``: set of names.

    Examples
    --------
    >>> flagged([])["fiducials"]
    set()
    """
    if not isinstance(photos, (list, tuple)) or not all(isinstance(p, PhotoResult) for p in photos):
        raise TypeError(f"photos must be a list of the PhotoResult objects returned by photo(); got {photos!r}.")
    if strip is not None and not isinstance(strip, StripResult):
        raise TypeError(f"strip must be the StripResult returned by model(); got {type(strip).__name__}.")
    out = {"readings": {(p.photo, r.name) for p in photos for r in p.readings},
           "fiducials": {p.photo for p in photos if p.fiducials.error},
           "relative orientation": set(), "connection": set(), "final": set()}
    if strip is not None:
        out["relative orientation"] = {(m.model, n) for m in strip.models for n in m.rejected}
        out["connection"] = {(c.zone, n) for c in strip.connections for n in c.rejected}
        out["final"] = set(strip.beyond)
    return out


def compare_with_truth(result, ground):
    """Differences of the final strip coordinates from the truth after a 3D similarity fit.

    A strip formed without control points knows neither its scale (``Bx``) nor the
    small rotation and shift that the errors of its first relative orientations give
    it; sequential connection also lets the azimuth drift along the strip.  These
    seven datum elements belong to the absolute orientation, which comes after MODEL.
    They are fitted here by least squares (rotation from the SVD of the centred
    cross-covariance, Umeyama 1991) onto the true coordinates, and the differences
    ``m R X + s - X_true`` are what the strip formation itself got wrong.

    Parameters
    ----------
    result : StripResult
    ground : mapping name -> (X, Y, Z)
        True coordinates (mm at photo scale).

    Returns
    -------
    names : list of str
    d : ndarray (n, 3)
        Differences after the fit (mm at photo scale).
    m : float
        Fitted scale factor (model scale -> photo scale).

    Examples
    --------
    >>> from numphot.pipeline import Camera, measurements_from_strip, model, photo
    >>> from numphot.simulate import strip
    >>> sim = strip(3, seed=2)
    >>> cam = Camera(c=sim.c)
    >>> res = model([photo(m, cam) for m in measurements_from_strip(sim, sigma_reading=0.0)], cam)
    >>> names, d, m = compare_with_truth(res, dict(zip(sim.names, sim.ground, strict=True)))
    >>> bool(np.abs(d).max() < 1e-6), round(float(m * res.Bx / sim.stations[1, 0]), 6)
    (True, 1.0)
    """
    if not isinstance(result, StripResult):
        raise ValueError("compare_with_truth() needs the StripResult returned by model() as result.")
    if not isinstance(ground, dict):
        raise TypeError(f"ground must be a mapping name -> (X, Y, Z); got {type(ground).__name__}.")
    names = [n for n in result.coordinates if n in ground]
    if len(names) < 3:
        raise ValueError(f"only {len(names)} points of the strip result are in the truth; a similarity "
                         "fit needs at least 3. Compare the same strip.")
    X = np.array([result.coordinates[n] for n in names])
    G = np.array([np.asarray(ground[n], float) for n in names])
    mx, mg = X.mean(axis=0), G.mean(axis=0)
    Xc, Gc = X - mx, G - mg
    U, s, Vt = np.linalg.svd(Gc.T @ Xc)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    R = U @ D @ Vt
    m = float(np.trace(np.diag(s) @ D) / np.sum(Xc * Xc))
    d = (m * Xc @ R.T + mg) - G
    return names, d, m


# ----------------------------------------------------------------------------- REPORT
def _mm(x):
    return f"{x:8.3f}"


SECTIONS = ("header", "photo", "orientation", "connection", "homogenization", "final", "messages")


def report(result, sections=None):
    """A plain-text REPORT of PHOTO and MODEL, in the spirit of Molnár App. II and III.

    Sections: initial data and tolerances; per photograph the fiducial figures (I.3),
    (I.4) with the strip statistics and the reading messages; per model n, r, σ0 and
    the rejected points with their ``|v̄|``; per connection the pass-point
    discrepancies before the check and the excluded points; the homogenization; the
    points beyond the final tolerances.

    Parameters
    ----------
    result : StripResult
    sections : sequence of str, optional
        Some of :data:`SECTIONS` (``"header", "photo", "orientation", "connection",
        "homogenization", "final", "messages"``); default all.

    Returns
    -------
    str

    Examples
    --------
    >>> from numphot.pipeline import Camera, measurements_from_strip, model, photo
    >>> from numphot.simulate import strip
    >>> photos = [photo(m, Camera()) for m in measurements_from_strip(strip(2, seed=4))]
    >>> report(model(photos, Camera()), sections=("header",)).splitlines()[1]
    'numphot REPORT -- PHOTO and MODEL (after Molnár 1.1, App. II and III)'
    """
    if not isinstance(result, StripResult):
        raise ValueError("report() needs the StripResult returned by model() as result.")
    if sections is not None and (isinstance(sections, str) or not isinstance(sections, (list, tuple))):
        raise TypeError(f"sections must be a sequence of section names from {SECTIONS}; got {sections!r}.")
    sections = SECTIONS if sections is None else tuple(sections)
    unknown = [x for x in sections if x not in SECTIONS]
    if unknown:
        raise ValueError(f"unknown REPORT sections {unknown}; choose from {SECTIONS}.")
    tol, t = result.tolerances, result.t
    photos = result.photos
    parts = {k: [] for k in SECTIONS}
    cur = ["header"]

    def w(line):
        parts[cur[0]].append(line)
    w("=" * 78)
    w("numphot REPORT -- PHOTO and MODEL (after Molnár 1.1, App. II and III)")
    w("=" * 78)
    w(f"principal distance c = {result.camera.c:.3f} mm   photo scale 1:{result.camera.M:.0f}   t = {t:.3f} mm")
    w("tolerances (mm, photo scale):")
    w(f"  repeated readings from their mean      +-t = {t:.3f}")
    w(f"  fiducial torsion (I.4)                   3t = {tol['torsion']:.3f}")
    w(f"  |v_bar| in relative orientation (2.13)    d = {tol['delta']:.3f}")
    w(f"  pass points dX, dY (2.18)             mu_XY = {tol['mu_xy']:.3f}   intermediate {INTERMEDIATE * tol['mu_xy']:.3f}")
    w(f"  pass points dZ (2.19), p = {tol['p']:.1f}     mu_Z = {tol['mu_z']:.3f}   intermediate {INTERMEDIATE * tol['mu_z']:.3f}")
    w("")
    cur[0] = "photo"
    w("PHOTO -- fiducial transformations")
    w("  photo  torsion X  torsion Y   affine   sigma0 fid.  transformation")
    for p in photos:
        f = p.fiducials
        flag = "   <-- FIDUCIAL READING ERROR" if f.error else ""
        w(f"  {p.photo:5d} {_mm(f.torsion_x)}   {_mm(f.torsion_y)} {_mm(f.affine_deformation)}  {_mm(f.sigma0)}     {f.used}{flag}")
    if len(photos) >= 2:
        w("  strip statistics        systematic  standard  maximal random (photo)")
        for label, key in (("torsion in X", "torsion_x"), ("torsion in Y", "torsion_y"), ("affine", "affine_deformation")):
            s = strip_deformation_statistics([getattr(p.fiducials, key) for p in photos], [p.photo for p in photos])
            w(f"  {label:22s} {_mm(s['systematic'])}  {_mm(s['standard'])}  {_mm(s['maximal_random'])} ({s['photo']})")
    for p in photos:
        for r in p.readings:
            w(f"  photo {p.photo} point {r.name}: out of {len(r.readings)} readings "
              + ("the point is dropped:" if r.dropped else f"{int(r.rejected.sum())} rejected:"))
            for xy, bad in zip(r.readings, r.rejected, strict=True):
                w(f"      {xy[0]:10.3f} {xy[1]:10.3f}" + ("  <--" if bad or r.dropped else ""))
    w("")
    cur[0] = "orientation"
    w("MODEL -- relative orientations (sigma0 and |v_bar| in micrometres)")
    w("  model photos   n   r  sigma0   omega     phi       kappa     tan_tau   tan_nu   rejected (|v_bar|)")
    for m in result.models:
        o = m.orientation
        rej = ", ".join(f"{n} ({1000 * vb:.0f})" for n, (vb, _) in m.rejected.items()) or "-"
        w(f"  {m.model:5d} {m.photos[0]:2d}-{m.photos[1]:<2d} {m.n:4d} {m.r:3d} {1000 * m.sigma0:6.1f}  "
          f"{o.omega:8.5f}  {o.phi:8.5f}  {o.kappa:8.5f}  {o.tan_tau:8.5f}  {o.tan_nu:8.5f}  {rej}")
        if m.readmitted:
            w(f"        re-admitted after the search: {', '.join(m.readmitted)}")
    w("")
    cur[0] = "connection"
    w(f"MODEL -- model connection (1.23); discrepancies next minus previous in model units, mm "
      f"(Bx = {result.Bx:.1f} mm, i.e. {result.Bx / tol['p']:.3f} x photo scale)")
    for c in result.connections:
        b = c.before
        w(f"  photos {c.photos[0]}-{c.photos[2]}   scale m = {c.final.m:.6f}   pass points {len(c.pass_names)}"
          f"   RMS X, Y, Z (um): {' '.join(f'{1000 * v:.0f}' for v in c.final.rms)}")
        w("      point       dX       dY       dZ    (first connection, all pass points)")
        for nm, d in zip(b.pass_names, b.discrepancies, strict=True):
            mark = "  <-- error in transfer, excluded" if nm in c.rejected else ""
            w(f"      {nm:>6s} {_mm(d[0])} {_mm(d[1])} {_mm(d[2])}{mark}")
        for nm, d in c.rejected.items():
            w(f"      {nm} against the connection without it: dX = {d[0]:.3f}, dY = {d[1]:.3f}, dZ = {d[2]:.3f}")
    w("")
    cur[0] = "homogenization"
    h = result.homogenization
    if h is None:
        w("no strip homogenization performed")
    else:
        w(f"STRIP HOMOGENIZATION ({h.method}), first and last model kept; sigma0 = {h.adjustment.sigma0:.2f} "
          "(in units of t)")
        w(f"  RMS dY, dZ before: {1000 * h.rms_before[0]:.0f}, {1000 * h.rms_before[1]:.0f} um   "
          f"after: {1000 * np.sqrt(np.mean(np.vstack(result.final_formation.discrepancies)[:, 1] ** 2)):.0f}, "
          f"{1000 * np.sqrt(np.mean(np.vstack(result.final_formation.discrepancies)[:, 2] ** 2)):.0f} um")
        w("  corrections: " + ", ".join(f"{k} = {v:.2e}" for k, v in h.unknowns.items()))
    w("")
    cur[0] = "final"
    w("FINAL TOLERANCES")
    if result.beyond:
        for nm, d in result.beyond.items():
            w(f"  {nm}: dX = {d[0]:.3f}, dY = {d[1]:.3f}, dZ = {d[2]:.3f} mm  -- rejected")
    else:
        w("  all pass-point discrepancies within mu_XY and mu_Z")
    w(f"  {len(result.coordinates)} points in the output of strip coordinates")
    w("")
    cur[0] = "messages"
    w("MESSAGES")
    msgs = [m for p in photos for m in p.messages] + list(result.messages)
    w("\n".join("  " + m for m in msgs) if msgs else "  none")
    return "\n".join(line for k in sections for line in parts[k]).rstrip("\n")
