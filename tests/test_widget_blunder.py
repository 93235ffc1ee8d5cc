"""Drive the blunder widget from Python: controls in, displayed numbers out."""
import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from numphot import blunder_tables  # noqa: E402
from numphot.data import printed_tables  # noqa: E402
from numphot.widgets.blunder import BlunderWidget  # noqa: E402


@pytest.fixture
def wdg():
    return BlunderWidget(layout="C", point="1010", blunder=0.10, seed=2)


def test_initial_state_matches_the_pure_function(wdg):
    ref = blunder_tables.blunder_table("C", "1010", 0.10, seed=2)
    assert wdg.panel.message == ""
    assert [r["N"] for r in wdg.table] == list(ref.names)
    np.testing.assert_allclose([r["v"] for r in wdg.table], ref.v)
    np.testing.assert_allclose([r["sqrt_q"] for r in wdg.table], ref.sqrt_q)
    np.testing.assert_allclose([r["v_bar"] for r in wdg.table], ref.v_bar)
    np.testing.assert_allclose([r["v_minus"] for r in wdg.table], ref.v_minus)
    assert wdg.indicated == ref.indicated
    assert "&lt;-- max abs" in wdg.html.value and "σ<sub>0</sub>" in wdg.html.value


def test_sqrt_q_follow_the_printed_table_2_7(wdg):
    printed = printed_tables()["2.7"]["sqrt_q"]
    np.testing.assert_allclose([r["sqrt_q"] for r in wdg.table], printed, atol=0.02)


def test_point_unit_and_seed_controls(wdg):
    wdg.point.value = "2030"
    assert [r["N"] for r in wdg.table if r["distorted"]] == ["2030"]
    v_mm = [r["v"] for r in wdg.table]
    wdg.unit.value = "sigma"
    wdg.blunder.value = 10.0  # 10 sigma = 0.10 mm: the same numbers
    np.testing.assert_allclose([r["v"] for r in wdg.table], v_mm)
    wdg.seed.value = 3
    assert not np.allclose([r["v"] for r in wdg.table], v_mm)
    assert wdg.result.blunder == pytest.approx(0.10)


def test_large_blunder_is_indicated_by_scaled_residual(wdg):
    wdg.layout.value = "B"
    wdg.point.value = "1041"
    wdg.unit.value = "sigma"
    wdg.blunder.value = 10.0
    assert wdg.indicated["max_abs_scaled"] == "1041"
    marks = [r for r in wdg.table if "max_abs_scaled" in r["marks"]]
    assert [r["N"] for r in marks] == ["1041"]


def test_layout_change_keeps_or_resets_the_point(wdg):
    wdg.layout.value = "E"  # 1010 exists in E: kept
    assert wdg.point.value == "1010" and len(wdg.table) == 8
    wdg.point.value = "1011"
    wdg.layout.value = "C"  # 1011 does not exist in C: first point
    assert wdg.point.value == "1010" and len(wdg.table) == 10
    assert wdg.panel.message == ""


def test_figure_artists_are_updated_not_replotted(wdg):
    n_coll = len(wdg.ax.collections)
    scatter = wdg._scatter
    wdg.layout.value = "B"
    assert wdg._scatter is scatter and len(wdg.ax.collections) == n_coll
    assert wdg._scatter.get_offsets().shape == (15, 2)
    assert sum(t.get_visible() for t in wdg._labels) == 15
    wdg.layout.value = "E"
    assert sum(t.get_visible() for t in wdg._labels) == 8


def test_errors_go_to_the_panel_and_keep_the_last_table(wdg):
    before = list(wdg.table)
    wdg.blunder.value = float("nan")
    assert "finite" in wdg.panel.message
    assert wdg.table == before
    assert wdg.blunder.value != wdg.blunder.value  # what was typed stays
    wdg.blunder.value = 0.05
    assert wdg.panel.message == ""


def test_f_test_shown(wdg):
    wdg.blunder.value = 0.0
    assert wdg.result.f_test.r == 5
    assert "F_{0.05, 5, inf}" in wdg.html.value
