"""Model connection and strip formation (Molnár 1.2.2.5, (1.23)).

After the sequential relative orientations every model of a strip has its own
coordinate system, already *parallel* to the strip system (the left photograph of
each model was turned by its strip angles before its relative orientation). Model
connection (1.23.a, 1.23.b) is ``X' = X0'' + m X''`` -- a shift and a scale, no
rotation. The shift moves the gravity centre of the pass points of the new model onto
that of the same points in the strip; the scale is the one-unknown least-squares ratio
of the Y coordinates about the gravity centres. The left-over differences at the pass
points are the *discrepancies*, which :mod:`numphot.homogenization` adjusts.

Conventions
-----------
* Coordinates in mm (model scale = photo scale in the course), angles in radians.
  Model Z is Molnár's (1.22) ``Z = -c Bx / p_x0``: negative below the projection
  centre.
* A *zone* ``j`` is the three-fold overlap of models ``j`` and ``j + 1``
  (photographs ``j, j+1, j+2``); models are numbered from 1 like the photographs
  on their left.
* **Discrepancy = next minus previous**: ``ΔX = X(model j+1, connected) - X(strip,
  from model j)`` at a pass point.

Contents
--------
- :func:`as_model` -- a model as point names and coordinates, checked.
- :func:`connect_model` (1.23.a, 1.23.b), :func:`form_strip` -- strip formation.

The orientations that produce the models: :mod:`numphot.strip_orientation`; pictures:
:mod:`numphot.plots.strip`.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from numphot._validate import finite, real_array

__all__ = [
    "Connection",
    "StripFormation",
    "as_model",
    "connect_model",
    "form_strip",
    "rms_over",
]


# ------------------------------------------------------------------ inputs
def as_model(model, name="model"):
    """Normalise model coordinates to ``(names, xyz)``.

    Parameters
    ----------
    model : mapping or (names, array) or object with ``names`` and ``X``/``coords``
        A mapping point name -> (X, Y, Z), a pair ``(names, xyz)`` with ``xyz`` of
        shape (n, 3), or an object with attributes ``names`` and one of ``xyz``,
        ``X``, ``coords`` (e.g. the result of
        :func:`numphot.stereogram.model_coordinates`).

    Returns
    -------
    names : list of str
    xyz : ndarray, shape (n, 3), mm

    Raises
    ------
    ValueError
        For duplicate names, wrong shapes or non-finite coordinates.

    Examples
    --------
    >>> names, xyz = as_model({"2010": (90.0, 80.0, -152.0)})
    >>> names, xyz.shape
    (['2010'], (1, 3))
    """
    if isinstance(model, Mapping):
        names = [str(k) for k in model.keys()]
        xyz = np.array([np.asarray(v, dtype=float) for v in model.values()], dtype=float)
    elif isinstance(model, tuple) and len(model) == 2:
        names = [str(k) for k in model[0]]
        xyz = np.asarray(model[1], dtype=float)
    elif hasattr(model, "names"):
        arr = None
        for attr in ("xyz", "X", "coords", "coordinates"):
            if hasattr(model, attr):
                arr = getattr(model, attr)
                break
        if arr is None:
            raise ValueError(f"{name}: an object with names needs an xyz/X/coords attribute.")
        names = [str(k) for k in model.names]
        xyz = np.asarray(arr, dtype=float)
    else:
        raise ValueError(
            f"{name} must be a mapping name -> (X, Y, Z) or a pair (names, xyz); got {type(model).__name__}."
        )
    if xyz.ndim != 2 or xyz.shape != (len(names), 3):
        raise ValueError(
            f"{name} needs one (X, Y, Z) row per point name: {len(names)} names but coordinates of shape {xyz.shape}."
        )
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"{name} has duplicate point names {dup}; give each point once.")
    bad = ~np.isfinite(xyz).all(axis=1)
    if bad.any():
        raise ValueError(
            f"{name}: point {names[int(np.argmax(bad))]!r} has non-finite coordinates (NaN or inf). "
            "Remove it or compute it again."
        )
    return names, xyz


def _rows(names, which):
    index = {n: i for i, n in enumerate(names)}
    return np.array([index[w] for w in which], dtype=int)


# ---------------------------------------------------------------- connection
def rms_over(discrepancies):
    """RMS per coordinate, ``sqrt(mean(Δ²))``, over the pass points of a list of zones (mm).

    ``discrepancies``: one (m_k, j) array per zone. Used for the strip before and
    after homogenization alike.

    >>> rms_over([np.array([[3.0, 0.0]]), np.array([[-4.0, 0.0]])]).round(3).tolist()
    [3.536, 0.0]
    """
    if not isinstance(discrepancies, (list, tuple)) or not discrepancies:
        raise TypeError(f"discrepancies must be a list of (m_k, j) arrays, one per zone; got {discrepancies!r}.")
    D = finite("discrepancies", np.vstack([real_array(d, "discrepancies") for d in discrepancies]))
    return np.sqrt(np.mean(D ** 2, axis=0))


@dataclass(frozen=True)
class Connection:
    """One model connected to the strip by (1.23.a), (1.23.b).

    Attributes
    ----------
    m : float
        Scale factor (1.23.b).
    shift : ndarray (3,)
        ``X0''``: strip coordinates of the origin of the model (its left projection centre).
    pass_names : tuple of str
        The pass points used.
    G_strip, G_model : ndarray (3,)
        Gravity centres of the pass points in the strip and in the model system.
    discrepancies : ndarray (n_pass, 3)
        ``ΔX, ΔY, ΔZ`` = connected model minus strip (next minus previous), mm.
    names : list of str
        All points of the model.
    xyz : ndarray (n, 3)
        All points of the model in the strip system.
    """

    m: float
    shift: np.ndarray
    pass_names: tuple
    G_strip: np.ndarray
    G_model: np.ndarray
    discrepancies: np.ndarray
    names: list
    xyz: np.ndarray

    @property
    def rms(self):
        """RMS of ``ΔX, ΔY, ΔZ`` over the pass points (mm), like the REPORT's RMS X, Y, Z."""
        return np.sqrt(np.mean(self.discrepancies**2, axis=0))

    def coords(self):
        """The connected model as a dict name -> (X, Y, Z) in the strip system."""
        return {n: self.xyz[i].copy() for i, n in enumerate(self.names)}


