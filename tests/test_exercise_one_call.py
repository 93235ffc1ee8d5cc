"""At most one task per exercise that one library call answers, and the reworked tasks refuse that call.

An answer is *one-call* when a student gets its mark with one ``numphot`` call, using the exercise's own
setup: the call's result read off (an entry, an attribute, an argmax, the ratio of two of its entries)
or times a constant the task gives -- the call a student who wants the answer would try. A task is
one-call when one of its answers is. Each exercise may keep one such task; the others ask to derive,
build (a propagation, a plane, a search), predict or invert a formula, so that the library is a tool,
not the answer.

Every task of every exercise is in exactly one of three tables, so that a one-call task cannot go
unnoticed:

* ``ONE_CALL`` names, for every task known to remain one-call, the call that answers it; the test runs
  that call and asks the judge, so the table cannot go stale: a task that stops being one-call fails
  here until its row goes.
* ``REWORKED`` holds, for each task that was one-call and was reworked, the call that used to answer
  it: the judge gives it no mark on any answer it gives.
* ``NOT_ONE_CALL`` says, for every other task, what the student must do that no single call does.

Exercises that still have more than one one-call task are listed in ``NOT_YET`` with those tasks; their
count test is an expected failure (strict: it fails as soon as the exercise is mended, so the entry
must go then).
"""
from __future__ import annotations

import numpy as np
import pytest

from numphot.checks import _expected_values, task_ids, verdicts


# ----------------------------------------------------------------------------- the exercises' setups
def _hallert(camera, observer):
    from numphot.data import hallert_dataset

    return hallert_dataset(camera, observer)


def _relor():
    from numphot.orientation import relative_orientation, relor_sample

    d = relor_sample()
    left, right, c = np.asarray(d["left"], float), np.asarray(d["right"], float), float(d["c"])
    return list(d["names"]), left, right, c, relative_orientation


def _ex05():
    from numphot.conventions import hallert_xy
    from numphot.parallax import POINTS6, six_point_solution

    ds = _hallert("A", "Dowdy")
    p = {k: ds.parallaxes()[k] for k in POINTS6}
    ro = six_point_solution(p, ds.b, ds.d, ds.h)
    return ds, p, ro, hallert_xy


def _plane():
    from numphot.adjust import adjust
    from numphot.examples import plane_design_matrix, spot_heights

    data = spot_heights(10, sigma=0.01, seed=3, blunder=(2, 0.05))
    A = plane_design_matrix(data.XY)
    return adjust, A, data.z


def _ex09():
    from numphot.simulate import strip as simulate_strip
    from numphot.strip import connect_model
    from numphot.strip_orientation import orient_strip

    sim = simulate_strip(4, seed=30, sigma_x=0.1, sigma_y=0.007, base_variation=0.0, jitter=0.0)
    oriented = orient_strip(sim, sim.c)
    names, P_strip, _ = oriented.formation.pass_point_table(1)
    model2 = dict(zip(*oriented.models[1], strict=True))
    names = list(names)
    return connect_model((names, np.asarray(P_strip, float)), (names, np.array([model2[n] for n in names])))


# ----------------------------------------------------------------------------- one call per answer
def _c_01_4():
    adjust, A, z = _plane()
    res = adjust(A, z)
    return {"i_v": int(np.argmax(np.abs(res.v))), "i_scaled": int(np.nanargmax(np.abs(res.scaled_residuals))),
            "i_loo": int(np.nanargmax(np.abs(res.leave_one_out_residuals())))}


def _c_03_2():
    from numphot.parallax import POINTS6, weight_numbers

    ds = _hallert("C", "Mahoney")
    return {"Q6": weight_numbers(POINTS6, ds.b, ds.d, ds.h)}


def _c_04_3():
    from numphot.appendix import smallest_parallax_change
    from numphot.parallax import ELEMENTS, POINTS6

    cb = _hallert("B", "Mahoney")
    ch = smallest_parallax_change(cb.parallaxes(), cb.b, cb.d, cb.h, {e: cb.printed[e] for e in ELEMENTS},
                                  cb.decimals, use=POINTS6)
    return {"max_change": ch.max_change, "within_rounding": ch.max_change < 0.0005}


