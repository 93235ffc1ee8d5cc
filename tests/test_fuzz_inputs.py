"""Fuzzing the public functions of the blunder, significance, tolerance, experiment, layout and
parallax modules with good and bad arguments mixed (derandomized hypothesis, tests/conftest.py).

Each call must either return finite numbers (``inf`` only where the docstring says so: the
minimal detectable blunder of an unchecked observation) or raise ValueError/TypeError whose
message names one of the arguments -- never a numpy error from deep inside, never NaN.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from numphot import blunder_tables, blunders, experiments, layouts, parallax, significance, tolerances
from numphot.adjust import adjust
from numphot.data import hallert_dataset

NAMES_E, Q_E = experiments.layout_qvv("E")
XY_E = experiments.layout_points("E")[1]
T8 = np.arange(8.0)
A8 = np.column_stack([np.ones(8), T8])
L8 = 0.5 * T8 + np.array([0.01, -0.01, 0.0, 0.01, 0.0, -0.01, 0.01, 0.0]) + 0.08 * np.eye(8)[3]
ADJ = adjust(A8, L8)
P6 = {n: hallert_dataset("A", "Dowdy").parallaxes()[n] for n in parallax.POINTS6}


def _bad_q(kind):
    Q = Q_E.copy()
    if kind == "inf":
        Q[2, 2] = np.inf
    elif kind == "nan":
        Q[0, 1] = Q[1, 0] = np.nan
    elif kind == "negdiag":
        Q[3, 3] = -0.2
    elif kind == "zerodiag":
        Q[4, :] = Q[:, 4] = 0.0
    elif kind == "nonpsd":
        Q = Q - 0.5 * np.eye(len(Q))
    elif kind == "shape":
        Q = Q[:5]
    return Q


QVV = st.sampled_from(["ok", "ok", "inf", "nan", "negdiag", "zerodiag", "nonpsd", "shape"]).map(
    lambda k: Q_E if k == "ok" else _bad_q(k))
PROB = st.sampled_from([0.05, 0.001, 0.8, 0.0, 1.0, 2.0, -0.1, math.nan, math.inf, "0.05x", None, True])
POS = st.sampled_from([0.01, 1.0, 152.0, 0.0, -0.01, math.nan, math.inf, "a", None])
INT = st.sampled_from([1, 2, 3, 5, 0, -1, 2.5, 3.0, math.nan, "3", None, True])
TIES = st.sampled_from(["share", "mistake", "first", "coin", None, 1])
V8 = st.sampled_from(["ok", "nan", "shape"]).map(
    lambda k: {"ok": L8 * 0.01, "nan": np.r_[np.nan, L8[1:]], "shape": L8[:5]}[k])


def _finite(value, allow_inf=False):
    """True if every number reachable in ``value`` is finite (or inf where allowed)."""
    if value is None or isinstance(value, (str, bool)):
        return True
    if isinstance(value, dict):
        return all(_finite(v, allow_inf) for v in value.values())
    if isinstance(value, (list, tuple)):
        return all(_finite(v, allow_inf) for v in value)
    if dataclasses.is_dataclass(value):
        return all(_finite(getattr(value, f.name), allow_inf) for f in dataclasses.fields(value)
                   if f.name not in ("adjustment", "names", "messages", "groups", "Delta", "rest"))
    if isinstance(value, (int, float, np.number, np.ndarray)):
        a = np.asarray(value)
        if a.dtype.kind not in "fc":
            return True
        return bool(np.all(~np.isnan(a) & (np.isfinite(a) | allow_inf)))
    return True


def _check(call, argnames, allow_inf=False):
    try:
        out = call()
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        assert any(name in msg for name in argnames), f"message does not name an argument {argnames}: {msg!r}"
        return None
    assert _finite(out, allow_inf), f"non-finite output {out!r}"
    return out


FUZZ = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(v=V8, Q=QVV)
def test_residual_forms_and_indicators(v, Q):
    for f in (blunders.scaled_residuals_batch, blunders.leave_one_out_residuals_batch, blunders.indicate_batch):
        _check(lambda f=f: f(v, Q), ("v", "Qvv"))


@FUZZ
@given(Q=QVV, sigma=POS, alpha=PROB, beta=PROB, k=POS, baarda=st.booleans())
def test_minimal_detectable_blunder(Q, sigma, alpha, beta, k, baarda):
    kw = dict(alpha=alpha, beta=beta) if baarda else dict(k=k)
    _check(lambda: significance.minimal_detectable_blunder(Q, sigma, **kw), ("Qvv", "sigma", "alpha", "beta", "k"),
           allow_inf=True)


@FUZZ
@given(sigma0=st.sampled_from([0.01, 0.0, [0.01, 0.02], -0.01, math.nan, "x"]), sigma=POS, r=INT, alpha=PROB)
def test_f_test(sigma0, sigma, r, alpha):
    _check(lambda: significance.f_test_sigma0(sigma0, sigma, r, alpha=alpha), ("sigma0", "sigma", "r", "alpha"))


@FUZZ
@given(alpha=PROB, beta=PROB, sigma=POS, k_max=INT)
def test_tests_on_an_adjustment(alpha, beta, sigma, k_max):
    _check(lambda: significance.baarda_delta0(alpha, beta), ("alpha", "beta"))
    _check(lambda: significance.w_test(ADJ, sigma, alpha=alpha, beta=beta), ("sigma", "alpha", "beta"))
    _check(lambda: significance.stefanovic(ADJ, sigma, k_max=k_max, alpha=alpha), ("sigma", "k_max", "alpha", "k ="))


@FUZZ
@given(P=st.sampled_from([None, np.ones(8), np.full(8, 2.0), np.r_[0.0, np.ones(7)], np.r_[-1.0, np.ones(7)],
                          np.r_[np.nan, np.ones(7)], np.r_[np.inf, np.ones(7)], np.diag(np.ones(8)),
                          np.diag(np.r_[np.inf, np.ones(7)]), np.ones(5)]),
       delta=POS, max_excluded=st.sampled_from([None, 0, 1, 3, -1, 2.5, "2", math.nan]))
def test_error_and_trial(P, delta, max_excluded):
    _check(lambda: blunders.error_and_trial(A8, L8, P, delta=delta, max_excluded=max_excluded),
           ("P", "weights", "delta", "max_excluded"))


@FUZZ
@given(t=POS, M=st.sampled_from([10000, 1000, [2000, 18000], 0, -5, math.nan]), c=POS, p=POS)
def test_tolerances(t, M, c, p):
    _check(lambda: tolerances.tolerance_relative_orientation(t), ("t",))
    _check(lambda: tolerances.mu_xy(t, M), ("t", "M"))
    _check(lambda: tolerances.mu_z(t, c, p), ("t", "c", "p"))


@FUZZ
@given(k=st.sampled_from([0, 2, 15, 16, -1, math.nan]), n=st.sampled_from([15, 1, 0, -3]), confidence=PROB)
def test_wilson_interval(k, n, confidence):
    _check(lambda: experiments.wilson_interval(k, n, confidence), ("successes", "n", "confidence"))


@FUZZ
@given(Q=QVV, ties=TIES)
def test_asymptotic_mistake_rates(Q, ties):
    _check(lambda: experiments.asymptotic_mistake_rates(Q, ties=ties), ("Qvv", "ties"))


@settings(max_examples=25, deadline=None)
@given(layout=st.sampled_from(["E", "C", "G", 3]), trials=INT, alpha=PROB, ties=TIES,
       sizes=st.sampled_from([(5,), (3, 10), (), (math.nan,)]))
def test_location_experiment(layout, trials, alpha, ties, sizes):
    _check(lambda: experiments.location_experiment(layout, sizes, trials, model="linear", alpha=alpha, ties=ties),
           ("layout", "trials", "alpha", "ties", "blunders"))


@settings(max_examples=25, deadline=None)
@given(point=st.sampled_from(["2010", "1011", "3030"]), blunder=st.sampled_from([0.05, 8, math.nan, "x"]),
       sigma=POS, unit=st.sampled_from(["mm", "sigma", "cm"]), alpha=PROB)
def test_blunder_table(point, blunder, sigma, unit, alpha):
    _check(lambda: blunder_tables.blunder_table("E", point, blunder, sigma=sigma, unit=unit, model="linear",
                                                alpha=alpha),
           ("point", "blunder", "sigma", "unit", "alpha"))


@FUZZ
@given(Q=QVV, sigma=st.sampled_from([0.01, 0.0, -0.01, math.nan, math.inf, "s"]),
       n_sim=st.sampled_from([10, 1, 0, -2, 2.5, "9"]))
def test_simulate_residuals(Q, sigma, n_sim):
    _check(lambda: layouts.simulate_residuals(Q, sigma, n_sim), ("Qvv", "sigma", "n_sim"))


@FUZZ
@given(sigma=st.sampled_from([0.01, 0.0, -0.01, math.nan]),
       blunder=st.sampled_from([None, (0, 0.05), (99, 0.05), (1.5, 0.05), (0, math.nan), "x"]))
def test_simulate_parallaxes(sigma, blunder):
    _check(lambda: layouts.simulate_parallaxes(XY_E, sigma=sigma, blunder=blunder), ("sigma", "blunder"))


@FUZZ
@given(extra=st.sampled_from([{}, {"22": 0.4}, {"99": 1.0}, {"11a": 0.3}, {"53": math.nan}, {"31": "x"}]),
       b=POS, h=POS)
def test_hallert_orientation(extra, b, h):
    p = {**P6, **extra}
    names = ("parallax", "point", "b", "h", "d")
    _check(lambda: parallax.relative_orientation(p, b, 100.0, h), names)
    _check(lambda: parallax.six_point_solution(p, b, 100.0, h), names)


@pytest.mark.parametrize("name", ["99", "11a"])
def test_unknown_point_names_are_refused(name):
    with pytest.raises(ValueError, match=name):
        parallax.six_point_solution({**P6, name: 0.1}, 100, 100, 150)
    with pytest.raises(ValueError, match=name):
        parallax.relative_orientation({**P6, name: 0.1}, 100, 100, 150)


def test_bad_weights_are_reported_as_weights():
    with pytest.raises(ValueError, match="weights P must be positive"):
        blunders.error_and_trial(A8, L8, np.r_[-1.0, np.ones(7)], delta=0.03)
    with pytest.raises(ValueError, match="max_excluded must be at least 0"):
        blunders.error_and_trial(A8, L8, delta=0.03, max_excluded=-1)


@pytest.mark.parametrize("call, match", [
    (lambda: significance.f_test_sigma0(0.01, 0.01, 2.5), "r must be a whole number"),
    (lambda: significance.w_test(ADJ, 0.01, alpha=2), "alpha must lie strictly between 0 and 1"),
    (lambda: experiments.asymptotic_mistake_rates(Q_E, ties="coin"), "ties must be"),
    (lambda: significance.minimal_detectable_blunder(_bad_q("inf"), 0.01), "Qvv has a non-finite entry"),
    (lambda: blunders.scaled_residuals_batch(np.ones(8), _bad_q("negdiag")), "negative diagonal"),
    (lambda: layouts.simulate_residuals(_bad_q("nonpsd"), 0.01), "positive semi-definite"),
    (lambda: layouts.simulate_residuals(Q_E, -0.01), "sigma must be a finite standard error"),
])
def test_the_issue_examples(call, match):
    with pytest.raises(ValueError, match=match):
        call()
