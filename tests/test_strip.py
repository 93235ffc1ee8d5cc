"""Tests of numphot.strip: model connection (1.23), strip formation, homogenization (1.24)-(1.27)."""
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from numphot.adjust import adjust
from numphot.simulate import strip as sim_strip
from numphot.homogenization import (deformation_1_24, deformation_1_25, derive_pass_point_discrepancies,
                                    homogenization_design, homogenize_strip)
from numphot.strip import connect_model, form_strip
from numphot.strip_orientation import orient_strip, reorient_strip

Y5 = np.array([80.0, 40.0, 0.0, -40.0, -80.0])


def pass_block(X=90.0, Z=-152.0):
    return np.column_stack([np.full(5, X) + [1.0, -2.0, 0.5, 3.0, -1.0], Y5, Z + np.array([2.0, -1, 0, 1, 3])])


# ------------------------------------------------------------ connection (1.23)
@settings(max_examples=30, deadline=None)
@given(st.floats(0.5, 2.0), st.floats(-200, 200), st.floats(-20, 20), st.floats(-20, 20))
def test_connect_recovers_shift_and_scale(m, sx, sy, sz):
    P = pass_block()
    shift = np.array([sx, sy, sz])
    strip = {f"p{i}": P[i] for i in range(5)}
    model = {f"p{i}": (P[i] - shift) / m for i in range(5)}
    model["new"] = np.array([50.0, 10.0, -150.0])
    con = connect_model(strip, model)
    assert con.m == pytest.approx(m, rel=1e-10)
    np.testing.assert_allclose(con.shift, shift, atol=1e-8)
    np.testing.assert_allclose(con.discrepancies, 0, atol=1e-9)
    np.testing.assert_allclose(con.coords()["new"], shift + m * model["new"], atol=1e-9)


def test_scale_1_23b_is_the_least_squares_scale():
    rng = np.random.default_rng(3)
    P = pass_block()
    model = P / 1.02 + rng.normal(0, 0.01, P.shape)
    con = connect_model((list("abcde"), P), (list("abcde"), model))
    Gm, Gs = model.mean(0), P.mean(0)
    res = adjust((model[:, 1] - Gm[1])[:, None], P[:, 1] - Gs[1])
    assert con.m == pytest.approx(res.x[0], rel=1e-12)
    # gravity centres coincide and the Y discrepancies are orthogonal to Y - G_y
    np.testing.assert_allclose(con.discrepancies.mean(0), 0, atol=1e-12)
    assert abs(con.discrepancies[:, 1] @ (model[:, 1] - Gm[1])) < 1e-9


def test_connect_errors():
    P = pass_block()
    strip = {f"p{i}": P[i] for i in range(5)}
    with pytest.raises(ValueError, match="at least 2 pass points"):
        connect_model(strip, {"p0": P[0], "q": P[1]})
    with pytest.raises(ValueError, match="not in both"):
        connect_model(strip, strip, pass_names=["p0", "zz"])
    flat = {f"p{i}": (P[i, 0], 5.0, P[i, 2]) for i in range(5)}
    with pytest.raises(ValueError, match="same Y"):
        connect_model(flat, flat)
    bad = dict(strip)
    bad["p3"] = (np.nan, 0.0, 0.0)
    with pytest.raises(ValueError, match="'p3' has non-finite"):
        connect_model(strip, bad)
    with pytest.raises(ValueError, match="duplicate"):
        connect_model((["a", "a"], P[:2]), strip)


def test_form_strip_recovers_ground_of_exact_models():
    s = sim_strip(4, seed=4)
    rng = np.random.default_rng(0)
    models = []
    for j in range(1, 5):
        names = s.model_names(j)
        idx = [s.names.index(n) for n in names]
        m = rng.uniform(0.8, 1.2)
        shift = rng.uniform(-50, 50, 3) if j > 1 else np.zeros(3)
        scale = m if j > 1 else 1.0
        models.append((names, (s.ground[idx] - shift) / scale))
    f = form_strip(models)
    pts = f.points()
    for n, X in pts.items():
        np.testing.assert_allclose(X, s.ground[s.names.index(n)], atol=1e-8)
    assert f.rms.shape == (3, 3) and float(f.rms.max()) < 1e-9
    with pytest.raises(ValueError, match="connecting model 2 to model 1"):
        form_strip([models[0], models[2]])


# ---------------------------------------------- sequential orientation of a strip
def test_orient_strip_error_free_reproduces_truth():
    s = sim_strip(4, seed=7)
    o = orient_strip(s, s.c)
    np.testing.assert_allclose(o.angles, s.angles, atol=1e-9)
    assert float(o.formation.rms.max()) < 1e-8
    # strip coordinates equal the ground up to one similarity: the scale of model 1
    pts = o.formation.points()
    names = sorted(pts)
    G = np.array([s.ground[s.names.index(n)] for n in names])
    X = np.array([pts[n] for n in names])
    ratio = X[:, 1:] / np.where(np.abs(G[:, 1:]) > 1, G[:, 1:], np.nan)
    assert np.nanstd(ratio) < 1e-9