def _c_05_3():
    from numphot import corrections as C

    ds, p, ro, hallert_xy = _ex05()
    (x13, y13), = hallert_xy(["13"], ds.b, ds.d)
    mu = ds.printed["mu6"]
    return {"M_centre": C.standard_error_h([ds.b / 2], [0.0], ds.b, ds.d, ds.h, mu)[0],
            "M_corner": C.standard_error_h([x13], [y13], ds.b, ds.d, ds.h, mu)[0]}


def _c_06_1():
    from numphot import accumulation as S

    elements = np.zeros((6, 5))
    elements[:, 1] = [0.03, -0.02, 0.05, 0.01, -0.03, 0.02]
    elements[:, 3] = np.array([0.6, -0.4, 0.3, 0.2, -0.5, 0.7]) * 1e-3
    return {"Dbz": S.accumulate(elements, 92.0, 210.0)[:, 4]}


def _c_07_2():
    from numphot import stereogram as st

    names, left, right, c, relative_orientation = _relor()
    ro = relative_orientation(left, right, c, names=names)
    args = (left, ro.right_t, c, ro.tan_tau, ro.tan_nu)
    x114, x113 = st.x0(*args, method="1.14"), st.x0(*args, method="1.13")
    return {"x0_114": x114, "x0_113": x113, "worst": names[int(np.argmax(np.abs(x113 - x114)))]}


def _c_08_2():
    names, left, right, c, relative_orientation = _relor()
    ro = relative_orientation(left, right, c, names=names, method="molnar")
    return {"elements": ro.elements, "n_iter": ro.iterations}


def _c_09_1():
    con = _ex09()
    return {"m": con.m, "X0": con.shift, "D": con.discrepancies, "rms": con.rms, "ratio": con.rms[2] / con.rms[0]}


def _c_10_2():
    from numphot.homogenization import homogenize_strip
    from numphot.checks.tasks.ex10 import data

    strip, _ = data()          # the exercise's strip, built by its setup cell
    ok = homogenize_strip(strip, "omega-kappa", sigma_Y=0.004, sigma_Z=0.008)
    planes = homogenize_strip(strip, "planes", sigma_Z=0.008)
    return {"factor_ok": ok.rms_before[1] / ok.rms_after[1], "factor_planes": planes.rms_before[1] / planes.rms_after[1]}


def _ex11():
    from numphot.simulate import FIDUCIALS
    from numphot.systematic import hyperbolic_fiducial_transformation, random_film_deformation

    film = random_film_deformation(12, torsion_sd=2e-7)
    return hyperbolic_fiducial_transformation(film.inverse(FIDUCIALS, two_stage=False), FIDUCIALS)


def _c_11_1():
    T = _ex11()
    st = T.statistics(S=230.0)
    return {"a": T.a, "torsion_x": st["torsion_x"], "torsion_y": st["torsion_y"], "affine": st["affine_deformation"]}


def _c_12_4():
    from numphot.adjust import adjust
    from numphot.layouts import molnar, simulate_parallaxes

    _, xy = molnar("C", 90.0, 90.0)
    A, l, _ = simulate_parallaxes(xy, 90.0, 152.0, sigma=0.01, seed=4, blunder=(6, 0.08))
    return {"v_minus_pair": adjust(A, l).leave_out([5, 6])}


def _c_13_1():
    from numphot.experiments import layout_qvv

    names, Q = layout_qvv("C")
    names = list(names)
    j = names.index("2050")
    return {"kept": Q[j, j], "absorbed": 1 - Q[j, j], "kept_2040": Q[names.index("2040"), j]}


def _c_14_4():
    from numphot.experiments import layout_qvv
    from numphot.significance import baarda_delta0, minimal_detectable_blunder

    names, Q = layout_qvv("F1")
    mdb = minimal_detectable_blunder(Q, 0.01, alpha=0.001, beta=0.90)
    return {"delta0": baarda_delta0(0.001, 0.90)[1], "mdb": mdb,
            "weakest": [n for n, m in zip(names, mdb, strict=True) if m > mdb.max() - 0.001]}


