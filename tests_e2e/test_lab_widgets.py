"""The course widgets in a real JupyterLab, driven by mouse and keyboard in headless Chromium.

test_qvv_explorer_in_lab
    Chapter 12, run with *Run > Run All Cells*.  One orientation point of the
    Q_vv explorer is dragged with the mouse on the ipympl canvas, then the
    *move +y* button and the *remove* button are pressed.  After every step the
    readout the browser shows (n, r, trace(Qvv), q_ii and sqrt(q_ii) of every
    point) must equal what :func:`numphot.layouts.qvv_summary` computes in the
    test process for the new layout, to the printed digit.  The layout after
    the drag is read from the kernel (the pixel the mouse went to is converted
    with the kernel's axes transform, and the point must have landed within
    two pixels of it); after the button presses it is predicted by the test
    alone (+ step in y, point deleted).

test_parallax_sliders_in_lab
    Chapter 02: the ``dphi`` slider handle of the parallax widget gets the
    keyboard focus and five ArrowRight presses; the 15 y-parallaxes the table
    shows must equal ``design_matrix(POINTS15, b, d, h) @ values`` computed in
    the test from the five slider readouts shown in the browser (to the
    printed 0.001 mm), and the kernel must hold the same slider values.

test_negative_control
    The Q_vv test run against two deliberately broken copies of chapter 12
    (written to a git-ignored work dir and deleted afterwards): a callback that
    raises, and a callback one step behind (it redraws the layout before the
    last change).  The scenario must fail in both, with a message naming the
    step and the difference.
"""
from __future__ import annotations

import hashlib
import json
import re
import time

import numpy as np
import pytest

from conftest import REPO, record_bench, watch_console
from helpers import (E2EError, E2ETimeout, check_keeps_pace, check_last_position_shown, check_preview, diff_readouts,
                     drag_figures, drag_over_in_kernel, expected_qvv_readout, explorer_kernel_state, find,
                     install_meters, kernel_probe, lab_command, lab_state, mouse_path, open_notebook,
                     parse_parallax_readout, parse_qvv_table, plot_area, read_meters, run_all_cells, screen_mapping,
                     seconds, wait_readout, wait_until)

CH12 = "notebooks/12-geometric-weights.ipynb"
CH02 = "notebooks/02-y-parallax-and-relative-orientation.ipynb"


def _digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def page(page, lab_server):
    """The browser tab; after it is closed the kernels this test started are shut down."""
    page.after_close.append(lab_server.shutdown_sessions)
    return page


@pytest.fixture
def untouched():
    """Fail if a test changed a notebook of the repo (the browser must never save)."""
    paths = [REPO / CH12, REPO / CH02]
    before = {p: _digest(p) for p in paths}
    yield
    changed = [str(p.relative_to(REPO)) for p in paths if _digest(p) != before[p]]
    assert not changed, f"the browser test changed {changed} (JupyterLab must not save notebooks)"


# ------------------------------------------------------------------------------------------ Q_vv explorer
def _shot(page, artifacts, tag, step):
    page.screenshot(path=str(artifacts / f"{tag}-{step}.png"))


def _heat_cells(heat):
    """The numbers written in the heat-map cells (d3's minus sign and '-0.00' normalized)."""
    texts = heat.evaluate("f => Array.from(f.querySelectorAll('text')).map(t => t.textContent || '')")
    vals = [t.strip().replace("\u2212", "-") for t in texts]
    return sorted(("0.00" if v == "-0.00" else v) for v in vals if re.fullmatch(r"-?\d\.\d\d", v))


def _expected_cells(names, xy, b=90.0, c=152.0):
    from numphot.layouts import qvv_summary

    Q = qvv_summary(xy, b, c, names=names).Qvv
    return sorted(("0.00" if f"{v:.2f}" == "-0.00" else f"{v:.2f}") for v in Q.ravel())


