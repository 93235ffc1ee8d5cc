"""`make lab` as a student meets it: the whole course in the file browser, chapter 00 open.

The server is started by `make lab` itself, with the options a test needs passed in
``LAB_ARGS`` (port, token, no browser, private settings), so the command line is the one
the README gives. Make is told not to reinstall (``-o <venv>/.installed``) and to use
the environment that runs the tests (``VENV=``). The page the test opens first is the one
`make lab` hands to the browser (the server's ``jpserver-file-to-run-*-open.html``).
Then, by clicking only: the file browser's home shows ``notebooks/``, ``exercises/`` and
``solutions/``; a double click opens ``exercises/``, another the first exercise; and the
menu items the README names are in JupyterLab's menus.
"""
from __future__ import annotations

import importlib.util
import os
import re
import secrets
import shlex
import shutil
import sys
from pathlib import Path

import pytest

from conftest import REPO, Server, free_port, jupyter_env, write_lab_settings
from helpers import E2EError, lab_state, seconds, wait_until

VENV = Path(sys.prefix)
EXERCISE = "01-least-squares-refresher.ipynb"


def _readme_menu_paths():
    spec = importlib.util.spec_from_file_location("readme_checks", REPO / "tests" / "test_readme.py")
    checks = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(checks)
    return sorted(set(checks.MENU.findall(checks.README)))


