"""Tests of Hallert's appendix data (numphot.data) against recomputation with numphot.parallax."""
import math
import re

import numpy as np
import pytest

from numphot.data import (
    HallertDataset,
    hallert_appendix,
    hallert_auxiliary_positions,
    hallert_dataset,
    hallert_decisions,
)
from numphot.parallax import ELEMENTS, POINTS6, POINTS9, POINTS15, relative_orientation
from numphot.appendix import rounding_bound, smallest_parallax_change

DATA = hallert_appendix()
KEYS = list(DATA)
AUX = ("11a", "13a", "21a", "23a", "41a", "43a", "51a", "53a")


def _recomputed(ds):
    p = ds.parallaxes()
    r6 = relative_orientation(p, ds.b, ds.d, ds.h, use=POINTS6)
    out = dict(zip(ELEMENTS, r6.x, strict=True))
    out["mu6"] = r6.mu
    out["mu9"] = relative_orientation(p, ds.b, ds.d, ds.h, use=POINTS9).mu
    out["mu15"] = relative_orientation(p, ds.b, ds.d, ds.h, use=POINTS15).mu
    return out, r6


def _agrees(value, printed, decimals):
    return abs(value - printed) <= 0.5 * 10.0 ** (-decimals) + 1e-9


def test_six_data_sets_and_geometry():
    assert KEYS == [("A", "Dowdy"), ("A", "Mahoney"), ("B", "Dowdy"), ("B", "Mahoney"), ("C", "Dowdy"), ("C", "Mahoney")]
    for (cam, _op), ds in DATA.items():
        assert isinstance(ds, HallertDataset)
        assert (ds.b, ds.d, ds.h) == ((100.0, 100.0, 150.0) if cam == "A" else (90.0, 90.0, 153.0))
        assert set(ds.printed) == set(ELEMENTS) | {"mu6", "mu9", "mu15"}
    assert hallert_dataset("B", "Dowdy").diapositives == "23-24"
    assert hallert_dataset("a", "DOWDY").diapositives == "1689-1690"


def test_every_point_present():
    for key, ds in DATA.items():
        assert set(POINTS15) <= set(ds.names), key
        extra = set(ds.names) - set(POINTS15)
        expected = set(AUX) if key in [("B", "Dowdy"), ("C", "Dowdy"), ("C", "Mahoney")] else set()
        assert extra == expected, key
        assert set(ds.parallaxes()) == set(POINTS15)  # auxiliary points only on request
        assert set(ds.parallaxes(known_only=False)) == set(ds.names)
        assert all(np.isfinite(list(ds.residuals(known_only=False).values())))


def test_unknown_data_set():
    with pytest.raises(ValueError, match=r"cameras are A, B, C and operators Dowdy, Mahoney"):
        hallert_dataset("D", "Dowdy")


def test_reduced_parallax_is_average_minus_point_31():
    for key, ds in DATA.items():
        a31 = ds.averages()["31"]
        for pt in ds.points:
            diff = round(pt.average - a31, 3)
            if "G4" in pt.decisions:  # C Mahoney: reduced parallax 0.001 above the difference
                assert math.isclose(pt.parallax - diff, 0.001, abs_tol=1e-9), (key, pt.point)
            else:
                assert math.isclose(pt.parallax, diff, abs_tol=1e-9), (key, pt.point)


def test_lost_signs_of_reduced_parallaxes_resolved():
    cells = [(k, pt) for k, ds in DATA.items() for pt in ds.points if "S1" in pt.decisions]
    assert len(cells) == 33
    for _key, pt in cells:
        assert pt.parallax < 0 and not pt.parallax_ocr.strip().startswith(("+", "-"))


def test_lost_signs_of_residuals_match_recomputation():
    for key, ds in DATA.items():
        _, r6 = _recomputed(ds)
        for pt in ds.points:
            if "S2" in pt.decisions:
                v = r6.residuals[pt.point]
                assert np.sign(v) == np.sign(pt.residual), (key, pt.point)
                assert abs(v - pt.residual) < 0.0006, (key, pt.point)
    assert hallert_dataset("B", "Dowdy").residuals()["11"] == 0.002  # the one lost '+'


def test_printed_residuals_reproduced():
    for key, ds in DATA.items():
        _, r6 = _recomputed(ds)
        for pt in ds.points:
            if not pt.has_position or {"G5", "G7", "G8"} & set(pt.decisions):
                continue
            assert _agrees(r6.residuals[pt.point], pt.residual, 3), (key, pt.point)


