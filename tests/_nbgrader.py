"""What the nbgrader round-trip tests share: the README's instructor steps, submissions, marks.

The round trip is tested in three files -- the release (``test_nbgrader_release.py``), the
README's steps (``test_nbgrader_readme.py``) and students who try (``test_nbgrader_students.py``) --
so that pytest-xdist, which keeps a file on one worker, can run them side by side.
"""
import json
import os
import re
import subprocess
import sys
from pathlib import Path


ROOT = Path(__file__).resolve().parent.parent
SOLUTIONS = sorted((ROOT / "solutions").glob("*.ipynb"))
EX01 = "01-least-squares-refresher.ipynb"
EX01_MARKS = ["mark-01-1-sigma0", "mark-01-1-std_x", "mark-01-2-r_i", "mark-01-2-r_sum", "mark-01-3-z_minus",
              "mark-01-4-i_v", "mark-01-4-i_scaled", "mark-01-4-i_loo", "mark-01-5-least_checked",
              "mark-01-5-mdb_ratio"]


def _env() -> dict:
    bindir = str(Path(sys.executable).parent)
    return dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""), OPENBLAS_NUM_THREADS="1",
                NUMPHOT=str(ROOT))


def _bash(script: str, cwd: Path) -> str:
    """Run ``script`` with bash -e; return stdout and stderr together (the test fails on an error)."""
    proc = subprocess.run(["bash", "-e", "-c", script], cwd=cwd, env=_env(), capture_output=True, text=True,
                          timeout=1200)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"{script}\nfailed:\n{out[-6000:]}"
    return out


def _readme_steps() -> tuple[str, str]:
    """The instructor's shell steps of the README, split at the hand-out comment."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index("## Running a class (instructors)"):]
    block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    lines = [ln[2:] if ln.startswith("  ") else ln for ln in block.splitlines()]
    cut = next(i for i, ln in enumerate(lines) if ln.startswith("# hand out"))
    return "\n".join(lines[:cut]) + "\n", "\n".join(lines[cut + 1:]) + "\n"


def _config_text() -> str:
    before, _ = _readme_steps()
    return re.search(r"<<'EOF'\n(.*?)\nEOF", before, re.S).group(1) + "\n"


def _cell_source(cell) -> str:
    src = cell["source"]
    return src if isinstance(src, str) else "".join(src)


def _grade_id(cell) -> str:
    return cell.get("metadata", {}).get("nbgrader", {}).get("grade_id", "")


def _solution_answers(name: str) -> dict[str, str]:
    nb = json.loads((ROOT / "solutions" / name).read_text(encoding="utf-8"))
    return {_grade_id(c): _cell_source(c) for c in nb["cells"] if _grade_id(c).startswith("answer-")}


def _submit(course: Path, assignment: str, student: str, name: str, answers=None, edit=None) -> None:
    """Copy the released notebook to ``submitted/<student>/``, with answer cells replaced by ``answers``."""
    nb = json.loads((course / "release" / assignment / name).read_text(encoding="utf-8"))
    for cell in nb["cells"]:
        if _grade_id(cell) in (answers or {}):
            cell["source"] = answers[_grade_id(cell)]
    if edit:
        edit(nb)
    dest = course / "submitted" / student / assignment
    dest.mkdir(parents=True, exist_ok=True)
    (dest / name).write_text(json.dumps(nb, indent=1), encoding="utf-8")


def _marks(course: Path, assignment: str, student: str) -> dict[str, float]:
    import nbgrader.api as nbgrader_api

    with nbgrader_api.Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        sub = gb.find_submission(assignment, student)
        return {g.name: g.score for nb in sub.notebooks for g in nb.grades if g.name.startswith("mark-")}


def _content(cells) -> list[tuple[str, str]]:
    return [(c["cell_type"], _cell_source(c).rstrip("\n")) for c in cells]
