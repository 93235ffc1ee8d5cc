"""Fixtures of the browser tests: a JupyterLab server, a Voilà server, a headless Chromium.

Nothing here is collected by the normal ``make test`` run (``tests_e2e`` is not
in ``testpaths``); run it with ``pytest tests_e2e`` (see tests_e2e/README.md).

Every server

* listens on a free loopback port of 127.0.0.1 only, with a random token;
* gets fresh ``JUPYTER_CONFIG_DIR``/``JUPYTER_DATA_DIR``/``JUPYTER_RUNTIME_DIR``,
  ``IPYTHONDIR`` and ``MPLCONFIGDIR`` in a temporary directory (the venv's
  ``share/jupyter`` stays on the search path, so the ipywidgets and ipympl
  front ends are found; the ``lab_server`` fixture checks that they load);
* runs in its own process group, which a finalizer always stops (SIGTERM,
  then SIGKILL after 10 s), whatever the test did; kernels the server started
  (they run in sessions of their own) are killed by PID if still alive.

Environment variables
---------------------
E2E_CHROMIUM
    Browser executable (default: ``/usr/bin/chromium``, Debian's package, else
    ``chromium``, ``chromium-browser`` or ``google-chrome`` on the PATH); set it
    to ``playwright`` to use a browser installed by ``playwright install``.
E2E_ARTIFACTS
    Where screenshots and server logs go (default: a fresh temporary folder
    per run, ``numphot-e2e-XXXXXXXX`` in the system's temp dir; its path is
    printed at the start and at the end of the run).
E2E_TIMEOUT
    Hand-set multiplier of every wait (default 1), on top of the measured machine
    factor: each wait is the time an idle machine needs (with room) times the load
    factor, measured when the run starts and before each test (``helpers.FACTOR``;
    printed at the start and in every timeout message).
E2E_RESULTS
    JSON file the measured widget figures (``widget.*`` keys) are merged into. Unset
    (the default, ``make e2e``, CI) they go to ``widget-figures.json`` in the artifacts
    folder only: a test run writes no tracked file. The widget benchmark
    (``make bench-widgets``, benchmarks/bench_widgets.py) sets it.
"""
from __future__ import annotations

