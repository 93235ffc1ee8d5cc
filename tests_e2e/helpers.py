"""Page helpers of the browser tests: JupyterLab notebooks, the kernel behind them, widget readouts.

Waits always have a timeout and fail with :class:`E2EError`, whose message
says which step failed and what the page showed.
"""
from __future__ import annotations

import os
import re
import time
import urllib.parse
from pathlib import Path

TIMEOUT_SCALE = float(os.environ.get("E2E_TIMEOUT", "1"))

#: Share of a core below which a process of this machine is taken to be starved: the factor is capped
#: at 1 / MIN_SHARE (a wait never grows beyond 8 times its base, so a hung page still fails in time).
MIN_SHARE = 0.125


def measure_share(cpu_s=0.05):
    """Share of one core this process gets now: CPU time / wall time of a short busy loop.

    1.0 on an idle machine; 0.5 when two runnable processes share a core, and so on (a
    2-core machine with two busy loops and a browser, a kernel and a server beside them
    gives about 0.3). The loop spins until it has used ``cpu_s`` seconds of CPU, so the
    figure does not depend on how fast the processor is.
    """
    w0, c0 = time.perf_counter(), time.thread_time()     # this thread only: not Playwright's reader threads
    while time.thread_time() - c0 < cpu_s:
        sum(range(2000))
    return min(1.0, (time.thread_time() - c0) / max(time.perf_counter() - w0, 1e-9))


class MachineFactor:
    """The one factor every wait of the browser tests is multiplied by (see :func:`seconds`).

    ``factor = E2E_TIMEOUT x load`` where ``load = 1 / share`` (see :func:`measure_share`),
    at least 1 and at most ``1 / MIN_SHARE``. ``load`` is measured when the run starts and
    again before each test (conftest), and only ever grows during a run: a moment of quiet
    does not shorten the waits of a test that started on a busy machine. ``E2E_TIMEOUT``
    stays as a hand-set multiplier on top (default 1), e.g. for a machine that is slow
    rather than busy.
    """

    def __init__(self, scale=TIMEOUT_SCALE):
        self.scale = float(scale)
        self.load = 1.0
        self.history = []

    def measure(self):
        share = measure_share()
        self.history.append(round(share, 3))
        self.load = max(self.load, min(1.0 / max(share, 1e-9), 1.0 / MIN_SHARE))
        return self.load

    @property
    def value(self):
        return self.scale * self.load

    def describe(self):
        return (f"x {self.value:.2f} (load factor {self.load:.2f} from a core share of "
                f"{min(self.history) if self.history else 1.0:.2f}, E2E_TIMEOUT={self.scale:g})")


FACTOR = MachineFactor()


def seconds(t):
    """A timeout in seconds: ``t`` (what an idle machine needs, with room) times the machine factor."""
    return float(t) * FACTOR.value


class E2EError(AssertionError):
    """A step of a browser test failed (the message says which and what was shown)."""


class E2ETimeout(E2EError):
    """A wait ran out of time: the page may be right but slow (the only failure CI runs again)."""


def wait_until(what, predicate, timeout, describe=lambda: "", interval=0.2):
    """Poll ``predicate()`` until it returns a truthy value; raise E2ETimeout after ``timeout`` s.

    The message says how long it waited (and the machine factor the wait was scaled by), what
    it waited for, the last error of the predicate and what ``describe()`` says the page shows.
    """
    t0 = time.monotonic()
    deadline = t0 + timeout
    last_exc = None
    while True:
        try:
            value = predicate()
            if value:
                return value
        except Exception as exc:  # noqa: BLE001 - reported below
            last_exc = exc
        if time.monotonic() > deadline:
            try:
                extra = describe()
            except Exception as exc:  # noqa: BLE001 - the timeout is the failure to report
                extra = f"(could not describe the page: {exc!r})"
            raise E2ETimeout(f"timed out after {time.monotonic() - t0:.1f} s (limit {timeout:.1f} s, "
                             f"machine factor {FACTOR.describe()}) waiting for {what}."
                             + (f"\nlast error: {last_exc!r}" if last_exc else "")
                             + (f"\nshown: {extra}" if extra else "\nshown: (no description of the page)"))
        time.sleep(interval)


