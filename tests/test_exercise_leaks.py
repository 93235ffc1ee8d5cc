"""No chapter answers its exercise: expected values are not in the chapter's output or text.

Each exercise ``NN`` asks for the chapter's method on other data (another seed, layout or
camera). This test takes every chapter ``notebooks/NN-*.ipynb`` (01 to 16) as executed once
(``tests/_executed.py``, shared with the prose tests and the web edition; a module fixture) and
looks for every expected value of the tasks ``NN.k`` in

* the chapter's outputs (streams and ``text/plain``, ``text/markdown``, ``text/html``) and its
  markdown cells, and
* the exercise's own text (``exercises/NN-*.ipynb``: task titles, prose, setup and check cells).

How a value is looked for, and what counts as trivial (never looked for):

* a number is written at the usual precisions (2 to 6 decimals, 3 to 6 significant digits,
  also its absolute value) and searched as a whole token (not inside a longer number); a
  spelling with fewer than three significant digits (``0.25``, ``6.0``, ``1``) says nothing about
  the answer and is skipped, as are whole numbers below 10 (counts, ranks, indices) -- the
  chapters print 0, 1, 2, 5 everywhere;
* an array leaks when at least half of its distinct non-trivial entries (and at least two) are
  in sight; a scalar when it is;
* a name (``"2010"``, ``"hyperboloids"``) leaks when an output line that holds it is marked as the
  answer (``<--``, ``←``) or when the chapter prints it as the result of a list or a dict;
* a list of element names (``["dkappa", "dphi"]``) leaks when one sentence of the chapter's
  markdown names exactly those elements (in code or LaTeX spelling, ``dkappa`` or ``d\\kappa``)
  and no other element.
"""
from __future__ import annotations

import html as htmllib
import math
import re
from functools import cache
from pathlib import Path

import numpy as np
import pytest

nbformat = pytest.importorskip("nbformat")

ROOT = Path(__file__).resolve().parent.parent
NUMBERS = [f"{k:02d}" for k in range(1, 17)]

#: the five elements of a relative orientation, with their spellings in prose and LaTeX
ELEMENT_SPELLINGS = {
    "dby": ("dby", r"db_y", "db_{y", "dbʏ"),
    "dbz": ("dbz", r"db_z", "db_{z"),
    "dkappa": ("dkappa", r"d\kappa", "dκ", "δκ", r"\delta\kappa"),
    "dphi": ("dphi", r"d\varphi", r"d\phi", "dφ", "δφ", r"\delta\varphi", r"\delta\phi"),
    "domega": ("domega", r"d\omega", "dω", "δω", r"\delta\omega"),
}
MARKERS = ("<--", "\u2190")


def _chapter(number: str) -> Path:
    (path,) = sorted((ROOT / "notebooks").glob(f"{number}-*.ipynb"))
    return path


def _exercise(number: str) -> Path:
    (path,) = sorted((ROOT / "exercises").glob(f"{number}-*.ipynb"))
    return path


def _source(cell) -> str:
    src = cell.get("source", "")
    return "".join(src) if isinstance(src, list) else src


def _html_text(html: str) -> str:
    """An HTML output as text, one table row a line (so a row's marker and name share a line)."""
    html = re.sub(r"(?i)</tr>|<br\s*/?>|</p>", "\n", html)
    return htmllib.unescape(re.sub(r"<[^>]+>", " ", html))


def _outputs_text(nb) -> str:
    parts = []
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            if "text" in out:
                parts.append(_source({"source": out["text"]}))
            for mime in ("text/plain", "text/markdown", "text/html"):
                if mime in out.get("data", {}):
                    text = _source({"source": out["data"][mime]})
                    parts.append(_html_text(text) if mime == "text/html" else text)
    return "\n".join(parts)


@pytest.fixture(scope="module")
def chapters():
    """{NN: (markdown text, output text)} of the executed chapters (one run each, shared with the prose tests)."""
    from _executed import executed

    out = {}
    for number in reversed(NUMBERS):     # the prose tests run them from the first chapter on
        nb = executed(_chapter(number))
        markdown = "\n".join(_source(c) for c in nb.cells if c.cell_type == "markdown")
        out[number] = (markdown, _outputs_text(nb))
    return out


