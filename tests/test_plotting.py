"""Tests of numphot.plots.drawing: positions, labels, arrow lengths, in-place updates, errors."""
import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from numphot.plots import drawing as npl  # noqa: E402
from numphot.parallax import POINTS6, POINTS9, POINTS15, design_matrix, point_xy  # noqa: E402

B, D, H = 100.0, 100.0, 150.0


def new_ax(**kw):
    return Figure().add_subplot(**kw)


# --- layouts -------------------------------------------------------------------------

def test_layouts_are_hallerts():
    assert npl.hallert_layout("15") == tuple(POINTS15)
    assert npl.hallert_layout("gruber") == npl.hallert_layout("6") == tuple(POINTS6)
    assert tuple(POINTS6) == ("11", "13", "31", "33", "51", "53")
    assert npl.hallert_layout("9") == tuple(POINTS9)
    assert npl.hallert_layout(["53", "11"]) == ("53", "11")


@pytest.mark.parametrize("bad, match", [("7", "unknown Hallert layout"),
                                         (["11", "61"], r"unknown Hallert point name\(s\) \['61'\]"),
                                         ("14", "unknown Hallert point")])
def test_layout_errors(bad, match):
    with pytest.raises(ValueError, match=match):
        npl.hallert_layout(bad)


# --- draw_points -----------------------------------------------------------------------

def test_draw_points_positions_labels_outline():
    ax = new_ax()
    xy = np.array([[0.0, 10.0], [5.0, -3.0], [2.0, 2.0]])
    art = npl.draw_points(ax, ["a", "b", "c"], xy, outline=(50, 20))
    np.testing.assert_array_equal(art.points.get_offsets(), xy)
    assert [t.get_text() for t in art.labels] == ["a", "b", "c"]
    assert [t.xy for t in art.labels] == [tuple(r) for r in xy]
    assert (art.outline.get_x(), art.outline.get_y()) == (0.0, -20.0)
    assert (art.outline.get_width(), art.outline.get_height()) == (50.0, 40.0)
    assert art.highlight is None


def test_draw_points_highlight_and_later_rings():
    ax = new_ax()
    art = npl.draw_points(ax, ["a", "b", "c"], [[0, 0], [1, 0], [2, 0]],
                          highlight=[False, True, False])
    assert art.highlight.get_sizes().tolist() == [0.0, 180.0, 0.0]
    art.set_highlight([True, False, True])
    assert art.highlight.get_sizes().tolist() == [180.0, 0.0, 180.0]
    plain = npl.draw_points(ax, ["a"], [[0, 0]])
    with pytest.raises(ValueError, match="drawn without highlight"):
        plain.set_highlight([True])


@pytest.mark.parametrize("names, xy, kw, match", [
    (["a", "b"], [[0, 0]], {}, "got 2 names but 1 positions"),
    (["a"], [0, 0], {}, r"shape \(n, 2\)"),
    (["a", "b"], [[0, 0], [np.nan, 1]], {}, r"point\(s\) \['b'\] have NaN"),
    (["a"], [[0, 0]], {"outline": (0, 10)}, "b must be a positive"),
    (["a"], [[0, 0]], {"highlight": [True, False]}, "one True/False per point"),
])
def test_draw_points_errors(names, xy, kw, match):
    with pytest.raises(ValueError, match=match):
        npl.draw_points(new_ax(), names, xy, **kw)


def test_draw_layout_hallert_uses_point_xy():
    ax = new_ax()
    art = npl.draw_layout_hallert(ax, "15", B, D, highlight=["31", "33"], show_all=True)
    np.testing.assert_allclose(art.points.get_offsets(), point_xy(list(POINTS15), B, D))
    assert [t.get_text() for t in art.labels] == list(POINTS15)
    rings = dict(zip(POINTS15, art.highlight.get_sizes(), strict=True))
    assert rings["31"] > 0 and rings["33"] > 0 and rings["11"] == 0
    assert art.outline.get_width() == B and art.outline.get_height() == 2 * D


