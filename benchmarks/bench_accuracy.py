"""Part 1: accuracy of relative orientation on seeded noisy pairs, against the truth.

Every method sees the same pairs (:func:`simulate`); errors are estimate minus truth
of ``omega, phi, kappa`` (radians) and ``tan_tau = Bz/Bx``, ``tan_nu = By/Bx``.
This module imports no computer-vision library itself (they are loaded by name in
:func:`bench_methods.get_method`), so the smoke test can use it.
"""
from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from numphot.simulate import pair

import bench_methods

__all__ = ["ELEMENTS", "SIGMA", "C", "simulate", "estimate", "rms", "gross_failures",
           "compare_with_bundle", "compare_with_cv"]

ELEMENTS = ("omega", "phi", "kappa", "tan_tau", "tan_nu")
#: Standard deviation of the image coordinates (mm): 5 µm, in x and y of both photographs.
SIGMA = 0.005
#: Principal distance (mm).
C = 152.0
#: Relative tolerance of the accuracy targets (5 % of the RMS error).
RTOL = 0.05


def simulate(m, terrain="flat", *, seed0=0, sigma=SIGMA, c=C):
    """``m`` seeded near-vertical pairs of 15 points (Molnár's distribution B).

    Pair ``k`` is ``numphot.simulate.pair(seed=seed0 + k, terrain=terrain,
    sigma_x=sigma, sigma_y=sigma)``: angles uniform in +-0.05 rad, ``By, Bz`` uniform
    in +-5 % of ``Bx = 90 mm``, normal errors on all four coordinates of every point.

    Returns
    -------
    dict
        ``L, R`` (m, 15, 2) measured coordinates, ``L_true, R_true`` error-free ones,
        ``truth`` (m, 5), ``terrain``, ``sigma``, ``c``, ``seeds``.
    """
    pairs = [pair(c, seed=seed0 + k, terrain=terrain, sigma_x=sigma, sigma_y=sigma) for k in range(m)]
    return {
        "L": np.stack([p.left for p in pairs]), "R": np.stack([p.right for p in pairs]),
        "L_true": np.stack([p.left_true for p in pairs]), "R_true": np.stack([p.right_true for p in pairs]),
        "truth": np.array([[p.omega, p.phi, p.kappa, p.tan_tau, p.tan_nu] for p in pairs]),
        "terrain": terrain, "sigma": sigma, "c": c, "seeds": (seed0, seed0 + m - 1),
    }


def _chunk(name, sigma, c, L, R):
    f = bench_methods.get_method(name, sigma, c)
    out = np.full((len(L), 5), np.nan)
    for k in range(len(L)):
        try:
            out[k] = f(L[k], R[k], c)
        except Exception:  # noqa: BLE001 - a failed orientation counts as a failure, reported
            pass
    return out


def estimate(name, L, R, c=C, *, sigma=SIGMA, workers=1):
    """Elements (m, 5) of method ``name`` for every pair; NaN rows where it failed.

    ``"numphot batched"`` solves all pairs in one call; the other methods run pair by
    pair, in ``workers`` processes (the accuracy part only; timings are measured
    separately in one process).
    """
    if name == "numphot batched":
        return bench_methods.numphot_batch(L, R, c, compute_Qvv=False)[0]
    workers = max(1, int(workers))
    if workers == 1 or len(L) < 8:
        return _chunk(name, sigma, c, L, R)
    parts = np.array_split(np.arange(len(L)), 4 * workers)
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(_chunk, name, sigma, c, L[idx], R[idx]) for idx in parts]
        return np.concatenate([f.result() for f in futures])


def rms(est, truth):
    """RMS error per element over the pairs the method solved (NaN rows left out)."""
    ok = np.all(np.isfinite(est), axis=1)
    if not ok.any():
        return np.full(5, np.nan)
    return np.sqrt(np.mean((est[ok] - truth[ok]) ** 2, axis=0))


def gross_failures(est, truth, reference_rms, *, factor=10.0):
    """Pairs with no solution or an error above ``factor`` times the reference RMS in some element."""
    bad = ~np.all(np.isfinite(est), axis=1)
    with np.errstate(invalid="ignore"):
        bad |= np.any(np.abs(est - truth) > factor * reference_rms, axis=1)
    return int(np.count_nonzero(bad))


def compare_with_bundle(rms_numphot, rms_bundle, rtol=RTOL):
    """Per element: ``rms_numphot / rms_bundle - 1`` and whether it is within ``rtol``."""
    ratio = np.asarray(rms_numphot) / np.asarray(rms_bundle) - 1.0
    return ratio, np.abs(ratio) <= rtol


def compare_with_cv(rms_numphot, rms_cv, rtol=RTOL):
    """Per element: ``rms_numphot / rms_cv - 1``; "no worse" means at most ``rtol`` above."""
    ratio = np.asarray(rms_numphot) / np.asarray(rms_cv) - 1.0
    return ratio, ratio <= rtol


def default_workers():
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)