def explorer_parts(page, root=None):
    """Locators of the explorer on the page: output, points figure, heat map, readout."""
    root = root or page
    out = root.locator(".numphot-qvv-explorer").first
    wait_until("the Q_vv explorer (bqplot figures + readout) to render",
               lambda: out.count() == 1 and out.locator(".numphot-readout").count() == 1
               and out.locator("rect.plotarea_background").count() >= 2, seconds(40),
               describe=lambda: f"{root.locator('.numphot-qvv-explorer').count()} explorers")
    return (out, find(out.locator(".numphot-points"), "the explorer's points figure").first,
            find(out.locator(".numphot-qvv-heatmap"), "the explorer's Q_vv heat map").first,
            find(out.locator(".numphot-readout"), "the explorer's readout table").first)


def measured_drag(page, probe, out, fig, heat, readout, point, target, *, step_name, seconds_=3.0):
    """Drag ``point`` to ``target`` (mm) with the mouse; wait for the final numbers; return (xy, figures)."""
    names = probe.value("list(explorer.names)")
    xy0 = np.array(probe.value("explorer.xy.tolist()"))
    i = names.index(point)
    to_client, mm_per_px = screen_mapping(fig, xy0)
    install_meters(page, ".numphot-qvv-heatmap")
    src, dst = to_client(xy0[i]), to_client(target)
    before = readout.inner_text()
    t_down = mouse_path(page, src, dst, seconds_=seconds_)
    tol = 2 * mm_per_px + 1e-9

    def landed():
        # the kernel has taken the mouse-up: the layout it holds is the one the mouse let go at
        if not drag_over_in_kernel(probe, "explorer"):
            return None
        xy = np.array(probe.value("explorer.xy.tolist()"))
        ok = (np.all(np.abs(xy[i] - np.asarray(target)) <= tol)
              and np.array_equal(np.delete(xy, i, 0), np.delete(xy0, i, 0)))
        return (xy,) if ok else None

    def where():
        xy = np.array(probe.value("explorer.xy.tolist()"))
        return (f"the point is at {xy[i].round(3).tolist()} mm, the mouse went to {list(target)} mm "
                f"(1 px = {mm_per_px:.3f} mm); readout changed: {readout.inner_text() != before}\n"
                + explorer_kernel_state(probe, "explorer"))

    (xy1,) = wait_until(f"step '{step_name}': the point to arrive under the mouse", landed, seconds(15),
                        describe=where)
    check_last_position_shown(fig, i, dst, f"step '{step_name}'")
    exp = expected_qvv_readout(names, xy1)
    shown = lambda: parse_qvv_table(readout.inner_text())  # noqa: E731
    wait_readout(f"step '{step_name}': the readout to show qvv_summary of the new layout", shown, exp, probe,
                 "explorer", names, xy1,
                 describe=lambda: diff_readouts(shown(), exp) + "\n--- widget text ---\n" + out.inner_text()[:1500])
    cells = _expected_cells(names, xy1)
    wait_until(f"step '{step_name}': the heat map to show Q_vv of the new layout", lambda: _heat_cells(heat) == cells,
               seconds(15), describe=lambda: f"shown {_heat_cells(heat)[:12]}..., library {cells[:12]}...")
    page.wait_for_timeout(800)            # a backlog would go on changing the figure now
    figures = drag_figures(read_meters(page), t_down)
    figures["previews"] = check_preview(page, xy1, names)    # the browser's Q_vv agrees with the library
    return xy1, figures


