"""Hallert (15)–(36): accumulation along a strip, weight numbers (28)–(33), Monte Carlo, (34)–(36)."""
import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from numphot import accumulation as S
from numphot.parallax import POINTS6

GEOMETRIES = [(100.0, 100.0, 150.0), (92.0, 92.0, 150.0), (90.0, 90.0, 153.0), (72.0, 72.0, 115.0)]


def _loop_15_20(e, b, h, dH):
    """(15)–(20) typed term by term with Python loops (the reference)."""
    N = len(e)
    out = np.zeros((N, 6))
    for n in range(1, N + 1):
        for i in range(1, n + 1):
            by, bz, k, p, w = e[i - 1]
            out[n - 1, 0] += k
            out[n - 1, 1] += p
            out[n - 1, 2] += w
            out[n - 1, 3] += b * (n - i) * k + by
            out[n - 1, 4] += -b * (n - i) * p + bz
            out[n - 1, 5] += (-b * (h / b * (1 + b**2 / h**2) + b / h * (n - i)) * p
                              - b / h * (2 * n - 2 * i + 1) * bz - b / h * (n - i + 1) * dH[i - 1])
    return out


def _loop_21_26(P, b, d, h):
    """(21)–(26) as printed, from the parallaxes of every model (dict per model)."""
    N = len(P)
    out = np.zeros((N, 6))
    for n in range(1, N + 1):
        for i in range(1, n + 1):
            q = P[i - 1]
            kap = q["31"] - q["33"] + q["11"] - q["13"] + q["51"] - q["53"]
            phi = q["51"] - q["53"] - q["11"] + q["13"]
            om = -2 * q["31"] - 2 * q["33"] + q["11"] + q["13"] + q["51"] + q["53"]
            bzp = q["11"] - q["13"] - q["51"] + q["53"]
            out[n - 1, 0] += kap / (3 * b)
            out[n - 1, 1] += h / (2 * d * b) * phi
            out[n - 1, 2] += h / (4 * d**2) * om
            out[n - 1, 3] += (n - i) * kap / 3 + ((3 * h**2 + 2 * d**2) * (q["11"] + q["51"] - 2 * q["31"])
                                                  - 2 * (3 * h**2 + 4 * d**2) * q["33"]
                                                  + (3 * h**2 - 2 * d**2) * (q["13"] + q["53"])) / (12 * d**2)
            out[n - 1, 4] += h / (2 * d) * (n - i) * bzp + h / (2 * d) * (q["53"] - q["13"])
            out[n - 1, 5] += (h / (2 * d) * (h / b * (1 + b**2 / h**2) + b / h * (n - i)) * bzp
                              + b / (2 * d) * (2 * n - 2 * i + 1) * (q["13"] - q["53"]))
    return out


@pytest.mark.parametrize("b,d,h", GEOMETRIES)
def test_vectorized_accumulation_is_15_to_20(b, d, h):
    rng = np.random.default_rng(0)
    e = rng.normal(0, 1e-3, (7, 5)) * [100, 100, 1, 1, 1]
    dH = rng.normal(0, 0.01, 7)
    assert np.allclose(S.accumulate(e, b, h, dH), _loop_15_20(e, b, h, dH))
    # many strips at once
    E = rng.normal(0, 1e-3, (3, 7, 5))
    assert np.allclose(S.accumulate(E, b, h)[1], _loop_15_20(E[1], b, h, np.zeros(7)))


@pytest.mark.parametrize("b,d,h", GEOMETRIES)
def test_21_to_26_are_15_to_20_of_1_to_5(b, d, h):
    rng = np.random.default_rng(1)
    p = rng.normal(0, 0.05, (6, 6))
    P = [dict(zip(POINTS6, row, strict=True)) for row in p]
    assert np.allclose(S.accumulate_parallaxes(p, b, d, h), _loop_21_26(P, b, d, h))
    F = S.parallax_accumulation_matrix(6, b, d, h)
    assert np.allclose(np.einsum("nqik,ik->nq", F, p), _loop_21_26(P, b, d, h))


@settings(max_examples=30, deadline=None)
@given(b=st.floats(60, 160), d=st.floats(60, 160), h=st.floats(60, 250), n=st.integers(1, 40))
def test_printed_weight_numbers_are_propagation(b, d, h, n):
    mine = S.weight_numbers(n, b, d, h)
    printed = S.printed_weight_numbers(n, b, d, h)
    for q in S.ACCUMULATED:
        assert math.isclose(float(mine[q]), float(printed[q]), rel_tol=1e-9), q


