"""Tests of numphot.parallax: Hallert's y-parallax model, (1)–(10) and the general solution."""
import math

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from numphot.adjust import NothingCheckedWarning, adjust
from numphot.data import hallert_dataset
from numphot.parallax import (
    ELEMENTS,
    POINTS6,
    POINTS9,
    POINTS15,
    design_matrix,
    fifteen_point_solution,
    fifteen_point_vv,
    nine_point_solution,
    nine_point_vv,
    nine_point_vv_as_printed,
    point_xy,
    relative_orientation,
    six_point_coefficients,
    six_point_solution,
    six_point_vv,
    solution_coefficients,
    weight_numbers,
)
from numphot.plots.parallax import plot_residuals
from numphot.parallax_symbolic import (
    printed_formulas,
    symbolic_design_matrix,
    symbolic_normal_equations,
    symbolic_solution,
)
from numphot.appendix import rounding_bound, smallest_parallax_change

# Camera A, operator Dowdy (appendix 2.1), the six orientation points
#: Camera A, operator Dowdy (appendix 2.1), the six von Gruber points, from numphot.data.
DATA_A = hallert_dataset("A", "Dowdy")
DOWDY_A = {n: DATA_A.parallaxes()[n] for n in POINTS6}

lengths = st.floats(min_value=20.0, max_value=400.0, allow_nan=False)
parallax = st.floats(min_value=-2.0, max_value=2.0, allow_nan=False)


def _close(a, b, tol=1e-12):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(1.0, float(np.abs(b).max(initial=0.0)))
    return np.allclose(a, b, rtol=tol, atol=tol * scale)


# ------------------------------------------------------------------ point_xy
def test_point_xy_layout():
    xy = point_xy(POINTS15, b=100, d=80)
    assert xy.shape == (15, 2)
    assert xy[POINTS15.index("31")].tolist() == [0.0, 0.0]  # principal points
    assert xy[POINTS15.index("33")].tolist() == [100.0, 0.0]
    assert xy[POINTS15.index("12")].tolist() == [50.0, 80.0]
    assert xy[POINTS15.index("43")].tolist() == [100.0, -40.0]
    assert xy[POINTS15.index("51")].tolist() == [0.0, -80.0]
    assert point_xy("22", 100, 80).tolist() == [[50.0, 40.0]]


@pytest.mark.parametrize("name", ["14", "61", "x", "3 1", ""])
def test_point_xy_unknown_name_lists_valid(name):
    with pytest.raises(ValueError, match=r"valid names are 11, 12, 13, 21"):
        point_xy([name], 100, 100)


def test_auxiliary_points_have_no_position():
    with pytest.raises(ValueError, match=r"'11a' has no known position"):
        point_xy(["11", "11a"], 100, 100)


@pytest.mark.parametrize("bad", [0, -1, float("nan"), float("inf"), "abc"])
def test_geometry_must_be_positive(bad):
    with pytest.raises(ValueError, match=r"b must be a"):
        design_matrix(POINTS6, bad, 100, 150)


# ------------------------------------------------------------- design matrix
def test_design_matrix_columns_analytic():
    A = design_matrix(POINTS15, b=90, d=90, h=153)
    xy = point_xy(POINTS15, 90, 90)
    x, y = xy.T
    assert np.allclose(A[:, 0], -1)
    assert np.allclose(A[:, 1], -y / 153)
    assert np.allclose(A[:, 2], 90 - x)
    assert np.allclose(A[:, 3], -(90 - x) * y / 153)
    assert np.allclose(A[:, 4], 153 * (1 + y**2 / 153**2))


@settings(max_examples=40, deadline=None)
@given(b=lengths, d=lengths, h=lengths)
def test_design_matrix_recovered_from_printed_solution(b, d, h):
    # A = G^T (G G^T)^-1 from the printed coefficient matrix of (1)-(5)
    G = six_point_coefficients(b, d, h)
    A = G.T @ np.linalg.inv(G @ G.T)
    assert _close(A, design_matrix(POINTS6, b, d, h), 1e-9)


def test_design_matrix_symbolic_equals_numeric():
    import sympy as sp

    b, d, h = sp.symbols("b d h", positive=True)
    As = symbolic_design_matrix(POINTS15)
    f = sp.lambdify((b, d, h), As, "numpy")
    assert np.allclose(np.array(f(90.0, 80.0, 153.0), dtype=float), design_matrix(POINTS15, 90, 80, 153))