def _ex16():
    from numphot.checks.tasks.ex16 import ROTATION, _data
    from numphot.realpair.load import image_coordinates

    pair, L, R, truth = _data()         # the matches and the ground truth the setup cell builds
    return L, R, truth, ROTATION, image_coordinates


def _c_16_3():
    from numphot.realpair.detect import detection_table, turn_right
    from numphot.realpair.load import CALIBRATION as K

    L, R, truth, rotation, image_coordinates = _ex16()
    turned = turn_right(image_coordinates(R, "right"), K.c, *rotation)
    row = detection_table(image_coordinates(L), turned, K.c, truth, (*rotation, 0.0, 0.0), names=("data snooping",))[0]
    return {name: row[name] for name in ("precision", "recall", "error_mrad")}


_CANDIDATES_02 = {"S1": ["11", "13", "31", "51", "53"], "S2": ["11", "12", "13", "31", "33"],
                  "S3": ["21", "23", "31", "41", "43"]}


def _c_02_4():
    from numphot.parallax import inseparable_elements

    ds = _hallert("C", "Dowdy")
    return {"usable": [k for k, names in _CANDIDATES_02.items() if not inseparable_elements(names, ds.b, ds.d, ds.h)]}


def _c_15_2():
    from numphot.pipeline import photo, planted_strip

    _, camera, measurements = planted_strip()
    return {"torsion_x": photo(measurements[2], camera, t=0.010).fiducials.torsion_x}


#: task -> (the call that answers it, a function giving the answers that call gives)
ONE_CALL = {
    "01.4": ("res.v, res.scaled_residuals, res.leave_one_out_residuals() (the setup hands res over)", _c_01_4),
    "03.2": ("parallax.weight_numbers(POINTS6, b, d, h)", _c_03_2),
    "04.3": ("appendix.smallest_parallax_change(...).max_change", _c_04_3),
    "05.3": ("corrections.standard_error_h(x, y, b, d, h, mu)", _c_05_3),
    "06.1": ("accumulation.accumulate(elements, b, h)[:, 4]", _c_06_1),
    "07.2": ("stereogram.x0(..., method='1.14' / '1.13')", _c_07_2),
    "08.2": ("relative_orientation(left, right, c, method='molnar').elements, .iterations", _c_08_2),
    "09.1": ("strip.connect_model(P_strip, P_model): .m, .shift, .discrepancies, .rms", _c_09_1),
    "10.2": ("homogenize_strip(strip, ...).rms_before / .rms_after", _c_10_2),
    "11.1": ("systematic.hyperbolic_fiducial_transformation(measured, FIDUCIALS): .a, .statistics(S=230)", _c_11_1),
    "12.4": ("adjust(A_C, l_C).leave_out([5, 6])", _c_12_4),
    "13.1": ("experiments.layout_qvv('C'), read at 2050 (the setup hands it over)", _c_13_1),
    "14.4": ("significance.baarda_delta0 and minimal_detectable_blunder", _c_14_4),
    "16.3": ("realpair.detect.detection_table(..., names=('data snooping',)): precision, recall, error_mrad", _c_16_3),
    # found when every task was classified; each is the one library task of its exercise
    "02.4": ("parallax.inseparable_elements(names, b, d, h) of each candidate", _c_02_4),
    "15.2": ("photo(measurements[2], camera, t=t).fiducials.torsion_x", _c_15_2),
}

#: exercises that still have more than one one-call task (see the module docstring)
NOT_YET: dict[str, str] = {}


# ----------------------------------------------------------------------------- the reworked tasks
def _r_01_1():
    adjust, A, z = _plane()
    res = adjust(A, z)
    return {"sigma0": res.sigma0, "std_x": res.sigma0 * np.sqrt(np.diag(res.Qxx))}


def _r_01_2():
    adjust, A, z = _plane()
    res = adjust(A, z)
    return {"r_i": res.redundancy_numbers, "r_sum": res.r}


