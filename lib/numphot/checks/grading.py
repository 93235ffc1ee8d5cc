"""Marks for nbgrader: one hidden test per answer, judged outside the student's kernel.

A graded class gets its source notebooks from ``tools/nbgrader_source.py``: after every
check cell ``check("01.1", sigma0=sigma0, std_x=std_x)`` it adds one locked autograder
test per answer, worth one point, whose body is a hidden test::

    ### BEGIN HIDDEN TESTS
    __import__("numphot.checks.grading", fromlist=["mark"]).mark("01.1", "sigma0", sigma0)
    ### END HIDDEN TESTS

In the student's kernel :func:`mark` only *reports* the answer: it prints it as plain
data (JSON, see :func:`encode`) on one line that starts with :data:`PREFIX`, and, for a
course run without the judge, raises when the answer is not right.  The marks come from
:func:`judge_answers`, an nbgrader autograde preprocessor that runs after the notebook
has been executed, in nbgrader's own process: it reads the reported answer back from the
cell's output, judges it with the task's expected values, and replaces the cell's
outputs by its verdict (an error for a wrong answer).  Nothing the student's code does
in the kernel -- redefining ``check``, patching ``numphot.checks``, numpy or
``sys.modules``, IPython hooks that swallow errors or blank cells -- reaches that
process; the most a kernel can do is report a different answer, which is judged as
that answer.  A cell that reports nothing, or more than one answer, scores 0.

:func:`configure` puts the judge into a course's ``nbgrader_config.py``.
"""
from __future__ import annotations

import json
import re

import numpy as np

__all__ = ["PREFIX", "GRADE_ID", "grade_id", "encode", "decode", "mark", "judge_answers", "configure"]

#: The start of the line on which :func:`mark` reports an answer.
PREFIX = "numphot-answer: "

#: The grade id of the hidden test of one answer: ``mark-<exercise>-<task>-<answer name>``.
GRADE_ID = re.compile(r"mark-(\d\d)-(\d+)-([A-Za-z_][A-Za-z0-9_]*)")

_MAX_ENTRIES = 1_000_000
_MAX_DEPTH = 20


def grade_id(task_id: str, name: str) -> str:
    """The nbgrader grade id of the hidden test of answer ``name`` of ``task_id``.

    >>> grade_id("01.1", "sigma0")
    'mark-01-1-sigma0'
    """
    gid = "mark-" + task_id.replace(".", "-") + "-" + name
    if not GRADE_ID.fullmatch(gid):
        raise ValueError(f"task_id={task_id!r}, name={name!r} make no grade id; a task id is 'NN.k', a name an identifier.")
    return gid


def encode(value, _depth: int = 0):
    """The answer ``value`` as plain JSON data: numbers, strings, lists and tagged containers.

    Numbers of any type become ``int``/``float``, numpy arrays ``{"$": "ndarray", ...}``
    with their shape and dtype kind, containers keep their kind (list, tuple, set, dict),
    ``...`` becomes ``{"$": "ellipsis"}``; anything else is reported by its type name only.
    Subclasses are reduced to the plain type, so no code of the student's travels.

    >>> encode((np.float32(0.5), [1, ...], np.eye(2, dtype=int)))["items"][2]
    {'$': 'ndarray', 'kind': 'i', 'shape': [2, 2], 'data': [[1, 0], [0, 1]]}
    """
    if _depth > _MAX_DEPTH:
        return {"$": "unsupported", "type": "nesting deeper than 20"}
    d = _depth + 1
    if value is None:
        return None
    if value is Ellipsis:
        return {"$": "ellipsis"}
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    if isinstance(value, str):
        return str(value)
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf" or value.size > _MAX_ENTRIES:
            return {"$": "unsupported", "type": f"ndarray of {value.dtype.name}"}
        return {"$": "ndarray", "kind": value.dtype.kind, "shape": list(value.shape), "data": value.tolist()}
    if isinstance(value, (list, tuple, set, frozenset)):
        items = list(value)
        if len(items) > _MAX_ENTRIES:
            return {"$": "unsupported", "type": type(value).__name__}
        kind = "set" if isinstance(value, (set, frozenset)) else ("tuple" if isinstance(value, tuple) else "list")
        return {"$": kind, "items": [encode(x, d) for x in items]}
    if isinstance(value, dict):
        return {"$": "dict", "items": [[encode(k, d), encode(v, d)] for k, v in value.items()]}
    try:  # other array-likes (a pandas Series, a memoryview): their numbers
        arr = np.asarray(value)
        if arr.dtype.kind in "biuf":
            return encode(np.array(arr), _depth)
    except Exception:  # noqa: BLE001 - whatever the object does, it is reported by its type
        pass
    return {"$": "unsupported", "type": type(value).__name__}