# ---------------------------------------------------------------------------- JupyterLab
_PANEL = "window.jupyterapp && window.jupyterapp.shell.currentWidget"


def lab_state(page):
    """Kernel status, and per code cell (execution count, error) of the notebook in front."""
    return page.evaluate(
        """() => {
        const app = window.jupyterapp;
        const panel = app && app.shell.currentWidget;
        if (!panel || !panel.content || !panel.content.widgets) return null;
        const ses = panel.sessionContext && panel.sessionContext.session;
        const kernel = ses && ses.kernel;
        const cells = panel.content.widgets.filter(c => c.model.type === 'code').map(c => {
            const outs = c.model.sharedModel.outputs || [];
            const err = outs.find(o => o.output_type === 'error');
            return {count: c.model.executionCount,
                    error: err ? (err.ename + ': ' + err.evalue) : null,
                    source: c.model.sharedModel.getSource().slice(0, 60)};
        });
        return {path: panel.context ? panel.context.path : null,
                kernel: kernel ? kernel.status : 'none', kernel_id: kernel ? kernel.id : null, cells: cells};
    }""")


def open_notebook(page, server, relpath, timeout=90):
    """Open ``relpath`` (relative to the server root) in JupyterLab and wait for an idle kernel."""
    url = server.url("/lab/tree/" + urllib.parse.quote(relpath), reset=None)
    page.goto(url, wait_until="domcontentloaded", timeout=seconds(timeout) * 1000)
    st = wait_until(f"JupyterLab to open {relpath} with an idle kernel",
                    lambda: (lambda s: s if s and s["path"] == relpath and s["kernel"] == "idle" else None)(
                        lab_state(page)),
                    seconds(timeout), describe=lambda: str(lab_state(page)))
    return st


def lab_command(page, command, args=None):
    """Execute a JupyterLab command by its id through the application's command registry.

    Command ids (``notebook:run-all-cells``, ``application:toggle-top``, ...) are
    JupyterLab's public API and stay the same across releases, unlike menu labels
    and ARIA roles (4.7 turned "Run All Cells" from a ``menuitem`` into a
    ``menuitemcheckbox``). A command that does not exist fails at once, naming it.
    """
    res = page.evaluate(
        """([id, args]) => {
        const app = window.jupyterapp;
        if (!app) return {error: 'window.jupyterapp is missing (is the server started with --LabApp.expose_app_in_browser?)'};
        if (!app.commands.hasCommand(id)) return {error: 'JupyterLab has no command ' + JSON.stringify(id)};
        if (!app.commands.isEnabled(id, args || {})) return {error: 'the command ' + JSON.stringify(id) + ' is disabled here'};
        app.commands.execute(id, args || {});
        return {ok: true};
    }""", [command, args])
    if res.get("error"):
        raise E2EError(f"JupyterLab command {command!r}: {res['error']}")


def run_all_cells(page, relpath, timeout=120):
    """Run every cell of the notebook in front (command ``notebook:run-all-cells``); wait until each
    code cell ran; raise on an error output.

    Works without the menu bar (tested with the top panel hidden).
    """
    lab_command(page, "notebook:run-all-cells")
    t0 = time.monotonic()

    def done():
        s = lab_state(page)
        if not s or s["kernel"] != "idle":
            return None
        if any(c["error"] for c in s["cells"]):
            return s
        return s if all(c["count"] is not None for c in s["cells"]) else None

    st = wait_until(f"all cells of {relpath} to run", done, seconds(timeout),
                    describe=lambda: str(lab_state(page)))
    errors = [(i, c) for i, c in enumerate(st["cells"]) if c["error"]]
    if errors:
        i, c = errors[0]
        raise E2EError(f"running all cells of {relpath}: code cell {i} ({c['source']!r}...) raised {c['error']}")
    return time.monotonic() - t0