def _r_01_3():
    adjust, A, z = _plane()
    return {"z_minus": adjust(A, z).leave_one_out_residuals()[2]}


def _r_01_5():
    adjust, A, z = _plane()
    res = adjust(A, z)
    mdb = res.minimal_detectable_blunder(0.01)
    names = [f"P{i:02d}" for i in range(1, len(z) + 1)]
    return {"least_checked": names[int(np.argmin(res.redundancy_numbers))], "mdb_ratio": mdb.max() / mdb.min()}


def _r_15_1():
    from numphot.tolerances import mu_xy, mu_z

    t2, c2, p2 = 0.015, 152.67, 90.0
    return {"H_max": mu_xy(t2, 2.9e6 / c2), "p_min": mu_z(t2, c2, p2)}


def _r_02_2():
    from numphot.parallax import POINTS6, relative_orientation

    ds = _hallert("C", "Dowdy")
    p = ds.parallaxes()
    p["13"] -= 0.010
    return {"ddkappa": relative_orientation(p, ds.b, ds.d, ds.h, use=POINTS6).dkappa}


def _r_02_6():
    from numphot.parallax import POINTS6, relative_orientation

    ds = _hallert("C", "Dowdy")
    q = relative_orientation(ds.parallaxes(), ds.b, ds.d, ds.h, use=POINTS6).adjustment.redundancy_numbers
    return {"r_corner": q[0], "r_31": q[2], "r_33": q[3]}


def _r_03_1():
    from numphot.parallax import POINTS9, relative_orientation

    ds = _hallert("C", "Mahoney")
    return {"vv_rows": relative_orientation(ds.parallaxes(), ds.b, ds.d, ds.h, use=POINTS9).vv}


def _r_03_3():
    from numphot.parallax import POINTS6, POINTS9, relative_orientation

    ds = _hallert("C", "Mahoney")
    p = ds.parallaxes()
    p["52"] += 0.010
    return {"ddbz9": relative_orientation(p, ds.b, ds.d, ds.h, use=POINTS9).dbz,
            "ddbz6": relative_orientation(p, ds.b, ds.d, ds.h, use=POINTS6).dbz}


def _r_04_1():
    from numphot.parallax import POINTS6, POINTS15, relative_orientation

    cc = _hallert("C", "Dowdy")
    p = cc.parallaxes()
    p["13"] += 0.003 / 2
    return {"ddphi": relative_orientation(p, cc.b, cc.d, cc.h, use=POINTS6).dphi,
            "mu15": relative_orientation(p, cc.b, cc.d, cc.h, use=POINTS15).mu}


def _r_05_1():
    from numphot import corrections as C

    ds, p, ro, hallert_xy = _ex05()
    (x13, y13), = hallert_xy(["13"], ds.b, ds.d)
    return {"y_zero": C.dh(x13, y13, ds.b, ds.h, ro.dkappa, ro.dphi, ro.domega, ro.dbz)}


def _r_05_2():
    from numphot import corrections as C

    ds, p, ro, hallert_xy = _ex05()
    (x11, y11), = hallert_xy(["11"], ds.b, ds.d)
    return {"dh11_abs": C.dh_absolute([x11], [y11], ds.b, ds.d, ds.h, p)[0]}


def _r_05_4():
    from numphot import corrections as C

    w = C.worked_figures(92.0, 92.0, 210.0, mu=0.008, f=210.0, H=4200.0)
    return {"b_needed": C.mean_square_h_printed(92.0, 92.0, 210.0, 1.0), "overlap": w["Mh_ground"]}


def _r_06_3():
    from numphot import accumulation as S

    return {"mu_max": 0.015 * np.sqrt(S.weight_numbers(10, 92.0, 92.0, 210.0)["dX"])}


def _r_07_1():
    from numphot import stereogram as st

    names, left, right, c, relative_orientation = _relor()
    ro = relative_orientation(left, right, c, names=names)
    xy0, _ = st.normal_stereogram(ro, left, right)
    return {"dyt": left[:, 1] - xy0[:, 1]}


