"""Tests of numphot.blunders: indicators (2.13)/(2.15)/(2.16), strategies of 2.2.2,
Baarda/F tests, tolerances of 2.2.3.2, Table 2.6 and the example tables 2.2-2.8."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy import stats

from numphot import blunder_tables, experiments, significance, tolerances
from numphot import blunders as B
from numphot.data import printed_table_2_6, printed_tables
from numphot.adjust import adjust
from numphot.layouts import molnar, printed_sqrt_qii
from numphot.plots.blunders import blunder_table_html
from numphot.orientation import relative_orientation
from numphot.orientation_batch import relative_orientation_batch


# ----------------------------------------------------------------------------- helpers
def random_problem(seed, n=9, u=3):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, u))
    l = rng.normal(size=n)
    return A, l


def line(n=8, blunders=(), seed=0, sigma=0.01):
    t = np.arange(float(n))
    A = np.column_stack([np.ones(n), t])
    rng = np.random.default_rng(seed)
    l = 1.0 + 0.5 * t + rng.normal(0.0, sigma, n)
    for i, size in blunders:
        l[i] += size
    return A, l


# ----------------------------------------------------------------------------- residual forms
@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.integers(7, 12), st.integers(1, 4))
def test_batched_forms_equal_adjustment(seed, n, u):
    """(2.4) and (2.6) of the batch functions equal those of numphot.adjust, for any model."""
    adjs = [adjust(*random_problem(seed + k, n, u)) for k in range(3)]
    v = np.stack([a.v for a in adjs])
    Q = np.stack([a.Qvv for a in adjs])
    np.testing.assert_allclose(B.scaled_residuals_batch(v, Q), np.stack([a.scaled_residuals for a in adjs]))
    np.testing.assert_allclose(
        B.leave_one_out_residuals_batch(v, Q), np.stack([a.leave_one_out_residuals() for a in adjs])
    )
    ind = B.indicate_batch(v, Q)
    for m, a in enumerate(adjs):
        assert {k: int(val[m]) for k, val in ind.items()} == B.indicate(a)


def test_leave_one_out_is_the_discrepancy_without_the_point():
    """(2.6)/(2.8): v / q_ii equals A_i x_(i) - l_i of the adjustment without point i."""
    A, l = random_problem(3, n=10, u=4)
    a = adjust(A, l)
    vm = B.leave_one_out_residuals_batch(a.v, a.Qvv)
    for i in range(10):
        keep = np.arange(10) != i
        x_i = adjust(A[keep], l[keep]).x
        assert vm[i] == pytest.approx(A[i] @ x_i - l[i], rel=1e-9)


def test_scaled_residual_maximum_is_at_the_blunder_for_large_blunders():
    """(2.20) |q_ij| <= sqrt(q_ii q_jj): v = nabla Qvv[:, j] has its largest |v_bar| at j."""
    names, Q = experiments.layout_qvv("B")
    for j in range(len(names)):
        assert B.max_abs_scaled_batch(Q[:, j], Q) == j


def test_batch_input_errors():
    Q = np.diag([0.5, 0.5, 0.0])
    with pytest.raises(ValueError, match="q_ii = 0 for residual 2"):
        B.scaled_residuals_batch([0.1, 0.2, 0.0], Q)
    with pytest.raises(ValueError, match="Qvv must have shape"):
        B.scaled_residuals_batch([[0.1, 0.2]], np.eye(3))
    with pytest.raises(ValueError, match="non-finite value"):
        B.max_abs_v_batch([[0.1, np.nan]])
    with pytest.raises(ValueError, match=r"v must have shape \(m, n\)"):
        B.max_abs_v_batch(np.zeros((2, 2, 2)))


def test_indicators_refuse_unchecked_adjustments():
    A = np.column_stack([np.ones(3), np.arange(3.0)])
    with pytest.warns(UserWarning):
        a = adjust(A[:2], np.array([1.0, 2.0]))
    with pytest.raises(ValueError, match="no redundancy"):
        B.max_abs_scaled(a)
    with pytest.raises(ValueError, match="adjustment must be a numphot.adjust.Adjustment"):
        B.max_abs_v(np.zeros(3))


def test_end_point_misleads_leave_one_out():
    """A blunder in an inner point of a line: v_bar finds it, v_minus is drawn to the weak end point."""
    A = np.column_stack([np.ones(5), np.arange(5.0)])
    a = adjust(A, np.array([0.0, 1.0, 2.0, 3.5, 4.0]))
    assert B.indicate(a) == {"max_abs_scaled": 3, "max_abs_loo": 4, "max_abs_v": 3}


# ----------------------------------------------------------------------------- error and trial
def test_error_and_trial_one_blunder():
    A, l = line(10, blunders=[(6, 0.12)], seed=4)
    res = B.error_and_trial(A, l, delta=0.03, names=[f"p{i}" for i in range(10)])
    assert res.excluded == [6] and res.excluded_names == ["p6"]
    assert res.located and not res.readmitted
    assert res.accepted.sum() == 9
    np.testing.assert_allclose(res.adjustment.x, adjust(np.delete(A, 6, 0), np.delete(l, 6)).x)


def test_error_and_trial_readmits_a_good_point():
    """Two blunders (rows 0 and 8) first push out the good end point 9; the last solution takes it back."""
    t = np.arange(10.0)
    A = np.column_stack([np.ones(10), t, t**2])
    rng = np.random.default_rng(80)
    l = A @ [1, 0.5, 0.01] + rng.normal(0, 0.01, 10)
    i, j = rng.choice(10, 2, replace=False)
    l[i] += 0.08
    l[j] += 0.07
    res = B.error_and_trial(A, l, delta=0.03)
    assert (i, j) == (0, 8)
    assert [s[0] for s in res.steps] == [9, 0, 8]
    assert res.readmitted == [9] and res.excluded == [0, 8]
    assert res.test_values[9] < 0.03 < res.test_values[0]
    assert res.accepted.tolist() == [False] + [True] * 7 + [False, True]


def test_error_and_trial_stops_when_redundancy_is_exhausted():
    A, l = line(4, blunders=[(1, 0.2), (2, -0.2)], seed=1)
    res = B.error_and_trial(A, l, delta=0.01)
    assert not res.located
    assert "too small to locate" in res.message


def test_error_and_trial_input_errors():
    A, l = line(6)
    with pytest.raises(ValueError, match="delta must be a positive"):
        B.error_and_trial(A, l, delta=0)
    with pytest.raises(ValueError, match="uncorrelated observations"):
        B.error_and_trial(A, l, P=np.ones((6, 6)) + np.eye(6), delta=0.03)
    with pytest.raises(ValueError, match="no redundancy"):
        B.error_and_trial(A[:2], l[:2], delta=0.03)
    with pytest.raises(ValueError, match="names must name each"):
        B.error_and_trial(A, l, delta=0.03, names=["a"])


def test_error_and_trial_weights_enter_the_test():
    """A weighted observation's scaled residual uses its own Qvv: the same blunder is found."""
    A, l = line(10, blunders=[(3, 0.1)], seed=2)
    P = np.ones(10)
    P[5] = 4.0
    res = B.error_and_trial(A, l, P=P, delta=0.03)
    assert res.excluded == [3]


