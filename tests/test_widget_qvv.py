"""Drive the Q_vv explorer from Python: buttons, a simulated drag, bad input."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from numphot.layouts import molnar, qvv_summary  # noqa: E402
from numphot.widgets.qvv import QvvExplorer  # noqa: E402


class FakeEvent:
    """What matplotlib hands to a mouse callback (only the fields the widget reads)."""

    def __init__(self, ax, x, y):
        self.inaxes = ax
        self.xdata = x
        self.ydata = y


@pytest.fixture(autouse=True)
def no_agg_redraw(monkeypatch):
    """Agg draws synchronously in draw_idle (ipympl defers it); skip it to keep the tests fast.

    test_real_draw below draws once for real.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    monkeypatch.setattr(FigureCanvasAgg, "draw_idle", lambda self, *a, **k: None)


@pytest.fixture
def ex():
    widget = QvvExplorer.from_layout("C")
    yield widget
    plt.close(widget.fig)


def test_real_draw(monkeypatch):
    monkeypatch.undo()
    widget = QvvExplorer.from_layout("E")
    try:
        widget.nudge(1.0, 0.0)
        widget.fig.canvas.draw()
        assert [t.get_text() for t in widget._labels] == list(widget.names)
    finally:
        plt.close(widget.fig)


def shown_matches_library(widget):
    """The numbers on display are those of qvv_summary for the widget's current layout."""
    s = qvv_summary(widget.xy, widget.b, widget.c, names=widget.names)
    assert widget.summary.names == widget.names
    np.testing.assert_allclose(widget.summary.Qvv, s.Qvv, atol=1e-12)
    np.testing.assert_allclose(widget._image.get_array(), s.Qvv, atol=1e-12)
    np.testing.assert_allclose(widget._circles.get_offsets(), widget.xy)
    np.testing.assert_allclose(np.sqrt(widget._circles.get_sizes()) / 42.0, s.sqrt_qii, atol=1e-12)
    first = widget.readout_text.splitlines()[0]
    assert first == f"n = {s.n} points, u = 5 unknowns, r = n - u = {s.r}, trace(Qvv) = {s.trace:.3f}"
    for name, q in zip(s.names, s.qii, strict=True):
        assert f"{name:>6}  q_ii = {q:.3f}" in widget.readout_text
    return s


def test_starts_with_layout_C(ex):
    names, xy = molnar("C")
    assert ex.names == names
    np.testing.assert_allclose(ex.xy, xy)
    s = shown_matches_library(ex)
    assert s.r == 5 and ex.panel.message == ""


def test_select_and_nudge_buttons(ex):
    ex.select("2030")
    ex.step.value = 7.0
    before = ex.xy
    ex.buttons["up"].click()
    ex.buttons["left"].click()
    after = ex.xy
    i = ex.names.index("2030")
    np.testing.assert_allclose(after[i] - before[i], [-7.0, 7.0])
    np.testing.assert_allclose(np.delete(after, i, 0), np.delete(before, i, 0))
    shown_matches_library(ex)


def test_add_and_remove(ex):
    ex.new_name.value = "1031"
    ex.new_x.value, ex.new_y.value = 45.0, 0.0
    ex.add_button.click()
    assert ex.names[-1] == "1031" and ex.point.value == "1031"
    assert shown_matches_library(ex).r == 6
    ex.select("1010")
    ex.remove_button.click()
    assert "1010" not in ex.names and len(ex.names) == 10
    assert shown_matches_library(ex).r == 5


def test_drag_with_fake_mouse_events(ex):
    i = ex.names.index("1030")
    x0, y0 = ex.xy[i]
    ex.on_press(FakeEvent(ex.ax, x0 + 3.0, y0 - 2.0))      # within the pick radius
    assert ex.point.value == "1030"
    ex.on_motion(FakeEvent(ex.ax, 20.0, 30.0))
    ex.on_motion(FakeEvent(ex.ax, 25.0, 40.0))
    ex.on_release(FakeEvent(ex.ax, 25.0, 40.0))
    np.testing.assert_allclose(ex.xy[i], [25.0, 40.0])
    shown_matches_library(ex)
    # after the release the mouse no longer moves the point
    ex.on_motion(FakeEvent(ex.ax, 60.0, 60.0))
    np.testing.assert_allclose(ex.xy[i], [25.0, 40.0])


