"""nbgrader's release of the lessons, in a throwaway course folder: the student edition.

Two lessons (01, and 06 for its answers cell). Grading itself (submit, collect, autograde,
export, feedback) runs end to end on the real course hub in tests/test_hub.py, with eight
students; the stamped metadata of all the lessons is checked by tests/test_editions.py.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from sph_lib.course.editions import BEGIN, STUB, student_notebook

pytestmark = pytest.mark.nbgrader

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
LESSONS = ["01_particles_and_smoothing_length.ipynb", "06_fixing_the_edges.ipynb"]
ASSIGNMENT = "lessons"


def nbgrader(course: Path, *args: str) -> subprocess.CompletedProcess:
    # nbgrader runs alembic as a program: the environment's bin/ goes first on PATH
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}
    result = subprocess.run(
        [str(BIN / "nbgrader"), *args],
        cwd=course,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, f"nbgrader {' '.join(args)}:\n{result.stderr[-3000:]}"
    return result


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    course = tmp_path_factory.mktemp("course")
    (course / "nbgrader_config.py").write_text(
        "from sph_lib.course.editions import configure_nbgrader\n"
        "c = get_config()  # noqa: F821\n"
        'c.CourseDirectory.course_id = "sph-density"\n'
        "configure_nbgrader(c)\n"
    )
    source = course / "source" / ASSIGNMENT
    source.mkdir(parents=True)
    for name in LESSONS:
        shutil.copy(ROOT / "notebooks" / name, source / name)
    nbgrader(course, "db", "assignment", "add", ASSIGNMENT)
    nbgrader(course, "generate_assignment", ASSIGNMENT)
    return course


def test_the_release_is_the_student_edition_without_solutions(course):
    for name in LESSONS:
        release = course / "release" / ASSIGNMENT / name
        text = release.read_text(encoding="utf-8")
        assert BEGIN not in text and "### END SOLUTION" not in text
        assert "student_source" not in text
        sources = [c.source for c in nbformat.read(release, as_version=4).cells]
        assert sum(STUB in source for source in sources) == 2  # one stub per exercise
        # make student and nbgrader strip the same: the two files hold the same notebook
        mine = nbformat.reads(student_notebook(ROOT / "notebooks" / name), as_version=4)
        assert nbformat.read(release, as_version=4) == mine
        instructor = nbformat.read(ROOT / "notebooks" / name, as_version=4)
        for theirs, solved in zip(mine.cells, instructor.cells, strict=True):
            if BEGIN in solved.source:
                body = solved.source.split(BEGIN)[1].split("### END SOLUTION")[0]
                lines = [line.strip() for line in body.splitlines() if len(line.strip()) > 12]
                assert lines and not any(line in theirs.source for line in lines)