def _r_08_1():
    from numphot import stereogram as st
    from numphot.adjust import adjust

    names, left, right, c, _ = _relor()
    A, l = st.observation_equations(left, right, c)
    return {"A1": A, "l1": l, "v1": adjust(A, l).v}


def _r_10_1():
    from numphot.homogenization import deformation_1_24, deformation_1_25

    args = (80.0, 152.0, 90.0, 2e-4, -1e-4, 0.0, 3e-4)
    return {"dk2_zero": deformation_1_25(*args), "dY_then": deformation_1_24(*args)}


def _r_13_3():
    from numphot.significance import f_test_sigma0

    ref = f_test_sigma0(0.0127, 0.01, 10)
    return {"sigma0_max": ref.critical, "r_min": 10}


def _r_14_1():
    from numphot.data import printed_table_2_6

    return {"n_below": int(printed_table_2_6()["E"]["n"])}   # the interval is for the printed n


def _r_11_2():
    xy = np.array([[60.0, -40.0]])
    return {"torsion_pt": np.asarray(_ex11().apply(xy))[0] - xy[0]}


def _r_11_3():
    from numphot.systematic import radial_distortion_correction

    return {"r_5um": float(np.hypot(*radial_distortion_correction([[70.0, -50.0]], c3=-4e-9)[0]))}


def _r_11_4():
    from numphot.distortion_effects import distortion_y_parallaxes
    from numphot.parallax import POINTS6, relative_orientation

    p = distortion_y_parallaxes(92.0, 92.0, 210.0, c3=-2e-9)
    return {"c3_needed": relative_orientation(p, 92.0, 92.0, 210.0, use=POINTS6).dphi}


def _r_12_1():
    from numphot.adjust import adjust
    from numphot.layouts import molnar, normal_case_design_matrix

    names, xy = molnar("E", 90.0, 90.0)
    P = np.array([2.0 if n == "1051" else 1.0 for n in names])
    res = adjust(normal_case_design_matrix(xy, 90.0, 152.0), np.zeros(len(names)), P)
    return {"p_half": res.redundancy_numbers[names.index("1051")]}


def _r_12_2():
    from numphot.adjust import adjust
    from numphot.layouts import molnar, normal_case_design_matrix

    names, xy = molnar("F2", 90.0, 90.0)
    res = adjust(normal_case_design_matrix(xy, 90.0, 152.0), np.zeros(len(names)))
    return {"sigma_max": float(res.minimal_detectable_blunder(0.01, k=3).max())}


def _r_16_1():
    from numphot.checks.tasks.ex16 import LEFT_CROP, RIGHT_CROP

    L, R, _, _, image_coordinates = _ex16()
    Lc, Rc = L - np.array(LEFT_CROP), R - np.array(RIGHT_CROP)   # the crops' pixels the setup hands over
    return {"left": image_coordinates(Lc), "right": image_coordinates(Rc, "right")}


def _r_16_2():
    counts = _ex16()[2].counts()       # at the library's 2 px
    return {"n_added": counts["mismatches"], "share_x_only": counts["x_only"] / counts["mismatches"]}


def _r_09_2():
    return {"m_Z": _ex09().m}


def _r_09_3():
    return {"rms_Y_mZ": float(_ex09().rms[1])}


def _r_03_4():
    from numphot.parallax import POINTS9, weight_numbers

    ds = _hallert("C", "Mahoney")
    return {"m9_twice": 0.008 * np.sqrt(np.diag(weight_numbers(POINTS9, ds.b, ds.d, ds.h)))}


def _r_04_2():
    from numphot.parallax import POINTS6, POINTS15, relative_orientation

    cb = _hallert("B", "Mahoney")
    ro = relative_orientation(cb.parallaxes(), cb.b, cb.d, cb.h, use=POINTS6)
    return {"v15": np.array([ro.residuals[k] for k in POINTS15])}


def _r_02_1():
    from numphot.parallax import POINTS6, design_matrix, relative_orientation

    ds = _hallert("C", "Dowdy")
    ro = relative_orientation(ds.parallaxes(), ds.b, ds.d, ds.h, use=POINTS6)
    square = ["41", "42", "51", "52"]          # Q has no name: its named neighbours, averaged
    return {"row_q": design_matrix(square, ds.b, ds.d, ds.h).mean(axis=0),
            "p_q": float(np.mean([ro.residuals[k] + ds.parallaxes()[k] for k in square]))}