def qvv_scenario(page, server, relpath, artifacts, tag, point="1030", target=(25.0, 40.0)):
    """Drag ``point`` to ``target`` (mm), press +y, press remove; check the readout after each step.

    Returns a dict of timings and the drag figures.  Raises E2EError naming the failed step.
    """
    timings = {}
    t0 = time.monotonic()
    open_notebook(page, server, relpath)
    timings["open"] = time.monotonic() - t0
    timings["run_all"] = run_all_cells(page, relpath)
    kid = lab_state(page)["kernel_id"]
    out, fig, heat, readout = explorer_parts(page)
    fig.scroll_into_view_if_needed()
    shown = lambda: parse_qvv_table(readout.inner_text())  # noqa: E731

    probe = kernel_probe(server, kid)

    def expect(step, names, xy):
        exp = expected_qvv_readout(names, xy)
        wait_readout(f"step '{step}': the readout to show qvv_summary of the new layout", shown, exp, probe,
                     "explorer", names, xy,
                     describe=lambda: diff_readouts(shown(), exp) + "\n--- widget text ---\n" + out.inner_text()[:1500])
        return exp

    try:
        names = probe.value("list(explorer.names)")
        xy0 = np.array(probe.value("explorer.xy.tolist()"))
        if point not in names:
            raise E2EError(f"the explorer of {relpath} has no point {point!r}: {names}")
        i = names.index(point)
        d0 = diff_readouts(shown(), expected_qvv_readout(names, xy0))
        if d0:
            raise E2EError(f"after Run All the readout does not match the layout in the kernel: {d0}")
        _shot(page, artifacts, tag, "1-start")

        # ---- step 1: drag the point with the mouse
        t1 = time.monotonic()
        xy1, figures = measured_drag(page, probe, out, fig, heat, readout, point, target, step_name=f"drag {point}")
        timings["drag"] = time.monotonic() - t1
        sel = find(out.locator("select"), "the explorer's dropdowns").nth(1).input_value()
        if sel != point:
            raise E2EError(f"step 'drag {point}': the dropdown shows {sel!r}, the dragged point is {point!r}")
        _shot(page, artifacts, tag, "2-dragged")

        # ---- step 2: the +y button moves the selected point by the step shown
        step_mm = float(find(out.locator(".widget-text", has_text="step (mm)").locator("input"),
                             "the explorer's 'step (mm)' field").first.input_value())
        xy2 = xy1.copy()
        xy2[i, 1] += step_mm
        t2 = time.monotonic()
        find(out.locator("button[title='move the point +y']"), "the explorer's +y button").first.click()
        expect(f"+y button ({step_mm} mm)", names, xy2)
        timings["nudge"] = time.monotonic() - t2
        _shot(page, artifacts, tag, "3-nudged")

        # ---- step 3: remove the selected point
        names3 = [n for n in names if n != point]
        xy3 = np.delete(xy2, i, axis=0)
        t3 = time.monotonic()
        find(out.locator("button", has_text="remove"), "the explorer's remove button").first.click()
        exp3 = expect(f"remove {point}", names3, xy3)
        timings["remove"] = time.monotonic() - t3
        _shot(page, artifacts, tag, "4-removed")
        xy_k = np.array(probe.value("explorer.xy.tolist()"))
        if probe.value("list(explorer.names)") != names3 or not np.array_equal(xy_k, xy3):
            raise E2EError("after +y and remove the kernel holds another layout than the buttons should give")
        timings["n_before"], timings["r_after"] = len(names), exp3["r"]
    finally:
        probe.close()
    return timings, figures


def test_qvv_explorer_in_lab(lab_server, page, artifacts, untouched, record_property):
    t, figures = qvv_scenario(page, lab_server, CH12, artifacts, "lab-qvv")
    n, r = t.pop("n_before"), t.pop("r_after")
    assert r == n - 1 - 5, (n, r)          # one point removed, 5 unknowns
    record_bench("explorer_lab", {k: figures[k] for k in BENCH_KEYS})
    record_property("timings", json.dumps({k: round(v, 2) for k, v in t.items()}))
    print("timings (s):", {k: round(v, 2) for k, v in t.items()}, "drag:", figures)
    problem = check_keeps_pace(figures)
    assert not problem, f"drag 1030: {problem}"


BENCH_KEYS = ("drag_moves_per_s", "drag_updates_per_s", "release_to_figure_ms")


def explorer_names(server, kid):
    probe = kernel_probe(server, kid)
    try:
        return probe.value("list(explorer.names)")
    finally:
        probe.close()


