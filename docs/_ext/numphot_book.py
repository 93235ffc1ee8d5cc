"""Sphinx glue of the numphot web edition (loaded by docs/conf.py).

* writes the table of contents of the front page from the chapters found in
  ``notebooks/`` (``{numphot-chapters}`` in ``docs/index.md``) and an ``index.html`` at the top of
  the site that leads to it, the bibliography when
  it exists and the preview of the classroom app -- no chapter is listed by hand;
* copies the parts of the vendored MathJax 3 the pages use into ``_static/mathjax``;
* turns a link from a chapter to a repository file that is not a page of the book
  (an exercise, a solution, the README) into a link to that file in the repository
  when its address is configured, else into plain text -- it is never a broken link;
* makes the papers' equation and table numbers searchable: the search index and the
  search box keep ``1.21``, ``(2.18)``, ``IV.15`` or ``2.2.3.1.2`` as one word
  (Sphinx's English splitter would cut them into ``1`` and ``21``, and drop both);
* hands Sphinx every notebook as executed once by ``tools/executed_notebooks.py`` (the run that
  ``make test`` shares; MyST-NB executes nothing itself). The runs keep no widget state: with
  no widget JavaScript on a static page it would only add weight (half a megabyte in chapter
  02); the widgets are shown as the pictures ``docs/_kernel/static_widgets.py`` makes.
"""
from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

import nbformat

from docutils import nodes
from sphinx import addnodes
from sphinx.transforms.post_transforms import SphinxPostTransform
from sphinx.search.en import SearchEnglish

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from executed_notebooks import executed  # noqa: E402  (the runs make test shares)

MARKER = "{numphot-chapters}"
# What the pages load from MathJax 3 (tex-chtml): the component, the TeX extensions it
# loads on demand, the CommonHTML output with its woff2 fonts, the menu and assistive MathML.
MATHJAX_PARTS = ["tex-chtml.js", "input", "output/chtml.js", "output/chtml", "a11y", "ui", "adaptors"]


# An equation/table number of the papers: 1.21, 2.2.3.1.2, IV.15 -- not a decimal such as 0.523.
EQUATION_NUMBER = r"(?<![\w.])(?:[1-9][0-9]?|[IVXivx]+)(?:\.[0-9]{1,2})+(?!\w|\.[0-9])"
# The same in JavaScript (Unicode classes for \w, as in Sphinx's own splitter).
_W = r"[\p{Letter}\p{Number}_]"
_EQUATION_NUMBER_JS = EQUATION_NUMBER.replace(r"[\w.]", _W[:-1] + ".]").replace(r"\w", _W)


class SearchEnglishEquations(SearchEnglish):
    """English search that keeps the papers' equation numbers as single words."""

    _word_re = re.compile(EQUATION_NUMBER + r"|\w+")
    js_splitter_code = (
        "var splitQuery = (query) => {\n"
        "  const eq = /" + _EQUATION_NUMBER_JS + "/gu;\n"
        "  const numbers = query.match(eq) || [];\n"
        r"  const words = query.replace(eq, ' ').split(/[^\p{Letter}\p{Number}_\p{Emoji_Presentation}]+/gu);" "\n"
        "  return numbers.concat(words).filter((term) => term);\n"
        "};\n"
    )


def _toctree(app):
    cfg = app.config
    lines = ["```{toctree}", ":maxdepth: 1", ":caption: Chapters", ""]
    lines += [f"/notebooks/{stem}" for stem in cfg.numphot_chapters]
    lines += ["```", ""]
    extra = []
    if cfg.numphot_has_references:
        extra.append("/notebooks/references")
    if cfg.numphot_has_app:
        extra.append("/app/classroom")
    if extra:
        lines += ["```{toctree}", ":maxdepth: 1", ":caption: More", ""] + extra + ["```", ""]
    return "\n".join(lines)


HTML_ANCHOR = re.compile(r'^<a id="([A-Za-z0-9_-]+)"></a>[ \t]*$', re.M)


