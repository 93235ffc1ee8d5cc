"""The prose of every chapter agrees with its run.

0. **The run.** Every chapter runs top to bottom in a fresh kernel, each ``assert`` holding
   (``tests/_executed.py``, nbclient). This is the chapters' one execution in ``make test``: the
   same executed notebook feeds the checks below and the leak test of the exercises, so
   ``testpaths`` leaves ``notebooks/`` to it (``pytest --nbval-lax notebooks/NN-….ipynb`` still runs
   one chapter cell by cell); the solutions and exercises run under nbval.
1. **Predictions first.** Every chapter asks at least one prediction: a markdown cell tagged
   ``predict`` whose text starts with ``**Predict.**`` and whose metadata
   ``"numphot": {"answer": [...]}`` lists short strings that reveal the answer. No answer string
   appears in a cell before the prediction (source or output) or in the prediction itself, and each
   appears in at least one cell after it.
2. **Numbers in prose.** Every decimal number typed in a markdown cell (``0.032``, ``.43``,
   ``1.37·10¹⁴``, ``3 × 10^-4``, ``1e-4``, ranges ``0.6–6.2``) is registered in that cell's
   metadata ``"numphot": {"numbers": {"0.032": "out"}}``. ``"out"`` means: found, at the typed
   precision, in an executed output of the chapter; any other justification starts with
   ``Molnár``, ``Hallert`` or ``definition`` (a value printed in a paper, a defined constant).
   Equation, table, section, appendix and chapter references, display equations and link targets
   are not numbers. A sentence may also be printed by a code cell (an f-string): then it is output,
   not prose, and needs nothing.
3. **Folded asserts.** At most one assert-only code cell (a check cell: it asserts and shows
   nothing) per ``##`` section is visible; the others are folded (tag ``hide-cell`` and
   ``"jupyter": {"source_hidden": true}``).

The scanners are tested on small synthetic cells first, so each check can fail.
"""
from __future__ import annotations

import ast
import re
from decimal import Decimal
from pathlib import Path

import nbformat
import pytest

from _executed import executed, output_text

ROOT = Path(__file__).resolve().parent.parent
NB_DIR = ROOT / "notebooks"
CHAPTERS = sorted(NB_DIR.glob("[01][0-9]-*.ipynb"))

JUSTIFICATIONS = ("out", "Molnár", "Molnar", "Hallert", "definition")


def _chapters():
    return [pytest.param(p, id=p.name[:2]) for p in CHAPTERS]


def _meta(cell) -> dict:
    return cell.get("metadata", {}).get("numphot", {})


# ----------------------------------------------------------------------------------------------
# numbers in prose
# ----------------------------------------------------------------------------------------------

SUPERSCRIPT = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺", "0123456789-+")
MINUS = str.maketrans({"−": "-", "‒": "-", "–": "-"})

# a reference to an equation, table, section, appendix, figure or chapter: never a number
_REF = r"\(?(?:[IVX]+\.)?[1-9]\d*(?:\.\d+)*[a-z]?\)?"
_REF_LIST = rf"{_REF}(?:\s*(?:,|–|-|—|/|&|and|or|to)\s*{_REF})*"
_KEYWORD = (r"(?:eqs?|equations?|formulas?|formulae|tables?|sections?|§|app|appendix|appendices|"
            r"chapters?|ch|figs?|figures?|diagrams?|molnár|molnar|hallert)")
_MASKS = [
    re.compile(r"\$\$.*?\$\$", re.S),                       # display equations
    re.compile(r"\\begin\{(\w+\*?)\}.*?\\end\{\1\}", re.S),  # LaTeX environments
    re.compile(r"```.*?```", re.S),                          # fenced code
    re.compile(r"\]\([^)]*\)"),                             # link targets
    re.compile(r"<[^>]+>"),                                  # HTML tags
    re.compile(rf"(?i)(?<![\w.]){_KEYWORD}\.?\s*{_REF_LIST}"),     # "Table 2.6", "eqs. 1.1–1.27"
    re.compile(r"\(\s*(?:[IVX]+\.)?[1-9]\d*(?:\.\d{1,2})?[a-z]?\s*\)"),  # "(1.21)", "(IV.15)"
    re.compile(r"(?<![\w.])\d+(?:\.\d+){2,}"),                # section numbers "1.2.2.3"
]

