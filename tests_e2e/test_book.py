"""The web edition in a real browser: every page of the book as a reader gets it.

The book is built first (``make book`` via ``book_server.ensure_book``; a few seconds
when it is up to date), then served by a static server on 127.0.0.1 and opened in
headless Chromium (the same binary and flags as the other browser tests). For the
front page, every chapter (discovered from ``notebooks/NN-*.ipynb``, as the book
discovers them) and the classroom preview it checks

* the title is the notebook's title;
* at least one figure image is rendered and loaded (``naturalWidth > 0``);
* math is typeset by the vendored MathJax (``mjx-container`` elements);
* no console error, no failed or 4xx/5xx response, and no request to any host but
  127.0.0.1 -- every request is routed, recorded, and anything off the host is aborted;
* a "download this notebook" link that serves the ``.ipynb``;
* the learning objectives come first when the chapter has them (its second cell).

and, for the site as a whole, that every relative link resolves, that the search
finds chapter 07 for Molnár's equation number "(1.21)", that widgets are shown as
pictures with a note, and that the Binder button follows the one repository setting.

Run: ``make book`` then ``pytest tests_e2e/test_book.py -v`` (``make e2e`` runs it with
the other browser tests; it builds the book itself if needed).
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from book_server import REPO, StaticServer, ensure_book  # noqa: E402

playwright_api = pytest.importorskip("playwright.sync_api", reason="pip install -e '.[e2e]' (Playwright)")

CHROMIUM = os.environ.get("E2E_CHROMIUM") or next(
    (p for p in ("/usr/bin/chromium", shutil.which("chromium"), shutil.which("chromium-browser"),
                 shutil.which("google-chrome")) if p and Path(p).exists()), "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]
#: Any http(s) or ws(s) URL whose host is not 127.0.0.1.
OFF_HOST = re.compile(r"^(?:https?|wss?)://(?!127\.0\.0\.1(?:[:/?#]|$))", re.I)
TIMEOUT_MS = int(30_000 * float(os.environ.get("E2E_TIMEOUT", "1")))
ARTIFACTS = Path(os.environ.get("E2E_ARTIFACTS", "/tmp/numphot-e2e")) / "book"

CHAPTERS = sorted((REPO / "notebooks").glob("[0-9][0-9]-*.ipynb"))
APP = REPO / "app" / "classroom.ipynb"
NOTEBOOKS = CHAPTERS + ([APP] if APP.exists() else [])


def notebook_title(path):
    """The first ``# `` heading of the notebook, without math and markup."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    for cell in nb["cells"]:
        if cell["cell_type"] == "markdown":
            for line in "".join(cell["source"]).splitlines():
                if line.startswith("# "):
                    return plain(line[2:])
    raise AssertionError(f"{path.name} has no '# ' title in a markdown cell")


def plain(text):
    """Text without math, emphasis and typographic quotes (Sphinx's smartquotes)."""
    text = text.translate(str.maketrans("‘’“”", "''\"\""))
    text = re.sub(r"\$[^$]*\$", " ", text)
    text = re.sub(r"[*`]", "", text)
    return " ".join(text.split())


