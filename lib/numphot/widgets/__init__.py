"""Interactive widgets of the course (ipywidgets 8 + ipympl).

Every widget keeps its state in an object, calls pure functions of
:mod:`numphot` in its callbacks and shows any error as a message in an
``ipywidgets.Output`` (see :class:`numphot.widgets.base.ErrorPanel`), never as a
traceback.  Tests drive the widgets from Python by setting their values.
"""
