"""Part 6: the relative-orientation solver side by side, adjust, and import times.

Everything is measured in one process, one after another, on the same pairs, so the
ratios are meaningful on a busy machine even when the absolute times are not:

* ``solver.single_ms``: one 15-point :func:`numphot.orientation.relative_orientation`
  (input checks, damped least squares, the condition number of the adjustment at the
  solution, result); the adjustment itself (``x``, ``Qxx``, ``Qvv``) is finished on first use;
* ``solver.single_qxx_ms``: the same and then ``result.adjustment.Qxx`` read, the work the
  hand-written Gauss-Newton below does too (it forms ``Qxx``);
* ``solver.numpy_gn_ms``: a hand-written numpy Gauss-Newton of the same model (1.9) with
  the same analytic Jacobian and ``numpy.linalg.lstsq`` per step, stopped at the same
  tolerance, ``Qxx`` at the end -- what one would write without numphot (:func:`numpy_gauss_newton`);
* ``solver.opencv_ms``: ``cv2.findEssentialMat`` + ``cv2.recoverPose`` on the same pair;
* ``solver.batch_per_s``: :func:`numphot.orientation_batch.relative_orientation_batch` with Qvv;
* ``adjust.ms`` and ``adjust.bare_qr_ms``: :func:`numphot.adjust.adjust` of a 15 x 5 system
  against ``numpy.linalg.qr`` + a triangular solve of the same system;
* ``import.<module>_s``: ``import numphot.<module>`` in a fresh interpreter (median of 3).

Times are the fastest of ``repeat`` interleaved rounds (the least disturbed by other
work on a shared machine); ``*_median_ms`` keep the medians.

:func:`write_results` merges the figures into ``benchmarks/results.json`` by key, so
that figures written by other parts of the benchmarks are kept.

Run alone: ``python benchmarks/bench_solver.py [--quick]``.
"""
from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS_JSON = HERE / "results.json"

__all__ = ["numpy_gauss_newton", "pairs", "measure", "import_times", "import_ratio", "write_results", "MODULES"]

#: numphot modules whose import time is measured.
MODULES = ("numphot", "numphot.adjust", "numphot.rotation", "numphot.stereogram", "numphot.orientation",
           "numphot.orientation_batch", "numphot.simulate",
           "numphot.bundle", "numphot.cvpose", "numphot.strip", "numphot.homogenization", "numphot.blunders", "numphot.layouts",
           "numphot.parallax", "numphot.pipeline", "numphot.plots.drawing", "numphot.plots.residuals",
           "numphot.systematic", "numphot.corrections", "numphot.accumulation", "numphot.checks",
           "numphot.examples", "numphot.widgets")


def _rot(q):
    a, b, k = q
    sa, ca, sb, cb, sk, ck = np.sin(a), np.cos(a), np.sin(b), np.cos(b), np.sin(k), np.cos(k)
    return np.array([[cb * ck, -cb * sk, sb],
                     [ca * sk + sa * sb * ck, ca * ck - sa * sb * sk, -sa * cb],
                     [sa * sk - ca * sb * ck, sa * ck + ca * sb * sk, ca * cb]])


def numpy_gauss_newton(left, right, c, *, tol=1e-12, max_iter=50):
    """Plain Gauss-Newton on (1.9): composed rotations, analytic Jacobian, lstsq steps.

    No input checks, no damping, no second start, no stationarity test: the reference
    for the cost of the arithmetic. Returns the rotation matrix, tan_tau, tan_nu, Qxx.
    """
    x1, y1 = left[:, 0], left[:, 1]
    U = np.vstack([right.T, np.full(len(right), -c)])
    A = np.eye(3)
    tt = tn = 0.0
    for _ in range(max_iter):
        X, Y, Z = A @ U
        xt, yt = -c * X / Z, -c * Y / Z
        k1 = 1 + x1 * tt / c
        k2 = y1 * tt / c + tn
        xy = xt * yt / c
        J = np.column_stack([k1 * (c + yt * yt / c) - k2 * xy, k2 * (c + xt * xt / c) - k1 * xy,
                             k1 * xt + k2 * yt, (x1 * yt - xt * y1) / c, x1 - xt])
        v = yt * k1 - xt * k2 + x1 * tn - y1
        dx = np.linalg.lstsq(J, -v, rcond=None)[0]
        A = _rot(dx[:3]) @ A
        tt += dx[3]
        tn += dx[4]
        if np.max(np.abs(dx)) <= tol:
            break
    Qxx = np.linalg.inv(J.T @ J)
    return A, tt, tn, Qxx


