"""Shared helpers of the benchmarks: timing, machine and version facts, Markdown tables.

Nothing here imports OpenCV, pycolmap or statsmodels.
"""
from __future__ import annotations

import datetime as _dt
import importlib
import os
import platform
import statistics
import time

__all__ = ["per_call", "machine", "versions", "md_table", "fmt", "Check"]


def per_call(fn, *, repeat=5, number=1, warmup=1):
    """Median seconds per call of ``fn()`` over ``repeat`` rounds of ``number`` calls.

    The median of a few rounds is used because the benchmark machine may be shared;
    the minimum is returned too (the best case, least disturbed by other load).
    """
    for _ in range(warmup):
        fn()
    rounds = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        rounds.append((time.perf_counter() - t0) / number)
    return statistics.median(rounds), min(rounds)


def _cpu_model():
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine():
    """CPU model, core counts, memory and load: what the numbers were measured on."""
    info = {"cpu": _cpu_model(), "logical_cores": os.cpu_count()}
    try:
        info["usable_cores"] = len(os.sched_getaffinity(0))
    except AttributeError:
        info["usable_cores"] = os.cpu_count()
    try:
        with open("/proc/meminfo", encoding="utf-8") as fh:
            kb = int(fh.readline().split()[1])
        info["memory"] = f"{kb / 2**20:.1f} GiB"
    except (OSError, ValueError, IndexError):
        info["memory"] = "unknown"
    try:
        info["load"] = "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    except OSError:
        info["load"] = "unknown"
    info["os"] = platform.platform()
    info["date"] = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    info["blas_threads"] = os.environ.get("OPENBLAS_NUM_THREADS", "default")
    return info


def _version(module):
    try:
        mod = importlib.import_module(module)
    except Exception:  # noqa: BLE001 - any import failure means "not available"
        return "not installed"
    return getattr(mod, "__version__", "unknown")


def versions():
    """Versions of python and the libraries compared."""
    out = {"python": platform.python_version()}
    for name, module in (("numpy", "numpy"), ("scipy", "scipy"), ("opencv", "cv2"),
                         ("pycolmap", "pycolmap"), ("statsmodels", "statsmodels"),
                         ("matplotlib", "matplotlib"), ("nbclient", "nbclient")):
        out[name] = _version(module)
    try:
        from importlib.metadata import version
        out["numphot"] = version("numphot")
    except Exception:  # noqa: BLE001
        out["numphot"] = "unknown"
    try:
        import numpy as np

        blas = np.__config__.CONFIG["Build Dependencies"]["blas"]
        out["blas (numpy)"] = f"{blas.get('name')} {blas.get('version')}"
    except Exception:  # noqa: BLE001
        out["blas (numpy)"] = "unknown"
    return out


def fmt(x, digits=3):
    """A number for a table: scientific for small or large values, '-' for None."""
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if isinstance(x, (int,)) and not isinstance(x, bool):
        return f"{x:,}"
    if x != x:  # NaN
        return "nan"
    ax = abs(x)
    if ax != 0 and (ax < 1e-2 or ax >= 1e5):
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}" if ax >= 1 else f"{x:.{digits}f}"


def md_table(header, rows):
    """A GitHub-Markdown table from a header list and rows of cells."""
    lines = ["| " + " | ".join(str(h) for h in header) + " |",
             "|" + "|".join(" --- " for _ in header) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(fmt(c) if not isinstance(c, str) else c for c in row) + " |")
    return "\n".join(lines)


class Check:
    """One target: its name, measured value, limit and whether it was met."""

    def __init__(self, part, name, met, detail, *, fatal=False):
        self.part, self.name, self.met, self.detail, self.fatal = part, name, bool(met), detail, fatal

    def row(self):
        return [self.part, self.name, "met" if self.met else "**missed**", self.detail]

