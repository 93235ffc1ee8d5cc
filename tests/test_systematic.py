"""Tests of numphot.systematic (Molnár Appendix I)."""
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from numphot.systematic import (
    add_radial_distortion,
    add_refraction,
    affine_fiducial_transformation,
    correct_radial_distortion,
    correct_refraction,
    hyperbolic_fiducial_transformation,
    radial_distortion_correction,
    refraction_constant,
    refraction_correction,
    strip_deformation_statistics,
    HyperbolicTransformation,
)

CORNERS = np.array([[-110.0, 110.0], [110.0, 110.0], [110.0, -110.0], [-110.0, -110.0]])
SIDES = np.array([[-113.0, 0.0], [0.0, 113.0], [113.0, 0.0], [0.0, -113.0]])


def known_film(a13=2e-7, a23=-4e-7):
    """A correction transformation with known coefficients (measured -> calibrated)."""
    a = np.array([[1.0004, 0.0002, a13], [-0.0001, 0.9993, a23]])
    return HyperbolicTransformation(a=a, x1=np.array([-109.95, 109.9]), X1=CORNERS[0].copy(),
                                    residuals=np.zeros((4, 2)), r=0, sigma0=float("nan"))


# ------------------------------------------------------------ hyperbolic (I.1)
def test_hyperbolic_recovers_known_coefficients():
    T0 = known_film()
    measured = T0.inverse(CORNERS, two_stage=False)
    T = hyperbolic_fiducial_transformation(measured, CORNERS)
    np.testing.assert_allclose(T.a, T0.a, rtol=0, atol=1e-12)
    np.testing.assert_allclose(T.apply(measured, two_stage=False), CORNERS, atol=1e-10)
    assert T.r == 0 and np.isnan(T.sigma0)


def test_hyperbolic_is_linear_along_fiducial_lines():
    """(I.1) interpolates the deformation linearly along lines x = const and y = const."""
    T = known_film()
    t = np.linspace(0, 1, 7)
    line = np.column_stack([np.full(7, 50.0), -100 + 200 * t])
    out = T.apply(line, two_stage=False)
    second_diff = np.diff(out, 2, axis=0)
    np.testing.assert_allclose(second_diff, 0.0, atol=1e-10)


def test_two_stage_differs_from_direct_by_far_less_than_a_micrometre():
    T = known_film(a13=4e-7, a23=-4e-7)  # 20 um of torsion over 23 cm
    g = np.stack(np.meshgrid(np.linspace(-110, 110, 9), np.linspace(-110, 110, 9)), -1).reshape(-1, 2)
    diff = np.abs(T.apply(g, two_stage=True) - T.apply(g, two_stage=False)).max()
    assert 0 < diff < 1e-4  # mm


def test_inverse_round_trip_two_stage():
    T = known_film()
    g = np.random.default_rng(1).uniform(-110, 110, (50, 2))
    np.testing.assert_allclose(T.apply(T.inverse(g)), g, atol=1e-10)


def test_statistics_of_known_deformation():
    T = known_film(a13=2e-7, a23=-4e-7)
    stats = T.statistics(S=230.0)
    assert stats["torsion_x"] == pytest.approx(2e-7 * 230**2)
    assert stats["torsion_y"] == pytest.approx(-4e-7 * 230**2)
    assert stats["scale_x"] == pytest.approx(np.hypot(1.0004, -0.0001))
    # (I.3) as printed: row norms
    expected = (np.sqrt((1.0004**2 + 0.0002**2) / (0.0001**2 + 0.9993**2)) - 1) * 230
    assert stats["affine_deformation"] == pytest.approx(expected)
    assert stats["affinity"] == pytest.approx(stats["scale_x"] / stats["scale_y"] - 1)


def test_non_orthogonality_of_a_pure_shear():
    shear = 1e-3
    cal = CORNERS
    meas = cal.copy()
    meas[:, 0] = cal[:, 0] - shear * cal[:, 1]  # measured x axis sheared
    T = hyperbolic_fiducial_transformation(meas, cal)
    assert T.statistics()["non_orthogonality"] == pytest.approx(shear, rel=1e-3)
    assert abs(T.a[0, 2]) < 1e-15 and abs(T.a[1, 2]) < 1e-15


def test_hyperbolic_redundant_fiducials_give_residuals():
    T0 = known_film()
    cal = np.vstack([CORNERS, SIDES])
    meas = T0.inverse(cal, two_stage=False)
    meas[5] += [0.004, -0.003]  # a reading error on a side fiducial
    T = hyperbolic_fiducial_transformation(meas, cal)
    assert T.r == 4
    assert np.all(T.residuals[0] == 0)
    assert np.abs(T.residuals).max() > 1e-3
    assert T.sigma0 > 0


