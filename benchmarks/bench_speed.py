"""Part 2: time per relative orientation, every method on the same pairs, one process.

One-at-a-time methods are timed as a loop over ``k`` pairs (median of a few rounds
divided by ``k``); the batched numphot solver as one call on ``m`` pairs, with and
without the residual cofactor matrices ``Qvv`` (which the blunder statistics need).
"""
from __future__ import annotations

import numpy as np

import bench_methods
from bench_common import per_call

__all__ = ["time_one_at_a_time", "time_batched"]


def time_one_at_a_time(name, L, R, c, sigma, *, k, repeat=3):
    """Seconds per orientation of method ``name`` over the first ``k`` pairs."""
    f = bench_methods.get_method(name, sigma, c)
    k = min(int(k), len(L))

    def loop():
        for i in range(k):
            try:
                f(L[i], R[i], c)
            except Exception:  # noqa: BLE001 - failures are counted in the accuracy part
                pass

    med, best = per_call(loop, repeat=repeat, number=1, warmup=0 if k > 20 else 1)
    return {"method": name, "pairs": k, "median": med / k, "best": best / k}


def time_batched(L, R, c, *, compute_Qvv, repeat=5):
    """Seconds per orientation of :func:`numphot.orientation_batch.relative_orientation_batch`."""
    m = len(L)
    med, best = per_call(lambda: bench_methods.numphot_batch(L, R, c, compute_Qvv=compute_Qvv),
                         repeat=repeat, number=1)
    name = "numphot batched" + (" (with Qvv)" if compute_Qvv else " (no Qvv)")
    return {"method": name, "pairs": m, "median": med / m, "best": best / m}


def batch_size_scan(L, R, c, sizes, *, repeat=3):
    """Orientations per second of the batched solver (no Qvv) for several batch sizes."""
    out = []
    for s in sizes:
        s = min(int(s), len(L))
        med, _ = per_call(lambda s=s: bench_methods.numphot_batch(L[:s], R[:s], c, compute_Qvv=False),
                          repeat=repeat, number=1)
        out.append((s, s / med))
    return out


def iterations(L, R, c):
    """Mean and maximum number of iterations of the batched solver on these pairs."""
    from numphot.orientation_batch import relative_orientation_batch

    b = relative_orientation_batch(L, R, c, compute_Qvv=False, on_failure="nan")
    return float(np.mean(b.iterations)), int(np.max(b.iterations))
