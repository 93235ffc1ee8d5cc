"""Part 4: Monte Carlo throughput of Molnár's Table 2.6 re-run, batched vs one at a time.

Batched: :func:`numphot.blunders.table_2_6` as the course calls it (every
orientation iterated by :func:`numphot.orientation_batch.relative_orientation_batch`, the
three indicators and the F test vectorized).

One at a time: the same recipe, orientation by orientation, with the public
single-pair functions: :func:`numphot.blunders.normal_case_pair` (y'' of one point
replaced by the blunder, the others with normal errors), then
:func:`numphot.orientation.relative_orientation` and
:func:`numphot.blunders.indicate` on its adjustment, plus sigma0 for the F test.
It is timed on a subset of layout B and extrapolated to the batched run's count.
"""
from __future__ import annotations

import time

from numphot.blunders import indicate
from numphot.experiments import layout_qvv, normal_case_pair, table_2_6
from numphot.orientation import relative_orientation

__all__ = ["LAYOUTS", "BLUNDERS", "orientations_of", "time_batched", "time_one_at_a_time"]

LAYOUTS = ("B", "C", "D", "E", "F1")
BLUNDERS = (3, 4, 5, 6, 7, 8, 9, 10)
SIGMA = 0.01
C = 152.0


def orientations_of(trials, layouts=LAYOUTS, blunders=BLUNDERS):
    """Number of relative orientations :func:`table_2_6` runs."""
    return sum(trials * len(layout_qvv(lay)[0]) * len(blunders) for lay in layouts)


def time_batched(trials, *, seed=0):
    """Seconds and orientations of one :func:`table_2_6` run with ``trials`` repetitions."""
    t0 = time.perf_counter()
    table_2_6(layouts=LAYOUTS, blunders=BLUNDERS, trials=trials, sigma=SIGMA, seed=seed)
    dt = time.perf_counter() - t0
    m = orientations_of(trials)
    return {"orientations": m, "seconds": dt, "per_second": m / dt}


def time_one_at_a_time(count, *, layout="B", seed=0):
    """Seconds per orientation of the loop described in the module docstring."""
    names = layout_qvv(layout)[0]
    jobs = [(names[k % len(names)], BLUNDERS[(k // len(names)) % len(BLUNDERS)]) for k in range(count)]
    t0 = time.perf_counter()
    found = 0
    for k, (point, size) in enumerate(jobs):
        nm, left, right = normal_case_pair(layout, sigma=SIGMA, seed=seed + k, point=point,
                                           blunder=size * SIGMA, noise_on_blunder=False)
        res = relative_orientation(left, right, C)
        ind = indicate(res.adjustment)
        _ = res.adjustment.sigma0                       # for the F test
        found += ind["max_abs_scaled"] == nm.index(point)
    dt = (time.perf_counter() - t0) / count
    return {"orientations": count, "per_orientation": dt, "per_second": 1.0 / dt,
            "located_by_scaled": found / count}
