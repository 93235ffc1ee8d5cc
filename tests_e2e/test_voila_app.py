"""The classroom app (app/classroom.ipynb served by Voilà, ``make app``) in headless Chromium.

test_classroom_app
    Voilà runs the notebook and shows only the widgets (the seconds to the first
    widget are measured for the benchmark, not asserted), and the page may make
    no request off 127.0.0.1 at all (the classroom template drops the Font
    Awesome CDN stylesheets of Voilà's lab template).  In the Q_vv explorer the
    point 1030 is dragged with the mouse (the drag is measured like the one in
    Lab), then dragged again while two CPU-burning processes run beside the
    browser, and the point 1011 is picked in the dropdown and moved with the *-y*
    button; after each step the readout must equal
    :func:`numphot.layouts.qvv_summary` of the layout, and after each drag the
    point must be drawn where the mouse let go.  In the blunder widget the
    distorted point is changed to 1011; the table must equal
    :func:`numphot.blunders.blunder_table` for that point (every number as
    printed, the ``xxx`` mark on 1011) and the indicated points must follow.
    *Send layout to the blunder widget* must hand the explorer's layout over, and the
    *projector* toggle must enlarge figures and fonts without changing a number.
    No code cell may be visible, no cell may have failed.
"""
from __future__ import annotations

import json
import time

import numpy as np

from conftest import record_bench
from helpers import (FIRST_WIDGET_JS, E2EError, check_keeps_pace, check_last_position_shown, check_preview,
                     diff_readouts, drag_figures, drag_over_in_kernel, expected_qvv_readout, explorer_kernel_state, find,
                     first_widget_s, install_meters, mouse_path, parse_qvv_table, plot_area, read_meters,
                     screen_mapping, seconds, wait_readout, wait_until)


def _drag(page, probe, fig, readout, names, i, target, what):
    """Drag point ``i`` to ``target`` (mm) with the mouse and check what holds on any machine: the kernel
    holds the point where the mouse let go, the page draws it there (no move lost), and the readout
    shows qvv_summary of that layout. Returns (the layout, the drag's figures)."""
    shown = lambda: parse_qvv_table(readout.inner_text())  # noqa: E731
    xy0 = np.array(probe.value("qvv.xy.tolist()"))
    to_client, mm_per_px = screen_mapping(fig, xy0)
    install_meters(page, ".numphot-qvv-heatmap")
    t_down = mouse_path(page, to_client(xy0[i]), to_client(target), seconds_=3.0)

    def landed():
        # the kernel has taken the mouse-up: the layout it holds is the one the mouse let go at (a position
        # within 2 px of the target may still be the one a move before the last, about 1 mm away)
        if not drag_over_in_kernel(probe, "qvv"):
            return None
        xyk = np.array(probe.value("qvv.xy.tolist()"))
        return (xyk,) if np.all(np.abs(xyk[i] - target) <= 2 * mm_per_px + 1e-9) else None

    (xy1,) = wait_until(f"{what}: the point to arrive under the mouse", landed, seconds(15),
                        describe=lambda: f"the kernel holds {probe.value('qvv.xy.tolist()')[i]}, the mouse went "
                        f"to {list(target)}\n{explorer_kernel_state(probe, 'qvv')}")
    check_last_position_shown(fig, i, to_client(target), what)
    exp = expected_qvv_readout(names, xy1)
    wait_readout(f"{what}: the readout to show qvv_summary of the new layout", shown, exp, probe, "qvv", names, xy1,
                 describe=lambda: diff_readouts(shown(), exp) + "\n" + readout.inner_text() + "\n"
                 + explorer_kernel_state(probe, "qvv"))
    page.wait_for_timeout(800)
    figures = drag_figures(read_meters(page), t_down)
    figures["previews"] = check_preview(page, xy1, list(names))
    return xy1, figures


