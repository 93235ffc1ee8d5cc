"""Tests of numphot.simulate: the simulated truth is geometrically consistent."""
import numpy as np
import pytest

from numphot.rotation import project
from numphot.simulate import (DISTRIBUTIONS, FIDUCIALS, molnar_point_names, nominal_positions,
                              pair, parse_point_name, strip, terrain)


def coplanarity(p):
    """det[B; (x', y', -c); A (x'', y'', -c)] per point -- independent of stereogram.py."""
    B = np.array([p.Bx, p.By, p.Bz])
    c = p.c
    u = np.column_stack([p.left_true, np.full(len(p.names), -c)])
    w = np.column_stack([p.right_true, np.full(len(p.names), -c)]) @ p.A.T
    return np.array([np.linalg.det(np.array([B, a, b])) for a, b in zip(u, w, strict=True)])


def test_names_follow_molnar_examples():
    b = molnar_point_names(5)
    assert b == DISTRIBUTIONS["B"]
    assert set(DISTRIBUTIONS["E"]) <= set(b) and set(DISTRIBUTIONS["F1"]) <= set(b)
    assert molnar_point_names(5, photo=2, columns=(0,)) == ["2010", "2020", "2030", "2040", "2050"]
    assert parse_point_name("1051") == (1, 5, 1)
    xy = nominal_positions(DISTRIBUTIONS["E"], b=90, d=80)
    np.testing.assert_allclose(xy[DISTRIBUTIONS["E"].index("1011")], [45, 80])
    for bad in ("10100", "abc", "1002", "1000"):
        with pytest.raises(ValueError, match="Molnár point number"):
            parse_point_name(bad)
    with pytest.raises(ValueError, match="between 1 and 9"):
        molnar_point_names(10)


def test_terrain():
    assert np.all(terrain("flat")(np.arange(5), 0) == -152.0)
    z = terrain("hilly", seed=4)(*np.meshgrid(np.linspace(-50, 150, 30), np.linspace(-90, 90, 30)))
    assert np.ptp(z) > 3.0 and np.all(np.abs(z + 152) <= 15.2 + 1e-9)
    np.testing.assert_array_equal(terrain("hilly", 4)(3.0, 4.0), terrain("hilly", 4)(3.0, 4.0))
    with pytest.raises(ValueError, match="flat' or 'hilly"):
        terrain("steep")


@pytest.mark.parametrize("kind", ["flat", "hilly"])
def test_pair_truth_is_consistent(kind):
    p = pair(terrain=kind, seed=5, max_angle=0.1, jitter=3.0)
    # coplanarity of base and both rays holds for the error-free coordinates
    assert np.max(np.abs(coplanarity(p))) < 1e-8
    # ground points project back into the left photograph (left = model system)
    np.testing.assert_allclose(-p.c * p.ground[:, :2] / p.ground[:, 2:], p.left_true, atol=1e-10)
    # ... and into the right one through A^T (X - S'')
    V = (p.ground - [p.Bx, p.By, p.Bz]) @ p.A
    np.testing.assert_allclose(-p.c * V[:, :2] / V[:, 2:], p.right_true, atol=1e-10)
    # the right photograph transformed by (1.2) is a central projection from S'' with parallel axes
    xt = project(p.A, p.right_true, p.c)
    G = p.ground - [p.Bx, p.By, p.Bz]
    np.testing.assert_allclose(xt, -p.c * G[:, :2] / G[:, 2:], atol=1e-10)
    np.testing.assert_array_equal(p.left, p.left_true)      # no errors asked for


def test_pair_errors_seeded_and_blunders():
    kw = dict(seed=7, sigma_x=0.1, sigma_y=0.01, blunders={"2010": 0.05, "1030": (0.2, 0.0)})
    p, q = pair(**kw), pair(**kw)
    np.testing.assert_array_equal(p.right, q.right)
    i, j = p.index("2010"), p.index("1030")
    assert p.blunders == {"2010": (0.0, 0.05), "1030": (0.2, 0.0)}
    big = pair(names=molnar_point_names(5) , seed=1, sigma_x=0.1, sigma_y=0.01, noise_on="right")
    np.testing.assert_array_equal(big.left, big.left_true)
    assert not np.allclose(pair(seed=8).omega, pair(seed=9).omega)
    # the blunder is exactly added on top of the random error of the same seed
    base = pair(seed=7, sigma_x=0.1, sigma_y=0.01)
    np.testing.assert_allclose(p.right[i] - base.right[i], [0.0, 0.05], atol=1e-15)
    np.testing.assert_allclose(p.right[j] - base.right[j], [0.2, 0.0], atol=1e-15)