# ------------------------------------------------- camera A Dowdy, printed values
def test_dowdy_camera_a_printed_results():
    ro = relative_orientation(DOWDY_A, b=DATA_A.b, d=DATA_A.d, h=DATA_A.h)
    printed, dec = DATA_A.printed, DATA_A.decimals
    assert (DATA_A.b, DATA_A.d, DATA_A.h) == (100.0, 100.0, 150.0)
    for key in ("dkappa", "dphi", "dby", "dbz"):
        assert round(getattr(ro, key), dec[key]) == printed[key], key
    assert abs(ro.domega - printed["domega"]) <= 5e-7 + 1e-12  # 0.0053475 exactly, printed 0.005348
    assert round(ro.mu, dec["mu6"]) == printed["mu6"]
    # printed residual column: v = A x - p
    for n, v in DATA_A.residuals().items():
        if n in POINTS6:
            assert round(ro.residuals[n], 3) == v, n


def test_six_point_residual_pattern():
    ro = relative_orientation(DOWDY_A, 100, 100, 150)
    w = DOWDY_A["11"] - DOWDY_A["13"] - 2 * DOWDY_A["31"] + 2 * DOWDY_A["33"] + DOWDY_A["51"] - DOWDY_A["53"]
    v = np.array([ro.residuals[n] for n in POINTS6])
    assert np.allclose(v, -w / 12 * np.array([1, -1, -2, 2, 1, -1]))
    assert math.isclose(ro.vv, w**2 / 12)


def test_residuals_for_all_given_points_use_subset():
    p = dict(zip(POINTS15, np.random.default_rng(3).normal(0, 0.01, 15), strict=True))
    ro = relative_orientation(p, 90, 90, 153, use=POINTS6)
    assert set(ro.residuals) == set(POINTS15)
    assert ro.used == POINTS6
    s = six_point_solution(p, 90, 90, 153)
    assert _close(ro.x, s.x)
    v = design_matrix(POINTS15, 90, 90, 153) @ s.x - np.array(list(p.values()))
    assert np.allclose([ro.residuals[n] for n in POINTS15], v, atol=1e-15)
    assert math.isclose(ro.mu, math.sqrt(s.vv), rel_tol=1e-12)


def test_mu_uses_redundancy():
    p = dict(zip(POINTS15, np.random.default_rng(5).normal(0, 0.01, 15), strict=True))
    ro = relative_orientation(p, 100, 100, 150)
    assert ro.adjustment.r == 10
    assert math.isclose(ro.mu, math.sqrt(ro.vv / 10))
    assert math.isclose(ro.mu, ro.adjustment.sigma0)


def test_truth_recovered_from_exact_parallaxes():
    x_true = np.array([0.2, -0.3, 0.004, -0.006, 0.002])
    p = dict(zip(POINTS9, design_matrix(POINTS9, 90, 90, 153) @ x_true, strict=True))
    ro = relative_orientation(p, 90, 90, 153)
    assert np.allclose(ro.x, x_true, atol=1e-12)
    assert ro.vv < 1e-24


def test_result_is_frozen():
    ro = relative_orientation(DOWDY_A, 100, 100, 150)
    with pytest.raises(AttributeError):  # dataclasses.FrozenInstanceError
        ro.dby = 1.0


# --------------------------------------------------------------- error messages
def test_too_few_points():
    p = {k: DOWDY_A[k] for k in ["11", "13", "31", "33"]}
    with pytest.raises(ValueError, match=r"at least 5 points .* got 4"):
        relative_orientation(p, 100, 100, 150)
    with pytest.raises(ValueError, match=r"at least 5 points .* got 4"):
        relative_orientation(DOWDY_A, 100, 100, 150, use=["11", "13", "31", "33"])


def test_unknown_and_auxiliary_names():
    with pytest.raises(ValueError, match=r"unknown point name '14'"):
        relative_orientation({**DOWDY_A, "14": 0.1}, 100, 100, 150)
    with pytest.raises(ValueError, match=r"'13a' has no known position"):
        relative_orientation({**DOWDY_A, "13a": 0.1}, 100, 100, 150)


def test_non_finite_parallax():
    with pytest.raises(ValueError, match=r"'53' has a non-finite y-parallax"):
        relative_orientation({**DOWDY_A, "53": float("nan")}, 100, 100, 150)
    with pytest.raises(ValueError, match=r"at least 5 points with finite .* got 4 \(point '53' has nan"):
        relative_orientation({**{k: v for k, v in DOWDY_A.items() if k != "11"}, "53": float("nan")}, 100, 100, 150)
    # a NaN point left out with use= is allowed; its residual is NaN
    p = {**DOWDY_A, "22": float("inf")}
    ro = relative_orientation(p, 100, 100, 150, use=POINTS6)
    assert math.isnan(ro.residuals["22"])
    with pytest.raises(ValueError, match=r"'22' has a non-finite"):
        relative_orientation(p, 100, 100, 150, use=["22", *POINTS6])


