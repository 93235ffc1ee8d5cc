"""The classroom app (app/classroom.ipynb served by Voilà, ``make app``) in headless Chromium.

test_classroom_app
    Voilà runs the notebook and shows only the widgets.  In the Q_vv explorer
    the point 1011 is picked in the dropdown and moved with the *+y* button;
    the readout must equal :func:`numphot.layouts.qvv_summary` of layout E with
    1011 moved by the step shown.  In the blunder widget the distorted point is
    changed to 1011 in its dropdown; the table must equal
    :func:`numphot.blunder_tables.blunder_table` for that point (every number as
    printed, the ``xxx`` mark on 1011) and the indicated points must follow.
    No code cell may be visible (Voilà strips the inputs), no cell may
    have failed, and the page may fetch nothing from outside the server
    but the Font Awesome CSS Voilà asks a CDN for (the app must work in a
    classroom without internet).
"""
from __future__ import annotations

import json
import time

from helpers import (E2EError, diff_readouts, expected_qvv_readout, parse_qvv_readout, seconds,
                     wait_canvas_redrawn, wait_until)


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


# The only outside requests Voilà 0.5 makes: Font Awesome CSS from a CDN.  The icons come from the
# ipywidgets bundle anyway, so the app works offline (checked here: nothing else may be fetched).
KNOWN_OUTSIDE = ("https://cdn.jsdelivr.net/npm/@fortawesome/fontawesome-free@",)


def test_classroom_app(voila_server, page, artifacts, record_property):
    from numphot.layouts import molnar

    outside = []
    page.on("request", lambda r: outside.append(r.url) if not r.url.startswith(
        ("http://127.0.0.1", "data:", "blob:")) else None)
    t0 = time.monotonic()
    page.goto(voila_server.url("/"), wait_until="domcontentloaded", timeout=seconds(60) * 1000)
    qvv = page.locator(".jp-OutputArea-output").filter(has=page.locator(".jupyter-matplotlib")).filter(
        has_text="trace(Qvv)")
    blu = page.locator(".jp-OutputArea-output").filter(has_text="distorted by")
    wait_until("Voilà to render both widgets", lambda: qvv.count() == 1 and blu.count() == 1, seconds(90),
               describe=lambda: page.locator("body").inner_text()[:1500])
    t_render = time.monotonic() - t0
    body = page.locator("body").inner_text()
    assert "QvvExplorer.from_layout" not in body, "Voilà shows code cells; it must show only outputs"
    assert "Traceback" not in body, f"a cell of the app failed:\n{body[:3000]}"
    page.screenshot(path=str(artifacts / "voila-1-start.png"), full_page=True)

    # ---- Q_vv explorer: pick 1011, press +y
    readout = qvv.locator(".widget-html").filter(has_text="trace(Qvv)").first
    names, xy = molnar("E")
    shown = lambda: parse_qvv_readout(readout.inner_text())  # noqa: E731
    d0 = diff_readouts(shown(), expected_qvv_readout(names, xy))
    if d0:
        raise E2EError(f"the app's starting readout is not qvv_summary of layout E: {d0}")
    canvas = qvv.locator(".jupyter-matplotlib-canvas-div canvas").last
    wait_until("the ipympl canvas to get its size", lambda: (canvas.bounding_box() or {}).get("width", 0) > 100,
               seconds(20))
    png_start = canvas.screenshot()
    t1 = time.monotonic()
    qvv.locator("select").first.select_option("1011")
    step = float(qvv.locator(".widget-text", has_text="step (mm)").locator("input").input_value())
    qvv.locator("button[title='move the point +y']").click()
    xy2 = xy.copy()
    xy2[list(names).index("1011"), 1] += step
    exp = expected_qvv_readout(names, xy2)
    wait_until("the Q_vv readout to show qvv_summary after moving 1011 by +y",
               lambda: diff_readouts(shown(), exp) == "", seconds(15),
               describe=lambda: diff_readouts(shown(), exp) + "\n" + readout.inner_text())
    wait_canvas_redrawn(canvas, png_start, "+y on 1011")
    t_qvv = time.monotonic() - t1
    qvv.screenshot(path=str(artifacts / "voila-2-qvv-after.png"))

    # ---- blunder widget: distort 1011 instead of 2010
    before = _blunder_rows(blu)
    exp_before, _ = _expected_blunder_rows("E", "2010", 0.05, 0.01, 1)
    if [r[:6] for r in before] != exp_before:
        raise E2EError(f"the blunder table at the start is not blunder_table('E', '2010', ...):\nshown {before}\n"
                       f"library {exp_before}")
    t2 = time.monotonic()
    blu.locator(".widget-dropdown", has_text="point").locator("select").select_option("1011")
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
    unexpected = [u for u in outside if not u.startswith(KNOWN_OUTSIDE)]
    assert not unexpected, f"the classroom app fetched from outside the server (offline it would break): {unexpected}"
    timings = {"load+render": round(t_render, 2), "qvv_click": round(t_qvv, 2), "blunder_select": round(t_blunder, 2)}
    record_property("timings", json.dumps(timings))
    print("timings (s):", timings)