def test_pair_noise_statistics():
    p = pair(names=[str(1000 * k + 10 * r + m) for k in (1, 2) for r in range(1, 6) for m in (0, 1)],
             seed=2, sigma_x=0.1, sigma_y=0.01)
    e = np.concatenate([p.left - p.left_true, p.right - p.right_true])
    assert 0.05 < e[:, 0].std() < 0.15 and 0.005 < e[:, 1].std() < 0.015


def test_image_error_hook_and_fiducials():
    def shrink(xy, photo):           # a film shrinkage of 1e-4 on the right photograph only
        return -1e-4 * xy if photo == "right" else np.zeros_like(xy)
    p = pair(seed=1, image_error=shrink)
    np.testing.assert_allclose(p.right, p.right_true * (1 - 1e-4))
    np.testing.assert_allclose(p.fiducials_right, FIDUCIALS * (1 - 1e-4))
    np.testing.assert_array_equal(p.fiducials_left, FIDUCIALS)
    with pytest.raises(ValueError, match="image_error"):
        pair(image_error=lambda xy, photo: 0.0)


def test_pair_bad_input():
    with pytest.raises(ValueError, match="unknown point"):
        pair(blunders={"9999": 0.1})
    with pytest.raises(ValueError, match="positive"):
        pair(c=-1)
    with pytest.raises(ValueError, match="unknown distribution"):
        pair(names="Z")
    with pytest.raises(ValueError, match=">= 0"):
        pair(sigma_y=-0.01)


def test_strip_models_and_pass_points():
    s = strip(4, seed=3, sigma_x=0.0, sigma_y=0.0)
    assert s.n_models == 4 and s.images.shape == (5, len(s.names), 2)
    for j in range(1, 5):
        m = s.model(j)
        assert np.max(np.abs(coplanarity(m))) < 1e-8       # relative truth of model j
        np.testing.assert_allclose(-m.c * m.ground[:, :2] / m.ground[:, 2:], m.left_true, atol=1e-10)
    # pass points of models 1 and 2 are the right column of model 1 and the left column of model 2
    pp = s.pass_point_names(1)
    assert pp == s.model_names(1)[-5:] == s.model_names(2)[:5]
    # a pass point is imaged on three photographs, a point of the intermediate column on two
    on = np.isfinite(s.images[:, :, 0])
    assert on[:, s.names.index("2030")].sum() == 3 and on[:, s.names.index("2031")].sum() == 2
    # strip system = photograph 1
    np.testing.assert_array_equal(s.stations[0], 0.0)
    np.testing.assert_allclose(s.rotation(1), np.eye(3))


def test_strip_transfer_errors_only_off_home_photo():
    s = strip(2, seed=4, sigma_transfer=0.02, blunders={(3, "2030"): (0.0, 0.1)})
    e = s.images - s.images_true
    k = s.names.index("2030")
    np.testing.assert_array_equal(e[1, k], 0.0)                 # home photograph 2: no error
    assert np.all(np.abs(e[0, k]) > 0) and e[2, k, 1] != 0      # transferred to 1 and 3
    assert s.blunders == {(3, "2030"): (0.0, 0.1)}
    with pytest.raises(ValueError, match="not on photograph"):
        strip(2, blunders={(1, "3010"): 0.1})
    with pytest.raises(ValueError, match="at least one model"):
        strip(0)


def test_systematic_hook_integration():
    systematic = pytest.importorskip("numphot.systematic")
    hook = systematic.image_error_hook(distortion={"c3": -1e-9})
    p = pair(seed=3, image_error=hook)
    assert np.max(np.abs(p.right - p.right_true)) > 1e-4           # the distortion is there
    fixed = systematic.correct_image_coordinates(p.right, distortion={"c3": -1e-9})
    np.testing.assert_allclose(fixed, p.right_true, atol=1e-9)
