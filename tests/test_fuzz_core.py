"""Property-based fuzzing of the public functions of stereogram, orientation, homogenization, strip_orientation, adjust, rotation, simulate.

Every call with mutated input must either return finite output of the documented
shape or raise a ValueError / TypeError whose message names the argument that was
wrong. Derandomized (tests/conftest.py): CI sees the same examples every run.
"""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from numphot import stereogram as S
from numphot import homogenization as H
from numphot import strip_orientation as SO
from numphot.orientation import relative_orientation
from numphot.adjust import adjust
from numphot.rotation import angles_from_matrix, project, rotation_matrix
from numphot.simulate import pair

P = pair(seed=4, max_angle=0.05, sigma_y=0.005)
LEFT, RIGHT, C = P.left, P.right, P.c
RT = project(rotation_matrix(P.omega, P.phi, P.kappa), RIGHT, C)

# values a careless call may pass instead of a good one
BAD_NUMBERS = st.sampled_from([float("nan"), float("inf"), -float("inf"), 0.0, -1.0, -152.0, 1e-300,
                               "152", None, [1.0, 2.0]])
BAD_POINTS = st.sampled_from(["left", None, [1.0, 2.0], [[1.0, 2.0, 3.0]], [[float("nan"), 1.0]],
                              [[1.0, float("inf")]], np.zeros((0, 2)), np.ones((2, 3, 3))])


def _finite(out):
    if isinstance(out, tuple):
        return all(_finite(o) for o in out)
    if isinstance(out, (int, float, np.ndarray, np.floating)):
        return bool(np.all(np.isfinite(out)))
    return True


def check(call, names, allow_nonfinite=False):
    """Call; accept finite output or an error naming one of ``names``."""
    try:
        out = call()
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        assert any(n in msg for n in names), f"message does not name {names}: {msg}"
        return None
    assert allow_nonfinite or _finite(out), f"non-finite output without an error: {out!r}"
    return out


FORMULAS = {
    "y0": (lambda l, r, c, tt, tn: S.y0(l, r, c, tt, tn)),
    "x0": (lambda l, r, c, tt, tn: S.x0(l, r, c, tt, tn)),
    "x0_dangerous": (lambda l, r, c, tt, tn: S.x0(l, r, c, tt, tn, method="dangerous")),
    "x0_unsatisfactory": (lambda l, r, c, tt, tn: S.x0(l, r, c, tt, tn, method="unsatisfactory")),
    "x0_1.13": (lambda l, r, c, tt, tn: S.x0(l, r, c, tt, tn, method="1.13")),
    "coplanarity": (lambda l, r, c, tt, tn: S.coplanarity_determinant(l, r, c, tt, tn)),
    "observation_equations": (lambda l, r, c, tt, tn: S.observation_equations(l, r, c)),
    "second_system": (lambda l, r, c, tt, tn: S.observation_equations_second_system(l, r, c, tt, np.zeros(np.shape(l)[0]) if np.ndim(l) == 2 else [0.0])),
    "px0": (lambda l, r, c, tt, tn: S.px0_second_system(l, r, c, tt)),
    "x0_second": (lambda l, r, c, tt, tn: S.x0_second_system(l, r, c, tt)),
    "residuals_1_9": (lambda l, r, c, tt, tn: S.residuals_1_9(l, r, c, tt, tn)),
    "jacobian_1_9": (lambda l, r, c, tt, tn: S.jacobian_1_9(l, r, c, tt, tn)),
    "x0_gain": (lambda l, r, c, tt, tn: S.x0_gain(l, r, c, tt, tn, method="1.13")),
}
ARG_NAMES = ("left", "right_t", "principal distance c", "tan_tau", "tan_nu")


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(sorted(FORMULAS)), st.integers(0, 4), st.one_of(BAD_NUMBERS, BAD_POINTS))
def test_formula_helpers(name, which, bad):
    args = [LEFT, RT, C, 0.02, -0.01]
    args[which] = bad
    names = [ARG_NAMES[which], "x''_0", "p_x0", "py0", "tan_nu"]
    if which == 2:
        names.append("c must")
    # the warned-against x''_0 expressions may return inf/NaN where their denominator
    # vanishes (documented); all others must be finite
    allow = name in ("x0_dangerous", "x0_unsatisfactory", "x0_1.13", "x0_gain")
    check(lambda: FORMULAS[name](*args), names, allow_nonfinite=allow)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, len(LEFT) - 1), st.integers(0, 1), st.sampled_from([float("nan"), float("inf")]),
       st.sampled_from(["left", "right"]))
def test_nan_in_nan_out_is_refused(i, j, value, side):
    L, R = LEFT.copy(), RT.copy()
    (L if side == "left" else R)[i, j] = value
    with pytest.raises(ValueError, match="left|right_t"):
        S.y0(L, R, C, 0.0, 0.0)
    with pytest.raises(ValueError, match="left|right_t"):
        S.observation_equations(L, R, C)


def test_one_dimensional_input_is_not_taken_as_one_point():
    with pytest.raises(ValueError, match=r"left must have shape \(n, 2\).*\[\[x, y\]\]"):
        S.y0([0.0, 10.0], [[-90.0, 10.0]], C, 0.0, 0.0)
    with pytest.raises(ValueError, match="principal distance c"):
        S.observation_equations(LEFT, RT, -152.0)


