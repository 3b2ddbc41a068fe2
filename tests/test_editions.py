"""The student edition (no solutions, checks kept, a student's work never overwritten) and the
nbgrader metadata stamped on the instructor notebooks."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from sph_lib.course.editions import (
    BEGIN,
    END,
    REPORT_ONLY,
    STUB,
    stamp_folder,
    stamp_notebook,
    student_notebook,
)

ROOT = Path(__file__).resolve().parents[1]
INSTRUCTOR = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


@pytest.fixture(scope="module")
def student_dir(student_edition):
    """The student edition, written once per session by the editions command line."""
    target, result = student_edition
    assert result.returncode == 0, result.stderr
    assert f"student edition: {len(INSTRUCTOR)} notebook(s)" in result.stdout
    return target


def assert_answers_removed(instructor, student):
    """Each question stays and its answer goes; an explanation gives way to the student's own."""
    answered = re.findall(r"^\d+\. (\*[^*]+\*) (.+)$", instructor, flags=re.MULTILINE)
    if not answered:  # an explanation or a summary that would give an exercise away
        assert student.strip() and student != instructor
        return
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
    assert tagged == [p.name for p in INSTRUCTOR]  # every lesson's answers are tagged


@pytest.mark.parametrize("path", INSTRUCTOR, ids=lambda p: p.name[:2])
def test_what_replaces_an_answer_asks_for_it_and_never_explains_the_editions(path):
    for cell in nbformat.read(path, as_version=4).cells:
        student = cell.metadata.get("student_source")
        if student is None:
            continue
        assert not re.search(r"\bedition|nbgrader|release", student, flags=re.IGNORECASE), student
        if student.lstrip().startswith("## ") and "Summary" in student.splitlines()[0]:
            assert re.search(r"\b(your own|write|add)\b", student, flags=re.IGNORECASE), student


def test_solution_blocks_become_the_stub_at_their_indent(tmp_path):
    source = f"def f(x):\n    {BEGIN}\n    secret = 42\n    return secret\n    {END}\n\nprint(1)"
    notebook = new_notebook(cells=[new_code_cell(source), new_code_cell("f(1)")])
    notebook.cells[1].metadata["tags"] = ["check"]
    stamp_notebook(notebook, "01_x.ipynb")
    nbformat.write(notebook, tmp_path / "01_x.ipynb")
    student = nbformat.reads(student_notebook(tmp_path / "01_x.ipynb"), as_version=4)
    assert student.cells[0].source == f"def f(x):\n    # YOUR CODE HERE\n    {STUB}\n\nprint(1)"


def test_a_solution_block_outside_a_stamped_cell_is_refused(tmp_path):
    notebook = new_notebook(cells=[new_code_cell(f"{BEGIN}\nx = 1\n{END}")])
    nbformat.write(notebook, tmp_path / "01_x.ipynb")
    with pytest.raises(RuntimeError, match="Solution region detected in a non-solution cell"):
        student_notebook(tmp_path / "01_x.ipynb")


def test_every_instructor_notebook_has_at_least_two_exercises_with_checks():
    assert len(INSTRUCTOR) >= 10  # found by name: lessons added later are checked too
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


@pytest.mark.parametrize("name", [p.name for p in INSTRUCTOR])
def test_student_check_cells_fail_with_not_implemented(executed_student_edition, name):
    """The exercises of the student edition, run in a fresh kernel (tests/notebook_runs.py):
    each check says "not done yet", and every other cell, those using the answers too, runs."""
    notebook = executed_student_edition[name]
    checks = 0
    for cell in notebook.cells:
        errors = [o for o in cell.outputs if o.output_type == "error"]
        if "check" in cell.metadata.get("tags", []):
            checks += 1
            assert [e.ename for e in errors] == ["NotImplementedError"], cell.source
            assert "replace this line with your solution" in errors[0].evalue
        else:
            assert not errors, f"{name}: a non-check cell failed: {cell.source[:80]!r}"
    assert checks >= 2


# --- nbgrader metadata, stamped from the markers --------------------------------------------


@pytest.mark.parametrize("path", INSTRUCTOR, ids=lambda p: p.stem)
def test_every_notebook_carries_consistent_nbgrader_metadata(path):
    """Fails when a notebook was changed without `make stamp` (see README, For instructors)."""
    from nbgrader.nbgraderformat import MetadataValidator

    notebook = nbformat.read(path, as_version=4)
    fresh = nbformat.read(path, as_version=4)
    assert stamp_notebook(fresh, path.name) == 0, (
        f"{path.name}: nbgrader metadata out of date: run make stamp "
        "(python -m sph_lib.course.editions --stamp notebooks)"
    )
    MetadataValidator().validate_nb(notebook)  # nbgrader's own schema and duplicate-id checks
    ids = []
    for cell in notebook.cells:
        meta = cell.metadata.get("nbgrader")
        if cell.cell_type == "code" and BEGIN in cell.source:
            assert meta["solution"] and not meta["grade"] and not meta["locked"]
        elif "check" in cell.metadata.get("tags", []):
            assert meta["grade"] and meta["locked"] and not meta["solution"]
            assert meta["points"] > 0
        else:
            assert meta is None, f"{path.name}: nbgrader metadata on a plain cell"
        if meta:
            assert meta["grade_id"].startswith(path.name[:2] + "_ex")
            ids.append(meta["grade_id"])
    assert len(ids) == len(set(ids)) >= 4


