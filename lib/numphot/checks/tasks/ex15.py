"""Exercise 15 · capstone: a self-checking strip (Molnár 1-2, App. I-III)."""
import dataclasses
from functools import cache

import numpy as np

from numphot.tolerances import mu_xy, mu_z, tolerance_relative_orientation
from numphot.checks._core import Expect, Mistake, register
from numphot.checks._lsq import redundancy_numbers as _redundancy_numbers
from numphot.pipeline import PLANTED_FIDUCIALS, model, photo, planted_strip
from numphot.pipeline_report import compare_with_truth, flagged

t = 0.010


@cache
def data():
    sim, camera, measurements = planted_strip()
    return sim, camera, measurements, [photo(m, camera, t=t) for m in measurements]


@register("15.1")
def _t1():
    t2, c2, p2 = 0.015, 152.67, 90.0
    M = 2.9e6 / c2
    mu_xy_max, mu_z_max = 0.080, 0.10             # the tolerances the job must keep (mm, photo scale)
    M_max = 3000.0 + 15000.0 * (mu_xy_max / (3 * t2) - 1)      # (2.18) turned round for M
    assert abs(mu_xy(t2, M_max) - mu_xy_max) < 1e-12
    p_min = 5 * c2 * t2 / mu_z_max                             # (2.19) turned round for p
    assert abs(mu_z(t2, c2, p_min) - mu_z_max) < 1e-12
    return {
        "M": Expect(M, rtol=1e-6, mistakes=(Mistake(3500.0 * 1000.0 / c2, "the flying height above the terrain is H - h, not H."),)),
        "delta": Expect(tolerance_relative_orientation(t2), rtol=1e-9),
        "H_max": Expect(M_max * c2 / 1000.0, rtol=1e-6, unit="m", mistakes=(
            Mistake(15000.0 * (mu_xy_max / (3 * t2) - 1) * c2 / 1000.0,
                    "(2.18) counts the scale beyond 1 : 3000: add the 3000 back to M before you multiply by c."),
            Mistake(M_max, "that is the scale denominator M; the height above the terrain is M c (in m)."),
            Mistake(M_max * c2 / 1000.0 + 600.0,
                    "that is the height above sea level; the task asks for the height above the terrain, H - h."),
        )),
        "p_min": Expect(p_min, rtol=1e-6, mistakes=(
            Mistake(c2 * mu_z_max / (5 * t2), "(2.19) has the parallax in the denominator: p = 5 c t / mu_Z."),
            Mistake(mu_z(t2, c2, p2), "that is mu_Z at p = 90 mm; the task asks for the parallax that makes it 0.10 mm."),
        )),
    }


@register("15.2")
def _t2():
    sim, camera, measurements, photos = data()
    fid = measurements[2].fiducials - np.array([[0.0, 0.0], PLANTED_FIDUCIALS[(3, 2)], [0.0, 0.0], [0.0, 0.0]])
    clean3 = photo(dataclasses.replace(measurements[2], fiducials=fid), camera, t=t)
    tx, tc = photos[2].fiducials.torsion_x, clean3.fiducials.torsion_x
    k = (tx - tc) / 0.05
    return {
        "torsion_x": Expect(tx, rtol=1e-9),
        "torsion_clean": Expect(tc, rtol=1e-9, mistakes=(
            Mistake(2 * tx - tc, "you added the planted error instead of subtracting it (the torsion is linear in it)."),
        )),
        "k": Expect(k, rtol=1e-6),
        "e_min": Expect(3 * t / abs(k), rtol=1e-6, mistakes=(Mistake(t / abs(k), "PHOTO flags at 3 t, not at t."),)),
    }


@cache
def _run(blunders):
    sim, camera, ms = planted_strip(blunders=dict(blunders), reading_blunders={}, fiducial_blunders={})
    return sim, model([photo(m, camera, t=t) for m in ms], camera, t=t)


@register("15.3")
def _t3():
    sim_x, res_x = _run((((2, "1031"), (0.10, 0.0)),))
    n_flags = sum(len(v) for v in flagged(res_x.photos, res_x).values())
    names, d, _ = compare_with_truth(res_x, dict(zip(sim_x.names, sim_x.ground, strict=True)))
    i = list(names).index("1031")
    return {
        "n_flags": Expect(n_flags, "int"),
        "dZ_1031": Expect(d[i, 2], rtol=1e-6, mistakes=(Mistake(d[i, 1], "that is the Y error; Z is the third coordinate."),)),
    }


#: Task 4: the point of model 4 that was not read on photograph 5 (its row leaves A)
LEFT_OUT = "4010"


@register("15.4")
def _t4():
    _, res_0 = _run(())
    m4 = res_0.models[3]
    names = list(m4.names)
    A = np.asarray(m4.orientation.adjustment.A, float)
    keep = [j for j, n in enumerate(names) if n != LEFT_OUT]
    i, i_kept = names.index("4020"), [names[j] for j in keep].index("4020")
    q = float(_redundancy_numbers(A[keep])[i_kept])
    q_all = float(_redundancy_numbers(A)[i])                     # the library's .redundancy_numbers[i]
    q_shifted = float(_redundancy_numbers(A[keep])[i])          # the row of 4020 read before the deletion
    H_kept = 1 - q
    _, res_y = _run((((5, "4020"), (0.0, 0.05)),))
    caught = (4, "4020") in flagged(res_y.photos, res_y)["relative orientation"]
    all_rows = (f"that is the redundancy number of 4020 with all {len(names)} rows of model 4 (the library's "
                f".redundancy_numbers); the task leaves the row of {LEFT_OUT} out first.")
    return {
        "q_4020": Expect(q, rtol=1e-6, mistakes=(
            Mistake(q_all, all_rows),
            Mistake(H_kept, "that is the diagonal of the hat matrix A (A^T A)^-1 A^T; Qvv is I - H."),
            Mistake(q_shifted, f"that is the row after 4020's: once the row of {LEFT_OUT} is deleted, the rows "
                               "below it move up by one."),
        )),
        "dy_catch": Expect(3 * t / np.sqrt(q), rtol=1e-6, mistakes=(
            Mistake(3 * t / np.sqrt(q_all), all_rows.replace("that is", "that comes from")),
            Mistake(3 * t / q, "(2.13) tests v / sqrt(q): divide 3t by sqrt(q), not by q."),
            Mistake(3 * t * np.sqrt(q), "the blunder's part of the scaled residual is sqrt(q) times the blunder: divide by sqrt(q)."),
        )),
        "caught": Expect(bool(caught), "bool", hint="Look for (4, \"4020\") in flagged(...)[\"relative orientation\"]."),
    }
