"""Widgets a class can rely on (issue 24), in a real JupyterLab and in the Voilà app, headless Chromium.

test_explorer_is_readable
    Chapter 12 at 1366 x 768 with the file browser open, at 1920 x 1080 and at
    1024 x 768 (a screenshot of each in the artifacts folder), at the normal size
    and in projector mode. Measured in the page (element boxes in the DOM):
    the controls a student needs (layout presets, the point picker, undo) are
    on screen when the explorer's top is; the colour bar's labels do not
    overlap; every column name of the heat map is inside its figure; the titles
    are not covered by the first row, the column names or a toolbar; every cell
    value is at least 9 px high and fits its cell with a gap; the table's
    columns do not touch; the points figure has the same mm per pixel in x and y
    (within 1 %); projector mode draws larger point labels, controls and table.

test_stale_shows_the_last_valid_layout
    A drag out of the model area (released inside the figure), then a refused
    input (the +y button with a step that leaves the area): each time the
    heat map's title says STALE and the numbers in its cells are the library's
    Q_vv of the last valid layout the kernel holds (``explorer.valid_xy``), and
    the browser's preview drew nothing for the invalid layout.

test_release_outside_the_figure
    A point dragged and let go over the readout goes back to its last position
    inside the figure: it is drawn inside the plot area, the kernel holds a valid
    layout, and the message says what happened.

test_restarted_kernel_is_said_in_words
    The kernel is restarted under the explorer: a banner says in words that it
    no longer answers, a drag moves no point and draws no preview.

test_voila_loads_only_what_it_uses
    The classroom app: no console error, the page configuration lists only the
    lab extensions the app uses, and the time to the first widget is recorded
    (``widget.voila.first_widget_s`` in benchmarks/results.json; a benchmark
    figure, no limit asserted).
"""
from __future__ import annotations

import json
import re

import numpy as np

from conftest import record_bench
from helpers import (FIRST_WIDGET_JS, E2EError, dot_centers, find, first_widget_s, kernel_probe, lab_state, mouse_path,
                     plot_area, seconds, wait_until)

SIZES = {"1366x768": (1366, 768), "1920x1080": (1920, 1080), "1024x768": (1024, 768)}
#: The lab extensions the classroom app needs (widgets, bqplot and its scales, the preview's anywidget).
APP_EXTENSIONS = {"@jupyter-widgets/jupyterlab-manager", "@voila-dashboards/widgets-manager8", "anywidget",
                  "bqplot", "bqscales"}


def _explorer(chapter12, viewport=(1366, 768)):
    """Chapter 12 run in Lab (the shared tab, its explorer at the starting layout) at ``viewport``;
    (tab, explorer root, points figure, heat map, readout)."""
    tab = chapter12(viewport)
    page = tab.page
    out = page.locator(".numphot-qvv-explorer").first
    wait_until("the Q_vv explorer to render", lambda: out.count() == 1
               and out.locator("rect.plotarea_background").count() >= 2
               and out.locator(".numphot-readout").count() == 1, seconds(40))
    fig = find(out.locator(".numphot-points"), "the points figure").first
    heat = find(out.locator(".numphot-qvv-heatmap"), "the heat map").first
    readout = find(out.locator(".numphot-readout"), "the readout").first
    wait_until("the heat map to draw its cells", lambda: heat.locator("rect.heatmapcell").count() >= 36, seconds(20))
    return tab, out, fig, heat, readout