def connect_model(prev_strip_coords, model_coords, pass_names=None) -> Connection:
    """Connect a model to the strip by a shift and a scale, Molnár (1.23.a), (1.23.b).

    ``X' = X0'' + m X''`` (the unit matrix replaces the rotation: the model system is
    already parallel to the strip).  With the gravity centres ``G'`` (strip) and
    ``G''`` (model) of the pass points

    ``m = [(Y'' - G''_y)(Y' - G'_y)] / [(Y'' - G''_y)²]``   (1.23.b)

    and ``X0'' = G' - m G''``, so that the gravity centres coincide.  Only Y is used
    for the scale: in X there are no discrepancies to speak of (App. V), and the
    three-fold overlap is too narrow in X to carry a scale.

    Parameters
    ----------
    prev_strip_coords : mapping or (names, xyz)
        Strip coordinates (mm) of at least the pass points, as computed from the
        previous model.
    model_coords : mapping or (names, xyz)
        Model coordinates (mm, (1.22)) of the model to connect.
    pass_names : sequence of str, optional
        Pass points; default: every name present in both.

    Returns
    -------
    Connection

    Raises
    ------
    ValueError
        Fewer than 2 pass points, unknown pass-point names, or pass points that all
        have the same Y (the scale (1.23.b) is then undetermined).

    Examples
    --------
    >>> strip = {"a": (90.0, 80.0, -150.0), "b": (92.0, 0.0, -151.0), "c": (91.0, -80.0, -152.0)}
    >>> model = {n: ((np.array(v) - [90.0, 0.0, 0.0]) / 1.1) for n, v in strip.items()}
    >>> con = connect_model(strip, model)
    >>> round(con.m, 9), con.shift.round(9) + 0.0, float(np.abs(con.discrepancies).max()) < 1e-12
    (1.1, array([90.,  0.,  0.]), True)
    """
    snames, sxyz = as_model(prev_strip_coords, "strip coordinates (prev_strip_coords)")
    mnames, mxyz = as_model(model_coords, "model coordinates (model_coords)")
    if pass_names is None:
        mset = set(mnames)
        pass_names = [n for n in snames if n in mset]
    pass_names = [str(n) for n in pass_names]
    missing = [n for n in pass_names if n not in snames or n not in mnames]
    if missing:
        raise ValueError(
            f"pass points {missing} are not in both the strip and the model; the common points are "
            f"{sorted(set(snames) & set(mnames))}."
        )
    if len(pass_names) < 2:
        raise ValueError(
            f"model connection needs at least 2 pass points in the three-fold overlap; got {len(pass_names)} "
            f"({pass_names}). Transfer more points into the overlap."
        )
    P_s = sxyz[_rows(snames, pass_names)]
    P_m = mxyz[_rows(mnames, pass_names)]
    Gs, Gm = P_s.mean(axis=0), P_m.mean(axis=0)
    dy_m, dy_s = P_m[:, 1] - Gm[1], P_s[:, 1] - Gs[1]
    ss = float(dy_m @ dy_m)
    if ss <= 1e-12 * max(1.0, float(np.abs(P_m[:, 1]).max()) ** 2):
        raise ValueError(
            "the pass points all have the same Y: the scale (1.23.b) is undetermined. Use pass points "
            "spread across the strip (top, middle and bottom of the overlap)."
        )
    m = float(dy_m @ dy_s) / ss
    if not m > 0:
        raise ValueError(f"the scale factor came out as {m:.4g} (<= 0): the pass-point names do not match the same points.")
    shift = Gs - m * Gm
    connected = shift + m * mxyz
    disc = connected[_rows(mnames, pass_names)] - P_s
    return Connection(m, shift, tuple(pass_names), Gs, Gm, disc, list(mnames), connected)