def test_draw_layout_hallert_errors():
    with pytest.raises(ValueError, match="not in the drawn layout"):
        npl.draw_layout_hallert(new_ax(), "gruber", B, D, highlight=["22"])
    with pytest.raises(ValueError, match="d must be a positive"):
        npl.draw_layout_hallert(new_ax(), "9", B, -1.0)


def test_draw_layout_molnar_columns():
    names = ["1010", "1030", "1050", "2010", "2030", "2050"]
    xy = [[0, 90], [0, 0], [0, -90], [90, 90], [90, 0], [90, -90]]
    art = npl.draw_layout_molnar(new_ax(), names, xy, outline=True)
    assert [t.get_text() for t in art["10"].labels] == names[:3]
    np.testing.assert_array_equal(art["20"].points.get_offsets(), xy[3:])
    only_left = npl.draw_layout_molnar(new_ax(), names[:2], xy[:2])
    assert list(only_left) == ["10"]
    with pytest.raises(ValueError, match="four digits starting with 10"):
        npl.draw_layout_molnar(new_ax(), ["1010", "201"], xy[:2])


# --- parallax fields -------------------------------------------------------------------

def tips(field):
    """Arrow/bar end points in data coordinates, read back from the artist."""
    if field.style == "arrows":
        q = field.artist
        return q.get_offsets() + np.column_stack([q.U, q.V]) * (1.0 / q.scale)
    return np.array([seg[1] for seg in field.artist.get_segments()])


@pytest.mark.parametrize("style", ["arrows", "bars"])
def test_field_lengths_follow_scale_and_update_in_place(style):
    ax = new_ax()
    xy = np.asarray(point_xy(list(POINTS15), B, D))
    p = np.linspace(-0.2, 0.3, 15)
    f = npl.draw_parallax_field(ax, xy, p, scale=250.0, style=style, values=True)
    np.testing.assert_allclose(tips(f), xy + np.column_stack([0 * p, 250.0 * p]))
    artist, n_children = f.artist, len(ax.get_children())
    p2 = -p[::-1]
    changed = f.update(p2)
    assert f.artist is artist and artist in changed
    assert len(ax.get_children()) == n_children  # nothing new was plotted
    np.testing.assert_allclose(tips(f), xy + np.column_stack([0 * p, 250.0 * p2]))
    assert [t.get_text() for t in f.values] == [npl.format_value(v) for v in p2]
    np.testing.assert_allclose(np.asarray(f.artist.get_array()).ravel(), p2)


def test_field_scale_bar_and_auto_scale():
    ax = new_ax()
    xy = [[0, 0], [100, 0], [0, 200]]
    f = npl.draw_parallax_field(ax, xy, [0.1, -0.4, 0.0])
    assert f.scale == pytest.approx(0.25 * 200 / 0.4)
    bar, label = f.scalebar
    ref = float(label.get_text().split()[0])
    assert label.get_text().endswith(" mm")
    assert np.ptp(bar.get_ydata()) == pytest.approx(f.scale * ref)
    zero = npl.draw_parallax_field(new_ax(), xy, [0.0, 0.0, 0.0], scale=500)
    assert zero.norm.vmax > 0 and zero.scale == 500.0


@pytest.mark.parametrize("kw, p, match", [
    ({}, [0.1, 0.2], "one y-parallax per point"),
    ({}, [0.1, np.inf, 0.0], "finite"),
    ({"style": "circles"}, [0, 0, 0], "style must be"),
    ({"scale": 0}, [0, 0, 0], "scale must be a positive"),
    ({"ref": -0.1}, [0, 0, 0], "ref must be a positive"),
])
def test_field_errors(kw, p, match):
    with pytest.raises(ValueError, match=match):
        npl.draw_parallax_field(new_ax(), [[0, 0], [1, 0], [0, 1]], p, **kw)


def test_field_update_errors():
    f = npl.draw_parallax_field(new_ax(), [[0, 0], [1, 0]], [0.1, 0.2])
    with pytest.raises(ValueError, match="one y-parallax per drawn point"):
        f.update([0.1])
    with pytest.raises(ValueError, match="finite"):
        f.update([np.nan, 0.0])


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-5, 5, allow_nan=False), min_size=1, max_size=15),
       st.floats(1.0, 1e4))
