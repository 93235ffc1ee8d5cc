"""Interactive widgets of the course (ipywidgets 8; figures drawn in the browser by bqplot).

Every widget keeps its state in an object, calls pure functions of
:mod:`numphot` (and :mod:`numphot.widgets.model`) in its callbacks and shows any
error as a message (see :class:`numphot.widgets.base.ErrorPanel`), never as a
traceback; an invalid input keeps the last valid picture, marked stale.  Drag
events from the browser are coalesced (:mod:`numphot.widgets.coalesce`).  Tests
drive the widgets from Python by setting their values; ``tests_e2e`` drives
them with the mouse in a real browser.  :mod:`numphot.widgets.qvv_ipympl` keeps
the first, matplotlib-rendered explorer as the benchmark's baseline.
"""