def test_error_and_trial_relative_orientation_finds_the_blunder():
    names, left, right = experiments.normal_case_pair("B", sigma=0.01, seed=5, point="1041", blunder=0.08)
    res = B.error_and_trial_relative_orientation(left, right, 152.0, delta=0.03, names=names)
    assert res.excluded_names == ["1041"]
    ref = relative_orientation(np.delete(left, 8, 0), np.delete(right, 8, 0), 152.0)
    np.testing.assert_allclose(res.adjustment.elements, ref.elements, atol=1e-12)
    assert res.test_values[8] > 0.03


# ----------------------------------------------------------------------------- Stefanovic
def test_stefanovic_k1_and_k2():
    t = np.arange(8.0)
    A = np.column_stack([np.ones(8), t])
    noise = np.array([0.01, -0.01, 0.0, 0.01, 0.0, -0.01, 0.01, 0.0])
    r1 = significance.stefanovic(adjust(A, 0.5 * t + noise + 0.1 * np.eye(8)[5]), 0.01)
    assert r1.k == 1 and r1.blunders == [(5,)]
    assert r1.Delta[1][5] == pytest.approx(adjust(A, 0.5 * t + noise + 0.1 * np.eye(8)[5]).scaled_residuals[5] ** 2)
    l = 0.5 * t + noise
    l[2] += 0.08
    l[6] -= 0.08
    r2 = significance.stefanovic(adjust(A, l), 0.01, names=list("abcdefgh"))
    assert r2.k == 2 and r2.blunder_names == [("c", "g")]
    # (2.17) equals the drop of the square sum when the group is left out
    g = r2.groups[2].index((2, 6))
    keep = np.ones(8, bool)
    keep[[2, 6]] = False
    assert r2.rest[2][g] == pytest.approx(adjust(A[keep], l[keep]).vTPv, rel=1e-9)
    assert r2.tolerance_Delta[2] == pytest.approx(1e-4 * stats.chi2.ppf(0.95, 2))


