"""Acceptance test of relative orientation on random pairs (numphot.simulate.random_pair).

Pairs over a wide range of cameras and geometries (c 85-310 mm, H = c (5 ... 40),
B = H (0.3 ... 0.7), 6-15 points, relief +-8 %, |tan tau|, |tan nu| <= 0.08), at
+-0.06 and +-0.15 rad. Every call must either return the least-squares minimum or
raise an error that says why: zero silent wrong answers.

* noise-free: the truth within 1e-9;
* sigma = 5 µm: a sum of squares no larger than that of the minimum found by
  scipy.optimize.least_squares started at the truth (and the same point where the
  minima coincide).

300 pairs per case here; ``benchmarks/bench_random_pairs.py`` runs 2,000.
"""
import numpy as np
import pytest
from scipy.optimize import least_squares

from numphot.rotation import project, rotation_matrix
from numphot.simulate import random_pair
from numphot.orientation import relative_orientation
from numphot.orientation_results import ConvergenceError, WeakGeometryError
from numphot.stereogram import residuals_1_9
from solver_pairs import batch_and_single

N_PAIRS = 300


def reference_minimum(p):
    """The least-squares minimum of (1.9) nearest the truth (scipy, Levenberg-Marquardt)."""
    def f(q):
        rt = project(rotation_matrix(*q[:3]), p.right, p.c)
        return residuals_1_9(p.left, rt, p.c, q[3], q[4])
    return least_squares(f, p.truth, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)


def run(max_angle, sigma):
    counts = {"solved": 0, "error": 0, "wrong": 0}
    causes = []
    for seed in range(N_PAIRS):
        p = random_pair(seed, max_angle=max_angle, sigma=sigma)
        try:
            r = relative_orientation(p.left, p.right, p.c)
        except (ConvergenceError, WeakGeometryError) as exc:
            counts["error"] += 1
            causes.append(str(exc))
            continue
        # stationary: scaled gradient below gtol, or an exact fit (v at round-off level)
        assert r.stationary and (r.gradient <= 1e-6 or r.rms_v <= 1e-10)
        if sigma == 0:
            ok = np.max(np.abs(r.elements - p.truth)) <= 1e-9
        else:
            ref = reference_minimum(p)
            S, S_ref = float(np.sum(r.v ** 2)), float(np.sum(ref.fun ** 2))
            ok = S <= S_ref * (1 + 1e-9)
            if abs(S - S_ref) <= 1e-9 * S_ref:          # the same minimum: the same point
                ok &= np.max(np.abs(r.elements - ref.x)) <= 1e-6
        counts["wrong" if not ok else "solved"] += 1
    return counts, causes


@pytest.mark.parametrize("max_angle", [0.06, 0.15])
@pytest.mark.parametrize("sigma", [0.0, 0.005])
def test_no_silent_wrong_answer(max_angle, sigma):
    counts, causes = run(max_angle, sigma)
    assert counts["wrong"] == 0, counts
    # every failure is an error with a cause (measured: none in these 300 pairs)
    for msg in causes:
        assert any(k in msg for k in ("diverged", "stalled", "did not converge", "weak geometry"))
    assert counts["solved"] >= N_PAIRS - 3, (counts, causes)


def test_batch_gives_the_same_answers():
    ps = [random_pair(s, max_angle=0.15, sigma=0.005, n_points=(9, 9)) for s in range(60)]
    for k, b, r in batch_and_single(ps):
        if r is None:
            assert not b.converged[k]
            continue
        assert b.converged[k]
        np.testing.assert_allclose(b.elements[k], r.elements, atol=1e-9)
        # the same algorithm; on hard pairs round-off may change a damping decision
        assert abs(int(b.iterations[k]) - r.iterations) <= 3