def _r_02_3():
    from numphot.parallax import POINTS6, relative_orientation

    ds = _hallert("C", "Dowdy")
    ro = relative_orientation(ds.parallaxes(), ds.b, ds.d, ds.h, use=POINTS6)
    return {"dp33_range": np.array([-ro.mu, ro.mu])}


def _r_02_5():
    from numphot.parallax import inseparable_elements

    ds = _hallert("C", "Dowdy")
    names = inseparable_elements(_CANDIDATES_02["S2"], ds.b, ds.d, ds.h)[0]      # names only, no amounts
    return {"combo": np.ones(len(names) - 1)}


def _r_12_5():
    from numphot.experiments import layout_qvv

    names, Q = layout_qvv("C")
    i, j = list(names).index("1030"), list(names).index("2030")
    return {"rho_pair": Q[i, j] / np.sqrt(Q[i, i] * Q[j, j])}


def _r_08_4():
    names, left, right, c, relative_orientation = _relor()
    ro = relative_orientation(left, right, c, names=names, method="molnar")
    Q = np.asarray(ro.adjustment.Qvv, float)
    return {"q_diag": np.diag(Q), "ratio": Q[:, 0] / Q[0, 0], "rank_Qvv": ro.adjustment.r,
            "predict_rank": ro.adjustment.r}


def _r_11_5():
    from numphot.distortion_effects import distortion_y_parallaxes
    from numphot.parallax import POINTS6, relative_orientation

    ro = relative_orientation(distortion_y_parallaxes(92.0, 92.0, 210.0, c3=-2e-9), 92.0, 92.0, 210.0, use=POINTS6)
    return {"ratio": ro.dbz / ro.dphi}


def _r_13_2():
    from numphot.adjust import adjust
    from numphot.layouts import molnar, simulate_parallaxes

    _, xy = molnar("C", 90.0, 90.0)
    res = adjust(*simulate_parallaxes(xy, 90.0, 152.0, sigma=0.01, seed=12, blunder=(3, 0.06))[:2])
    return {"v_bar": res.scaled_residuals, "v_minus": res.leave_one_out_residuals()}


def _r_15_4():
    from numphot.pipeline import model, photo, planted_strip

    _, camera, ms = planted_strip(blunders={}, reading_blunders={}, fiducial_blunders={})
    m4 = model([photo(m, camera, t=0.010) for m in ms], camera, t=0.010).models[3]
    q = m4.orientation.adjustment.redundancy_numbers[list(m4.names).index("4020")]
    return {"q_4020": q, "dy_catch": 3 * 0.010 / np.sqrt(q)}