def test_no_stuck_drag_in_lab(lab_server, chapter12, artifacts, untouched):
    """A release outside the figure, or a double click on a point, leaves no drag active: moving the
    bare mouse over the figure afterwards moves no point, in the browser or in the kernel.

    Run on a 1366 x 768 screen with the file browser open: the explorer must fit without sideways
    scrolling and show every row of its readout table."""
    tab = chapter12((1366, 768))
    page, kid = tab.page, tab.kernel_id
    out, fig, heat, readout = explorer_parts(page)
    fig.scroll_into_view_if_needed()
    fits = out.evaluate("""e => { const area = e.closest('.jp-OutputArea-output') || e.parentElement;
        const fb = document.querySelector('.jp-FileBrowser');
        return {scroll: area.scrollWidth, client: area.clientWidth, right: e.getBoundingClientRect().right,
                width: window.innerWidth, browser: !!(fb && fb.offsetWidth > 0)}; }""")
    assert fits["browser"], "the file browser is not open"
    assert fits["scroll"] <= fits["client"] + 1 and fits["right"] <= fits["width"], f"sideways scrolling: {fits}"
    rows = readout.locator("tbody tr")
    n_rows = rows.count()
    assert n_rows == len(lab_state(page) and explorer_names(lab_server, kid)), n_rows
    clipped = readout.evaluate("e => { let p = e; while (p) { if (p.scrollHeight > p.clientHeight + 1 && "
                               "getComputedStyle(p).overflowY !== 'visible' && p.closest('.numphot-qvv-explorer')) "
                               "return true; p = p.parentElement; } return false; }")
    assert not clipped, "the readout table is cut off inside the widget (rows hidden behind a scroll box)"
    _shot(page, artifacts, "lab-stuck", "0-1366x768")
    probe = kernel_probe(lab_server, kid)
    try:
        names = probe.value("list(explorer.names)")

        def hover_across():
            box = plot_area(fig)
            for k in range(12):
                page.mouse.move(box["x"] + box["width"] * (0.1 + 0.07 * k), box["y"] + box["height"] * (0.2 + 0.05 * k))
                page.wait_for_timeout(40)
            page.wait_for_timeout(700)

        # ---- release outside the figure (over the readout, far right of the canvas)
        xy0 = np.array(probe.value("explorer.xy.tolist()"))
        i = names.index("2030")
        src = screen_mapping(fig, xy0)[0](xy0[i])
        page.mouse.move(*src)
        page.mouse.down()
        for k in range(1, 9):
            page.mouse.move(src[0] + 30 * k, src[1] - 12 * k)
            page.wait_for_timeout(50)
        rbox = readout.bounding_box()
        page.mouse.move(rbox["x"] + rbox["width"] / 2, rbox["y"] + 10, steps=5)
        page.mouse.up()
        page.wait_for_timeout(700)
        xy_released = np.array(probe.value("explorer.xy.tolist()"))
        hover_across()
        xy_after = np.array(probe.value("explorer.xy.tolist()"))
        if not np.array_equal(xy_after, xy_released):
            raise E2EError("after a release outside the figure the point still follows the mouse: "
                           f"{np.abs(xy_after - xy_released).max():.1f} mm moved without a button")
        _shot(page, artifacts, "lab-stuck", "1-released-outside")

        # ---- double click on a point, then move the bare mouse
        probe.value("explorer.reset() or 0")
        page.wait_for_timeout(500)
        xy0 = np.array(probe.value("explorer.xy.tolist()"))
        src = screen_mapping(fig, xy0)[0](xy0[names.index("1010")])
        page.mouse.dblclick(*src)
        page.wait_for_timeout(300)
        xy_clicked = np.array(probe.value("explorer.xy.tolist()"))
        hover_across()
        xy_after = np.array(probe.value("explorer.xy.tolist()"))
        if not np.array_equal(xy_after, xy_clicked):
            raise E2EError("after a double click the point follows the bare mouse: "
                           f"{np.abs(xy_after - xy_clicked).max():.1f} mm moved without a button")
        msg = probe.value("explorer.panel.message")
        assert "Error" not in msg, msg
        _shot(page, artifacts, "lab-stuck", "2-double-click")
    finally:
        probe.close()


# ------------------------------------------------------------------------------------------ ipympl baseline
IPYMPL_CELL = ("%matplotlib widget\n"
               "from numphot.widgets.qvv_ipympl import QvvExplorerIpympl\n"
               "explorer = QvvExplorerIpympl.from_layout('D', b=b, d=d, c=c)\n"
               "explorer")


