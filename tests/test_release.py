"""The student release (`make release`): what is in it, what is not, and how students get it.

The release is checked twice: for its content (every lesson's student edition, the library
without the instructor's tools, no solution and no quiz answer in any file of any release
commit), and as a student gets it on a hub: nbgitpuller's own puller clones it from a
``git daemon`` on 127.0.0.1 (a shallow clone, as on a hub), the student edits a notebook, the
lecturer releases twice more (typo fixes, a new lesson), and each pull brings the change and
keeps the student's work.
"""

from __future__ import annotations

import ast
import contextlib
import io
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from sph_lib.course.editions import BEGIN, END, STUB, student_notebook
from sph_lib.course.release import INSTRUCTOR_ONLY, build_release, main

ROOT = Path(__file__).resolve().parents[1]
LESSONS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def git(repo, *args):
    result = subprocess.run(["git", *args], cwd=repo, capture_output=True, text=True)
    assert result.returncode == 0, f"git {' '.join(args)}: {result.stderr}"
    return result.stdout


@pytest.fixture(scope="module")
def release(tmp_path_factory):
    """The release of every lesson, made by the command line's entry point as `make release`."""
    target = tmp_path_factory.mktemp("course") / "release"
    printed, here = io.StringIO(), Path.cwd()
    os.chdir(ROOT)  # main() in this process: an interpreter start costs seconds here
    try:
        with contextlib.redirect_stdout(printed):
            assert main(["notebooks", "--out", str(target)]) == 0
    finally:
        os.chdir(here)
    head = git(target, "rev-parse", "--short", "HEAD").strip()
    subject = f"Release: {len(LESSONS)} lessons released"
    assert printed.getvalue().startswith(f"release: committed {head} in {target}/: {subject}")
    return target


# --- what is in the release --------------------------------------------------------------


def test_the_release_holds_what_students_get_and_nothing_more(release):
    files = set(git(release, "ls-files").split())
    library = {
        f"sph_lib/{p.relative_to(ROOT / 'sph_lib').as_posix()}"
        for p in (ROOT / "sph_lib").rglob("*")
        if p.is_file() and "__pycache__" not in p.parts
    }
    shipped = {
        p
        for p in library
        if not any(p.removeprefix("sph_lib/").startswith(i) for i in INSTRUCTOR_ONLY)
    }
    lessons = {p.name for p in LESSONS}
    top = {"README.md", "Makefile", ".gitignore", "environment.txt", "pyproject.toml"}
    assert files == lessons | shipped | top
    assert "sph_lib/course/editions.py" not in files and "sph_lib/course/handin.py" in files
    for path in (LESSONS[0], LESSONS[-1]):  # the one edition code: as make student writes
        assert (release / path.name).read_text(encoding="utf-8") == student_notebook(path)
    for name in ("environment.txt", "pyproject.toml"):
        assert (release / name).read_bytes() == (ROOT / name).read_bytes()
    assert git(release, "status", "--porcelain") == ""


def test_the_student_readme_starts_from_the_release_and_says_how_to_hand_in(release):
    readme = (release / "README.md").read_text(encoding="utf-8")
    start = readme.split("## Quick start")[1].split("\n## ")[0]
    assert "make lab" in start and "make handin" in start and "git clone" in start
    assert "Where your work lives" in readme and "make update" in readme
    for path in LESSONS:
        assert f"]({path.name})" in readme  # every lesson listed and linked
    for instructor_only in ("make student", "notebooks/", "instructor", "make release"):
        assert instructor_only not in readme
    assert "{lessons}" not in readme


def test_the_student_makefile_has_the_students_targets(release):
    makefile = (release / "Makefile").read_text(encoding="utf-8")
    targets = {line.split(":")[0] for line in makefile.splitlines() if line[:1].isalpha()}
    assert {"lab", "update", "handin"} <= targets
    assert not targets & {"test", "student", "release", "stamp", "notebooks", "instructor-lab"}
    ignored = (release / ".gitignore").read_text().split()
    assert {".venv/", "handin/", ".ipynb_checkpoints/"} <= set(ignored)


def _imports(path, package):
    """The sph_lib modules a file imports, as dotted names (relative imports resolved)."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parts, *([base] if base else [])])
            found.append(base)
            found += [f"{base}.{a.name}" for a in node.names]
    return [name for name in found if name.split(".")[0] == "sph_lib"]


def test_no_shipped_module_imports_one_that_stays_behind(release):
    """Every sph_lib module the release's library imports is in the release too."""
    shipped = {p.relative_to(release) for p in (release / "sph_lib").rglob("*.py")}
    names = {".".join(p.with_suffix("").parts).removesuffix(".__init__") for p in shipped}
    checked = 0
    for path in shipped:
        package = ".".join(path.parent.parts)
        for name in _imports(release / path, package):
            module = name if name in names else name.rsplit(".", 1)[0]
            assert module in names, f"{path} imports {name}, which is not in the release"
            checked += 1
    assert checked > 20