_NUM = r"(?:\d+\.\d+|\d+|(?<![\w.])\.\d+)"
_SIGN = r"(?:(?<![\w.])[−\-+])?"
_POWER = (rf"{_SIGN}{_NUM}\s*(?:·|×|x|\\cdot|\\times)\s*10\s*"
          r"(?:\^\s*\{?\s*[−\-+]?\d+\s*\}?|[⁻⁺]?[⁰¹²³⁴⁵⁶⁷⁸⁹]+)")
_ENOTATION = rf"{_SIGN}\d+(?:\.\d+)?e[−\-+]?\d+\b"
_DECIMAL = rf"{_SIGN}(?:\d+\.\d+|(?<![\w.])\.\d+)(?![\d.]*\d)"
_RANGE = rf"{_DECIMAL}\s*[–-]\s*(?:\d+\.\d+|\.\d+)(?![\d.]*\d)"
NUMBER = re.compile(rf"{_POWER}|{_ENOTATION}|{_RANGE}|{_DECIMAL}")

_OUTPUT_NUMBER = re.compile(r"(?<![A-Za-z_\d.])[−\-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][−\-+]?\d+)?")


def mask_references(text: str) -> str:
    """``text`` with references, equations, code blocks and link targets blanked out."""
    for pattern in _MASKS:
        text = pattern.sub(lambda m: " " * len(m.group(0)), text)
    return text


def numbers_in_prose(text: str) -> list[str]:
    """The numbers typed in a markdown text, as typed (ranges and powers of ten as one token)."""
    return [m.group(0).strip() for m in NUMBER.finditer(mask_references(text))]


def _normal(token: str) -> str:
    return re.sub(r"\s+", "", token.translate(MINUS)).replace("\\cdot", "·").replace("\\times", "×")


def _value(token: str) -> tuple[Decimal, Decimal]:
    """(value, half a unit of its last typed digit) of one number token (not a range)."""
    token = _normal(token).translate(SUPERSCRIPT).replace("{", "").replace("}", "").replace("^", "")
    m = re.fullmatch(r"([-+]?)(\d*\.?\d+)(?:(?:·|×|x)10|e)([-+]?\d+)?", token)
    if m:
        mantissa, exponent = Decimal(m.group(1) + m.group(2)), int(m.group(3))
    else:
        mantissa, exponent = Decimal(token), 0
    step = Decimal(1).scaleb(mantissa.as_tuple().exponent + exponent)
    return mantissa.scaleb(exponent), step / 2


def _pieces(token: str) -> list[str]:
    """The numbers of a token: both ends of a range, else the token itself."""
    token = _normal(token)
    m = re.fullmatch(r"([-+]?\d*\.\d+)-(\d*\.\d+)", token)
    return [m.group(1), m.group(2)] if m else [token]


def output_numbers(text: str) -> list[Decimal]:
    values = []
    for m in _OUTPUT_NUMBER.finditer(text):
        try:
            values.append(Decimal(m.group(0).translate(MINUS)))
        except ArithmeticError:  # pragma: no cover
            pass
    return values


def found_in(token: str, values: list[Decimal]) -> bool:
    """Each number of ``token`` is some printed value rounded to the typed precision.

    A signed token must match the sign; an unsigned one matches either sign.
    """
    for piece in _pieces(token):
        value, half = _value(piece)
        signed = piece[0] in "+-"
        tol = half * (1 + Decimal("1e-9"))
        if not any(abs((v if signed else abs(v)) - (value if signed else abs(value))) <= tol
                   for v in values):
            return False
    return True