def test_hyperbolic_input_errors():
    with pytest.raises(ValueError, match="at least 4"):
        hyperbolic_fiducial_transformation(CORNERS[:3], CORNERS[:3])
    with pytest.raises(ValueError, match=r"shape \(n, 2\)"):
        hyperbolic_fiducial_transformation(np.zeros((4, 3)), CORNERS)
    bad = CORNERS.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="row 2 \\(y\\)"):
        hyperbolic_fiducial_transformation(bad, CORNERS)
    line = np.column_stack([np.linspace(-100, 100, 4), np.linspace(-50, 50, 4)])
    with pytest.raises(ValueError, match="collinear"):
        hyperbolic_fiducial_transformation(line, CORNERS)
    with pytest.raises(ValueError, match="match row by row"):
        hyperbolic_fiducial_transformation(CORNERS, np.vstack([CORNERS, SIDES]))


# ------------------------------------------------------------------ affine
def test_affine_side_fiducials():
    M = np.array([[1.0003, -0.0002], [0.0001, 0.9995]])
    t = np.array([0.02, -0.01])
    meas = np.linalg.solve(M, (SIDES - t).T).T
    T = affine_fiducial_transformation(meas, SIDES)
    np.testing.assert_allclose(T.M, M, atol=1e-12)
    np.testing.assert_allclose(T.t, t, atol=1e-12)
    assert T.r == 1
    np.testing.assert_allclose(T.residuals, 0, atol=1e-10)
    np.testing.assert_allclose(T.apply(T.inverse(SIDES)), SIDES, atol=1e-10)


def test_affine_collinear():
    with pytest.raises(ValueError, match="collinear"):
        affine_fiducial_transformation([[0, 0], [1, 1], [2, 2]], [[0, 0], [1, 1], [2, 2]])


def test_strip_statistics_errors():
    with pytest.raises(ValueError, match="at least 2"):
        strip_deformation_statistics([0.01])


# ----------------------------------------------------------- distortion (I.5)
@settings(max_examples=40, deadline=None)
@given(st.floats(-100, 100), st.floats(-100, 100), st.floats(-3e-9, 3e-9), st.floats(-1e-5, 1e-5))
def test_distortion_round_trip(x, y, c3, a):
    xy = np.array([[x, y]])
    d = add_radial_distortion(xy, c3=c3, a=a)
    np.testing.assert_allclose(correct_radial_distortion(d, c3=c3, a=a), xy, atol=1e-10)


def test_distortion_is_radial_and_matches_formula():
    xy = np.array([[30.0, 40.0]])  # r = 50
    corr = radial_distortion_correction(xy, c1=1e-5, c3=-2e-9, c5=1e-14, b=1e-6)
    r = 50.0
    dr = r * (1e-5 - 2e-9 * r**2 + 1e-14 * r**4 + 1e-6 * 30.0)
    np.testing.assert_allclose(corr, xy / r * dr, rtol=1e-12)
    assert abs(xy[0, 0] * corr[0, 1] - xy[0, 1] * corr[0, 0]) < 1e-15  # along the radius


def test_distortion_errors():
    with pytest.raises(ValueError, match="finite"):
        radial_distortion_correction([[1.0, 1.0]], c3=np.nan)
    with pytest.raises(ValueError, match="did not converge"):
        add_radial_distortion([[100.0, 0.0]], c3=-3e-4)


# ------------------------------------------------------------ refraction (I.6)
def test_refraction_displacement_derived_with_sympy():
    """dr = c d(tan theta) with d theta = K tan theta gives K r (1 + r^2/c^2), the fix of (I.6)."""
    r, c, K = sp.symbols("r c K", positive=True)
    theta = sp.atan(r / c)
    dr = sp.simplify(c * sp.diff(sp.tan(theta), r) / sp.diff(theta, r) * K * sp.tan(theta))
    assert sp.simplify(dr - K * r * (1 + r**2 / c**2)) == 0
    num = refraction_correction([[r_ := 80.0, 0.0]], c=152.0, H=3.0, h=0.2)[0, 0]
    Kv = refraction_constant(3.0, 0.2)
    assert num == pytest.approx(Kv * r_ * (1 + r_**2 / 152.0**2))


def test_refraction_constant_value_and_sign():
    # App. II flight: H = 3.5 km, h = 0.6 km -> about -34 micro-radians; negative = inward correction
    K = refraction_constant(3.5, 0.6)
    assert -35e-6 < K < -33e-6
    assert refraction_constant(3.5, 0.0) < K  # terrain above sea level reduces the refraction
    corr = refraction_correction([[100.0, 50.0]], c=152.67, H=3.5, h=0.6)
    assert np.all(np.sign(corr) == [-1, -1])  # towards the principal point