def pairs(k, *, seed0=0, sigma=0.005):
    """``k`` seeded 15-point pairs (numphot.simulate.pair, hilly ground, 5 µm noise).

    Hilly ground, because over flat ground the essential matrix is not unique and
    OpenCV often fails (part 1); its time would then not be that of a solution.
    """
    from numphot.simulate import pair

    ps = [pair(seed=seed0 + s, max_angle=0.05, sigma_x=sigma, sigma_y=sigma, terrain="hilly")
          for s in range(k)]
    return np.stack([p.left for p in ps]), np.stack([p.right for p in ps]), ps[0].c


def _per_call(fn, items, repeat):
    """Median over ``repeat`` rounds of the mean time per item (seconds)."""
    rounds = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for it in items:
            fn(*it)
        rounds.append((time.perf_counter() - t0) / len(items))
    return statistics.median(rounds)


def measure(*, k=100, repeat=15, batch=20000, opencv=True):
    """All solver and adjust figures of part 6, interleaved round by round (dict)."""
    from numphot.adjust import adjust
    from numphot.orientation import relative_orientation
    from numphot.orientation_batch import relative_orientation_batch
    import scipy.linalg as sla

    L, R, c = pairs(k)
    items = list(zip(L, R, [c] * k, strict=True))
    fns = {"solver.single_ms": lambda lft, rgt, cc: relative_orientation(lft, rgt, cc),
           "solver.single_qxx_ms": lambda lft, rgt, cc: relative_orientation(lft, rgt, cc).adjustment.Qxx,
           "solver.numpy_gn_ms": numpy_gauss_newton}
    if opencv:
        try:
            import bench_methods
            f_cv = bench_methods.make_opencv(0.005, c)

            def opencv(lft, rgt, cc):
                try:
                    return f_cv(lft, rgt, cc)
                except ValueError:          # a pose behind the base: counted in part 1
                    return None

            fns["solver.opencv_ms"] = opencv
        except ImportError:
            pass
    # 15 x 5 adjustment: the linearized relative orientation of the first pair
    res = relative_orientation(L[0], R[0], c)
    A15, l15 = res.adjustment.A, res.adjustment.l

    def bare_qr(A, l):
        Q, Rr = np.linalg.qr(A)
        return sla.solve_triangular(Rr, Q.T @ l, check_finite=False)

    adj_items = [(A15, l15)] * 200
    times = {key: [] for key in (*fns, "adjust.ms", "adjust.bare_qr_ms")}
    for fn in list(fns.values()) + [adjust, bare_qr]:      # warm-up
        fn(*(items[0] if fn in fns.values() else adj_items[0]))
    for _ in range(repeat):                                # interleaved rounds
        for key, fn in fns.items():
            times[key].append(_per_call(fn, items, 1))
        times["adjust.ms"].append(_per_call(adjust, adj_items, 1))
        times["adjust.bare_qr_ms"].append(_per_call(bare_qr, adj_items, 1))
    # the fastest round of each: on a shared machine the least disturbed one (the rounds
    # of the methods alternate, so each had the same chances); medians are kept too
    out = {key: min(v) * 1e3 for key, v in times.items()}
    out.update({key[:-3] + (".median_ms" if key.endswith(".ms") else "_median_ms"): statistics.median(v) * 1e3
                for key, v in times.items()})
    # agreement of the two least-squares solvers (same minimum)
    worst = 0.0
    for lft, rgt, cc in items[:20]:
        r = relative_orientation(lft, rgt, cc)
        A, tt, tn, _ = numpy_gauss_newton(lft, rgt, cc)
        worst = max(worst, float(np.max(np.abs(r.A - A))), abs(r.tan_tau - tt), abs(r.tan_nu - tn))
    out["solver.numpy_gn_max_diff"] = worst
    reps = int(np.ceil(batch / k))
    LB, RB = np.tile(L, (reps, 1, 1))[:batch], np.tile(R, (reps, 1, 1))[:batch]
    relative_orientation_batch(LB[:100], RB[:100], c)
    tb = []
    for _ in range(5):
        t0 = time.perf_counter()
        relative_orientation_batch(LB, RB, c, compute_Qvv=True)
        tb.append(time.perf_counter() - t0)
    out["solver.batch_per_s"] = batch / min(tb)
    out["solver.batch_median_per_s"] = batch / statistics.median(tb)
    out["solver.batch_pairs"] = batch
    # the same pairs by a loop of the single solver (what the batch replaces)
    loop = [_per_call(fns["solver.single_ms"], items, 1) for _ in range(3)]
    out["solver.loop_per_s"] = 1.0 / min(loop)
    out["solver.batch_vs_loop"] = out["solver.batch_per_s"] / out["solver.loop_per_s"]
    out["solver.loadavg_1min"] = os.getloadavg()[0]
    out["solver.single_vs_numpy_gn"] = out["solver.single_ms"] / out["solver.numpy_gn_ms"]
    out["solver.single_qxx_vs_numpy_gn"] = out["solver.single_qxx_ms"] / out["solver.numpy_gn_ms"]
    out["adjust.vs_bare_qr"] = out["adjust.ms"] / out["adjust.bare_qr_ms"]
    return out


