"""The Q_vv explorer's message path on a running event loop, in the orders a busy browser sends them.

In the browser, ipywidgets sends a widget's new state (the dragged positions) at most one
message at a time: while the kernel has not answered, the newest positions wait in the page,
and bqplot's custom ``drag_end`` message overtakes them. On a busy machine the kernel may
thus see a drag as ``drag_start``, one early position, ``drag_end``, the last position; and a
``drag_end`` can be missing altogether (a page reloaded mid-drag, a release the page never
saw). Whatever the order, once the messages stop the readout must show the numbers of the
newest layout the kernel holds: no update may be lost.
"""
import asyncio
import re

import numpy as np
import pytest

from numphot.layouts import qvv_summary
from numphot.widgets.coalesce import Coalescer
from numphot.widgets.qvv import QvvExplorer


def _state(ex, i, p):
    """What ipywidgets does with a position message: both traits set, observers called once they are."""
    xs, ys = np.array(ex.dots.x, dtype=float), np.array(ex.dots.y, dtype=float)
    xs[i], ys[i] = p
    with ex.dots.hold_trait_notifications():
        ex.dots.x, ex.dots.y = xs, ys


def _start(ex, i):
    ex._on_drag_start(ex.dots, {"event": "drag_start", "index": i})


def _end(ex, i, p):
    ex._on_drag_end(ex.dots, {"event": "drag_end", "index": i, "point": {"x": p[0], "y": p[1]}})


def _readout_is_library(ex):
    """The readout's first line and q_ii of every point are those of qvv_summary for the kernel's layout."""
    s = qvv_summary(ex.xy, ex.b, ex.c, names=ex.names)
    head = f"n = {s.n} points, u = {s.u} unknowns, r = n - u = {s.r}, trace(Qvv) = {s.trace:.3f}"
    lines = ex.readout_text.splitlines()
    rows = dict(m.groups() for m in map(re.compile(r"^\s+(\S+)\s+q_ii = (\S+)").match, lines) if m)
    return lines[0] == head and rows == {n: f"{q:.3f}" for n, q in zip(s.names, s.qii, strict=True)}


def _drag(order):
    """Drag 1030 from (0, 0) over (2, -3) to (20, -30) mm, messages in ``order``; return the explorer
    after the messages stopped and the event loop had time to run what was scheduled."""
    async def go():
        ex = QvvExplorer.from_layout("E")          # made on the loop: its events are coalesced
        i = ex.names.index("1030")
        steps = {"start": lambda: _start(ex, i), "early": lambda: _state(ex, i, (2.0, -3.0)),
                 "last": lambda: _state(ex, i, (20.0, -30.0)), "end": lambda: _end(ex, i, (20.0, -30.0))}
        for step in order:
            steps[step]()
            await asyncio.sleep(0.06)              # the coalesced recompute (40 ms) runs in between
        await asyncio.sleep(0.6)
        return ex

    return asyncio.run(go())


@pytest.mark.parametrize("order", [
    ("start", "early", "last", "end"),            # an idle machine: everything in turn
    ("start", "early", "end", "last"),            # busy: drag_end overtakes the last position
    ("start", "early", "last"),                   # no drag_end reaches the kernel
])
def test_the_readout_ends_on_the_newest_layout(order):
    ex = _drag(order)
    np.testing.assert_allclose(ex.xy[ex.names.index("1030")], (20.0, -30.0))
    assert _readout_is_library(ex), ex.readout_text


def test_a_request_while_the_function_runs_is_not_lost():
    """A change that arrives while the recompute runs (it read the state before) gets a run of its own."""
    seen, state = [], {"x": 0}

    async def go():
        def func():
            seen.append(state["x"])
            if state["x"] == 1:
                state["x"] = 2
                c.request()
        c = Coalescer(func, interval=0.01, delay=0.001)
        state["x"] = 1
        c.request()
        await asyncio.sleep(0.1)
        return c

    c = asyncio.run(go())
    assert seen == [1, 2] and c.runs == 2 and not c.pending


# ---------------------------------------------------------------------------------------------------------------
# When the browser tests may read the layout a drag ended with (tests_e2e/helpers.py: drag_over_in_kernel)
def _e2e_helpers():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "tests_e2e" / "helpers.py"
    spec = importlib.util.spec_from_file_location("e2e_helpers", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class _Probe:
    """Stands in for the browser tests' second kernel client: evaluates an expression on the explorer."""

    def __init__(self, ex):
        self.ns = {"explorer": ex}

    def value(self, expr, timeout=30):
        return eval(expr, self.ns)        # noqa: S307 - the tests' own expressions


def test_a_layout_near_the_target_is_not_yet_the_one_the_mouse_let_go_at():
    """A drag moves the point about 1 mm per mouse move. On a busy machine the kernel is behind the page:
    it may hold the position one move before the last -- within the two pixels (1.7 mm) the browser test
    allowed around the target -- and print the same q_ii as the final layout, while the page's preview
    already drew the last one. The test compared the preview with that position (0.98 mm apart) and
    failed; it now waits until the kernel has taken the mouse-up, and then the kernel holds exactly the
    last position."""
    helpers = _e2e_helpers()
    target = np.array([20.0, -30.0])
    seen = {}

    async def go():
        ex = QvvExplorer.from_layout("E")
        i = ex.names.index("1030")
        path = ex.xy[i] + np.linspace(0, 1, 37)[1:, None] * (target - ex.xy[i])    # 36 moves, 3 s at 12 per s
        _start(ex, i)
        for p in path[:-1]:
            _state(ex, i, p)
            await asyncio.sleep(0.002)
        await asyncio.sleep(0.1)                   # the kernel has shown the move before the last one
        probe = _Probe(ex)
        seen["step_mm"] = float(np.abs(path[-1] - path[-2]).max())
        seen["near"] = bool(np.all(np.abs(ex.xy[i] - target) <= 2 * 0.84))     # 2 px of the points figure
        seen["over_before"] = helpers.drag_over_in_kernel(probe, "explorer")
        seen["readout_before"] = helpers.kernel_readout(probe, "explorer", ex.names, ex.xy)
        _end(ex, i, path[-1])                      # drag_end overtakes the last position message
        _state(ex, i, path[-1])
        await asyncio.sleep(0.2)
        seen["over_after"] = helpers.drag_over_in_kernel(probe, "explorer")
        seen["readout_after"] = helpers.kernel_readout(probe, "explorer", ex.names, ex.xy)
        return ex

    ex = asyncio.run(go())
    assert seen["step_mm"] < 2 * 0.84 and seen["near"]            # the old landing check would have taken it
    assert not seen["over_before"] and seen["readout_before"] is None
    assert seen["over_after"]
    np.testing.assert_array_equal(ex.xy[ex.names.index("1030")], target)
    exp = helpers.expected_qvv_readout(list(ex.names), ex.xy)
    assert helpers.diff_readouts(seen["readout_after"], exp) == ""