def number_problems(cell, values: list[Decimal]) -> list[str]:
    """What is wrong with the numbers of one markdown cell, given the chapter's printed values."""
    registered = {_normal(k): (k, v) for k, v in _meta(cell).get("numbers", {}).items()}
    problems = []
    typed = {_normal(t): t for t in numbers_in_prose(cell.source)}
    for norm, token in typed.items():
        pieces = _pieces(token)
        entries = [registered.get(norm)] if norm in registered else [registered.get(p) for p in pieces]
        if any(e is None for e in entries):
            problems.append(f"{token!r} is typed but not registered (print it from the run, or add it "
                            "to the cell's metadata numphot.numbers with 'out', 'Molnár …', "
                            "'Hallert …' or 'definition …')")
            continue
        for key, why in entries:
            if not isinstance(why, str) or not why.startswith(JUSTIFICATIONS):
                problems.append(f"{key!r}: justification {why!r} must start with one of {JUSTIFICATIONS}")
            elif why == "out" and not found_in(key, values):
                problems.append(f"{key!r} is registered as 'out' but no executed output shows it "
                                "at that precision")
    for norm, (key, _) in registered.items():
        if norm not in typed and not any(norm in _pieces(t) for t in typed.values()):
            problems.append(f"{key!r} is registered but no longer in the text")
    return problems


# ----------------------------------------------------------------------------------------------
# predictions
# ----------------------------------------------------------------------------------------------

def _text(cell) -> str:
    return cell.source + ("\n" + output_text(cell) if cell.cell_type == "code" else "")


def prediction_problems(cells) -> list[str]:
    """What is wrong with the predictions of a chapter (its cells, executed)."""
    texts = [_text(c) for c in cells]
    predicts = [i for i, c in enumerate(cells) if "predict" in c.get("metadata", {}).get("tags", [])]
    if not predicts:
        return ["no prediction: tag a markdown cell 'predict' that starts with '**Predict.**' "
                "and lists its answer in metadata numphot.answer"]
    problems = [f"cell {i}: a prediction prompt without the tag 'predict' (and its answer strings)"
                for i, c in enumerate(cells) if c.cell_type == "markdown" and i not in predicts
                and c.source.lstrip().startswith("**Predict")]
    for i in predicts:
        cell = cells[i]
        answers = _meta(cell).get("answer")
        where = f"prediction in cell {i}"
        if cell.cell_type != "markdown" or not cell.source.lstrip().startswith("**Predict.**"):
            problems.append(f"{where}: a markdown cell whose text starts with '**Predict.**'")
        if not answers or not isinstance(answers, list) or not all(isinstance(a, str) and a.strip()
                                                                   for a in answers):
            problems.append(f"{where}: metadata numphot.answer must list the answer strings")
            continue
        for answer in answers:
            early = [j for j in range(i + 1) if answer in texts[j]]
            if early:
                problems.append(f"{where}: the answer {answer!r} already shows in cell {early[0]}")
            if not any(answer in t for t in texts[i + 1:]):
                problems.append(f"{where}: the answer {answer!r} never shows after the question")
    return problems


# ----------------------------------------------------------------------------------------------
# folded asserts
# ----------------------------------------------------------------------------------------------

_SHOWS = {"print", "display", "show", "plot", "imshow", "savefig"}


def is_assert_only(cell) -> bool:
    """A check cell: it asserts and shows nothing (it may compute what it checks).

    A code cell with an ``assert`` statement, no expression statement at its top level (which
    would display a value or call something for its effect) and no call of ``print``, ``display``
    or a plotting function anywhere.
    """
    if cell.cell_type != "code":
        return False
    source = "\n".join(line for line in cell.source.splitlines() if not line.lstrip().startswith(("%", "!")))
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return False
    nodes = list(ast.walk(tree))
    calls = {n.func.id if isinstance(n.func, ast.Name) else getattr(n.func, "attr", "")
             for n in nodes if isinstance(n, ast.Call)}
    return (any(isinstance(n, ast.Assert) for n in nodes)
            and not any(isinstance(s, ast.Expr) for s in tree.body)
            and not calls & _SHOWS)


def is_folded(cell) -> bool:
    meta = cell.get("metadata", {})
    return "hide-cell" in meta.get("tags", []) and meta.get("jupyter", {}).get("source_hidden") is True


