"""nbgrader round trip: the solutions are nbgrader source notebooks.

``nbgrader generate_assignment`` on ``solutions/`` must release exactly the notebooks
of ``exercises/`` (cell by cell, the same code and markdown); ``nbgrader autograde``
with its SQLite gradebook must give full marks to a filled-in exercise (the
solution) and zero to a blank one (the exercise as released).
"""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

nbgrader_api = pytest.importorskip("nbgrader.api", reason="nbgrader is in the test extra: pip install -e '.[test]'")

ROOT = Path(__file__).resolve().parent.parent
SOLUTIONS = sorted((ROOT / "solutions").glob("*.ipynb"))
GRADED = ["01-least-squares-refresher.ipynb", "02-y-parallax-and-relative-orientation.ipynb"]


def _nbgrader(course: Path, *args: str) -> None:
    bindir = str(Path(sys.executable).parent)
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""), OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run([str(Path(bindir) / "nbgrader"), *args], cwd=course, env=env,
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, f"nbgrader {' '.join(args)} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}"


def _course(tmp: Path, assignments: dict[str, list[Path]]) -> Path:
    for name, notebooks in assignments.items():
        (tmp / "source" / name).mkdir(parents=True)
        for nb in notebooks:
            shutil.copy(nb, tmp / "source" / name / nb.name)
    (tmp / "nbgrader_config.py").write_text(
        "c = get_config()\n"
        "c.CourseDirectory.course_id = 'numphot'\n"
        f"c.CourseDirectory.db_assignments = {[dict(name=n) for n in assignments]!r}\n"
        "c.CourseDirectory.db_students = [dict(id='filled'), dict(id='blank')]\n"
        "c.ExecutePreprocessor.timeout = 600\n",
        encoding="utf-8",
    )
    return tmp


def _content(path: Path) -> list[tuple[str, str]]:
    nb = json.loads(path.read_text(encoding="utf-8"))
    out = []
    for c in nb["cells"]:
        src = c["source"] if isinstance(c["source"], str) else "".join(c["source"])
        out.append((c["cell_type"], src.rstrip("\n")))
    return out


def test_generate_assignment_releases_the_exercises(tmp_path):
    course = _course(tmp_path, {"all": SOLUTIONS})
    _nbgrader(course, "generate_assignment", "all", "--force")
    released = sorted((course / "release" / "all").glob("*.ipynb"))
    assert [p.name for p in released] == [p.name for p in SOLUTIONS]
    for p in released:
        assert _content(p) == _content(ROOT / "exercises" / p.name), f"{p.name}: nbgrader's release differs from exercises/"


def test_autograde_full_marks_for_the_solution_and_zero_for_a_blank_exercise(tmp_path):
    course = _course(tmp_path, {"graded": [ROOT / "solutions" / n for n in GRADED]})
    _nbgrader(course, "generate_assignment", "graded", "--force")
    for student, folder in (("filled", ROOT / "solutions"), ("blank", ROOT / "exercises")):
        dest = course / "submitted" / student / "graded"
        dest.mkdir(parents=True)
        for n in GRADED:
            shutil.copy(folder / n, dest / n)
    _nbgrader(course, "autograde", "graded", "--force")
    with nbgrader_api.Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        filled = gb.find_submission("graded", "filled")
        blank = gb.find_submission("graded", "blank")
        assert filled.max_score > 0
        auto = [g for nb in filled.notebooks for g in nb.grades if g.auto_score is not None]
        manual = [g for nb in filled.notebooks for g in nb.grades if g.auto_score is None]
        assert auto and all(g.auto_score == g.max_score for g in auto), [(g.name, g.auto_score) for g in auto]
        # the written answers are graded by hand; the instructor gives them full marks here
        assert manual and filled.needs_manual_grade
        for g in manual:
            g.manual_score = g.max_score
        gb.db.commit()
        assert filled.score == filled.max_score
        assert blank.score == 0 and not blank.needs_manual_grade