import contextlib
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from helpers import FACTOR, seconds

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent          # the venv that runs pytest also runs the servers
_ARTIFACTS = {}
CHROMIUM = os.environ.get("E2E_CHROMIUM") or next(
    (p for p in ("/usr/bin/chromium", shutil.which("chromium"), shutil.which("chromium-browser"),
                 shutil.which("google-chrome")) if p and Path(p).exists()), "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]

# JupyterLab settings of the test server: no autosave (a test never writes a
# notebook of the repo), every cell in the DOM (no windowing), no news popup.
LAB_SETTINGS = {
    "@jupyterlab/docmanager-extension/plugin.jupyterlab-settings": {"autosave": False},
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {
        "fetchNews": "false", "checkForUpdates": False},
    "@jupyterlab/extensionmanager-extension/plugin.jupyterlab-settings": {"enabled": False},
}


def free_port():
    """A free TCP port on 127.0.0.1 (the server binds it a moment later)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """A server process in its own process group, with its log file and base URL."""

    def __init__(self, name, cmd, env, cwd, port, token, log_path):
        self.name, self.cmd, self.port, self.token = name, cmd, port, token
        self.base = f"http://127.0.0.1:{port}"
        self.log_path = Path(log_path)
        self._log = open(self.log_path, "wb")
        self.proc = subprocess.Popen(cmd, env=env, cwd=str(cwd), stdout=self._log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, start_new_session=True)

    def log_tail(self, n=40):
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-n:])
        except OSError:
            return "(no log)"

    def url(self, path, **query):
        q = {"token": self.token} if self.token else {}
        q.update(query)
        sep = "&" if "?" in path else "?"
        return f"{self.base}{path}{sep}" + "&".join(f"{k}={v}" if v is not None else k for k, v in q.items())

    def api(self, method, path, timeout=10.0):
        """A call of the server's REST API with the token; returns the decoded JSON (or None)."""
        req = urllib.request.Request(self.base + path, method=method)
        req.add_header("Authorization", f"token {self.token}")
        with urllib.request.urlopen(req, timeout=timeout) as r:
            body = r.read().decode()
        return json.loads(body) if body else None

    def shutdown_sessions(self):
        """End every notebook session (and its kernel) the tests opened, but those of a shared tab
        (``keep_kernels``, see :func:`chapter12`)."""
        keep = getattr(self, "keep_kernels", set())
        for ses in self.api("GET", "/api/sessions") or []:
            if (ses.get("kernel") or {}).get("id") not in keep:
                self.api("DELETE", f"/api/sessions/{ses['id']}")

    def wait_http(self, path, timeout, with_token=True):
        """Poll ``path`` until it answers 200; fail with the log tail on timeout or early exit."""
        deadline = time.monotonic() + timeout
        last = None
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"{self.name} exited with code {self.proc.returncode} before it answered "
                                   f"{path}.\n--- log ---\n{self.log_tail()}")
            try:
                req = urllib.request.Request(self.url(path) if with_token else self.base + path)
                with urllib.request.urlopen(req, timeout=2) as r:
                    if r.status == 200:
                        return
            except (urllib.error.URLError, ConnectionError, OSError) as exc:
                last = exc
            time.sleep(0.25)
        raise RuntimeError(f"{self.name} did not answer {path} within {timeout:.0f} s (last error: {last}).\n"
                           f"command: {' '.join(self.cmd)}\n--- log ---\n{self.log_tail()}")

    @staticmethod
    def _stat(pid):
        """(ppid, start time) of a process from /proc, or None."""
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            return int(fields[1]), int(fields[19])
        except (OSError, ValueError, IndexError):
            return None

    def descendants(self):
        """(pid, start time) of the processes the server started (kernels run in sessions of their own)."""
        children = {}
        for d in Path("/proc").glob("[0-9]*"):
            st = self._stat(d.name)
            if st:
                children.setdefault(st[0], []).append((int(d.name), st[1]))
        found, todo = [], [self.proc.pid]
        while todo:
            kids = children.get(todo.pop(), [])
            found += kids
            todo += [pid for pid, _ in kids]
        return found

    def stop(self):
        """Stop the server: SIGTERM to its process group (it shuts its kernels down), SIGKILL after
        10 s; then SIGKILL whatever it had started that is still alive (kernels by their PIDs)."""
        started = self.descendants() if self.proc.poll() is None else []
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                pass
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            pass
        for pid, start in started:
            st = self._stat(pid)
            if st and st[1] == start:         # the same process, not a reused PID
                try:
                    os.kill(pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    pass
        self._log.close()


def write_lab_settings(tmp) -> Path:
    """Write :data:`LAB_SETTINGS` into ``tmp/user-settings`` (a Lab server's user settings dir)."""
    settings = tmp / "user-settings"
    for rel, value in LAB_SETTINGS.items():
        p = settings / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(value))
    return settings


def jupyter_env(tmp):
    """Environment with private Jupyter/IPython/matplotlib dirs under ``tmp``."""
    env = dict(os.environ)
    for var, sub in (("JUPYTER_CONFIG_DIR", "config"), ("JUPYTER_DATA_DIR", "data"),
                     ("JUPYTER_RUNTIME_DIR", "runtime"), ("IPYTHONDIR", "ipython"), ("MPLCONFIGDIR", "mpl")):
        p = Path(tmp) / sub
        p.mkdir(parents=True, exist_ok=True)
        env[var] = str(p)
    env.pop("JUPYTER_PATH", None)
    env.pop("JUPYTER_TOKEN", None)
    env["JUPYTER_PLATFORM_DIRS"] = "1"
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONUNBUFFERED"] = "1"
    return env


_OWN_DIRS = {}


