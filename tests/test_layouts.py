"""Tests of numphot.layouts: Molnár's point distributions A-F2, Hallert's layouts, qvv_summary."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from numphot.data import hallert_dataset
from numphot.adjust import adjust
from numphot.layouts import (
    MOLNAR_LAYOUTS,
    compare_with_printed,
    grid_xy,
    hallert,
    molnar,
    normal_case_design_matrix,
    printed_qvv,
    printed_sqrt_qii,
    qvv_summary,
    simulate_parallaxes,
    simulate_residuals,
)
from numphot.plots.residuals import draw_geometric_weights
from numphot.parallax import design_matrix, nine_point_vv, six_point_vv

ALL = tuple(MOLNAR_LAYOUTS)


# ----------------------------------------------------------------- design matrix
def test_design_matrix_is_molnar_1_21_in_the_normal_case():
    # (1.21) with x'' = x' - b, y'' = y' written out for one point
    x, y, b, c = 30.0, -70.0, 90.0, 152.0
    x2 = x - b
    row = [c + y**2 / c, -x2 * y / c, x2, (x * y - x2 * y) / c, x - x2]
    np.testing.assert_allclose(normal_case_design_matrix([[x, y]], b, c)[0], row)


def test_design_matrix_spans_1_x_y_xy_yy():
    xy = grid_xy([r[0] for r in MOLNAR_LAYOUTS["B"]])
    A = normal_case_design_matrix(xy, 90.0, 152.0)
    x, y = xy.T
    F = np.column_stack([np.ones_like(x), x, y, x * y, y * y])
    # same column space: projecting F onto span(A) changes nothing
    Qa, _ = np.linalg.qr(A)
    np.testing.assert_allclose(Qa @ (Qa.T @ F), F, atol=1e-9)


@pytest.mark.parametrize("bad, match", [
    ([[0.0, 1.0, 2.0]], r"\(n, 2\)"),
    ([[0.0, np.nan]], "NaN"),
])
def test_design_matrix_rejects_bad_points(bad, match):
    with pytest.raises(ValueError, match=match):
        normal_case_design_matrix(bad, 90.0, 152.0)


def test_design_matrix_rejects_bad_base():
    with pytest.raises(ValueError, match="b must be a positive"):
        normal_case_design_matrix([[0.0, 0.0]], 0.0, 152.0)


# ----------------------------------------------------------------- layouts
def test_grid_numbering():
    xy = grid_xy(["1010", "1020", "1030", "1041", "2050"], b=90, d=80)
    np.testing.assert_allclose(xy, [[0, 80], [0, 40], [0, 0], [45, -40], [90, -80]])
    with pytest.raises(ValueError, match="not a point number"):
        grid_xy(["3010"])


@pytest.mark.parametrize("name", ALL)
def test_layout_names_match_the_printed_tables(name):
    names, xy = molnar(name)
    pnames, Q = printed_qvv(name)
    assert names == pnames
    assert xy.shape == (len(names), 2) and Q.shape == (len(names),) * 2
    # every reconstructed point stays within 0.1 b, 0.1 d of its nominal grid place
    # (D: 1020/1040/2020/2040 are second points at the corners, see module docstring)
    nominal = grid_xy(names)
    if name == "D":
        nominal[[1, 3, 6, 8], 1] = nominal[[0, 4, 5, 9], 1]
    assert np.abs(xy - nominal).max() <= 0.1 * 90 + 1e-9


@pytest.mark.parametrize("name", [k for k in ALL if k != "F1"])
def test_reconstructed_diagonal_within_0_05_of_printed(name):
    names, xy = molnar(name)
    _, P = printed_qvv(name)
    q = qvv_summary(xy, names=names).qii
    d = np.abs(q - np.diag(P))
    assert np.nanmax(d) < 0.05, dict(zip(names, d.round(3), strict=True))


def test_F1_all_but_the_doubtful_cell_within_0_05():
    names, xy = molnar("F1")
    _, P = printed_qvv("F1")
    q = qvv_summary(xy, names=names).qii
    i = names.index("1031")
    d = np.abs(q - np.diag(P))
    assert np.nanmax(np.delete(d, i)) < 0.05
    # the printed 0.72 breaks the row-sum rule Q_vv 1 = 0 by 0.04 ...
    assert abs(np.nansum(P[i])) > 0.035
    # ... while the reconstruction (2/3) keeps it
    assert q[i] == pytest.approx(2 / 3, abs=1e-9)


@pytest.mark.parametrize("name", ALL)
def test_reconstructed_matrix_close_to_printed(name):
    names, xy = molnar(name)
    _, P = printed_qvv(name)
    e = (qvv_summary(xy, names=names).Qvv - P)[~np.isnan(P)]
    assert np.sqrt(np.mean(e**2)) < 0.02
    assert np.abs(e).max() < 0.06


@pytest.mark.parametrize("name", ["B", "C", "D", "E"])
def test_three_digit_tables(name):
    names, xy = molnar(name)
    _, s = printed_sqrt_qii(name)
    assert np.abs(qvv_summary(xy).sqrt_qii - s).max() < 0.02
    # the printed columns themselves obey (2.21): sum q_ii = r = n - 5
    assert np.sum(s**2) == pytest.approx(len(names) - 5, abs=0.01)


@pytest.mark.parametrize("name", ["B", "C", "D", "E"])
def test_printed_rows_sum_to_zero(name):
    # a constant is in the column space of (1.21), so Q_vv 1 = 0 row by row
    _, P = printed_qvv(name)
    complete = ~np.isnan(P).any(axis=1)
    assert complete.sum() >= len(P) - 2
    assert np.abs(P[complete].sum(axis=1)).max() <= 0.05


def test_D_has_points_doubled_at_the_corners():
    names, P = printed_qvv("D")
    # identical rows of A give q_ii - q_ij = 1 and equal other cells
    assert P[0, 0] - P[0, 1] == pytest.approx(1.0)
    np.testing.assert_allclose(P[0, 2:], P[1, 2:])
    names, xy = molnar("D")
    assert np.array_equal(xy[0], xy[1])


def test_D_singular_submatrix_1030_2030():
    names, xy = molnar("D")
    s = qvv_summary(xy, names=names)
    pair = s.dependent_pairs[0]
    assert (names[pair[0]], names[pair[1]]) == ("1030", "2030")
    assert pair[2] == pytest.approx(-1.0, abs=0.01)
    assert "1030-2030" in " ".join(s.warnings())
    # the printed submatrix is singular as well: 0.38*0.42 - 0.40^2 ~ 0
    _, P = printed_qvv("D")
    assert abs(P[2, 2] * P[7, 7] - P[2, 7] ** 2) < 0.002


def test_C_has_no_dependent_pairs_and_no_weak_points():
    names, xy = molnar("C")
    s = qvv_summary(xy, names=names)
    assert s.dependent_pairs == () and s.weak == () and s.warnings() == []


def test_qvv_does_not_depend_on_c_b_d():
    names, xy = molnar("B")
    s1 = qvv_summary(xy, b=90.0, c=152.0)
    names, xy2 = molnar("B", b=60.0, d=110.0)
    s2 = qvv_summary(xy2, b=60.0, c=88.0)
    np.testing.assert_allclose(s1.Qvv, s2.Qvv, atol=1e-10)


def test_two_columns_slide_independently():
    xy = grid_xy([r[0] for r in MOLNAR_LAYOUTS["C"]])   # exactly two columns
    moved = xy.copy()
    moved[5:, 1] += 17.0      # right column 17 mm up
    np.testing.assert_allclose(qvv_summary(xy).Qvv, qvv_summary(moved).Qvv, atol=1e-10)


def test_unknown_layout():
    with pytest.raises(ValueError, match="unknown Molnár point distribution"):
        molnar("G")
    assert molnar("f")[0] == molnar("F1")[0]


# ----------------------------------------------------------------- Hallert
def test_hallert_layouts_and_von_gruber_rank_one():
    names, xy = hallert(6, b=100, d=100)
    s = qvv_summary(xy, b=100.0, names=names)
    w = np.array([1, -1, -2, 2, 1, -1], dtype=float)
    np.testing.assert_allclose(s.Qvv, np.outer(w, w) / (w @ w), atol=1e-12)
    # same Q_vv from Hallert's own y-parallax design matrix (1)-(5)
    Ah = design_matrix(names, 100, 100, 150)
    np.testing.assert_allclose(adjust(Ah, np.zeros(6)).Qvv, s.Qvv, atol=1e-12)
    # and Hallert (6) is p^T Q_vv p
    p = np.array([hallert_dataset("A", "Dowdy").parallaxes()[n] for n in names])  # appendix 2.1
    assert p @ s.Qvv @ p == pytest.approx(six_point_vv(dict(zip(names, p, strict=True))))


def test_hallert_9_is_eq_8():
    names, xy = hallert(9)
    Q = qvv_summary(xy, names=names).Qvv
    rng = np.random.default_rng(3)
    p = rng.normal(0, 0.01, 9)
    assert p @ Q @ p == pytest.approx(nine_point_vv(dict(zip(names, p, strict=True))), rel=1e-10)
    assert hallert(15)[1].shape == (15, 2)
    with pytest.raises(ValueError, match="6, 9 or 15"):
        hallert(7)


# ----------------------------------------------------------------- qvv_summary
def test_summary_errors():
    names, xy = molnar("E")
    with pytest.raises(ValueError, match="at least 6 points"):
        qvv_summary(xy[:5])
    with pytest.raises(ValueError, match="singular configuration"):
        qvv_summary(np.column_stack([np.zeros(8), np.linspace(-90, 90, 8)]))
    bad = xy.copy()
    bad[2, 0] = np.nan
    with pytest.raises(ValueError, match="'1050' has a NaN"):
        qvv_summary(bad, names=names)
    with pytest.raises(ValueError, match="names"):
        qvv_summary(xy, names=names[:3])


def test_r_1_and_an_uncheckable_point():
    names, xy = molnar("A")
    s = qvv_summary(xy, names=names)
    assert s.r == 1 and any("r = 1" in t for t in s.warnings())
    # six points in two rows y = +-d cannot tell y^2 from a constant; the seventh
    # point at the centre alone separates them, so its residual is always 0
    xy7 = np.array([[0, 90], [45, 90], [90, 90], [0, -90], [45, -90], [90, -90], [0, 0.0]])
    names7 = ("1010", "1011", "2010", "1050", "1051", "2050", "1030")
    s7 = qvv_summary(xy7, names=names7)
    assert s7.uncheckable == (6,) and s7.Qvv[6, 6] == pytest.approx(0, abs=1e-12)
    assert "cannot be checked (q_ii = 0): 1030" in s7.warnings()[0]


pts = st.lists(st.tuples(st.floats(-100, 100), st.floats(-100, 100)), min_size=6, max_size=20)


@settings(max_examples=40, deadline=None)
@given(pts)
def test_identities_2_18_to_2_21(p):
    xy = np.array(p)
    try:
        s = qvv_summary(xy)
    except ValueError:
        return          # singular configurations are refused, not mis-computed
    Q = s.Qvv
    np.testing.assert_allclose(Q @ Q, Q, atol=1e-8)                          # (2.18), (2.19)
    assert s.trace == pytest.approx(s.r, abs=1e-8)                           # (2.21)
    q = np.diag(Q)
    assert np.all(Q**2 <= np.outer(q, q) + 1e-9)                             # (2.20), squared
    assert np.all(q >= -1e-12) and np.all(q <= 1 + 1e-12)


# ----------------------------------------------------------------- helpers of the chapter
def test_compare_with_printed_reports_the_fit():
    cmp = compare_with_printed("E")
    assert cmp.max_diag_diff < 0.01 and cmp.rms_all < 0.005
    assert cmp.table().splitlines()[0].split() == ["point", "print", "reconstr.", "diff"]
    assert "--" in compare_with_printed("C").table().splitlines()[1]     # blank printed cell


def test_simulate_parallaxes_and_2_2():
    names, xy = molnar("C")
    A, l, e = simulate_parallaxes(xy, seed=4, blunder=(3, 0.05))
    res = adjust(A, l)
    np.testing.assert_allclose(res.v, -res.Qvv @ e, atol=1e-12)           # (2.2), W = I
    with pytest.raises(ValueError, match="blunder index"):
        simulate_parallaxes(xy, blunder=(10, 0.05))
    with pytest.raises(ValueError, match="5 values"):
        simulate_parallaxes(xy, elements=(0.0, 0.0))


def test_simulated_residuals_give_2_3_and_2_5():
    names, xy = molnar("B")
    Q = qvv_summary(xy).Qvv
    V = simulate_residuals(Q, sigma=0.01, n_sim=6000, seed=1)
    q = np.diag(Q)
    np.testing.assert_allclose(V.var(axis=0) / 1e-4, q, rtol=0.08)        # (2.3)
    assert abs(((V**2) / q).sum(axis=1).mean() / len(q) / 1e-4 - 1) < 0.02  # (2.5), App. IX


def test_draw_geometric_weights_marks_weak_points_and_pairs():
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    names, xy = molnar("D")
    circles = draw_geometric_weights(ax, names, xy, b=90, d=90)
    s = qvv_summary(xy, names=names)
    np.testing.assert_allclose(np.sqrt(circles.get_sizes()) / 40.0, s.sqrt_qii)
    assert len(ax.lines) == len(s.dependent_pairs) == 1


def test_design_matrix_is_the_derivative_of_the_exact_model():
    """Row of (1.21) = d y0'' / d(domega, dphi, dkappa, tan_tau, tan_nu) at zero, from (1.1), (1.2), (1.7)."""
    from numphot.rotation import project, rotation_matrix

    b, c = 90.0, 152.0
    names, left = molnar("B", b=b)
    right = left - [b, 0.0]

    def y0(p):
        om, ph, ka, tt, tn = p
        xt, yt = project(rotation_matrix(om, ph, ka), right, c).T
        x1, y1 = left.T
        return yt + (x1 * yt - xt * y1) / c * tt + (x1 - xt) * tn      # (1.7)

    h = 1e-6
    J = np.column_stack([(y0(h * e) - y0(-h * e)) / (2 * h) for e in np.eye(5)])
    np.testing.assert_allclose(J, normal_case_design_matrix(left, b, c), rtol=1e-6, atol=1e-6)
