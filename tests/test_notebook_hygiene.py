"""Notebooks are stored clean: no outputs, no execution counts, no widget state.

Stored outputs would make a student's first `git pull` conflict, hide whether
a notebook still runs, and bloat the repository; widget state in the metadata
breaks rendering on GitHub and nbviewer.
"""
import json
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted(
    p
    for folder in ("notebooks", "solutions", "exercises", "app")
    for p in (ROOT / folder).glob("*.ipynb")
)


def test_there_are_notebooks():
    assert any(p.parent.name == "notebooks" for p in NOTEBOOKS)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_stored_without_outputs_and_state(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    assert nb.get("nbformat") == 4, "store notebooks in nbformat 4"
    assert "widgets" not in nb.get("metadata", {}), (
        f"{path.name} carries widget state in its metadata; clear it (Edit > Clear widget state) or run `make clean-notebooks`"
    )
    for k, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "code":
            continue
        assert cell.get("outputs") == [], f"{path.name}, cell {k}: stored with outputs; run `make clean-notebooks`"
        assert cell.get("execution_count") is None, f"{path.name}, cell {k}: stored with an execution count"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_kernel_is_plain_python3(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    ks = nb.get("metadata", {}).get("kernelspec", {})
    assert ks.get("name") == "python3", f"{path.name}: kernelspec must be 'python3' so every installation can run it"


def test_chapters_have_solutions_and_exercises():
    """Each solution has a chapter of the same name, and each exercise a solution."""
    chapters = {p.name for p in (ROOT / "notebooks").glob("*.ipynb")}
    solutions = {p.name for p in (ROOT / "solutions").glob("*.ipynb")}
    exercises = {p.name for p in (ROOT / "exercises").glob("*.ipynb")}
    assert solutions <= chapters, f"solutions without a chapter: {sorted(solutions - chapters)}"
    assert exercises == solutions, "exercises/ must hold exactly one exercise per solution (run `make exercises`)"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_valid_against_the_notebook_schema(path):
    """A notebook that JupyterLab cannot open is worse than one with outputs."""
    nbformat.validate(nbformat.reads(path.read_text(encoding="utf-8"), as_version=4))