# ------------------------------------------------------------------------------------------ measurements in the DOM
_MEASURE = r"""(root) => {
  const box = e => { const r = e.getBoundingClientRect();
                     return {x: r.x, y: r.y, w: r.width, h: r.height, r: r.right, b: r.bottom}; };
  const font = e => parseFloat(getComputedStyle(e).fontSize);
  const heat = root.querySelector('.numphot-qvv-heatmap');
  const points = root.querySelector('.numphot-points');
  const hsvg = heat.querySelector('svg');
  const out = {inner: [window.innerWidth, window.innerHeight]};
  const selects = root.querySelectorAll('select');
  out.controls = {preset: box(selects[0]), point: box(selects[1]),
                  undo: box([...root.querySelectorAll('button')].find(b => b.textContent.trim() === 'undo'))};
  out.control_font = font([...root.querySelectorAll('button')].find(b => b.textContent.trim() === 'undo'));
  out.root = box(root);
  out.heat_svg = box(hsvg);
  // axes: the colour bar (the axis with the most tick labels that are numbers in -1 ... 1), rows, columns
  const axes = [...heat.querySelectorAll('g.axis')];
  const labels = g => [...g.querySelectorAll('.tick text')].filter(t => t.textContent.trim() !== '')
      .map(t => ({t: t.textContent, ...box(t), f: font(t)}));
  out.axes = axes.map(labels);
  const cells = [...heat.querySelectorAll('rect.heatmapcell')].map(box);
  out.cells = cells;
  out.cell_texts = [...heat.querySelectorAll('text')].filter(t => /^[\u2212-]?\d\.\d\d$/.test(t.textContent.trim()))
      .map(t => ({t: t.textContent, ...box(t), f: font(t)}));
  out.titles = [...root.querySelectorAll('text.mainheading')].map(t => ({t: t.textContent, ...box(t), f: font(t)}));
  out.toolbars = [...document.querySelectorAll('.toolbar_div')].filter(t => t.offsetWidth > 0 &&
      getComputedStyle(t).display !== 'none' && root.contains(t)).map(box);
  out.point_labels = [...points.querySelectorAll('text')].filter(t => /^\d{4}/.test(t.textContent))
      .map(t => ({t: t.textContent, f: font(t)}));
  const table = root.querySelector('.numphot-qvv-table');
  out.table_rows = [...table.querySelectorAll('tr')].map(r => [...r.children].map(c => {
      // the box of the text itself, not of the cell
      const range = document.createRange(); range.selectNodeContents(c);
      const b = range.getBoundingClientRect(); return {t: c.textContent, x: b.x, r: b.right, f: font(c)}; }));
  const pa = points.querySelector('rect.plotarea_background');
  out.points_area = box(pa);
  return out;
}"""


def measure(out):
    return out.evaluate(_MEASURE)


def _overlap_1d(a0, a1, b0, b1):
    return min(a1, b1) - max(a0, b0)


def _intersects(a, b, tol=0.5):
    return (_overlap_1d(a["x"], a["r"], b["x"], b["r"]) > tol) and (_overlap_1d(a["y"], a["b"], b["y"], b["b"]) > tol)