#: task -> (the call that answered it before the rework, a function giving what that call gives now)
REWORKED = {
    "01.1": ("adjust(A, data.z).sigma0, and times sqrt(diag(Qxx)) for std_x: ten equal readings, not P01 and P10 at "
             "the weight 4", _r_01_1),
    "01.2": ("adjust(A, z).redundancy_numbers, .r of the ten single readings", _r_01_2),
    "01.3": ("adjust(A, z).leave_one_out_residuals()[2], the left-out residual instead of the height", _r_01_3),
    "01.5": ("the argmin of adjust(A, z).redundancy_numbers and the largest over the smallest of its "
             ".minimal_detectable_blunder(sigma): the ten single readings, not the point read again", _r_01_5),
    "02.2": ("relative_orientation(p, b, d, h, use=POINTS6).dkappa", _r_02_2),
    "02.6": ("relative_orientation(p, ..., use=POINTS6).adjustment.redundancy_numbers", _r_02_6),
    "03.1": ("relative_orientation(p, b, d, h, use=POINTS9).vv", _r_03_1),
    "03.3": ("relative_orientation(p, ..., use=POINTS9 / POINTS6).dbz", _r_03_3),
    "04.1": ("relative_orientation(p, ..., use=POINTS6).dphi, use=POINTS15).mu", _r_04_1),
    "05.1": ("corrections.dh(x13, y13, ...)", _r_05_1),
    "05.2": ("corrections.dh_absolute(x, y, b, d, h, p)", _r_05_2),
    "05.4": ("corrections.mean_square_h_printed / worked_figures", _r_05_4),
    "06.3": ("accumulation.weight_numbers(10, b, d, h)['dX']", _r_06_3),
    "07.1": ("stereogram.normal_stereogram(ro, left, right)", _r_07_1),
    # the first step's increments x1 were the answer too, but Molnar's iteration from the start holds them
    # (relative_orientation(..., initial=start, method="molnar").history[0]); its residuals v1 it does not
    "08.1": ("stereogram.observation_equations(left, right, c) and adjust", _r_08_1),
    "09.2": ("strip.connect_model(P_strip, P_model).m", _r_09_2),
    "09.3": ("strip.connect_model(P_strip, P_model).rms", _r_09_3),
    "10.1": ("homogenization.deformation_1_25 / deformation_1_24 with the old kappa error", _r_10_1),
    "11.2": ("hyperbolic_fiducial_transformation(...).apply(xy) - xy, the whole correction", _r_11_2),
    "11.3": ("systematic.radial_distortion_correction([xy], c3=c3) of the old task's point", _r_11_3),
    "11.4": ("relative_orientation(p, b, d, h, use=POINTS6).dphi", _r_11_4),
    "12.1": ("adjust(A_E, l, P).redundancy_numbers (the weighted Qvv the task built by hand)", _r_12_1),
    "12.2": ("adjust(...).minimal_detectable_blunder(sigma, k=3)", _r_12_2),
    "13.3": ("significance.f_test_sigma0(0.0127, 0.01, 10): its critical value, and the r it was given", _r_13_3),
    "14.1": ("experiments.wilson_interval(k, n, 0.95) of the printed cell, with its n", _r_14_1),
    "15.1": ("tolerances.mu_xy(t, M), mu_z(t, c, p): the tolerances of the job instead of (2.18), (2.19) turned round",
             _r_15_1),
    "16.1": ("realpair.load.image_coordinates(Lc), image_coordinates(Rc, 'right') of the crops' pixels", _r_16_1),
    "16.2": ("truth.counts()['x_only'] / ['mismatches']: the library's 2 px instead of three robust sigmas", _r_16_2),
    "08.4": ("ro.adjustment.Qvv, its diagonal, .r and ro.v / ro.v[0]: the six single readings, not a read twice",
             _r_08_4),
    "11.5": ("relative_orientation(p, 92, 92, 210, use=POINTS6): .dbz / .dphi of the pair of Task 4", _r_11_5),
    "13.2": ("an adjustment of the setup's own simulation: .scaled_residuals, .leave_one_out_residuals()", _r_13_2),
    "15.4": ("res_0.models[3].orientation.adjustment.redundancy_numbers at 4020: all fifteen rows, 4010 kept",
             _r_15_4),
    "03.4": ("mu * sqrt(diag(parallax.weight_numbers(POINTS6 / POINTS9, b, d, h))): equal weights", _r_03_4),
    "04.2": ("relative_orientation(pb, ..., use=POINTS6).residuals: equal weights, not 51 at the weight 1/4",
             _r_04_2),
    "02.1": ("parallax.design_matrix of Q's named neighbours 41, 42, 51, 52 and the solution there, averaged",
             _r_02_1),
    "02.3": ("relative_orientation(p, ..., use=POINTS6).mu: the library gives mu, not the reading that keeps it "
             "within 0.010 mm", _r_02_3),
    "02.5": ("parallax.inseparable_elements(S2, b, d, h)[0]: the names of the elements, not their amounts", _r_02_5),
    "12.5": ("experiments.layout_qvv('C') (or 'D'): rho = q_ij / sqrt(q_ii q_jj) of 1030, 2030 in a printed layout",
             _r_12_5),
}

