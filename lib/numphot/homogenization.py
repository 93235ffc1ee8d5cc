"""Strip homogenization (Molnár 1.3, (1.24)-(1.27), App. V-VII).

The discrepancies of all three-fold overlap zones of a formed strip
(:mod:`numphot.strip`) are adjusted together for corrections of the models --
``Δω, Δκ`` of the relative orientations (1.24)+(1.25), the parameters of a
hyperbolic paraboloid per model (1.26) or of a plane per model (1.27).

Conventions (those of :mod:`numphot.strip`, and):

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
- :func:`deformation_1_24`, :func:`deformation_1_25`,
  :func:`derive_pass_point_discrepancies` -- the discrepancy functions and their
  sympy derivation (App. V, VI, VII).
- :func:`homogenization_design`, :func:`homogenize_strip` -- (1.24)-(1.27) solved
  with :func:`numphot.adjust.adjust`, optional weighted unknowns.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from numphot._validate import finite_number, positive
from numphot.adjust import adjust
from numphot.strip import StripFormation, rms_over

__all__ = [
    "Homogenization",
    "homogenize_strip",
    "deformation_1_24",
    "deformation_1_25",
    "homogenization_design",
    "derive_pass_point_discrepancies",
]


METHODS = ("omega-kappa", "hyperboloids", "planes")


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


def _deformation_args(Y, Z, B, dw1, dw2, dk1, dk2):
    """Checked arguments of (1.24), (1.25): finite Y, depths Z > 0, base B > 0, finite angles."""
    Y = np.asarray(finite_number(Y, "Y", "array of pass-point Y coordinates (mm)"))
    Z = np.asarray(finite_number(Z, "Z", "array of depths below the middle projection centre (mm, positive)"))
    if np.any(Z <= 0):
        raise ValueError(f"Z must be positive depths below the middle projection centre (mm); got {Z!r}.")
    B = positive(B, "B", "base length in strip units (mm)")
    angles = [finite_number(a, n, "orientation error (radians), or an array of them")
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

    def without_nuisance(self, v):
        """The part of ``v`` that the nuisance unknowns of the zones cannot absorb.

        Model connection (1.23) already removed a Y shift and scale and a Z shift
        per zone; the design carries them as nuisance columns
        ``N = A[:, n_main:]``.  This returns the residual of the unweighted
        least-squares fit of ``v`` by those columns, ``v - N N^+ v``: what of a
        discrepancy vector (or of a prediction ``A x`` by (1.24), (1.25)) is left
        to compare after the connection (mm, the units of ``l``).

        Parameters
        ----------
        v : array_like (len(l),)
            One value per correction equation (e.g. ``l`` or ``A @ x``).

        Returns
        -------
        ndarray (len(l),)

        Raises
        ------
        ValueError
            If ``v`` has not one value per equation or is not finite.

        Examples
        --------
        >>> from numphot.simulate import strip as simulate_strip
        >>> from numphot.strip_orientation import orient_strip
        >>> des = homogenization_design(orient_strip(simulate_strip(3, seed=1), 152.0).formation, keep=("first",))
        >>> N = des.A[:, des.n_main:]
        >>> bool(np.abs(des.without_nuisance(N @ np.ones(N.shape[1]))).max() < 1e-9)   # fully absorbed
        True
        """
        v = np.asarray(v, dtype=float)
        if v.shape != self.l.shape:
            raise ValueError(f"v must hold one value per correction equation, shape {self.l.shape}; got {v.shape}.")
        if not np.all(np.isfinite(v)):
            raise ValueError("v contains NaN or infinite values; give finite discrepancies in mm.")
        nuisance = self.A[:, self.n_main:]
        if nuisance.shape[1] == 0:
            return v.copy()
        return v - nuisance @ np.linalg.lstsq(nuisance, v, rcond=None)[0]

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

    Examples
    --------
    Four models: 30 equations, the omega-kappa errors of the two models between the
    kept first and last, and the nuisance unknowns of the three zones:

    >>> from numphot.simulate import strip as simulate_strip
    >>> from numphot.strip_orientation import orient_strip
    >>> des = homogenization_design(orient_strip(simulate_strip(4, seed=1), 152.0).formation)
    >>> des.A.shape, des.n_main
    ((30, 13), 4)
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
        return rms_over(self.before)

    @property
    def rms_after(self):
        """RMS of ΔY and ΔZ over all pass points after homogenization (mm)."""
        return rms_over(self.after)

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
    >>> from numphot.strip import form_strip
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