def readability_problems(m, viewport_h):
    """Every defect of the issue's list, checked on the measured boxes; [] when none is left."""
    bad = []
    # controls a student needs are on screen with the explorer's top at the top of the window
    for name, b in m["controls"].items():
        if b["b"] - m["root"]["y"] > viewport_h:
            bad.append(f"{name} is {b['b'] - m['root']['y']:.0f} px below the explorer's top (window {viewport_h} px)")
    # the colour bar: the axis whose labels are the numbers -1 ... 1; no two labels overlap
    colour = [a for a in m["axes"] if a and all(re.fullmatch(r"[\u2212-]?\d(\.\d+)?", t["t"]) for t in a)]
    if not colour:
        bad.append("no colour-bar labels found")
    for axis in colour:
        for i, a in enumerate(axis):
            for b in axis[i + 1:]:
                if _intersects(a, b):
                    bad.append(f"colour-bar labels {a['t']!r} and {b['t']!r} overlap")
    # row and column names: inside the figure, not cut
    svg = m["heat_svg"]
    names = [a for a in m["axes"] if a and all(re.fullmatch(r"\d{4}|\d\d", t["t"]) for t in a)]
    if len(names) != 2:
        bad.append(f"expected two axes of point names in the heat map, found {len(names)}")
    for axis in names:
        for t in axis:
            if t["x"] < svg["x"] - 0.5 or t["r"] > svg["r"] + 0.5 or t["y"] < svg["y"] - 0.5 or t["b"] > svg["b"] + 0.5:
                bad.append(f"point name {t['t']!r} is cut by the heat map's edge")
            if any(_intersects(t, c, tol=1.0) for c in m["cells"]):
                bad.append(f"point name {t['t']!r} is partly hidden behind the cells")
                break
    # titles: nothing covers them (cells, column names, a toolbar)
    for title in m["titles"]:
        for c in m["cells"]:
            if _intersects(title, c):
                bad.append(f"a heat-map cell covers the title {title['t']!r}")
                break
        for t in (t for a in names for t in a):
            if _intersects(title, t):
                bad.append(f"the point name {t['t']!r} covers the title {title['t']!r}")
        for tb in m["toolbars"]:
            if _intersects(title, tb):
                bad.append(f"a toolbar covers the title {title['t']!r}")
    # cell values: legible, inside their cell with a gap on each side
    if not m["cell_texts"]:
        bad.append("no numbers in the heat-map cells")
    for t in m["cell_texts"]:
        if t["f"] < 9:
            bad.append(f"cell value {t['t']} is {t['f']:.1f} px high (< 9 px)")
            break
    for t in m["cell_texts"]:
        cx, cy = t["x"] + t["w"] / 2, t["y"] + t["h"] / 2
        cell = next((c for c in m["cells"] if c["x"] <= cx <= c["r"] and c["y"] <= cy <= c["b"]), None)
        if cell is None or t["x"] < cell["x"] + 1 or t["r"] > cell["r"] - 1:
            bad.append(f"cell value {t['t']} does not fit its cell with a gap ({t['w']:.1f} px in "
                       f"{cell['w'] if cell else 0:.1f} px)")
            break
    # the table: neighbouring columns are apart (>= 4 px between the texts)
    for row in m["table_rows"]:
        filled = [c for c in row if c["t"].strip()]
        for a, b in zip(filled, filled[1:], strict=False):
            if b["x"] - a["r"] < 4:
                bad.append(f"table columns run together: {a['t']!r} and {b['t']!r} ({b['x'] - a['r']:.1f} px apart)")
                break
    return bad


def _equal_scale(fig, probe):
    """px per mm of the points figure in x and y, fitted to where the points are drawn."""
    xy = np.array(probe.value("explorer.xy.tolist()"))
    c = np.array(dot_centers(fig), dtype=float)
    kx = abs(np.polyfit(xy[:, 0], c[:, 0], 1)[0])
    ky = abs(np.polyfit(xy[:, 1], c[:, 1], 1)[0])
    return kx, ky


def _heat_numbers(heat):
    """The numbers written in the heat map's cells, row by row as drawn (top to bottom, left to right)."""
    cells = heat.evaluate(r"""f => [...f.querySelectorAll('text')]
        .filter(t => /^[\u2212-]?\d\.\d\d$/.test(t.textContent.trim()))
        .map(t => { const r = t.getBoundingClientRect();
                    return [r.y + r.height / 2, r.x + r.width / 2, t.textContent.trim().replace('\u2212', '-')]; })""")
    cells.sort(key=lambda c: (round(c[0]), c[1]))
    return [("0.00" if v == "-0.00" else v) for _, _, v in cells]


def _library_numbers(names, xy, b=90.0, c=152.0):
    from numphot.layouts import qvv_summary

    Q = qvv_summary(np.asarray(xy, float), b, c, names=list(names)).Qvv
    return [("0.00" if f"{v:.2f}" == "-0.00" else f"{v:.2f}") for v in Q.ravel()]


