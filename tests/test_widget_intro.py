"""The layout picker of chapter 00, driven from Python."""
import matplotlib

matplotlib.use("Agg")

import pytest

from numphot.widgets.intro import LAYOUTS, LayoutPicker, load_layout


def test_every_layout_loads_with_r_equal_n_minus_5():
    for label in LAYOUTS:
        names, xy, s = load_layout(label)
        assert len(names) == xy.shape[0] == s.n
        assert s.r == s.n - 5
        assert abs(s.trace - s.r) < 1e-9


def test_picker_follows_the_menu():
    picker = LayoutPicker()
    assert picker.summary.r == 1 and "r</b> = n &minus; u = 1" in picker.readout.value
    assert "noticed, never located" in picker.readout.value
    picker.menu.value = "Hallert, 15 points"
    assert picker.summary.n == 15 and picker.summary.r == 10
    assert "r</b> = n &minus; u = 10" in picker.readout.value
    picker.menu.value = "Molnár D"
    assert "1030-2030" in picker.panel.message  # the dependent pair of example D is flagged
    assert picker.menu.value == "Molnár D"


def test_unknown_layout_is_a_clear_error():
    with pytest.raises(ValueError, match="choose one of"):
        load_layout("Molnár Z")


def test_no_figure_header_above_the_picture():
    """With the ipympl backend of JupyterLab the picker's picture has no "Figure 1" header and no
    toolbar: it does not move, so the header would only push the menu down (a defect seen in the
    browser). Run in a fresh interpreter, whose backend is ipympl's widget canvas."""
    import subprocess
    import sys
    import textwrap

    code = textwrap.dedent("""
        import matplotlib
        matplotlib.use("module://ipympl.backend_nbagg")
        import ipywidgets
        from numphot.widgets.intro import LayoutPicker
        p = LayoutPicker()
        canvas = p.fig.canvas
        assert isinstance(canvas, ipywidgets.DOMWidget), type(canvas)
        print(canvas.header_visible, canvas.toolbar_visible)
        """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split()[-2:] == ["False", "False"], out.stdout