def test_use_errors():
    with pytest.raises(ValueError, match=r"'22' is in use but has no y-parallax"):
        relative_orientation(DOWDY_A, 100, 100, 150, use=["22", *POINTS6])
    with pytest.raises(ValueError, match=r"'11' appears twice"):
        relative_orientation(DOWDY_A, 100, 100, 150, use=["11", *POINTS6])


def test_non_numeric_and_not_mapping():
    with pytest.raises(ValueError, match=r"must map point names"):
        relative_orientation([0.1] * 6, 100, 100, 150)
    with pytest.raises(ValueError, match=r"y-parallax of point '11' must be a number"):
        relative_orientation({**DOWDY_A, "11": "a lot"}, 100, 100, 150)


@pytest.mark.parametrize(
    "names, together",
    [
        (["13", "23", "33", "43", "53"], r"dkappa"),  # all at x = b: no kappa, phi
        (["11", "21", "31", "41", "51"], r"dby with dkappa|dkappa"),  # all at x = 0
        (["11", "12", "13", "31", "32", "33"], r"cannot separate"),  # rows at y >= 0 only
    ],
)
def test_rank_deficient_configurations(names, together):
    p = dict.fromkeys(names, 0.01)
    with pytest.raises(ValueError, match=r"cannot separate the five elements") as info:
        relative_orientation(p, 100, 100, 150)
    assert __import__("re").search(together, str(info.value))


def test_one_column_message_names_elements():
    p = dict.fromkeys(["11", "21", "31", "41", "51"], 0.01)
    with pytest.raises(ValueError) as info:
        relative_orientation(p, 100, 100, 150)
    msg = str(info.value)
    assert "11, 21, 31, 41, 51" in msg
    assert "dby" in msg and "dkappa" in msg and "dbz" in msg and "dphi" in msg


def test_inseparable_elements_groups():
    from numphot.parallax import inseparable_elements

    assert inseparable_elements(["11", "21", "31", "41", "51"], 100, 100, 150) == [("dby", "dkappa"), ("dbz", "dphi")]
    assert inseparable_elements(["13", "23", "33", "43", "53"], 90, 90, 153) == [("dkappa",), ("dphi",)]
    assert inseparable_elements(["11", "12", "13", "31", "32", "33"], 90, 90, 153) == [("dby", "dbz", "domega")]
    assert inseparable_elements(POINTS15, 90, 90, 153) == []
    with pytest.raises(ValueError, match=r"a combination of dby and dkappa leaves every parallax"):
        relative_orientation(dict.fromkeys(["12", "22", "32", "42", "52"], 0.0), 90, 90, 153)


def test_exactly_five_points_warns():
    names = ["11", "13", "31", "51", "53"]
    with pytest.warns(NothingCheckedWarning):
        ro = relative_orientation({n: DOWDY_A[n] for n in names}, 100, 100, 150)
    assert math.isnan(ro.mu)
    assert ro.vv < 1e-24


# ------------------------------------------------------------ closed forms (1)-(10)
def _random_parallaxes(values, names):
    return dict(zip(names, values, strict=True))


@pytest.mark.parametrize(
    "names, solve",
    [(POINTS6, six_point_solution), (POINTS9, nine_point_solution), (POINTS15, fifteen_point_solution)],
    ids=["6 points (1)-(7)", "9 points (8)-(10)", "15 points"],
)
@settings(max_examples=60, deadline=None)
@given(b=lengths, d=lengths, h=lengths, data=st.data())
def test_closed_form_equals_least_squares(names, solve, b, d, h, data):
    # photogrammetric proportions: with h much larger than d the dby and domega columns become
    # nearly parallel (cond ~ 500 at h/d = 10) and no double-precision least-squares solution
    # keeps 12 digits; within these bounds the difference stays below 1e-13
    assume(h <= 4 * min(b, d) and max(b, d) <= 3 * min(b, d))
    values = data.draw(st.lists(parallax, min_size=len(names), max_size=len(names)))
    p = _random_parallaxes(values, names)
    s = solve(p, b, d, h)
    ro = relative_orientation(p, b, d, h)
    assert _close(s.x, ro.x)
    assert math.isclose(s.vv, ro.vv, rel_tol=1e-9, abs_tol=1e-12)
    assert math.isclose(s.mu, ro.mu, rel_tol=1e-9, abs_tol=1e-12)  # for 9 points (9): mu = sqrt([vv]) / 2