@pytest.mark.parametrize("path", INSTRUCTOR, ids=lambda p: p.stem)
def test_players_are_collapsed_in_the_live_notebooks(path):
    cells = nbformat.read(path, as_version=4).cells
    players = [k for k, c in enumerate(cells) if "precomputed_sweep(" in c.source]
    tagged = [k for k, c in enumerate(cells) if REPORT_ONLY in c.metadata.get("tags", [])]
    notes = [k - 1 for k in players if cells[k - 1].source.startswith("**Without Python")]
    assert tagged == sorted(players + notes)
    for k in tagged:
        hidden = cells[k].metadata["jupyter"]
        assert hidden["source_hidden"] is True
        assert hidden.get("outputs_hidden") is (True if k in players else None)


def test_stamping_is_idempotent_and_follows_the_markers():
    cells = [
        new_markdown_cell("# 09 · New"),
        new_code_cell(f"def f():\n    {BEGIN}\n    return 1\n    {END}"),
        new_code_cell("checks.check_f(f)"),
        new_code_cell(f"def g():\n    {BEGIN}\n    return 2\n    {END}"),
        new_code_cell(f"def g2():\n    {BEGIN}\n    return 2\n    {END}"),
        new_code_cell("checks.check_g(g, g2)"),
        new_markdown_cell("**Without Python.** The player below."),
        new_code_cell("widgets.precomputed_sweep(explorer, 'eta', [1, 2])"),
        new_code_cell("print('plain')"),
    ]
    cells[2].metadata["tags"] = ["check"]
    cells[5].metadata["tags"] = ["check"]
    cells[5].metadata["nbgrader"] = {"grade": True, "points": 3}  # a lecturer's weight stays
    cells[8].metadata["nbgrader"] = {"grade": True, "grade_id": "stale", "points": 1}
    cells[8].metadata["tags"] = [REPORT_ONLY]  # it was a player once
    cells[8].metadata["jupyter"] = {"source_hidden": True, "outputs_hidden": True}
    notebook = new_notebook(cells=cells)
    sources = [c.source for c in cells]
    assert stamp_notebook(notebook, "09_new.ipynb") == 8
    first = json.dumps(notebook, sort_keys=True)
    assert stamp_notebook(notebook, "09_new.ipynb") == 0
    assert json.dumps(notebook, sort_keys=True) == first
    assert [c.source for c in notebook.cells] == sources
    meta = [c.metadata.get("nbgrader", {}) for c in notebook.cells]
    assert [m.get("grade_id") for m in meta] == [
        None, "09_ex1_solution", "09_ex1_check", "09_ex2_solution", "09_ex2_solution_2",
        "09_ex2_check", None, None, None,
    ]  # fmt: skip
    assert meta[2]["points"] == 1 and meta[5]["points"] == 3
    assert notebook.cells[7].metadata["tags"] == [REPORT_ONLY]
    assert notebook.cells[7].metadata["jupyter"] == {"source_hidden": True, "outputs_hidden": True}
    assert notebook.cells[6].metadata["jupyter"] == {"source_hidden": True}
    assert "tags" not in notebook.cells[8].metadata and "jupyter" not in notebook.cells[8].metadata
    bad = new_notebook(cells=[new_code_cell(f"{BEGIN}\nx = 1\n{END}")])
    bad.cells[0].metadata["tags"] = ["check"]
    with pytest.raises(ValueError, match="cell 0 holds '### BEGIN SOLUTION' but is a check cell"):
        stamp_notebook(bad, "09_new.ipynb")


def test_stamp_command_checks_and_writes(tmp_path):
    shutil.copy(INSTRUCTOR[0], tmp_path / INSTRUCTOR[0].name)
    notebook = nbformat.read(tmp_path / INSTRUCTOR[0].name, as_version=4)
    for cell in notebook.cells:
        cell.metadata.pop("nbgrader", None)
    nbformat.write(notebook, tmp_path / INSTRUCTOR[0].name)
    command = [sys.executable, "-m", "sph_lib.course.editions", "--stamp", str(tmp_path)]
    check = subprocess.run([*command, "--check"], capture_output=True, text=True)
    assert check.returncode == 1 and "needs stamping" in check.stdout
    assert subprocess.run(command, capture_output=True).returncode == 0
    assert stamp_folder(tmp_path, check=True) == []
    assert nbformat.read(tmp_path / INSTRUCTOR[0].name, as_version=4) == nbformat.read(
        INSTRUCTOR[0], as_version=4
    )