def test_declared_results_reproduced_to_printed_digits():
    for key, ds in DATA.items():
        comp, _ = _recomputed(ds)
        for name in ds.printed:
            ok = _agrees(comp[name], ds.printed[name], ds.decimals[name])
            assert ok == (name in ds.reproduced), (key, name, comp[name], ds.printed[name])
    # Dowdy and camera A: everything
    for key in [("A", "Dowdy"), ("A", "Mahoney"), ("B", "Dowdy"), ("C", "Dowdy")]:
        assert len(DATA[key].reproduced) == 8


def test_mahoney_b_c_within_rounding_of_the_parallaxes():
    for key in [("B", "Mahoney"), ("C", "Mahoney")]:
        ds = DATA[key]
        comp, _ = _recomputed(ds)
        bound = rounding_bound(POINTS6, ds.b, ds.d, ds.h)
        half = np.array([0.5 * 10.0 ** -ds.decimals[e] for e in ELEMENTS])
        diff = np.array([comp[e] - ds.printed[e] for e in ELEMENTS])
        assert np.all(np.abs(diff) <= bound + half)
        printed = {e: ds.printed[e] for e in ELEMENTS}
        res = {k: v for k, v in ds.residuals().items()}
        change = smallest_parallax_change(
            ds.parallaxes(), ds.b, ds.d, ds.h, printed, ds.decimals, residuals=res, use=POINTS6, mu=ds.printed["mu6"]
        )
        assert change.feasible and change.max_change < 0.0005, key
        sol = change.solution
        for e in ELEMENTS:
            assert _agrees(getattr(sol, e), ds.printed[e], ds.decimals[e]), (key, e)
        # no single misprinted orientation-point cell explains the printed elements
        for n in POINTS6:
            one = smallest_parallax_change(ds.parallaxes(), ds.b, ds.d, ds.h, printed, ds.decimals, use=POINTS6, vary=[n])
            assert not one.feasible, (key, n)


def test_dowdy_needs_no_change():
    for key in [("A", "Dowdy"), ("C", "Dowdy"), ("A", "Mahoney")]:
        ds = DATA[key]
        printed = {e: ds.printed[e] for e in ELEMENTS}
        res = {k: v for k, v in ds.residuals().items() if k != "21" or key != ("A", "Mahoney")}
        c = smallest_parallax_change(ds.parallaxes(), ds.b, ds.d, ds.h, printed, ds.decimals, residuals=res, use=POINTS6)
        assert c.feasible and c.max_change < 1e-9, key


def test_auxiliary_positions_reproduce_residuals():
    pos = hallert_auxiliary_positions()
    assert set(pos) == set(AUX)
    for key in [("B", "Dowdy"), ("C", "Dowdy"), ("C", "Mahoney")]:
        ds = DATA[key]
        _, r6 = _recomputed(ds)
        for name in AUX:
            pt = next(p for p in ds.points if p.point == name)
            x, y = pos[name][0] * ds.b, pos[name][1] * ds.d
            row = np.array([-1, -y / ds.h, ds.b - x, -(ds.b - x) * y / ds.h, ds.h + y**2 / ds.h])
            v = row @ r6.x - pt.parallax
            if "G6" in pt.decisions:
                assert abs(v - pt.residual) > 0.03
            else:
                assert abs(v - pt.residual) < 0.0009, (key, name, v)
    # G2: the corrected average of B Dowdy 53a
    pt = next(p for p in DATA[("B", "Dowdy")].points if p.point == "53a")
    assert pt.average == 5.696 and pt.average_ocr == "5.746" and pt.parallax == -0.994


def test_every_decision_documented():
    text = hallert_decisions()
    ids = {d for ds in DATA.values() for pt in ds.points for d in pt.decisions}
    ids |= {d for ds in DATA.values() for d in ds.decisions}
    assert ids  # there are decisions
    for d in ids:
        assert re.search(rf"(\*\*{d} |## {d} )", text), d


def test_ocr_text_kept():
    ds = hallert_dataset("C", "Mahoney")
    assert ds.ocr["mu15"].startswith("\\mu_{12}")
    pt = next(p for p in ds.points if p.point == "51a")
    assert pt.parallax_ocr == "- ,292" and pt.parallax == -0.292
    assert hallert_dataset("B", "Dowdy").ocr["dkappa"] == "d\\kappa_2 =003237"
