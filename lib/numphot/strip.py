"""Model connection, strip formation and strip homogenization (Molnár 1.2.2.5, 1.3).

After the sequential relative orientations every model of a strip has its own
coordinate system, already *parallel* to the strip system (the left photograph of
each model was turned by its strip angles before its relative orientation).  Two
steps remain:

1. **Model connection** (1.23.a, 1.23.b): ``X' = X0'' + m X''`` -- a shift and a
   scale, no rotation.  The shift moves the gravity centre of the pass points of
   the new model onto that of the same points in the strip; the scale is the
   one-unknown least-squares ratio of the Y coordinates about the gravity centres.
   The left-over differences at the pass points are the *discrepancies*.
2. **Strip homogenization** (1.24)-(1.27): the discrepancies of all three-fold
   overlap zones are adjusted together for corrections of the models --
   ``Δω, Δκ`` of the relative orientations (1.24)+(1.25), the parameters of a
   hyperbolic paraboloid per model (1.26) or of a plane per model (1.27).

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
* In (1.24), (1.25) ``Z`` is the *depth* of the pass point below the middle
  projection centre, a positive number (``-Z`` in model coordinates), ``Y`` is
  measured from that projection centre and ``B`` is the base of model ``j`` in
  strip units.  With these conventions the printed signs of (1.24), (1.25) are
  right (verified in ``tests/test_strip.py`` by a numerical perturbation of a
  simulated strip, and by the derivation of Appendices VI and VII):

  ``ΔY = -Y² ( (Δω_j + Δω_{j+1}) / (2 Z) + (Δκ_{j+1} - Δκ_j) / B )``      (1.24)

  ``ΔZ = Y Z ( (Δω_j + Δω_{j+1}) / Z + (Δκ_{j+1} - Δκ_j) / B )``        (1.25)

  where ``Δω_j, Δκ_j`` are the *errors* of the relative orientation of model ``j``
  (its right photograph turned too far by these angles).  The corrections are
  ``-Δω_j, -Δκ_j``.
* The corrections of (1.26), (1.27) are *added* to the heights of model ``k``:
  ``Z + a_k Y + b_k X Y`` (X from the origin of model k, i.e. its left projection
  centre).  Then ``a' Y + b' X' Y - (a'' Y + b'' X'' Y) = ΔZ`` (next minus
  previous) makes the corrected heights agree.

Contents
--------
- :func:`connect_model` (1.23.a, 1.23.b), :func:`form_strip` -- strip formation.
- :func:`orient_strip`, :func:`reorient_strip` -- Molnár's sequential relative
  orientations with :mod:`numphot.stereogram`, model coordinates (1.22), connection;
  optional injected orientation errors and per-model re-reading (App. V).
- :func:`deformation_1_24`, :func:`deformation_1_25`,
  :func:`derive_pass_point_discrepancies` -- the discrepancy functions and their
  sympy derivation (App. V, VI, VII).
- :func:`homogenization_design`, :func:`homogenize_strip` -- (1.24)-(1.27) solved
  with :func:`numphot.adjust.adjust`, optional weighted unknowns.
- :func:`plot_discrepancies`, :func:`plot_strip_plan` -- pictures.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from collections.abc import Mapping

import numpy as np

from numphot._validate import positive
from numphot.adjust import adjust

__all__ = [
    "Connection",
    "StripFormation",
    "Homogenization",
    "as_model",
    "connect_model",
    "form_strip",
    "homogenize_strip",
    "deformation_1_24",
    "deformation_1_25",
    "homogenization_design",
    "OrientedStrip",
    "orient_strip",
    "reorient_strip",
    "photo_coordinates",
    "derive_pass_point_discrepancies",
]

METHODS = ("omega-kappa", "hyperboloids", "planes")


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
    snames, sxyz = as_model(prev_strip_coords, "strip coordinates")
    mnames, mxyz = as_model(model_coords, "model coordinates")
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


# ------------------------------------------------------------ deformations
def deformation_1_24(Y, Z, B, domega_prev, domega_next, dkappa_prev, dkappa_next):
    """Asymmetric Y-discrepancy at a pass point, Molnár (1.24) = (VI.4').

    ``ΔY_a = -Y² ( (Δω' + Δω'') / (2 Z) + (Δκ'' - Δκ') / B )``

    Parameters
    ----------
    Y : array_like
        Y of the pass points from the middle projection centre (mm).
    Z : array_like
        Depth below the middle projection centre (mm, positive).
    B : float
        Base in strip units (mm).
    domega_prev, domega_next, dkappa_prev, dkappa_next : float
        Errors of the relative orientation of the previous (') and next ('') model, rad.

    Returns
    -------
    ndarray
        ``ΔY`` next minus previous (mm), before removing its constant and linear part.

    Raises
    ------
    ValueError
        If ``B <= 0``, a depth ``Z <= 0`` or any argument is NaN/inf (TypeError for text).

    Examples
    --------
    >>> float(deformation_1_24(80.0, 152.0, 90.0, 0.0, 0.0, 0.0, 1e-4).round(6))
    -0.007111
    """
    Y, Z, B, dw1, dw2, dk1, dk2 = _deformation_args(Y, Z, B, domega_prev, domega_next, dkappa_prev,
                                                    dkappa_next)
    return -Y**2 * ((dw1 + dw2) / (2.0 * Z) + (dk2 - dk1) / B)


def deformation_1_25(Y, Z, B, domega_prev, domega_next, dkappa_prev, dkappa_next):
    """Linear-in-Y part of the Z-discrepancy at a pass point, Molnár (1.25) = (VII.2').

    ``ΔZ = Y Z ( (Δω' + Δω'') / Z + (Δκ'' - Δκ') / B )``  (arguments as in :func:`deformation_1_24`).

    Examples
    --------
    >>> float(deformation_1_25(80.0, 152.0, 90.0, 1e-4, 0.0, 0.0, 0.0).round(6))
    0.008
    """
    Y, Z, B, dw1, dw2, dk1, dk2 = _deformation_args(Y, Z, B, domega_prev, domega_next, dkappa_prev,
                                                    dkappa_next)
    return Y * Z * ((dw1 + dw2) / Z + (dk2 - dk1) / B)


def _float_arg(value, name, what):
    if isinstance(value, (str, bytes)) or value is None:
        raise TypeError(f"{name} must be {what}; got {value!r}.")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be {what}; got {value!r}.") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite ({what}); got {value!r}.")
    return arr


def _deformation_args(Y, Z, B, dw1, dw2, dk1, dk2):
    """Checked arguments of (1.24), (1.25): finite Y, depths Z > 0, base B > 0, finite angles."""
    Y = _float_arg(Y, "Y", "pass-point Y coordinates in mm")
    Z = _float_arg(Z, "Z", "depths below the middle projection centre in mm (positive)")
    if np.any(Z <= 0):
        raise ValueError(f"Z must be positive depths below the middle projection centre (mm); got {Z!r}.")
    B = positive(B, "B", "base length in strip units (mm)")
    angles = [float(_float_arg(a, n, "an orientation error in radians (a number)"))
              if np.ndim(a) == 0 else _float_arg(a, n, "orientation errors in radians")
              for a, n in ((dw1, "domega_prev"), (dw2, "domega_next"), (dk1, "dkappa_prev"),
                           (dk2, "dkappa_next"))]
    return (Y, Z, B, *angles)


# ------------------------------------------------------------ homogenization
def _free_models(n_models, keep):
    keep = tuple(keep)
    kept = set()
    for k in keep:
        if k == "first":
            kept.add(1)
        elif k == "last":
            kept.add(n_models)
        elif isinstance(k, (int, np.integer)) and 1 <= k <= n_models:
            kept.add(int(k))
        else:
            raise ValueError(f"keep entries are 'first', 'last' or model numbers 1..{n_models}; got {k!r}.")
    return [k for k in range(1, n_models + 1) if k not in kept]


@dataclass(frozen=True)
class HomogenizationDesign:
    """Design of a strip homogenization (see :func:`homogenization_design`)."""

    A: np.ndarray
    l: np.ndarray
    P: np.ndarray
    names: tuple
    n_main: int
    rows: list  # per zone: (slice of ΔY rows or None, slice of ΔZ rows)
    free: list

    @property
    def condition(self):
        """Condition number of the column-equilibrated, weighted design matrix."""
        Aw = self.A * np.sqrt(self.P)[:, None]
        col = np.linalg.norm(Aw, axis=0)
        col[col == 0] = 1.0
        s = np.linalg.svd(Aw / col, compute_uv=False)
        return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def homogenization_design(strip: StripFormation, method="omega-kappa", *, keep=("first", "last"),
                          sigma_Y=0.01, sigma_Z=0.01, sigma_prior=None):
    """Correction equations of a strip homogenization, Molnár (1.24)-(1.27).

    Every zone contributes, per pass point, a ΔZ equation (and for
    ``"omega-kappa"`` also a ΔY equation).  Because model connection already
    removed the constant part of ΔY, ΔZ and the part of ΔY linear in Y (shift and
    scale, (1.23)), every zone gets the nuisance unknowns of that removal (a Y
    shift and scale, a Z shift): the model terms are thereby freed of the parts
    the connection absorbed, and the redundancy is counted right.

    Parameters
    ----------
    strip : StripFormation
    method : {"omega-kappa", "hyperboloids", "planes"}
        (1.24)+(1.25) with unknowns ``Δω_k, Δκ_k`` (errors, rad); (1.26) with
        ``a_k, b_k``; (1.27) with ``a_k`` (corrections added to Z).
    keep : sequence
        Models kept unchanged: ``"first"``, ``"last"`` or model numbers.
    sigma_Y, sigma_Z : float
        A-priori standard errors of the ΔY and ΔZ discrepancies (mm).
    sigma_prior : float, optional
        Standard error of a pseudo-observation ``unknown = 0`` for every main
        unknown (radians for ``Δω, Δκ, a``; 1/mm for ``b``): weights the unknowns
        against over-correction (Molnár 1.3).  None: no pseudo-observations.

    Returns
    -------
    HomogenizationDesign
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; use one of {METHODS}.")
    sigma_Y = positive(sigma_Y, "sigma_Y", "standard deviation in mm")
    sigma_Z = positive(sigma_Z, "sigma_Z", "standard deviation in mm")
    if not isinstance(strip, StripFormation):
        raise TypeError(f"strip must be a StripFormation (numphot.strip.form_strip); got "
                        f"{type(strip).__name__}.")
    N = strip.n_models
    free = _free_models(N, keep)
    if N < 2:
        raise ValueError("a strip of one model has no pass points: there is nothing to homogenize.")
    if not free:
        raise ValueError(
            f"a strip of {N} models with the models {list(keep)} kept has no model left to correct. "
            "The first model must be kept (it defines the strip), and the last one too: with only the "
            "first kept, the single three-fold overlap of a two-model strip would have to separate the "
            "kappa error of model 2 (a rotation of the model about the X axis) from its omega error "
            "(a torsion of the model surface); in the Z discrepancies both look like 'proportional to Y', "
            "so the system is singular in Z and unchecked with (1.24). Homogenize strips of 3 or more models."
        )
    per = {"omega-kappa": ("domega", "dkappa"), "hyperboloids": ("a", "b"), "planes": ("a",)}[method]
    col_of = {}
    names = []
    for k in free:
        for p in per:
            col_of[(k, p)] = len(names)
            names.append(f"{p}[{k}]")
    n_main = len(names)
    origins = strip.origins
    bases = strip.bases
    rowsA, l, w, rows = [], [], [], []
    nuis = []  # (zone, kind)
    for j in range(1, N):  # zone between model j and j+1
        pnames, prev, nxt = strip.pass_point_table(j)
        d = nxt - prev
        P = 0.5 * (prev + nxt)  # pass point position in the strip
        mid = origins[j]  # origin of model j+1 = middle projection centre
        Y = P[:, 1] - mid[1]
        Zd = -(P[:, 2] - mid[2])
        B = bases[j - 1]
        npz = len(pnames)
        zone_rows = []
        if method == "omega-kappa":
            a_rows = np.zeros((npz, n_main))
            z_rows = np.zeros((npz, n_main))
            for k, sgn_w, sgn_k in ((j, 1.0, -1.0), (j + 1, 1.0, 1.0)):
                if (k, "domega") in col_of:
                    a_rows[:, col_of[(k, "domega")]] = -Y**2 * sgn_w / (2.0 * Zd)
                    z_rows[:, col_of[(k, "domega")]] = Y * sgn_w
                    a_rows[:, col_of[(k, "dkappa")]] = -Y**2 * sgn_k / B
                    z_rows[:, col_of[(k, "dkappa")]] = Y * Zd * sgn_k / B
            start = sum(len(r) for r in rowsA)
            rowsA += [a_rows, z_rows]
            l += [d[:, 1], d[:, 2]]
            w += [np.full(npz, 1 / sigma_Y**2), np.full(npz, 1 / sigma_Z**2)]
            rows.append((slice(start, start + npz), slice(start + npz, start + 2 * npz)))
            nuis += [(j, "shiftY", "Y"), (j, "scaleY", "Y"), (j, "shiftZ", "Z")]
            zone_rows = (Y, npz)
        else:
            z_rows = np.zeros((npz, n_main))
            Ys = P[:, 1]
            for k, sgn in ((j, 1.0), (j + 1, -1.0)):
                Xloc = P[:, 0] - origins[k - 1][0]
                if (k, "a") in col_of:
                    z_rows[:, col_of[(k, "a")]] = sgn * Ys
                if (k, "b") in col_of:
                    z_rows[:, col_of[(k, "b")]] = sgn * Xloc * Ys
            start = sum(len(r) for r in rowsA)
            rowsA.append(z_rows)
            l.append(d[:, 2])
            w.append(np.full(npz, 1 / sigma_Z**2))
            rows.append((None, slice(start, start + npz)))
            nuis.append((j, "shiftZ", "Z"))
            zone_rows = (Ys, npz)
        rows[-1] = rows[-1] + (zone_rows[0],)
    A_main = np.vstack(rowsA)
    n_obs = A_main.shape[0]
    A_nuis = np.zeros((n_obs, len(nuis)))
    for c, (j, kind, _comp) in enumerate(nuis):
        ry, rz, Yz = rows[j - 1]
        if kind == "shiftY":
            A_nuis[ry, c] = 1.0
        elif kind == "scaleY":
            A_nuis[ry, c] = Yz - Yz.mean()
        else:
            A_nuis[rz, c] = 1.0
    A = np.hstack([A_main, A_nuis])
    l = np.concatenate(l)
    P = np.concatenate(w)
    all_names = names + [f"{kind}[{j}-{j + 1}]" for j, kind, _ in nuis]
    if sigma_prior is not None:
        sp = positive(sigma_prior, "sigma_prior", "standard deviation (rad or mm)")
        pseudo = np.zeros((n_main, A.shape[1]))
        pseudo[np.arange(n_main), np.arange(n_main)] = 1.0
        A = np.vstack([A, pseudo])
        l = np.concatenate([l, np.zeros(n_main)])
        P = np.concatenate([P, np.full(n_main, 1 / sp**2)])
    return HomogenizationDesign(A, l, P, tuple(all_names), n_main, [r[:2] for r in rows], free)


@dataclass(frozen=True)
class Homogenization:
    """Result of :func:`homogenize_strip`.

    Attributes
    ----------
    method : str
    unknowns : dict
        Main unknowns by name, e.g. ``"domega[2]"`` (rad), ``"a[3]"`` (rad), ``"b[3]"`` (1/mm).
    adjustment : numphot.adjust.Adjustment
        The least-squares solution (``x``, ``v``, ``Qxx``, ``sigma0`` ...).
    design : HomogenizationDesign
    before, after : list of ndarray (n_pass, 2)
        Per zone ``ΔY, ΔZ`` before and after (next minus previous, mm); for the
        height-only methods ΔY is left as it was.
    strip : StripFormation
    """

    method: str
    unknowns: dict
    adjustment: object
    design: HomogenizationDesign
    before: list
    after: list
    strip: StripFormation = field(repr=False)

    @property
    def rms_before(self):
        """RMS of ΔY and ΔZ over all pass points before homogenization (mm)."""
        return np.sqrt(np.mean(np.vstack(self.before) ** 2, axis=0))

    @property
    def rms_after(self):
        """RMS of ΔY and ΔZ over all pass points after homogenization (mm)."""
        return np.sqrt(np.mean(np.vstack(self.after) ** 2, axis=0))

    @property
    def condition(self):
        return self.design.condition

    def corrections(self, k):
        """Corrections of model ``k``: dict of the main unknowns (zeros for a kept model)."""
        per = {"omega-kappa": ("domega", "dkappa"), "hyperboloids": ("a", "b"), "planes": ("a",)}[self.method]
        return {p: self.unknowns.get(f"{p}[{k}]", 0.0) for p in per}

    def corrected_heights(self):
        """Strip coordinates of every model with (1.26)/(1.27) height corrections applied.

        Returns a list (one dict per model) of name -> (X, Y, Z + a_k Y + b_k X Y).
        Only for ``"hyperboloids"`` and ``"planes"``; for ``"omega-kappa"`` re-form the
        strip with the corrected orientations instead.
        """
        if self.method == "omega-kappa":
            raise ValueError(
                "omega-kappa corrections change the relative orientations: recompute the model "
                "coordinates with omega - domega, kappa - dkappa and form the strip again."
            )
        out = []
        for k, con in enumerate(self.strip.connections, start=1):
            c = self.corrections(k)
            xyz = con.xyz.copy()
            Xloc = xyz[:, 0] - con.shift[0]
            xyz[:, 2] += c["a"] * xyz[:, 1] + c.get("b", 0.0) * Xloc * xyz[:, 1]
            out.append({n: xyz[i] for i, n in enumerate(con.names)})
        return out


def homogenize_strip(strip: StripFormation, method="omega-kappa", *, keep=("first", "last"),
                     sigma_Y=0.01, sigma_Z=0.01, sigma_prior=None) -> Homogenization:
    """Homogenize a strip: adjust all pass-point discrepancies together, Molnár 1.3.

    ``"omega-kappa"`` uses (1.24) for ΔY and (1.25) for ΔZ with the errors
    ``Δω_k, Δκ_k`` of the relative orientations as unknowns; ``"hyperboloids"``
    uses (1.26) and ``"planes"`` (1.27) for ΔZ only (when only heights matter or
    the y transfer is poor).  The first and the last model are kept unchanged
    (``keep``).  Solved by :func:`numphot.adjust.adjust`; see
    :func:`homogenization_design` for the equations and the parameters.

    Returns
    -------
    Homogenization
        Unknowns, the adjustment, and the discrepancies before/after.

    Raises
    ------
    ValueError
        For a strip with no model left to correct (e.g. two models with the first
        and last kept), an unknown method, ``sigma_Y``, ``sigma_Z`` or ``sigma_prior``
        not positive and finite, or a singular set-up (the message of
        :func:`numphot.adjust.adjust` names the unknowns that cannot be separated).
    TypeError
        If ``strip`` is not a StripFormation.

    Examples
    --------
    Three models of which the second is tilted about the X axis by 1e-4 rad; the plane
    correction (1.27) of model 2 takes the tilt out:

    >>> Y = np.array([80.0, 40.0, 0.0, -40.0, -80.0])
    >>> def model(k, a=0.0):
    ...     right = np.column_stack([np.full(5, 90.0), Y, -152.0 + a * Y])
    ...     left = np.column_stack([np.zeros(5), Y, -152.0 + a * Y])
    ...     return {**{f"{k}{i}": left[i] for i in range(5)}, **{f"{k + 1}{i}": right[i] for i in range(5)}}
    >>> s = form_strip([model(1), model(2, a=1e-4), model(3)])
    >>> h = homogenize_strip(s, "planes")
    >>> round(h.unknowns["a[2]"] * 1e4, 6), bool(h.rms_after[1] < 1e-9)
    (-1.0, True)
    """
    design = homogenization_design(strip, method, keep=keep, sigma_Y=sigma_Y, sigma_Z=sigma_Z,
                                   sigma_prior=sigma_prior)
    try:
        res = adjust(design.A, design.l, design.P, names=design.names)
    except ValueError as exc:
        raise ValueError(
            f"strip homogenization ({method}) is singular for this strip and pass-point layout: {exc} "
            "Keep the first and last model, use planes (1.27) for weak layouts, or add the weighted "
            "unknowns (sigma_prior)."
        ) from None
    unknowns = {design.names[i]: float(res.x[i]) for i in range(design.n_main)}
    before, after = [], []
    corr = design.A @ res.x  # predicted discrepancies
    for j, (ry, rz) in enumerate(design.rows, start=1):
        d = strip.discrepancies[j - 1]
        b = np.column_stack([d[:, 1], d[:, 2]])
        a = b.copy()
        if ry is not None:
            a[:, 0] = d[:, 1] - corr[ry]
        a[:, 1] = d[:, 2] - corr[rz]
        before.append(b)
        after.append(a)
    return Homogenization(method, unknowns, res, design, before, after, strip)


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
    """
    try:
        images = np.asarray(strip_sim.images, dtype=float)
        names = list(strip_sim.names)
    except AttributeError:
        raise ValueError("photo_coordinates needs a simulated strip with .names and .images.") from None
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
    orientations : list of numphot.stereogram.RelativeOrientation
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
    (:func:`numphot.stereogram.relative_orientation`) then gives the angles of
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
    from numphot.rotation import project, rotation_matrix
    from numphot.stereogram import default_Bx, model_coordinates, normal_stereogram, relative_orientation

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
    """
    if homogenization.method != "omega-kappa":
        raise ValueError("reorient_strip needs an 'omega-kappa' homogenization; for planes and hyperboloids "
                         "use Homogenization.corrected_heights().")
    total = {k: np.asarray(v, dtype=float) for k, v in dict(errors or {}).items()}
    for k in range(1, homogenization.strip.n_models + 1):
        c_k = homogenization.corrections(k)
        corr = -np.array([c_k["domega"], c_k["dkappa"]])
        total[k] = total.get(k, np.zeros(2)) + corr
    return orient_strip(photos, c, errors=total, **kwargs)


# ----------------------------------------------------------- symbolic derivation
def derive_pass_point_discrepancies():
    """Derive the pass-point discrepancies of Molnár App. V, VI, VII with sympy.

    The whole chain is differentiated, nothing is typed in from the appendices:
    (1.1), (1.2) turn each photograph by its (erroneous) strip angles, (1.7) and
    (1.14) build the normal stereogram, (1.22) gives the model coordinates.  A
    pass point of the three-fold overlap lies, error-free and in flat terrain, at
    ``x = p`` in the first photograph, ``x = 0`` in the middle one and ``x = -p`` in
    the third (VI.3), at the image ordinate ``y`` in all three.  The previous model
    is (photo 1, photo 2), the next one (photo 2, photo 3).

    Errors (all first order): the strip angles ``domega1..3, dphi1..3, dkappa1..3``
    of the three photographs, the base errors ``dtau2, dnu2`` (previous model) and
    ``dtau3, dnu3`` (next model), and image errors ``ex1..3, ey1..3`` of the pass
    point in the three photographs (each read once per photograph, App. V).

    Returns
    -------
    dict of sympy expressions and symbols
        ``dX, dY, dZ``: discrepancy next minus previous, polynomials in ``y``;
        ``dY_a``: the ``y²`` part of ``dY`` written in ``Y = B y / p`` and the positive depth
        ``Z = c B / p``; ``dZ_lin``: the part of ``dZ`` linear in ``y``, written the same way;
        ``printed_1_24``, ``printed_1_25``: (1.24), (1.25) as printed with
        ``Δω' = dω2 - dω1``, ``Δω'' = dω3 - dω2`` etc. (VI.5); ``symbols``: a dict of the symbols.

    Examples
    --------
    >>> import sympy as sp
    >>> d = derive_pass_point_discrepancies()
    >>> sp.simplify(d["dY_a"] - d["printed_1_24"]), sp.simplify(d["dZ_lin"] - d["printed_1_25"])
    (0, 0)
    >>> sp.diff(d["dX"], d["symbols"]["ex2"])    # App. V: x errors of the middle photograph
    0
    """
    import sympy as sp

    c, p, B, Z, Ysym = sp.symbols("c p B Z Y", positive=True)
    y = sp.Symbol("y", real=True)
    t = sp.Symbol("t")
    dw = sp.symbols("domega1:4")
    dp = sp.symbols("dphi1:4")
    dk = sp.symbols("dkappa1:4")
    dtau = dict(zip((2, 3), sp.symbols("dtau2:4"), strict=True))
    dnu = dict(zip((2, 3), sp.symbols("dnu2:4"), strict=True))
    ex = sp.symbols("ex1:4")
    ey = sp.symbols("ey1:4")

    def A(w, f, k):  # Molnár (1.1)
        return sp.Matrix([
            [sp.cos(f) * sp.cos(k), -sp.cos(f) * sp.sin(k), sp.sin(f)],
            [sp.cos(w) * sp.sin(k) + sp.sin(w) * sp.sin(f) * sp.cos(k),
             sp.cos(w) * sp.cos(k) - sp.sin(w) * sp.sin(f) * sp.sin(k), -sp.sin(w) * sp.cos(f)],
            [sp.sin(w) * sp.sin(k) - sp.cos(w) * sp.sin(f) * sp.cos(k),
             sp.sin(w) * sp.cos(k) + sp.cos(w) * sp.sin(f) * sp.sin(k), sp.cos(w) * sp.cos(f)],
        ])

    # (1.1) to first order in t: A(t dω, t dφ, t dκ) = I + t dA/dt(0) + O(t²); only the
    # derivative at t = 0 is wanted, so the linear part gives it exactly (and much faster)
    w_, f_, k_ = sp.symbols("w_ f_ k_")
    A_sym = A(t * w_, t * f_, t * k_)
    A1 = A_sym.diff(t).subs(t, 0)

    def turned(photo, x):  # (1.2) for photograph 1, 2, 3 with its errors
        i = photo - 1
        Ai = sp.eye(3) + t * A1.subs({w_: dw[i], f_: dp[i], k_: dk[i]})
        v = Ai * sp.Matrix([x + t * ex[i], y + t * ey[i], -c])
        return -c * v[0] / v[2], -c * v[1] / v[2]

    def model(left, xl, right, xr, j):  # (1.7), (1.14), (1.22)
        xlt, ylt = turned(left, xl)
        xrt, yrt = turned(right, xr)
        tt, tn = t * dtau[j], t * dnu[j]
        y0 = yrt + (xlt * yrt - xrt * ylt) / c * tt + (xlt - xrt) * tn
        x0 = xrt * (c + xlt * tt) / (c + xrt * tt)
        m = B / (xlt - x0)
        return [m * xlt, m * (ylt + y0) / 2, -m * c]

    prev = model(1, p, 2, sp.Integer(0), 2)
    nxt = model(2, sp.Integer(0), 3, -p, 3)
    dX, dY, dZ = (sp.expand(sp.diff(n - q, t).subs(t, 0)) for n, q in zip(nxt, prev, strict=True))
    to_YZ = {y: p * Ysym / B}
    dY_a = sp.expand(sp.Poly(dY, y).coeff_monomial(y**2) * y**2).subs(to_YZ).subs(p, c * B / Z)
    dZ_lin = sp.expand(sp.Poly(dZ, y).coeff_monomial(y) * y).subs(to_YZ).subs(p, c * B / Z)
    Dw1, Dw2 = dw[1] - dw[0], dw[2] - dw[1]  # (VI.5)
    Dk1, Dk2 = dk[1] - dk[0], dk[2] - dk[1]
    printed_24 = -Ysym**2 * ((Dw1 + Dw2) / (2 * Z) + (Dk2 - Dk1) / B)
    printed_25 = Ysym * Z * ((Dw1 + Dw2) / Z + (Dk2 - Dk1) / B)
    syms = (c, p, B, Z, Ysym, y, *dw, *dp, *dk, *dtau.values(), *dnu.values(), *ex, *ey)
    return {"dX": dX, "dY": dY, "dZ": dZ, "dY_a": sp.expand(dY_a), "dZ_lin": sp.expand(dZ_lin),
            "printed_1_24": printed_24, "printed_1_25": printed_25,
            "symbols": {str(s_): s_ for s_ in syms}}