def test_stefanovic_singular_groups_and_k_above_r():
    """A pair of observations that alone carry an unknown: its 2x2 block of Qvv is singular."""
    n = 8
    A = np.column_stack([np.ones(n), np.arange(n, dtype=float), np.zeros(n)])
    A[2, 2], A[3, 2] = 1.0, -1.0
    l = A[:, :2] @ [1, 0.5]  # exact data: nothing is found, every group is tested
    res = significance.stefanovic(adjust(A, l), 0.01, names=list("abcdefgh"))
    assert res.k is None and res.blunders == []
    assert res.singular[2] == [(2, 3)]
    assert res.singular[1] == []
    assert np.isnan(res.Delta[2][res.groups[2].index((2, 3))])
    assert any(m.startswith("group c, d") and "singular" in m for m in res.messages)
    with pytest.raises(ValueError, match="needs k <= r = 1"):
        significance.stefanovic(adjust(A[:4], l[:4]), 0.01, k_max=2)


def test_stefanovic_layout_D_pair_1030_2030_is_singular():
    """Molnár 2.2.3.1.1 D: the submatrix 1030-2030 of Qvv is singular."""
    names, left, right = experiments.normal_case_pair("D", sigma=0.01, seed=0)
    a = blunder_tables.orientation_adjustment(left, right, 152.0)
    bat = relative_orientation_batch(left[None], right[None], 152.0)
    np.testing.assert_allclose(a.v, bat.v[0], atol=1e-12)  # the Adjustment is the converged orientation
    res = significance.stefanovic(a, 0.01, k_max=2, names=names)
    i, j = names.index("1030"), names.index("2030")
    assert (i, j) in res.singular[2]
    assert any("1030, 2030" in m for m in res.messages)


# ----------------------------------------------------------------------------- Baarda, F, tolerances
def test_baarda_delta0():
    k, d0 = significance.baarda_delta0(0.001, 0.80)
    assert (round(k, 2), round(d0, 2)) == (3.29, 4.13)
    k, d0 = significance.baarda_delta0(0.05, 0.80)
    assert (round(k, 2), round(d0, 2)) == (1.96, 2.80)
    with pytest.raises(ValueError, match="alpha must lie strictly between 0 and 1"):
        significance.baarda_delta0(1.5)