# ------------------------------------------------------------------------------------------ the tests
def test_explorer_is_readable(lab_server, chapter12, artifacts):
    problems, report = [], {}
    for tag, (width, height) in SIZES.items():
        if tag == "1366x768":
            tab, out, fig, heat, readout = _explorer(chapter12, (width, height))
            page = tab.page
            probe = kernel_probe(lab_server, tab.kernel_id)
            fb = page.evaluate("() => { const f = document.querySelector('.jp-FileBrowser'); "
                               "return !!(f && f.offsetWidth > 0); }")
            assert fb, "the file browser is not open"
        page.set_viewport_size({"width": width, "height": height})
        page.wait_for_timeout(800)
        for mode in ("laptop", "projector"):
            if mode == "projector":
                out.locator("button", has_text="projector").first.click()
                wait_until("the projector size", lambda o=out: "numphot-projector" in (o.get_attribute("class") or ""),
                           seconds(15))
                page.wait_for_timeout(1200)
            heat.scroll_into_view_if_needed()       # bqplot lays out a figure when it is on screen
            page.wait_for_timeout(1000)
            m = measure(out)
            kx, ky = _equal_scale(fig, probe)
            m["px_per_mm"] = [kx, ky]
            report[f"{tag}-{mode}"] = m
            page.screenshot(path=str(artifacts / f"class-readable-{tag}-{mode}.png"))
            found = readability_problems(m, height)
            if abs(kx / ky - 1) > 0.01:
                found.append(f"points figure: {kx:.3f} px/mm in x, {ky:.3f} in y")
            problems += [f"{tag} {mode}: {p}" for p in found]
            if mode == "projector":
                lap = report[f"{tag}-laptop"]
                if not m["point_labels"] or m["point_labels"][0]["f"] <= lap["point_labels"][0]["f"]:
                    problems.append(f"{tag}: projector mode does not enlarge the point labels")
                if m["control_font"] <= lap["control_font"]:
                    problems.append(f"{tag}: projector mode does not enlarge the controls")
                if m["table_rows"][1][1]["f"] <= lap["table_rows"][1][1]["f"]:
                    problems.append(f"{tag}: projector mode does not enlarge the table")
                out.locator("button", has_text="projector").first.click()
                wait_until("the normal size", lambda o=out: "numphot-projector" not in (o.get_attribute("class") or ""),
                           seconds(15))
                page.wait_for_timeout(1200)
    probe.close()
    (artifacts / "class-readable-measurements.json").write_text(json.dumps(report, indent=1))
    assert not problems, "\n".join(problems)


def _drag_out(page, fig, probe, name, target):
    xy0 = np.array(probe.value("explorer.xy.tolist()"))
    names = probe.value("list(explorer.names)")
    c = np.array(dot_centers(fig), dtype=float)
    ax, bx = np.polyfit(xy0[:, 0], c[:, 0], 1)
    ay, by = np.polyfit(xy0[:, 1], c[:, 1], 1)
    i = names.index(name)
    to_client = lambda p: (bx + ax * p[0], by + ay * p[1])  # noqa: E731
    mouse_path(page, to_client(xy0[i]), to_client(target), seconds_=1.5, meters=False)
    return i, to_client


def _drawn_dots(fig):
    """Client centres of every point the draggable scatter draws (with or without drag handlers)."""
    return fig.evaluate("""f => Array.from(f.querySelectorAll('.object_grp path.dot'))
        .filter(p => !(p.getAttribute('style') || '').includes('fill: none'))
        .map(p => { const r = p.getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; })""")


def _preview_count(page):
    return page.evaluate("() => (window.__numphotPreview || {}).count || 0")


def _check_stale_cells(page, probe, heat, step):
    def same():
        if not probe.value("explorer.stale"):
            return None
        names, xy = probe.value("list(explorer.valid_names)"), probe.value("explorer.valid_xy.tolist()")
        title = heat.locator("text.mainheading").first.text_content() or ""
        return (names, xy) if title.startswith("STALE") and _heat_numbers(heat) == _library_numbers(names, xy) \
            else None

    def shown():
        names, xy = probe.value("list(explorer.valid_names)"), probe.value("explorer.valid_xy.tolist()")
        return (f"title {heat.locator('text.mainheading').first.text_content()!r}; cells {_heat_numbers(heat)[:10]}; "
                f"library for the last valid layout {_library_numbers(names, xy)[:10]}")

    return wait_until(f"{step}: the STALE heat map to show the last valid layout's Q_vv", same, seconds(15),
                      describe=shown)