def test_press_far_from_points_or_outside_axes_grabs_nothing(ex):
    before = ex.xy
    ex.on_press(FakeEvent(ex.ax, 45.0, 70.0))               # empty spot
    ex.on_motion(FakeEvent(ex.ax, 10.0, 10.0))
    ex.on_press(FakeEvent(ex.ax_q, 0.0, 90.0))              # on the heat map
    ex.on_motion(FakeEvent(ex.ax, 10.0, 10.0))
    ex.on_press(FakeEvent(None, None, None))                # outside the figure
    np.testing.assert_allclose(ex.xy, before)


def test_too_few_points_shows_message_and_keeps_picture(ex):
    for name in ["1020", "1030", "1040", "2020"]:
        ex.remove_point(name)
    assert len(ex.names) == 6 and ex.summary.r == 1
    good = ex.summary
    ex.remove_point("2040")
    assert "at least 6 points" in ex.panel.message
    assert ex.summary is good                                # last good picture
    assert ex._image.get_array().shape == (6, 6)
    assert len(ex.names) == 5                                # the student's state is kept
    ex.add_point("2040", 90.0, -45.0)                        # and can be repaired
    assert ex.panel.message.startswith("r = 1") or "r = 1" in ex.panel.message
    assert ex.summary.n == 6


def test_singular_configuration_message():
    ex = QvvExplorer(["a", "b", "c", "d", "e", "f"], np.column_stack([np.zeros(6), np.linspace(-90, 90, 6)]))
    try:
        assert "singular configuration" in ex.panel.message
        assert ex.summary is None
        ex.move_point("f", 90.0, 0.0)
        assert "singular" in ex.panel.message
    finally:
        plt.close(ex.fig)


def test_bad_input_messages(ex):
    ex.add_point("1010", 0.0, 0.0)
    assert "exists already" in ex.panel.message
    ex.move_point("9999", 0.0, 0.0)
    assert "no point '9999'" in ex.panel.message
    ex.move_point("1010", float("nan"), 0.0)
    assert "finite" in ex.panel.message
    assert np.isfinite(ex.xy).all()


def test_warnings_for_layout_D_and_F2():
    exd = QvvExplorer.from_layout("D")
    exf = QvvExplorer.from_layout("F2")
    try:
        assert "1030-2030" in exd.panel.message
        assert len(exd._pairs.get_segments()) == 1
        assert "poorly checked" in exf.panel.message and "1010 (0.08)" in exf.panel.message
        # the eight corner points lie on y^2 = d^2, a function of the model; moving
        # 2030 does not help, moving a corner point off that curve does
        exd.move_point("2030", 90.0, 45.0)
        assert "1030-2030" in exd.panel.message
        exd.move_point("1020", 0.0, 45.0)
        assert "1030-2030" not in exd.panel.message
        shown_matches_library(exd)
    finally:
        plt.close(exd.fig)
        plt.close(exf.fig)


def test_uncheckable_point_warning():
    xy = [[0, 90], [45, 90], [90, 90], [0, -90], [45, -90], [90, -90], [0, 0]]
    ex = QvvExplorer(["1010", "1011", "2010", "1050", "1051", "2050", "1030"], xy)
    try:
        assert "cannot be checked (q_ii = 0): 1030" in ex.panel.message
        assert ex.summary.uncheckable == (6,)
    finally:
        plt.close(ex.fig)


def test_hallert_layout_and_reset():
    ex = QvvExplorer.from_layout("15", b=100, d=100)
    try:
        assert ex.summary.r == 10 and ex.names[0] == "11"
        ex.select("33")
        ex.nudge(10.0, 0.0)
        ex.reset_button.click()
        assert ex.xy[ex.names.index("33")].tolist() == [100.0, 0.0]
        shown_matches_library(ex)
    finally:
        plt.close(ex.fig)


def test_fifty_points_and_timings():
    rng = np.random.default_rng(7)
    xy = rng.uniform([-10, -90], [100, 90], (50, 2))
    ex = QvvExplorer([f"P{i}" for i in range(50)], xy)
    try:
        ex.select("P3")
        ex.nudge(1.0, 1.0)
        s = shown_matches_library(ex)
        assert s.r == 45
        assert set(ex.timings) == {"recompute", "artists", "draw_idle"}
    finally:
        plt.close(ex.fig)