def test_w_test_and_minimal_detectable_blunder():
    A, l = line(10, blunders=[(4, 0.1)], seed=7)
    a = adjust(A, l)
    res = significance.w_test(a, 0.01)
    assert res.indicated == 4 and res.rejected[4]
    np.testing.assert_allclose(res.w, a.scaled_residuals / 0.01)
    np.testing.assert_allclose(res.mdb, significance.baarda_delta0()[1] * 0.01 / np.sqrt(np.diag(a.Qvv)), rtol=1e-4)
    np.testing.assert_allclose(significance.minimal_detectable_blunder(a.Qvv, 0.01), a.minimal_detectable_blunder(0.01))
    np.testing.assert_allclose(
        significance.minimal_detectable_blunder(a.Qvv, 0.01, alpha=0.001, beta=0.8), res.mdb, rtol=1e-12
    )
    A0, l0 = line(10, seed=7)
    assert significance.w_test(adjust(A0, l0), 0.01).indicated is None
    with pytest.raises(ValueError, match="give both alpha and beta"):
        significance.minimal_detectable_blunder(a.Qvv, 0.01, alpha=0.01)


def test_mdb_2_14_of_layouts():
    """(2.14): 3 sigma / sqrt(q_ii); a corner of E (q = .24) needs 0.061 mm, the middle points 0.037 mm."""
    names, Q = experiments.layout_qvv("E")
    mdb = significance.minimal_detectable_blunder(Q, 0.01)
    assert mdb[names.index("1010")] == pytest.approx(0.03 / 0.491, abs=1e-3)
    assert mdb[names.index("1011")] == pytest.approx(0.03 / 0.819, abs=1e-3)


@pytest.mark.parametrize(
    "table, r", [("2.2", 3), ("2.3", 1), ("2.4", 12), ("2.5", 3)]
)
def test_f_test_printed_values(table, r):
    """Tables 2.2-2.5: sigma0^2/sigma^2 and F_{.05, r, inf} as printed (one decimal)."""
    t = printed_tables()[table]
    res = significance.f_test_sigma0(t["sigma0"], 0.01, r)
    assert round(res.critical, 1) == t["f_critical"]
    assert abs(res.ratio - t["f_ratio"]) <= 0.06
    assert res.rejected == (t["f_ratio"] > t["f_critical"])


def test_f_test_errors_and_arrays():
    res = significance.f_test_sigma0([0.01, 0.02], 0.01, 3)
    assert res.rejected.tolist() == [False, True]
    with pytest.raises(ValueError, match="redundancy r >= 1"):
        significance.f_test_sigma0(0.01, 0.01, 0)


def test_tolerances_2_2_3_2():
    assert tolerances.tolerance_relative_orientation(0.01) == pytest.approx(0.03)
    assert tolerances.mu_xy(0.01, 3000) == pytest.approx(0.03)
    assert tolerances.mu_xy(0.01, 1000) == pytest.approx(0.03)  # M < 3000 taken as 3000
    assert tolerances.mu_xy(0.01, 18000) == pytest.approx(0.06)
    np.testing.assert_allclose(tolerances.mu_xy(0.012, [2000, 10500]), [0.036, 0.036 * 1.5])
    assert tolerances.mu_z(0.01, 152.0, 90.0) == pytest.approx(5 * 152 / 90 * 0.01)
    with pytest.raises(ValueError, match="t must be a positive"):
        tolerances.mu_xy(-0.01, 5000)
    with pytest.raises(ValueError, match="photo-scale denominator"):
        tolerances.mu_xy(0.01, 0)
    with pytest.raises(ValueError, match="p must be a positive"):
        tolerances.mu_z(0.01, 152.0, 0.0)


# ----------------------------------------------------------------------------- Wilson
def test_wilson_matches_scipy():
    for k, n in [(0, 15), (2, 15), (7, 10), (1000, 1000), (37, 1500)]:
        lo, hi = experiments.wilson_interval(k, n)
        ci = stats.binomtest(k, n).proportion_ci(0.95, method="wilson")
        assert (lo, hi) == pytest.approx((ci.low, ci.high), abs=1e-12)
    with pytest.raises(ValueError, match="0 <= successes <= n"):
        experiments.wilson_interval(5, 4)


# ----------------------------------------------------------------------------- layouts, printed tables
@pytest.mark.parametrize("layout", ["B", "C", "D", "E"])
def test_sqrt_qii_match_the_printed_tables(layout):
    """sqrt(q_ii) of the normal-case orientation vs the three-digit columns of tables 2.4, 2.7, 2.8, 2.5."""
    names, Q = experiments.layout_qvv(layout)
    pnames, s = printed_sqrt_qii(layout)
    assert names == pnames
    assert np.max(np.abs(np.sqrt(np.diag(Q)) - s)) < 0.02