def on_source_read(app, docname, source):
    path = Path(app.env.doc2path(docname))
    if path.suffix == ".ipynb":
        # the notebook as one run from a fresh kernel left it (a failing cell raises: the build fails)
        source[0] = nbformat.writes(executed(path))
        return
    if docname == app.config.root_doc and MARKER in source[0]:
        source[0] = source[0].replace(MARKER, _toctree(app))
    if docname.endswith(".md") or app.env.doc2path(docname).suffix == ".md":
        # `<a id="key"></a>` anchors (the bibliography's) work on GitHub and in JupyterLab;
        # for MyST they become targets ``(key)=``, so that links like references.md#key resolve
        source[0] = HTML_ANCHOR.sub(r"(\1)=", source[0])


def copy_mathjax(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    src = Path(app.config.numphot_mathjax_dir)
    dst = Path(app.outdir) / "_static" / "mathjax"
    for part in MATHJAX_PARTS:
        s, d = src / part, dst / part
        d.parent.mkdir(parents=True, exist_ok=True)
        if s.is_dir():
            shutil.copytree(s, d, dirs_exist_ok=True)
        else:
            shutil.copy2(s, d)


class RepositoryLinks(SphinxPostTransform):
    """Links from a page to repository files that are not pages of the book.

    A chapter may point to its exercise (``../exercises/05-....ipynb``), to the README or
    to the library; in JupyterLab those links open the file. In the book they become
    links to the file in the repository when its address is configured, else plain
    text. Runs just before MyST's resolver, which would warn (and so fail the build).
    """

    default_priority = 8          # MyST's MystReferenceResolver is 9
    formats = ("html",)

    def run(self, **kwargs):
        repo = Path(self.app.srcdir).resolve()            # the source folder is the repository
        for node in list(self.document.findall(addnodes.pending_xref)):
            if node.get("reftype") != "myst":
                continue
            target = node.get("reftarget", "")
            if node.get("refdomain") == "doc":
                if target in self.env.all_docs:
                    continue
                found = [p for p in (repo / target).parent.glob(Path(target).name + ".*")
                         if p.suffix in (".ipynb", ".md", ".rst")] if target else []
                path = found[0] if found else None
            else:
                target = target.split("#", 1)[0]
                if not target or "://" in target or target.startswith("#"):
                    continue
                doc = Path(self.env.doc2path(node.get("refdoc", self.env.docname))).resolve()
                path = (doc.parent / target).resolve()
                if not path.exists():
                    continue
            if path is None or not path.is_relative_to(repo):
                continue
            contnode = node[0].deepcopy() if node.children else nodes.literal(target, target)
            url = self.config.html_theme_options.get("repository_url")
            if url:
                branch = self.config.html_theme_options.get("repository_branch") or "main"
                kind = "tree" if path.is_dir() else "blob"
                ref = nodes.reference("", "", internal=False,
                                      refuri=f"{url}/{kind}/{branch}/{path.relative_to(repo).as_posix()}")
                ref += contnode
                node.replace_self(ref)
            else:
                node.replace_self(contnode)


def write_root_index(app, exception):
    """``index.html`` at the top of the site: the front page lives at docs/index.html."""
    if exception is not None or app.builder.format != "html":
        return
    target = app.builder.get_target_uri(app.config.root_doc)
    (Path(app.outdir) / "index.html").write_text(
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>numphot</title>'
        f'<meta http-equiv="refresh" content="0; url={target}"><link rel="canonical" href="{target}"></head>'
        f'<body><p><a href="{target}">numphot — the web edition</a></p></body></html>\n', encoding="utf-8")


def setup(app):
    app.add_search_language(SearchEnglishEquations)
    app.add_config_value("numphot_chapters", [], "env")
    app.add_config_value("numphot_has_references", False, "env")
    app.add_config_value("numphot_has_app", False, "env")
    app.add_config_value("numphot_mathjax_dir", "", "env")
    app.connect("source-read", on_source_read)
    app.connect("build-finished", copy_mathjax)
    app.add_post_transform(RepositoryLinks)
    app.connect("build-finished", write_root_index)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1", "env_version": 4}
