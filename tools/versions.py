"""Print the versions of the packages and the browser the course was tested with.

CI prints these after the tests, so that a break after an upstream release says at
once what changed: ``python tools/versions.py``.
"""
from __future__ import annotations

import os
import platform
import shutil
import subprocess
import sys
from importlib import metadata

PACKAGES = ("numpy", "scipy", "matplotlib", "sympy", "ipywidgets", "ipympl", "bqplot", "jupyterlab",
            "jupyter_server", "jupyterlab_server", "ipykernel", "nbval", "pytest", "voila", "playwright",
            "nbgrader")


def chromium_version():
    exe = os.environ.get("E2E_CHROMIUM") or next(
        (p for p in ("/usr/bin/chromium", shutil.which("chromium"), shutil.which("chromium-browser"),
                     shutil.which("google-chrome")) if p and os.path.exists(p)), None)
    if not exe or exe == "playwright":
        return exe or "not installed"
    try:
        out = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError) as exc:
        return f"{exe}: {exc}"
    return out.strip().splitlines()[0] if out.strip() else exe


def versions():
    """``{name: version}`` of the course's key packages (``'-'`` when not installed), Python and Chromium."""
    found = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "-"
    found["chromium"] = chromium_version()
    return found


if __name__ == "__main__":
    width = max(map(len, PACKAGES))
    print(f"tested with ({sys.executable}):")
    for name, version in versions().items():
        print(f"  {name:<{width}}  {version}")
