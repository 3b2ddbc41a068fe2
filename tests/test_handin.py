"""A hand-in without a hub: three students' zips, imported with nbgrader's zip_collect, graded.

The assignment is small so that the test stays fast (the hand-in executes each notebook for
its report, and autograde executes it again): lesson 01's exercises alone, that is its title,
its set-up cell, and its two exercises with their checks, cut from the real lesson and stamped
as `make stamp` does. Three students clone its release; each hands in with another real
command (the release's `make handin ID=...`, `python -m sph_lib.course.handin --id ...`, and
the ID typed at the prompt in a terminal); the instructor puts the zips in a folder (one
renamed the way a learning platform does), runs `nbgrader zip_collect` and `autograde`.
"""

from __future__ import annotations

import contextlib
import io
import os
import pty
import select
import shutil
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_markdown_cell, new_notebook

from sph_lib.course.editions import BEGIN, END, stamp_notebook
from sph_lib.course.handin import NAMED_REGEXP, main, write_handin_zip
from sph_lib.course.release import build_release

pytestmark = pytest.mark.nbgrader

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
LESSON = ROOT / "notebooks" / "01_particles_and_smoothing_length.ipynb"
ASSIGNMENT = "lesson01"


def small_lesson(target: Path) -> None:
    """Lesson 01's title, its first code cell (imports), and its exercises with their checks."""
    notebook = nbformat.read(LESSON, as_version=4)
    cells = notebook.cells
    first_solution = next(k for k, c in enumerate(cells) if BEGIN in c.source)
    last_check = max(k for k, c in enumerate(cells) if "check" in c.metadata.get("tags", []))
    setup = next(k for k, c in enumerate(cells) if c.cell_type == "code")
    notebook.cells = [cells[0], cells[setup], *cells[first_solution - 1 : last_check + 1]]
    stamp_notebook(notebook, LESSON.name)
    nbformat.write(notebook, target / LESSON.name)


def solve(path: Path, instructor: Path, exercises: int) -> None:
    """Put the instructor's solution into the first ``exercises`` solution cells."""
    notebook = nbformat.read(path, as_version=4)
    solved = nbformat.read(instructor, as_version=4)
    done = 0
    for mine, theirs in zip(notebook.cells, solved.cells, strict=True):
        if BEGIN in theirs.source and done < exercises:
            lines = theirs.source.splitlines()
            mine.source = "\n".join(x for x in lines if x.strip() not in (BEGIN, END))
            done += 1
    assert done == exercises
    nbformat.write(notebook, path)


def student_env():
    # the student's own folder comes first on sys.path (python -m); nothing of this worktree
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "JUPYTERHUB_USER")}


def type_at_prompt(command, cwd, answer, timeout=300):
    """Run ``command`` in a pseudo-terminal, type ``answer`` at the ID prompt; (status, output)."""
    controller, terminal = pty.openpty()
    process = subprocess.Popen(
        command, cwd=cwd, stdin=terminal, stdout=terminal, stderr=terminal, env=student_env()
    )
    os.close(terminal)
    output, typed = b"", False
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline:
            ready, _, _ = select.select([controller], [], [], 0.5)
            if ready:
                try:
                    chunk = os.read(controller, 4096)
                except OSError:  # the program ended and closed the terminal
                    break
                if not chunk:
                    break
                output += chunk
            if not typed and b"Your student ID: " in output:
                os.write(controller, answer.encode() + b"\n")
                typed = True
            if process.poll() is not None and not ready:
                break
        return process.wait(timeout=30), output.decode("utf-8", "replace")
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        os.close(controller)


def nbgrader(course: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}
    result = subprocess.run(
        [str(BIN / "nbgrader"), *args], cwd=course, env=env, capture_output=True, text=True
    )
    assert result.returncode == 0, f"nbgrader {' '.join(args)}:\n{result.stderr[-3000:]}"
    return result


