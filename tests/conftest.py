"""Test configuration: hypothesis runs derandomized, so CI sees the same examples every run; the
longest test files are collected first and pytest-xdist (``--dist loadfile``: a file stays on one
worker) hands them out in that order, so that no worker is left alone with one of them at the end
of the run."""
from pathlib import Path

from hypothesis import settings

settings.register_profile("numphot", derandomize=True, database=None, print_blob=True)
settings.load_profile("numphot")

ROOT = Path(__file__).resolve().parent.parent
#: the files that take longest, longest first (each one to two minutes on one core: nbgrader
#: executes a notebook per student; the prose tests execute every chapter once)
#: executes every chapter once; the first two share the executions (tests/_executed.py), the one in
#: chapter order, the other from the last chapter back, so that two workers split them
LONGEST_FIRST = ("tests/test_chapter_prose.py", "tests/test_exercise_leaks.py", "tests/test_nbgrader_students.py",
                 "tests/test_nbgrader_readme.py", "tests/test_nbgrader_release.py")


def pytest_configure(config):
    # pytest-xdist >= 3.8 would otherwise hand out the files with the most tests first (the fuzz
    # tests' 600 quick cases before the one two-minute nbgrader test), whatever the collection order
    if hasattr(config.option, "loadscopereorder"):
        config.option.loadscopereorder = False


def pytest_collection_modifyitems(session, config, items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}

    def key(item):
        try:
            rel = Path(str(item.path)).resolve().relative_to(ROOT).as_posix()
        except ValueError:
            return len(rank)
        return rank.get(rel, len(rank))

    items.sort(key=key)        # stable: the order within a file and among the rest stays