def find(locator, what, timeout=5):
    """``locator`` once it matches at least one element; fail fast, naming ``what``, if it never does.

    Playwright's own actions wait 30 s for a locator that matches nothing and then
    report a bare timeout; a wrong selector is not a slow machine, so this waits
    only a few seconds and says which element of the page was not found.
    """
    try:
        locator.first.wait_for(state="attached", timeout=seconds(timeout) * 1000)
    except Exception as exc:  # noqa: BLE001 - re-raised with the element named
        raise E2EError(f"element not found on the page: {what} (selector {locator}); "
                       f"the page layout or a widget library may have changed") from exc
    return locator


# ---------------------------------------------------------------------------- the kernel behind a page
class KernelProbe:
    """A second client of a kernel (via its connection file) to read widget state.

    Only reads: ``value("explorer.xy.tolist()")`` evaluates an expression as a
    user expression and returns its Python literal.
    """

    def __init__(self, connection_file):
        from jupyter_client import BlockingKernelClient

        self.kc = BlockingKernelClient(connection_file=str(connection_file))
        self.kc.load_connection_file()
        self.kc.start_channels()
        self.kc.wait_for_ready(timeout=seconds(30))

    def value(self, expr, timeout=30):
        import ast

        msg_id = self.kc.execute("", silent=True, store_history=False, user_expressions={"v": expr})
        deadline = time.monotonic() + seconds(timeout)
        while True:
            reply = self.kc.get_shell_msg(timeout=max(0.1, deadline - time.monotonic()))
            if reply["parent_header"].get("msg_id") == msg_id:
                break
        res = reply["content"]["user_expressions"]["v"]
        if res["status"] != "ok":
            raise E2EError(f"the kernel could not evaluate {expr!r}: {res.get('ename')}: {res.get('evalue')}")
        return ast.literal_eval(res["data"]["text/plain"])

    def close(self):
        self.kc.stop_channels()


def explorer_kernel_state(probe, var):
    """What the kernel's Q_vv explorer ``var`` holds, for a failure message: was the readout written
    for the newest layout (then the page lags or lost a message) or not (then the kernel did not update)."""
    expr = (f"dict(updates={var}.updates, dragging={var}._dragging, stale={var}.stale, "
            f"message={var}.panel.message, requests={var}._coalescer.requests, runs={var}._coalescer.runs, "
            f"pending={var}._coalescer.pending, readout_text={var}.readout_text)")
    try:
        return "kernel: " + repr(probe.value(expr, timeout=10))
    except Exception as exc:  # noqa: BLE001 - a description must not hide the failure it describes
        return f"kernel: could not read the explorer's state ({exc!r})"


def drag_over_in_kernel(probe, var):
    """The kernel's explorer ``var`` has taken the mouse-up of the drag (its ``drag_end``) and has no
    recompute pending: only then is the layout it holds the one the mouse let go at.

    A position within a few pixels of the target is not enough: the moves of a drag lie about
    1 mm (a pixel or so) apart, and on a busy machine the kernel is a message or two behind the
    page, so it may hold the position one move before the last one (whose readout can even print
    the same digits)."""
    return bool(probe.value(f"not {var}._dragging and not {var}._coalescer.pending"))


def kernel_readout(probe, var, names, xy):
    """What the kernel's explorer ``var`` last wrote into its readout, in the form of :func:`parse_qvv_table`,
    once it is done with the layout ``names``, ``xy``: it holds that layout, no drag or recompute is
    pending and the readout was written for its newest computation. ``None`` while it is not done."""
    expr = (f"(list({var}.names), {var}.xy.tolist(), bool({var}._dragging or {var}._coalescer.pending "
            f"or {var}._last_full < {var}.updates), list({var}.summary.names), {var}.summary.qii.tolist(), "
            f"{var}.summary.sqrt_qii.tolist(), int({var}.summary.u), int({var}.summary.r), float({var}.summary.trace))")
    k_names, k_xy, busy, s_names, qii, sqrt_qii, u, r, trace = probe.value(expr, timeout=10)
    import numpy as np

    if busy or k_names != list(names) or np.shape(k_xy) != np.shape(xy) or not np.allclose(k_xy, xy, rtol=0,
                                                                                                atol=1e-9):
        return None
    return {"n": len(s_names), "u": u, "r": r, "trace": f"{trace:.3f}",
            "rows": {n: (f"{q:.3f}", f"{s:.3f}") for n, q, s in zip(s_names, qii, sqrt_qii, strict=True)}}


