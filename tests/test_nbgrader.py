"""nbgrader end to end, in a throwaway course folder: release, submit, autograde, export.

Two lessons only (01, and 06 for its answers cell), to keep the suite fast: nbgrader's
autograde executes every submitted notebook, three students times two lessons here. The
stamped metadata of all the lessons is checked by tests/test_editions.py.
"""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from sph_lib.course.editions import BEGIN, STUB, student_notebook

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


def points(path: Path) -> float:
    cells = nbformat.read(path, as_version=4).cells
    graded = [c for c in cells if c.metadata.get("nbgrader", {}).get("grade")]
    return sum(c.metadata["nbgrader"]["points"] for c in graded)


def half_done(release: Path, source: Path, target: Path) -> None:
    """The release with the first exercise solved (the instructor's cell), the rest untouched."""
    student = nbformat.read(release, as_version=4)
    solved = nbformat.read(source, as_version=4)
    first = next(k for k, c in enumerate(solved.cells) if BEGIN in c.source)
    assert STUB in student.cells[first].source
    student.cells[first].source = solved.cells[first].source
    nbformat.write(student, target)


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
    (course / "students.csv").write_text("id\nsolved\nuntouched\nhalf\n")
    nbgrader(course, "db", "student", "import", "students.csv")
    nbgrader(course, "db", "assignment", "add", ASSIGNMENT)
    nbgrader(course, "generate_assignment", ASSIGNMENT)
    release = course / "release" / ASSIGNMENT
    for student in ("solved", "untouched", "half"):
        (course / "submitted" / student / ASSIGNMENT).mkdir(parents=True)
    for name in LESSONS:
        shutil.copy(source / name, course / "submitted" / "solved" / ASSIGNMENT / name)
        shutil.copy(release / name, course / "submitted" / "untouched" / ASSIGNMENT / name)
        half_done(release / name, source / name, course / "submitted" / "half" / ASSIGNMENT / name)
    nbgrader(course, "autograde", ASSIGNMENT)
    nbgrader(course, "export", "--to", "grades.csv")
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


def test_autograde_scores_solved_full_untouched_zero_half_between(course):
    total = sum(points(course / "source" / ASSIGNMENT / name) for name in LESSONS)
    assert total == 4  # two exercises of one point per lesson
    with (course / "grades.csv").open() as handle:
        scores = {row["student_id"]: row for row in csv.DictReader(handle)}
    assert {k: float(v["max_score"]) for k, v in scores.items()} == dict.fromkeys(scores, total)
    assert float(scores["solved"]["score"]) == total
    assert float(scores["untouched"]["score"]) == 0
    assert float(scores["half"]["score"]) == total / 2  # the first exercise of each lesson


def test_autograded_notebooks_show_the_check_verdicts(course):
    """The feedback a student gets is the self-check's own sentence."""

    def check_outputs(student):
        path = course / "autograded" / student / ASSIGNMENT / LESSONS[0]
        cells = nbformat.read(path, as_version=4).cells
        return [c.outputs for c in cells if "check" in c.metadata.get("tags", [])]

    for outputs in check_outputs("solved"):
        assert [o.output_type for o in outputs] == ["stream"]
        assert outputs[0].text.startswith("Correct:")
    for outputs in check_outputs("untouched"):
        errors = [o for o in outputs if o.output_type == "error"]
        assert [e.ename for e in errors] == ["NotImplementedError"]
        assert "replace this line with your solution" in errors[0].evalue