def test_table_2_3_layout_is_six_points():
    """Table 2.3: r = 1, all |v_bar| equal -- the blunder can be detected but not located."""
    t = blunder_tables.blunder_table("F1", "1010", 0.05, drop=("1031",), seed=0)
    assert t.names == printed_tables()["2.3"]["names"]
    np.testing.assert_allclose(np.abs(t.v_bar), np.abs(t.v_bar[0]), rtol=1e-6)
    np.testing.assert_allclose(t.sqrt_q, printed_tables()["2.3"]["sqrt_q"], atol=0.02)
    assert t.f_test.r == 1


def test_printed_table_2_6_percentages():
    t = printed_table_2_6()
    assert sorted(t) == ["B", "C", "D", "E", "F1"]
    assert sum(v["n"] for v in t.values()) * 8 == 400  # "the results of 400 of them"
    assert t["C"]["max_abs_loo"].tolist() == [7] + [5] * 7
    assert int(100 * t["F1"]["max_abs_loo"][0] / 7) == 85  # printed "86 %" is rounded


def test_deterministic_plateaus_match_the_printed_columns():
    """For large blunders the printed constant columns are fixed by Qvv alone (2.2):
    C 4 of 10 by max|v|, D 1 of 10 by max|v_minus| and max|v|, E 3 and 5 of 8."""
    rates = {lay: experiments.asymptotic_mistake_rates(experiments.layout_qvv(lay)[1]) for lay in "BCDE"}
    assert rates["B"] == {"max_abs_scaled": 0.0, "max_abs_loo": 0.0, "max_abs_v": 0.0}
    assert rates["C"]["max_abs_v"] == pytest.approx(0.4)
    assert rates["D"]["max_abs_loo"] == pytest.approx(0.1) and rates["D"]["max_abs_v"] == pytest.approx(0.1)
    assert rates["E"]["max_abs_loo"] == pytest.approx(3 / 8) and rates["E"]["max_abs_v"] == pytest.approx(5 / 8)


# ----------------------------------------------------------------------------- simulation
def test_normal_case_pair():
    names, left, right = experiments.normal_case_pair("C", sigma=0.0, point="2020", blunder=0.05)
    d = left - right
    np.testing.assert_allclose(d[:, 0], 90.0)
    assert d[names.index("2020"), 1] == pytest.approx(-0.05)
    assert np.count_nonzero(d[:, 1]) == 1
    _, _, r2 = experiments.normal_case_pair("C", sigma=0.01, seed=3, point="2020", blunder=0.05, noise_on_blunder=False)
    assert r2[names.index("2020"), 1] - left[names.index("2020"), 1] == pytest.approx(0.05)
    with pytest.raises(ValueError, match="point '3030' is not in layout 'C'"):
        experiments.normal_case_pair("C", point="3030", blunder=0.1)


def test_blunder_table_rows_and_markers():
    t = blunder_tables.blunder_table("C", "1010", 0.10, seed=2)
    assert [r["N"] for r in t.rows] == list(t.names)
    assert t.rows[0]["distorted"] and sum(r["distorted"] for r in t.rows) == 1
    marked = {k for r in t.rows for k in r["marks"]}
    assert marked == set(B.INDICATORS)
    html = blunder_table_html(t)
    assert "&lt;-- max abs" in html and "xxx" in html
    np.testing.assert_allclose(t.v_bar, t.v / t.sqrt_q)
    np.testing.assert_allclose(t.v_minus, t.v / t.sqrt_q**2)
    t2 = blunder_tables.blunder_table("C", "1010", 10, unit="sigma", seed=2)
    np.testing.assert_allclose(t2.v, t.v)
    with pytest.raises(ValueError, match="unit must be 'mm' or 'sigma'"):
        blunder_tables.blunder_table("C", "1010", 1, unit="cm")
    with pytest.raises(ValueError, match="unknown layout 'Z'"):
        blunder_tables.blunder_table("Z", "1010", 1)


