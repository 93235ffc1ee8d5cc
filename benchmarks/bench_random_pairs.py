"""Relative orientation on random pairs: is every returned result the least-squares minimum?

The acceptance run of the solver (``tests/test_solver_random.py`` runs 300 pairs per
case; this runs 2,000): :func:`numphot.simulate.random_pair` at +-0.06 and +-0.15 rad,
noise-free and with 5 µm, solved by the default least-squares solver and by Molnár's
iteration (``method="molnar"``). Each result is sorted into

* ``solved``: noise-free, the truth within 1e-9; noisy, a sum of squares no larger than
  that of the minimum found by ``scipy.optimize.least_squares`` started at the truth;
* ``error``: a ValueError with a cause (divergence, stall, iterations, weak geometry);
* ``wrong``: returned without an error, but not the minimum -- a silent wrong answer.

Run alone: ``python benchmarks/bench_random_pairs.py [--pairs N]``; figures go into
``results.json`` as ``random_pairs.<method>.<angle>.<noise>.<count>``.
"""
from __future__ import annotations

import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

HERE = Path(__file__).resolve().parent

__all__ = ["CASES", "acceptance", "figures"]

#: (max_angle, sigma) of the four cases.
CASES = ((0.06, 0.0), (0.15, 0.0), (0.06, 0.005), (0.15, 0.005))


def _reference(p):
    from numphot.rotation import project, rotation_matrix
    from numphot.stereogram import residuals_1_9

    def f(q):
        rt = project(rotation_matrix(*q[:3]), p.right, p.c)
        return residuals_1_9(p.left, rt, p.c, q[3], q[4])
    return least_squares(f, p.truth, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)


def acceptance(n_pairs, max_angle, sigma, method="lsq"):
    """Counts of solved / error / wrong, the causes of the errors, the worst deviation, seconds."""
    from numphot.simulate import random_pair
    from numphot.orientation import relative_orientation

    counts = Counter(solved=0, error=0, wrong=0)
    causes = Counter()
    worst = 0.0
    wrong_seeds = []
    t_solve = 0.0
    for seed in range(n_pairs):
        p = random_pair(seed, max_angle=max_angle, sigma=sigma)
        t0 = time.perf_counter()
        try:
            r = relative_orientation(p.left, p.right, p.c, method=method)
        except ValueError as exc:
            t_solve += time.perf_counter() - t0
            counts["error"] += 1
            causes[getattr(exc, "cause", "") or type(exc).__name__] += 1
            continue
        t_solve += time.perf_counter() - t0
        if sigma == 0:
            d = float(np.max(np.abs(r.elements - p.truth)))
            ok = d <= 1e-9
        else:
            ref = _reference(p)
            S, S_ref = float(np.sum(r.v ** 2)), float(np.sum(ref.fun ** 2))
            ok = S <= S_ref * (1 + 1e-9)
            d = float(np.max(np.abs(r.elements - ref.x))) if abs(S - S_ref) <= 1e-9 * S_ref else 0.0
        if ok:
            counts["solved"] += 1
            worst = max(worst, d)
        else:
            counts["wrong"] += 1
            wrong_seeds.append(seed)
    return {"counts": dict(counts), "causes": dict(causes), "worst": worst, "wrong_seeds": wrong_seeds[:10],
            "seconds_per_pair": t_solve / n_pairs}


def figures(n_pairs, methods=("lsq", "molnar")):
    """All cases for all methods, as flat ``results.json`` keys and a Markdown table."""
    flat, rows = {}, []
    for method in methods:
        for angle, sigma in CASES:
            a = acceptance(n_pairs, angle, sigma, method)
            key = f"random_pairs.{method}.{angle:g}.{'noisy' if sigma else 'noise_free'}"
            for name, val in a["counts"].items():
                flat[f"{key}.{name}"] = int(val)
            flat[f"{key}.pairs"] = int(n_pairs)
            rows.append([method, f"±{angle:g} rad", "5 µm" if sigma else "none", n_pairs,
                         a["counts"]["solved"], a["counts"]["error"], a["counts"]["wrong"],
                         ", ".join(f"{k} {v}" for k, v in a["causes"].items()) or "-",
                         f"{a['worst']:.1e}", f"{a['seconds_per_pair'] * 1e3:.2f} ms"])
    head = ["method", "angles", "noise", "pairs", "least-squares minimum", "error with cause",
            "silent wrong", "causes", "largest deviation", "time per pair"]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    lines += ["| " + " | ".join(str(x) for x in r) + " |" for r in rows]
    return flat, "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.path.insert(0, str(HERE))
    import bench_solver

    n = int(sys.argv[sys.argv.index("--pairs") + 1]) if "--pairs" in sys.argv else 2000
    flat, table = figures(n)
    bench_solver.write_results(flat)
    print(table)