def test_refraction_round_trip_and_errors():
    xy = np.array([[90.0, -70.0], [0.0, 0.0]])
    np.testing.assert_allclose(correct_refraction(add_refraction(xy, 152.0, 5.0), 152.0, 5.0), xy, atol=1e-12)
    with pytest.raises(ValueError, match="Metres"):
        refraction_constant(-1.0)
    with pytest.raises(ValueError, match="km, not metres"):
        refraction_constant(3500.0)
    with pytest.raises(ValueError, match="below the flying height"):
        refraction_constant(1.0, 2.0)
    with pytest.raises(ValueError, match="principal distance"):
        refraction_correction(xy, c=0.0, H=3.0)


# ------------------------------------------------------------ pipeline, Hallert 4
from numphot.simulate import FIDUCIALS, strip as sim_strip  # noqa: E402
from numphot.systematic import correct_image_coordinates, image_error_hook, random_film_deformation
from numphot.distortion_effects import (distortion_orientation_errors, distortion_y_parallaxes,
                                        hallert_to_molnar_name)


def test_film_deformation_through_the_simulation_hook_is_recovered():
    films = {ph: random_film_deformation(ph) for ph in range(1, 5)}
    s = sim_strip(3, seed=1, image_error=image_error_hook(film=films))
    for i, ph in enumerate(s.photos):
        T = hyperbolic_fiducial_transformation(s.fiducials[i], FIDUCIALS)
        np.testing.assert_allclose(T.a, films[ph].a, atol=1e-12)
        ok = np.isfinite(s.images[i, :, 0])
        back = correct_image_coordinates(s.images[i, ok], film=T, two_stage=False)
        np.testing.assert_allclose(back, s.images_true[i, ok], atol=1e-9)


def test_full_pipeline_round_trip():
    film = random_film_deformation(7)
    kw = dict(distortion={"c3": -2e-9, "a": 1e-6}, refraction={"c": 152.0, "H": 4.0, "h": 0.3})
    xy = np.random.default_rng(0).uniform(-100, 100, (20, 2))
    measured = xy + image_error_hook(film=film, **kw)(xy, 1)
    np.testing.assert_allclose(correct_image_coordinates(measured, film=film, two_stage=False, **kw), xy, atol=1e-9)
    # Molnár's two-stage application differs by far less than a micrometre
    two = correct_image_coordinates(measured, film=film, **kw)
    assert np.abs(two - xy).max() < 1e-4


def test_distortion_parallax_pattern_only_phi_and_bz():
    p = distortion_y_parallaxes(90.0, 80.0, 152.0, c3=-3e-9)
    assert p["31"] == p["33"] == 0.0
    assert p["11"] == pytest.approx(-p["13"]) == pytest.approx(-p["51"]) == pytest.approx(p["53"])
    with pytest.raises(ValueError, match="unknown Hallert point"):
        distortion_y_parallaxes(90.0, 80.0, 152.0, names=["61"], c3=-3e-9)
    assert hallert_to_molnar_name("12") == "1011"


def test_hallert_section_4_with_both_methods():
    e = distortion_orientation_errors(c3=-3e-9)
    for method in ("hallert", "molnar"):
        el = e[method]
        assert abs(el["phi"]) > 1e-5 and abs(el["bz"]) > 1e-3  # tens of micro-radians, micrometres
        assert max(abs(el["omega"]), abs(el["kappa"])) < 1e-12 and abs(el["by"]) < 1e-12
    assert e["hallert"]["phi"] == pytest.approx(e["molnar"]["phi"], rel=1e-3)
    assert e["hallert"]["bz"] == pytest.approx(e["molnar"]["bz"], rel=1e-3)
    assert np.abs(e["model_error"][:, 2]).max() > 0.01  # the model is deformed by >10 um
    assert np.abs(e["model_error_corrected"]).max() < 1e-9  # corrected first: no deformation


def test_strip_film_statistics_finds_the_camera_torsion_and_the_bad_photo():
    from numphot.systematic import strip_film_statistics

    photos = list(range(61, 71))
    films = {ph: random_film_deformation(ph, torsion_sd=2e-8, torsion_mean=(2e-7, -1e-7)) for ph in photos}
    meas = {ph: films[ph].inverse(FIDUCIALS, two_stage=False) for ph in photos}
    meas[66] = meas[66] + [[0.0, 0.0], [0.0, 0.0], [0.02, 0.0], [0.0, 0.0]]  # a reading error on photo 66
    st = strip_film_statistics(meas, FIDUCIALS)
    assert st["torsion_y"]["systematic"] == pytest.approx(-1e-7 * 230**2, abs=0.002)
    assert st["torsion_x"]["photo"] == 66  # the reading error shows as the maximal random torsion
    with pytest.raises(ValueError, match="photograph 61"):
        strip_film_statistics({61: np.zeros((4, 2)), 62: FIDUCIALS}, FIDUCIALS)