def _explorer_top(chapter12, server, viewport):
    """The explorer at ``viewport``, scrolled to the top of the window, its tab and a probe of its kernel."""
    tab, out, fig, heat, readout = _explorer(chapter12, viewport)
    out.evaluate("e => e.scrollIntoView({block: 'start'})")
    return tab.page, kernel_probe(server, tab.kernel_id), out, fig, heat, readout


def test_stale_shows_the_last_valid_layout(lab_server, chapter12, artifacts):
    page, probe, out, fig, heat, readout = _explorer_top(chapter12, lab_server, (1600, 1000))
    try:
        limit = probe.value("explorer.limit")
        ymax = probe.value("float(explorer.sy.max)")
        # ---- a drag that ends inside the figure but outside the model area
        i, _ = _drag_out(page, fig, probe, "1030", (20.0, 0.5 * (limit + ymax)))
        names, xy_valid = _check_stale_cells(page, probe, heat, "drag 1030 out of the model area")
        assert abs(probe.value("explorer.xy.tolist()")[i][1]) > limit       # the point stays where it was put
        page.screenshot(path=str(artifacts / "class-stale-1-drag.png"))
        previews = page.evaluate("() => window.__numphotPreview || {}")
        last = previews.get("last")
        if last is not None and np.max(np.abs(np.r_[last["x"], last["y"]])) > limit * (1 + 1e-12):
            raise E2EError("the browser's preview drew a layout outside the model area")
        # ---- back to valid (undo), then a refused input: +y with a step that leaves the area
        probe.value("explorer.undo() or 0")
        wait_until("undo to make the layout valid again", lambda: not probe.value("explorer.stale"), seconds(10))
        out.locator("select").nth(1).select_option("1010")
        step = out.locator(".widget-text", has_text="step (mm)").locator("input")
        step.fill("60")
        step.press("Enter")
        n_before = _preview_count(page)
        out.locator("button[title='move the point +y']").click()
        _check_stale_cells(page, probe, heat, "+y by 60 mm")
        assert _preview_count(page) == n_before, "the browser previewed a layout the kernel refused"
        page.screenshot(path=str(artifacts / "class-stale-2-refused.png"))
        # ---- what was typed and refused: a decimal comma is read, letters get a message
        step.fill("2,5")
        step.press("Enter")
        probe.value("explorer.undo() or 0")
        k = probe.value("list(explorer.names)").index("1010")
        y0 = probe.value("explorer.xy.tolist()")[k][1]
        out.locator("button[title='move the point -y']").click()
        wait_until("the step '2,5' to move 1010 by 2.5 mm", lambda: abs(
            probe.value("explorer.xy.tolist()")[k][1] - (y0 - 2.5)) < 1e-9, seconds(10))
    finally:
        probe.close()


