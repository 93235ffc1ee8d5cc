"""Tests of numphot.cvpose: CV poses (R, t) <-> Molnár's elements of relative orientation."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from numphot.cvpose import F, cv_pose_from_elements, elements_from_cv_pose, normalized_coordinates
from numphot.simulate import pair


def _kabsch(P1, P2):
    """R, t with P2 = P1 R^T + t (rows are points), by SVD: an independent way to the pose."""
    m1, m2 = P1.mean(0), P2.mean(0)
    H = (P1 - m1).T @ (P2 - m2)
    U, _, Vt = np.linalg.svd(H)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    return R, m2 - R @ m1


def _truth(p):
    return np.array([p.omega, p.phi, p.kappa, p.tan_tau, p.tan_nu])


def _cv_pose_of_pair(p):
    """The CV pose of a simulated pair from its ground points seen in both CV camera frames."""
    X1 = p.ground @ F.T                                  # left photograph axes -> CV axes
    X2 = ((p.ground - [p.Bx, p.By, p.Bz]) @ p.A) @ F.T   # A^T (X - S''), then CV axes
    return _kabsch(X1, X2)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("kind", ["flat", "hilly"])
def test_noise_free_pair_reproduces_truth(seed, kind):
    # the pose of a pair found from its 3-D points (not from cvpose) gives the true elements
    p = pair(seed=seed, terrain=kind, max_angle=0.08, max_base=0.1)
    R, t = _cv_pose_of_pair(p)
    np.testing.assert_allclose(elements_from_cv_pose(R, t), _truth(p), rtol=0, atol=1e-9)
    # scale of t is irrelevant
    np.testing.assert_allclose(elements_from_cv_pose(R, 7.3 * t), _truth(p), rtol=0, atol=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_epipolar_constraint_with_normalized_coordinates(seed):
    # x2^T [t]x R x1 = 0 for the homogeneous normalized coordinates: conventions agree
    p = pair(seed=seed, terrain="hilly", max_angle=0.1)
    R, t = cv_pose_from_elements(*_truth(p))
    tx = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
    E = tx @ R
    x1 = np.column_stack([normalized_coordinates(p.left_true, p.c), np.ones(15)])
    x2 = np.column_stack([normalized_coordinates(p.right_true, p.c), np.ones(15)])
    residual = np.einsum("ni,ij,nj->n", x2, E, x1)
    assert np.max(np.abs(residual)) < 1e-13
    # X_2 = R X_1 + t with t scaled to |S''|, and every point lies in front of both cameras
    X1 = p.ground @ F.T
    S = np.array([p.Bx, p.By, p.Bz])
    X2 = ((p.ground - S) @ p.A) @ F.T
    np.testing.assert_allclose(X1 @ R.T + t * np.linalg.norm(S), X2, atol=1e-9)
    assert np.all(X1[:, 2] > 0) and np.all(X2[:, 2] > 0)


def test_normalized_coordinates_flip_y():
    out = normalized_coordinates(np.array([[[76.0, -15.2]]]), 152.0)
    np.testing.assert_allclose(out, [[[0.5, 0.1]]])


@settings(max_examples=60, deadline=None)
@given(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(-3.0, 3.0),
       st.floats(-2.0, 2.0), st.floats(-2.0, 2.0))
def test_round_trip(omega, phi, kappa, tan_tau, tan_nu):
    R, t = cv_pose_from_elements(omega, phi, kappa, tan_tau, tan_nu)
    assert abs(np.linalg.det(R) - 1) < 1e-12 and abs(np.linalg.norm(t) - 1) < 1e-12
    np.testing.assert_allclose(elements_from_cv_pose(R, t), [omega, phi, kappa, tan_tau, tan_nu],
                               rtol=0, atol=1e-10)


def test_batch_and_column_vector_t():
    el = np.array([[0.01, 0.02, -0.03, 0.05, 0.0], [0.0, -0.04, 0.2, -0.1, 0.3]])
    R, t = cv_pose_from_elements(*el.T)
    assert R.shape == (2, 3, 3) and t.shape == (2, 3)
    np.testing.assert_allclose(elements_from_cv_pose(R, t), el, atol=1e-12)
    np.testing.assert_allclose(elements_from_cv_pose(R[0], t[0][:, None]), el[0], atol=1e-12)


def test_errors():
    R, t = cv_pose_from_elements(0.01, 0.02, 0.03, 0.0, 0.0)
    with pytest.raises(ValueError, match="positive x component"):
        elements_from_cv_pose(R, -t)
    with pytest.raises(ValueError, match="t is zero"):
        elements_from_cv_pose(R, np.zeros(3))
    with pytest.raises(ValueError, match="rotation"):
        elements_from_cv_pose(2 * R, t)
    with pytest.raises(ValueError, match="shape"):
        elements_from_cv_pose(R, [1.0, 0.0])
    with pytest.raises(ValueError, match="shape"):
        elements_from_cv_pose(R[:2], t)
    with pytest.raises(ValueError, match="NaN"):
        elements_from_cv_pose(R, [np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="principal distance"):
        normalized_coordinates([[1.0, 2.0]], 0.0)
    with pytest.raises(ValueError, match="shape"):
        normalized_coordinates([1.0, 2.0, 3.0], 152.0)


def _hilly_noise_free(seed):
    p = pair(seed=seed, terrain="hilly")
    x1 = normalized_coordinates(p.left_true, p.c)
    x2 = normalized_coordinates(p.right_true, p.c)
    return p, x1, x2


@pytest.mark.parametrize("seed", [1, 2])
def test_with_pycolmap_if_installed(seed):
    # end to end: pycolmap's relative pose of an error-free pair, converted, is the truth
    pycolmap = pytest.importorskip("pycolmap")
    p, x1, x2 = _hilly_noise_free(seed)
    cam = pycolmap.Camera(model="PINHOLE", width=2000, height=2000, params=[1000.0, 1000.0, 0.0, 0.0])
    opts = pycolmap.RANSACOptions()
    opts.max_error = 1e-3
    est = pycolmap.estimate_relative_pose(cam, 1000.0 * x1, cam, 1000.0 * x2, opts)
    pose = est["cam2_from_cam1"]
    el = elements_from_cv_pose(pose.rotation.matrix(), np.asarray(pose.translation))
    np.testing.assert_allclose(el, _truth(p), rtol=0, atol=1e-9)


@pytest.mark.parametrize("seed", [1, 2])
def test_with_opencv_if_installed(seed):
    # OpenCV's 5-point solution has no final refinement: it is exact only to ~1e-6
    cv2 = pytest.importorskip("cv2")
    p, x1, x2 = _hilly_noise_free(seed)
    E, mask = cv2.findEssentialMat(x1, x2, np.eye(3), method=cv2.USAC_ACCURATE, prob=0.99999, threshold=1e-6)
    _, R, t, _ = cv2.recoverPose(E[:3], x1, x2, np.eye(3), mask=mask)
    np.testing.assert_allclose(elements_from_cv_pose(R, t.ravel()), _truth(p), rtol=0, atol=1e-5)