def _opaque(type_name: str):
    """A stand-in for an answer of a type the judge cannot receive (judged by its type name)."""
    name = re.sub(r"\W", "_", str(type_name))[:40] or "object"
    return type(name if name[0].isalpha() else "object", (), {})()


def decode(data, _depth: int = 0):
    """The answer back from :func:`encode`'s plain data (numpy arrays, tuples, sets, dicts).

    >>> decode(encode({"a": (1.5, np.arange(2))}))
    {'a': (1.5, array([0, 1]))}
    """
    if _depth > _MAX_DEPTH:
        return _opaque("nesting")
    d = _depth + 1
    if data is None or isinstance(data, (bool, int, float, str)):
        return data
    if isinstance(data, list):
        return [decode(x, d) for x in data]
    if not isinstance(data, dict):
        return _opaque(type(data).__name__)
    tag = data.get("$")
    if tag == "ellipsis":
        return Ellipsis
    if tag == "ndarray" and data.get("kind") in ("b", "i", "u", "f"):
        dtype = {"b": bool, "i": np.int64, "u": np.uint64, "f": float}[data["kind"]]
        try:
            arr = np.asarray(data["data"], dtype=dtype)
            return arr.reshape([int(n) for n in data["shape"]])
        except (TypeError, ValueError, OverflowError):
            return _opaque("ndarray")
    if tag in ("list", "tuple", "set") and isinstance(data.get("items"), list):
        items = [decode(x, d) for x in data["items"]]
        if tag == "set":
            try:
                return set(items)
            except TypeError:
                return _opaque("set")
        return tuple(items) if tag == "tuple" else items
    if tag == "dict" and isinstance(data.get("items"), list):
        try:
            return {decode(k, d): decode(v, d) for k, v in data["items"]}
        except (TypeError, ValueError):
            return _opaque("dict")
    return _opaque(data.get("type", "object"))


def mark(task_id: str, name: str, value, context: dict | None = None) -> None:
    """Report answer ``name`` of ``task_id`` for the judge (the body of a hidden test).

    Prints one line, :data:`PREFIX` and the answer as JSON.  Without the judge (a course
    that did not :func:`configure` it) the line is all nbgrader sees, so the answer is also
    judged here and a wrong one raises ``NotRightYet`` with its diagnosis; with the judge,
    that verdict is replaced by the judge's.

    ``context`` maps the other answers of the same check call to functions that return
    them; an open task judges one answer against the others (``Expect.accept``, e.g. a
    ratio for the student's own construction).  An answer that cannot be evaluated (not
    defined) is left out of the context.

    >>> mark("01.2", "r_sum", 8.0)
    numphot-answer: {"task": "01.2", "answer": "r_sum", "value": 8.0, "context": {}}
    """
    from numphot.checks import _core, verdicts

    others = {}
    for other, get in (context or {}).items():
        try:
            others[other] = get()
        except Exception:  # an answer the student never defined is no context
            continue
    print(PREFIX + json.dumps({"task": task_id, "answer": name, "value": encode(value),
                               "context": {k: encode(v) for k, v in others.items()}}), flush=True)
    msg = dict(verdicts(task_id, {**others, name: value}))[name]
    if msg:
        raise _core.NotRightYet(msg) from None


def _reported(outputs) -> list[str]:
    text = "".join(o.get("text", "") for o in outputs if o.get("output_type") == "stream" and o.get("name") == "stdout")
    return [ln[len(PREFIX):] for ln in text.splitlines() if ln.startswith(PREFIX)]


def verdict(task_id: str, name: str, outputs) -> str:
    """``""`` if the cell's ``outputs`` report a right answer ``name`` of ``task_id``, else why not.

    >>> out = [{"output_type": "stream", "name": "stdout", "text": PREFIX + '{"task": "01.2", "answer": "r_sum", "value": 9}'}]
    >>> verdict("01.2", "r_sum", out)
    'r_sum is not right. Check your computation.'
    """
    from numphot.checks import _core
    from numphot.checks import _load_tasks

    lines = _reported(outputs)
    if not lines:
        return (f"{name} was not reported: the hidden test did not run to its end "
                "(an error in the cell, or in a cell before it, or the answer is not defined).")
    if len(lines) > 1:
        return f"{name}: the cell reported {len(lines)} answers instead of one; nothing in the cell may print that line."
    try:
        data = json.loads(lines[0])
        if data.get("task") != task_id or data.get("answer") != name:
            return f"{name}: the cell reported another answer than {name} of task {task_id}."
        value = decode(data.get("value"))
        context = data.get("context") or {}
        if not isinstance(context, dict):
            raise ValueError("context")
        context = {str(k): decode(v) for k, v in context.items()}
    except (ValueError, TypeError, AttributeError, RecursionError):
        return f"{name}: the reported answer could not be read."
    _load_tasks(task_id)
    specs = _core._expected_values(task_id)
    if name not in specs:
        return f"task {task_id} has no answer {name}: the source notebook is older than the library; generate it again."
    return _core.judge(value, specs[name], name, {**context, name: value})


