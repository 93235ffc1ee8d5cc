"""Coalescing of widget events: the latest wins, at most one recompute per frame.

A mouse drag sends a new position many times a second.  Handling each one on
its own lets a queue grow in the kernel, and the figure keeps moving long
after the hand has stopped.  :class:`Coalescer` only notes that something
changed; the work is done once, a few milliseconds later, on the kernel's
event loop, with whatever state is newest then.  Without a running event loop
(a test, a script, a notebook cell calling the widget) it runs at once.
"""
from __future__ import annotations

import asyncio
import math
import time

__all__ = ["Coalescer"]


def _running_loop():
    try:
        return asyncio.get_running_loop()
    except RuntimeError:
        return None


class Coalescer:
    """Call ``func()`` at most once per ``interval`` seconds for any number of :meth:`request` calls.

    Parameters
    ----------
    func : callable
        Reads the newest state itself (it gets no arguments).
    interval : float
        Shortest time between two calls (s); 0.04 s = 25 updates per second.
    delay : float
        Wait after the first request (s), so that messages already on their way
        are taken in first.

    Attributes
    ----------
    requests, runs : int
        Counters (tests and benchmarks read them).

    Examples
    --------
    >>> calls = []
    >>> c = Coalescer(lambda: calls.append(1))
    >>> c.request(); c.request()        # no event loop running: at once, each time
    >>> len(calls), c.runs
    (2, 2)
    """

    def __init__(self, func, *, interval=0.04, delay=0.005, clock=time.monotonic):
        self.func = func
        self.interval = float(interval)
        self.delay = float(delay)
        self._clock = clock
        self._handle = None
        self._pending = False
        self._last = -math.inf
        self.requests = 0
        self.runs = 0

    @property
    def pending(self):
        """True while a request waits for its run."""
        return self._pending

    def request(self):
        """Note a change; ``func`` runs soon (or now, without an event loop)."""
        self.requests += 1
        self._pending = True
        loop = _running_loop()
        if loop is None:
            self.flush()
            return
        if self._handle is None:
            wait = max(self.delay, self._last + self.interval - self._clock())
            self._handle = loop.call_later(wait, self._fire)

    def _fire(self):
        self._handle = None
        self.flush()

    def cancel(self):
        """Forget a pending request."""
        if self._handle is not None:
            self._handle.cancel()
            self._handle = None
        self._pending = False

    def flush(self):
        """Run ``func`` now if a request is pending (e.g. on mouse-up)."""
        if self._handle is not None:
            self._handle.cancel()
            self._handle = None
        if not self._pending:
            return
        self._pending = False
        self._last = self._clock()
        self.runs += 1
        self.func()