@cache
def _specs(task_id: str) -> dict:
    from numphot.checks import _core
    from numphot.checks.tasks import load_all

    load_all()
    get = getattr(_core, "expected_values", None) or _core._expected_values
    return get(task_id)


def _task_ids(number: str) -> list[str]:
    from numphot.checks import _core
    from numphot.checks.tasks import load_all

    load_all()
    return [t for t in sorted(_core._TASKS) if t.startswith(number + ".")]


def _significant(s: str) -> int:
    """Significant digits of a spelling: ``0.0123`` has 3, ``0.500`` only 1 (its zeros say nothing)."""
    digits = s.lstrip("-").replace(".", "").lstrip("0")
    return len(digits.rstrip("0")) if "." in s else len(digits)


def _whole(v: float) -> bool:
    return abs(v - round(v)) <= 1e-9 * max(1.0, abs(v))


def spellings(value: float) -> set[str]:
    """The ways a cell would print ``value``; only those that say something about it.

    >>> sorted(spellings(0.0123456))[:3]
    ['0.0123', '0.01235', '0.012346']
    >>> spellings(6.0), spellings(2.0), spellings(0.25), spellings(-0.9999999999)
    (set(), set(), set(), set())
    >>> spellings(1537.0)
    {'1537'}
    """
    a = abs(float(value))
    if not math.isfinite(a):
        return set()
    if _whole(a):
        return {str(int(round(a)))} if a >= 10 else set()
    out = {f"{a:.{k}f}" for k in range(2, 7)} | {f"{a:.{k}g}" for k in range(3, 7)}
    return {s for s in out if "." in s and "e" not in s and _significant(s) >= 3}


def _found(s: str, text: str) -> bool:
    """``s`` as a whole token of ``text``.

    A whole number in parentheses is an equation, ``(14)``, and one in a subscript a point,
    ``p_{13}``: neither is a value.
    """
    pattern = rf"(?<![\d.]){re.escape(s)}(?![\d])"
    if "." not in s:
        pattern = rf"(?<![\d.(_{{]){re.escape(s)}(?![\d)}}])"
    return re.search(pattern, text) is not None


def numbers_in_sight(spec, text: str) -> list[str]:
    """The spellings of a numeric expected value found in ``text`` ([] if none, or not enough).

    Whole-number entries of an array are data (a base of 90 mm), not results, and are skipped.
    """
    if spec.kind not in ("number", "array", "int", "index") or callable(spec.value):
        return []
    try:
        values = np.unique(np.abs(np.asarray(spec.value, dtype=float).ravel()))
    except (TypeError, ValueError):
        return []
    hits, candidates = [], 0
    for v in values:
        if spec.kind == "array" and _whole(v):
            continue
        ss = spellings(v)
        if not ss:
            continue
        candidates += 1
        seen = sorted(s for s in ss if _found(s, text))
        if seen:
            hits.append(seen[0])
    if spec.kind == "number" and values.size == 1:
        hits += fractions_in_sight(float(values[0]), text)
        candidates = max(candidates, 1)
    if candidates == 0 or not hits:
        return []
    if candidates == 1 or (len(hits) >= 2 and 2 * len(hits) >= candidates):
        return hits
    return []


def fractions_in_sight(value: float, text: str) -> list[str]:
    """A rate written as a count, ``"4 of 10"`` for 0.4 (n from 3 to 100)."""
    if not 0 < value < 1:
        return []
    out = []
    for m in re.finditer(r"(?<![\d.])(\d{1,3}) (?:of|in|out of) (\d{1,3})(?![\d.])", text):
        k, n = int(m.group(1)), int(m.group(2))
        if 3 <= n <= 100 and 0 < k < n and abs(k / n - value) <= 1e-9:
            out.append(m.group(0))
    return sorted(set(out))