def _ipympl_copy(repo_work_dir, name):
    """Chapter 12 with the first (ipympl) explorer instead of the bqplot one, in the git-ignored work dir."""
    src = json.loads((REPO / CH12).read_text())
    for cell in src["cells"]:
        if cell["cell_type"] == "code" and "QvvExplorer.from_layout" in "".join(cell["source"]):
            cell["source"] = IPYMPL_CELL
    src["cells"] = [c for c in src["cells"]
                    if not (c["cell_type"] == "code" and "explorer." in "".join(c["source"])
                            and "QvvExplorerIpympl" not in "".join(c["source"]))]
    path = repo_work_dir / name
    path.write_text(json.dumps(src, indent=1))
    return path


def _open_ipympl(page, server, rel):
    """Open and run the ipympl copy; (kernel id, the explorer's output area, its canvas) once it has a size."""
    open_notebook(page, server, rel)
    run_all_cells(page, rel)
    kid = lab_state(page)["kernel_id"]
    out = page.locator(".jp-OutputArea-output").filter(has=page.locator(".jupyter-matplotlib")).filter(
        has_text="trace(Qvv)")
    wait_until("the ipympl explorer to render", lambda: out.count() == 1, seconds(30))
    canvas = find(out.locator(".jupyter-matplotlib-canvas-div canvas"), "the ipympl canvas").last
    canvas.scroll_into_view_if_needed()
    wait_until("the ipympl canvas to get its size", lambda: (canvas.bounding_box() or {}).get("width", 0) > 100,
               seconds(20))
    return kid, out, canvas


@pytest.fixture(scope="module")
def ipympl_tab(browser, lab_server, repo_work_dir, artifacts):
    """The copy of chapter 12 with the first (ipympl) explorer, opened and run once in a tab of its own for the
    baseline drag and then the stuck-drag control (in this order: the control leaves a drag stuck)."""
    path = _ipympl_copy(repo_work_dir, "12-ipympl.ipynb")
    rel = str(path.relative_to(REPO))
    pg = browser.new_page()
    pg.set_default_timeout(seconds(30) * 1000)
    watch_console(pg)
    kid = None
    try:
        kid, out, canvas = _open_ipympl(pg, lab_server, rel)
        lab_server.keep_kernels.add(kid)
        yield pg, kid, out, canvas
    finally:
        (artifacts / "ipympl-tab-console.txt").write_text("\n".join(pg.console_errors))
        pg.close()
        lab_server.keep_kernels.discard(kid)
        lab_server.shutdown_sessions()
        path.unlink(missing_ok=True)


def test_ipympl_baseline_in_lab(lab_server, ipympl_tab, artifacts, record_property):
    """The first (ipympl) explorer dragged the same way, for the benchmark: no target asserted."""
    page, kid, out, canvas = ipympl_tab
    page.bring_to_front()
    try:
        out.evaluate("e => e.classList.add('numphot-ipympl-baseline')")
        probe = kernel_probe(lab_server, kid)
        try:
            names = probe.value("list(explorer.names)")
            xy0 = np.array(probe.value("explorer.xy.tolist()"))
            fig_w, fig_h = probe.value("tuple(map(float, explorer.fig.bbox.size))")
            i = names.index("1030")
            src_px, dst_px = probe.value(
                f"explorer.ax.transData.transform([{xy0[i].tolist()}, [25.0, 40.0]]).tolist()")
            box = canvas.bounding_box()
            sx, sy = box["width"] / fig_w, box["height"] / fig_h
            to_client = lambda p: (box["x"] + p[0] * sx, box["y"] + (fig_h - p[1]) * sy)  # noqa: E731
            install_meters(page, ".numphot-ipympl-baseline")
            t_down = mouse_path(page, to_client(src_px), to_client(dst_px), seconds_=3.0)
            wait_until("the ipympl explorer to settle (no more redraws for 1.5 s)",
                       lambda: read_meters(page)["now"] - max(read_meters(page)["updates"] or [0]) > 1500,
                       seconds(60))
            figures = drag_figures(read_meters(page), t_down)
        finally:
            probe.close()
        record_bench("ipympl_explorer_lab", {k: figures[k] for k in BENCH_KEYS})
        print("ipympl baseline drag:", figures)
    finally:
        _shot(page, artifacts, "ipympl-baseline", "end")