def _blunder_rows(out):
    """The blunder table as shown: list of lists of cell texts."""
    return out.locator("table").first.evaluate(
        "t => Array.from(t.querySelectorAll('tr')).slice(1).map("
        "r => Array.from(r.querySelectorAll('td')).map(c => c.innerText.trim()))")


def _expected_blunder_rows(layout, point, blunder, sigma, seed):
    from numphot.blunder_tables import blunder_table

    res = blunder_table(layout, point, blunder, sigma=sigma, seed=seed, unit="mm")
    return [["xxx" if r["distorted"] else "", r["N"], f"{r['v']:.3f}", f"{r['sqrt_q']:.3f}", f"{r['v_bar']:.3f}",
             f"{r['v_minus']:.3f}"] for r in res.rows], res


def _voila_probe(server):
    """A second client of the kernel that runs the app (its connection file is in Voilà's folder)."""
    from helpers import KernelProbe

    return KernelProbe(server.app_kernel)


def test_classroom_app(voila_server, page, artifacts, record_property, cpu_burners):
    from numphot.layouts import molnar

    outside = []
    page.on("request", lambda r: outside.append(r.url) if not r.url.startswith(
        ("http://127.0.0.1", "data:", "blob:")) else None)
    page.add_init_script(FIRST_WIDGET_JS)
    t0 = time.monotonic()
    page.goto(voila_server.url("/"), wait_until="domcontentloaded", timeout=seconds(60) * 1000)
    qvv = page.locator(".numphot-qvv-explorer")
    blu = page.locator(".numphot-blunder-widget")
    wait_until("Voilà to show the first widget", lambda: first_widget_s(page) is not None,
               seconds(90), describe=lambda: page.locator("body").inner_text()[:1500])
    t_first = first_widget_s(page)          # measured in the page, from the navigation's start
    wait_until("Voilà to render both widgets", lambda: blu.count() == 1 and blu.locator("table").count() == 1,
               seconds(60), describe=lambda: page.locator("body").inner_text()[:1500])
    t_render = time.monotonic() - t0
    body = page.locator("body").inner_text()
    assert "QvvExplorer.from_layout" not in body, "Voilà shows code cells; it must show only outputs"
    assert "Traceback" not in body, f"a cell of the app failed:\n{body[:3000]}"
    page.screenshot(path=str(artifacts / "voila-1-start.png"), full_page=True)

    # ---- Q_vv explorer: the starting readout, then a drag with the mouse
    readout = find(qvv.locator(".numphot-readout"), "the explorer's readout").first
    fig = find(qvv.locator(".numphot-points"), "the explorer's points figure").first
    shown = lambda: parse_qvv_table(readout.inner_text())  # noqa: E731
    names, xy = molnar("E")
    d0 = diff_readouts(shown(), expected_qvv_readout(names, xy))
    if d0:
        raise E2EError(f"the app's starting readout is not qvv_summary of layout E: {d0}")
    probe = _voila_probe(voila_server)
    try:
        fig.scroll_into_view_if_needed()
        i = list(names).index("1030")
        xy1, figures = _drag(page, probe, fig, readout, names, i, (20.0, -30.0), "drag 1030")
        record_bench("explorer_voila", {k: figures[k] for k in ("drag_moves_per_s", "drag_updates_per_s",
                                                                "release_to_figure_ms")})
        record_bench("explorer_voila", {"first_widget_s": t_first})
        print("voila drag:", figures)
        problem = check_keeps_pace(figures)
        assert not problem, f"drag 1030: {problem}"

        # ---- the same point again while two CPU-burning processes run beside the browser: a busy
        # machine may make the page slow, but the readout must end on the library's numbers
        with cpu_burners():
            xy1, loaded = _drag(page, probe, fig, readout, names, i, (30.0, 35.0), "drag 1030 under load")
        print("voila drag under load:", loaded)

        # ---- pick 1011, press -y (1011 lies on the upper edge of the model area: +y would leave it)
        t1 = time.monotonic()
        qvv.locator("select").nth(1).select_option("1011")
        step = float(qvv.locator(".widget-text", has_text="step (mm)").locator("input").input_value())
        qvv.locator("button[title='move the point -y']").click()
        xy2 = xy1.copy()
        xy2[list(names).index("1011"), 1] -= step
        exp = expected_qvv_readout(names, xy2)
        wait_readout("the Q_vv readout to show qvv_summary after moving 1011 by -y", shown, exp, probe, "qvv",
                     names, xy2, describe=lambda: diff_readouts(shown(), exp) + "\n" + readout.inner_text())
        t_qvv = time.monotonic() - t1
        qvv.screenshot(path=str(artifacts / "voila-2-qvv-after.png"))

        # ---- blunder widget: distort 1011 instead of 2010
        before = _blunder_rows(blu)
        exp_before, _ = _expected_blunder_rows("E", "2010", 0.05, 0.01, 1)
        if [r[:6] for r in before] != exp_before:
            raise E2EError(f"the blunder table at the start is not blunder_table('E', '2010', ...):\n"
                           f"shown {before}\nlibrary {exp_before}")
        t2 = time.monotonic()
        blu.locator(".widget-dropdown", has_text="point").first.locator("select").select_option("1011")
        exp_rows, res = _expected_blunder_rows("E", "1011", 0.05, 0.01, 1)
        wait_until("the blunder table to show blunder_table('E', '1011', 0.05 mm, seed 1)",
                   lambda: [r[:6] for r in _blunder_rows(blu)] == exp_rows, seconds(15),
                   describe=lambda: f"shown {_blunder_rows(blu)}\nlibrary {exp_rows}")
        t_blunder = time.monotonic() - t2
        rows = _blunder_rows(blu)
        bold = blu.locator("table b").all_inner_texts()
        marked = {r[1] for r in rows if r[6].startswith("<-- max abs")}
        assert marked == set(res.indicated.values()), (marked, res.indicated)
        assert len(bold) == 3, bold              # one bold number per indicator
        blu.screenshot(path=str(artifacts / "voila-3-blunder-after.png"))

        # ---- the explorer's layout goes to the blunder widget
        find(page.locator("button", has_text="send layout to the blunder widget"), "the send button").first.click()
        wait_until("the blunder widget to take the explorer's layout",
                   lambda: probe.value("blunder.layout.value") == "explorer", seconds(15))
        got = np.array(probe.value("blunder._custom[1].tolist()"))
        assert np.allclose(got, xy2), "the blunder widget got another layout than the explorer shows"

        # ---- projector size: larger figures and fonts, the same numbers
        w0, pa0 = fig.bounding_box()["width"], plot_area(fig)["width"]
        find(qvv.locator("button", has_text="projector"), "the projector toggle").first.click()
        wait_until("the projector size to enlarge the figure", lambda: fig.bounding_box()["width"] > 1.4 * w0,
                   seconds(15), describe=lambda: f"width {fig.bounding_box()['width']} (was {w0})")
        wait_until("the projector size to enlarge the readout's font",
                   lambda: qvv.evaluate("e => getComputedStyle(e.querySelector('.numphot-readout')).fontSize")
                   == "18px", seconds(15))
        wait_until("the projector size to draw the points figure larger",
                   lambda: plot_area(fig)["width"] > 1.4 * pa0, seconds(15),
                   describe=lambda: f"plot area {plot_area(fig)['width']:.0f} px wide (was {pa0:.0f})")
        assert diff_readouts(shown(), exp) == "", "the projector size changed the numbers"
        page.screenshot(path=str(artifacts / "voila-4-projector.png"), full_page=True)
    finally:
        probe.close()
    assert not outside, f"the classroom app fetched from outside the server (offline it would break): {outside}"
    timings = {"first_widget": round(t_first, 2), "load+render": round(t_render, 2), "qvv_click": round(t_qvv, 2),
               "blunder_select": round(t_blunder, 2)}
    record_property("timings", json.dumps(timings))
    print("timings (s):", timings)