def test_release_outside_the_figure(lab_server, chapter12, artifacts):
    page, probe, out, fig, heat, readout = _explorer_top(chapter12, lab_server, (1366, 768))
    try:
        names = probe.value("list(explorer.names)")
        xy0 = np.array(probe.value("explorer.xy.tolist()"))
        i = names.index("2030")
        c = np.array(dot_centers(fig), dtype=float)
        src = c[i]
        rbox = readout.bounding_box()
        page.mouse.move(*src)
        page.mouse.down()
        for k in range(1, 7):
            page.mouse.move(src[0] - 8 * k, src[1] + 5 * k)
            page.wait_for_timeout(60)
        page.mouse.move(rbox["x"] + rbox["width"] / 2, rbox["y"] + 12, steps=6)
        page.mouse.up()
        wait_until("the panel to say the point went back", lambda: "let go outside the figure"
                   in probe.value("explorer.panel.message"), seconds(15),
                   describe=lambda: probe.value("explorer.panel.message"))
        xy = np.array(probe.value("explorer.xy.tolist()"))
        assert not probe.value("explorer.stale"), probe.value("explorer.panel.message")
        assert np.all(np.abs(xy) <= probe.value("explorer.limit")), xy[i]
        assert np.array_equal(np.delete(xy, i, 0), np.delete(xy0, i, 0))
        box = plot_area(fig)

        def drawn_inside():
            p = dot_centers(fig)[i]
            return box["x"] <= p[0] <= box["x"] + box["width"] and box["y"] <= p[1] <= box["y"] + box["height"]

        wait_until("the point to be drawn inside the figure", drawn_inside, seconds(10),
                   describe=lambda: f"drawn at {dot_centers(fig)[i]}, plot area {box}")
        shown = out.inner_text()
        assert "let go outside the figure" in shown, "the message is not on the page"
        page.screenshot(path=str(artifacts / "class-release-outside.png"))
    finally:
        probe.close()


def test_restarted_kernel_is_said_in_words(lab_server, chapter12, artifacts):
    tab, out, fig, heat, readout = _explorer(chapter12, (1600, 1000))
    page = tab.page
    tab.spoiled = True          # the kernel restarts: a later test gets the chapter run again
    out.evaluate("e => e.scrollIntoView({block: 'start'})")
    banner = out.locator(".numphot-kernel-banner").first
    assert not banner.is_visible(), "the kernel banner shows while the kernel runs"
    page.evaluate("() => window.jupyterapp.shell.currentWidget.sessionContext.session.kernel.restart()")
    wait_until("the banner to say the kernel is gone", lambda: banner.is_visible()
               and "no longer answer" in banner.inner_text(), seconds(30),
               describe=lambda: f"banner visible: {banner.is_visible()}; kernel {lab_state(page)['kernel']}")
    page.screenshot(path=str(artifacts / "class-kernel-restarted.png"))
    before = _drawn_dots(fig)
    assert before, "no points drawn"
    n0 = _preview_count(page)
    src = before[0]
    page.mouse.move(*src)
    page.mouse.down()
    for k in range(1, 8):
        page.mouse.move(src[0] + 9 * k, src[1] + 6 * k)
        page.wait_for_timeout(50)
    page.mouse.up()
    page.wait_for_timeout(500)
    assert _preview_count(page) == n0, "the preview answered a drag without a kernel"
    assert np.allclose(_drawn_dots(fig), before), "a point moved although nothing answers any more"


def test_voila_loads_only_what_it_uses(voila_server, page, artifacts):
    page.add_init_script(FIRST_WIDGET_JS)
    page.goto(voila_server.url("/"), wait_until="domcontentloaded", timeout=seconds(60) * 1000)
    wait_until("Voilà to show the first widget", lambda: first_widget_s(page) is not None,
               seconds(90), describe=lambda: page.locator("body").inner_text()[:1500])
    t_first = first_widget_s(page)          # measured in the page, from the navigation's start
    record_bench("voila", {"first_widget_s": t_first})
    print(f"Voilà: first widget after {t_first:.2f} s")
    wait_until("the blunder widget", lambda: page.locator(".numphot-blunder-widget table").count() == 1, seconds(60))
    config = json.loads(page.locator("#jupyter-config-data").first.text_content())
    loaded = {e["name"] for e in config.get("federated_extensions", [])}
    assert loaded <= APP_EXTENSIONS, f"the app loads lab extensions it does not use: {sorted(loaded - APP_EXTENSIONS)}"
    page.wait_for_timeout(1500)
    page.screenshot(path=str(artifacts / "class-voila.png"), full_page=True)
    assert not page.console_errors, f"console errors in the app: {page.console_errors}"