def judge_answers(nb, resources):
    """nbgrader autograde preprocessor: give each hidden test of an answer the judge's verdict.

    For every graded code cell whose grade id is :func:`grade_id`'s, the outputs are
    replaced by one output: a line "✓ name (task NN.k): correct." or an error
    ``NotRightYet`` with the diagnosis (never the expected value).  nbgrader then scores
    the cell as usual: an error 0 points, otherwise its points.  Register it right after
    ``Execute`` (:func:`configure` does).
    """
    from nbformat import NotebookNode

    for cell in nb.cells:
        meta = cell.get("metadata", {}).get("nbgrader", {})
        m = GRADE_ID.fullmatch(str(meta.get("grade_id", "")))
        if cell.get("cell_type") != "code" or not meta.get("grade") or not m:
            continue
        task_id, name = f"{m[1]}.{m[2]}", m[3]
        msg = verdict(task_id, name, cell.get("outputs", []))
        if msg:
            out = {"output_type": "error", "ename": "NotRightYet", "evalue": msg, "traceback": [f"NotRightYet: {msg}"]}
        else:
            out = {"output_type": "stream", "name": "stdout", "text": f"\u2713 {name} (task {task_id}): correct.\n"}
        cell["outputs"] = [NotebookNode(out)]
    return nb, resources


#: nbgrader 0.9's autograde preprocessors with the judge right after the execution.
AUTOGRADE_PREPROCESSORS = [
    "nbgrader.preprocessors.Execute",
    "numphot.checks.grading.judge_answers",
    "nbgrader.preprocessors.IgnorePattern",
    "nbconvert.preprocessors.ClearMetadataPreprocessor",
    "nbgrader.preprocessors.LimitOutput",
    "nbgrader.preprocessors.SaveAutoGrades",
    "nbgrader.preprocessors.AssignLatePenalties",
    "nbgrader.preprocessors.CheckCellMetadata",
]


class _HiddenTestChecksum:
    """Log filter: drop nbgrader's "checksum has changed" warning for the hidden tests of answers.

    nbgrader stores a test cell's checksum with its hidden test and releases the cell
    without it, so every submission differs from the stored checksum; autograde then
    restores the cell (with its hidden test) and warns, once per graded answer.
    """

    def filter(self, record) -> bool:
        msg = record.getMessage()
        m = re.match(r"Attribute 'checksum' for cell (\S+) has changed!", msg)
        return not (m and GRADE_ID.fullmatch(m[1]))


def configure(c, *, timeout: int = 600) -> None:
    """Set up an nbgrader config ``c`` (``c = get_config()``) for numphot's exercises.

    * ``Autograde.autograde_preprocessors``: nbgrader's own, with :func:`judge_answers`
      right after ``Execute``;
    * ``ExecutePreprocessor.timeout``: ``timeout`` seconds for a cell;
    * ``Execute.extra_arguments``: the kernel logs errors only (ipykernel 7 warns on every
      notebook that its local TCP connection is not encrypted);
    * nbgrader's warning that the checksum of each hidden test changed (it always does:
      the released cell lacks its hidden part) is not logged;
    * the ``SAWarning`` ("Object of type <SubmittedAssignment> not in session") that
      nbgrader's own gradebook code raises under SQLAlchemy 2 on a first autograde is not
      shown (nbgrader's, not the course's; nothing to act on).
    """
    import logging
    import warnings

    c.Autograde.autograde_preprocessors = list(AUTOGRADE_PREPROCESSORS)
    c.ExecutePreprocessor.timeout = int(timeout)
    c.Execute.extra_arguments = ["--IPKernelApp.log_level=ERROR"]
    for app in ("AutogradeApp", "GenerateFeedbackApp"):
        logging.getLogger(app).addFilter(_HiddenTestChecksum())
    from sqlalchemy.exc import SAWarning

    warnings.filterwarnings("ignore", category=SAWarning, module=r"nbgrader(\..*)?$")