def test_weight_number_series_summed_in_closed_form():
    # the general law applied to (15)–(20) with the Qxx of (1)–(5), summed by sympy
    b, d, h, n, i = sp.symbols("b d h n i", positive=True)
    Qkk, Qpp, Qww = 2 / (3 * b**2), h**2 / (b**2 * d**2), 3 * h**2 / (4 * d**4)
    Qyy = sp.Rational(2, 3) + h**2 / d**2 + 3 * h**4 / (4 * d**4)
    Qzz, Qky, Qpz = h**2 / (2 * d**2), 1 / (3 * b), -h**2 / (2 * b * d**2)
    k = n - i
    mH2 = h**2 / (2 * b**2)
    a = -b * (h / b * (1 + b**2 / h**2) + b / h * k)
    c = -b / h * (2 * k + 1)
    terms = {
        "dkappa": Qkk, "dphi": Qpp, "domega": Qww,
        "dby": (b * k) ** 2 * Qkk + 2 * b * k * Qky + Qyy,
        "dbz": (b * k) ** 2 * Qpp - 2 * b * k * Qpz + Qzz,
        "dX": a**2 * Qpp + 2 * a * c * Qpz + c**2 * Qzz + (b / h * (k + 1)) ** 2 * mH2,
    }
    printed = {
        "dkappa": 2 * n / (3 * b**2), "dphi": h**2 * n / (b**2 * d**2), "domega": 3 * h**2 * n / (4 * d**4),
        "dby": (2 * n - 1) * (n - 1) * n / 9 + n * (9 * h**4 + 8 * d**4 + 12 * h**2 * d**2) / (12 * d**4)
        + (n - 1) * n / 3,
        "dbz": h**2 / d**2 * ((2 * n - 1) * (n - 1) * n / 6 + n / 2 + (n - 1) * n / 2),
        "dX": (h**4 / (b**2 * d**2) * (1 + b**2 / h**2) ** 2 * n - h**2 / d**2 * (1 + b**2 / h**2) * n
               + b**2 / (6 * d**2) * (2 * n**2 + 1) * n + (2 * n + 1) * (n + 1) * n / 12),
    }
    for q, term in terms.items():
        total = sp.summation(sp.expand(term), (i, 1, n))
        assert sp.simplify(total - printed[q]) == 0, q


def test_correlation_numbers_matter():
    # leaving out Q_kappa,by and Q_phi,bz would give too small errors of Δby and Δbz
    n = np.arange(2, 11)
    full = S.weight_numbers(n, 92, 92, 150)
    diag = S.weight_numbers_without_correlation(n, 92, 92, 150)
    assert np.all(diag["dbz"] < 0.9 * full["dbz"])
    assert np.all(diag["dby"] < full["dby"])
    assert np.allclose(diag["dkappa"], full["dkappa"])


@pytest.mark.parametrize("b,d,h", GEOMETRIES[:2])
def test_monte_carlo_agrees_with_weight_numbers(b, d, h):
    sim = S.simulate_strip_corrections(10, b, d, h, mu=0.02, trials=20000, seed=0)
    assert sim.max_relative_difference < 0.05
    assert list(sim.n) == list(range(1, 11))
    # the expected values are mu sqrt(printed) as well
    P = S.printed_weight_numbers(sim.n, b, d, h)
    assert np.allclose(sim.expected["dX"], 0.02 * np.sqrt(P["dX"]))


def test_growth_with_strip_length():
    n = np.array([10, 20])
    Q = S.weight_numbers(n, 92, 92, 150)
    # angles grow like n (standard error like sqrt n); dby, dbz like n³ (std like n^1.5)
    assert math.isclose(Q["dkappa"][1] / Q["dkappa"][0], 2.0)
    assert 6 < Q["dbz"][1] / Q["dbz"][0] < 8
    assert 6 < Q["dX"][1] / Q["dX"][0] < 8


def test_m_H_is_27():
    assert math.isclose(S.m_H(92, 150, 0.02), 150 * 0.02 / (92 * math.sqrt(2)))