def test_literal_reading_of_8_is_wrong():
    rng = np.random.default_rng(8)
    p = dict(zip(POINTS9, rng.normal(0, 0.01, 9), strict=True))
    ro = relative_orientation(p, 100, 100, 150)
    assert math.isclose(nine_point_vv(p), ro.vv, rel_tol=1e-12)
    assert not math.isclose(nine_point_vv_as_printed(p), ro.vv, rel_tol=1e-3)


def test_closed_forms_vectorize():
    rng = np.random.default_rng(11)
    P = rng.normal(0, 0.05, (15, 7))
    p = dict(zip(POINTS15, P, strict=True))
    s = fifteen_point_solution(p, 90, 90, 153)
    assert np.shape(s.dby) == (7,)
    for k in range(7):
        ro = relative_orientation({n: P[i, k] for i, n in enumerate(POINTS15)}, 90, 90, 153)
        assert _close(s.x[:, k], ro.x)
        assert math.isclose(float(s.vv[k]), ro.vv, rel_tol=1e-10)
    assert np.shape(six_point_solution(p, 90, 90, 153).vv) == (7,)
    assert np.shape(nine_point_solution(p, 90, 90, 153).mu) == (7,)


def test_closed_form_input_errors():
    with pytest.raises(ValueError, match=r"missing: 53"):
        six_point_solution({k: v for k, v in DOWDY_A.items() if k != "53"}, 100, 100, 150)
    with pytest.raises(ValueError, match=r"'31' is NaN"):
        six_point_vv({**DOWDY_A, "31": float("nan")})
    with pytest.raises(ValueError, match=r"must map point names"):
        nine_point_vv([1, 2, 3])
    with pytest.raises(ValueError, match=r"missing: 21, 22"):
        fifteen_point_vv(dict.fromkeys(POINTS9, 0.0) | {"23": 0.0})


# --------------------------------------------------------------- symbolic checks
def test_symbolic_six_point_solution_is_printed_1_to_6():
    import sympy as sp

    sol = symbolic_solution(POINTS6)
    f = printed_formulas()
    for key, name in zip(["(1)", "(3)", "(2)", "(4)", "(5)"], ELEMENTS, strict=True):
        assert sp.simplify(sol[name] - f[key]) == 0, key
    assert sp.expand(sol["vv"] - f["(6)"]) == 0
    assert sol["r"] == 1


def test_symbolic_nine_point_forms():
    import sympy as sp

    sol = symbolic_solution(POINTS9)
    f = printed_formulas()
    assert sp.expand(sol["vv"] - f["(8)"]) == 0
    assert sp.expand(sol["vv"] - f["(8) as printed"]) != 0
    assert sp.simplify(sol["dbz"] - f["(10)"]) == 0
    assert sp.simplify(sol["dbz"] - f["(3)"]) != 0  # the six-point dbz is not the nine-point one
    assert sp.simplify(sol["dkappa"] - f["(2)"]) == 0 and sp.simplify(sol["dphi"] - f["(4)"]) == 0


def test_symbolic_normal_equations_satisfied_by_10():
    import sympy as sp

    N, n = symbolic_normal_equations(POINTS9)
    sol = symbolic_solution(POINTS9)
    x = sp.Matrix([sol[e] for e in ELEMENTS])
    assert (N * x - n).applyfunc(sp.simplify) == sp.zeros(5, 1)


def test_fifteen_point_vv_closed_form_matches_sympy():
    import sympy as sp

    sol = symbolic_solution(POINTS15)
    rng = np.random.default_rng(15)
    vals = rng.normal(0, 0.02, 15)
    subs = {sp.Symbol("p" + k): v for k, v in zip(POINTS15, vals, strict=True)}
    b, d, h = sp.symbols("b d h", positive=True)
    subs.update({b: 90.0, d: 80.0, h: 153.0})
    assert math.isclose(float(sol["vv"].xreplace(subs)), fifteen_point_vv(dict(zip(POINTS15, vals, strict=True))), rel_tol=1e-10)
    assert sol["vv"].free_symbols.isdisjoint({b, d, h})  # [vv]15 does not depend on b, d, h