# ------------------------------------------------------- derivation of (1.24), (1.25)
def test_symbolic_derivation_confirms_printed_signs():
    d = derive_pass_point_discrepancies()
    assert sp.simplify(d["dY_a"] - d["printed_1_24"]) == 0
    assert sp.simplify(d["dZ_lin"] - d["printed_1_25"]) == 0
    assert d["dX"] == 0  # App. V, for every error at the grid positions (V.3)
    ex2 = d["symbols"]["ex2"]
    assert sp.diff(d["dY"], ex2) != 0 and sp.diff(d["dZ"], ex2) != 0  # but Y and Z suffer


@pytest.mark.parametrize("which", ["omega", "kappa"])
def test_numerical_perturbation_confirms_1_24_and_1_25(which):
    """Inject an error into model 2 of an error-free strip; compare with (1.24)/(1.25)."""
    s = sim_strip(3, terrain="flat", max_angle=0.0, max_base=0.0, base_variation=0.0, jitter=0.0, seed=1)
    e = (1e-4, 0.0) if which == "omega" else (0.0, 1e-4)
    o = orient_strip(s, s.c, errors={2: e})
    des = homogenization_design(o.formation, "omega-kappa", keep=("first",))
    x = np.zeros(des.A.shape[1])
    x[des.names.index("domega[2]")], x[des.names.index("dkappa[2]")] = e
    An = des.A[:, des.n_main:]
    proj = lambda v: v - An @ np.linalg.lstsq(An, v, rcond=None)[0]  # remove the (1.23) parts
    obs, pred = proj(des.l), proj(des.A @ x)
    assert np.abs(obs).max() > 1e-3  # a visible effect (mm)
    np.testing.assert_allclose(obs, pred, atol=0.01 * np.abs(pred).max())
    # and with the sign of a printed term flipped it would not agree
    flipped = proj(des.A @ (-x))
    assert np.abs(obs - flipped).max() > np.abs(pred).max()


def test_deformation_functions():
    assert deformation_1_24(80.0, 152.0, 90.0, 0, 0, 0, 1e-4) == pytest.approx(-80**2 * 1e-4 / 90)
    assert deformation_1_25(80.0, 152.0, 90.0, 1e-4, 1e-4, 0, 0) == pytest.approx(80 * 2e-4)


# ------------------------------------------------------------- Appendix V and III
def test_appendix_V_and_III_x_errors_vanish_in_X_discrepancies():
    """App. III re-run: sigma_x = 0.1 mm, sigma_y = 0.007 mm, pass points at the nadirs (V.3)."""
    s = sim_strip(6, seed=11, sigma_x=0.1, sigma_y=0.007, base_variation=0.0, jitter=0.0)
    o = orient_strip(s, s.c)
    rms = o.formation.rms
    assert o.rms_v.max() < 0.015  # relative orientation unharmed by x errors (App. III: 6-13 um)
    assert rms[:, 0].max() < 0.002  # X discrepancies vanish (App. III: 0-1 um) ...
    assert rms[:, 1].mean() > 0.03 and rms[:, 2].mean() > 0.1  # ... Y and Z are large
    # read anew in every model (stereocomparator): X discrepancies appear
    s0 = sim_strip(6, seed=11, base_variation=0.0, jitter=0.0)
    o2 = orient_strip(s0, s0.c, reread_sigma=(0.1, 0.007), seed=2)
    assert o2.formation.rms[:, 0].mean() > 0.05


# ---------------------------------------------------------------- homogenization
def injected(N, seed=5, sd=3e-4):
    rng = np.random.default_rng(seed)
    return {k: (rng.normal(0, sd), rng.normal(0, sd)) for k in range(2, N)}


@pytest.fixture(scope="module")
def erroneous_strip():
    N = 6
    s = sim_strip(N, seed=2)
    err = injected(N)
    return s, err, orient_strip(s, s.c, errors=err)


def test_homogenization_omega_kappa_cuts_discrepancies(erroneous_strip):
    s, err, o = erroneous_strip
    h = homogenize_strip(o.formation, "omega-kappa")
    before, after = h.rms_before, h.rms_after
    assert np.all(after < before / 10)
    # the corrections taken out of the relative orientations: the new strip is homogeneous
    o2 = reorient_strip(s, s.c, h, errors=err)
    rms2 = np.sqrt(np.mean(np.vstack(o2.formation.discrepancies) ** 2, axis=0))
    assert np.all(rms2[1:] < before / 5)