def wait_readout(what, shown, expected, probe, var, names, xy, timeout=15, describe=None):
    """Wait until the readout the page shows (``shown()``, parsed) equals ``expected`` (the library's numbers
    for ``names``, ``xy``).

    It fails at once, with :class:`E2EError` (a wrong number, not a slow machine), when the page has settled
    on other numbers: the kernel is done with that layout (:func:`kernel_readout`) and the page shows
    exactly what the kernel wrote. Only while the kernel or the page is still on its way does it wait, up
    to ``timeout`` seconds (scaled), and then fails with :class:`E2ETimeout`.
    """
    describe = describe or (lambda: diff_readouts(shown(), expected))

    def done():
        now = shown()
        if diff_readouts(now, expected) == "":
            return "ok"
        kernel = kernel_readout(probe, var, names, xy)
        if kernel is not None and diff_readouts(now, kernel) == "":
            return "settled: " + diff_readouts(now, expected)
        return None

    res = wait_until(what, done, seconds(timeout), describe=describe)
    if res != "ok":
        raise E2EError(f"{what}: the page settled on other numbers (the kernel is done with this layout and the "
                       f"page shows what it wrote): {res[len('settled: '):]}\nshown: {describe()}")


def kernel_probe(server, kernel_id):
    path = Path(server.runtime_dir) / f"kernel-{kernel_id}.json"
    wait_until(f"the connection file {path}", path.exists, seconds(10))
    return KernelProbe(path)


# ---------------------------------------------------------------------------- readouts
_QVV_HEAD = re.compile(r"n = (\d+) points, u = (\d+) unknowns, r = n - u = (-?\d+), trace\(Qvv\) = (-?[\d.]+)")
_QVV_ROW = re.compile(r"^\s*(\S+)\s+(-?\d+\.\d{3})\s+(-?\d+\.\d{3})\s*$")


def parse_qvv_readout(text):
    """The Q_vv explorer's readout -> dict(n, u, r, trace (str), rows {name: (q_ii, sqrt) as str})."""
    m = _QVV_HEAD.search(text)
    if not m:
        raise E2EError(f"the Q_vv readout has no 'n = ..., trace(Qvv) = ...' line; shown:\n{text}")
    rows = {}
    for line in text.splitlines():
        mr = _QVV_ROW.match(line)
        if mr:
            rows[mr.group(1)] = (mr.group(2), mr.group(3))
    return {"n": int(m.group(1)), "u": int(m.group(2)), "r": int(m.group(3)), "trace": m.group(4), "rows": rows}


def expected_qvv_readout(names, xy, b=90.0, c=152.0):
    """What the readout must show for this layout, computed with numphot.layouts.qvv_summary."""
    from numphot.layouts import qvv_summary

    s = qvv_summary(xy, b, c, names=names)
    return {"n": s.n, "u": s.u, "r": s.r, "trace": f"{s.trace:.3f}",
            "rows": {n: (f"{q:.3f}", f"{r:.3f}") for n, q, r in zip(s.names, s.qii, s.sqrt_qii, strict=True)}}


def diff_readouts(shown, expected):
    """Human-readable differences ('' when equal)."""
    out = []
    for k in ("n", "u", "r", "trace"):
        if shown[k] != expected[k]:
            out.append(f"{k}: shown {shown[k]}, library {expected[k]}")
    for name in sorted(set(shown["rows"]) | set(expected["rows"])):
        a, e = shown["rows"].get(name), expected["rows"].get(name)
        if a != e:
            out.append(f"point {name}: shown q_ii, sqrt = {a}, library {e}")
    return "; ".join(out)


_PARALLAX_CELL = re.compile(r"(\d\d):?\s+([+-]\d+\.\d{3})")


