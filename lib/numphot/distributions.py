"""The few distribution functions the tests of the course need: chi-square and normal
quantiles, the binomial distribution function.

They are the special functions that ``scipy.stats`` itself evaluates, taken from
``scipy.special``, which loads in a few hundredths of a second once ``scipy.linalg``
is loaded (``numphot.adjust`` loads it); ``scipy.stats`` takes about 0.7 s, which
every notebook that needs one quantile would pay again.  The values agree with
``scipy.stats`` to a few units of the last digit (``tests/test_distributions.py``).

* :func:`chi2_ppf` -- the p-quantile of chi-square with ``f`` degrees of freedom,
  for the F test of sigma0 (``F(r, inf) = chi2_r / r``, Molnár 2.2.2) and
  Stefanović's group test (2.17);
* :func:`norm_ppf` -- the p-quantile of the standard normal distribution, for
  Baarda's delta0 and the w-test (2.13);
* :func:`binom_cdf`, :func:`binom_sf` -- P(K <= k) and P(K > k) for K ~ Bin(n, p),
  for the p-values of Table 2.6.
"""
from __future__ import annotations

import numpy as np
from scipy import special

from numphot._validate import real_array

__all__ = ["chi2_ppf", "norm_ppf", "binom_cdf", "binom_sf"]


def _probabilities(p, name):
    p = real_array(p, name, "probability (or array of them)")
    if not np.all((p >= 0) & (p <= 1)):
        raise ValueError(f"{name} must lie in [0, 1] (a probability); got {p}.")
    return p


def _result(x):
    x = np.asarray(x, dtype=float)
    return float(x) if x.ndim == 0 else x


def chi2_ppf(p, f):
    """The p-quantile of the chi-square distribution with ``f`` degrees of freedom.

    ``scipy.stats.chi2.ppf(p, f)``, evaluated as ``scipy.special.chdtri(f, 1 - p)``.

    Parameters
    ----------
    p : float or array_like
        Probability in [0, 1] (e.g. 0.95 for a one-sided test at alpha = 5 %); at ``p = 1`` the
        quantile is ``inf``.
    f : float or array_like
        Degrees of freedom, > 0 (the redundancy r for the test of sigma0).

    Returns
    -------
    float or ndarray
        The quantile x with P(chi2_f <= x) = p (dimensionless).

    Examples
    --------
    >>> round(chi2_ppf(0.95, 3), 4)           # F(3, inf) at 95 %: 7.8147 / 3
    7.8147
    >>> round(chi2_ppf(0.95, 3) / 3, 4)
    2.6049
    """
    p = _probabilities(p, "p")
    f = real_array(f, "f", "number of degrees of freedom")
    if not np.all((f > 0) & np.isfinite(f)):
        raise ValueError(f"f (degrees of freedom) must be finite and > 0; got {f}.")
    return _result(special.chdtri(f, 1.0 - p))


def norm_ppf(p):
    """The p-quantile z of the standard normal distribution, P(Z <= z) = p.

    ``scipy.stats.norm.ppf(p)``, evaluated as ``scipy.special.ndtri(p)``; ``p`` in [0, 1], with
    ``-inf`` and ``inf`` at ``p = 0`` and ``p = 1``.

    Examples
    --------
    >>> round(norm_ppf(0.975), 4)             # two-sided 95 %
    1.96
    >>> round(norm_ppf(1 - 0.001 / 2) + norm_ppf(0.80), 2)   # Baarda's delta0
    4.13
    """
    return _result(special.ndtri(_probabilities(p, "p")))


def _binom_tail(k, n, p, *, lower):
    """P(K <= k) (``lower``) or P(K > k); the special functions only for 0 <= k < n."""
    k = real_array(k, "k", "count (or array of counts)")
    if not np.all(np.isfinite(k)):
        raise ValueError(f"k must be a finite count; got {k}.")
    n = real_array(n, "n", "number of trials (or array of them)")
    if not np.all((n >= 0) & (n <= 1e15) & (n == np.round(n))):
        raise ValueError(f"n must be a whole number of trials from 0 to 1e15; got {n}.")
    p = _probabilities(p, "p")
    inside = np.clip(k, 0, np.maximum(n - 1, 0))
    whole = n.astype(np.int64)            # a whole number already; scipy wants an integer type
    tail = special.bdtr(inside, whole, p) if lower else special.bdtrc(inside, whole, p)
    below, above = (0.0, 1.0) if lower else (1.0, 0.0)
    return _result(np.where(k < 0, below, np.where(k >= n, above, tail)))


def binom_cdf(k, n, p):
    """P(K <= k) for K ~ Bin(n, p); 0 for k < 0 and 1 for k >= n (``scipy.stats.binom.cdf``).

    Examples
    --------
    >>> round(binom_cdf(2, 10, 0.3), 4)
    0.3828
    >>> binom_cdf(-1, 10, 0.3)
    0.0
    """
    return _binom_tail(k, n, p, lower=True)


def binom_sf(k, n, p):
    """P(K > k) for K ~ Bin(n, p); 1 for k < 0 and 0 for k >= n (``scipy.stats.binom.sf``).

    Examples
    --------
    >>> round(binom_sf(2, 10, 0.3), 4)
    0.6172
    >>> binom_sf(-1, 10, 0.3)
    1.0
    """
    return _binom_tail(k, n, p, lower=False)