def test_homogenization_hyperboloids_and_planes(erroneous_strip):
    _, _, o = erroneous_strip
    hh = homogenize_strip(o.formation, "hyperboloids")
    hp = homogenize_strip(o.formation, "planes")
    assert hh.rms_after[1] < hh.rms_before[1] / 20
    assert hp.rms_after[1] < hp.rms_before[1] / 2  # planes neglect the twist (1.27)
    np.testing.assert_array_equal(hp.rms_after[0], hp.rms_before[0])  # Y untouched
    assert hp.condition < hh.condition
    corrected = hh.corrected_heights()
    assert len(corrected) == o.formation.n_models
    with pytest.raises(ValueError, match="recompute the model"):
        homogenize_strip(o.formation).corrected_heights()


def test_weighted_unknowns_shrink_the_corrections(erroneous_strip):
    _, _, o = erroneous_strip
    free = homogenize_strip(o.formation, "planes")
    tight = homogenize_strip(o.formation, "planes", sigma_prior=1e-6)
    loose = homogenize_strip(o.formation, "planes", sigma_prior=10.0)
    a = np.array(list(free.unknowns.values()))
    assert np.abs(np.array(list(tight.unknowns.values()))).max() < 0.1 * np.abs(a).max()
    np.testing.assert_allclose(np.array(list(loose.unknowns.values())), a, rtol=1e-6, atol=1e-12)


def test_weak_layout_hyperboloids_ill_conditioned_planes_fine():
    """Pass points exactly in one column per zone: the twist b of (1.26) is barely determined."""
    s = sim_strip(5, seed=3, jitter=0.0, base_variation=0.0, max_base=0.0, max_angle=0.0)
    o = orient_strip(s, s.c, errors=injected(5))
    weak = homogenize_strip(o.formation, "hyperboloids").condition
    plane = homogenize_strip(o.formation, "planes").condition
    assert plane < 10 and weak > 1000 * plane
    # pass points exactly on one line X = const: the columns of a and b are proportional
    def model(k, a):
        left = np.column_stack([np.zeros(5), Y5, -152.0 + a * Y5])
        right = np.column_stack([np.full(5, 90.0), Y5, -152.0 + a * Y5])
        return {**{f"{k}{i}": left[i] for i in range(5)}, **{f"{k + 1}{i}": right[i] for i in range(5)}}
    line = form_strip([model(k, a) for k, a in enumerate([0.0, 1e-4, -2e-4, 0.0], start=1)])
    with pytest.raises(ValueError, match="singular.*b\\[2\\]"):
        homogenize_strip(line, "hyperboloids")
    assert homogenize_strip(line, "planes").rms_after[1] < 1e-9


def test_two_model_strip_and_free_datum_are_refused():
    s = sim_strip(2, seed=1)
    o = orient_strip(s, s.c)
    with pytest.raises(ValueError, match="no model left to correct.*torsion"):
        homogenize_strip(o.formation)
    s4 = sim_strip(4, seed=1)
    o4 = orient_strip(s4, s4.c, errors=injected(4))
    with pytest.raises(ValueError, match="singular.*domega"):
        homogenize_strip(o4.formation, keep=())
    with pytest.raises(ValueError, match="unknown method"):
        homogenize_strip(o4.formation, "spline")
    with pytest.raises(ValueError, match="keep entries"):
        homogenize_strip(o4.formation, keep=("middle",))


def test_printed_intermediate_formulas_of_appendices_V_VI_VII():
    """Sign/OCR checks of (V.1), (VI.2) and (VII.1) by differentiating (1.14) and (1.22)."""
    c, B, tau = sp.symbols("c B tau", positive=True)
    xl, xr, x0 = sp.symbols("x_l x_r x_0", real=True)
    # (V.1): d(Bx x'/(x' - x0'')) = B/p² (x' dx0'' - x0'' dx'): the printed B/p lost the square
    X = B * xl / (xl - x0)
    p = xl - x0
    assert sp.simplify(sp.diff(X, x0) - B * xl / p**2) == 0
    assert sp.simplify(sp.diff(X, xl) + B * x0 / p**2) == 0
    # (VI.2): the tau term of dx0'' from (1.14) is +x'' p / c, the printed sign is minus
    x0_114 = xr * (c + xl * tau) / (c + xr * tau)
    dtau = sp.diff(x0_114, tau).subs(tau, 0)
    assert sp.simplify(dtau - xr * (xl - xr) / c) == 0
    # (VII.1): Z = -c B / p gives dZ = (B/p)(c/p)(dx' - dx0''), printed "c/2" is c/p
    Z = -c * B / p
    assert sp.simplify(sp.diff(Z, xl) - (B / p) * (c / p)) == 0
    assert sp.simplify(sp.diff(Z, x0) + (B / p) * (c / p)) == 0
