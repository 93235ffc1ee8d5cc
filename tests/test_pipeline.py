"""Tests of numphot.pipeline: the PHOTO/MODEL chain finds each kind of blunder at its stage."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from numphot.pipeline import (
    Camera,
    Measurements,
    planted_strip,
    PLANTED,
    measurements_from_strip,
    model,
    photo,
    StripResult,
)
from numphot.pipeline_report import compare_with_truth, flagged, report
from numphot.rotation import rotation_matrix
from numphot.simulate import FIDUCIALS, strip
from numphot.systematic import HyperbolicTransformation, image_error_hook, random_film_deformation

T = 0.010


def scenario(blunders=None, fiducial=True, reading=True):
    return planted_strip(blunders=blunders, fiducial_blunders=None if fiducial else {},
                         reading_blunders=None if reading else {})


@pytest.fixture(scope="module")
def planted():
    sim, cam, ms = scenario()
    photos = [photo(m, cam, t=T) for m in ms]
    return sim, cam, photos, model(photos, cam, t=T)


# ------------------------------------------------------------------ the capstone claims
def test_every_planted_blunder_is_flagged_at_its_stage(planted):
    sim, cam, photos, res = planted
    assert set(sim.blunders) == set(PLANTED)
    f = flagged(photos, res)
    assert f["readings"] == {(4, "4031")}                     # PHOTO, repeated readings
    assert f["fiducials"] == {3}                              # PHOTO, torsion > 3t
    assert f["relative orientation"] == {(1, "1021")}         # MODEL, |v_bar| > 3t (2.13)
    assert f["connection"] == {(2, "3040"), (3, "4020")}      # MODEL, model connection
    assert f["final"] == set()                                # nothing left after homogenization


def test_x_blunders_show_in_Z_not_in_X(planted):
    """Appendix V: an x error of a pass point leaves ΔX near zero but ΔZ large."""
    res = planted[3]
    for con, nm in ((res.connections[1], "3040"), (res.connections[2], "4020")):
        dX, dY, dZ = con.rejected[nm]
        assert abs(dX) < 0.05 * abs(dZ) and abs(dZ) > 2 * res.tolerances["mu_z"]


def test_relative_orientation_is_blind_to_x_and_fiducial_errors(planted):
    """Without the x blunders and the fiducial error, sigma0 of the models is practically the same."""
    sim, cam, photos, res = planted
    _, cam2, ms2 = scenario(blunders={(2, "1021"): (0.0, 0.08)}, fiducial=False)
    clean = model([photo(m, cam2, t=T) for m in ms2], cam2, t=T)
    s_bl = np.array([m.sigma0 for m in res.models])
    s_cl = np.array([m.sigma0 for m in clean.models])
    np.testing.assert_allclose(s_bl, s_cl, atol=0.001)        # 1 um, for blunders of 50-200 um
    assert not flagged(clean.photos, clean)["connection"]


def test_final_coordinates_agree_with_truth_within_tolerances(planted):
    sim, cam, photos, res = planted
    names, d, m = compare_with_truth(res, dict(zip(sim.names, sim.ground, strict=True)))
    assert len(names) == len(sim.names) - 4                   # 1021, 3040, 4020, 4031 are out
    assert np.abs(d[:, :2]).max() < res.tolerances["mu_xy"]
    assert np.abs(d[:, 2]).max() < res.tolerances["mu_z"]


def test_homogenization_reduces_the_discrepancies(planted):
    res = planted[3]
    before = np.vstack(res.formation.discrepancies)
    after = np.vstack(res.final_formation.discrepancies)
    rms = lambda a: np.sqrt(np.mean(a ** 2, axis=0))
    assert rms(after)[2] < rms(before)[2] and rms(after)[1] < rms(before)[1]


def test_report_lists_what_was_found(planted):
    text = report(planted[3])
    for needle in ("FIDUCIAL READING ERROR, photo 3", "1021 (", "3040 error in transfer",
                   "4020 error in transfer", "point 4031", "mu_XY = 0.044", "mu_Z = 0.084",
                   "STRIP HOMOGENIZATION (omega-kappa)", "all pass-point discrepancies within"):
        assert needle in text, needle
    assert report(planted[3]) == text                         # deterministic
    part = report(planted[3], sections=["final"])
    assert part.startswith("FINAL TOLERANCES") and "MESSAGES" not in part
    with pytest.raises(ValueError, match="unknown REPORT sections"):
        report(planted[3], sections=["summary"])


def test_error_free_strip_recovers_the_truth_exactly():
    sim = strip(3, seed=4)
    cam = Camera(c=sim.c)
    ms = measurements_from_strip(sim, sigma_reading=0.0)
    res = model([photo(m, cam) for m in ms], cam)
    assert all(not v for v in flagged(res.photos, res).values())
    assert max(m.sigma0 for m in res.models) < 1e-9
    names, d, m = compare_with_truth(res, dict(zip(sim.names, sim.ground, strict=True)))
    assert np.abs(d).max() < 1e-8 and len(names) == len(sim.names)
    assert m == pytest.approx(sim.stations[1, 0] / res.Bx, rel=1e-9)   # Bx = 100 mm convention


# ------------------------------------------------------------------ PHOTO details
def _one_photo(readings, names=("1", "2"), fiducials=FIDUCIALS):
    return Measurements(1, tuple(names), np.asarray(readings, float), np.array(fiducials, float))


def test_three_readings_one_wrong_is_rejected_and_point_kept():
    r = [[[10.0, 5.0], [10.001, 5.0], [10.0, 5.04]], [[0.0, 0.0], [0.0, 0.001], [0.001, 0.0]]]
    p = photo(_one_photo(r), Camera(), t=T)
    assert p.names == ("1", "2") and len(p.readings) == 1
    assert p.readings[0].rejected.tolist() == [False, False, True] and not p.readings[0].dropped
    np.testing.assert_allclose(p.xy[0], [10.0005, 5.0], atol=1e-9)


def test_two_readings_that_disagree_drop_the_point():
    r = [[[10.0, 5.0], [10.0, 5.025]], [[0.0, 0.0], [0.0, 0.001]]]
    p = photo(_one_photo(r), Camera(), t=T)
    assert p.names == ("2",) and p.dropped == ("1",)
    assert photo(_one_photo([[[10.0, 5.0], [10.0, 5.019]], [[0.0, 0.0], [0.0, 0.0]]]), Camera(), t=T).dropped == ()


@pytest.mark.parametrize("torsion, t, error", [(0.046, 0.015, True), (0.040, 0.015, False), (0.031, 0.010, True)])
def test_torsion_tolerance_3t_reproduces_appendix_II(torsion, t, error):
    """App. II flags photo 28 with a torsion in X of .046 mm at t = .015 mm: 3t = .045."""
    a13 = torsion / 230.0 ** 2
    T0 = HyperbolicTransformation(a=np.array([[1.0, 0.0, a13], [0.0, 1.0, 0.0]]), x1=FIDUCIALS[0].copy(),
                                  X1=FIDUCIALS[0].copy(), residuals=np.zeros((4, 2)), r=0, sigma0=np.nan)
    measured = T0.inverse(FIDUCIALS, two_stage=False)
    p = photo(_one_photo([[[0.0, 0.0]], [[1.0, 1.0]]], fiducials=measured), Camera(), t=t)
    assert p.fiducials.torsion_x == pytest.approx(torsion, abs=1e-9)
    assert p.fiducials.error is error and p.fiducials.used == ("affine" if error else "hyperbolic")


def test_photo_corrects_film_deformation_exactly():
    film = random_film_deformation(3)
    xy = np.array([[50.0, -40.0], [-80.0, 70.0]])
    hook = image_error_hook(film=film)
    meas = _one_photo((xy + hook(xy, 1))[:, None, :], fiducials=FIDUCIALS + hook(FIDUCIALS, 1))
    np.testing.assert_allclose(photo(meas, Camera()).xy, xy, atol=1e-4)   # two-stage (I.2) vs (I.1)


# ------------------------------------------------------------------ bad input
def test_bad_input_messages():
    good = [[[0.0, 0.0]], [[1.0, 1.0]]]
    with pytest.raises(ValueError, match="reading 1 has NaN/inf in y"):
        photo(_one_photo([[[0.0, np.nan]], [[1.0, 1.0]]]), Camera())
    with pytest.raises(ValueError, match="readings must have shape"):
        photo(_one_photo(np.zeros((3, 1, 2))), Camera())
    with pytest.raises(ValueError, match="occur more than once"):
        photo(_one_photo(good, names=("1", "1")), Camera())
    with pytest.raises(ValueError, match="4 corner fiducials"):
        photo(_one_photo(good, fiducials=FIDUCIALS[:3]), Camera())
    with pytest.raises(ValueError, match="tolerance t"):
        photo(_one_photo(good), Camera(), t=0.0)
    with pytest.raises(ValueError, match="Measurements object"):
        photo({"1": (0, 0)}, Camera())
    with pytest.raises(ValueError, match="repeats"):
        measurements_from_strip(strip(1), repeats=0)
    with pytest.raises(ValueError, match="fiducials are numbered 1-4"):
        measurements_from_strip(strip(1), fiducial_blunders={(1, 5): (0.1, 0.0)})


def test_model_bad_input_messages():
    sim = strip(2, seed=3)
    cam = Camera(c=sim.c)
    ps = [photo(m, cam) for m in measurements_from_strip(sim)]
    with pytest.raises(ValueError, match="at least 2 photographs"):
        model(ps[:1], cam)
    with pytest.raises(ValueError, match="consecutive"):
        model([ps[0], ps[2]], cam)
    with pytest.raises(ValueError, match="unknown homogenization method"):
        model(ps, cam, method="bundle")
    with pytest.raises(ValueError, match="PhotoResult"):
        model([ps[0], "photo 2"], cam)
    few = photo(Measurements(2, ps[1].names[:5], ps[1].xy[:5, None, :], sim.fiducials[1]), cam)
    with pytest.raises(ValueError, match="at least 6"):
        model([ps[0], few], cam)
    with pytest.raises(ValueError, match="StripResult"):
        report("not a result")


@pytest.mark.parametrize("method", ["planes", None])
def test_other_homogenizations_find_the_same_blunders(planted, method):
    sim, cam, photos, res = planted
    other = model(photos, cam, t=T, method=method)
    assert flagged(photos, other) == flagged(photos, res)
    if method is None:
        assert other.homogenization is None and other.final_formation is other.formation
    else:
        after = np.vstack(other.final_formation.discrepancies)[:, 2]
        before = np.vstack(other.formation.discrepancies)[:, 2]
        assert np.sqrt(np.mean(after ** 2)) < np.sqrt(np.mean(before ** 2))


# ------------------------------------------------------------------ properties
@settings(max_examples=40, deadline=None)
@given(st.floats(3.1, 20.0), st.integers(0, 2), st.integers(0, 1), st.floats(-1, 1))
def test_one_bad_reading_out_of_three_is_always_the_one_rejected(size_in_t, k, axis, sign):
    """A reading off by more than 3t (the others agreeing to 0.1t) is rejected; the point survives."""
    r = np.array([[10.0, 5.0], [10.0005, 5.0], [10.0, 5.0005]])
    r[k, axis] += (1 if sign >= 0 else -1) * size_in_t * T
    p = photo(_one_photo([r, [[0.0, 0.0]] * 3]), Camera(), t=T)
    assert p.readings[0].rejected.tolist() == [i == k for i in range(3)]
    assert p.names == ("1", "2")


@settings(max_examples=25, deadline=None)
@given(st.floats(0.5, 2.0), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3),
       st.tuples(*[st.floats(-100, 100)] * 3))
def test_compare_with_truth_is_blind_to_a_similarity_of_the_truth(m, a, b, g, shift):
    """Scale, rotation and shift of the true coordinates change nothing in the differences."""
    rng = np.random.default_rng(0)
    names = [str(i) for i in range(8)]
    X = rng.uniform(-100, 100, (8, 3))
    fake = _only_coordinates(dict(zip(names, X + rng.normal(0, 0.01, X.shape), strict=True)))
    _, d1, _ = compare_with_truth(fake, dict(zip(names, X, strict=True)))
    G = m * X @ rotation_matrix(a, b, g).T + np.array(shift)
    _, d2, _ = compare_with_truth(fake, dict(zip(names, G, strict=True)))
    np.testing.assert_allclose(d2, m * d1 @ rotation_matrix(a, b, g).T, atol=1e-9)


def _only_coordinates(coords):
    """A StripResult that holds only ``coordinates`` (enough for compare_with_truth)."""
    return StripResult(*([None] * 6), coords, *([None] * 6))
