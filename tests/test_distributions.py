"""numphot.distributions against scipy.stats, and the modules that use it load no scipy.stats."""
import subprocess
import sys

import numpy as np
import pytest
from scipy import stats

from numphot.distributions import binom_cdf, binom_sf, chi2_ppf, norm_ppf
from numphot.experiments import wilson_interval

P = np.array([0.001, 0.05, 0.5, 0.8, 0.9, 0.95, 0.975, 0.99, 0.999, 0.9995])


def test_chi2_quantiles_equal_scipy_stats():
    f = np.arange(1, 60)[:, None]
    np.testing.assert_allclose(chi2_ppf(P, f), stats.chi2.ppf(P, f), rtol=1e-12)
    assert isinstance(chi2_ppf(0.95, 3), float)


def test_normal_quantiles_equal_scipy_stats():
    np.testing.assert_allclose(norm_ppf(P), stats.norm.ppf(P), rtol=1e-14)
    assert norm_ppf(0.5) == 0.0


@pytest.mark.parametrize("n", [1, 7, 40, 300])
def test_binomial_tails_equal_scipy_stats(n):
    k = np.arange(-2, n + 2)
    for p in (0.0, 0.013, 0.37, 0.5, 0.99, 1.0):
        np.testing.assert_allclose(binom_cdf(k, n, p), stats.binom.cdf(k, n, p), atol=1e-13)
        np.testing.assert_allclose(binom_sf(k, n, p), stats.binom.sf(k, n, p), atol=1e-13)


def test_wilson_interval_equals_scipy_binomtest():
    for k, n in ((0, 20), (3, 40), (17, 40), (40, 40), (123, 400)):
        ci = stats.binomtest(k, n).proportion_ci(0.95, method="wilson")
        np.testing.assert_allclose(wilson_interval(k, n, 0.95), (ci.low, ci.high), rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("call, what", [(lambda: chi2_ppf(1.5, 3), "p must lie in"),
                                         (lambda: chi2_ppf(0.95, 0), "degrees of freedom"),
                                         (lambda: norm_ppf(np.nan), "p must lie in"),
                                         (lambda: binom_cdf(2, 10, -0.1), "p must lie in")])
def test_bad_input_is_named(call, what):
    with pytest.raises(ValueError, match=what):
        call()


def test_no_scipy_stats_for_the_tests_and_the_exercise_checks():
    # one quantile must not cost the 0.7 s of scipy.stats in a notebook
    code = ("import sys, numphot.significance, numphot.experiments, numphot.checks.tasks.ex13, "
            "numphot.checks.tasks.ex14; print('scipy.stats' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
