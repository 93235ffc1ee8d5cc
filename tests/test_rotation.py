"""Tests of numphot.rotation: Molnár (1.1) and (1.2)."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from numphot.rotation import angles_from_matrix, elementary_rotations, project, rotation_matrix

angle = st.floats(-1.2, 1.2)


def test_printed_entries_of_1_1():
    # every a_ij printed under Molnár (1.1), typed in independently
    om, ph, ka = 0.3, -0.2, 0.7
    so, co, sp, cp, sk, ck = np.sin(om), np.cos(om), np.sin(ph), np.cos(ph), np.sin(ka), np.cos(ka)
    printed = np.array([
        [cp * ck, -cp * sk, sp],
        [co * sk + so * sp * ck, co * ck - so * sp * sk, -so * cp],
        [so * sk - co * sp * ck, so * ck + co * sp * sk, co * cp]])
    np.testing.assert_allclose(rotation_matrix(om, ph, ka), printed, atol=1e-15)


def test_sequence_omega_primary():
    Ro, Rp, Rk = elementary_rotations(0.1, 0.2, 0.3)
    np.testing.assert_allclose(rotation_matrix(0.1, 0.2, 0.3), Ro @ Rp @ Rk, atol=1e-15)
    # each elementary rotation turns about its own axis
    np.testing.assert_allclose(Ro @ [1, 0, 0], [1, 0, 0])
    np.testing.assert_allclose(Rp @ [0, 1, 0], [0, 1, 0])
    np.testing.assert_allclose(Rk @ [0, 0, 1], [0, 0, 1])


@settings(max_examples=50, deadline=None)
@given(angle, angle, angle)
def test_orthogonal_and_roundtrip(om, ph, ka):
    A = rotation_matrix(om, ph, ka)
    np.testing.assert_allclose(A @ A.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(A) == pytest.approx(1.0)
    np.testing.assert_allclose(angles_from_matrix(A), (om, ph, ka), atol=1e-12)


def test_vectorized_over_leading_axes():
    rng = np.random.default_rng(0)
    ang = rng.uniform(-0.5, 0.5, (4, 3, 3))
    A = rotation_matrix(ang[..., 0], ang[..., 1], ang[..., 2])
    assert A.shape == (4, 3, 3, 3)
    np.testing.assert_allclose(A[2, 1], rotation_matrix(*ang[2, 1]))
    om, ph, ka = angles_from_matrix(A)
    np.testing.assert_allclose(np.stack([om, ph, ka], -1), ang, atol=1e-13)


def test_gimbal_lock_error():
    with pytest.raises(ValueError, match="pi/2"):
        angles_from_matrix(rotation_matrix(0.1, np.pi / 2, 0.2))


def test_not_a_rotation_and_nan():
    with pytest.raises(ValueError, match="rotation matrix"):
        angles_from_matrix(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="3x3"):
        angles_from_matrix(np.eye(2))
    with pytest.raises(ValueError, match="finite"):
        rotation_matrix(np.nan, 0, 0)


def test_project_is_central_projection():
    # (1.2) equals intersecting the rotated ray with z = -c, computed independently
    rng = np.random.default_rng(1)
    c = 152.0
    xy = rng.uniform(-100, 100, (20, 2))
    A = rotation_matrix(0.05, -0.08, 0.1)
    out = project(A, xy, c)
    for p, q in zip(xy, out, strict=True):
        ray = A @ np.array([p[0], p[1], -c])
        t = -c / ray[2]
        np.testing.assert_allclose(q, t * ray[:2], rtol=1e-13)


def test_project_inverse_and_batch():
    rng = np.random.default_rng(2)
    c = 152.0
    xy = rng.uniform(-100, 100, (3, 7, 2))
    ang = rng.uniform(-0.1, 0.1, (3, 3))
    A = rotation_matrix(ang[:, 0], ang[:, 1], ang[:, 2])
    out = project(A, xy, c)
    back = project(np.swapaxes(A, -1, -2), out, c)
    np.testing.assert_allclose(back, xy, atol=1e-10)
    for i in range(3):
        np.testing.assert_allclose(out[i], project(A[i], xy[i], c), rtol=1e-14)


def test_project_errors():
    with pytest.raises(ValueError, match="Z_t"):
        project(rotation_matrix(0.0, 1.2, 0.0), [[-300.0, 0.0]], 152.0)
    with pytest.raises(ValueError, match="positive"):
        project(np.eye(3), [[1.0, 2.0]], 0.0)
    with pytest.raises(ValueError, match="NaN"):
        project(np.eye(3), [[np.nan, 2.0]], 152.0)
    with pytest.raises(ValueError, match=r"\(\.\.\., n, 2\)"):
        project(np.eye(3), [[1.0, 2.0, 3.0]], 152.0)