#: task -> what the student must do that no single call does (every task not in ONE_CALL or REWORKED)
NOT_ONE_CALL = {
    "03.5": "two propagations (seven and six points) compared element by element",
    "03.6": "design parallaxes whose two readings of (8) differ by a factor stated in advance",
    "04.4": "k2_max from mu15 in proportion to k2 (the r^3 part leaves none); the .mu of each run no longer asked",
    "05.5": "a variance share from the squared entries of two error matrices",
    "06.2": "sum (32) from the nine-point Qxx, which the accumulation functions do not take",
    "06.4": "a search over the number of models",
    "06.6": "two propagations (with and without correlation) compared for every strip length",
    "07.3": "x''_0 again with y' of point a moved (x0_gain keeps y''_0 of the unmoved data); (1.14) gives zero",
    "08.3": "the gap m (y' - y''_0) that model_coordinates does not return, and px0 = x' - x''_0; X_model not asked",
    "10.3": "a search for the sigma_prior that matches omega-kappa's condition; the four .condition not asked",
    "12.3": "a search over six candidate eighth points",
    "13.4": "a loop over the columns of Qvv, ties within 0.1 % counted as wrong",
    "14.2": "the normal approximation of the interval solved for n",
    "14.3": "a loop over the columns of Qvv for the points blamed; the plateau (asymptotic_mistake_rates) not asked",
    "14.5": "a search for the size from which the Wilson bound stays below 5 %",
    "15.3": "a blunder planted and the strip processed a second time",
}


def _exercises():
    return sorted({t.split(".")[0] for t in task_ids()})


@pytest.mark.parametrize("task", sorted(ONE_CALL))
def test_the_call_named_for_a_one_call_task_answers_it(task):
    call, answers = ONE_CALL[task]
    got = answers()
    # the answers the call gives; the task's others (a prediction, a name it spells out) are left out of its row
    assert got and set(got) <= set(_expected_values(task)), f"{task}: the table names other answers than the task's"
    wrong = [(name, msg) for name, msg in verdicts(task, got) if msg and name in got]
    assert not wrong, f"{task} is no longer answered by {call}: {wrong}; remove its row from ONE_CALL"


@pytest.mark.parametrize("exercise", _exercises())
def test_an_exercise_keeps_at_most_one_one_call_task(exercise, request):
    if exercise in NOT_YET:
        request.applymarker(pytest.mark.xfail(strict=True, reason=NOT_YET[exercise]))
    tasks = sorted(t for t in ONE_CALL if t.startswith(exercise + "."))
    assert len(tasks) <= 1, f"exercise {exercise} has {len(tasks)} one-call tasks: {', '.join(tasks)}"


@pytest.mark.parametrize("task", sorted(REWORKED))
def test_the_old_shortcut_of_a_reworked_task_gets_no_mark(task):
    call, answers = REWORKED[task]
    got = answers()
    # an answer the old call has nothing for (a list of names, say) is left out of its row
    assert got and set(got) <= set(_expected_values(task)), f"{task}: the table names other answers than the task's"
    marked = [name for name, msg in verdicts(task, got) if not msg]
    assert not marked, f"{task}: {call} still earns the mark of {', '.join(marked)}"


def test_the_tables_do_not_overlap():
    assert not set(ONE_CALL) & set(REWORKED)
    assert set(NOT_YET) <= set(_exercises())


TABLES = {"ONE_CALL": ONE_CALL, "REWORKED": REWORKED, "NOT_ONE_CALL": NOT_ONE_CALL}


@pytest.mark.parametrize("task", task_ids())
def test_every_task_is_classified_once(task):
    found = [name for name, table in TABLES.items() if task in table]
    assert found, f"task {task} is in none of ONE_CALL, REWORKED, NOT_ONE_CALL: run its obvious call and list it"
    assert len(found) == 1, f"task {task} is in {' and '.join(found)}; it belongs in one of them"


def test_the_tables_name_only_tasks_that_exist():
    unknown = sorted(set().union(*TABLES.values()) - set(task_ids()))
    assert not unknown, f"no such task: {', '.join(unknown)}"
    assert all(isinstance(why, str) and why.strip() for why in NOT_ONE_CALL.values())