def test_stuck_drag_is_caught_on_the_old_explorer(lab_server, ipympl_tab, artifacts):
    """Negative control of ``test_no_stuck_drag_in_lab``: the first (ipympl) explorer, kept as the
    benchmark baseline, still has the defect -- a press on a point, a release outside the figure,
    and the bare mouse drags the point on. The same check must see it there."""
    page, kid, out, canvas = ipympl_tab
    page.bring_to_front()
    canvas.scroll_into_view_if_needed()
    probe = kernel_probe(lab_server, kid)
    try:
        names = probe.value("list(explorer.names)")
        xy0 = np.array(probe.value("explorer.xy.tolist()"))
        fig_w, fig_h = probe.value("tuple(map(float, explorer.fig.bbox.size))")
        i = names.index("1030")
        (src_px,) = probe.value(f"explorer.ax.transData.transform([{xy0[i].tolist()}]).tolist()")
        box = canvas.bounding_box()
        sx, sy = box["width"] / fig_w, box["height"] / fig_h
        x0, y0 = box["x"] + src_px[0] * sx, box["y"] + (fig_h - src_px[1]) * sy
        page.mouse.move(x0, y0)
        page.mouse.down()
        for k in range(1, 7):                  # a short drag inside the figure ...
            page.mouse.move(x0 + 6 * k, y0 - 4 * k)
            page.wait_for_timeout(60)
        page.mouse.move(box["x"] + box["width"] + 40, box["y"] + box["height"] + 60, steps=5)
        page.mouse.up()                        # ... let go outside the figure
        page.wait_for_timeout(1500)
        xy_released = np.array(probe.value("explorer.xy.tolist()"))
        for k in range(12):                    # the bare mouse across the figure
            page.mouse.move(box["x"] + box["width"] * (0.1 + 0.06 * k), box["y"] + box["height"] * (0.3 + 0.03 * k))
            page.wait_for_timeout(80)

        def moved():
            return np.abs(np.array(probe.value("explorer.xy.tolist()")) - xy_released).max() > 1.0

        stuck = True
        try:
            wait_until("the old explorer's point to follow the bare mouse", moved, seconds(20))
        except E2ETimeout:
            stuck = False
    finally:
        probe.close()
    _shot(page, artifacts, "negative-stuck-ipympl", "after-hover")
    assert stuck, ("the old ipympl explorer did not show the stuck drag: this negative control no longer "
                   "proves that test_no_stuck_drag_in_lab can see the defect")


# ------------------------------------------------------------------------------------------ negative control
_BREAK = {
    # the callback raises: the ErrorPanel shows the message, the readout stays
    "raises": "import numphot.widgets.qvv as _q\n_q.qvv_summary = lambda *a, **k: 1 / 0\n",
    # the callback lags one step: it draws the layout as it was before the last change
    "one-step-behind": (
        "import numphot.widgets.qvv as _q\n"
        "_real, _last = _q.qvv_summary, {}\n"
        "def _stale(xy, *args, **kwargs):\n"
        "    prev = _last.get('xy', xy)\n"
        "    _last['xy'] = xy.copy()\n"
        "    return _real(prev if len(prev) == len(xy) else xy, *args, **kwargs)\n"
        "_q.qvv_summary = _stale\n"
        "explorer.update()\n"
    ),
}


