"""The retry policy of `make e2e`: a wait that ran out of time runs once more, anything else fails at once.

Runs a throw-away test file with the options of the Makefile's ``E2E_ARGS`` in a
subprocess and reads what pytest-rerunfailures did.
"""
from __future__ import annotations

import re
import shlex
import subprocess
import sys
import textwrap

from conftest import REPO


def _e2e_args():
    m = re.search(r"^E2E_ARGS \?= (.*)$", (REPO / "Makefile").read_text(), re.M)
    assert m, "the Makefile defines no E2E_ARGS"
    return shlex.split(m.group(1))


def test_only_timeouts_are_rerun(tmp_path):
    (tmp_path / "test_policy.py").write_text(textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(REPO / 'tests_e2e')!r})
        from helpers import E2EError, E2ETimeout, wait_until

        def test_slow():
            wait_until("something that never comes", lambda: False, 0.05)

        def test_wrong_number():
            raise E2EError("point 1030: shown q_ii 0.521, library 0.519")

        def test_missing_element():
            try:
                raise TimeoutError("Locator.click: Timeout 30000ms exceeded")
            except TimeoutError as exc:
                raise E2EError("element not found on the page: the +y button") from exc
        """))
    res = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-v",
                          "--rootdir", str(tmp_path), "-c", "/dev/null", str(tmp_path), *_e2e_args()],
                         capture_output=True, text=True, cwd=tmp_path)
    out = res.stdout
    assert "3 failed" in out and "1 rerun" in out, out
    assert re.search(r"test_slow RERUN", out), out
    assert not re.search(r"test_(wrong_number|missing_element) RERUN", out), out