def test_symbolic_solution_without_residuals_is_the_same_solution():
    full, short = symbolic_solution(POINTS9), symbolic_solution(POINTS9, residuals=False)
    assert "v" in full and "v" not in short
    assert all(full[k] == short[k] for k in short if k != "Qxx") and full["Qxx"] == short["Qxx"]


# --------------------------------------------------------- weight numbers = Qxx
@settings(max_examples=30, deadline=None)
@given(b=lengths, d=lengths, h=lengths, which=st.sampled_from([POINTS6, POINTS9, POINTS15]))
def test_weight_numbers_equal_qxx(b, d, h, which):
    Q = weight_numbers(which, b, d, h)
    adj = adjust(design_matrix(which, b, d, h), np.zeros(len(which)))
    assert _close(Q, adj.Qxx, 1e-9)


def test_six_point_weight_numbers_from_printed_coefficients():
    b, d, h = 100.0, 100.0, 150.0
    G = six_point_coefficients(b, d, h)
    Q = G @ G.T  # Hallert's definition: square and product sums of the coefficients
    assert np.allclose(Q, weight_numbers(POINTS6, b, d, h))
    assert np.allclose(G, solution_coefficients(POINTS6, b, d, h))
    assert math.isclose(Q[2, 2], 2 / (3 * b**2))  # dkappa, cf. (28) with n = 1
    assert math.isclose(Q[3, 3], h**2 / (b**2 * d**2))  # dphi, (29)
    assert math.isclose(Q[4, 4], 3 * h**2 / (4 * d**4))  # domega, (30)
    assert math.isclose(Q[1, 1], h**2 / (2 * d**2))  # dbz, (32) with n = 1
    assert abs(Q[2, 3]) < 1e-18 and abs(Q[1, 4]) < 1e-18  # uncorrelated pairs


def test_weight_numbers_errors():
    with pytest.raises(ValueError, match=r"at least 5 points"):
        weight_numbers(["11", "13"], 100, 100, 150)
    with pytest.raises(ValueError, match=r"cannot separate"):
        weight_numbers(["13", "23", "33", "43", "53"], 100, 100, 150)


# ---------------------------------------------------- rounding of printed numbers
def test_rounding_bound():
    bnd = rounding_bound(POINTS6, 90, 90, 153)
    G = six_point_coefficients(90, 90, 153)
    assert np.allclose(bnd, 0.0005 * np.abs(G).sum(axis=1))
    with pytest.raises(ValueError, match=r"delta must be"):
        rounding_bound(POINTS6, 90, 90, 153, delta=-1)


def test_smallest_parallax_change_recovers_perturbation():
    rng = np.random.default_rng(21)
    x_true = np.array([0.3, -0.2, 0.003, -0.004, 0.005])
    exact = dict(zip(POINTS15, design_matrix(POINTS15, 90, 90, 153) @ x_true + rng.normal(0, 0.005, 15), strict=True))
    rounded = {k: round(v, 3) for k, v in exact.items()}
    ro = relative_orientation(exact, 90, 90, 153, use=POINTS6)
    printed = {"dkappa": round(ro.dkappa, 6), "dphi": round(ro.dphi, 6), "dbz": round(ro.dbz, 3)}
    dec = {"dkappa": 6, "dphi": 6, "dbz": 3}
    res = {k: round(v, 3) for k, v in ro.residuals.items()}
    c = smallest_parallax_change(rounded, 90, 90, 153, printed, dec, residuals=res, use=POINTS6)
    assert c.feasible
    assert c.max_change <= 0.0005 + 1e-9  # the true values are within the rounding
    assert round(c.solution.dkappa, 6) == printed["dkappa"] or abs(c.solution.dkappa - printed["dkappa"]) <= 5e-7 + 1e-12
    # impossible demand: a dkappa far from the data
    far = smallest_parallax_change(rounded, 90, 90, 153, {"dkappa": 1.0}, {"dkappa": 6}, use=POINTS6)
    assert far.feasible and far.max_change > 1.0
    with pytest.raises(ValueError, match=r"printed keys must be"):
        smallest_parallax_change(rounded, 90, 90, 153, {"kappa": 1.0}, {"kappa": 6})


def test_plot_residuals_agg():
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    ro = relative_orientation(DOWDY_A, 100, 100, 150)
    f = plot_residuals(ax, {**ro.residuals, "11a": 0.01}, 100, 100, scale=2000, title="A")
    assert f.scale == 2000.0
    assert ax.get_title() == "A"
    with pytest.raises(ValueError, match=r"known position"):
        plot_residuals(ax, {"11a": 0.01}, 100, 100)