@pytest.fixture(scope="module")
def make_lab(artifacts, tmp_path_factory):
    """`make lab` with LAB_ARGS for a test server; its process group is always stopped."""
    if not shutil.which("make"):
        pytest.skip("make is not installed")
    tmp = tmp_path_factory.mktemp("make-lab")
    env = jupyter_env(tmp)
    settings = write_lab_settings(tmp)
    port, token = free_port(), secrets.token_hex(24)
    lab_args = ["--no-browser", f"--port={port}", "--ServerApp.ip=127.0.0.1", "--ServerApp.port_retries=0",
                f"--IdentityProvider.token={token}", f"--LabApp.workspaces_dir={tmp / 'workspaces'}",
                f"--LabApp.user_settings_dir={settings}", "--LabApp.expose_app_in_browser=True",
                "--LabApp.extension_manager=readonly"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        lab_args.append("--allow-root")
    cmd = ["make", "-s", "-C", str(REPO), "lab", f"VENV={VENV}", "-o", f"{VENV}/.installed",
           "LAB_ARGS=" + shlex.join(lab_args)]
    server = Server("make lab", cmd, env, REPO, port, token, artifacts / "make-lab.log")
    try:
        server.wait_http("/api/status", seconds(90))
        runtime = Path(env["JUPYTER_RUNTIME_DIR"])
        opened = wait_until("the page make lab hands to the browser",
                            lambda: next(iter(runtime.glob("jpserver-file-to-run-*-open.html")), None),
                            seconds(30), describe=server.log_tail)
        server.first_url = re.search(r'url=([^"]+)"', opened.read_text()).group(1)
        yield server
    finally:
        try:
            server.shutdown_sessions()
        except Exception:  # noqa: BLE001 - the server may be gone already
            pass
        server.stop()


def test_the_log_says_the_repository_is_the_root(make_lab):
    assert f"Serving notebooks from local directory: {REPO}" in make_lab.log_tail(200)
    assert make_lab.first_url.startswith(f"{make_lab.base}/lab/tree/notebooks/00-introduction.ipynb?"), \
        make_lab.first_url


def _listing(page):
    return page.locator(".jp-FileBrowser .jp-DirListing-content .jp-DirListing-itemText").all_inner_texts()


def _double_click_item(page, name):
    item = page.locator(".jp-FileBrowser .jp-DirListing-item").filter(
        has=page.locator(".jp-DirListing-itemText", has_text=re.compile(rf"^{re.escape(name)}$")))
    wait_until(f"{name!r} in the file browser", lambda: item.count() == 1, seconds(20),
               describe=lambda: str(_listing(page)))
    item.dblclick()


def test_chapter_00_opens_and_an_exercise_is_two_double_clicks_away(make_lab, page):
    page.goto(make_lab.first_url, wait_until="domcontentloaded", timeout=seconds(90) * 1000)
    wait_until("chapter 00 in the first tab", lambda: (lab_state(page) or {}).get("path")
               == "notebooks/00-introduction.ipynb", seconds(90), describe=lambda: str(lab_state(page)))
    page.locator(".jp-FileBrowser .jp-BreadCrumbs-home").click()          # the top of the course
    wait_until("the three folders of the course at the top of the file browser",
               lambda: {"notebooks", "exercises", "solutions"} <= set(_listing(page)), seconds(20),
               describe=lambda: str(_listing(page)))
    _double_click_item(page, "exercises")
    _double_click_item(page, EXERCISE)
    wait_until(f"exercises/{EXERCISE} in front", lambda: (lab_state(page) or {}).get("path")
               == f"exercises/{EXERCISE}", seconds(90), describe=lambda: str(lab_state(page)))
    title = """() => { const h = window.jupyterapp.shell.currentWidget.node.querySelector('.jp-MarkdownOutput h1');
                       return h ? h.textContent : ''; }"""
    wait_until("the exercise's title", lambda: page.evaluate(title).startswith("Exercise 01"), seconds(30),
               describe=lambda: repr(page.evaluate(title)))


@pytest.fixture(scope="module")
def menu_page(make_lab, browser, artifacts):
    """One tab on the page `make lab` hands to the browser, shared by the menu checks: each opens its
    menu and closes it again with Escape, so the next one finds JupyterLab as it was."""
    pg = browser.new_page()
    pg.set_default_timeout(seconds(30) * 1000)
    pg.goto(make_lab.first_url, wait_until="domcontentloaded", timeout=seconds(90) * 1000)
    wait_until("a notebook in front", lambda: (lab_state(pg) or {}).get("path"), seconds(90))
    yield pg
    pg.close()


@pytest.mark.parametrize("path", _readme_menu_paths())
def test_the_readme_s_menu_items_are_in_jupyterlab_s_menus(menu_page, artifacts, path):
    page = menu_page
    wait_until("no menu open", lambda: page.locator(".lm-Menu:visible").count() == 0, seconds(10))
    try:
        _open_menu_path(page, path)
    finally:
        page.screenshot(path=str(artifacts / f"make-lab-menu-{re.sub(r'[^A-Za-z]+', '-', path)}.png"))
        _close_menus(page)


def _close_menus(page):
    """Close the open menu (and its submenus) of JupyterLab's menu bar, so that the next check finds it closed."""
    page.evaluate("""() => { for (const bar of window.jupyterapp.shell.widgets('menu')) {
        if (bar.activeMenu) bar.activeMenu.close();
        if ('activeIndex' in bar) bar.activeIndex = -1; } }""")


def _open_menu_path(page, path):
    top, *items = [p.strip() for p in path.split(" ▸ ")]
    page.locator(".lm-MenuBar-item", has_text=re.compile(rf"^{re.escape(top)}$")).click()
    for i, label in enumerate(items):
        entry = page.locator(".lm-Menu:visible .lm-Menu-item:not(.lm-mod-hidden)").filter(
            has=page.locator(".lm-Menu-itemLabel", has_text=re.compile(rf"^{re.escape(label)}$")))
        try:
            wait_until(f"{label!r} in the menu {path!r}", lambda e=entry: e.count() >= 1, seconds(10),
                       describe=lambda: str(page.locator(".lm-Menu:visible .lm-Menu-itemLabel").all_inner_texts()))
        except E2EError as err:
            raise E2EError(f"README names *{path}*, which this JupyterLab does not have: {err}") from None
        if i < len(items) - 1:
            entry.first.hover()                                           # open the submenu