@pytest.fixture
def broken_copy(repo_work_dir):
    """Write chapter 12 plus a last cell that breaks the explorer into the git-ignored work dir."""
    made = []

    def make(kind):
        src = json.loads((REPO / CH12).read_text())
        cell = {"cell_type": "code", "execution_count": None, "id": f"e2e-break-{kind}", "metadata": {},
                "outputs": [], "source": "# test-only: break the Q_vv explorer on purpose\n"
                                         "from numphot.widgets.qvv import QvvExplorer\n" + _BREAK[kind]}
        src["cells"].append(cell)
        path = repo_work_dir / f"12-broken-{kind}.ipynb"
        path.write_text(json.dumps(src, indent=1))
        made.append(path)
        return str(path.relative_to(REPO))

    yield make
    for path in made:
        path.unlink(missing_ok=True)


@pytest.mark.parametrize("kind", sorted(_BREAK))
def test_negative_control(lab_server, page, artifacts, broken_copy, kind):
    rel = broken_copy(kind)
    with pytest.raises(E2EError) as info:
        qvv_scenario(page, lab_server, rel, artifacts, f"negative-{kind}")
    msg = str(info.value)
    (artifacts / f"negative-{kind}.txt").write_text(msg)
    print(f"--- negative control {kind!r}: the scenario failed as it must ---\n{msg[:1500]}")
    # raises: nothing changes on the page; one step behind: the page shows other numbers than the library
    expected = {"raises": "the readout to show qvv_summary", "one-step-behind": "the readout to show qvv_summary"}[kind]
    assert expected in msg, msg


# ------------------------------------------------------------------------------------------ parallax sliders
def test_parallax_sliders_in_lab(lab_server, page, artifacts, untouched, record_property):
    from numphot.parallax import ELEMENTS, POINTS15, design_matrix
    from numphot.widgets.parallax import SLIDER_UNITS

    t0 = time.monotonic()
    open_notebook(page, lab_server, CH02)
    t_run = run_all_cells(page, CH02)
    kid = lab_state(page)["kernel_id"]
    out = page.locator(".numphot-parallax-widget")
    wait_until("the parallax widget to render", lambda: out.count() == 1 and out.locator("path").count() > 5,
               seconds(30), describe=lambda: f"{out.count()} parallax widgets")
    out.scroll_into_view_if_needed()

    def slider(elem):
        return out.locator(".widget-slider").filter(has=page.locator("label", has_text=f"{elem} ("))

    def readout_values():
        """Slider values shown (library units) and b, d, h shown."""
        vals = {}
        for e in ELEMENTS:
            txt = slider(e).locator(".widget-readout").inner_text().strip().replace("\u2212", "-")  # d3 minus
            vals[e] = float(txt) * SLIDER_UNITS[e][1]
        geom = {k: float(out.locator(".widget-text", has_text=f"{k} (mm)").locator("input").input_value())
                for k in ("b", "d", "h")}
        return vals, geom

    table = find(out.locator(".widget-html").filter(has_text="Points an element does not affect"),
                 "the parallax widget's y-parallax table").first
    labels = lambda: out.locator(".numphot-parallax-figure").first.evaluate(  # noqa: E731
        "f => Array.from(f.querySelectorAll('text')).map(t => t.textContent)")

    def shown_parallaxes():
        return parse_parallax_readout(table.inner_text())

    def expected():
        vals, g = readout_values()
        A = design_matrix(list(POINTS15), g["b"], g["d"], g["h"])
        return dict(zip(POINTS15, A @ np.array([vals[e] for e in ELEMENTS]), strict=True))

    def mismatch():
        got, exp = shown_parallaxes(), expected()
        bad = {n: (got[n], round(exp[n], 6)) for n in POINTS15 if abs(got[n] - exp[n]) > 0.0005 + 1e-12}
        return "; ".join(f"{n}: shown {a:+.3f}, design_matrix @ values {e:+.6f}" for n, (a, e) in bad.items())

    before = shown_parallaxes()
    vals0, _ = readout_values()
    labels0 = labels()
    page.screenshot(path=str(artifacts / "lab-parallax-1-start.png"))

    presses = 5
    handle = find(slider("dphi").locator(".noUi-handle"), "the handle of the dphi slider").first
    t1 = time.monotonic()
    handle.focus()
    for _ in range(presses):
        page.keyboard.press("ArrowRight")
    target = vals0["dphi"] + presses * 0.1e-3          # step 0.1 mrad
    wait_until("the dphi slider readout to show the new value",
               lambda: abs(readout_values()[0]["dphi"] - target) < 1e-9, seconds(15),
               describe=lambda: slider("dphi").inner_text())
    wait_until("the y-parallax table to equal design_matrix @ slider values", lambda: mismatch() == "",
               seconds(15), describe=lambda: mismatch() + "\n" + table.inner_text())
    assert shown_parallaxes() != before, "the table did not change"
    wait_until("the figure to show the new values", lambda: labels() != labels0, seconds(15))
    t_move = time.monotonic() - t1
    page.screenshot(path=str(artifacts / "lab-parallax-2-moved.png"))

    # ---- drag the domega handle with the mouse: the arrows follow, measured
    handle = find(slider("domega").locator(".noUi-handle"), "the handle of the domega slider").first
    track = find(slider("domega").locator(".noUi-base"), "the track of the domega slider").first.bounding_box()
    hb = handle.bounding_box()
    start = (hb["x"] + hb["width"] / 2, hb["y"] + hb["height"] / 2)
    end = (track["x"] + 0.9 * track["width"], start[1])
    install_meters(page, ".numphot-parallax-figure")
    t_down = mouse_path(page, start, end, seconds_=3.0)
    wait_until("after the drag: the table to equal design_matrix @ slider values", lambda: mismatch() == "",
               seconds(15), describe=lambda: mismatch() + "\n" + table.inner_text())
    page.wait_for_timeout(800)
    figures = drag_figures(read_meters(page), t_down)
    record_bench("parallax_lab", {k: figures[k] for k in BENCH_KEYS})
    print("parallax drag:", figures)
    probe = kernel_probe(lab_server, kid)
    try:
        kernel_vals = probe.value("dict(explorer.values)")
    finally:
        probe.close()
    vals, _ = readout_values()
    assert all(abs(kernel_vals[e] - vals[e]) < 1e-12 for e in ELEMENTS), (kernel_vals, vals)
    timings = {"open+run_all": round(time.monotonic() - t0 - t_move, 2), "run_all": round(t_run, 2),
               "keys+update": round(t_move, 2)}
    record_property("timings", json.dumps(timings))
    print("timings (s):", timings)
    problem = check_keeps_pace(figures)
    assert not problem, f"drag of the domega handle: {problem}"


