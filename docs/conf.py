"""Sphinx configuration of the web edition of numphot (``make book``).

Sphinx + MyST-NB + sphinx-book-theme (the stack of Jupyter Book 1). Everything
the build needs is installed beforehand (``pip install -e ".[book]"`` and the npm
package ``mathjax`` in ``build/book/vendor``, both done by ``make book``); the
build itself needs no network.

The source folder is the repository itself (``sphinx-build -c docs . OUT``), read
through ``include_patterns`` only, so a page's path in the book is the notebook's
path in the repository, a link written in a chapter as
``[chapter 05](05-model-corrections-and-accuracy.ipynb)`` works in JupyterLab and in
the book alike, and every notebook executes in its own folder, as in ``make test``.
Chapters are discovered, not listed: every ``notebooks/NN-*.ipynb`` is a chapter,
``notebooks/references.md`` is the bibliography when it exists, and
``app/classroom.ipynb`` is shown as a static preview of the classroom app. The front
page is ``docs/index.md``; ``index.html`` at the top of the site leads to it.

Settings (environment variables, all optional)
----------------------------------------------
NUMPHOT_REPOSITORY_URL
    The repository's web address, e.g. ``https://github.com/OWNER/numphot``; it gives
    the "launch on Binder" and repository buttons. Default: ``git remote get-url
    origin`` when that is a GitHub or GitLab address; without one the buttons are left out.
NUMPHOT_REPOSITORY_BRANCH
    Branch Binder starts from (default ``main``).
NUMPHOT_BOOK_BUILD
    Folder of everything generated (default ``build/book``, git-ignored): the site and
    the vendored MathJax. The executed notebooks are in ``build/executed`` (shared with
    ``make test``).
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
REPO = DOCS.parent
BUILD = Path(os.environ.get("NUMPHOT_BOOK_BUILD", REPO / "build" / "book")).resolve()
MATHJAX = BUILD / "vendor" / "node_modules" / "mathjax" / "es5"

sys.path.insert(0, str(DOCS / "_ext"))

# --- the sources: chapters discovered from the repository ----------------------------
CHAPTERS = sorted(p.stem for p in (REPO / "notebooks").glob("[0-9][0-9]-*.ipynb"))
HAS_REFERENCES = (REPO / "notebooks" / "references.md").exists()
HAS_APP = (REPO / "app" / "classroom.ipynb").exists()

# --- where the book links to: one place ---------------------------------------------
def _repository_url():
    url = os.environ.get("NUMPHOT_REPOSITORY_URL", "").strip()
    if not url:
        try:
            url = subprocess.run(["git", "-C", str(REPO), "remote", "get-url", "origin"], capture_output=True,
                                 text=True, timeout=10, check=True).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""
    m = re.match(r"^(?:git@|ssh://git@)(github\.com|gitlab\.com)[:/](.+?)(?:\.git)?/?$", url)
    if m:
        url = f"https://{m.group(1)}/{m.group(2)}"
    url = re.sub(r"\.git/?$", "", url).rstrip("/")
    return url if re.match(r"^https://(github|gitlab)\.com/[^/]+/[^/]+$", url) else ""


repository_url = _repository_url()
repository_branch = os.environ.get("NUMPHOT_REPOSITORY_BRANCH", "main").strip() or "main"

# --- project -------------------------------------------------------------------------
project = "numphot — numerical photogrammetry, executable"
author = "numphot contributors"
copyright = "numphot contributors, MIT license"
language = "en"
root_doc = "docs/index"

extensions = ["myst_nb", "numphot_book"]
include_patterns = ["docs/index.md", "notebooks/[0-9][0-9]-*.ipynb", "notebooks/references.md", "app/classroom.ipynb"]
exclude_patterns = [".venv", "build", "**/.ipynb_checkpoints", "docs/_*"]

# --- MyST and notebook execution -----------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
myst_dmath_double_inline = True

# Every notebook runs once, through tools/executed_notebooks.py (the numphot_book extension hands
# Sphinx the executed notebook in place of the stored one): the run is shared with `make test`,
# which executes the chapters the same way, and kept in build/executed/ until the notebook, the
# library or the kernels' start-up file changes. The kernels' start-up file
# (docs/_kernel/static_widgets.py) adds the static picture to every displayed widget; a failing
# cell fails the book. MyST-NB itself executes nothing.
nb_execution_mode = "off"
nb_merge_streams = True
# Widgets: no live view on a static page (it would need a kernel and a CDN); the
# picture made by the kernel start-up file (text/html) is shown instead.
nb_mime_priority_overrides = [("html", "application/vnd.jupyter.widget-view+json", None)]
nb_ipywidgets_js = {}

# --- math without a CDN: MathJax 3 from the npm package, copied into _static ---------
if not (MATHJAX / "tex-chtml.js").exists():
    raise RuntimeError(
        f"MathJax is not installed in {MATHJAX.parent}. Run `make book` (it installs the npm package "
        f"`mathjax` there), or: npm install --prefix {BUILD / 'vendor'} mathjax@3")
mathjax_path = "mathjax/tex-chtml.js"

# --- HTML ----------------------------------------------------------------------------
html_theme = "sphinx_book_theme"
html_title = "numphot"
html_static_path = ["_static"]
html_css_files = ["numphot-book.css"]
html_favicon = "_static/favicon.svg"      # else the browser asks for /favicon.ico (a 404)
html_context = {"default_mode": "light"}   # the theme logs an error when no mode is stored yet
html_last_updated_fmt = None
html_copy_source = True
html_sourcelink_suffix = ""
html_show_sourcelink = False
html_theme_options = {
    "path_to_docs": "",                 # the source folder is the repository
    "repository_url": repository_url,
    "repository_branch": repository_branch,
    "use_download_button": True,        # the .ipynb (without outputs) and the page as PDF
    "use_repository_button": bool(repository_url),
    "use_source_button": False,
    "use_issues_button": False,
    "use_edit_page_button": False,
    "launch_buttons": {"binderhub_url": "https://mybinder.org", "notebook_interface": "jupyterlab"}
    if repository_url else {},
    "show_toc_level": 2,
    "navigation_with_keys": False,
}

numphot_chapters = CHAPTERS
numphot_has_references = HAS_REFERENCES
numphot_has_app = HAS_APP
numphot_mathjax_dir = str(MATHJAX)
