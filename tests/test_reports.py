"""`make report`: progress, the index, a failing notebook, a student's unfinished edition."""

import html
import re
import subprocess
import sys

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from sph_lib.course.reports import ASSETS, CDN, asset_cache, notebook_title_and_summary


def make_notebook(path, title, *codes, summary="A one-line summary."):
    cells = [new_markdown_cell(f"# {title}\n\nSome text with $x^2$.")]
    cells += [new_code_cell(code) for code in codes]
    notebook = new_notebook(
        cells=cells,
        metadata={
            "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
            "summary": summary,
        },
    )
    nbformat.write(notebook, path)


def run_reports(*args):
    return subprocess.run(
        [sys.executable, "-m", "sph_lib.course.reports", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_a_failing_notebook_stops_the_report_and_earlier_reports_stay(tmp_path):
    lessons = tmp_path / "lessons"
    lessons.mkdir()
    make_notebook(lessons / "01_good.ipynb", "01 · Good", "print(1 + 1)")
    make_notebook(lessons / "02_bad.ipynb", "02 · Bad", "x = 1", "1 / 0", "print('never')")
    make_notebook(lessons / "03_later.ipynb", "03 · Later", "print(3)")
    out = tmp_path / "reports"
    result = run_reports(lessons, "--out", out)
    assert result.returncode == 1
    assert "[1/3] 01_good.ipynb: executing ... done in" in result.stdout
    assert "[2/3] 02_bad.ipynb: executing ... failed" in result.stdout
    assert (
        "report stopped: 02_bad.ipynb failed in code cell 2 ('1 / 0'): "
        "ZeroDivisionError: division by zero"
    ) in result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["01_good.html"]


def test_allow_errors_keeps_going_and_the_index_says_so(tmp_path):
    lessons = tmp_path / "student"
    lessons.mkdir()
    make_notebook(
        lessons / "01_todo.ipynb",
        "01 · To do",
        "raise NotImplementedError('Exercise: replace this line with your solution')",
    )
    make_notebook(lessons / "02_done.ipynb", "02 · Done", "print(2)", summary="Second lesson.")
    out = tmp_path / "handin"
    result = run_reports(lessons, "--out", out, "--allow-errors")
    assert result.returncode == 0, result.stderr
    assert "errors kept in 1 place(s): NotImplementedError: Exercise: replace this" in result.stdout
    assert re.search(
        rf"reports written to {re.escape(str(out))}/: index.html and 2 report", result.stdout
    )
    index = (out / "index.html").read_text()
    assert index.index('href="01_todo.html"') < index.index('href="02_done.html"')
    assert ">01 · To do</a>" in index and "<p>Second lesson.</p>" in index
    assert "Ran with errors in 1 place(s):" in index
    assert "<strong>01 · To do</strong>: NotImplementedError: Exercise" in index
    assert "NotImplementedError" in (out / "01_todo.html").read_text()


def test_bad_arguments(tmp_path):
    result = run_reports(tmp_path / "nothing.txt", "--out", tmp_path / "o")
    assert result.returncode == 2
    assert result.stderr.startswith("report: error: not a notebook or a folder of notebooks")
    result = run_reports(tmp_path, "--out", tmp_path / "o")
    assert result.returncode == 2 and "no notebooks (NN_name.ipynb) found" in result.stderr


def test_assets_are_cached_outside_the_repository_and_pinned(monkeypatch, tmp_path):
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    monkeypatch.delenv("SPH_ASSET_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert asset_cache() == tmp_path / "sph-course" / "assets"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert root not in asset_cache().resolve().parents
    monkeypatch.setenv("SPH_ASSET_CACHE", str(tmp_path / "mine"))
    assert asset_cache() == tmp_path / "mine"
    for asset in ASSETS.values():
        assert re.fullmatch(r"\d+\.\d+\.\d+", asset.version)
        assert asset.integrity.startswith("sha512-")


@pytest.mark.parametrize(
    "name",
    [
        "01_particles_and_smoothing_length",
        "05_results_and_discussion",
        "10_sph_interpolation",
        "11_gradients_and_convergence",
    ],
)
def test_every_lesson_has_a_title_and_a_summary(name):
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "notebooks" / f"{name}.ipynb"
    title, summary = notebook_title_and_summary(nbformat.read(path, as_version=4))
    assert title.startswith(name[:2] + " · ") and len(summary) > 40


def test_the_index_lists_every_failing_exercise_by_its_title(tmp_path):
    lessons = tmp_path / "student"
    lessons.mkdir()
    stub = "raise NotImplementedError('Exercise: replace this line with your solution')"
    cells = [
        new_markdown_cell("# 01 · Two exercises"),
        new_markdown_cell("## 3. Exercises\n\n### Exercise 1: the sum\nWrite it."),
        new_code_cell(f"def f():\n    {stub}"),
        new_code_cell("f()"),
        new_markdown_cell("### Exercise 2: the loop"),
        new_code_cell("print('done')"),
        new_markdown_cell("### Exercise 3: the search"),
        new_code_cell("assert 1 == 2, 'wrong answer'"),
    ]
    notebook = new_notebook(cells=cells, metadata={"kernelspec": {"name": "python3",
        "display_name": "Python 3", "language": "python"}})  # fmt: skip
    nbformat.write(notebook, lessons / "01_two.ipynb")
    out = tmp_path / "handin"
    result = run_reports(lessons, "--out", out, "--allow-errors")
    assert result.returncode == 0, result.stderr
    index = (out / "index.html").read_text()
    assert "Ran with errors in 2 place(s):" in index
    assert "<strong>Exercise 1: the sum</strong>: NotImplementedError: Exercise" in index
    assert "<strong>Exercise 3: the search</strong>: AssertionError: wrong answer" in index
    assert "Exercise 2" not in index
    assert "<main>" in index and '<nav aria-label="Lessons">' in index


def test_figures_get_alt_text_from_the_figure_or_a_caption_and_no_cdn_is_left(tmp_path):
    lessons = tmp_path / "lessons"
    lessons.mkdir()
    plot = "import matplotlib.pyplot as plt\nfig, ax = plt.subplots()\nax.plot([0, 1], [1, 0]);\n"
    make_notebook(
        lessons / "01_figures.ipynb",
        "01 · Figures",
        plot + 'ax.set(title="Density at the edge", xlabel="$x$", ylabel=r"$\\rho / n$");',
        plot + 'ax.set_title("ignored");',
    )
    notebook = nbformat.read(lessons / "01_figures.ipynb", as_version=4)
    notebook.cells[2].metadata["caption"] = "A falling line: the lesson's own words."
    nbformat.write(notebook, lessons / "01_figures.ipynb")
    out = tmp_path / "reports"
    assert run_reports(lessons, "--out", out).returncode == 0
    text = (out / "01_figures.html").read_text()
    images = [tag for tag in re.findall(r"<img[^>]*>", text) if "data:image/png" in tag]
    alts = [html.unescape(re.search(r'alt="([^"]*)"', tag).group(1)) for tag in images]
    assert alts == [
        "Figure: “Density at the edge”, ρ / n against x.",
        "A falling line: the lesson's own words.",
    ]
    assert "No description has been provided" not in text
    # the inlined scripts (require.js, widget renderer, MathJax) keep no CDN address at all
    assert CDN.search(text) is None, CDN.search(text)


def test_executed_notebooks_are_exported_as_they_are_without_a_kernel(tmp_path):
    """--executed (the test suite's single run of each lesson): no kernel, nothing re-run."""
    lessons = tmp_path / "executed"
    lessons.mkdir()
    make_notebook(lessons / "01_ran.ipynb", "01 · Ran", "raise SystemExit('never run again')")
    notebook = nbformat.read(lessons / "01_ran.ipynb", as_version=4)
    notebook.cells[1].execution_count = 1
    notebook.cells[1].outputs = [
        nbformat.v4.new_output("stream", name="stdout", text="the saved output\n")
    ]
    nbformat.write(notebook, lessons / "01_ran.ipynb")
    out = tmp_path / "reports"
    result = run_reports(lessons, "--out", out, "--executed")
    assert result.returncode == 0, result.stderr
    assert "[1/1] 01_ran.ipynb: exporting (executed before) ... done in" in result.stdout
    assert "the saved output" in (out / "01_ran.html").read_text()
    # an error saved in it stops the report, unless allowed; an unexecuted notebook is refused
    notebook.cells[1].outputs = [
        nbformat.v4.new_output("error", ename="KeyError", evalue="'n'", traceback=[])
    ]
    nbformat.write(notebook, lessons / "01_ran.ipynb")
    make_notebook(lessons / "02_not_run.ipynb", "02 · Not run", "print(2)")
    result = run_reports(lessons, "--out", out, "--executed")
    assert result.returncode == 1
    assert (
        "report stopped: 01_ran.ipynb failed in code cell 1 (\"raise SystemExit('never run "
        "again')\"): KeyError: 'n'"
    ) in result.stderr
    result = run_reports(lessons, "--out", out, "--executed", "--allow-errors")
    assert result.returncode == 1
    assert "errors kept in 1 place(s): KeyError: 'n'" in result.stdout
    assert (
        "report stopped: 02_not_run.ipynb is not executed (code cell 1 has no execution count): "
        "execute it first, or leave out --executed"
    ) in result.stderr