def pytest_configure(config):
    """The test process itself (the kernel probe uses jupyter_client) gets private Jupyter dirs, too."""
    tmp = tempfile.mkdtemp(prefix="numphot-e2e-jupyter-")
    _OWN_DIRS["tmp"] = tmp
    for var, sub in (("JUPYTER_CONFIG_DIR", "config"), ("JUPYTER_DATA_DIR", "data"),
                     ("JUPYTER_RUNTIME_DIR", "runtime")):
        os.environ[var] = os.path.join(tmp, sub)


def artifacts_dir():
    """This run's folder for screenshots and logs: ``E2E_ARTIFACTS`` or a fresh temporary folder."""
    if "path" not in _ARTIFACTS:
        if os.environ.get("E2E_ARTIFACTS"):
            path = Path(os.environ["E2E_ARTIFACTS"])
            path.mkdir(parents=True, exist_ok=True)
        else:
            path = Path(tempfile.mkdtemp(prefix="numphot-e2e-"))
        _ARTIFACTS["path"] = path
    return _ARTIFACTS["path"]


def pytest_report_header(config):
    sys.path.insert(0, str(REPO / "tools"))
    from versions import versions

    tested = ", ".join(f"{k} {v}" for k, v in versions().items() if v != "-")
    FACTOR.measure()
    return [f"numphot e2e: screenshots, server logs and console errors go to {artifacts_dir()}",
            f"numphot e2e: tested with {tested}",
            f"numphot e2e: every wait is scaled by the machine factor {FACTOR.describe()}"]


@pytest.fixture(autouse=True)
def machine_factor():
    """Measure how busy the machine is before each test; every wait of the test is scaled by it."""
    FACTOR.measure()
    return FACTOR


@pytest.fixture
def cpu_burners():
    """``with cpu_burners(): ...`` runs the block while busy loops (``while True: pass``, two by default,
    like other work on a shared 2-core machine) run beside the browser; they are stopped by their
    PIDs when the block ends, and at the end of the test whatever it did."""
    started = []

    @contextlib.contextmanager
    def burn(n=2):
        procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"], stdin=subprocess.DEVNULL,
                                  start_new_session=True) for _ in range(n)]
        started.extend(procs)
        try:
            yield procs
        finally:
            _stop(procs)

    def _stop(procs):
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait(timeout=10)

    try:
        yield burn
    finally:
        _stop(started)


#: Widget figures measured in this run (``widget.<case>.<figure>`` -> number), see :func:`record_bench`.
BENCH = {}


def record_bench(case, figures):
    """Keep the figures of one measured case (e.g. ``explorer_lab``) for ``benchmarks/results.json``."""
    for key, value in figures.items():
        BENCH[f"widget.{case}.{key}"] = round(float(value), 2)


def results_path():
    """Where the figures of this run go: ``E2E_RESULTS`` if set, else the run's artifacts folder."""
    env = os.environ.get("E2E_RESULTS")
    return Path(env) if env else artifacts_dir() / "widget-figures.json"


