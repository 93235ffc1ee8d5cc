"""Smoke version of benchmarks/run.py part 1: numphot against the rigorous bundle.

A few seeded noisy pairs, numphot's normal-stereogram orientation against the
collinearity bundle (scipy least_squares); no OpenCV, pycolmap or statsmodels.
The full comparison (>= 1,000 pairs, CV libraries) is `make bench`.
"""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parent.parent / "benchmarks"
sys.path.insert(0, str(BENCH))

import bench_accuracy as acc  # noqa: E402
import bench_common  # noqa: E402


@pytest.fixture(scope="module")
def data():
    d = acc.simulate(6, "hilly", seed0=100)
    d["numphot"] = acc.estimate("numphot", d["L"], d["R"])
    d["batched"] = acc.estimate("numphot batched", d["L"], d["R"])
    d["bundle"] = acc.estimate("bundle", d["L"], d["R"])
    return d


def test_benchmark_helpers_do_not_import_cv_libraries():
    # the smoke test must run in the plain course environment: a fresh interpreter that
    # imports the helpers it uses must not have loaded OpenCV, pycolmap or statsmodels
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import bench_accuracy, bench_common; "
            "print(sorted(m for m in ('cv2', 'pycolmap', 'statsmodels') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code, str(BENCH)], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_every_method_solved_every_pair(data):
    for key in ("numphot", "batched", "bundle"):
        assert np.all(np.isfinite(data[key])), key


def test_numphot_rms_within_5_percent_of_bundle(data):
    # the benchmark's accuracy target, on 6 pairs: same RMS error per element within 5 %
    r_np = acc.rms(data["numphot"], data["truth"])
    r_b = acc.rms(data["bundle"], data["truth"])
    ratio, ok = acc.compare_with_bundle(r_np, r_b)
    assert ok.all(), dict(zip(acc.ELEMENTS, ratio.round(3), strict=True))
    # the errors are those of 5 µm noise: far from zero, far from gross
    assert np.all(r_b > 1e-6) and np.all(r_b < 1e-3)


def test_batched_equals_one_at_a_time(data):
    np.testing.assert_allclose(data["batched"], data["numphot"], rtol=0, atol=1e-10)


def test_error_free_pairs_give_the_truth():
    d = acc.simulate(2, "flat", seed0=7)
    for name in ("numphot", "bundle"):
        est = acc.estimate(name, d["L_true"], d["R_true"])
        np.testing.assert_allclose(est, d["truth"], rtol=0, atol=1e-9, err_msg=name)


def test_rms_leaves_out_failed_pairs_and_counts_them():
    truth = np.zeros((3, 5))
    est = np.array([[1.0] * 5, [np.nan] * 5, [-1.0] * 5])
    np.testing.assert_allclose(acc.rms(est, truth), np.ones(5))
    assert acc.gross_failures(est, truth, np.full(5, 0.5), factor=10.0) == 1
    assert acc.gross_failures(est, truth, np.full(5, 0.05), factor=10.0) == 3


def test_markdown_table_and_numbers():
    t = bench_common.md_table(["a", "b"], [["x", 1.23456e-5], ["y", 2]])
    assert t.splitlines()[0] == "| a | b |" and "1.23e-05" in t and "| y | 2 |" in t
