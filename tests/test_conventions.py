"""One sign convention for Hallert's chapters 02–06: row 1 at y = -d, every printed formula as printed.

The chapters may not fall back to the mirrored frame (row 1 at y = +d) in which the dphi and dbz
terms of (11)–(14) change sign, and the library's defaults must be the course frame, so that
chapter 05's corrections and chapter 06's (34)–(36) can be combined without a sign change.
"""
import inspect
import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

from numphot import accumulation as S
from numphot import corrections as C
from numphot.conventions import CONVENTION, design_row, hallert_xy
from numphot.parallax import POINTS6, POINTS15, design_matrix, six_point_coefficients

ROOT = Path(__file__).resolve().parent.parent
HALLERT_CHAPTERS = sorted(p for p in (ROOT / "notebooks").glob("0[2-6]-*.ipynb"))


def _code(path):
    nb = nbformat.read(path, as_version=4)
    return [(k, c.source) for k, c in enumerate(nb.cells) if c.cell_type == "code"]


def test_the_hallert_chapters_are_there():
    assert [p.name[:2] for p in HALLERT_CHAPTERS] == ["02", "03", "04", "05", "06"]


@pytest.mark.parametrize("path", HALLERT_CHAPTERS, ids=lambda p: p.name[:2])
def test_no_chapter_uses_the_other_convention(path):
    for k, src in _code(path):
        # the keyword of the old frame, and the mirrored frame asked for explicitly
        assert not re.search(r"[(,]\s*printed\s*=(?!=)", src), f"{path.name}, cell {k}: 'printed=' is the old keyword"
        assert not re.search(r"\bconvention\s*=\s*['\"]mirrored", src), (
            f"{path.name}, cell {k}: uses the mirrored frame (row 1 at y = +d); the course frame is the default")
        if path.name[:2] in ("05", "06"):
            # coordinates for the correction formulas come from the course frame, not point_xy (row 1 at +d)
            assert "point_xy(" not in src, f"{path.name}, cell {k}: use numphot.conventions.hallert_xy"


def test_chapter_00_states_the_convention_once():
    nb = nbformat.read(ROOT / "notebooks" / "00-introduction.ipynb", as_version=4)
    text = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    assert len(re.findall(r"## One sign convention", text)) == 1
    assert "row 1 at $y = -d$" in text


def test_every_correction_function_defaults_to_the_course_frame():
    assert CONVENTION == "hallert"
    for name in C.__all__:
        f = getattr(C, name)
        if callable(f) and not inspect.isclass(f):
            params = inspect.signature(f).parameters
            assert "printed" not in params, name
            if "convention" in params:
                assert params["convention"].default == "hallert", name


def test_printed_1_to_5_hold_in_the_course_frame():
    b, d, h = 100.0, 90.0, 150.0
    xy = hallert_xy(list(POINTS6), b, d)
    assert np.allclose(design_row(xy[:, 0], xy[:, 1], b, h), design_matrix(list(POINTS6), b, d, h))
    P = {n: np.eye(6)[i] for i, n in enumerate(POINTS6)}
    printed = np.array([
        -P["31"] * (1 / 3 + h**2 / (2 * d**2)) - P["33"] * (2 / 3 + h**2 / (2 * d**2))
        + (P["11"] + P["51"]) * (1 / 6 + h**2 / (4 * d**2)) - (P["13"] + P["53"]) * (1 / 6 - h**2 / (4 * d**2)),  # (1)
        h / (2 * d) * (P["53"] - P["13"]),                                                                       # (3)
        (P["11"] - P["13"] + P["31"] - P["33"] + P["51"] - P["53"]) / (3 * b),                                  # (2)
        h / (2 * d * b) * (P["51"] - P["53"] - P["11"] + P["13"]),                                               # (4)
        h / (4 * d**2) * (-2 * P["31"] - 2 * P["33"] + P["11"] + P["13"] + P["51"] + P["53"]),                   # (5)
    ])
    assert np.allclose(six_point_coefficients(b, d, h), printed)


@pytest.mark.parametrize("b,d,h", [(100.0, 100.0, 150.0), (92.0, 80.0, 150.0)])
def test_chapter_05_dh_and_36_agree_in_sign(b, d, h):
    # one model, left picture exact, dX = 0: (34)-(36) of chapter 06 must be (13), (14), (11) of chapter 05,
    # element by element -- in particular the dphi and dbz terms have the same sign
    x, y = hallert_xy(list(POINTS15), b, d).T
    coeff = C.element_coefficients(x, y, b, h)
    for j, name in enumerate(("dby", "dbz", "dkappa", "dphi", "domega")):
        e = np.eye(5)[j]
        right = np.array([e[2], e[3], e[4], e[0], e[1], 0.0])   # (dkappa, dphi, domega, dby, dbz, dX)
        dx, dy, dh = S.model_point_corrections(x, y, b, h, np.zeros(6), right)
        assert np.allclose(dh, coeff["h"][:, j], atol=1e-12), name
        assert np.allclose(dx, coeff["x"][:, j], atol=1e-12), name
        assert np.allclose(dy, coeff["y"][:, j], atol=1e-12), name
    # and the combination a student makes: dh of (11) for elements from (1)-(5), and (36)
    p = np.random.default_rng(13).normal(0, 0.01, 6)
    e = six_point_coefficients(b, d, h) @ p
    right = np.array([e[2], e[3], e[4], e[0], e[1], 0.0])
    dh36 = S.model_point_corrections(x, y, b, h, np.zeros(6), right)[2]
    assert np.allclose(dh36, C.dh(x, y, b, h, e[2], e[3], e[4], e[1]), atol=1e-12)
    assert not np.allclose(dh36, C.dh(x, y, b, h, e[2], e[3], e[4], e[1], convention="mirrored"), atol=1e-6)


def test_the_course_frame_is_the_geometry():
    # the exact two-ray intersection in the course frame corrects to zero with the default formulas
    r = C.simulate_model(100, 100, 150, [0.05, 0.03, 4e-4, -3e-4, 2e-4])
    assert r.max_abs("residual").max() < 2e-3 * r.max_abs("deformation").max()   # second order only
    mixed = C.simulate_model(100, 100, 150, [0.05, 0.03, 4e-4, -3e-4, 2e-4], correct_with="mirrored")
    assert mixed.max_abs("residual").max() > 0.3 * mixed.max_abs("deformation").max()
