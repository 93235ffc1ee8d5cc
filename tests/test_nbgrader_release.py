"""nbgrader's release: the exercises of ``exercises/`` plus one locked line per graded answer, its
hidden test stripped (the source notebooks come from ``tools/nbgrader_source.py``).
"""
import json
import re

import pytest

pytest.importorskip("nbgrader.api", reason="nbgrader is in the test extra: pip install -e '.[test]'")

from _nbgrader import (  # noqa: E402
    ROOT,
    SOLUTIONS,
    _bash,
    _cell_source,
    _config_text,
    _content,
    _grade_id,
)


# --------------------------------------------------------------------------- the release
def test_generate_assignment_releases_the_exercises_and_one_line_per_answer(tmp_path):
    course = tmp_path / "course"
    course.mkdir()
    (course / "nbgrader_config.py").write_text(_config_text(), encoding="utf-8")
    for sol in SOLUTIONS:
        _bash(f'python "$NUMPHOT/tools/nbgrader_source.py" {sol.name[:2]} source/all', course)
    _bash("nbgrader generate_assignment all --force", course)
    released = sorted((course / "release" / "all").glob("*.ipynb"))
    assert [p.name for p in released] == [p.name for p in SOLUTIONS]
    for p in released:
        cells = json.loads(p.read_text(encoding="utf-8"))["cells"]
        marks = [c for c in cells if _grade_id(c).startswith("mark-")]
        rest = [c for c in cells if not _grade_id(c).startswith("mark-")]
        assert _content(rest) == _content(json.loads((ROOT / "exercises" / p.name).read_text())["cells"]), \
            f"{p.name}: nbgrader's release differs from exercises/"
        assert marks, f"{p.name}: no graded answer"
        for c in marks:
            # the student sees what is graded, not how: the hidden test is gone
            assert re.fullmatch(r"# Graded: \w+ of task \d\d\.\d+ \(1 point\), by a hidden test\.\n?",
                                _cell_source(c)), _cell_source(c)
