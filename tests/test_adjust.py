"""Tests of numphot.adjust: the identities of Molnár part 2 and App. VIII-X."""
import itertools
import warnings

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from numphot.adjust import NothingCheckedWarning, adjust


# ----------------------------------------------------------------- strategies
@st.composite
def problems(draw, weights=("none", "diag", "full"), min_r=1):
    """A random well-conditioned adjustment problem (A, l, P)."""
    u = draw(st.integers(1, 5))
    n = draw(st.integers(u + min_r, u + 8))
    seed = draw(st.integers(0, 2**32 - 1))
    kind = draw(st.sampled_from(weights))
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, u)) * rng.uniform(0.1, 10, size=u)  # columns in different "units"
    l = rng.normal(size=n)
    if kind == "none":
        P = None
    elif kind == "diag":
        P = rng.uniform(0.2, 5.0, size=n)
    else:
        M = rng.normal(size=(n, n))
        P = M @ M.T + n * np.eye(n)
    return A, l, P


def _Pmat(P, n):
    if P is None:
        return np.eye(n)
    return np.diag(P) if np.ndim(P) == 1 else P


def _reference(A, l, P):
    """Textbook normal-equation solution (used only to cross-check)."""
    Pm = _Pmat(P, len(l))
    N = A.T @ Pm @ A
    Qxx = np.linalg.inv(N)
    x = Qxx @ A.T @ Pm @ l
    Qvv = np.linalg.inv(Pm) - A @ Qxx @ A.T
    return x, Qxx, Qvv