# --- a student's work is never lost --------------------------------------------------------


def editions(*args):
    return subprocess.run(
        [sys.executable, "-m", "sph_lib.course.editions", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_regenerating_never_overwrites_a_changed_notebook(tmp_path):
    source = tmp_path / "notebooks"
    source.mkdir()
    for path in INSTRUCTOR[:2]:
        shutil.copy(path, source / path.name)
    student = tmp_path / "student"
    first = editions(source, student)
    assert first.returncode == 0 and "(2 written, 0 up to date, 0 kept)" in first.stdout
    mine = student / INSTRUCTOR[0].name
    work = mine.read_text().replace("# YOUR CODE HERE", "# my solution: 42", 1)
    assert work != mine.read_text()
    mine.write_text(work)
    # an update to the instructor notebooks reaches the untouched one, not the changed one
    shutil.copy(INSTRUCTOR[2], source / INSTRUCTOR[2].name)
    again = editions(source, student)
    assert again.returncode == 0 and again.stderr == ""  # keeping the work is a success
    assert "(1 written, 1 up to date, 1 kept)" in again.stdout
    (line,) = [line for line in again.stdout.splitlines() if line.startswith("kept ")]
    assert str(mine) in line and "make student FORCE=1" in line
    assert mine.read_text() == work and (student / INSTRUCTOR[2].name).is_file()
    lab = editions(source, student, "--keep-changed")  # make lab: keeps the work, opens the lab
    assert lab.returncode == 0 and mine.read_text() == work
    forced = editions(source, student, "--force")
    assert forced.returncode == 0 and "backed up your changed notebook as" in forced.stdout
    (backup,) = (student / "backups").glob(f"*/{mine.name}")
    assert backup.read_text() == work and "# YOUR CODE HERE" in mine.read_text()
    assert editions(source, student).returncode == 0  # fresh again: nothing kept


def test_a_notebook_that_cannot_be_read_is_the_failure_one_line_exit_1(tmp_path):
    source = tmp_path / "notebooks"
    source.mkdir()
    (source / "01_broken.ipynb").write_text("{ not json", encoding="utf-8")
    result = editions(source, tmp_path / "student")
    assert result.returncode == 1 and result.stdout == ""
    assert result.stderr.startswith("editions: error: ") and result.stderr.count("\n") == 1


def test_make_clean_keeps_the_students_work(tmp_path):
    if shutil.which("make") is None:
        pytest.skip("no make")
    shutil.copy(ROOT / "Makefile", tmp_path / "Makefile")
    for folder in ("student", "handin", "reports", "results"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "work.txt").write_text("mine")
    result = subprocess.run(["make", "clean"], cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "student" / "work.txt").read_text() == "mine"
    assert (tmp_path / "handin" / "work.txt").read_text() == "mine"
    assert not (tmp_path / "reports").exists() and not (tmp_path / "results").exists()


def test_the_readme_by_hand_commands_work_as_written(tmp_path):
    """The student edition, then JupyterLab on it, as the README writes them (root or not)."""
    import shlex
    import socket
    import time
    import urllib.request

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = readme.split("Without `make`, the same by hand")[1].split("```bash\n")[1]
    lines = [line.split("  #")[0].strip() for line in block.split("```")[0].splitlines()]
    edition = next(line for line in lines if "sph_lib.course.editions" in line)
    lab = next(line for line in lines if "jupyter lab" in line)
    assert "--allow-root" in lab
    (tmp_path / "notebooks").symlink_to(ROOT / "notebooks")
    (tmp_path / ".venv").symlink_to(Path(sys.executable).parents[1])
    result = subprocess.run(shlex.split(edition), cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert len(list((tmp_path / "student").glob("[0-9][0-9]_*.ipynb"))) == len(INSTRUCTOR)
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    extra = ["--no-browser", "--ip=127.0.0.1", f"--port={port}", "--IdentityProvider.token=t"]
    log = (tmp_path / "lab.log").open("w")
    process = subprocess.Popen([*shlex.split(lab), *extra], cwd=tmp_path, stdout=log, stderr=log)
    try:
        deadline, answer = time.monotonic() + 90, None
        while time.monotonic() < deadline and process.poll() is None and answer is None:
            try:
                url = (
                    f"http://127.0.0.1:{port}/api/contents/01_particles_and_smoothing_length.ipynb"
                )
                with urllib.request.urlopen(f"{url}?token=t", timeout=5) as response:
                    answer = json.load(response)
            except OSError:
                time.sleep(0.5)
        assert process.poll() is None, (tmp_path / "lab.log").read_text()[-2000:]
        assert answer is not None and answer["type"] == "notebook"
        sources = [cell["source"] for cell in answer["content"]["cells"]]
        assert any(STUB in source for source in sources)  # served from student/
        assert not any(BEGIN in source for source in sources)
    finally:
        process.terminate()
        process.wait(timeout=30)