def import_times(modules=MODULES, repeat=3):
    """Seconds to import each module in a fresh interpreter (median of ``repeat``)."""
    env = dict(os.environ, MPLBACKEND="Agg")
    out = {}
    code = ("import time, importlib, sys; t = time.perf_counter(); importlib.import_module(sys.argv[1]); "
            "print(time.perf_counter() - t)")
    for mod in modules:
        ts = []
        for _ in range(repeat):
            r = subprocess.run([sys.executable, "-c", code, mod], capture_output=True, text=True, env=env)
            if r.returncode != 0:
                ts = [float("nan")]
                break
            ts.append(float(r.stdout.strip().splitlines()[-1]))
        name = mod.split(".", 1)[1] if "." in mod else "numphot"
        out[f"import.{name}_s"] = statistics.median(ts)
    return out


def import_ratio(repeat=15):
    """Fresh-interpreter ``import numphot.orientation`` against ``import numpy, scipy.linalg``.

    The two alternate ``repeat`` times; the fastest of each (the least disturbed) and their
    ratio (target <= 1.5).
    """
    # as a user's installation runs: with compiled bytecode (a first import writes it)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["MPLBACKEND"] = "Agg"
    subprocess.run([sys.executable, "-c", "import numphot.orientation"], env=env, check=True)
    code = "import time; t = time.perf_counter(); {}; print(time.perf_counter() - t)"
    stmts = {"import.numpy_scipy_linalg_s": "import numpy, scipy.linalg",
             "import.orientation_fresh_s": "import numphot.orientation"}
    ts = {k: [] for k in stmts}
    for _ in range(repeat):
        for key, stmt in stmts.items():
            r = subprocess.run([sys.executable, "-c", code.format(stmt)], capture_output=True, text=True, env=env,
                               check=True)
            ts[key].append(float(r.stdout.strip().splitlines()[-1]))
    out = {k: min(v) for k, v in ts.items()}
    out["import.orientation_vs_numpy_scipy"] = out["import.orientation_fresh_s"] / out["import.numpy_scipy_linalg_s"]
    return out


def write_results(figures, path=RESULTS_JSON):
    """Merge ``figures`` into the JSON file at ``path`` by key (other keys are kept)."""
    path = Path(path)
    data = {}
    if path.exists():
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError:
            data = {}
    def plain(v):                  # JSON numbers: integers stay integers
        if isinstance(v, (bool, np.bool_)):
            return bool(v)
        if isinstance(v, (int, np.integer)):
            return int(v)
        if isinstance(v, (float, np.floating)):
            return float(v)
        return v
    data.update({k: plain(v) for k, v in figures.items()})
    path.write_text(json.dumps(dict(sorted(data.items())), indent=2) + "\n", encoding="utf-8")
    return data