# ------------------------------------------------------------------ basics
@settings(max_examples=60, deadline=None)
@given(problems())
def test_matches_normal_equations(prob):
    A, l, P = prob
    res = adjust(A, l, P)
    x, Qxx, Qvv = _reference(A, l, P)
    np.testing.assert_allclose(res.x, x, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(res.Qxx, Qxx, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(res.Qvv, Qvv, atol=1e-9)
    np.testing.assert_allclose(res.v, A @ res.x - l, atol=1e-12)  # v = A x - l (VIII.1)


@settings(max_examples=60, deadline=None)
@given(problems())
def test_qvv_symmetric_idempotent_trace_r(prob):
    A, l, P = prob
    res = adjust(A, l, P)
    Pm = _Pmat(P, res.n)
    QP = res.Qvv @ Pm
    assert np.allclose(res.Qvv, res.Qvv.T, atol=1e-12)  # symmetric
    assert np.allclose(QP @ QP, QP, atol=1e-9)  # Qvv P idempotent
    assert np.isclose(np.trace(QP), res.r, atol=1e-9)  # (2.21)
    assert np.isclose(res.redundancy_numbers.sum(), res.r, atol=1e-9)
    # residuals are orthogonal (in the metric P) to the columns of A: A^T P v = 0
    assert np.allclose(A.T @ Pm @ res.v, 0, atol=1e-9 * (1 + np.abs(A).max()))


@settings(max_examples=60, deadline=None)
@given(problems(weights=("none",)))
def test_molnar_2_18_to_2_20_unit_weights(prob):
    A, l, _ = prob
    Q = adjust(A, l).Qvv
    d = np.diag(Q)
    np.testing.assert_allclose(d, (Q**2).sum(axis=1), atol=1e-10)  # (2.18) q_ii = sum_k q_ik^2
    np.testing.assert_allclose(Q, Q @ Q.T, atol=1e-10)  # (2.19) q_ij = sum_k q_ik q_jk
    # (2.20) |q_ij| <= sqrt(q_ii q_jj) (Cauchy-Schwarz; the OCR prints q_ii q_jj without the root)
    assert np.all(np.abs(Q) <= np.sqrt(np.outer(d, d)) + 1e-12)
    assert np.all(d >= -1e-12) and np.all(d <= 1 + 1e-12)


@settings(max_examples=40, deadline=None)
@given(problems())
def test_v_equals_minus_qvv_w_eps(prob):
    """(2.2): for l = A x_true + eps the residuals are v = -Qvv W eps."""
    A, _, P = prob
    n, u = A.shape
    rng = np.random.default_rng(1)
    x_true = rng.normal(size=u)
    eps = rng.normal(size=n)
    l = A @ x_true + eps
    res = adjust(A, l, P)
    W = _Pmat(P, n)
    np.testing.assert_allclose(res.v, -res.Qvv @ W @ eps, atol=1e-9)


# -------------------------------------------------------------- leave out
def _brute_force_loo(A, l, P, idx):
    keep = np.setdiff1d(np.arange(len(l)), idx)
    Pk = None if P is None else (P[keep] if np.ndim(P) == 1 else None)
    sub = adjust(A[keep], l[keep], Pk)
    return A[idx] @ sub.x - l[idx]


@settings(max_examples=60, deadline=None)
@given(problems(weights=("none", "diag"), min_r=2))
def test_leave_one_out_equals_readjustment(prob):
    """(2.6): v_minus from the one adjustment equals re-adjusting without the point."""
    A, l, P = prob
    res = adjust(A, l, P)
    loo = res.leave_one_out_residuals()
    for i in range(res.n):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NothingCheckedWarning)
            brute = _brute_force_loo(A, l, P, [i])[0]
        assert np.isclose(loo[i], brute, rtol=1e-8, atol=1e-10)


@settings(max_examples=40, deadline=None)
@given(problems(weights=("none", "diag"), min_r=3))
def test_leave_out_groups_equals_readjustment(prob):
    """(2.6)-(2.9) for groups of two."""
    A, l, P = prob
    res = adjust(A, l, P)
    for pair in list(itertools.combinations(range(res.n), 2))[:6]:
        np.testing.assert_allclose(res.leave_out(pair), _brute_force_loo(A, l, P, list(pair)), rtol=1e-7, atol=1e-9)


def test_leave_out_correlated_equals_blunder_parameters():
    """For correlated observations leave_out estimates blunder parameters of the group."""
    rng = np.random.default_rng(3)
    n, u = 9, 3
    A = rng.normal(size=(n, u))
    l = rng.normal(size=n)
    M = rng.normal(size=(n, n))
    P = M @ M.T + n * np.eye(n)
    group = [2, 5]
    C = np.zeros((n, 2))
    C[group, [0, 1]] = 1.0
    aug = adjust(np.hstack([A, -C]), l, P)  # A x - C nabla = l + v
    # the estimated blunders of the group; for uncorrelated observations they are A_k x_(k) - l_k
    np.testing.assert_allclose(adjust(A, l, P).leave_out(group), aug.x[u:], atol=1e-10)
    Pd = np.diag(P).copy()
    aug_d = adjust(np.hstack([A, -C]), l, Pd)
    keep = np.setdiff1d(np.arange(n), group)
    sub = adjust(A[keep], l[keep], Pd[keep])
    np.testing.assert_allclose(aug_d.x[u:], A[group] @ sub.x - l[group], atol=1e-10)


@settings(max_examples=40, deadline=None)
@given(problems(weights=("none",), min_r=3))
def test_appendix_x_identity(prob):
    """(2.8)/(2.9): (I - A_i Qxx+ A_i^T)^-1 = I + A_i Qxx- A_i^T."""
    A, l, _ = prob
    full = adjust(A, l)
    idx = [0, 1]
    keep = np.arange(2, len(l))
    part = adjust(A[keep], l[keep])
    Ai = A[idx]
    lhs = np.linalg.inv(np.eye(2) - Ai @ full.Qxx @ Ai.T)
    rhs = np.eye(2) + Ai @ part.Qxx @ Ai.T
    np.testing.assert_allclose(lhs, rhs, rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(full.Qvv[np.ix_(idx, idx)], np.linalg.inv(rhs), atol=1e-9)


def test_scaled_normalized_mdb_consistent():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(12, 4))
    l = rng.normal(size=12)
    res = adjust(A, l)
    q = np.diag(res.Qvv)
    np.testing.assert_allclose(res.scaled_residuals, res.v / np.sqrt(q))  # (2.4)
    np.testing.assert_allclose(res.leave_one_out_residuals(), res.scaled_residuals / np.sqrt(q))  # (2.6)
    np.testing.assert_allclose(res.normalized_residuals(0.5), res.scaled_residuals / 0.5)
    np.testing.assert_allclose(res.minimal_detectable_blunder(0.01), 3 * 0.01 / np.sqrt(q))  # (2.14)


# ---------------------------------------------------------- Monte Carlo
def test_sigma0_and_scaled_reference_variance_are_unbiased():
    """E[sigma0^2] = sigma^2 and E[(2.5)] = sigma^2 (App. IX), also with weights."""
    rng = np.random.default_rng(42)
    n, u, sigma = 10, 4, 0.01
    A = rng.normal(size=(n, u))
    p = rng.uniform(0.5, 4.0, size=n)
    x_true = rng.normal(size=u)
    s0, s5 = [], []
    for _ in range(4000):
        l = A @ x_true + rng.normal(size=n) * sigma / np.sqrt(p)
        res = adjust(A, l, p)
        s0.append(res.sigma0**2)
        s5.append(res.reference_variance_scaled())
    # relative standard error of the mean of sigma0^2 is sqrt(2/r)/sqrt(4000) ~ 1 %
    assert abs(np.mean(s0) / sigma**2 - 1) < 0.04
    assert abs(np.mean(s5) / sigma**2 - 1) < 0.04


# ------------------------------------------------------------- errors
def test_error_messages():
    A = np.ones((4, 2))
    A[:, 1] = np.arange(4)
    l = np.zeros(4)
    with pytest.raises(ValueError, match="A has 4 rows .* l has 3"):
        adjust(A, l[:3])
    with pytest.raises(ValueError, match="non-finite"):
        adjust(A, np.array([0, np.nan, 0, 0]))
    with pytest.raises(ValueError, match="cannot determine 2 unknowns"):
        adjust(A[:1], l[:1])
    with pytest.raises(ValueError, match="must be a matrix"):
        adjust(np.ones(4), l)
    with pytest.raises(ValueError, match="weights must be positive"):
        adjust(A, l, P=np.array([1, 1, 0, 1]))
    with pytest.raises(ValueError, match="symmetric"):
        adjust(A, l, P=np.triu(np.ones((4, 4))) + 4 * np.eye(4))
    with pytest.raises(ValueError, match="positive definite"):
        adjust(A, l, P=np.ones((4, 4)))  # symmetric but singular


def test_rank_deficiency_names_the_unknowns():
    t = np.arange(5.0)
    A = np.column_stack([np.ones(5), t, 2 * t, t**2])
    with pytest.raises(ValueError, match="b with c"):
        adjust(A, t, names=["a", "b", "c", "d"])
    with pytest.raises(ValueError, match="zero column"):
        adjust(np.column_stack([np.ones(5), np.zeros(5)]), t)


def test_zero_redundancy_warns_and_works():
    A = np.eye(3)
    with pytest.warns(NothingCheckedWarning, match="nothing is checked"):
        res = adjust(A, np.arange(3.0))
    assert res.r == 0 and np.allclose(res.v, 0) and np.isnan(res.sigma0)
    assert np.all(np.isnan(res.scaled_residuals))
    assert np.all(np.isinf(res.minimal_detectable_blunder(1.0)))


def test_leave_out_errors():
    rng = np.random.default_rng(5)
    res = adjust(rng.normal(size=(7, 5)), rng.normal(size=7))
    with pytest.raises(ValueError, match="at most r"):
        res.leave_out([0, 1, 2])
    with pytest.raises(ValueError, match="repeat"):
        res.leave_out([1, 1])
    with pytest.raises(ValueError, match="0..6"):
        res.leave_out([9])
    with pytest.raises(ValueError, match="positive"):
        res.normalized_residuals(0)


def test_leave_one_out_to_1e_10_on_a_relative_orientation():
    """(2.6) equals re-adjusting without the point, to 1e-10 mm, on Molnár's layout B."""
    from numphot.layouts import molnar, normal_case_design_matrix

    names, xy = molnar("B")
    A = normal_case_design_matrix(xy, 90.0, 152.0)
    rng = np.random.default_rng(11)
    l = A @ rng.normal(0, 1e-3, size=5) + rng.normal(0, 0.01, size=len(names))
    l[0] += 0.05  # a blunder in 1010
    res = adjust(A, l)
    loo = res.leave_one_out_residuals()
    brute = np.array([_brute_force_loo(A, l, None, [i])[0] for i in range(len(names))])
    assert np.max(np.abs(loo - brute)) < 1e-10