def test_table_2_7_corner_blunder_pattern():
    """Table 2.7: without noise, max|v| of a blunder in corner 1010 of "C" lies at 1020, max|v_bar| at 1010."""
    t = blunder_tables.blunder_table("C", "1010", 0.10, sigma=1e-6, seed=0)
    assert t.indicated["max_abs_v"] == "1020"
    assert t.indicated["max_abs_scaled"] == "1010"


# ----------------------------------------------------------------------------- Table 2.6
def test_table_2_6_api_and_determinism():
    t = experiments.table_2_6(layouts=("B", "E"), blunders=(3, 10), trials=4, seed=11)
    assert list(t) == ["B", "E"]
    for lay in t:
        assert list(t[lay]) == ["max_abs_scaled", "max_abs_loo", "max_abs_v"]
        for rates in t[lay].values():
            assert isinstance(rates, np.ndarray) and rates.shape == (2,)
            assert np.all((0 <= rates) & (rates <= 1))
    t2 = experiments.table_2_6(layouts=("B", "E"), blunders=(3, 10), trials=4, seed=11)
    for lay in t:
        for k in t[lay]:
            np.testing.assert_array_equal(t[lay][k], t2[lay][k])


def test_table_2_6_batch_matches_single_solver():
    """The batched nonlinear orientations of a small experiment equal single relative orientations."""
    names, xy = molnar("E")
    rng = np.random.default_rng(0)
    m = 12
    left = np.broadcast_to(xy, (m, 8, 2)).copy()
    right = left - [90.0, 0.0]
    right[..., 1] += rng.normal(0, 0.01, (m, 8)) + 0.08 * np.eye(8)[np.arange(m) % 8]
    bat = relative_orientation_batch(left, right, 152.0)
    for k in range(m):
        one = relative_orientation(left[k], right[k], 152.0)
        np.testing.assert_allclose(bat.v[k], one.v, atol=1e-12)
        np.testing.assert_allclose(bat.Qvv[k], one.adjustment.Qvv, atol=1e-10)
    ind = B.indicate_batch(bat.v, bat.Qvv)
    for k in range(m):
        one = relative_orientation(left[k], right[k], 152.0)
        assert B.indicate(one.adjustment) == {key: int(val[k]) for key, val in ind.items()}


def test_experiments_two_starts_give_the_default_answers():
    """The Monte Carlo experiments orient with the batch's two starts only (the truth is the start):
    on blundered pairs of every layout that gives what the default starts give, the closed-form
    ones included -- the same minimum, not merely similar counts."""
    rng = np.random.default_rng(3)
    for layout in ("B", "C", "D", "E", "F1", "F2"):
        names, xy = molnar(layout)
        n, m = len(names), 24
        left = np.broadcast_to(xy, (m, n, 2)).copy()
        right = left - [90.0, 0.0]
        right[..., 1] += rng.normal(0, 0.01, (m, n)) + 0.1 * np.eye(n)[np.arange(m) % n]
        two = relative_orientation_batch(left, right, 152.0, starts=("initial", "linear"))
        auto = relative_orientation_batch(left, right, 152.0)
        np.testing.assert_allclose(two.v, auto.v, atol=1e-12, err_msg=layout)
        np.testing.assert_allclose(two.Qvv, auto.Qvv, atol=1e-10, err_msg=layout)
    with pytest.raises(ValueError, match=r"starts must be 'auto' or \('initial', 'linear'\)"):
        relative_orientation_batch(left, right, 152.0, starts=("linear",))


def test_linear_and_nonlinear_experiments_agree():
    """The same random errors through v = -Qvv l and through the iterated orientation give equal rates."""
    a = experiments.location_experiment("C", blunders=(4, 8), trials=20, model="nonlinear")
    b = experiments.location_experiment("C", blunders=(4, 8), trials=20, model="linear")
    for k in B.INDICATORS:
        assert np.max(np.abs(a.rates()[k] - b.rates()[k])) <= 0.02


