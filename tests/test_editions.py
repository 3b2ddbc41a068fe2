"""The student edition: generated from the instructor notebooks, no solutions, checks kept."""

import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from sph_lib.course.editions import BEGIN, END, STUB, strip_solutions

ROOT = Path(__file__).resolve().parents[1]
INSTRUCTOR = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


@pytest.fixture(scope="module")
def student_dir(tmp_path_factory):
    target = tmp_path_factory.mktemp("student")
    result = subprocess.run(
        [sys.executable, "-m", "sph_lib.course.editions", str(ROOT / "notebooks"), str(target)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert f"student edition: {len(INSTRUCTOR)} notebook(s)" in result.stdout
    return target


def assert_answers_removed(instructor, student):
    """Each question stays; the instructor's answer after it does not."""
    answered = re.findall(r"^\d+\. (\*[^*]+\*) (.+)$", instructor, flags=re.MULTILINE)
    assert answered, "an answers cell without numbered questions"
    for question, answer in answered:
        assert question in student and answer not in student
    assert "Answer each with evidence" in student


def test_quiz_answers_are_for_the_instructor_in_every_lesson():
    tagged = [
        path.name
        for path in INSTRUCTOR
        if any(
            "answers" in c.metadata.get("tags", []) for c in nbformat.read(path, as_version=4).cells
        )
    ]
    # every lesson's quiz answers are tagged (05's discussion is edited elsewhere)
    assert set(tagged) >= {p.name for p in INSTRUCTOR if p.name[:2] != "05"}


def test_strip_solutions_keeps_the_signature_and_indent():
    source = f"def f(x):\n    {BEGIN}\n    secret = 42\n    return secret\n    {END}\n\nprint(1)\n"
    stripped = strip_solutions(source)
    assert stripped == f"def f(x):\n    # YOUR CODE HERE\n    {STUB}\n\nprint(1)\n"
    with pytest.raises(ValueError, match="unmatched solution markers"):
        strip_solutions(f"{BEGIN}\nx = 1\n")


def test_every_instructor_notebook_has_at_least_two_exercises_with_checks():
    assert len(INSTRUCTOR) == 10
    for path in INSTRUCTOR:
        cells = nbformat.read(path, as_version=4).cells
        exercises = [k for k, c in enumerate(cells) if c.cell_type == "code" and BEGIN in c.source]
        assert len(exercises) >= 2, path.name
        for k in exercises:
            following = next(c for c in cells[k + 1 :] if c.cell_type == "code")
            assert "checks.check_" in following.source, f"{path.name}: exercise {k} has no check"
            assert "check" in following.metadata.get("tags", [])


def test_student_edition_has_no_solutions_and_no_outputs(student_dir):
    for path in INSTRUCTOR:
        instructor = nbformat.read(path, as_version=4)
        student = nbformat.read(student_dir / path.name, as_version=4)
        assert len(student.cells) == len(instructor.cells)
        assert "widgets" not in student.metadata
        for mine, theirs in zip(instructor.cells, student.cells, strict=True):
            assert BEGIN not in theirs.source and END not in theirs.source
            if theirs.cell_type != "code":
                if "answers" in mine.metadata.get("tags", []):
                    assert_answers_removed(mine.source, theirs.source)
                else:
                    assert theirs.source == mine.source
                assert "student_source" not in theirs.metadata
                continue
            assert theirs.outputs == [] and theirs.execution_count is None
            if BEGIN in mine.source:
                solution = mine.source.split(BEGIN)[1].split(END)[0]
                body = [line.strip() for line in solution.splitlines() if line.strip()]
                assert not any(line in theirs.source for line in body[1:] if len(line) > 12)
                assert STUB in theirs.source
            else:
                assert theirs.source == mine.source  # check cells and all other code kept


def _run(path):
    notebook = nbformat.read(path, as_version=4)
    NotebookClient(
        notebook,
        timeout=120,
        kernel_name="python3",
        allow_errors=True,
        resources={"metadata": {"path": str(path.parent)}},
    ).execute()
    return notebook


@pytest.mark.parametrize("name", [p.name for p in INSTRUCTOR])
def test_student_check_cells_fail_with_not_implemented(student_dir, name):
    notebook = _run(student_dir / name)
    checks = 0
    for cell in notebook.cells:
        if cell.cell_type != "code":
            continue
        errors = [o for o in cell.outputs if o.output_type == "error"]
        if "check" in cell.metadata.get("tags", []):
            checks += 1
            assert [e.ename for e in errors] == ["NotImplementedError"], cell.source
            assert "replace this line with your solution" in errors[0].evalue
        else:
            assert not errors, f"{name}: a non-check cell failed: {cell.source[:80]!r}"
    assert checks >= 2