def fold_problems(cells) -> list[str]:
    """Sections with more than one visible assert-only cell; half-folded cells."""
    problems, section, visible = [], "(top)", []

    def close():
        if len(visible) > 1:
            problems.append(f"section {section!r}: {len(visible)} visible assert-only cells "
                            f"{visible}; keep one and fold the others (tag 'hide-cell' and "
                            "jupyter.source_hidden)")

    for i, cell in enumerate(cells):
        for line in cell.source.splitlines() if cell.cell_type == "markdown" else []:
            if line.startswith("## "):
                close()
                section, visible = line[3:].strip(), []
        meta = cell.get("metadata", {})
        if ("hide-cell" in meta.get("tags", [])) != (meta.get("jupyter", {}).get("source_hidden") is True):
            problems.append(f"cell {i}: folded by half; set both the tag 'hide-cell' and "
                            "jupyter.source_hidden")
        if is_assert_only(cell) and not is_folded(cell):
            visible.append(i)
    close()
    return problems


# ----------------------------------------------------------------------------------------------
# the scanners on synthetic cells
# ----------------------------------------------------------------------------------------------

def _md(source, **numphot):
    cell = nbformat.v4.new_markdown_cell(source)
    if numphot:
        cell.metadata["numphot"] = numphot
    return cell


def _code(source, output="", **metadata):
    cell = nbformat.v4.new_code_cell(source)
    cell.metadata.update(metadata)
    if output:
        cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text=output)]
    return cell


def test_scanner_finds_numbers_and_skips_references():
    text = ("By (1.21) and eqs. 1.1–1.27, Table 2.6 and section 1.2.2.3 (App. IV, (IV.15)), chapter 12: "
            "σ₀ = 0.032 mm, q = .43, noise of order 1.37·10¹⁴ and 3 × 10^-4, about 1e-4 σ, "
            "the range 0.6–6.2, a shift of −0.88σ. [see](references.md#x-1.5)\n"
            "$$v = 0.5\\,x$$")
    assert numbers_in_prose(text) == ["0.032", ".43", "1.37·10¹⁴", "3 × 10^-4", "1e-4", "0.6–6.2", "−0.88"]
    assert numbers_in_prose("Molnár 2.1–2.14, Hallert 1–10, Molnár 1.2.2.3, 1.22, App. IV") == []
    assert numbers_in_prose("no decimals: 1010, 2050, 150 mm, 5 points") == []


def test_scanner_matches_outputs_at_the_typed_precision():
    values = output_numbers("sigma0 = 0.03216 mm\nratio 1.3712e+14, shift -0.8812, 6.19 and 0.6")
    assert found_in("0.032", values) and found_in("0.0322", values)
    assert not found_in("0.0321", values) and not found_in("0.033", values)
    assert found_in("1.37·10¹⁴", values) and not found_in("1.5·10¹⁴", values)
    assert found_in("−0.88", values) and found_in("0.88", values) and not found_in("+0.88", values)
    assert found_in("0.6–6.2", values) and not found_in("0.6–6.3", values)


def test_number_registry_is_checked():
    values = output_numbers("0.032")
    assert number_problems(_md("σ₀ is 0.032 mm", numbers={"0.032": "out"}), values) == []
    assert number_problems(_md("Molnár prints .43", numbers={".43": "Molnár Table 2.3"}), values) == []
    assert number_problems(_md("range 0.6–6.2", numbers={"0.6–6.2": "definition"}), values) == []
    assert number_problems(_md("range 0.6–6.2", numbers={"0.6": "definition", "6.2": "definition"}),
                           values) == []
    unregistered = number_problems(_md("σ₀ is 0.032 mm"), values)
    assert len(unregistered) == 1 and "not registered" in unregistered[0]
    contradicted = number_problems(_md("σ₀ is 0.031 mm", numbers={"0.031": "out"}), values)
    assert len(contradicted) == 1 and "no executed output" in contradicted[0]
    unjustified = number_problems(_md("σ₀ is 0.032 mm", numbers={"0.032": "typed"}), values)
    assert len(unjustified) == 1 and "justification" in unjustified[0]
    stale = number_problems(_md("σ₀ is small", numbers={"0.032": "out"}), values)
    assert len(stale) == 1 and "no longer" in stale[0]