def parse_parallax_readout(text):
    """The parallax widget's table -> {point: value (float)}."""
    vals = {m.group(1): float(m.group(2)) for m in _PARALLAX_CELL.finditer(text)}
    if len(vals) != 15:
        raise E2EError(f"expected 15 y-parallaxes in the readout, found {len(vals)}; shown:\n{text}")
    return vals


def wait_canvas_redrawn(canvas, before_png, what, timeout=15):
    """Wait until the ipympl canvas shows another image than ``before_png`` (bytes of a screenshot)."""
    wait_until(f"{what}: the ipympl figure to redraw", lambda: canvas.screenshot() != before_png, seconds(timeout),
               describe=lambda: "the canvas still shows the image from before the change")


# ---------------------------------------------------------------------------- bqplot figures and drag meters
def parse_qvv_table(text):
    """The explorer's readout (head lines + table) -> dict(n, u, r, trace, rows {name: (q_ii, sqrt)}).

    The table rows are ``point  r_i  sqrt(q_ii)  MDB  effect  element`` separated by tabs
    (``inner_text`` of an HTML table); only the first three columns are compared here.
    """
    m = _QVV_HEAD.search(text)
    if not m:
        raise E2EError(f"the Q_vv readout has no 'n = ..., trace(Qvv) = ...' line; shown:\n{text}")
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.split("\t")]
        if len(cells) >= 3 and re.fullmatch(r"-?\d+\.\d{3}", cells[1]) and re.fullmatch(r"-?\d+\.\d{3}", cells[2]):
            rows[cells[0]] = (cells[1], cells[2])
    return {"n": int(m.group(1)), "u": int(m.group(2)), "r": int(m.group(3)), "trace": m.group(4), "rows": rows}


def plot_area(locator):
    """Client box (x, y, width, height) of a bqplot figure's plot area (its ``rect.plotarea_background``)."""
    box = find(locator.locator("rect.plotarea_background"), "the plot area of a bqplot figure").first.bounding_box()
    if not box or box["width"] < 50:
        raise E2EError(f"the bqplot plot area has no size yet: {box}")
    return box


def mm_to_client(box, scales, p):
    """Client pixel of the point ``p`` (mm) in a bqplot figure with linear scales ``((x0, x1), (y0, y1))``."""
    (x0, x1), (y0, y1) = scales
    return (box["x"] + (p[0] - x0) / (x1 - x0) * box["width"],
            box["y"] + (y1 - p[1]) / (y1 - y0) * box["height"])


# Installed in the page before a drag: mouse moves the browser delivered, mouse-up time, and the
# times at which the watched figure changed (DOM mutations of a bqplot SVG, or drawImage calls on
# an ipympl canvas), grouped per animation frame.
_METERS_JS = """(sel) => {
    const m = {moves: [], ups: [], updates: [], sel: sel};
    window.__numphotMeters = m;
    const now = () => performance.now();
    window.addEventListener('mousemove', e => { if (e.buttons) m.moves.push(now()); }, true);
    window.addEventListener('mouseup', () => m.ups.push(now()), true);
    let last = -1;
    const mark = () => { const t = now(); if (t - last > 4) { m.updates.push(t); last = t; } };
    const target = document.querySelector(sel);
    if (!target) return 'no element ' + sel;
    if (target.querySelector('canvas') && !target.querySelector('svg')) {
        const proto = CanvasRenderingContext2D.prototype, orig = proto.drawImage;
        proto.drawImage = function (...args) {
            if (target.contains(this.canvas)) mark();
            return orig.apply(this, args);
        };
    } else {
        // a figure update = another picture: the colours or the numbers drawn in the figure changed
        const picture = () => Array.from(target.querySelectorAll('rect, path'), e => e.style.fill + (e.getAttribute('d')
            || '')).join('|') + target.textContent;
        let sig = picture();
        // the marks of one kernel update arrive as a few messages within milliseconds: one picture
        const push = t => { const n = m.updates.length;
                            if (n && t - m.updates[n - 1] < 20) m.updates[n - 1] = t; else m.updates.push(t); };
        new MutationObserver(() => { const s = picture(); if (s !== sig) { sig = s; push(now()); } })
            .observe(target, {subtree: true, childList: true, attributes: true, characterData: true});
    }
    m.t0 = now();
    return 'ok';
}"""