def names_in_sight(spec, markdown: str, outputs: str) -> str:
    """Why a name or a list of names is answered by the chapter ("" if it is not)."""
    if spec.kind == "name":
        value = str(spec.value)
        for line in outputs.splitlines():
            if any(m in line for m in MARKERS) and re.search(rf"(?<!\w){re.escape(value)}(?!\w)", line):
                return f"an output line marks {value!r}: {line.strip()[:80]!r}"
        return ""
    if spec.kind != "names":
        return ""
    wanted = set(spec.value)
    if f"{sorted(wanted)!r}" in outputs or f"{list(spec.value)!r}" in outputs:
        return f"the chapter prints the list {list(spec.value)!r}"
    if not wanted <= set(ELEMENT_SPELLINGS):
        return ""
    for sentence in re.split(r"(?<=[.!?])\s+|\n\s*\n", markdown):
        named = {e for e, sp in ELEMENT_SPELLINGS.items() if any(s in sentence for s in sp)}
        if named == wanted:
            return f"a sentence names exactly {sorted(wanted)}: {sentence.strip()[:100]!r}"
    return ""


@pytest.mark.parametrize("number", NUMBERS)
def test_no_chapter_output_or_text_answers_the_exercise(number, chapters):
    markdown, outputs = chapters[number]
    exercise = nbformat.read(_exercise(number), as_version=4)
    own = "\n".join(_source(c) for c in exercise.cells)
    leaks = []
    tasks = _task_ids(number)
    assert tasks, f"exercise {number} has no tasks"
    for task in tasks:
        for name, spec in _specs(task).items():
            for where, text in (("chapter output", outputs), ("chapter text", markdown), ("exercise text", own)):
                hits = numbers_in_sight(spec, text)
                if hits:
                    leaks.append(f"{task} {name}: {where} shows {hits}")
            why = names_in_sight(spec, markdown, outputs)
            if why:
                leaks.append(f"{task} {name}: {why}")
    assert not leaks, f"chapter {number} answers exercise {number}:\n" + "\n".join(leaks)


# --------------------------------------------------------------------- the finder finds what it should


def test_finder_flags_a_printed_value_and_skips_trivial_ones():
    from numphot.checks._core import Expect

    assert numbers_in_sight(Expect(0.0123456), "sigma0 = 0.01235 mm")
    assert not numbers_in_sight(Expect(0.0123456), "sigma0 = 0.012 mm")        # two digits say nothing
    assert not numbers_in_sight(Expect(0.0123456), "x = 10.01235")             # inside a longer number
    assert not numbers_in_sight(Expect(6.0), "six times more: a factor 6")     # small whole numbers
    assert numbers_in_sight(Expect(1537, "int"), "n = 1537 orientations")
    assert not numbers_in_sight(Expect(14, "int"), "with (13), (14) and (11)")   # an equation number
    assert not numbers_in_sight(Expect(13, "int"), "(p_{11} - p_{13})")          # a point in a subscript
    arr = Expect(np.array([0.1234, 0.5678, 0.9123, 0.25]), "array")
    assert numbers_in_sight(arr, "0.1234 0.5678")
    assert not numbers_in_sight(arr, "only 0.1234 here")
    assert numbers_in_sight(Expect(0.4), "C 4 of 10, D 1 of 10")                # a rate as a count
    assert not numbers_in_sight(Expect(0.5003), "dkappa 0.500")                 # trailing zeros say nothing


def test_finder_flags_marked_names_and_element_sentences():
    from numphot.checks._core import Expect

    assert names_in_sight(Expect("2010", "name"), "", "1010  0.2\n2010  0.9  <--\n")
    assert not names_in_sight(Expect("2010", "name"), "", "1010  0.2\n2010  0.9\n")
    row = _html_text("<table><tr><td>2010</td><td>0.9 &lt;--</td></tr><tr><td>1010</td></tr></table>")
    assert names_in_sight(Expect("2010", "name"), "", row)
    assert not names_in_sight(Expect("1010", "name"), "", row)
    same = Expect(["dkappa", "dphi"], "names")
    assert names_in_sight(same, r"Only $d\kappa$ and $d\varphi$ stay as they are.", "")
    assert not names_in_sight(same, r"$d\kappa$, $d\varphi$ and $db_z$ change.", "")
    assert names_in_sight(same, "", "['dkappa', 'dphi']")
