"""One relative orientation with one blunder, laid out like Molnár's tables 2.2-2.5, 2.7, 2.8.

:func:`blunder_table` orients one simulated normal-case pair with one distorted
``y''`` and tabulates ``v``, ``sqrt(q_ii)``, ``v_bar`` (2.4) and ``v_minus``
(2.6) with the indicators (2.13), (2.15), (2.16) and the F test;
:func:`printed_table` re-creates a printed table (the printed values are data:
:func:`numphot.data.printed_tables`) and :func:`indication_frequencies`
repeats its experiment many times.  HTML rendering is in :mod:`numphot.plots.blunders`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from numphot.orientation import relative_orientation
from numphot.orientation_batch import relative_orientation_batch
from numphot.stereogram import observation_equations
from numphot._validate import positive, seed_arg
from numphot.adjust import Adjustment, adjust
from numphot.blunders import INDICATORS, TIE_RTOL, _check_adjustment, _check_ties, _integer, indicate
from numphot.data import printed_tables
from numphot.experiments import C_MM, _check_layout, _layout, _point_index, normal_case_pair
from numphot.significance import FTest, f_test_sigma0

__all__ = [
    "BlunderTable",
    "orientation_adjustment",
    "blunder_table",
    "table_rows",
    "printed_table",
    "indication_frequencies",
]


@dataclass
class BlunderTable:
    """One relative orientation with one blunder, laid out like Molnár's tables 2.2-2.5, 2.7, 2.8.

    Attributes
    ----------
    layout, point : str
        Layout and distorted point.
    blunder : float
        Blunder in mm.
    names : tuple of str
    v, sqrt_q, v_bar, v_minus : ndarray (n,)
        Residuals (mm), ``sqrt(q_ii)``, scaled (2.4) and leave-one-out (2.6) residuals (mm).
    sigma, sigma0 : float
        A-priori and a-posteriori standard error (mm).
    f_test : FTest
    indicated : dict
        indicator -> name of the point it points at.
    adjustment : numphot.adjust.Adjustment
        The (last linearization of the) orientation, for further tests
        (:func:`w_test`, :func:`stefanovic`).
    """

    layout: str
    point: str
    blunder: float
    names: tuple
    v: np.ndarray
    sqrt_q: np.ndarray
    v_bar: np.ndarray
    v_minus: np.ndarray
    sigma: float
    sigma0: float
    f_test: FTest
    indicated: dict
    adjustment: Adjustment | None = None

    @property
    def rows(self):
        """List of dict rows: N, v, sqrt_q, v_bar, v_minus, distorted, marks (indicators pointing here)."""
        return table_rows(self, distorted=(self.point,))


def table_rows(table, distorted):
    """Rows of a blunder table as dicts: N, v, sqrt_q, v_bar, v_minus, distorted, marks.

    ``table`` has ``names``, ``v``, ``sqrt_q``, ``v_bar``, ``v_minus`` and ``indicated``
    (indicator -> point name); ``distorted`` are the names of the blundered points;
    ``marks`` lists the indicators that point at a row.

    Examples
    --------
    >>> t = blunder_table("E", "2010", 8, unit="sigma", seed=0, model="linear")
    >>> rows = table_rows(t, ("2010",))
    >>> len(rows), rows[0]["N"], sorted(rows[0])
    (8, '1010', ['N', 'distorted', 'marks', 'sqrt_q', 'v', 'v_bar', 'v_minus'])
    """
    if not all(hasattr(table, a) for a in ("names", "v", "sqrt_q", "v_bar", "v_minus", "indicated")):
        raise TypeError(f"table must be a BlunderTable (blunder_table, printed_table); got {type(table).__name__}.")
    if isinstance(distorted, (bool, np.bool_, int, float, complex)) or distorted is None:
        raise TypeError(f"distorted must be a sequence of point names; got {distorted!r}.")
    distorted = {str(d) for d in ((distorted,) if isinstance(distorted, str) else distorted)}
    return [dict(N=nm, v=float(table.v[i]), sqrt_q=float(table.sqrt_q[i]), v_bar=float(table.v_bar[i]),
                 v_minus=float(table.v_minus[i]), distorted=nm in distorted,
                 marks=[k for k in INDICATORS if table.indicated[k] == nm])
            for i, nm in enumerate(table.names)]


def _printed(table_id):
    tables = printed_tables()
    if table_id not in tables:
        raise ValueError(f"unknown table_id {table_id!r}; choose one of {', '.join(tables)}.")
    return tables[table_id]


def orientation_adjustment(left, right, c):
    """The relative orientation of one pair (least squares of (1.9), linearized as (1.21)): its Adjustment at the solution.

    Parameters
    ----------
    left, right : array_like (n, 2)
        Image coordinates (mm).
    c : float
        Principal distance (mm).

    Returns
    -------
    numphot.adjust.Adjustment

    Examples
    --------
    >>> names, left, right = normal_case_pair("E", sigma=0.01, seed=0)
    >>> orientation_adjustment(left, right, 152.0).r
    3
    """
    return relative_orientation(left, right, c).adjustment


def blunder_table(layout, point, blunder, *, sigma=0.01, seed=0, unit="mm", drop=(), model="nonlinear",
                  noise_on_blunder=True, alpha=0.05, b=90.0, d=90.0) -> BlunderTable:
    """Orient one simulated pair with one blunder and tabulate v, sqrt(q_ii), v_bar, v_minus (tables 2.2-2.8).

    Parameters
    ----------
    layout : str
        Point distribution.
    point : str
        Point whose right-image y'' is distorted.
    blunder : float
        Size of the blunder, in mm or in sigma (see ``unit``).
    sigma : float
        Standard error of the y'' errors (mm).
    seed : int
        Noise seed.
    unit : {'mm', 'sigma'}
    drop : sequence of str
        Points of the layout to leave out (Table 2.3 uses "E" without 1011, 1051).
    model : {'nonlinear', 'linear'}
        'nonlinear': :func:`numphot.orientation.relative_orientation`;
        'linear': one step of (1.21) from the true normal case.
    noise_on_blunder : bool
        Whether the distorted point also gets a normal error (tables 2.2-2.5: yes).
    alpha : float
        Level of the F test of sigma0.
    b, d : float

    Returns
    -------
    BlunderTable

    Examples
    --------
    >>> t = blunder_table("E", "2010", 8, unit="sigma", seed=0, model="linear")
    >>> t.sqrt_q.round(2)[:3], round(t.blunder, 3)
    (array([0.49, 0.56, 0.5 ]), 0.08)
    >>> t.indicated        # max|v| is drawn to 1011, whose q_ij with 2010 exceeds q_jj
    {'max_abs_scaled': '2010', 'max_abs_loo': '2010', 'max_abs_v': '1011'}
    """
    if unit not in ("mm", "sigma"):
        raise ValueError(f"unit must be 'mm' or 'sigma'; got {unit!r}.")
    if model not in ("nonlinear", "linear"):
        raise ValueError(f"model must be 'nonlinear' or 'linear'; got {model!r}.")
    sigma = positive(sigma, "sigma")
    try:
        blunder = float(blunder)
    except (TypeError, ValueError):
        raise ValueError(f"the blunder must be a number; got {blunder!r}.") from None
    if not np.isfinite(blunder):
        raise ValueError(f"the blunder must be finite; got {blunder!r}.")
    blunder_mm = blunder * sigma if unit == "sigma" else blunder
    _check_layout(layout)
    names, left, right = normal_case_pair(layout, sigma=sigma, seed=seed, point=point, blunder=blunder_mm,
                                          noise_on_blunder=noise_on_blunder, b=b, d=d)
    keep = np.array([nm not in drop for nm in names])
    for nm in drop:
        _point_index(names, nm, layout)
    if str(point) in drop:
        raise ValueError(f"point '{point}' is distorted but also dropped; choose another point.")
    names = tuple(nm for nm in names if nm not in drop)
    left, right = left[keep], right[keep]
    c = C_MM
    if model == "nonlinear":
        adj = orientation_adjustment(left, right, c)
    else:
        A, l = observation_equations(left, right, c)  # (1.21) at omega = phi = kappa = 0
        adj = adjust(A, l)
    _check_adjustment(adj)
    q = np.diag(adj.Qvv)
    idx = indicate(adj)
    ft = f_test_sigma0(adj.sigma0, sigma, adj.r, alpha=alpha)
    return BlunderTable(layout, str(point), blunder_mm, names, adj.v.copy(), np.sqrt(q), adj.scaled_residuals.copy(),
                        adj.leave_one_out_residuals(), sigma, adj.sigma0, ft,
                        {k: names[i] for k, i in idx.items()}, adj)


def printed_table(table_id, *, seed=0, model="nonlinear"):
    """Re-create one of Molnár's tables 2.2-2.5, 2.7, 2.8 with new random errors.

    The layout, distorted point and blunder are those of the paper (see
    :func:`numphot.data.printed_tables`), ``sigma = 0.01`` mm, every y'' with a normal error.

    Parameters
    ----------
    table_id : {'2.2', '2.3', '2.4', '2.5', '2.7', '2.8'}
    seed : int
    model : {'nonlinear', 'linear'}

    Returns
    -------
    BlunderTable

    Examples
    --------
    >>> t = printed_table("2.7", seed=1)
    >>> t.layout, t.point, t.blunder, len(t.names)
    ('C', '1010', 0.1, 10)
    """
    p = _printed(table_id)
    return blunder_table(p["layout"], p["point"], p["blunder"], sigma=0.01, seed=seed,
                         drop=p.get("drop", ()), model=model)


def indication_frequencies(table_id, *, trials=1000, seed=0, ties="share"):
    """How often each point is indicated when a printed table's experiment is repeated.

    The experiment of :func:`printed_table` (layout, point, blunder of the
    paper; sigma = 0.01 mm on every y'') is repeated ``trials`` times with the
    batched nonlinear orientation.

    Parameters
    ----------
    table_id : str
    trials : int
    seed : int
    ties : {'share', 'mistake', 'first'}
        A tie among k points gives each 1/k (share), or goes to numpy's argmax.

    Returns
    -------
    dict
        indicator -> {point name: fraction of the trials}.

    Examples
    --------
    >>> f = indication_frequencies("2.4", trials=200)
    >>> max(f["max_abs_scaled"], key=f["max_abs_scaled"].get)
    '1010'
    """
    p = _printed(table_id)
    _check_ties(ties)
    trials = _integer(trials, "trials")
    if not 1 <= trials <= 10 ** 6:
        raise ValueError(f"trials must be a positive integer (at most 1000000); got {trials}.")
    names, xy = _layout(p["layout"])
    keep = np.array([nm not in p.get("drop", ()) for nm in names])
    names = tuple(nm for nm, k in zip(names, keep, strict=True) if k)
    xy = xy[keep]
    n = len(names)
    j = names.index(p["point"])
    rng = np.random.default_rng(seed_arg(seed))
    left = np.broadcast_to(xy, (trials, n, 2))
    right = (left - np.array([90.0, 0.0])).copy()
    right[..., 1] += rng.normal(0.0, 0.01, (trials, n))
    right[:, j, 1] += p["blunder"]
    res = relative_orientation_batch(left, right, C_MM, starts=("initial", "linear"))   # the truth is the start
    q = np.diagonal(res.Qvv, axis1=1, axis2=2)
    values = {"max_abs_scaled": res.v / np.sqrt(q), "max_abs_loo": res.v / q, "max_abs_v": res.v}
    out = {}
    for k in INDICATORS:
        a = np.abs(values[k])
        if ties == "first":
            w = np.eye(n)[np.argmax(a, axis=1)]
        else:
            top = a >= a.max(axis=1, keepdims=True) * (1 - TIE_RTOL)
            w = top / top.sum(axis=1, keepdims=True)
        out[k] = dict(zip(names, (w.sum(axis=0) / trials).tolist(), strict=True))
    return out