def install_meters(page, selector):
    """Start counting mouse moves, mouse-ups and figure updates of the element ``selector``."""
    res = page.evaluate(_METERS_JS, selector)
    if res != "ok":
        raise E2EError(f"could not watch the figure: {res}")


def read_meters(page):
    """What the meters counted: lists of times (ms, performance.now()) of moves, ups and updates."""
    return page.evaluate("() => { const m = window.__numphotMeters; "
                         "return {moves: m.moves, ups: m.ups, updates: m.updates, now: performance.now()}; }")


def drag_figures(meters, t_down, t_up_expected=None):
    """Moves and updates per second during the drag, and the last update after mouse-up (ms)."""
    up = meters["ups"][-1]
    moves = [t for t in meters["moves"] if t_down <= t <= up]
    during = [t for t in meters["updates"] if t_down <= t <= up]
    after = [t for t in meters["updates"] if t > up]
    dur = max((up - t_down) / 1000.0, 1e-6)
    return {"drag_moves_per_s": len(moves) / dur, "drag_updates_per_s": len(during) / dur,
            "release_to_figure_ms": (after[-1] - up) if after else 0.0, "drag_s": dur,
            "moves": len(moves), "updates": len(during)}


#: Mouse moves per second of a drag (a steady hand: 12; ``E2E_DRAG_RATE=20`` for a fast one).
DRAG_RATE = float(os.environ.get("E2E_DRAG_RATE", "12"))


def mouse_path(page, start, end, *, seconds_=3.0, rate=None, meters=True):
    """Press at ``start``, move to ``end`` in ``seconds_ * rate`` steps at ``rate`` per s, release there.

    ``rate`` defaults to :data:`DRAG_RATE`.  Returns ``performance.now()`` of the press
    (for :func:`drag_figures`).
    """
    rate = DRAG_RATE if rate is None else float(rate)
    page.mouse.move(*start)
    t_down = page.evaluate("() => performance.now()") if meters else None
    page.mouse.down()
    steps = max(2, int(seconds_ * rate))
    t0 = time.monotonic()
    for k in range(1, steps + 1):
        f = k / steps
        page.mouse.move(start[0] + f * (end[0] - start[0]), start[1] + f * (end[1] - start[1]))
        rest = t0 + k / rate - time.monotonic()       # keep the pace of a hand, whatever a move costs
        if rest > 0:
            page.wait_for_timeout(rest * 1000.0)
    page.mouse.up()
    return t_down


def dot_center(fig, index):
    """Client centre of the ``index``-th point of the draggable bqplot Scatter in ``fig``."""
    c = fig.evaluate("""(f, i) => {
        const groups = Array.from(f.querySelectorAll('.object_grp')).filter(
            g => (g.__on || []).some(o => o.type === 'mousedown'));
        if (i >= groups.length) return null;
        const r = groups[i].querySelector('path.dot').getBoundingClientRect();
        return [r.x + r.width / 2, r.y + r.height / 2, groups.length];
    }""", index)
    if c is None:
        raise E2EError(f"the figure has no draggable point number {index}")
    return c[0], c[1]


def dot_centers(fig):
    """Client centres of all points of the draggable bqplot Scatter in ``fig`` (list of (x, y))."""
    return fig.evaluate("""f => Array.from(f.querySelectorAll('.object_grp'))
        .filter(g => (g.__on || []).some(o => o.type === 'mousedown'))
        .map(g => { const r = g.querySelector('path.dot').getBoundingClientRect();
                    return [r.x + r.width / 2, r.y + r.height / 2]; })""")


def screen_mapping(fig, xy):
    """mm -> client px of a bqplot figure, fitted to where its points (``xy``, mm) are drawn."""
    import numpy as np

    c = np.array(dot_centers(fig), dtype=float)
    xy = np.asarray(xy, dtype=float)
    if c.shape != xy.shape:
        raise E2EError(f"the figure draws {len(c)} draggable points, the kernel holds {len(xy)}")
    ax, bx = np.polyfit(xy[:, 0], c[:, 0], 1)
    ay, by = np.polyfit(xy[:, 1], c[:, 1], 1)
    return (lambda p: (bx + ax * p[0], by + ay * p[1])), abs(1.0 / ax)