def test_prediction_scanner():
    ask = _md("**Predict.** Which element absorbs most?", answer=["dκ and dφ"])
    ask.metadata["tags"] = ["predict"]
    answer = _code("show()", output="largest: dκ and dφ")
    assert prediction_problems([_md("# 02"), ask, answer]) == []
    assert "already shows" in prediction_problems([_md("dκ and dφ are large"), ask, answer])[0]
    assert "never shows" in prediction_problems([_md("# 02"), ask, _code("x = 1")])[0]
    assert "no prediction" in prediction_problems([_md("# 02"), answer])[0]
    untagged_text = _md("Guess which.", answer=["x"])
    untagged_text.metadata["tags"] = ["predict"]
    assert any("**Predict.**" in p for p in prediction_problems([untagged_text, _md("x")]))
    assert "without the tag" in prediction_problems([_md("**Predict, then run.** Which?"), ask, answer])[0]


def test_fold_scanner():
    folded = {"tags": ["hide-cell"], "jupyter": {"source_hidden": True}}
    check = "# the claim\nassert 1 + 1 == 2\nfor k in range(3):\n    assert k < 3"
    assert is_assert_only(_code(check)) and is_assert_only(_code("x = 1\nassert x"))
    assert not is_assert_only(_code("x = 1\nprint(x)\nassert x")) and not is_assert_only(_code("x = 1\nx"))
    assert not is_assert_only(_code("x = 1")) and not is_assert_only(_md("assert x"))
    section = [_md("## A"), _code("x = 1"), _code(check)]
    assert fold_problems(section + [_code(check, **folded)]) == []
    assert "2 visible" in fold_problems(section + [_code(check)])[0]
    assert fold_problems(section + [_md("## B"), _code(check)]) == []
    assert fold_problems(section + [_md("Text.\n\n## B\n\nMore."), _code(check)]) == []
    assert "by half" in fold_problems(section + [_code(check, tags=["hide-cell"])])[0]


# ----------------------------------------------------------------------------------------------
# the chapters
# ----------------------------------------------------------------------------------------------

def test_a_failing_cell_fails_the_run(tmp_path):
    from nbclient.exceptions import CellExecutionError

    nb = nbformat.v4.new_notebook(cells=[_code("x = 1"), _code("assert x == 2, 'x is not 2'")])
    path = tmp_path / "99-broken.ipynb"
    nbformat.write(nb, path)
    with pytest.raises(CellExecutionError, match="x is not 2"):
        executed(path)


@pytest.mark.parametrize("path", _chapters())
def test_chapter_runs_without_error(path):
    # nbclient raises CellExecutionError (the cell, the traceback) unless a cell is tagged raises-exception
    cells = executed(path).cells
    ran = [c for c in cells if c.cell_type == "code" and c.source.strip()]
    assert ran and all(c.get("execution_count") for c in ran), f"{path.name}: a code cell did not run"
    unexpected = [i for i, c in enumerate(cells) if c.cell_type == "code"
                  and "raises-exception" not in c.get("metadata", {}).get("tags", [])
                  and any(o.get("output_type") == "error" for o in c.get("outputs", []))]
    assert not unexpected, f"{path.name}: cells {unexpected} raised"


@pytest.mark.parametrize("path", _chapters())
def test_numbers_in_prose_come_from_the_run(path):
    cells = executed(path).cells
    values = [v for c in cells if c.cell_type == "code" for v in output_numbers(output_text(c))]
    problems = [f"cell {i} ({c.get('id')}): {p}" for i, c in enumerate(cells) if c.cell_type == "markdown"
                for p in number_problems(c, values)]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", _chapters())
def test_predictions_are_asked_before_they_are_answered(path):
    problems = prediction_problems(executed(path).cells)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", _chapters())
def test_one_visible_assert_per_section(path):
    problems = fold_problems(nbformat.read(path, as_version=4).cells)
    assert not problems, "\n".join(problems)