@settings(max_examples=40, deadline=None)
@given(st.one_of(BAD_NUMBERS, st.sampled_from([[-90.0, 80.0], [[90.0, -1.0]], [], "90"])))
def test_default_Bx(bad):
    check(lambda: S.default_Bx(bad), ["px0", "parallaxes"])


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(["tol", "max_iter", "initial", "c", "cond_limit", "starts", "method"]),
       st.sampled_from(["1e-12", "50", "zero", None, float("nan"), -1, 0, 2.5, (0.1,), "auto"]))
def test_relative_orientation_arguments(arg, bad):
    kw = {"tol": 1e-12, "max_iter": 50, "initial": None, "cond_limit": 1e6, "starts": "auto",
          "method": "lsq"}
    c = C
    if arg == "c":
        c = bad
    else:
        kw[arg] = bad
    names = {"tol": ["tol"], "max_iter": ["max_iter"], "initial": ["initial"], "c": ["principal distance c"],
             "cond_limit": ["cond_limit"], "starts": ["start"], "method": ["method"]}[arg]
    if arg == "initial" and bad is None or arg == "starts" and bad == "auto" or arg == "method" and bad is None:
        names = ["never"]                                 # valid values: must succeed
    out = check(lambda: relative_orientation(LEFT, RIGHT, c, **kw), names)
    if out is not None:
        assert out.stationary in (True, False)


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 6), st.one_of(BAD_NUMBERS, st.just(np.array([1.0, np.nan]))))
def test_strip_deformations(which, bad):
    args = [np.array([80.0, -80.0]), np.array([152.0, 150.0]), 90.0, 1e-4, 0.0, 0.0, 1e-4]
    args[which] = bad
    names = ["Y", "Z", "B", "domega_prev", "domega_next", "dkappa_prev", "dkappa_next"]
    for f in (H.deformation_1_24, H.deformation_1_25):
        check(lambda f=f: f(*args), [names[which]])


def test_strip_deformations_refuse_zero_and_negative_base():
    for B in (0.0, -90.0):
        with pytest.raises(ValueError, match="B must be a positive"):
            H.deformation_1_24(80.0, 152.0, B, 0.0, 0.0, 0.0, 1e-4)
        with pytest.raises(ValueError, match="B must be a positive"):
            H.deformation_1_25(80.0, 152.0, B, 0.0, 0.0, 0.0, 1e-4)


@pytest.fixture(scope="module")
def formation():
    from numphot.simulate import strip as sim_strip
    s = sim_strip(n_models=4, seed=1)
    o = SO.orient_strip(SO.photo_coordinates(s), s.c)
    return o.formation


@pytest.mark.parametrize("kw, name", [({"sigma_Y": 0.0}, "sigma_Y"), ({"sigma_Y": float("nan")}, "sigma_Y"),
                                      ({"sigma_Z": -1.0}, "sigma_Z"), ({"sigma_Z": None}, "sigma_Z"),
                                      ({"sigma_prior": 0.0}, "sigma_prior"),
                                      ({"sigma_prior": float("nan")}, "sigma_prior")])
def test_homogenize_strip_sigmas(formation, kw, name):
    with pytest.raises(ValueError, match=name):
        H.homogenize_strip(formation, **kw)
    with pytest.raises(TypeError, match="StripFormation"):
        H.homogenize_strip("strip")
    h = H.homogenize_strip(formation)
    assert np.all(np.isfinite(h.adjustment.x))


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(["A", "l", "P", "cond_limit"]),
       st.sampled_from([float("nan"), -1.0, 0.0, "x", None, [[1.0]], np.ones((15, 15)) * -1]))
def test_adjust_arguments(arg, bad):
    rng = np.random.default_rng(0)
    kw = {"A": rng.normal(size=(15, 5)), "l": rng.normal(size=15), "P": None}
    if arg == "cond_limit":
        call = lambda: adjust(kw["A"], kw["l"], cond_limit=bad)  # noqa: E731
        names = ["cond_limit", "condition"]
    else:
        kw[arg] = bad
        call = lambda: adjust(kw["A"], kw["l"], kw["P"])  # noqa: E731
        names = [arg, "weight", "observation", "unknown"]
    if arg == "P" and bad is None:
        names = ["never"]
    check(call, names)


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(["omega", "phi", "kappa"]), st.sampled_from([float("nan"), float("inf"), "0.1"]))
def test_rotation_angles(name, bad):
    kw = {"omega": 0.0, "phi": 0.0, "kappa": 0.0, name: bad}
    check(lambda: rotation_matrix(**kw), [name, "could not convert", "float"])
    check(lambda: angles_from_matrix(np.full((3, 3), bad) if not isinstance(bad, str) else bad),
          ["matrix", "3x3", "could not convert"])


def test_adjust_cond_limit_must_be_a_number():
    A = np.random.default_rng(0).normal(size=(15, 5))
    for bad, err in (("1e10", TypeError), (None, TypeError), (float("nan"), ValueError), (-1.0, ValueError)):
        with pytest.raises(err, match="cond_limit"):
            adjust(A, np.ones(15), cond_limit=bad)
    assert np.all(np.isfinite(adjust(A, np.ones(15), cond_limit=np.inf).x))
