"""Accumulation of the orientation corrections along a strip and their accuracy (Hallert, section 3).

In a strip of dependent pairs every model inherits the orientation of the one
before it, so the small corrections ``dkappa_i, dphi_i, domega_i, dby_i, dbz_i``
of model ``i`` (from its own y-parallaxes, Hallert (1)–(5)) add up.  Bachmann's
formulas (15)–(20), as given by Hallert, accumulate them to the corrections of
picture ``n``; substituting (1)–(5) gives (21)–(26), linear functions of the
parallaxes of all models, and propagating uncorrelated parallax errors gives
the weight numbers (28)–(33).

Conventions
-----------
* Models ``i = 1 … n``: model ``i`` has the left picture ``i - 1`` and the right
  picture ``i`` (Hallert's subscript ``i-1, i``); model ``(-1, 0)`` is exact.
* The accumulated quantities of picture ``n`` are always in this order::

      ACCUMULATED = ("dkappa", "dphi", "domega", "dby", "dbz", "dX")   # rad, rad, rad, mm, mm, mm

  i.e. (15)–(20) / (21)–(26) / (28)–(33).
* Element arrays have the order of :data:`numphot.parallax.ELEMENTS`
  ``(dby, dbz, dkappa, dphi, domega)``; parallax arrays the order of
  :data:`numphot.parallax.POINTS6` (11, 13, 31, 33, 51, 53).
* ``dH_{i-1}`` (last term of (20)) is the elevation discrepancy measured in the
  scale transfer point of model ``i``; its standard error is (27)
  ``m_H = h mu / (b sqrt 2)``.
* Lengths in mm at model scale (``h`` near the principal distance), angles in radians.
* (15)–(20) are applied to the elements as given.  Model points are in the frame
  of the course (:mod:`numphot.conventions`: row 1 at ``y = -d``), in which
  Hallert's (11)–(14) and (34)–(36) hold as printed; :mod:`numphot.corrections`
  uses the same frame by default, so (36) with the left picture fixed is its
  :func:`numphot.corrections.dh` (``tests/test_conventions.py``).  The weight
  numbers do not depend on the frame.

Contents
--------
- :func:`accumulation_matrix` -- (15)–(20) as a matrix; :func:`accumulate`.
- :func:`parallax_accumulation_matrix` -- (21)–(26); :func:`accumulate_parallaxes`.
- :func:`weight_numbers` (general propagation), :func:`printed_weight_numbers` (28)–(33),
  :func:`weight_numbers_without_correlation` (what one gets by forgetting the
  correlation numbers of (1)–(5)).
- :func:`simulate_strip_corrections` -- Monte Carlo check of the weight numbers.
- :func:`model_point_corrections` -- (34)–(36); :func:`affine_misfit` -- does a
  correction field bend the model?
- :func:`growth_exponents` -- how fast the standard errors grow with n.
- :func:`plot_standard_errors` -- Hallert's Diagrams 1–6 redrawn.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from numphot._validate import SIGMA_RANGE, count, finite, named_vector, positive_lengths, real_array, real_number, seed_arg

from numphot.parallax import (
    ELEMENTS,
    POINTS6,
    six_point_coefficients,
    weight_numbers as _model_weight_numbers,
)

__all__ = [
    "ACCUMULATED",
    "UNITS",
    "accumulation_matrix",
    "accumulate",
    "parallax_accumulation_matrix",
    "accumulate_parallaxes",
    "m_H",
    "weight_numbers",
    "printed_weight_numbers",
    "weight_numbers_without_correlation",
    "StripSimulation",
    "simulate_strip_corrections",
    "model_point_corrections",
    "affine_misfit",
    "model_bending",
    "growth_exponents",
]

#: Accumulated corrections of picture n, the order of (15)–(20).
ACCUMULATED = ("dkappa", "dphi", "domega", "dby", "dbz", "dX")
#: Their units.
UNITS = {"dkappa": "rad", "dphi": "rad", "domega": "rad", "dby": "mm", "dbz": "mm", "dX": "mm"}

_BY, _BZ, _K, _P, _W = range(5)  # positions in ELEMENTS


#: Most models of one strip the formulas accept (their matrices grow with its square).
N_MODELS_MAX = 10_000


def _n_models(n, name="n_models", maximum=N_MODELS_MAX):
    return count(n, name, 1, maximum)


# ------------------------------------------------------------------ (15)–(20)
def accumulation_matrix(n_models, b, h):
    """Bachmann's accumulation (15)–(20) as a linear map.

    For pictures ``n = 1 … n_models`` the six accumulated corrections are

    * (15)–(17) ``Δκ_n = Σ dκ_i``, ``Δφ_n = Σ dφ_i``, ``Δω_n = Σ dω_i``;
    * (18) ``Δby_n = b Σ (n-i) dκ_i + Σ dby_i``;
    * (19) ``Δbz_n = -b Σ (n-i) dφ_i + Σ dbz_i``;
    * (20) ``ΔX_n = -b Σ {h/b (1 + b²/h²) + b/h (n-i)} dφ_i - b/h Σ (2n-2i+1) dbz_i - b/h Σ (n-i+1) dH_{i-1}``,

    sums over ``i = 1 … n``.

    Parameters
    ----------
    n_models : int
        Number of models (>= 1).
    b, h : float
        Base and projection distance in mm (the same for all models).

    Returns
    -------
    K : ndarray, shape (n_models, 6, n_models, 5)
        ``K[n-1, q, i-1, j]``: coefficient of element ``j`` of model ``i`` in
        quantity ``ACCUMULATED[q]`` of picture ``n``.
    KH : ndarray, shape (n_models, 6, n_models)
        Coefficients of ``dH_{i-1}`` (only the ``dX`` row is non-zero).

    Examples
    --------
    >>> K, KH = accumulation_matrix(3, b=100, h=150)
    >>> K[2, 3, :, 2]          # dby_3 from the dkappa of models 1, 2, 3: b (n - i)
    array([200., 100.,   0.])
    >>> KH[2, 5].round(4)      # dX_3 from dH_0, dH_1, dH_2: -b/h (n - i + 1)
    array([-2.    , -1.3333, -0.6667])
    """
    N = _n_models(n_models)
    b, h = positive_lengths(b=b, h=h)
    n = np.arange(1, N + 1)[:, None]
    i = np.arange(1, N + 1)[None, :]
    on = (i <= n).astype(float)  # models that contribute to picture n
    k = (n - i) * on
    K = np.zeros((N, 6, N, 5))
    KH = np.zeros((N, 6, N))
    K[:, 0, :, _K] = on
    K[:, 1, :, _P] = on
    K[:, 2, :, _W] = on
    K[:, 3, :, _K] = b * k
    K[:, 3, :, _BY] = on
    K[:, 4, :, _P] = -b * k
    K[:, 4, :, _BZ] = on
    K[:, 5, :, _P] = -b * (h / b * (1 + b**2 / h**2) + b / h * k) * on
    K[:, 5, :, _BZ] = -b / h * (2 * k + 1) * on
    KH[:, 5, :] = -b / h * (k + 1) * on
    return K, KH


def accumulate(elements, b, h, dH=None):
    """Accumulated corrections of every picture from the corrections of every model, (15)–(20).

    Parameters
    ----------
    elements : array_like, shape (..., n_models, 5)
        Corrections ``(dby, dbz, dkappa, dphi, domega)`` of models ``1 … n``
        (mm, radians); leading axes are independent strips (vectorized).
    b, h : float
        mm.
    dH : array_like, shape (..., n_models), optional
        Elevation discrepancies ``dH_0 … dH_{n-1}`` in the scale transfer
        points (mm); default zero.

    Returns
    -------
    ndarray, shape (..., n_models, 6)
        Row ``n - 1``: ``ACCUMULATED`` of picture ``n``.

    Examples
    --------
    >>> e = np.zeros((2, 5)); e[0, 2] = 1e-3          # dkappa = 1 mrad in model 1 only
    >>> accumulate(e, b=100, h=150).round(6)[:, [0, 3]]   # Δκ_n and Δby_n = b (n - 1) dκ_1
    array([[0.001, 0.   ],
           [0.001, 0.1  ]])
    """
    e = finite("elements", elements)
    if e.ndim < 2 or e.shape[-1] != 5:
        raise ValueError(f"elements must have shape (..., n_models, 5) with the order (dby, dbz, dkappa, "
                         f"dphi, domega); got {e.shape}.")
    N = e.shape[-2]
    if not 1 <= N <= N_MODELS_MAX:
        raise ValueError(f"elements must hold 1 to {N_MODELS_MAX} models (axis -2); got {N}.")
    K, KH = accumulation_matrix(N, b, h)
    out = np.einsum("nqij,...ij->...nq", K, e)
    if dH is not None:
        dH = finite("dH", dH)
        if dH.shape[-1:] != (N,):
            raise ValueError(f"dH must have one value per model (last axis {N}); got shape {dH.shape}.")
        out = out + np.einsum("nqi,...i->...nq", KH, dH)
    return out


# ------------------------------------------------------------------ (21)–(26)
def parallax_accumulation_matrix(n_models, b, d, h):
    """Hallert (21)–(26): accumulated corrections as linear functions of all measured parallaxes.

    ``(15)–(20) ∘ (1)–(5)``: ``F[n-1, q, i-1, k]`` is the coefficient of the
    y-parallax of point ``POINTS6[k]`` in model ``i`` in quantity
    ``ACCUMULATED[q]`` of picture ``n`` (without the ``dH`` term of (20)).

    Returns
    -------
    ndarray, shape (n_models, 6, n_models, 6)

    Examples
    --------
    >>> F = parallax_accumulation_matrix(2, 100, 100, 150)
    >>> (F[1, 0, 0] * 300).round(12) + 0.0        # (21): Δκ from model 1: (p11 - p13 + p31 - p33 + p51 - p53)/3b
    array([ 1., -1.,  1., -1.,  1., -1.])
    """
    K, _ = accumulation_matrix(n_models, b, h)
    G = six_point_coefficients(b, d, h)
    return np.einsum("nqij,jk->nqik", K, G)


def accumulate_parallaxes(p, b, d, h, dH=None):
    """Accumulated corrections directly from the y-parallaxes of all models, (21)–(26).

    Parameters
    ----------
    p : array_like, shape (..., n_models, 6)
        y-parallaxes (mm) of 11, 13, 31, 33, 51, 53 in each model.
    b, d, h : float
        mm.
    dH : array_like, shape (..., n_models), optional
        As in :func:`accumulate` (the last term of (20)).

    Returns
    -------
    ndarray, shape (..., n_models, 6)

    Examples
    --------
    >>> p = np.tile([.340, .816, 0.0, .802, .384, 1.490], (2, 1))   # camera A twice
    >>> accumulate_parallaxes(p, 100, 100, 150)[1, 0].round(6)      # Δκ_2 = 2 × (-0.007947)
    np.float64(-0.015893)
    """
    p = finite("p", p)
    if p.ndim < 2 or p.shape[-1] != 6:
        raise ValueError(f"p must have shape (..., n_models, 6) with the points {', '.join(POINTS6)}; "
                         f"got {p.shape}.")
    if not 1 <= p.shape[-2] <= N_MODELS_MAX:
        raise ValueError(f"p must hold 1 to {N_MODELS_MAX} models (axis -2); got {p.shape[-2]}.")
    e = p @ six_point_coefficients(b, d, h).T
    return accumulate(e, b, h, dH)


# ------------------------------------------------------------- weight numbers
def m_H(b, h, mu=1.0):
    """Hallert (27): standard error of ``dH``, ``m_H = h mu / (b sqrt 2)``.

    ``dH`` is the difference of two elevation measurements, each from an
    x-parallax whose standard error is half that of a y-parallax (stereoscopic
    against monocular setting, ratio 1 : 2): ``m_h = h/b · mu/2`` and
    ``m_H = sqrt 2 · m_h``.

    Examples
    --------
    >>> round(m_H(100, 150, 0.02), 6)
    0.021213
    """
    b, h = positive_lengths(b=b, h=h)
    mu = real_number(mu, "mu", "non-negative standard error in mm", lo=0.0, hi=SIGMA_RANGE[1])
    return h * mu / (b * math.sqrt(2))


def _ns(n):
    arr = real_array(n, "n", "whole number of models (or an array of them)")
    if (arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)) or np.any(arr < 1)
            or np.any(arr > N_MODELS_MAX)):
        raise ValueError(f"n must be a whole number of models from 1 to {N_MODELS_MAX} (or an array of them); "
                         f"got {n!r}.")
    return arr.astype(int)


def weight_numbers(n, b, d, h, *, include_dH=True):
    """Weight numbers of the accumulated corrections of picture ``n`` by general error propagation.

    ``Q_n = K_n diag(Qxx, …, Qxx) K_n^T + (m_H/mu)² KH_n KH_n^T`` (diagonal), with
    ``K`` from :func:`accumulation_matrix` and ``Qxx`` the weight and
    correlation numbers of (1)–(5) (:func:`numphot.parallax.weight_numbers`,
    six points).  Multiplied by ``mu²`` they are the variances.

    Parameters
    ----------
    n : int or array_like of int
        Picture number(s) ``>= 1``.
    b, d, h : float
        mm.
    include_dH : bool
        Include the last term of (20) with (27) in ``dX`` (as Hallert's (33)).

    Returns
    -------
    dict
        ``ACCUMULATED`` -> weight numbers, each with the shape of ``n``
        (1/mm² for the angles, dimensionless for dby, dbz, dX).

    Examples
    --------
    >>> Q = weight_numbers([1, 2], 100, 100, 150)
    >>> Q["dkappa"] * 100**2             # (28): 2n / (3b²)
    array([0.66666667, 1.33333333])
    """
    ns = _ns(n)
    N = int(ns.max())
    K, KH = accumulation_matrix(N, b, h)
    Qxx = _model_weight_numbers(list(POINTS6), b, d, h)
    diag = np.einsum("nqij,jk,nqik->nq", K, Qxx, K)
    if include_dH:
        diag = diag + (m_H(b, h) ** 2) * np.einsum("nqi,nqi->nq", KH, KH)
    return {q: diag[ns - 1, j] for j, q in enumerate(ACCUMULATED)}


def printed_weight_numbers(n, b, d, h):
    """Hallert's printed weight numbers (28)–(33).

    * (28) ``Q_κκ = 2n / (3b²)``;  (29) ``Q_φφ = h² n / (b² d²)``;  (30) ``Q_ωω = 3h² n / (4d⁴)``;
    * (31) ``Q_byby = (2n-1)(n-1)n/9 + n (9h⁴ + 8d⁴ + 12h²d²)/(12d⁴) + (n-1)n/3``;
    * (32) ``Q_bzbz = h²/d² {(2n-1)(n-1)n/6 + n/2 + (n-1)n/2}``;
    * (33) ``Q_XX = h⁴/(b²d²) (1 + b²/h²)² n - h²/d² (1 + b²/h²) n + b²/(6d²) (2n² + 1) n + (2n+1)(n+1)n/12``.

    All six agree with :func:`weight_numbers` (tests, and the sympy closed-form
    sums there); the terms ``(n-1)n/3`` in (31), ``(n-1)n/2`` in (32) and the
    ``- h²/d² …`` term of (33) are the correlation numbers ``Q_κ,by = 1/(3b)``
    and ``Q_φ,bz = -h²/(2bd²)`` of (1)–(5) at work.

    Examples
    --------
    >>> Q = printed_weight_numbers(3, 100, 100, 150)
    >>> round(float(Q["dbz"]), 4)
    21.375
    """
    ns = _ns(n).astype(float)
    b, d, h = positive_lengths(b=b, d=d, h=h)
    n = ns
    c = 1 + b**2 / h**2
    return {
        "dkappa": 2 * n / (3 * b**2),
        "dphi": h**2 * n / (b**2 * d**2),
        "domega": 3 * h**2 * n / (4 * d**4),
        "dby": (2 * n - 1) * (n - 1) * n / 9 + n * (9 * h**4 + 8 * d**4 + 12 * h**2 * d**2) / (12 * d**4)
        + (n - 1) * n / 3,
        "dbz": h**2 / d**2 * ((2 * n - 1) * (n - 1) * n / 6 + n / 2 + (n - 1) * n / 2),
        "dX": h**4 / (b**2 * d**2) * c**2 * n - h**2 / d**2 * c * n + b**2 / (6 * d**2) * (2 * n**2 + 1) * n
        + (2 * n + 1) * (n + 1) * n / 12,
    }


def weight_numbers_without_correlation(n, b, d, h, *, include_dH=True):
    """Weight numbers if the correlation numbers of (1)–(5) are (wrongly) left out.

    Propagation with only the diagonal of ``Qxx``: the mistake the printed
    (31)–(33) do *not* make.  Useful to see how much the correlations matter.

    Examples
    --------
    >>> Q = weight_numbers_without_correlation(3, 100, 100, 150)
    >>> round(float(Q["dbz"]), 4)                          # (32) without (n-1)n/2: 2.25 × (5 + 1.5)
    14.625
    """
    ns = _ns(n)
    N = int(ns.max())
    K, KH = accumulation_matrix(N, b, h)
    q = np.diag(_model_weight_numbers(list(POINTS6), b, d, h))
    diag = np.einsum("nqij,j,nqij->nq", K, q, K)
    if include_dH:
        diag = diag + (m_H(b, h) ** 2) * np.einsum("nqi,nqi->nq", KH, KH)
    return {k: diag[ns - 1, j] for j, k in enumerate(ACCUMULATED)}


# ------------------------------------------------------------------ simulation
@dataclass(frozen=True)
class StripSimulation:
    """Result of :func:`simulate_strip_corrections`.

    Attributes
    ----------
    n : ndarray (n_models,)
        Picture numbers 1 … n_models.
    simulated : dict
        ``ACCUMULATED`` -> sample standard errors (n_models,), rad or mm.
    expected : dict
        ``mu * sqrt(weight_numbers)`` (n_models,).
    trials : int
    mu : float
    """

    n: np.ndarray
    simulated: dict
    expected: dict
    trials: int
    mu: float

    @property
    def relative_difference(self) -> dict:
        """``simulated / expected - 1`` for every quantity (n_models,)."""
        return {q: self.simulated[q] / self.expected[q] - 1 for q in ACCUMULATED}

    @property
    def max_relative_difference(self) -> float:
        """Largest ``|simulated / expected - 1|`` over all quantities and pictures."""
        return float(max(np.abs(v).max() for v in self.relative_difference.values()))


def simulate_strip_corrections(n_models, b, d, h, mu, trials=20000, seed=0, *, include_dH=True):
    """Monte Carlo check of the weight numbers: random parallax errors through (1)–(5) and (15)–(20).

    Draws ``trials`` strips of ``n_models`` models with independent normal
    y-parallax errors ``mu`` in the six points of each model (and ``dH`` errors
    ``m_H`` of (27) if ``include_dH``), solves every model with Hallert
    (1)–(5), accumulates with (15)–(20) and returns the sample standard errors
    next to ``mu * sqrt(weight_numbers)``.

    Parameters
    ----------
    n_models : int
    b, d, h : float
        mm.
    mu : float
        Standard error of one y-parallax, mm (> 0).
    trials : int
        Number of simulated strips (>= 100).
    seed : int
        Seed of ``np.random.default_rng``.
    include_dH : bool

    Returns
    -------
    StripSimulation

    Examples
    --------
    >>> s = simulate_strip_corrections(5, 92, 92, 150, mu=0.02, trials=20000, seed=1)
    >>> s.max_relative_difference < 0.05
    True
    """
    N = _n_models(n_models)
    mu = real_number(mu, "mu", "positive standard error in mm", hi=SIGMA_RANGE[1], positive=True)
    trials = _n_models(trials, "trials", maximum=10 ** 7)
    if trials < 100:
        raise ValueError(f"trials must be at least 100 for a meaningful standard error; got {trials}.")
    rng = np.random.default_rng(seed_arg(seed))
    p = rng.normal(0.0, mu, (trials, N, 6))
    dH = rng.normal(0.0, m_H(b, h, mu), (trials, N)) if include_dH else None
    acc = accumulate_parallaxes(p, b, d, h, dH)
    s = acc.std(axis=0, ddof=1)
    ns = np.arange(1, N + 1)
    Q = weight_numbers(ns, b, d, h, include_dH=include_dH)
    return StripSimulation(n=ns, simulated={q: s[:, j] for j, q in enumerate(ACCUMULATED)},
                           expected={q: mu * np.sqrt(Q[q]) for q in ACCUMULATED}, trials=trials, mu=mu)


# ------------------------------------------------------------------ (34)–(36)
def model_point_corrections(x, y, b, h, left, right, *, reading="geometric"):
    """Corrections of the points of model ``i-1, i`` from the accumulated corrections, (34)–(36).

    ``left`` and ``right`` are the accumulated corrections of pictures ``i-1``
    and ``i`` in the order of ``ACCUMULATED`` (e.g. rows of :func:`accumulate`):
    the three rotations and the corrections ``Δby, Δbz, ΔX`` of the positions of
    the projection centres.  ``x, y`` are in the course frame (row 1 at
    ``y = -d``, :mod:`numphot.conventions`): with ``left = 0`` and ``ΔX = 0`` the
    three formulas are the printed (13), (14), (11), i.e. :func:`numphot.corrections.dx`,
    :func:`~numphot.corrections.dy`, :func:`~numphot.corrections.dh`.

    A two-ray intersection in which both projection centres are moved and both
    pictures turned (tests, sympy) reproduces (35) and (36) exactly as printed.
    For (34) it gives ``Δx = -y Δκ_{i-1} + h (1 + x²/h²) Δφ_{i-1} - xy/h Δω_{i-1}
    - x/h Δbz_{i-1} + ΔX_{i-1} + x/b {…}``: the minus sign belongs to the first
    term only, the square bracket of the transcript ``-[y Δκ_{i-1} + … + ΔX_{i-1}]``
    is an OCR artefact.  Read with the bracket, a rigid tilt of the model would
    bend it.  ``reading="geometric"`` (default) uses the derived form,
    ``reading="transcript"`` the bracket.

    Parameters
    ----------
    x, y : array_like
        Model coordinates (mm), broadcast together.
    b, h : float
        mm.
    left, right : array_like (6,) or dict
        Accumulated ``(dkappa, dphi, domega, dby, dbz, dX)`` of pictures i-1 and i.
    reading : {"geometric", "transcript"}

    Returns
    -------
    dx, dy, dh : ndarray
        mm.

    Examples
    --------
    >>> k = 1e-3                      # pictures i-1 and i turned by the same kappa
    >>> left = [k, 0, 0, 0, 0, 0]; right = [k, 0, 0, 100 * k, 0, 0]
    >>> [np.round(v, 6).tolist() for v in model_point_corrections([50.0], [20.0], 100, 150, left, right)]
    [[-0.02], [0.05], [0.0]]
    """
    if reading not in ("geometric", "transcript"):
        raise ValueError(f"reading must be 'geometric' or 'transcript'; got {reading!r}.")
    b, h = positive_lengths(b=b, h=h)
    x = finite("x", x)
    y = finite("y", y)
    k0, p0, w0, by0, bz0, X0 = _acc(left, "left")
    k1, p1, w1, by1, bz1, X1 = _acc(right, "right")
    dh = (h * y / b * (k1 - k0) + (h**2 + x**2) / b * p0 - (h**2 + (x - b) ** 2) / b * p1
          - x * y / b * w0 + (x - b) * y / b * w1 - x / b * bz0 - (1 - x / b) * bz1 + h / b * (X0 - X1))
    rest = h * (1 + x**2 / h**2) * p0 - x * y / h * w0 - x / h * bz0 + X0
    first = -y * k0 + (rest if reading == "geometric" else -rest)
    dx = first + x / b * (y * (k0 - k1) + (h**2 + (x - b) ** 2) / h * p1 - (h**2 + x**2) / h * p0
                          - (x - b) * y / h * w1 + x * y / h * w0 - (x - b) / h * bz1 + x / h * bz0 + X1 - X0)
    dy = (0.5 * (x * k0 + (x - b) * k1 + x * y / h * p0 + (x - b) * y / h * p1
                 - (1 + y**2 / h**2) * h * w0 - (1 + y**2 / h**2) * h * w1 - y / h * (bz0 + bz1) + by0 + by1)
          - y / h * dh)
    return dx, dy, dh


def _acc(value, name):
    return named_vector(value, ACCUMULATED, name, "six accumulated corrections", batch=False,
                        hint="give finite values or leave the model out")


def affine_misfit(x, y, v):
    """Largest deviation of a correction field ``v(x, y)`` from its best affine fit ``a + b x + c y``.

    Zero when the corrections only move, turn (to first order) or scale the model; anything else
    is a bending of the model.

    Examples
    --------
    >>> x, y = np.meshgrid([0.0, 50.0, 100.0], [-1.0, 1.0])
    >>> float(affine_misfit(x, y, 2 + 3 * x - y)) < 1e-12, round(float(affine_misfit(x, y, x**2)), 1)
    (True, 1666.7)
    """
    x, y, v = (np.ravel(finite(n, a)) for n, a in (("x", x), ("y", y), ("v", v)))
    if not (len(x) == len(y) == len(v)) or len(x) < 4:
        raise ValueError(f"x, y, v must have the same length (at least 4 points); got {len(x)}, {len(y)}, {len(v)}.")
    M = np.column_stack([np.ones_like(x), x, y])
    return float(np.abs(v - M @ np.linalg.lstsq(M, v, rcond=None)[0]).max())


def model_bending(b, d, h, *, reading="geometric", size=1e-3, n_grid=5):
    """How much an error in model 1 bends model (1, 2) when corrected with (34)–(36).

    Each of the five elements of model 1 in turn gets the error ``size`` (mm or rad);
    Bachmann's accumulation (15)–(20) carries it into pictures 1 and 2, and
    (34)–(36) give the corrections of the points of model (1, 2) on an
    ``n_grid`` x ``n_grid`` grid over ``0 <= x <= b``, ``-d <= y <= d``.  Since
    both pictures inherit the error, the model may only move as a whole, so
    the largest deviation of dx, dy, dh from an affine field must be zero.

    Parameters
    ----------
    b, d, h : float
        Base, half width and projection distance (mm).
    reading : {"geometric", "transcript"}
        How (34) is read (see :func:`model_point_corrections`).
    size : float
        The error given to each element (mm or rad).
    n_grid : int
        Points per side of the grid (>= 2).

    Returns
    -------
    dict
        element name -> largest non-affine correction in mm.

    Examples
    --------
    >>> bend = model_bending(92, 92, 150)
    >>> max(bend.values()) < 1e-12
    True
    """
    b, d, h = positive_lengths(b=b, d=d, h=h)
    X, Y = np.meshgrid(np.linspace(0, b, n_grid), np.linspace(-d, d, n_grid))
    out = {}
    for j, name in enumerate(ELEMENTS):
        e = np.zeros((2, 5))
        e[0, j] = size
        left, right = accumulate(e, b, h)
        dx, dy, dh = model_point_corrections(X, Y, b, h, left, right, reading=reading)
        out[name] = max(affine_misfit(X, Y, v) for v in (dx, dy, dh))
    return out


def growth_exponents(n1, n2, b, d, h):
    """Local growth exponents ``log(m(n2)/m(n1)) / log(n2/n1)`` of the standard errors.

    A standard error that grows like ``n**k`` has exponent ``k``; for long strips the angles tend
    to 1/2 (weight numbers linear in ``n``) and ``by, bz, X`` to 3/2 (weight numbers like ``n³``).

    Examples
    --------
    >>> g = growth_exponents(100, 200, 92, 92, 150)
    >>> round(g["dkappa"], 3), round(g["dbz"], 2)
    (0.5, 1.5)
    """
    n1, n2 = _n_models(n1, "n1"), _n_models(n2, "n2")
    if n1 == n2:
        raise ValueError(f"n1 and n2 must differ (a growth between two strip lengths); got n1 = n2 = {n1}.")
    Q = weight_numbers([n1, n2], b, d, h)
    r = math.log(n2 / n1)
    return {q: float(0.5 * math.log(Q[q][1] / Q[q][0]) / r) for q in ACCUMULATED}