# ------------------------------------------------------------------ strip
@dataclass(frozen=True)
class StripFormation:
    """A strip formed by connecting its models one after another (:func:`form_strip`).

    Attributes
    ----------
    connections : list of Connection
        One per model; the first is the identity (``m = 1``, no shift).
    """

    connections: list

    @property
    def n_models(self):
        return len(self.connections)

    @property
    def zones(self):
        """Pass-point names of each zone ``j`` = models ``j, j+1`` (list of tuples)."""
        return [c.pass_names for c in self.connections[1:]]

    @property
    def discrepancies(self):
        """List over zones of (n_pass, 3) arrays ``ΔX, ΔY, ΔZ`` (next minus previous, mm)."""
        return [c.discrepancies for c in self.connections[1:]]

    @property
    def rms(self):
        """(n_zones, 3) RMS of ``ΔX, ΔY, ΔZ`` per zone (mm)."""
        return np.array([c.rms for c in self.connections[1:]])

    @property
    def rms_all(self):
        """(3,) RMS of ``ΔX, ΔY, ΔZ`` over the pass points of all zones together (mm).

        ``sqrt(mean(Δ²))`` over every pass point of the strip, one number per
        coordinate: the figure that homogenization reduces
        (:attr:`numphot.homogenization.Homogenization.rms_before` is its
        ``ΔY, ΔZ`` part).

        Examples
        --------
        >>> from numphot.simulate import strip as simulate_strip
        >>> from numphot.strip_orientation import orient_strip
        >>> o = orient_strip(simulate_strip(3, seed=8), 152.0)
        >>> o.formation.rms_all.shape, bool(o.formation.rms_all.max() < 1e-6)
        ((3,), True)
        """
        if self.n_models < 2:
            raise ValueError("a strip of one model has no pass-point discrepancies; connect at least two models.")
        return rms_over(self.discrepancies)

    @property
    def scales(self):
        return np.array([c.m for c in self.connections])

    @property
    def origins(self):
        """(n_models, 3) strip coordinates of the model origins (left projection centres)."""
        return np.array([c.shift for c in self.connections])

    @property
    def bases(self):
        """Base of each model in strip units: X distance of consecutive origins (last: repeated)."""
        o = self.origins[:, 0]
        if len(o) == 1:
            return np.array([np.nan])
        b = np.diff(o)
        return np.append(b, b[-1])

    def model_coords(self, k):
        """Strip coordinates of model ``k`` (1-based) as a dict."""
        return self.connections[k - 1].coords()

    def points(self):
        """All points in the strip system, pass points as the mean of the models that hold them."""
        acc = {}
        for c in self.connections:
            for i, n in enumerate(c.names):
                acc.setdefault(n, []).append(c.xyz[i])
        return {n: np.mean(v, axis=0) for n, v in acc.items()}

    def pass_point_table(self, j):
        """Zone ``j`` (1-based): pass points with model-``j`` and model-``j+1`` strip coordinates.

        Returns ``names, xyz_prev, xyz_next`` (arrays (n, 3)).
        """
        if not 1 <= j < self.n_models:
            raise ValueError(f"zone {j} does not exist; the strip has zones 1 ... {self.n_models - 1}.")
        prev, nxt = self.connections[j - 1], self.connections[j]
        names = list(nxt.pass_names)
        return names, prev.xyz[_rows(prev.names, names)], nxt.xyz[_rows(nxt.names, names)]