def test_main_finding_of_table_2_6():
    """Molnár 2.2.3.1.3: from 5 sigma on, max|v_bar| makes no more mistakes than the other
    indicators (Wilson 95 % intervals overlap or lie below)."""
    for lay in ("B", "C", "E"):
        ex = experiments.location_experiment(lay, blunders=(5, 7, 10), trials=40, model="linear")
        ci = ex.intervals()
        for other in ("max_abs_loo", "max_abs_v"):
            assert np.all(ci["max_abs_scaled"][0] <= ci[other][1])


def test_ties_are_shared():
    """F1: the four corners have fully dependent residuals; for large blunders max|v_bar| ties among them."""
    ex = experiments.location_experiment("F1", blunders=(50,), trials=5, model="linear")
    assert ex.rates()["max_abs_scaled"][0] == pytest.approx(3 / 7, abs=0.02)
    ex = experiments.location_experiment("F1", blunders=(50,), trials=5, model="linear", ties="mistake")
    assert ex.rates()["max_abs_scaled"][0] >= 4 / 7


def test_experiment_input_errors():
    with pytest.raises(ValueError, match="unknown layout 'G'"):
        experiments.location_experiment("G")
    with pytest.raises(ValueError, match="trials must be a positive integer"):
        experiments.location_experiment("B", trials=0)
    with pytest.raises(ValueError, match="model must be 'nonlinear' or 'linear'"):
        experiments.location_experiment("B", model="quadratic")
    with pytest.raises(ValueError, match="ties must be"):
        experiments.location_experiment("B", ties="coin")
    with pytest.raises(ValueError, match="blunders must be a non-empty sequence"):
        experiments.location_experiment("B", blunders=())


def test_probability_of_printed_and_common_noise():
    ex = experiments.location_experiment("B", blunders=(3, 4, 5, 6, 7, 8, 9, 10), trials=30, model="linear", common_noise=True)
    p = experiments.probability_of_printed(ex, printed_table_2_6()["B"])
    assert set(p) == set(B.INDICATORS) and all(0 <= x <= 1 for x in p.values())
    assert ex.per_trial["max_abs_v"].sum(axis=1) == pytest.approx(ex.mistakes["max_abs_v"])


# --------------------------------------------------------------------------- printed values as data
def test_printed_tables_are_self_consistent():
    # v_bar = v / sqrt(q_ii) (2.4) holds for every printed row within the printed digits
    for tid, t in printed_tables().items():
        assert len(t["names"]) == len(t["v"]) == len(t["sqrt_q"]) == len(t["v_bar"]), tid
        ds = 0.005 if all(round(x, 2) == x for x in t["sqrt_q"]) else 0.0005
        for n, v, s, vb in zip(t["names"], t["v"], t["sqrt_q"], t["v_bar"], strict=True):
            lo = (abs(v) - 0.0005) / (s + ds) - 0.0005
            hi = (abs(v) + 0.0005) / (s - ds) + 0.0005
            assert lo <= abs(vb) <= hi, (tid, n)
            assert v * vb >= 0, (tid, n)


def test_printed_data_files_are_documented_and_loaded():
    from importlib import resources

    folder = resources.files("numphot.data").joinpath("molnar")
    readme = folder.joinpath("README.md").read_text(encoding="utf-8")
    files = sorted(p.name for p in folder.iterdir() if p.name.endswith((".csv", ".json")))
    assert files == ["printed_tables.json", "qvv_examples.json", "table_2_6.csv"]
    assert all(f"`{f}`" in readme for f in files)
    assert list(printed_tables()) == ["2.2", "2.3", "2.4", "2.5", "2.7", "2.8"]
    assert sorted(printed_table_2_6()) == ["B", "C", "D", "E", "F1"]
    # the loaders hand out copies: changing one does not change the next
    t = printed_tables()
    t["2.2"]["layout"] = "X"
    assert printed_tables()["2.2"]["layout"] == "E"