def markdown(figures):
    """The part-6 section of RESULTS.md."""
    f = figures
    rows = [
        ("one 15-point relative_orientation", f"{f['solver.single_ms']:.3f} ms", "solver.single_ms"),
        ("hand-written numpy Gauss-Newton, same model", f"{f['solver.numpy_gn_ms']:.3f} ms", "solver.numpy_gn_ms"),
        ("ratio (target <= 1.2)", f"{f['solver.single_vs_numpy_gn']:.2f}", "solver.single_vs_numpy_gn"),
    ]
    if "solver.single_qxx_ms" in f:
        rows += [("the same, then result.adjustment.Qxx read", f"{f['solver.single_qxx_ms']:.3f} ms",
                  "solver.single_qxx_ms"),
                 ("ratio of that to the Gauss-Newton", f"{f['solver.single_qxx_vs_numpy_gn']:.2f}",
                  "solver.single_qxx_vs_numpy_gn")]
    if "solver.opencv_ms" in f:
        rows.append(("cv2.findEssentialMat + recoverPose", f"{f['solver.opencv_ms']:.3f} ms", "solver.opencv_ms"))
    if "solver.opencv_ms" in f:
        rows.append(("OpenCV / numphot (target > 1)", f"{f['solver.opencv_ms'] / f['solver.single_ms']:.2f}", "-"))
    rows += [
        (f"batched with Qvv ({int(f['solver.batch_pairs']):,} pairs; target >= 100,000)",
         f"{f['solver.batch_per_s']:,.0f} /s", "solver.batch_per_s"),
        ("loop of the single solver, same pairs", f"{f['solver.loop_per_s']:,.0f} /s", "solver.loop_per_s"),
        ("batch / loop", f"{f['solver.batch_vs_loop']:.1f}", "solver.batch_vs_loop"),
        ("load average (1 min) during the run, 2 cores", f"{f['solver.loadavg_1min']:.1f}", "solver.loadavg_1min"),
        ("adjust, 15 x 5", f"{f['adjust.ms'] * 1e3:.1f} µs", "adjust.ms"),
        ("bare QR solve, 15 x 5", f"{f['adjust.bare_qr_ms'] * 1e3:.1f} µs", "adjust.bare_qr_ms"),
        ("ratio (target <= 2)", f"{f['adjust.vs_bare_qr']:.2f}", "adjust.vs_bare_qr"),
    ]
    lines = ["| figure | value | key in results.json |", "| --- | --- | --- |"]
    lines += [f"| {a} | {b} | `{c}` |" for a, b, c in rows]
    if "import.orientation_vs_numpy_scipy" in f:
        rows.append(("fresh import numphot.orientation / import numpy, scipy.linalg (target <= 1.5)",
                     f"{f['import.orientation_fresh_s']:.3f} s / {f['import.numpy_scipy_linalg_s']:.3f} s = "
                     f"{f['import.orientation_vs_numpy_scipy']:.2f}", "import.orientation_vs_numpy_scipy"))
        lines = ["| figure | value | key in results.json |", "| --- | --- | --- |"]
        lines += [f"| {a} | {b} | `{c}` |" for a, b, c in rows]
    imp = sorted((k, v) for k, v in f.items() if k.startswith("import.") and k.endswith("_s")
                 and k not in ("import.numpy_scipy_linalg_s", "import.orientation_fresh_s"))
    lines += ["", "Import time in a fresh interpreter (median of 3):", "",
              "| module | seconds |", "| --- | --- |"]
    lines += [f"| {k[7:-2]} | {v:.2f} |" for k, v in imp]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    sys.path.insert(0, str(HERE))
    quick = "--quick" in sys.argv
    figs = measure(k=30 if quick else 50, repeat=5 if quick else 40, batch=2000 if quick else 20000)
    figs.update(import_times(repeat=1 if quick else 3))
    figs.update(import_ratio(repeat=3 if quick else 15))
    if not quick:
        write_results(figs)
    print(markdown(figs))