# ------------------------------------------------------------------------------------------ the helpers themselves
def test_run_all_without_menu_bar(lab_server, page, repo_work_dir):
    """The run-all helper drives JupyterLab's command registry, not its menus: it works with the menu
    bar hidden, and an unknown command or a selector that matches nothing fails at once, by name."""
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("x = 6 * 7"), nbformat.v4.new_code_cell("assert x == 42\nx")]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    path = repo_work_dir / "menu-bar-hidden.ipynb"
    nbformat.write(nb, path)
    rel = str(path.relative_to(REPO))
    try:
        open_notebook(page, lab_server, rel)
        # take the menu bar out of the page altogether (whatever its roles and labels in this release)
        page.evaluate("() => document.querySelectorAll('#jp-menu-panel, .lm-MenuBar').forEach(e => e.remove())")
        assert page.locator(".lm-MenuBar").count() == 0
        assert page.get_by_role("menuitem", name="Run", exact=True).count() == 0
        run_all_cells(page, rel, timeout=60)
        st = lab_state(page)
        assert [c["count"] for c in st["cells"]] == [1, 2], st
        # fail fast and by name: an unknown command, an element that is not there
        t0 = time.monotonic()
        with pytest.raises(E2EError, match='has no command "notebook:no-such-command"'):
            lab_command(page, "notebook:no-such-command")
        with pytest.raises(E2EError, match="element not found on the page: a button that does not exist") as info:
            find(page.locator("button.numphot-no-such-button"), "a button that does not exist", timeout=1)
        assert not isinstance(info.value, E2ETimeout), "a missing element must not be retried as a slow machine"
        assert time.monotonic() - t0 < seconds(10)
    finally:
        path.unlink(missing_ok=True)