def form_strip(models, pass_names=None) -> StripFormation:
    """Form a strip from its models by successive model connection, Molnár 1.2.2.5.

    The first model defines the strip system (its coordinates are kept as they
    are); every further model is connected by :func:`connect_model` to the strip
    coordinates of the model before it.

    Parameters
    ----------
    models : sequence of mappings or (names, xyz) pairs
        Model coordinates (1.22) of models 1, 2, ... (mm).
    pass_names : sequence of sequences, optional
        Pass points of each zone; default: the names shared by adjacent models.

    Returns
    -------
    StripFormation

    Raises
    ------
    ValueError
        Fewer than one model, a wrong number of pass-point lists, or a connection
        that fails (the message names the models).

    Examples
    --------
    >>> m1 = {"1": (0.0, 80.0, -150.0), "a": (90.0, 80.0, -150.0), "b": (90.0, -80.0, -150.0)}
    >>> m2 = {"a": (0.0, 40.0, -75.0), "b": (0.0, -40.0, -75.0), "2": (45.0, 0.0, -75.0)}
    >>> s = form_strip([m1, m2])
    >>> s.scales.round(6).tolist(), s.model_coords(2)["2"].round(6).tolist()
    ([1.0, 2.0], [180.0, 0.0, -150.0])
    """
    if not isinstance(models, (list, tuple)):
        raise TypeError(f"models must be a list of models (mappings name -> (X, Y, Z)); got {models!r}.")
    models = list(models)
    if len(models) < 1:
        raise ValueError("a strip needs at least one model.")
    parsed = [as_model(mo, f"model {k + 1}") for k, mo in enumerate(models)]
    if pass_names is not None and len(pass_names) != len(models) - 1:
        raise ValueError(
            f"give one list of pass points per zone: {len(models) - 1} for {len(models)} models; "
            f"got {len(pass_names)}."
        )
    n0, x0 = parsed[0]
    first = Connection(1.0, np.zeros(3), (), np.full(3, np.nan), np.full(3, np.nan),
                       np.zeros((0, 3)), list(n0), x0.copy())
    cons = [first]
    for k in range(1, len(parsed)):
        prev = cons[-1]
        try:
            con = connect_model((prev.names, prev.xyz), parsed[k],
                                None if pass_names is None else pass_names[k - 1])
        except ValueError as exc:
            raise ValueError(f"connecting model {k + 1} to model {k}: {exc}") from None
        cons.append(con)
    return StripFormation(cons)