def test_bar_length_is_scale_times_parallax(p, scale):
    p = np.array(p)
    xy = np.column_stack([np.arange(p.size, dtype=float), np.zeros(p.size)])
    f = npl.draw_parallax_field(new_ax(), xy, p, scale=scale, style="bars")
    np.testing.assert_allclose(tips(f)[:, 1] - xy[:, 1], scale * p, rtol=1e-12, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.floats(1e-6, 1e6))
def test_nice_length_is_round_and_close(value):
    n = npl.nice_length(value)
    mant = n / 10.0 ** np.floor(np.log10(n) + 1e-9)
    assert any(np.isclose(mant, m) for m in (1.0, 2.0, 5.0))
    assert value / 1.6 <= n <= value * 1.6


def test_nice_length_rejects_zero():
    with pytest.raises(ValueError, match="positive and finite"):
        npl.nice_length(0.0)


# --- element panels and the pair sketch ------------------------------------------------

def test_element_patterns_are_design_matrix_columns():
    axes = Figure().subplots(1, 5)
    fields = npl.draw_element_patterns(axes, B, D, H)
    A = design_matrix(list(POINTS15), B, D, H)
    sizes = [npl.ELEMENT_SIZES[e] for e in ("dby", "dbz", "dkappa", "dphi", "domega")]
    for j, f in enumerate(fields):
        np.testing.assert_allclose(f.p, A[:, j] * sizes[j], atol=1e-15)
        assert f.scale == fields[0].scale  # one common scale
    # the rings mark exactly the points an element does not move
    for ax, j in zip(axes, range(5), strict=False):
        hl = [c for c in ax.collections if c.get_sizes().size == 15
              and np.all(np.isin(c.get_sizes(), [0.0, 180.0]))][0]
        np.testing.assert_array_equal(hl.get_sizes() > 0, np.isclose(A[:, j], 0.0))
    with pytest.raises(ValueError, match="need 5 axes"):
        npl.draw_element_patterns(axes[:4], B, D, H)
    with pytest.raises(ValueError, match="unknown element"):
        npl.draw_element_patterns(axes, B, D, H, sizes={"dbx": 1.0})


def test_dependent_pair_sketch():
    ax = new_ax(projection="3d")
    art = npl.draw_dependent_pair(ax, B, D, H)
    np.testing.assert_allclose(np.asarray(art["centres"]._offsets3d).T,
                               [[0, 0, H], [B, 0, H]])
    assert len(art["elements"]) == 5  # by, bz, kappa, phi, omega
    with pytest.raises(ValueError, match="h must be a positive"):
        npl.draw_dependent_pair(new_ax(projection="3d"), B, D, 0.0)


def _rot(axis, a):
    c, s = np.cos(a), np.sin(a)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]  # right-hand rule: i -> j
    R = np.eye(3)
    R[i, i] = R[j, j] = c
    R[i, j], R[j, i] = -s, s
    return R


def test_sketched_senses_reproduce_the_design_matrix_signs():
    """p = y' - y'': intersect the turned/shifted right bundle with the model plane.

    draw_dependent_pair draws by, bz along +y, +z, kappa and phi by the right-hand
    rule and omega against it; with those senses a numerical ray intersection gives
    exactly the columns of design_matrix (to first order).
    """
    xy = np.asarray(point_xy(list(POINTS15), B, D))
    rays = np.column_stack([xy[:, 0] - B, xy[:, 1], np.full(15, -H)])  # right bundle, O'' = (b, 0, h)

    def y_right(by=0.0, bz=0.0, R=None):
        R = np.eye(3) if R is None else R
        r = rays @ R.T
        return by + (H + bz) / -r[:, 2] * r[:, 1]

    e = 1e-7
    y0 = y_right()  # = y' of the left ray: without orientation errors the rays meet
    moves = [dict(by=e), dict(bz=e), dict(R=_rot("z", e)), dict(R=_rot("y", e)),
             dict(R=_rot("x", -e))]  # omega: clockwise seen from +x
    A = design_matrix(list(POINTS15), B, D, H)
    for j, mv in enumerate(moves):
        np.testing.assert_allclose((y0 - y_right(**mv)) / e, A[:, j], atol=2e-4)
