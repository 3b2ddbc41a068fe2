"""The suite's notebook runs (tests/notebook_runs.py): strict nbval on a single run of each
notebook. A changed output, a cell that raises, a missing or an unexpected output fail; the
nbval tags and the sanitize file work; a test reading a run does not execute it again."""

import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_notebook, new_output

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.notebook  # executes (small) notebooks in kernels
IGNORE = "nbval-ignore-output"


def saved(source, *outputs, tags=()):
    """A code cell as an executed, saved notebook holds it."""
    cell = new_code_cell(source, execution_count=1, outputs=list(outputs))
    if tags:
        cell.metadata["tags"] = list(tags)
    return cell


def stream(text):
    return new_output("stream", name="stdout", text=text)


def write(path, *cells):
    kernelspec = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(new_notebook(cells=list(cells), metadata={"kernelspec": kernelspec}), path)


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    """One inner pytest session over four small notebooks and a test reading a run."""
    folder = tmp_path_factory.mktemp("runs")
    write(
        folder / "good.ipynb",
        saved("print(1 + 1)", stream("2\n")),
        saved("3 * 7", new_output("execute_result", data={"text/plain": "21"}, execution_count=1)),
        saved("import random\nprint(random.random())", stream("0.5\n"), tags=[IGNORE]),
        saved("import time\nprint(f'took {time.perf_counter()} s')", stream("took 1.0 s\n")),
        saved(
            "raise ValueError('expected')",
            new_output("error", ename="ValueError", evalue="expected", traceback=[]),
            tags=["raises-exception"],
        ),
    )
    write(folder / "changed.ipynb", saved("print(1 + 1)", stream("3\n")))
    write(
        folder / "error.ipynb",
        saved("x = 1"),
        saved("1 / 0"),
        saved("print(x)", stream("1\n")),
    )
    write(folder / "fields.ipynb", saved("x = 5", stream("5\n")), saved("print('extra')"))
    (folder / "sanitize.cfg").write_text("regex: took [0-9.e+-]+ s\nreplace: took T s\n")
    (folder / "test_reads_a_run.py").write_text(
        "from pathlib import Path\n\n"
        "def test_reads_the_run(notebook_runs):\n"
        "    notebook = notebook_runs.result(Path(__file__).parent / 'good.ipynb')\n"
        "    assert notebook.cells[0].outputs[0].text == '2\\n'\n"
        "    assert notebook.cells[1].execution_count == 2\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "tests"), str(ROOT)])}
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-p",
            "notebook_runs",
            "-p",
            "no:cacheprovider",
            "--nbval",
            "--nbval-current-env",
            f"--nbval-sanitize-with={folder / 'sanitize.cfg'}",
            "-rA",
            str(folder),
        ],
        cwd=folder,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


def outcome(result, name):
    """The outcome of one test in the ``-rA`` summary: PASSED, FAILED or ERROR."""
    found = re.findall(
        rf"^(PASSED|FAILED|ERROR) \S*{re.escape(name)}(?: - .*)?$", result.stdout, re.M
    )
    assert len(found) == 1, (name, result.stdout[-3000:])
    return found[0]


def test_matching_outputs_tags_and_the_sanitize_file_pass(session):
    for cell in range(5):
        assert outcome(session, f"good.ipynb::Cell {cell}") == "PASSED", session.stdout[-3000:]


def test_a_changed_output_fails_and_says_which(session):
    assert outcome(session, "changed.ipynb::Cell 0") == "FAILED"
    assert "Cell outputs differ" in session.stdout
    assert "'3\\n' == '2\\n'" in session.stdout or "- 3" in session.stdout


def test_a_cell_that_raises_fails_and_the_kernel_goes_on(session):
    assert outcome(session, "error.ipynb::Cell 0") == "PASSED"
    assert outcome(session, "error.ipynb::Cell 1") == "FAILED"
    assert "Cell execution caused an exception" in session.stdout
    assert "ZeroDivisionError" in session.stdout
    assert outcome(session, "error.ipynb::Cell 2") == "PASSED"  # like nbval: later cells run


def test_a_missing_or_an_unexpected_output_fails(session):
    assert outcome(session, "fields.ipynb::Cell 0") == "FAILED"
    assert "Missing output fields from running code: {'stdout'}" in session.stdout
    assert outcome(session, "fields.ipynb::Cell 1") == "FAILED"
    assert "Unexpected output fields from running code: {'stdout'}" in session.stdout


def test_the_session_fails_and_each_notebook_ran_once(session):
    assert session.returncode == 1, session.stdout[-3000:]
    assert outcome(session, "test_reads_the_run") == "PASSED"
    assert "notebook runs: 4 notebook(s) in 4 kernel(s)" in session.stdout
    assert "4 failed, 8 passed" in session.stdout


def test_the_exercise_slice_keeps_answers_checks_their_users_and_what_they_read():
    from notebook_runs import exercise_slice

    def cell(source, kind=""):
        made = new_code_cell(source)
        if kind:
            made.metadata["nbgrader"] = {"solution": kind == "answer", "grade": kind == "check"}
        return made

    notebook = new_notebook(
        cells=[
            cell("%matplotlib inline\nimport numpy as np"),  # 0: read by the answer
            cell("x = np.linspace(0, 1, 5)\nslow = sum(range(10**6))"),  # 1: read by a user
            cell("mask = x > 0"),  # 2: read by 3
            cell("x = x[mask]  # reads the x of 1"),  # 3: read by a user
            cell("def f(y):\n    z = y + 1\n    return np.sum(z)", "answer"),  # 4
            cell("assert f(np.zeros(2)) == 2", "check"),  # 5
            cell("y = 3  # not read by the exercises"),  # 6
            cell("try:\n    r = f(x)\nexcept NotImplementedError:\n    r = None"),  # 7: a user
            cell("print(r)  # uses the answer through r"),  # 8
            cell("for k in range(3):\n    print(k, slow, y)"),  # 9: nothing of the answer
            cell("%timeit f(x)"),  # 10: a user, through a magic
            cell("r = 0\nprint(r)"),  # 11: r bound again by the instructor's code
        ]
    )
    needed, answers = exercise_slice(notebook)
    assert answers == {"f"}
    assert needed == [0, 1, 2, 3, 4, 5, 7, 8, 10]  # f's own y and z are not the notebook's


def test_notebooks_run_together_share_a_kernel_but_no_names(tmp_path):
    """The student edition's exercises run in one kernel: the namespace is reset between them."""
    from notebook_runs import NotebookRuns

    write(tmp_path / "01_a.ipynb", saved("x = 1\nimport os\nprint(os.getpid())"))
    write(tmp_path / "02_b.ipynb", saved("print(x)"), saved("import os\nprint(os.getpid())"))
    runs = NotebookRuns(tmp_path / "cache", jobs=1)
    try:
        paths = [tmp_path / "01_a.ipynb", tmp_path / "02_b.ipynb"]
        runs.submit_together(paths)
        first, second = (runs.result(p) for p in paths)
    finally:
        runs.close()
    assert (runs.executions, runs.notebooks) == (1, 2)
    assert [c.source for c in second.cells] == ["print(x)", "import os\nprint(os.getpid())"]
    [error] = second.cells[0].outputs
    assert (error.output_type, error.ename) == ("error", "NameError")
    assert first.cells[0].outputs[0].text == second.cells[1].outputs[0].text  # one process
    assert any((tmp_path / "cache" / "executed").rglob("02_b.ipynb"))