@pytest.fixture(scope="module")
def classroom(tmp_path_factory):
    """The release of the small assignment, three students' clones and their hand-ins."""
    base = tmp_path_factory.mktemp("classroom")
    source = base / "course" / "source" / ASSIGNMENT
    source.mkdir(parents=True)
    small_lesson(source)
    build_release(source, base / "release")
    students = {}
    for name in ("anna", "ben", "cara"):
        subprocess.run(["git", "clone", "-q", str(base / "release"), str(base / name)], check=True)
        students[name] = base / name
    solve(students["anna"] / LESSON.name, source / LESSON.name, exercises=2)
    solve(students["ben"] / LESSON.name, source / LESSON.name, exercises=1)
    notes = new_notebook(cells=[new_markdown_cell("# My notes")])  # not part of the assignment
    notes.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3"}
    nbformat.write(notes, students["cara"] / "02_my_notes.ipynb")
    env = student_env()
    anna = subprocess.Popen(
        ["make", "handin", "ID=anna", f"COURSE_PYTHON={sys.executable}"],
        cwd=students["anna"],
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        # ben: the command's own entry point, in this process (an interpreter start costs
        # seconds here; anna's and cara's hand-ins run the module as a program)
        here, printed = Path.cwd(), io.StringIO()
        os.chdir(students["ben"])
        try:
            with contextlib.redirect_stdout(printed):
                assert main(["--id", "ben"]) == 0
        finally:
            os.chdir(here)
        prompt = [sys.executable, "-m", "sph_lib.course.handin"]
        cara = type_at_prompt(prompt, students["cara"], "cara")
        out, err = anna.communicate(timeout=300)
    finally:
        if anna.poll() is None:
            anna.kill()
            anna.wait()
    assert anna.returncode == 0, err
    assert "handed in: handin/anna.zip (1 notebook(s) and their reports" in out
    assert "handed in: handin/ben.zip (1 notebook(s) and their reports" in printed.getvalue()
    assert cara[0] == 0, cara[1]
    assert "handed in: handin/cara.zip (2 notebook(s)" in cara[1]
    return base, source, students


def test_each_zip_holds_the_notebooks_as_saved_and_their_reports(classroom):
    _, _, students = classroom
    for name, folder in students.items():
        with zipfile.ZipFile(folder / "handin" / f"{name}.zip") as archive:
            names = sorted(archive.namelist())
            lessons = sorted(p.name for p in folder.glob("[0-9][0-9]_*.ipynb"))
            assert names == sorted(
                [f"{name}/{n}" for n in lessons]
                + [f"{name}/reports/{Path(n).stem}.html" for n in lessons]
                + [f"{name}/reports/index.html"]
            )
            for lesson in lessons:
                assert archive.read(f"{name}/{lesson}") == (folder / lesson).read_bytes()
            index = archive.read(f"{name}/reports/index.html").decode()
            report = archive.read(f"{name}/reports/{LESSON.stem}.html").decode()
        assert not [p for p in (folder / "handin").iterdir() if p.name != f"{name}.zip"]
        failures = {"anna": 0, "ben": 1, "cara": 2}[name]
        assert (f"Ran with errors in {failures} place(s)" in index) == (failures > 0)
        assert report.count("Correct:") >= 2 - failures
        assert (
            subprocess.run(  # the release's .gitignore keeps hand-ins out of git
                ["git", "status", "--porcelain"], cwd=folder, capture_output=True, text=True
            ).stdout.count("handin")
            == 0
        )


def test_zip_collect_imports_the_handins_and_autograde_scores_them(classroom):
    base, _, students = classroom
    course = base / "course"
    (course / "nbgrader_config.py").write_text(
        "from sph_lib.course.editions import configure_nbgrader\n"
        "from sph_lib.course.handin import configure_zip_collect\n"
        "c = get_config()  # noqa: F821\n"
        'c.CourseDirectory.course_id = "sph-density"\n'
        "configure_nbgrader(c)\n"
        "configure_zip_collect(c)\n"
    )
    nbgrader(course, "generate_assignment", ASSIGNMENT)  # adds the assignment to the database
    archive = course / "downloaded" / ASSIGNMENT / "archive"
    archive.mkdir(parents=True)
    shutil.copy(students["anna"] / "handin" / "anna.zip", archive / "anna.zip")
    # a learning platform renames the files it hands back; the ID inside the zip counts
    platform_name = "Ben Smith_4711_assignsubmission_file_ben.zip"
    shutil.copy(students["ben"] / "handin" / "ben.zip", archive / platform_name)
    shutil.copy(students["cara"] / "handin" / "cara.zip", archive / "cara.zip")
    nbgrader(course, "zip_collect", ASSIGNMENT)
    submitted = course / "submitted"
    assert sorted(p.name for p in submitted.iterdir()) == ["anna", "ben", "cara"]
    for name, folder in students.items():
        got = sorted(p.name for p in (submitted / name / ASSIGNMENT).iterdir())
        assert got == [LESSON.name]  # cara's own 02_my_notes is not part of the assignment
        handed = (submitted / name / ASSIGNMENT / LESSON.name).read_bytes()
        assert handed == (folder / LESSON.name).read_bytes()
    nbgrader(course, "autograde", ASSIGNMENT)  # adds the students to the database
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gradebook:
        scores = {
            s.student.id: (s.score, s.max_score)
            for s in gradebook.assignment_submissions(ASSIGNMENT)
        }
    assert scores == {"anna": (2.0, 2.0), "ben": (1.0, 2.0), "cara": (0.0, 2.0)}


def test_the_named_regexp_reads_the_id_from_the_folder_inside_the_zip():
    import re

    for path, student in [
        ("/c/downloaded/a/extracted/anna/anna/01_x.ipynb", "anna"),
        ("/c/downloaded/a/extracted/Ben Smith_4711_file_ben/ben/01_x.ipynb", "ben"),
        (r"C:\c\downloaded\a\extracted\x\c.d-e@uni\10_y.ipynb", "c.d-e@uni"),
    ]:
        match = re.match(NAMED_REGEXP, path)
        assert match and match["student_id"] == student and match["file_id"][:2] in ("01", "10")
    assert re.match(NAMED_REGEXP, "/c/extracted/anna/anna/notes.ipynb") is None


# --- bad input, and never a half-written zip ----------------------------------------------


class Terminal(io.StringIO):
    """Standard input that says it is a terminal, holding what the student types."""

    def isatty(self):
        return True


@pytest.fixture
def lessons(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "01_x.ipynb").write_text("{}")  # refused before anything runs it
    return tmp_path


@pytest.mark.parametrize(
    "typed, message",
    [
        ("\n", "--id must not be empty, got ''"),
        ("   \n", "--id must not be empty, got ''"),
        ("", "--id must not be empty, got ''"),  # Ctrl-D at the prompt
        ("a/b\n", "--id must be a safe file name"),
    ],
)
def test_the_prompt_refuses_an_empty_or_unsafe_id(lessons, monkeypatch, capsys, typed, message):
    monkeypatch.setattr(sys, "stdin", Terminal(typed))
    assert main([]) == 2
    out, err = capsys.readouterr()
    assert out == "Your student ID: " and "\n" not in err.strip()
    assert err.startswith(f"handin: error: {message}")
    assert not (lessons / "handin").exists()


def test_bad_arguments_are_one_line_naming_the_argument_and_value(lessons, monkeypatch, capsys):
    (lessons / "empty").mkdir()
    (lessons / "afile").write_text("x")
    monkeypatch.setattr(sys, "stdin", io.StringIO(""))  # not a terminal: no prompt
    cases = [
        ([], "--id is needed when standard input is not a terminal to ask for it, got none"),
        (["--id", "../x"], "--id must be a safe file name ("),
        (["--id", "a b"], "got 'a b'"),
        (["--id=-rf"], "got '-rf'"),
        (["--id", "jürgen"], "got 'jürgen'"),
        (["--id", "x" * 65], "at most 64"),
        (["--id", ""], "--id must not be empty, got ''"),
        (["--id", "ok", "--notebooks", "empty"], "--notebooks must be a folder holding"),
        (["--id", "ok", "--notebooks", "nowhere"], "got 'nowhere'"),
        (["--id", "ok", "--out", "afile"], "--out must be a folder, got 'afile', a file"),
    ]
    for args, message in cases:
        assert main(args) == 2, args
        out, err = capsys.readouterr()
        line = err.strip()
        assert not out and "\n" not in line and line.startswith("handin: error: "), line
        assert message in line, (args, line)
    assert not (lessons / "handin").exists()


def test_a_failed_write_leaves_the_earlier_zip_and_no_temporary(tmp_path):
    notebook = tmp_path / "01_x.ipynb"
    notebook.write_text("{}")
    target = tmp_path / "anna.zip"
    write_handin_zip("anna", [notebook], [], target)
    before = target.read_bytes()
    with pytest.raises(FileNotFoundError):
        write_handin_zip("anna", [notebook, tmp_path / "02_gone.ipynb"], [], target)
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["01_x.ipynb", "anna.zip"]


def test_make_handin_hands_in_the_student_edition_folder():
    """The course repository's `make handin` packs student/ (`make student`'s edition)."""
    dry = subprocess.run(
        ["make", "-n", "handin", "ID=anna"], cwd=ROOT, capture_output=True, text=True
    )
    assert dry.returncode == 0, dry.stderr
    assert "-m sph_lib.course.handin --notebooks student --id='anna'" in dry.stdout