def test_34_to_36_from_two_ray_intersection():
    # both projection centres moved, both pictures turned; signs as the printed (11)–(14)
    x, y, b, h, e = sp.symbols("x y b h e", real=True)
    syms = sp.symbols("w0 p0 k0 X0 Y0 Z0 w1 p1 k1 X1 Y1 Z1", real=True)
    w0, p0, k0, X0, Y0, Z0, w1, p1, k1, X1, Y1, Z1 = syms
    P = sp.Matrix([x, y, 0])

    def ray(O, th, D):
        r = P - O
        return O + D, r + sp.Matrix(th).cross(r)

    A1, r1 = ray(sp.Matrix([0, 0, h]), [w0, p0, k0], sp.Matrix([X0, Y0, Z0]))
    A2, r2 = ray(sp.Matrix([b, 0, h]), [w1, p1, k1], sp.Matrix([X1, Y1, Z1]))
    s, t = sp.symbols("s t")
    sol = sp.solve([(A1 + s * r1 - A2 - t * r2)[j] for j in (0, 2)], [s, t], dict=True)[0]
    Q1, Q2 = (A1 + s * r1).subs(sol), (A2 + t * r2).subs(sol)
    lin = lambda f: sp.expand(sp.simplify(sp.diff(f.subs({v: e * v for v in syms}), e).subs(e, 0)))
    geo = {"dx": lin(Q1[0]), "dy": lin((Q1[1] + Q2[1]) / 2), "dh": lin(Q1[2])}
    # printed convention: kappa as is, phi, omega, bz reversed, by and X as is
    vals = {"x": 37.0, "y": -23.0, "b": 100.0, "h": 150.0}
    rng = np.random.default_rng(5)
    left, right = rng.normal(0, 1e-3, 6) * [1, 1, 1, 100, 100, 100], rng.normal(0, 1e-3, 6) * [1, 1, 1, 100, 100, 100]
    phys = {k0: left[0], p0: -left[1], w0: -left[2], Y0: left[3], Z0: -left[4], X0: left[5],
            k1: right[0], p1: -right[1], w1: -right[2], Y1: right[3], Z1: -right[4], X1: right[5]}
    subs = {x: vals["x"], y: vals["y"], b: vals["b"], h: vals["h"], **phys}
    got = dict(zip(("dx", "dy", "dh"), S.model_point_corrections(vals["x"], vals["y"], 100.0, 150.0, left, right), strict=True))
    for key in geo:
        assert math.isclose(float(geo[key].subs(subs)), float(got[key]), rel_tol=1e-9, abs_tol=1e-12), key
    bad = S.model_point_corrections(vals["x"], vals["y"], 100.0, 150.0, left, right, reading="transcript")
    assert not math.isclose(float(geo["dx"].subs(subs)), float(bad[0]), rel_tol=1e-3)
    assert math.isclose(float(geo["dh"].subs(subs)), float(bad[2]), rel_tol=1e-9)


@pytest.mark.parametrize("j", range(5))
def test_an_error_in_model_1_moves_model_1_2_as_a_whole(j):
    # errors of model 1 are inherited by both pictures of model (1, 2): its corrections are affine
    b, d, h = 92.0, 92.0, 150.0
    e = np.zeros((2, 5))
    e[0, j] = 1e-3
    acc = S.accumulate(e, b, h)
    X, Y = np.meshgrid(np.linspace(0, b, 5), np.linspace(-d, d, 3))
    M = np.column_stack([np.ones(X.size), X.ravel(), Y.ravel()])
    for v in S.model_point_corrections(X, Y, b, h, acc[0], acc[1]):
        fit = M @ np.linalg.lstsq(M, v.ravel(), rcond=None)[0]
        assert np.abs(v.ravel() - fit).max() < 1e-12


def test_bad_input_messages():
    with pytest.raises(ValueError, match="whole number"):
        S.accumulation_matrix(0, 100, 150)
    with pytest.raises(ValueError, match=r"\(\.\.\., n_models, 5\)"):
        S.accumulate(np.zeros(5), 100, 150)
    with pytest.raises(ValueError, match="one value per model"):
        S.accumulate(np.zeros((3, 5)), 100, 150, dH=np.zeros(2))
    with pytest.raises(ValueError, match="NaN or inf"):
        S.accumulate_parallaxes(np.full((2, 6), np.nan), 100, 100, 150)
    with pytest.raises(ValueError, match="n must be a whole number"):
        S.weight_numbers(0, 100, 100, 150)
    with pytest.raises(ValueError, match="trials"):
        S.simulate_strip_corrections(3, 100, 100, 150, 0.02, trials=10)
    with pytest.raises(ValueError, match="mu must be"):
        S.simulate_strip_corrections(3, 100, 100, 150, 0.0)
    with pytest.raises(ValueError, match="reading"):
        S.model_point_corrections(0.0, 0.0, 100, 150, np.zeros(6), np.zeros(6), reading="other")
    with pytest.raises(ValueError, match="six accumulated"):
        S.model_point_corrections(0.0, 0.0, 100, 150, np.zeros(5), np.zeros(6))
    with pytest.raises(ValueError, match="positive finite length"):
        S.printed_weight_numbers(2, 100, -1, 150)