def test_the_release_imports_its_own_library_without_the_instructors_tools(release):
    code = (
        "import importlib.util, sph_lib, sph_lib.course.checks; print(sph_lib.__file__); "
        "print([importlib.util.find_spec(f'sph_lib.course.{m}') for m in ('editions', 'release')])"
    )
    result = subprocess.run(
        [sys.executable, "-c", code],
        cwd=release,
        env={**os.environ, "PYTHONPATH": ""},
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    where, tools = result.stdout.splitlines()
    assert Path(where).parent == release / "sph_lib" and tools == "[None, None]"


# --- no solution and no answer anywhere --------------------------------------------------


def _instructor_parts():
    """Solution lines, answer lines, and the text students may legitimately see."""
    solutions, answers, visible = [], [], []
    for path in LESSONS:
        for cell in nbformat.read(path, as_version=4).cells:
            if cell.cell_type == "code" and BEGIN in cell.source:
                inside = False
                for line in cell.source.splitlines():
                    if line.strip() in (BEGIN, END):
                        inside = line.strip() == BEGIN
                    elif inside and line.strip():
                        solutions.append((path.name, line.strip()))
                    else:
                        visible.append(line)
            elif "answers" in cell.metadata.get("tags", []):
                questions = cell.metadata["student_source"]
                visible.append(questions)
                asked = {line.strip() for line in questions.splitlines()}
                answers += [
                    (path.name, line.strip())
                    for line in cell.source.splitlines()
                    if line.strip() and line.strip() not in asked
                ]
            else:
                visible.append(cell.source)
    return solutions, answers, "\n".join(visible)


def _library_text(release):
    return "\n".join(p.read_text(encoding="utf-8") for p in (release / "sph_lib").rglob("*.py"))


def _every_file_of_every_commit(release):
    """The text of every blob in the release repository (every file of every commit, and any
    object left over), and of every notebook's cells."""
    batch = subprocess.run(
        ["git", "cat-file", "--batch-all-objects", "--batch"], cwd=release, capture_output=True
    ).stdout
    texts, at = [], 0
    while at < len(batch):
        header_end = batch.index(b"\n", at)
        _, kind, size = batch[at:header_end].split()
        content = batch[header_end + 1 : header_end + 1 + int(size)]
        at = header_end + 1 + int(size) + 1
        if kind != b"blob":
            continue
        raw = content.decode("utf-8", "replace")
        texts.append(raw)
        try:  # a notebook's JSON escapes quotes: search its cells' text too
            notebook = nbformat.reads(raw, as_version=4)
        except Exception:
            continue
        texts += [cell.source for cell in notebook.cells]
    return texts


def leaked(lines, texts):
    return sorted({(name, line) for name, line in lines if any(line in t for t in texts)})


def test_no_solution_and_no_answer_appears_in_any_file_of_the_release(release):
    """Every solution line of notebooks/ (each non-empty line inside BEGIN/END SOLUTION,
    stripped) appears in no file of any release commit, unless it is also in what students
    may see by design: the library (which holds the maths the exercises make students
    rebuild; each exercise forbids calling it), or the lessons' own code and prose outside the
    solutions (a line like ``for N in sizes:`` of a loop shown earlier). Such lines prove
    nothing and are left out; the test asserts that they are few (under a quarter) and that
    every lesson has lines checked. The same for the answers of the quiz cells (tagged
    ``answers``): each line of the instructor's text that is not a line of the questions.
    """
    solutions, answers, visible = _instructor_parts()
    legitimate = visible + "\n" + _library_text(release)
    checked = [(n, s) for n, s in solutions if s not in legitimate]
    checked_answers = [(n, s) for n, s in answers if s not in legitimate]
    assert len(checked) >= 0.75 * len(solutions), (len(checked), len(solutions))
    assert len(checked_answers) >= 0.9 * len(answers)
    for path in LESSONS:
        assert sum(n == path.name for n, _ in checked) >= 2, path.name
        assert sum(n == path.name for n, _ in checked_answers) >= 2, path.name
    texts = _every_file_of_every_commit(release)
    assert len(texts) > len(LESSONS) * 20  # notebooks, their cells and the library's files
    assert leaked(checked, texts) == []
    assert leaked(checked_answers, texts) == []
    for marker in ("BEGIN SOLUTION", "END SOLUTION", "student_source"):
        assert not any(marker in t for t in texts), marker
    instructor = {p.read_text(encoding="utf-8") for p in LESSONS}
    assert not instructor & set(texts)  # no instructor notebook, not even in history
    for path in LESSONS:
        cells = nbformat.read(release / path.name, as_version=4).cells
        assert sum(STUB in c.source for c in cells) >= 2, path.name  # a stub per exercise


def test_the_leak_check_finds_a_planted_solution(release):
    """The check above can fail: a solution line or an answer line put in a file is found."""
    solutions, answers, visible = _instructor_parts()
    legitimate = visible + "\n" + _library_text(release)
    line = next(s for _, s in solutions[3:] if s not in legitimate)
    answer = next(s for _, s in answers if s not in legitimate)
    texts = _every_file_of_every_commit(release)
    planted = [*texts, f"def helper():\n    {line}\n", f"Notes: {answer}"]
    assert line in [s for _, s in leaked(solutions, planted)]
    assert answer in [s for _, s in leaked(answers, planted)]
    assert line not in [s for _, s in leaked(solutions, texts)]


# --- releasing again, and what a student gets with nbgitpuller --------------------------


def _free_port():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.fixture
def git_daemon(tmp_path):
    """``git daemon`` serving tmp_path/served on 127.0.0.1; ended by its pid afterwards."""
    served = tmp_path / "served"
    served.mkdir()
    port = _free_port()
    log = (tmp_path / "daemon.log").open("w")
    process = subprocess.Popen(
        [
            "git", "daemon", "--reuseaddr", "--export-all", "--informative-errors",
            f"--base-path={served}", "--listen=127.0.0.1", f"--port={port}", str(served),
        ],
        stdout=log,
        stderr=log,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            assert process.poll() is None, (tmp_path / "daemon.log").read_text()
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                time.sleep(0.1)
        yield served, f"git://127.0.0.1:{port}"
    finally:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
        log.close()


def pull(url, clone):
    from nbgitpuller.pull import GitPuller

    return list(GitPuller(url, str(clone), branch="main").pull())


def edit_markdown(path, index, old, new):
    notebook = nbformat.read(path, as_version=4)
    assert notebook.cells[index].cell_type == "markdown" and old in notebook.cells[index].source
    notebook.cells[index].source = notebook.cells[index].source.replace(old, new, 1)
    nbformat.write(notebook, path)


def append_markdown(path, index, text):
    notebook = nbformat.read(path, as_version=4)
    assert notebook.cells[index].cell_type == "markdown"
    notebook.cells[index].source += text
    nbformat.write(notebook, path)


def solve_first_exercise(path, instructor):
    """What a student's save looks like: the first stub replaced, the cell run, its output."""
    notebook = nbformat.read(path, as_version=4)
    solved = nbformat.read(instructor, as_version=4)
    k = next(i for i, c in enumerate(solved.cells) if BEGIN in c.source)
    body = solved.cells[k].source.split(BEGIN)[1].split(END)[0].strip("\n")
    notebook.cells[k].source = notebook.cells[k].source.replace(
        notebook.cells[k].source.split("\n", 1)[1], body + "\n# my own comment: done"
    )
    check = notebook.cells[k + 1]
    check.execution_count = 2
    check.outputs = [nbformat.v4.new_output("stream", name="stdout", text="Correct: mine\n")]
    notebook.metadata["language_info"] = {"name": "python", "version": "3.11.7"}
    nbformat.write(notebook, path)
    return notebook.cells[k].source


def test_releasing_again_updates_and_pulling_keeps_the_students_work(tmp_path, git_daemon):
    served, address = git_daemon
    source = tmp_path / "notebooks"
    source.mkdir()
    one, two, three = LESSONS[0].name, LESSONS[1].name, LESSONS[2].name
    for path in LESSONS[:2]:
        shutil.copy(path, source / path.name)
    target = served / "release"
    first = build_release(source, target)
    assert first.message.startswith(f"Release: 2 lessons released ({Path(one).stem}, ")
    url = f"{address}/release"

    # the hub's first visit: a shallow clone
    clone = tmp_path / "home" / "sph-course"
    pull(url, clone)
    assert git(clone, "rev-parse", "--is-shallow-repository").strip() == "true"
    mine = solve_first_exercise(clone / one, LESSONS[0])
    (clone / "my_notes.md").write_text("mine\n")

    # the lecturer fixes a typo in lesson 01 and adds lesson 03
    edit_markdown(source / one, 1, "## 1. Theory", "## 1. Theory (revised)")
    shutil.copy(LESSONS[2], source / three)
    second = build_release(source, target)
    subject = second.message.splitlines()[0]
    assert subject == (  # the README's lesson list changed with the new lesson
        f"Release: 1 lesson added ({Path(three).stem}); 1 lesson changed ({Path(one).stem}); "
        "README.md changed"
    )
    assert f"added: {three}" in second.message and f"changed: {one}" in second.message
    assert build_release(source, target).commit is None  # nothing changed: no commit
    assert len(git(target, "rev-list", "HEAD").split()) == 2

    pull(url, clone)
    cells = nbformat.read(clone / one, as_version=4).cells  # a valid notebook after the merge
    nbformat.validate(nbformat.read(clone / one, as_version=4))
    assert "## 1. Theory (revised)" in cells[1].source  # the fix arrived
    assert mine in [c.source for c in cells]  # and the student's solution stayed
    assert (clone / three).read_text() == (target / three).read_text()  # the new lesson
    assert (clone / "my_notes.md").read_text() == "mine\n"

    # a third release: another fix in lesson 01, one in lesson 02
    append_markdown(source / one, 0, "\n\nRevised in the third release.")
    append_markdown(source / two, 1, "\n\nRevised in the third release.")
    third = build_release(source, target)
    assert third.message.splitlines()[0] == (
        f"Release: 2 lessons changed ({Path(one).stem}, {Path(two).stem})"
    )
    pull(url, clone)
    notebook = nbformat.read(clone / one, as_version=4)
    nbformat.validate(notebook)
    sources = [c.source for c in notebook.cells]
    assert mine in sources and "## 1. Theory (revised)" in sources[1]
    assert sources[0].endswith("Revised in the third release.")
    assert notebook.cells[sources.index(mine) + 1].outputs[0]["text"] == "Correct: mine\n"
    assert (clone / two).read_text() == (target / two).read_text()  # untouched: updated
    assert (clone / "my_notes.md").read_text() == "mine\n"
    # the release's history is whole: the first release is an ancestor of the last
    assert len(git(target, "rev-list", "HEAD").split()) == 3
    git(target, "merge-base", "--is-ancestor", first.commit, third.commit)

    # a deleted lesson comes back fresh; the student's Makefile does the same pull
    (clone / two).unlink()
    update = subprocess.run(
        ["make", "update", f"COURSE_PYTHON={sys.executable}"],
        cwd=clone,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert update.returncode == 0, update.stderr
    assert (clone / two).read_text() == (target / two).read_text()
    assert mine in [c.source for c in nbformat.read(clone / one, as_version=4).cells]


# --- bad input ---------------------------------------------------------------------------


def test_bad_arguments_are_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    """In-process through ``main`` (the command line's own entry point): an interpreter start
    costs seconds here, and the fixture above already runs the module as a program."""
    monkeypatch.chdir(ROOT)
    lessons = tmp_path / "lessons"
    lessons.mkdir()
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "file.txt").write_text("x")
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    git(foreign, "init", "-q")
    (foreign / "a.txt").write_text("a")
    git(foreign, "add", "a.txt")
    git(foreign, "-c", "user.name=x", "-c", "user.email=x@y", "commit", "-qm", "Initial")
    unstamped = tmp_path / "unstamped"
    unstamped.mkdir()
    notebook = nbformat.read(LESSONS[0], as_version=4)
    for cell in notebook.cells:
        cell.metadata.pop("nbgrader", None)
    nbformat.write(notebook, unstamped / LESSONS[0].name)
    cases = [
        (["nowhere", "--out", tmp_path / "r1"], "NOTEBOOKS_DIR must be a folder, got 'nowhere'"),
        ([lessons, "--out", tmp_path / "r2"], "NOTEBOOKS_DIR holds no lessons"),
        (["notebooks", "--out", tmp_path / "full"], "which is not empty and not a git repository"),
        (["notebooks", "--out", foreign], "first commit is not a release ('Initial')"),
        (["notebooks", "--out", "."], "--out must not be the project folder or above it"),
        (["notebooks", "--out", "notebooks/rel"], "--out must not be inside notebooks/"),
        ([unstamped, "--out", tmp_path / "r3"], "lessons need stamping first (make stamp)"),
    ]
    for args, message in cases:
        assert main([str(a) for a in args]) == 2, args
        out, err = capsys.readouterr()
        line = err.strip()
        assert not out and "\n" not in line, line
        assert line.startswith("release: error: ") and message in line, line
    assert not (tmp_path / "r3").exists() and not (ROOT / "notebooks" / "rel").exists()
    assert git(foreign, "log", "--format=%s").split("\n")[0] == "Initial"
    assert [p.name for p in (tmp_path / "full").iterdir()] == ["file.txt"]