#: Fewest mouse moves delivered during a drag for the pace of the figure to be judged: below it
#: one late or early picture changes the ratio by more than the margin of the check.
MIN_MOVES_TO_JUDGE = 15
#: Figure updates per delivered move that a drag must reach (1.0 = one picture per move).
MIN_UPDATES_PER_MOVE = 0.6


def check_keeps_pace(f, *, min_moves=MIN_MOVES_TO_JUDGE, ratio=MIN_UPDATES_PER_MOVE):
    """What holds on any machine: the figure shows (about) one picture per mouse move the browser
    delivered. Judged only when at least ``min_moves`` moves were delivered during the drag (a
    starved browser delivers few, and then says nothing about the widget). Returns the problem
    as a sentence, or '' (also when there were too few moves to judge)."""
    if f["moves"] < min_moves:
        return ""
    r = f["updates"] / f["moves"]
    if r < ratio:
        return (f"the figure fell behind the hand: {f['updates']} pictures for {f['moves']} mouse moves "
                f"delivered during the drag ({r:.2f} per move; at least {ratio:g} expected)")
    return ""


def check_last_position_shown(fig, index, client_xy, what, tol_px=2.5):
    """The ``index``-th draggable point is drawn where the mouse let go (``client_xy``, client px):
    the last move the browser delivered is the one the page shows, none was lost or undone."""
    wait_until(f"{what}: the dragged point to be drawn where the mouse let go",
               lambda: max(abs(a - b) for a, b in zip(dot_center(fig, index), client_xy, strict=True)) <= tol_px,
               seconds(10), describe=lambda: f"drawn at {dot_center(fig, index)}, mouse went up at {client_xy}")


def check_preview(page, xy, names, b=90.0, c=152.0):
    """The browser's Q_vv preview ran during the drag, and its last picture is the library's Q_vv
    for the layout the kernel ended with. Returns the number of previews drawn."""
    import numpy as np

    from numphot.layouts import qvv_summary

    st = page.evaluate("() => window.__numphotPreview ? {count: window.__numphotPreview.count, "
                       "last: window.__numphotPreview.last} : null")
    if not st or not st["count"]:
        raise E2EError("the browser drew no Q_vv preview during the drag (the anywidget module did not run)")
    last = st["last"]
    pos = np.column_stack([last["x"], last["y"]])
    if pos.shape != np.shape(xy) or not np.allclose(pos, xy, atol=1e-9):
        raise E2EError(f"the last preview was drawn for other positions than the kernel holds: "
                       f"{np.abs(pos - xy).max() if pos.shape == np.shape(xy) else pos.shape} mm")
    Q = qvv_summary(xy, b, c, names=names).Qvv
    dev = float(np.abs(np.array(last["Q"]) - Q).max())
    if dev > 1e-9:
        raise E2EError(f"the browser's Q_vv preview differs from the library's by {dev:.2e}")
    return st["count"]


# ---------------------------------------------------------------------------- Voilà: time to the first widget
#: Installed in the page before it loads: the time (ms after the navigation started, performance.now() of the
#: new document) at which the Q_vv explorer's two bqplot figures are in the DOM -- the first widget.
FIRST_WIDGET_JS = """(() => {
    const t = window.__numphotFirstWidget = {};
    const mo = new MutationObserver(() => {
        const e = document.querySelector('.numphot-qvv-explorer');
        if (e && e.querySelectorAll('rect.plotarea_background').length >= 2) { t.ms = performance.now(); mo.disconnect(); }
    });
    mo.observe(document, {subtree: true, childList: true});
})();"""


def first_widget_s(page):
    """Seconds from the navigation's start to the first widget (see :data:`FIRST_WIDGET_JS`), or None."""
    ms = page.evaluate("() => (window.__numphotFirstWidget || {}).ms")
    return None if ms is None else ms / 1000.0
