"""A self-checking processing chain in the spirit of Molnár's programs PHOTO and MODEL.

Molnár 1.1 splits the work into two programs.  PHOTO checks the comparator readings
of each photograph and turns them into corrected image coordinates; MODEL orients
the photographs pair by pair, connects the models to a strip, homogenizes the strip
and compares what is left over with tolerances.  Every stage looks for blunders in
the data that it is the *first* to be able to see (Molnár 2.2.3.2):

============================  ============================================  ===============================
stage                         what it can see                               tolerance
============================  ============================================  ===============================
PHOTO: repeated readings      a reading that disagrees with its repeats     ``±t``
PHOTO: fiducials              a fiducial reading error (torsion (I.4))      ``3t`` (our choice)
MODEL: relative orientation   y errors (vertical parallaxes), (2.13)        ``δ = 3t`` on ``|v̄|``
MODEL: model connection       x errors and transfer errors of pass points   ``2 μ_XY``, ``2 μ_Z``
MODEL: final                  what homogenization could not explain         ``μ_XY`` (2.18), ``μ_Z`` (2.19)
============================  ============================================  ===============================

An x error of a pass point does not show in the relative orientation (x does not
enter the coplanarity condition to first order) nor as an X discrepancy (App. V),
but it changes the horizontal parallax and therefore Y and Z of the point.  A
fiducial reading error of four corner fiducials bends the photograph smoothly; the
relative orientation absorbs most of it, so only PHOTO can catch it.

The functions are pure: :func:`photo` (one photograph), :func:`model` (the strip),
:func:`numphot.pipeline_report.report` (plain text).  :func:`measurements_from_strip` turns a simulated strip
(:func:`numphot.simulate.strip`) into comparator readings with repeated readings and
planted reading or fiducial blunders; :func:`compare_with_truth` checks the result
against the simulation (:func:`numphot.pipeline_report.compare_with_truth`).

Conventions: those of :mod:`numphot.stereogram` and :mod:`numphot.strip`; mm at photo
scale, radians; model ``Z`` negative below the projection centres; discrepancies are
*next model minus previous model*.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from collections.abc import Mapping

import numpy as np

from numphot._validate import count, positive, real_number, seed_arg
from numphot.blunders import error_and_trial_relative_orientation
from numphot.rotation import project, rotation_matrix
from numphot.simulate import FIDUCIALS
from numphot.orientation import relative_orientation
from numphot.stereogram import default_Bx, model_coordinates, normal_stereogram
from numphot.homogenization import homogenize_strip
from numphot.strip import connect_model, form_strip
from numphot.tolerances import mu_xy, mu_z, tolerance_relative_orientation
from numphot.systematic import (
    affine_fiducial_transformation,
    correct_image_coordinates,
    hyperbolic_fiducial_transformation,
)

__all__ = [
    "Camera",
    "Measurements",
    "ReadingCheck",
    "FiducialCheck",
    "PhotoResult",
    "ModelResult",
    "ConnectionResult",
    "StripResult",
    "measurements_from_strip",
    "PLANTED",
    "PLANTED_READINGS",
    "PLANTED_FIDUCIALS",
    "planted_strip",
    "photo",
    "model",
]

#: Intermediate tolerances (model connection before homogenization) are this multiple of
#: the final ones -- "somewhat looser" (Molnár 2.2.3.2).
INTERMEDIATE = 2.0


# ----------------------------------------------------------------------------- inputs
@dataclass(frozen=True)
class Camera:
    """Interior orientation and the data PHOTO needs besides the readings.

    Attributes
    ----------
    c : float
        Principal distance (mm).
    fiducials : ndarray (4, 2)
        Calibrated corner fiducials (mm), fiducial 1 first.
    S : float
        Side length of the photograph (mm) for the deformation figures (I.3), (I.4).
    M : float
        Photo-scale denominator for (2.18).
    distortion : mapping, optional
        Radial-distortion coefficients (I.5), e.g. ``{"c3": -2e-9}``.
    refraction : mapping, optional
        ``{"H": km, "h": km}`` for (I.6); ``c`` is added.
    """

    c: float = 152.0
    fiducials: np.ndarray = field(default_factory=lambda: FIDUCIALS.copy())
    S: float = 230.0
    M: float = 10000.0
    distortion: Mapping | None = None
    refraction: Mapping | None = None


@dataclass(frozen=True)
class Measurements:
    """Monocomparator readings of one photograph.

    Attributes
    ----------
    photo : int
        Photograph number.
    names : tuple of str
        Point numbers.
    readings : ndarray (n, k, 2)
        ``k >= 1`` repeated readings x, y (mm) of every point.
    fiducials : ndarray (4, 2)
        Readings of the corner fiducials (mm), in the order of ``Camera.fiducials``.
    """

    photo: int
    names: tuple
    readings: np.ndarray
    fiducials: np.ndarray


def measurements_from_strip(sim, *, repeats=2, sigma_reading=0.002, reading_blunders=None,
                            fiducial_blunders=None, seed=0):
    """Comparator readings of a simulated strip: repeated readings and planted blunders.

    Every measured image coordinate of ``sim`` (:func:`numphot.simulate.strip`, which
    already holds the measuring errors, point-transfer errors and point blunders) is
    read ``repeats`` times with independent normal pointing errors ``sigma_reading``.

    Parameters
    ----------
    sim : numphot.simulate.Strip
    repeats : int
        Readings per point (>= 1).
    sigma_reading : float
        Standard deviation of a single pointing (mm).
    reading_blunders : mapping, optional
        ``(photo, name, reading) -> (dx, dy)`` (mm) added to one reading (0-based index).
    fiducial_blunders : mapping, optional
        ``(photo, fiducial) -> (dx, dy)`` (mm), fiducial numbered 1-4.
    seed : int

    Returns
    -------
    list of Measurements
        One per photograph.

    Examples
    --------
    >>> from numphot.simulate import strip
    >>> ms = measurements_from_strip(strip(2, seed=1), fiducial_blunders={(2, 3): (0.05, 0.0)})
    >>> len(ms), ms[0].readings.shape, ms[0].names[:2]
    (3, (15, 2, 2), ('1010', '1020'))
    """
    lacking = [a for a in ("photos", "images", "names", "fiducials") if not hasattr(sim, a)]
    if lacking:
        raise TypeError(f"sim must be a simulated strip (numphot.simulate.strip); got {type(sim).__name__}.")
    for arg, value in (("reading_blunders", reading_blunders), ("fiducial_blunders", fiducial_blunders)):
        if value is not None and not isinstance(value, Mapping):
            raise TypeError(f"{arg} must be a mapping (e.g. {{(2, 3): (0.05, 0.0)}}) or None; got {value!r}.")
    repeats = count(repeats, "repeats", -10 ** 9, 1000)
    if repeats < 1:
        raise ValueError(f"repeats must be at least 1 reading per point; got {repeats}.")
    sigma_reading = real_number(sigma_reading, "sigma_reading", "number >= 0 mm", lo=0.0, hi=1e6)
    rng = np.random.default_rng(seed_arg(seed))
    out = []
    for i, ph in enumerate(sim.photos):
        ok = np.isfinite(sim.images[i]).all(axis=1)
        names = tuple(sim.names[j] for j in np.flatnonzero(ok))
        xy = sim.images[i][ok]
        readings = xy[:, None, :] + rng.standard_normal((len(names), repeats, 2)) * sigma_reading
        out.append(Measurements(ph, names, readings, np.array(sim.fiducials[i], dtype=float)))
    by_photo = {m.photo: m for m in out}
    for (ph, nm, k), d in dict(reading_blunders or {}).items():
        if ph not in by_photo or str(nm) not in by_photo[ph].names:
            raise ValueError(f"reading blunder on unknown photograph/point ({ph!r}, {nm!r}).")
        if not 0 <= int(k) < repeats:
            raise ValueError(f"reading index {k!r} out of range 0..{repeats - 1}.")
        by_photo[ph].readings[by_photo[ph].names.index(str(nm)), int(k)] += np.asarray(d, float)
    for (ph, f), d in dict(fiducial_blunders or {}).items():
        if ph not in by_photo or not 1 <= int(f) <= 4:
            raise ValueError(f"fiducial blunder on unknown photograph/fiducial ({ph!r}, {f!r}); "
                             "fiducials are numbered 1-4.")
        by_photo[ph].fiducials[int(f) - 1] += np.asarray(d, float)
    return out


#: Point blunders of the capstone strip, ``(photo, point) -> (dx, dy)`` mm (chapter 15).
PLANTED = {
    (2, "1021"): (0.0, 0.08),   # y: a vertical parallax in model 1 (relative orientation)
    (3, "3040"): (0.10, 0.0),   # x on the middle photograph of pass point 3040 (connection 2-3)
    (5, "4020"): (0.20, 0.0),   # transfer of pass point 4020 onto photograph 5 (connection 3-4)
}
#: Reading blunders ``(photo, point, reading) -> (dx, dy)`` and fiducial blunders
#: ``(photo, fiducial) -> (dx, dy)`` of the capstone strip (mm).
PLANTED_READINGS = {(4, "4031", 1): (0.0, 0.03)}
PLANTED_FIDUCIALS = {(3, 2): (0.05, 0.0)}


def planted_strip(n_models=5, *, seed=1, blunders=None, reading_blunders=None, fiducial_blunders=None,
                  sigma=0.004, sigma_transfer=0.003, c3=-2e-9):
    """The capstone strip: film deformation, distortion, random errors and planted blunders.

    Every photograph gets its own seeded film deformation
    (:func:`numphot.systematic.random_film_deformation`), the lens a radial distortion
    ``c3`` (I.5); image coordinates carry normal errors ``sigma`` in x and y and, on
    the photographs a point was transferred to, ``sigma_transfer``.  The defaults of
    ``blunders``, ``reading_blunders`` and ``fiducial_blunders`` are :data:`PLANTED`,
    :data:`PLANTED_READINGS` and :data:`PLANTED_FIDUCIALS`; pass ``{}`` for none.

    Returns
    -------
    sim : numphot.simulate.Strip
        The strip with its truth.
    camera : Camera
    measurements : list of Measurements

    Examples
    --------
    >>> sim, cam, ms = planted_strip()
    >>> len(ms), sorted(sim.blunders)[0], cam.distortion
    (6, (2, '1021'), {'c3': -2e-09})
    """
    from numphot.simulate import strip
    from numphot.systematic import image_error_hook, random_film_deformation

    films = {k: random_film_deformation(100 + k) for k in range(1, n_models + 2)}
    hook = image_error_hook(film=films, distortion={"c3": c3})
    sim = strip(n_models, seed=seed, sigma_x=sigma, sigma_y=sigma, sigma_transfer=sigma_transfer,
                image_error=hook, blunders=PLANTED if blunders is None else blunders)
    camera = Camera(c=sim.c, distortion={"c3": c3})
    ms = measurements_from_strip(
        sim, seed=seed,
        reading_blunders=PLANTED_READINGS if reading_blunders is None else reading_blunders,
        fiducial_blunders=PLANTED_FIDUCIALS if fiducial_blunders is None else fiducial_blunders)
    return sim, camera, ms


# ----------------------------------------------------------------------------- PHOTO
@dataclass(frozen=True)
class ReadingCheck:
    """A point whose repeated readings disagree by more than ``±t`` (Molnár 2.2.3.2 b).

    ``readings`` (k, 2) mm; ``rejected`` (k,) marks readings taken out; ``dropped`` is
    True when the point could not be saved (two readings that disagree: which one is
    wrong cannot be told).
    """

    name: str
    readings: np.ndarray
    rejected: np.ndarray
    dropped: bool


@dataclass(frozen=True)
class FiducialCheck:
    """Fiducial transformation of one photograph and its check (Molnár App. I.1).

    Attributes
    ----------
    hyperbolic : numphot.systematic.HyperbolicTransformation
        (I.1) through the four corner fiducials (no redundancy).
    affine : numphot.systematic.AffineTransformation
        The redundant affine fit (r = 1 per coordinate): its residuals are the part of
        the fiducial readings that no affine film deformation explains.
    torsion_x, torsion_y, affine_deformation : float
        (I.4) and (I.3), mm.
    sigma0 : float
        Fiducial reading accuracy from the affine fit (mm).
    error : bool
        ``max(|torsion_x|, |torsion_y|) > 3t``: a fiducial reading error.
    used : str
        ``"hyperbolic"`` or, after an error, ``"affine"`` (the error is then spread
        over the photograph instead of being followed exactly; checking mode).
    """

    hyperbolic: object
    affine: object
    torsion_x: float
    torsion_y: float
    affine_deformation: float
    sigma0: float
    error: bool
    used: str


@dataclass(frozen=True)
class PhotoResult:
    """Output of :func:`photo`: corrected image coordinates and the checks made."""

    photo: int
    names: tuple
    xy: np.ndarray
    readings: tuple
    fiducials: FiducialCheck
    messages: tuple
    t: float

    def coords(self):
        """Corrected image coordinates as a dict name -> (x, y) (mm)."""
        return {n: self.xy[i] for i, n in enumerate(self.names)}

    @property
    def dropped(self):
        """Points left out because their repeated readings disagree."""
        return tuple(r.name for r in self.readings if r.dropped)


def _check_readings(name, r, t):
    """Molnár 2.2.3.2 b: deviations of repeated readings from their mean within ``±t``."""
    k = len(r)
    keep = np.ones(k, dtype=bool)
    while True:
        dev = np.abs(r[keep] - r[keep].mean(axis=0)).max(axis=1)
        if dev.max() <= t:
            return keep, False
        if keep.sum() <= 2:
            return keep, True
        # take out the reading that lies farthest from the mean of the others
        idx = np.flatnonzero(keep)
        others = np.array([np.delete(r[idx], i, axis=0).mean(axis=0) for i in range(len(idx))])
        worst = idx[int(np.argmax(np.abs(r[idx] - others).max(axis=1)))]
        keep[worst] = False


def _camera(camera):
    """``camera`` checked to be a :class:`Camera`."""
    if not isinstance(camera, Camera):
        raise TypeError(f"camera must be a Camera (e.g. Camera()); got {type(camera).__name__}.")
    return camera


def photo(measurements, camera, *, t=0.010):
    """Program PHOTO for one photograph: formal checks, repeated readings, fiducials, corrections.

    1. Formal checks: shapes, unique names, finite numbers.
    2. Repeated readings: every reading must lie within ``±t`` of the mean of its
       point (Molnár 2.2.3.2 b).  With three or more readings the reading farthest
       from the others is taken out until the rest agree; two readings that disagree
       cannot say which one is wrong, so the point is dropped.
    3. Fiducials: the hyperbolic transformation (I.1) through the four corners gives
       the torsion figures (I.4); a torsion beyond ``3t`` is taken as a fiducial reading
       error.  Molnár asks only for "suitable tolerances"; ``3t`` is our choice, consistent
       with App. II, where photo 28 is reported for a torsion in X of 0.046 mm at
       ``t = 0.015`` (3t = 0.045 mm).  The redundant affine fit (r = 1 per coordinate)
       gives the fiducial reading accuracy; four corners cannot tell *which* fiducial is
       wrong (a blunder at any corner leaves the same non-affine pattern), so the
       photograph is flagged.  After an error the affine fit is used (checking mode).
    4. Corrections of App. I in PHOTO's order: film deformation, radial distortion
       (I.5), refraction (I.6) (:func:`numphot.systematic.correct_image_coordinates`).

    Parameters
    ----------
    measurements : Measurements
    camera : Camera
    t : float
        Standard accuracy of measuring y-parallaxes (mm), 0.010-0.015 in practice.

    Returns
    -------
    PhotoResult

    Raises
    ------
    ValueError
        Wrong shapes, duplicate point names, NaN/inf readings or fiducials, ``t <= 0``,
        or no point left.

    Examples
    --------
    >>> from numphot.simulate import strip
    >>> m = measurements_from_strip(strip(1, seed=1), fiducial_blunders={(2, 3): (0.05, 0.0)})
    >>> p1, p2 = photo(m[0], Camera()), photo(m[1], Camera())
    >>> p1.fiducials.error, p2.fiducials.error, round(abs(p2.fiducials.torsion_x), 3)
    (False, True, 0.055)
    """
    t = positive(t, "the tolerance t (mm)")
    if not isinstance(measurements, Measurements):
        raise ValueError(f"photo() needs a Measurements object as measurements; got {type(measurements).__name__}.")
    _camera(camera)
    ph = measurements.photo
    names = tuple(str(n) for n in measurements.names)
    R = np.asarray(measurements.readings, dtype=float)
    if R.ndim == 2 and R.shape[-1] == 2:
        R = R[:, None, :]
    if R.ndim != 3 or R.shape[2] != 2 or R.shape[0] != len(names) or R.shape[1] < 1:
        raise ValueError(f"photo {ph}: readings must have shape (n points, k readings, 2) with "
                         f"n = {len(names)} names; got {R.shape}.")
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"photo {ph}: point numbers {dup} occur more than once; give each point once "
                         "with all its readings.")
    bad = ~np.isfinite(R)
    if bad.any():
        i, k, j = np.argwhere(bad)[0]
        raise ValueError(f"photo {ph}: point {names[i]!r} reading {k + 1} has NaN/inf in {'xy'[j]}. "
                         "Measure it again or delete that reading.")
    F = np.asarray(measurements.fiducials, dtype=float)
    cal = np.asarray(camera.fiducials, dtype=float)
    if F.shape != (4, 2) or cal.shape != (4, 2):
        raise ValueError(f"photo {ph}: PHOTO works with the 4 corner fiducials, shape (4, 2); got "
                         f"measured {F.shape}, calibrated {cal.shape}.")
    if not np.isfinite(F).all():
        raise ValueError(f"photo {ph}: a fiducial reading is NaN/inf; read all four fiducials again.")
    if not R.shape[0]:
        raise ValueError(f"photo {ph}: no points measured.")
    messages = []
    # --- repeated readings
    checks, mean = [], np.empty((len(names), 2))
    keep_pt = np.ones(len(names), dtype=bool)
    for i, nm in enumerate(names):
        keep, dropped = _check_readings(nm, R[i], t)
        if dropped or not keep.all():
            checks.append(ReadingCheck(nm, R[i].copy(), ~keep, dropped))
            n_bad = int((~keep).sum()) if not dropped else 1
            messages.append(f"photo {ph} point {nm}: out of {len(keep)} readings at least {n_bad} erroneous"
                            + (" -- point dropped, measure it again" if dropped else " -- reading(s) rejected"))
        keep_pt[i] = not dropped
        mean[i] = R[i][keep].mean(axis=0)
    if not keep_pt.any():
        raise ValueError(f"photo {ph}: no point has consistent repeated readings; measure the photograph again.")
    # --- fiducials
    T = hyperbolic_fiducial_transformation(F, cal)
    Aff = affine_fiducial_transformation(F, cal)
    st = T.statistics(S=camera.S)
    error = max(abs(st["torsion_x"]), abs(st["torsion_y"])) > 3 * t
    used = "affine" if error else "hyperbolic"
    if error:
        which = "X" if abs(st["torsion_x"]) >= abs(st["torsion_y"]) else "Y"
        messages.append(f"*** FIDUCIAL READING ERROR, photo {ph}: torsion in {which} = "
                        f"{st['torsion_' + which.lower()]:.3f} mm > 3t = {3 * t:.3f} mm; read the fiducials "
                        "again (continuing with the affine transformation) ***")
    fid = FiducialCheck(T, Aff, st["torsion_x"], st["torsion_y"], st["affine_deformation"], Aff.sigma0, bool(error), used)
    refr = None if camera.refraction is None else {"c": camera.c, **dict(camera.refraction)}
    xy = correct_image_coordinates(mean[keep_pt], film=Aff if error else T,
                                   distortion=camera.distortion, refraction=refr)
    kept = tuple(n for n, k in zip(names, keep_pt, strict=True) if k)
    return PhotoResult(ph, kept, xy, tuple(checks), fid, tuple(messages), t)


# ----------------------------------------------------------------------------- MODEL
@dataclass(frozen=True)
class ModelResult:
    """Relative orientation of one model with its blunder search (Molnár 1.2.2, 2.2.2).

    ``rejected`` maps each finally excluded point to ``(v̄ when it was taken out,
    test value against the last orientation)``, both in mm; ``readmitted`` lists points
    taken out during the search but accepted by the closing orientation.
    ``sigma0`` is ``sqrt(v^T v / r)`` of the closing orientation (mm).
    """

    model: int
    photos: tuple
    names: tuple
    orientation: object
    n: int
    r: int
    sigma0: float
    rejected: dict
    readmitted: tuple
    message: str


@dataclass(frozen=True)
class ConnectionResult:
    """One model connection with its pass-point check (Molnár 1.23, 2.2.3.2).

    ``rejected`` maps each excluded pass point to its ``(ΔX, ΔY, ΔZ)`` (mm) against
    the connection without it; ``before`` is the first connection with every pass
    point (``Connection`` of :mod:`numphot.strip`), ``final`` the one with the
    accepted points.
    """

    zone: int
    photos: tuple
    pass_names: tuple
    rejected: dict
    before: object
    final: object


@dataclass(frozen=True)
class StripResult:
    """Output of :func:`model`: everything needed for the REPORT and the checks."""

    photos: tuple
    models: tuple
    connections: tuple
    formation: object
    homogenization: object
    final_formation: object
    coordinates: dict
    beyond: dict
    tolerances: dict
    camera: Camera
    t: float
    Bx: float
    messages: tuple


def _orient(photos, c, accepted, corrections=None, Bx=None):
    """Sequential orientation with fixed point sets (1.2.2.5); returns results, models, Bx.

    ``corrections`` maps a model to the errors ``(Δω, Δκ)`` found by an omega-kappa
    homogenization; they are subtracted right after that model is oriented, so the
    following models start from the corrected angles (as :func:`numphot.strip_orientation.reorient_strip`).
    """
    angles = np.zeros(3)
    results, models = [], []
    for j in range(1, len(photos)):
        names = accepted[j - 1]
        L, Rt = photos[j - 1].coords(), photos[j].coords()
        left = project(rotation_matrix(*angles), np.array([L[n] for n in names]), c)
        right = np.array([Rt[n] for n in names])
        res = relative_orientation(left, right, c, initial=angles, names=names)
        if corrections and j in corrections:
            dw, dk = corrections[j]
            res = dataclasses.replace(res, omega=res.omega - dw, kappa=res.kappa - dk)
        if Bx is None:
            xy0, _ = normal_stereogram(res, left, right, c)
            Bx = default_Bx(left[:, 0] - xy0[:, 0])
        models.append((list(names), model_coordinates(res, left, right, c, Bx=Bx)))
        angles = np.array([res.omega, res.phi, res.kappa])
        results.append(res)
    return results, models, float(Bx)


def _connect_checked(strip_xyz, model_xyz, names_common, tol):
    """Model connection with error-and-trial on the pass-point discrepancies.

    Returns the first connection, the final one, the rejected points and whether the
    search ended inside the tolerances (False: too few pass points left to go on).
    """
    first = connect_model(strip_xyz, model_xyz, names_common)
    accepted = list(names_common)
    rejected = {}
    con = first
    located = True
    while True:
        ratio = np.abs(con.discrepancies) / tol
        worst = int(np.argmax(ratio.max(axis=1)))
        if ratio[worst].max() <= 1.0:
            break
        if len(accepted) <= 3:
            located = False
            break
        accepted.pop(worst)
        con = connect_model(strip_xyz, model_xyz, accepted)
    # every excluded point against the last connection; re-admit those inside the tolerance
    snames, sxyz = strip_xyz
    mnames, mxyz = model_xyz
    for nm in [n for n in names_common if n not in accepted]:
        d = con.shift + con.m * mxyz[mnames.index(nm)] - sxyz[snames.index(nm)]
        if np.all(np.abs(d) <= tol):
            accepted.append(nm)
        else:
            rejected[nm] = d
    if len(accepted) != len(con.pass_names):
        accepted = [n for n in names_common if n in accepted]
        con = connect_model(strip_xyz, model_xyz, accepted)
    return first, con, rejected, located


def model(photos, camera, *, t=0.010, Bx=None, method="omega-kappa", sigma_prior=None):
    """Program MODEL: relative orientations, model connection, homogenization, final tolerances.

    1. Relative orientation of every pair (1.21) with the "error and trial" search of
       2.2.2 on ``max|v̄|`` with ``δ = 3t`` (2.13), re-admission included
       (:func:`numphot.blunders.error_and_trial_relative_orientation`).  The left
       photograph is first turned by its strip angles, so each model is parallel to
       the strip (1.2.2.5).  Rejected points leave the model.
    2. Model connection (1.23) with a check of the pass-point discrepancies: the pass
       point whose ``|ΔX|, |ΔY|, |ΔZ|`` most exceed the intermediate tolerances
       ``2 μ_XY, 2 μ_XY, 2 μ_Z`` is excluded and the model connected again, while at
       least three pass points remain; excluded points are checked against the last
       connection and re-admitted if they fit.
    3. Strip homogenization (1.24)-(1.27) with :func:`numphot.homogenization.homogenize_strip`
       (first and last model kept); for ``"omega-kappa"`` the models are re-oriented
       with the corrections and the strip is formed again.
    4. Final tolerances ``μ_XY`` (2.18) for ΔX, ΔY and ``μ_Z = 5 c t / p`` (2.19) for ΔZ
       (``p`` = mean horizontal parallax of model 1); points beyond them are rejected
       and do not appear in :attr:`StripResult.coordinates`.

    Parameters
    ----------
    photos : sequence of PhotoResult
        Consecutive photographs of one strip (at least 2).
    camera : Camera
    t : float
        Standard accuracy of y-parallax measurement (mm).
    Bx : float, optional
        Base of the models (mm); default MODEL's convention (:func:`numphot.stereogram.default_Bx`).
    method : {"omega-kappa", "planes", "hyperboloids", None}
        Homogenization; None skips it (always for strips of fewer than 3 models).
    sigma_prior : float, optional
        Passed to :func:`numphot.homogenization.homogenize_strip`.

    Returns
    -------
    StripResult

    Raises
    ------
    ValueError
        Fewer than 2 photographs, photographs not numbered consecutively, a model with
        fewer than 6 points (no check possible), ``t <= 0``, an unknown method.

    Examples
    --------
    >>> from numphot.simulate import strip
    >>> sim = strip(3, seed=2, sigma_y=0.003, blunders={(2, "1021"): (0.0, 0.08)})
    >>> cam = Camera(c=sim.c)
    >>> res = model([photo(m, cam) for m in measurements_from_strip(sim)], cam)
    >>> list(res.models[0].rejected), [len(m.rejected) for m in res.models[1:]]
    (['1021'], [0, 0])
    """
    t = positive(t, "the tolerance t (mm)")
    if not isinstance(photos, (list, tuple)):
        raise TypeError(f"photos must be a list of the PhotoResult objects returned by photo(); got {photos!r}.")
    photos = list(photos)
    if len(photos) < 2:
        raise ValueError(f"MODEL needs at least 2 photographs; got {len(photos)}.")
    if any(not isinstance(p, PhotoResult) for p in photos):
        raise ValueError("model() needs the PhotoResult objects returned by photo().")
    numbers = [p.photo for p in photos]
    if any(b - a != 1 for a, b in zip(numbers, numbers[1:], strict=False)):
        raise ValueError(f"photographs must be consecutive numbers along the strip; got {numbers}.")
    if method not in ("omega-kappa", "planes", "hyperboloids", None):
        raise ValueError(f"unknown homogenization method {method!r}; use 'omega-kappa', 'planes', "
                         "'hyperboloids' or None.")
    c = positive(_camera(camera).c, "the principal distance c (mm)")
    delta = tolerance_relative_orientation(t)
    messages = []
    # ---- 1. relative orientations with error and trial
    angles = np.zeros(3)
    mresults, accepted, models = [], [], []
    for j in range(1, len(photos)):
        L, Rt = photos[j - 1].coords(), photos[j].coords()
        names = [n for n in photos[j - 1].names if n in Rt]
        if len(names) < 6:
            raise ValueError(f"model {j} (photos {numbers[j - 1]}-{numbers[j]}) has {len(names)} common "
                             "points; a checked relative orientation needs at least 6. Measure more points.")
        left = project(rotation_matrix(*angles), np.array([L[n] for n in names]), c)
        right = np.array([Rt[n] for n in names])
        et = error_and_trial_relative_orientation(left, right, c, delta=delta, names=names, initial=angles)
        res = et.adjustment
        keep = [n for n, a in zip(names, et.accepted, strict=True) if a]
        rejected = {names[i]: (dict(et.steps)[i], et.test_values[i]) for i in et.excluded}
        if not et.located:
            messages.append(f"model {j}: {et.message} -- check every point of photo {numbers[j]}")
        for nm, (vb, _f) in rejected.items():
            messages.append(f"model {j}: point {nm} rejected in relative orientation "
                            f"(|v̄| = {vb:.3f} mm > δ = {delta:.3f} mm)")
        adj = res.adjustment
        mresults.append(ModelResult(j, (numbers[j - 1], numbers[j]), tuple(keep), res, adj.n, adj.r,
                                    float(adj.sigma0), rejected,
                                    tuple(names[i] for i in et.readmitted), et.message))
        accepted.append(keep)
        angles = np.array([res.omega, res.phi, res.kappa])
        la, ra = left[et.accepted], right[et.accepted]
        if j == 1:  # p of (2.19) and MODEL's Bx convention from the first model
            xy0, _ = normal_stereogram(res, la, ra, c)
            p = float(np.mean(la[:, 0] - xy0[:, 0]))
            Bx = default_Bx(la[:, 0] - xy0[:, 0]) if Bx is None else positive(Bx, "Bx (mm)")
        models.append((list(keep), model_coordinates(res, la, ra, c, Bx=Bx)))
    # tolerances (2.18), (2.19) with p = mean horizontal parallax of model 1
    tol = {"readings": t, "torsion": 3 * t, "delta": delta, "mu_xy": mu_xy(t, camera.M),
           "mu_z": mu_z(t, c, p), "p": p, "intermediate": INTERMEDIATE}
    # model scale is Bx/p of photo scale: tolerances are applied in model units
    scale = Bx / p
    final_tol = np.array([tol["mu_xy"], tol["mu_xy"], tol["mu_z"]]) * scale
    # ---- 2. model connection with checks
    conns, pass_ok = [], []
    prev = (models[0][0], models[0][1])
    for j in range(1, len(models)):
        nxt = models[j]
        common = [n for n in nxt[0] if n in prev[0]]
        if len(common) < 3:
            raise ValueError(f"models {j} and {j + 1}: {len(common)} unrejected pass points; model "
                             "connection needs at least 3 to be checked. Measure more pass points.")
        first, con, rej, located = _connect_checked(prev, nxt, common, INTERMEDIATE * final_tol)
        if not located:
            messages.append(f"photos {numbers[j - 1]}-{numbers[j + 1]}: pass-point discrepancies beyond the "
                            f"intermediate tolerances but only {len(con.pass_names)} pass points left -- "
                            f"check every point on photo {numbers[j]}")
        for nm, d in rej.items():
            messages.append(f"photos {numbers[j - 1]}-{numbers[j + 1]}: {nm} error in transfer "
                            f"(dX = {d[0]:.3f}, dY = {d[1]:.3f}, dZ = {d[2]:.3f} mm), excluded")
        conns.append(ConnectionResult(j, (numbers[j - 1], numbers[j], numbers[j + 1]), tuple(con.pass_names),
                                      rej, first, con))
        pass_ok.append(list(con.pass_names))
        prev = (con.names, con.xyz)
    formation = form_strip(models, pass_names=pass_ok) if len(models) > 1 else form_strip(models)
    # ---- 3. homogenization
    hom, final = None, formation
    if method is not None and len(models) >= 3:
        hom = homogenize_strip(formation, method, sigma_Y=t, sigma_Z=t, sigma_prior=sigma_prior)
        if method == "omega-kappa":
            corr = {k: (hom.corrections(k)["domega"], hom.corrections(k)["dkappa"]) for k in range(1, len(models) + 1)}
            _, models2, _ = _orient(photos, c, accepted, corrections=corr, Bx=Bx)
            final = form_strip(models2, pass_names=pass_ok)
        else:
            final = form_strip([(list(d), np.array(list(d.values()))) for d in hom.corrected_heights()],
                               pass_names=pass_ok)
    # ---- 4. final tolerances
    beyond = {}
    for j, d in enumerate(final.discrepancies, start=1):
        for nm, row in zip(final.zones[j - 1], d, strict=True):
            if np.any(np.abs(row) > final_tol):
                beyond[nm] = row.copy()
                messages.append(f"photos {numbers[j - 1]}-{numbers[j + 1]}: {nm} beyond the final tolerance "
                                f"(dX = {row[0]:.3f}, dY = {row[1]:.3f}, dZ = {row[2]:.3f} mm)")
    rejected_all = set(beyond) | {n for m in mresults for n in m.rejected} | {n for cr in conns for n in cr.rejected}
    coords = {n: v for n, v in final.points().items() if n not in rejected_all}
    return StripResult(tuple(photos), tuple(mresults), tuple(conns), formation, hom, final, coords, beyond,
                       tol, camera, t, Bx, tuple(messages))