def pytest_sessionfinish(session, exitstatus):
    """Merge this run's widget figures into the results file by key (other keys stay as they are)."""
    if not BENCH:
        return
    path = results_path()
    try:
        data = json.loads(path.read_text()) if path.exists() else {}
    except (OSError, ValueError):
        data = {}
    data.update(BENCH)
    data["widget.measured_at"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    data["widget.load_factor"] = round(FACTOR.load, 2)
    path.write_text(json.dumps(dict(sorted(data.items())), indent=2) + "\n")


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if BENCH:
        terminalreporter.write_line(f"numphot e2e: widget figures of this run (not asserted; the benchmark is "
                                    f"make bench-widgets) written to {results_path()}:")
        for key, value in sorted(BENCH.items()):
            terminalreporter.write_line(f"  {key} = {value}")
    terminalreporter.write_line(f"numphot e2e: waits were scaled by {FACTOR.describe()}")
    terminalreporter.write_line(f"numphot e2e: screenshots, server logs and console errors are in {artifacts_dir()}")


def pytest_unconfigure(config):
    if "tmp" in _OWN_DIRS:
        shutil.rmtree(_OWN_DIRS.pop("tmp"), ignore_errors=True)


@pytest.fixture(scope="session")
def artifacts():
    """This run's directory for screenshots and logs (outside the repo; see ``E2E_ARTIFACTS``)."""
    return artifacts_dir()


@pytest.fixture(scope="session")
def repo_work_dir():
    """``<repo>/artifacts/e2e-work`` (git-ignored) for notebook copies the Lab server must see; removed after."""
    parent_existed = (REPO / "artifacts").exists()
    work = REPO / "artifacts" / "e2e-work"
    work.mkdir(parents=True, exist_ok=True)
    yield work
    shutil.rmtree(work, ignore_errors=True)
    if not parent_existed:
        try:
            (REPO / "artifacts").rmdir()      # only if empty
        except OSError:
            pass


@pytest.fixture(scope="session")
def lab_server(artifacts, tmp_path_factory):
    """JupyterLab on 127.0.0.1:<free port>, root = the repo, random token, private dirs; always stopped."""
    if not (BIN / "jupyter-lab").exists():
        pytest.fail(f"jupyter-lab not found in {BIN}; install the course first (make lab).")
    tmp = tmp_path_factory.mktemp("lab")
    env = jupyter_env(tmp)
    settings = write_lab_settings(tmp)
    port, token = free_port(), secrets.token_hex(24)
    cmd = [str(BIN / "jupyter-lab"), "--no-browser", f"--port={port}", "--ServerApp.ip=127.0.0.1",
           "--ServerApp.port_retries=0", f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={REPO}",
           "--ServerApp.open_browser=False", f"--LabApp.workspaces_dir={tmp / 'workspaces'}",
           f"--LabApp.user_settings_dir={settings}", "--LabApp.expose_app_in_browser=True",
           "--LabApp.extension_manager=readonly"]          # no PyPI queries from the test server
    if hasattr(os, "geteuid") and os.geteuid() == 0:        # e.g. in a CI container
        cmd.append("--allow-root")
    server = Server("JupyterLab", cmd, env, REPO, port, token, artifacts / "jupyterlab.log")
    server.runtime_dir = Path(env["JUPYTER_RUNTIME_DIR"])
    server.env = env
    server.keep_kernels = set()     # kernels of tabs shared by several tests (not shut down after each)
    try:
        server.wait_http("/api/status", seconds(60))
        # the front ends of ipywidgets and ipympl must be served as prebuilt lab extensions
        page = urllib.request.urlopen(server.url("/lab"), timeout=10).read().decode()
        for ext in ("@jupyter-widgets/jupyterlab-manager", "jupyter-matplotlib"):
            if ext not in page:
                pytest.fail(f"JupyterLab does not list the lab extension {ext!r}; is it installed in {BIN.parent}? "
                            f"(`{BIN / 'jupyter'} labextension list`)")
        yield server
    finally:
        server.stop()


@pytest.fixture(scope="session")
def browser():
    """Headless Chromium (Debian's by default, see E2E_CHROMIUM), closed at the end."""
    sync_api = pytest.importorskip("playwright.sync_api", reason="pip install -e '.[e2e]' for the browser tests")
    profile = tempfile.mkdtemp(prefix="numphot-chromium-")
    kwargs = {"headless": True, "args": list(CHROMIUM_ARGS)}
    if CHROMIUM != "playwright":
        if not Path(CHROMIUM).exists():
            pytest.fail(f"no browser at {CHROMIUM}; install Chromium (apt-get install chromium) or set "
                        "E2E_CHROMIUM to its path, or E2E_CHROMIUM=playwright after `playwright install chromium`.")
        kwargs["executable_path"] = CHROMIUM
    pw = sync_api.sync_playwright().start()
    try:
        # a persistent context on a fresh profile dir = Chromium's --user-data-dir
        ctx = pw.chromium.launch_persistent_context(profile, viewport={"width": 1600, "height": 1100},
                                                    device_scale_factor=1, **kwargs)
        yield ctx
        ctx.close()
    finally:
        pw.stop()
        shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture
def page(browser, request, artifacts):
    """A fresh tab; its console errors are collected; a screenshot is saved when the test ends."""
    pg = browser.new_page()
    pg.set_default_timeout(seconds(30) * 1000)
    watch_console(pg)
    pg.after_close = []        # callbacks run after the tab is closed (e.g. shut the kernels down)
    yield pg
    name = request.node.name.replace("/", "_").replace("[", "-").replace("]", "")
    try:
        pg.screenshot(path=str(artifacts / f"{name}-end.png"), full_page=False)
    except Exception:  # noqa: BLE001 - a screenshot must not hide the test's own error
        pass
    (artifacts / f"{name}-console.txt").write_text("\n".join(pg.console_errors))
    pg.close()
    for callback in pg.after_close:
        callback()


def watch_console(pg):
    """Collect the console errors, page errors and failed requests of the tab ``pg`` in ``pg.console_errors``."""
    pg.console_errors = []
    pg.on("console", lambda m: pg.console_errors.append(m.text) if m.type == "error" else None)
    pg.on("pageerror", lambda e: pg.console_errors.append(f"pageerror: {e}"))
    pg.on("requestfailed", lambda r: pg.console_errors.append(f"request failed: {r.url} ({r.failure})"))


CH12 = "notebooks/12-geometric-weights.ipynb"
#: What the tests of the shared chapter-12 tab start from: the starting layout, normal size, a 5 mm step.
_CH12_RESET = ("[explorer.projector.set_trait('value', False), explorer.step.set_trait('value', '5.0'), "
               "explorer.reset()] and 0")


class NotebookTab:
    """A browser tab with a notebook of the test Lab open and run (``page``, ``kernel_id``)."""

    def __init__(self, page, kernel_id):
        self.page, self.kernel_id, self.spoiled = page, kernel_id, False


@pytest.fixture(scope="session")
def _chapter12_tab(browser, lab_server):
    """Chapter 12 opened and run once in a tab of its own, for the tests that need only its explorer (each
    starts from the starting layout, see :func:`chapter12`). A test that spoils it (restarts the kernel) sets
    ``spoiled``; the next test then gets a new tab with the chapter run again."""
    from helpers import lab_state, open_notebook, run_all_cells

    held = {}

    def get():
        tab = held.get("tab")
        if tab is not None and not tab.spoiled and not tab.page.is_closed():
            return tab
        if tab is not None and not tab.page.is_closed():
            tab.page.close()
        pg = browser.new_page()
        pg.set_default_timeout(seconds(30) * 1000)
        watch_console(pg)
        open_notebook(pg, lab_server, CH12)
        run_all_cells(pg, CH12)
        if tab is not None:
            lab_server.keep_kernels.discard(tab.kernel_id)
        tab = held["tab"] = NotebookTab(pg, lab_state(pg)["kernel_id"])
        lab_server.keep_kernels.add(tab.kernel_id)
        return tab

    yield get
    if "tab" in held:
        lab_server.keep_kernels.discard(held["tab"].kernel_id)
        if not held["tab"].page.is_closed():
            held["tab"].page.close()


@pytest.fixture
def chapter12(_chapter12_tab, lab_server, request, artifacts):
    """``tab(viewport)``: the shared tab of chapter 12 (run once per session) in front at ``viewport``, its
    explorer back at the starting layout, normal size and a 5 mm step; a screenshot and the console
    errors of the test go to the artifacts folder when it ends."""
    from helpers import kernel_probe, wait_until

    used = []

    def tab(viewport=(1366, 768)):
        t = _chapter12_tab()
        pg = t.page
        pg.bring_to_front()
        pg.set_viewport_size({"width": viewport[0], "height": viewport[1]})
        probe = kernel_probe(lab_server, t.kernel_id)
        try:
            probe.value(_CH12_RESET)
            wait_until("the explorer to be back at its starting layout",
                       lambda: probe.value("not explorer.stale and explorer.size == 'laptop' "
                                           "and not explorer._coalescer.pending"), seconds(15))
        finally:
            probe.close()
        pg.console_errors.clear()
        used.append(t)
        return t

    yield tab
    name = request.node.name.replace("/", "_").replace("[", "-").replace("]", "")
    for t in used[-1:]:
        if t.page.is_closed():
            continue
        try:
            t.page.screenshot(path=str(artifacts / f"{name}-end.png"), full_page=False)
        except Exception:  # noqa: BLE001 - a screenshot must not hide the test's own error
            pass
        (artifacts / f"{name}-console.txt").write_text("\n".join(t.page.console_errors))


def app_args():
    """The options ``make app`` serves the classroom app with (``APP_ARGS`` of the Makefile)."""
    import re
    import shlex

    m = re.search(r"^APP_ARGS :=((?:.*\\\n)*.*)$", (REPO / "Makefile").read_text(), re.M)
    if not m:
        raise RuntimeError("the Makefile defines no APP_ARGS (the options of make app)")
    return shlex.split(m.group(1).replace("\\\n", " "))


def voila_command(notebook, port, token=None):
    """The Voilà command line of the classroom app: ``make app``'s, on another port."""
    cmd = [str(BIN / "voila"), str(notebook), f"--port={port}", "--Voila.ip=127.0.0.1", "--Voila.port_retries=0",
           "--no-browser", *app_args()]
    if token:
        cmd.append(f"--Voila.token={token}")
    return cmd


@pytest.fixture(scope="session")
def voila_process(artifacts, tmp_path_factory):
    """Voilà serving app/classroom.ipynb on 127.0.0.1:<free port> with a random token, started once per
    run; always stopped. Each visit gets a pre-heated kernel of its own (see :func:`voila_server`)."""
    if not (BIN / "voila").exists():
        pytest.fail(f"voila is not installed in {BIN.parent}; pip install -e '.[e2e]'")
    tmp = tmp_path_factory.mktemp("voila")
    env = jupyter_env(tmp)
    env["JUPYTER_PATH"] = str(REPO / "app" / "share")     # the classroom template (no CDN stylesheets)
    port, token = free_port(), secrets.token_hex(24)
    server = Server("Voila", voila_command(REPO / "app" / "classroom.ipynb", port, token), env, REPO, port,
                    token, artifacts / "voila.log")
    server.runtime_dir = Path(env["JUPYTER_RUNTIME_DIR"])
    server.visited = set()          # connection files of the kernels a visit has had
    try:
        # without the token "/" redirects to the login page: an answer that starts no kernel
        server.wait_http("/", seconds(60), with_token=False)
        import re

        from helpers import wait_until

        wait_until("Voilà to pre-heat a kernel for the app", lambda: "is filled with" in server.log_tail(200),
                   seconds(60), describe=server.log_tail)
        m = re.search(r"Storing connection files in (\S+?)\.?$", server.log_tail(200), re.M)
        server.connection_dir = Path(m.group(1)) if m else server.runtime_dir
        yield server
    finally:
        server.stop()


@pytest.fixture
def voila_server(voila_process):
    """The Voilà server once its pool holds a pre-heated kernel that has run the app and served no page yet
    (as before a class: the next visit gets it); ``app_kernel`` is that kernel's connection file."""
    from helpers import KernelProbe, wait_until

    server = voila_process

    def app_ran():
        for path in server.connection_dir.glob("kernel-*.json"):
            if path in server.visited:
                continue
            probe = KernelProbe(path)
            try:
                if probe.value("'blunder' in globals()", timeout=5):
                    return path
            except Exception:  # noqa: BLE001 - still starting
                pass
            finally:
                probe.close()
        return None

    server.app_kernel = wait_until("the pre-heated kernel to run the app", app_ran, seconds(90),
                                   describe=lambda: server.log_tail(20))
    server.visited.add(server.app_kernel)
    return server