def has_objectives(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    cells = nb["cells"]
    return (len(cells) > 1 and cells[1]["cell_type"] == "markdown"
            and "".join(cells[1]["source"]).lstrip().startswith("## Learning objectives"))


def page_of(nb_path):
    return nb_path.relative_to(REPO).with_suffix(".html").as_posix()


# --- fixtures -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def site():
    return ensure_book()


@pytest.fixture(scope="module")
def server(site):
    with StaticServer(site) as s:
        yield s


@pytest.fixture(scope="module")
def book_browser():
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    if CHROMIUM == "playwright":
        launch = {}
    else:
        if not Path(CHROMIUM).exists():
            pytest.fail(f"no Chromium at {CHROMIUM}: apt-get install chromium, or set E2E_CHROMIUM")
        launch = {"executable_path": CHROMIUM}
    with playwright_api.sync_playwright() as p:
        browser = p.chromium.launch(headless=True, args=CHROMIUM_ARGS, **launch)
        try:
            yield browser
        finally:
            browser.close()


class Visit:
    """A browser page that records console errors, bad responses and every request's host."""

    def __init__(self, browser):
        self.context = browser.new_context(viewport={"width": 1280, "height": 900}, service_workers="block")
        self.off_host, self.errors, self.bad = [], [], []
        # only requests off 127.0.0.1 are routed (matched by the browser, so the others do not wait for Python)
        self.context.route(OFF_HOST, self._abort_off_host)
        self.page = self.context.new_page()
        self.page.set_default_timeout(TIMEOUT_MS)
        self.page.on("console", lambda m: self.errors.append(f"console.{m.type}: {m.text}") if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(f"page error: {e}"))
        self.page.on("requestfailed", lambda r: self.bad.append(f"failed: {r.url} ({r.failure})"))
        self.page.on("response", lambda r: self.bad.append(f"HTTP {r.status}: {r.url}") if r.status >= 400 else None)

    def _abort_off_host(self, route):
        url = route.request.url
        if urlparse(url).scheme in ("http", "https", "ws", "wss") and urlparse(url).hostname != "127.0.0.1":
            self.off_host.append(url)
            route.abort("blockedbyclient")
        else:
            route.continue_()

    def close(self):
        self.context.close()

    def check_clean(self, what):
        assert not self.off_host, f"{what}: requests off 127.0.0.1: {self.off_host}"
        assert not self.errors, f"{what}: console errors: {self.errors}"
        assert not self.bad, f"{what}: failed requests: {self.bad}"


@pytest.fixture
def visit(book_browser):
    v = Visit(book_browser)
    yield v
    v.close()


LOADED_FIGURES = """() => [...document.querySelectorAll('main img, article img')]
    .filter(i => i.complete && i.naturalWidth > 0).length"""
TITLE = """() => { const h = document.querySelector('article section h1'); if (!h) return null;
    const c = h.cloneNode(true); c.querySelectorAll('mjx-container, a.headerlink, .headerlink').forEach(e => e.remove());
    return c.textContent.replace(/\\s+/g, ' ').trim(); }"""


def open_page(visit, server, path):
    visit.page.goto(server.url(path), wait_until="load")
    # MathJax typesets after load: wait until it has finished (its startup promise)
    visit.page.wait_for_function(
        "() => window.MathJax && MathJax.startup && MathJax.startup.promise"
        " && (MathJax.startup.promise.then(() => window.__typeset = true), window.__typeset === true)")
    visit.page.wait_for_load_state("networkidle")


# --- every page -------------------------------------------------------------------------
@pytest.mark.parametrize("nb", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_chapter_page(visit, server, site, nb):
    path = page_of(nb)
    assert (site / path).exists(), f"{path} was not built: is {nb.name} a page of the book?"
    open_page(visit, server, path)
    page = visit.page
    try:
        title = page.evaluate(TITLE)
        assert title is not None and plain(title) == notebook_title(nb), f"{path}: title {title!r}"
        assert page.title().startswith(title[:20]), f"{path}: <title> {page.title()!r}"
        assert page.evaluate(LOADED_FIGURES) >= 1, f"{path}: no figure image loaded"
        assert page.locator("mjx-container").count() >= 1, f"{path}: no math typeset by MathJax"
        # download this notebook: a link to the .ipynb that the server delivers as a notebook
        link = page.locator(f'a[href$="{nb.name}"]').first
        assert link.count() == 1, f"{path}: no download link for {nb.name}"
        href = link.get_attribute("href")
        body = page.request.get(server.url(urlparse(page.url).path.rsplit("/", 1)[0] + "/" + href)
                                if not href.startswith("/") else server.url(href))
        assert body.ok and json.loads(body.text())["cells"], f"{path}: download link {href} does not give the notebook"
        if has_objectives(nb):
            first_h2 = page.locator("main section section h2, article section section h2").first.inner_text()
            assert first_h2.startswith("Learning objectives"), f"{path}: the first section is {first_h2!r}"
        visit.check_clean(path)
    finally:
        page.screenshot(path=str(ARTIFACTS / (nb.stem + ".png")))


def test_front_page(visit, server, site):
    open_page(visit, server, "index.html")                # leads to docs/index.html
    page = visit.page
    assert page.url.endswith("/docs/index.html"), page.url
    assert "numphot" in page.evaluate(TITLE)
    assert page.locator("mjx-container").count() >= 1
    toc = [a.get_attribute("href") for a in page.locator("main a.reference.internal, article a.reference.internal").all()]
    for nb in NOTEBOOKS:
        assert any(h and h.split("#")[0].endswith(page_of(nb)) for h in toc), f"front page does not list {nb.name}"
    refs = REPO / "notebooks" / "references.md"
    if refs.exists():
        assert any(h and "notebooks/references.html" in h for h in toc), "front page does not list the bibliography"
    visit.check_clean("index.html")


def test_search_finds_equation_number(visit, server):
    """Molnár's (1.21) is derived in chapter 07: the offline search must put it first."""
    visit.page.goto(server.url("search.html?q=%281.21%29"), wait_until="load")
    visit.page.wait_for_selector("#search-results .search-summary")
    visit.page.wait_for_function("() => !document.querySelector('#search-results .search-summary').textContent.includes('Preparing')")
    hits = visit.page.eval_on_selector_all("#search-results ul.search li a",
                                           "els => els.map(e => e.getAttribute('href'))")
    assert hits, "search for (1.21) found nothing"
    assert "07-normal-stereogram-orientation" in hits[0], f"search for (1.21): {hits[:5]}"
    visit.check_clean("search.html")


def test_widgets_are_pictures_with_a_note(visit, server, site):
    """The classroom app is a page of widgets only: each one is a loaded picture and says where it is live."""
    if not APP.exists():
        pytest.skip("no app/classroom.ipynb")
    open_page(visit, server, page_of(APP))
    blocks = visit.page.locator(".numphot-widget-static")
    assert blocks.count() >= 1, "no static widget picture on the classroom page"
    for i in range(blocks.count()):
        block = blocks.nth(i)
        assert "live" in block.locator(".numphot-widget-note").inner_text()
        assert block.evaluate("b => [...b.querySelectorAll('img')].filter(i => i.naturalWidth > 0).length") >= 1
    visit.check_clean(page_of(APP))


@pytest.mark.parametrize("chapter, layout, heat_map", [("12-geometric-weights", "D", True),
                                                      ("13-error-absorption-and-scaled-residuals", "E", False)])
def test_widget_pictures_show_every_row_and_point(visit, server, site, chapter, layout, heat_map):
    """The chapters' widget pictures show the whole heat map (a row of numbers per point) and every point."""
    sys.path.insert(0, str(REPO / "lib"))
    from numphot.layouts import molnar

    n = len(molnar(layout)[0])
    open_page(visit, server, page_of(REPO / "notebooks" / f"{chapter}.ipynb"))
    drawn = visit.page.locator(".numphot-widget-static img.numphot-widget-figure").evaluate_all(
        "els => els.map(e => ({points: e.dataset.points, rows: e.dataset.rows, loaded: e.naturalWidth > 0}))")
    assert drawn and all(d["loaded"] for d in drawn), f"{chapter}: widget pictures not loaded: {drawn}"
    assert any(d["points"] == str(n) for d in drawn), f"{chapter}: no picture shows all {n} points of {layout}: {drawn}"
    if heat_map:
        assert any(d["rows"] == str(n) for d in drawn), f"{chapter}: the heat map does not show {n} rows: {drawn}"


def test_widget_picture_without_a_browser():
    """The kernel start-up file pictures a widget tree: a bqplot figure redrawn, controls with their values."""
    bq = pytest.importorskip("bqplot", reason="bqplot is not installed (the widgets do not use it yet)")
    import ipywidgets as w
    import numpy as np

    sys.path.insert(0, str(REPO / "docs" / "_kernel"))
    import static_widgets

    sx, sy = bq.LinearScale(min=-100, max=100), bq.LinearScale(min=-100, max=100)
    points = bq.Scatter(x=np.array([-90.0, 0, 90]), y=np.array([90.0, 0, -90]), names=["1010", "1030", "1050"],
                        scales={"x": sx, "y": sy})
    fig = bq.Figure(marks=[points], axes=[bq.Axis(scale=sx, label="x (mm)"),
                                          bq.Axis(scale=sy, side="left", label="y (mm)")])
    tree = w.VBox([fig, w.FloatSlider(description="step", value=2.5), w.Button(description="reset")])
    html = static_widgets.snapshot(tree)
    assert html.count("data:image/png;base64,") == 1, "the bqplot figure is not pictured"
    assert "step" in html and "2.5" in html and "reset" in html
    assert "drawn in the browser" not in html


# --- the site as files --------------------------------------------------------------------
class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for key in ("href", "src"):
            if a.get(key) and tag in ("a", "img", "script", "link"):
                self.links.append(a[key])


def test_every_relative_link_resolves(site):
    """Cross-links between chapters, to the bibliography, to images and scripts: all exist in the site."""
    broken = []
    for html in site.rglob("*.html"):
        if "_static" in html.relative_to(site).parts:    # theme templates copied as they are
            continue
        parser = _Links()
        parser.feed(html.read_text(encoding="utf-8"))
        for link in parser.links:
            target = unquote(link.split("#", 1)[0].split("?", 1)[0])
            if not target or re.match(r"^[a-z][a-z0-9+.-]*:", target):
                continue
            if not (html.parent / target).resolve().exists():
                broken.append(f"{html.relative_to(site)} -> {link}")
    assert not broken, "broken links:\n" + "\n".join(broken[:30])


def test_binder_button_follows_the_repository_setting(site, tmp_path):
    """One setting (NUMPHOT_REPOSITORY_URL, else the git remote) gives the Binder link of every chapter."""
    chapter = CHAPTERS[0]
    out = tmp_path / "html"
    env = {**os.environ, "NUMPHOT_REPOSITORY_URL": "https://github.com/numphot-course/numphot.git",
           "NUMPHOT_REPOSITORY_BRANCH": "main"}
    # same execution cache as `make book`, so nothing is executed again; only the front page and
    # the one chapter are written (the links to the other chapters dangle: no -W here)
    env.setdefault("NUMPHOT_BOOK_BUILD", str(REPO / "build" / "book"))
    only = f"include_patterns=docs/index.md,notebooks/{chapter.name}"
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", "-c", "docs", "-D", only, ".", str(out)],
                          cwd=REPO, env=env, capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, proc.stderr[-3000:]
    page = (out / page_of(chapter)).read_text(encoding="utf-8")
    expected = ("https://mybinder.org/v2/gh/numphot-course/numphot/main?urlpath=lab/tree/"
                f"notebooks/{chapter.name}")
    assert expected in page.replace("&amp;", "&"), "no Binder link " + expected
