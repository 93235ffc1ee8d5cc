"""Molnár's sequential relative orientation of a strip (1.2.2.5, App. V).

Photograph 1 defines the strip system. Model by model, the left photograph is turned
by its strip angles (1.2), the relative orientation
(:func:`numphot.orientation.relative_orientation`) then gives the angles of the next
photograph in the strip system, the model coordinates (1.22) come out parallel to the
strip, and :func:`numphot.strip.form_strip` connects the models (1.23).

Contents
--------
- :func:`photo_coordinates` -- the image coordinates of a simulated strip, per photograph.
- :func:`orient_strip` -- orientations, models and connection; optional injected
  orientation errors and per-model re-reading (App. V).
- :func:`reorient_strip` -- the same with the ``Δω, Δκ`` of a homogenization
  (:mod:`numphot.homogenization`) taken out.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from numphot.homogenization import Homogenization
from numphot.orientation import relative_orientation
from numphot.rotation import project, rotation_matrix
from numphot.stereogram import default_Bx, model_coordinates, normal_stereogram
from numphot.strip import StripFormation, form_strip

__all__ = [
    "OrientedStrip",
    "orient_strip",
    "reorient_strip",
    "photo_coordinates",
]


# ------------------------------------------------- sequential orientation of a strip
def photo_coordinates(strip_sim):
    """Image coordinates of a simulated strip as a list of dicts (one per photograph).

    Parameters
    ----------
    strip_sim : numphot.simulate.Strip
        Anything with ``names`` and ``images`` of shape (n_photos, N, 2) holding NaN
        where a point is not on a photograph.

    Returns
    -------
    list of dict
        ``photos[i][name] = (x, y)`` in mm for photograph ``i + 1``.

    Examples
    --------
    >>> from numphot.simulate import strip
    >>> photos = photo_coordinates(strip(3, seed=1))
    >>> len(photos), sorted(photos[0])[:3]
    (4, ['1010', '1011', '1020'])
    """
    try:
        images = np.asarray(strip_sim.images, dtype=float)
        names = list(strip_sim.names)
    except AttributeError:
        raise ValueError("photo_coordinates needs a simulated strip (strip_sim, or photos of orient_strip: a "
                         "list of mappings or such a strip) with .names and .images.") from None
    out = []
    for img in images:
        ok = np.isfinite(img).all(axis=1)
        out.append({names[i]: img[i].copy() for i in np.flatnonzero(ok)})
    return out


@dataclass(frozen=True)
class OrientedStrip:
    """A strip after Molnár's sequential relative orientations and model connection.

    Attributes
    ----------
    orientations : list of numphot.orientation_results.RelativeOrientation
        Per model, as used for the model coordinates (with any injected errors).
    angles : ndarray (n_photos, 3)
        ``omega, phi, kappa`` of each photograph in the strip system (photograph 1: zeros).
    models : list of (names, xyz)
        Model coordinates (1.22), each in its own system parallel to the strip.
    formation : StripFormation
        The connected strip (1.23).
    Bx : float
        The base used in (1.22) for every model (mm).
    """

    orientations: list
    angles: np.ndarray
    models: list
    formation: StripFormation
    Bx: float

    @property
    def rms_v(self):
        """RMS of the remainder y-parallaxes of each relative orientation (mm)."""
        return np.array([float(np.sqrt(np.mean(o.v**2))) for o in self.orientations])

    def report(self):
        """A small REPORT like Molnár's App. II/III: per zone RMS of ΔX, ΔY, ΔZ in micrometres.

        Returns a list of tuples ``(photos, rms_dx, rms_dy, rms_dz)`` with ``photos``
        like ``"1 - 3"`` (the photographs of the zone).
        """
        rows = []
        for j, r in enumerate(self.formation.rms, start=1):
            rows.append((f"{j} - {j + 2}", *(int(round(v)) for v in r * 1000)))
        return rows


def orient_strip(photos, c, *, Bx=None, errors=None, reread_sigma=None, seed=0) -> OrientedStrip:
    """Relative orientation of a strip model by model, model coordinates and connection.

    Molnár 1.2.2.5: photograph 1 defines the strip system.  For model ``j``
    (photographs ``j`` and ``j + 1``) the left photograph is first turned by its strip
    angles (1.2), so that it is parallel to the strip; the relative orientation
    (:func:`numphot.orientation.relative_orientation`) then gives the angles of
    photograph ``j + 1`` directly in the strip system, and the model coordinates
    (1.22) come out in a system parallel to the strip.  Finally :func:`form_strip`
    connects the models (1.23).

    Parameters
    ----------
    photos : list of mappings, or numphot.simulate.Strip
        Image coordinates (mm) of each photograph, ``photos[i][name] = (x, y)``.
    c : float
        Principal distance (mm).
    Bx : float, optional
        Base for (1.22); default Molnár's convention (:func:`numphot.stereogram.default_Bx`)
        applied to the first model and then used for every model.
    errors : mapping, optional
        ``model -> (domega, dkappa)`` (rad) *added* to the relative orientation of that
        model after it is solved: simulated errors of relative orientation (or, with
        the opposite sign, corrections from a homogenization).
    reread_sigma : (float, float), optional
        Standard errors (mm) of independent x, y errors added separately for every
        model: a point is read anew in each model (stereocomparator) instead of once
        per photograph (monocomparator, program PHOTO).  Appendix V does *not* hold then.
    seed : int
        Seed for ``reread_sigma``.

    Returns
    -------
    OrientedStrip

    Raises
    ------
    ValueError
        Fewer than 2 photographs, a model with fewer than 5 common points, or a
        relative orientation that fails (the message names the model).

    Examples
    --------
    >>> from numphot.simulate import strip
    >>> s = strip(3, seed=1)
    >>> o = orient_strip(s, s.c)
    >>> float(np.abs(o.formation.rms).max()) < 1e-9, float(np.abs(o.angles - s.angles).max()) < 1e-9
    (True, True)
    """
    if not isinstance(photos, (list, tuple)):
        photos = photo_coordinates(photos)
    photos = [dict(p) for p in photos]
    if len(photos) < 2:
        raise ValueError(f"a strip needs at least 2 photographs; got {len(photos)}.")
    errors = dict(errors or {})
    for k in errors:
        if not (isinstance(k, (int, np.integer)) and 1 <= k < len(photos)):
            raise ValueError(f"errors are keyed by model number 1..{len(photos) - 1}; got {k!r}.")
    rng = np.random.default_rng(seed)
    angles = np.zeros((len(photos), 3))
    orientations, models = [], []
    for j in range(1, len(photos)):
        left_p, right_p = photos[j - 1], photos[j]
        names = [n for n in left_p if n in right_p]
        if len(names) < 5:
            raise ValueError(
                f"model {j} (photographs {j}, {j + 1}) has {len(names)} common points; relative "
                "orientation needs at least 5."
            )
        left = np.array([left_p[n] for n in names], dtype=float)
        right = np.array([right_p[n] for n in names], dtype=float)
        if reread_sigma is not None:
            sig = np.asarray(reread_sigma, dtype=float)
            left = left + rng.standard_normal(left.shape) * sig
            right = right + rng.standard_normal(right.shape) * sig
        left_t = project(rotation_matrix(*angles[j - 1]), left, c)
        try:
            res = relative_orientation(left_t, right, c, initial=angles[j - 1], names=names)
        except ValueError as exc:
            raise ValueError(f"relative orientation of model {j}: {exc}") from None
        if j in errors:
            e = np.asarray(errors[j], dtype=float).ravel()
            if e.size != 2 or not np.all(np.isfinite(e)):
                raise ValueError(f"errors[{j}] must be (domega, dkappa) in radians; got {errors[j]!r}.")
            res = dataclasses.replace(res, omega=res.omega + e[0], kappa=res.kappa + e[1])
        if Bx is None:
            xy0, _ = normal_stereogram(res, left_t, right, c)
            Bx = default_Bx(left_t[:, 0] - xy0[:, 0])
        xyz = model_coordinates(res, left_t, right, c, Bx=Bx)
        angles[j] = (res.omega, res.phi, res.kappa)
        orientations.append(res)
        models.append((names, xyz))
    return OrientedStrip(orientations, angles, models, form_strip(models), float(Bx))


def reorient_strip(photos, c, homogenization: Homogenization, *, errors=None, **kwargs) -> OrientedStrip:
    """Form the strip again with the ``Δω, Δκ`` of an omega-kappa homogenization taken out.

    The relative orientation of every model ``k`` gets ``-Δω_k, -Δκ_k`` (on top of
    any simulated ``errors``), the model coordinates are recomputed and the strip is
    connected again; the new discrepancies show what the homogenization achieved.
    Other keyword arguments go to :func:`orient_strip`.

    Examples
    --------
    A kappa error of 2 mrad in model 2, found by the homogenization and taken out: the
    rms of the pass-point discrepancies (X, Y, Z, mm) drops.

    >>> from numphot.homogenization import homogenize_strip
    >>> from numphot.simulate import strip
    >>> s = strip(4, seed=1)
    >>> before = orient_strip(s, 152.0, errors={2: (2e-3, 0.0)})
    >>> after = reorient_strip(s, 152.0, homogenize_strip(before.formation), errors={2: (2e-3, 0.0)})
    >>> bool(np.all(after.formation.rms_all < before.formation.rms_all))
    True
    """
    if not isinstance(homogenization, Homogenization):
        raise TypeError("homogenization must be the Homogenization of homogenize_strip; got "
                        f"{type(homogenization).__name__}.")
    if errors is not None and not isinstance(errors, dict):
        raise TypeError(f"errors must be a mapping model -> (domega, dkappa) in radians; got {errors!r}.")
    if homogenization.method != "omega-kappa":
        raise ValueError("reorient_strip needs an 'omega-kappa' homogenization; for planes and hyperboloids "
                         "use Homogenization.corrected_heights().")
    total = {k: np.asarray(v, dtype=float) for k, v in dict(errors or {}).items()}
    for k in range(1, homogenization.strip.n_models + 1):
        c_k = homogenization.corrections(k)
        corr = -np.array([c_k["domega"], c_k["dkappa"]])
        total[k] = total.get(k, np.zeros(2)) + corr
    return orient_strip(photos, c, errors=total, **kwargs)
