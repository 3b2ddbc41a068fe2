"""The course plan: student work counted from the student edition, and each lesson's stated time."""

from pathlib import Path

import nbformat
import pytest

from sph_lib.course import plan

ROOT = Path(__file__).resolve().parents[1]
LESSONS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def test_the_counts_read_the_student_edition(tmp_path):
    """Answers count as their questions, players not at all, solutions by their code lines."""
    cells = [
        nbformat.v4.new_markdown_cell("# Title\n\nTime: about 10 minutes of student work. $x$ y"),
        nbformat.v4.new_markdown_cell("$$a = b$$ two words"),
        nbformat.v4.new_code_cell("print(1)"),
        nbformat.v4.new_code_cell(
            "def f():\n    ### BEGIN SOLUTION\n    # a comment\n\n    a = 1\n    return a\n"
            "    ### END SOLUTION"
        ),
        nbformat.v4.new_code_cell("checks.check_f(f)", metadata={"tags": ["check"]}),
        nbformat.v4.new_code_cell("player()", metadata={"tags": ["report-only"]}),
        nbformat.v4.new_markdown_cell(
            "1. Why? Because.\n2. How? So.",
            metadata={"tags": ["answers"], "student_source": "1. Why?\n2. How?\n3. Where?"},
        ),
    ]
    path = tmp_path / "01_x.ipynb"
    nbformat.write(nbformat.v4.new_notebook(cells=cells), path)
    work = plan.lesson_work(path)
    # words: "Title Time about 10 minutes of student work x y" (10), "two words" (2), and the
    # questions "1 Why 2 How 3 Where" (6)
    assert (work.words, work.equations, work.code_cells) == (18, 1, 1)
    assert (work.exercises, work.solution_lines, work.questions) == (1, 2, 3)
    expected = (
        18 / plan.READING_WORDS_PER_MINUTE
        + plan.MINUTES_PER_EQUATION
        + plan.MINUTES_PER_CODE_CELL
        + plan.MINUTES_PER_EXERCISE
        + 2 * plan.MINUTES_PER_SOLUTION_LINE
        + 3 * plan.MINUTES_PER_QUESTION
    )
    assert work.minutes == pytest.approx(expected)
    assert plan.stated_minutes(path) == 10


def test_a_missing_notebook_is_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match=r"path = .*nope\.ipynb"):
        plan.lesson_work(tmp_path / "nope.ipynb")


def test_the_command_prints_a_row_per_lesson(capsys):
    assert plan.main([str(ROOT / "notebooks")]) == 0
    table, plan_of_sessions = capsys.readouterr().out.strip().split("\n\n")
    assert len(table.splitlines()) == 1 + len(LESSONS)
    sessions = plan_of_sessions.splitlines()[1:]
    taught = [name for row in sessions for name in row.split(":")[1].split()[:-2] if name != "+"]
    assert taught == [path.name[:2] for path in LESSONS]  # every lesson, once, in order


def test_sessions_keep_the_order_and_the_budget():
    works = [
        plan.LessonWork(f"{k:02d}", 0, 0, 0, 0, minutes, 0)
        for k, minutes in enumerate([35, 40, 45, 40, 85, 20, 20], start=1)
    ]
    groups = plan.sessions(works, budget=80)
    assert groups == [["01", "02"], ["03"], ["04"], ["05"], ["06", "07"]]


@pytest.mark.parametrize("path", LESSONS, ids=lambda path: path.name[:2])
def test_every_lesson_states_its_measured_time_and_fits_a_session(path):
    work = plan.lesson_work(path)
    assert plan.stated_minutes(path) == work.rounded_minutes, (
        f"{path.name} states {plan.stated_minutes(path)} minutes; the plan counts "
        f"{work.minutes:.1f} (python -m sph_lib.course.plan)"
    )
    assert work.rounded_minutes <= plan.LESSON_MINUTES + 5  # "about" 60, every lesson


def test_the_plan_groups_every_lesson_into_sessions_within_the_budget():
    works = [plan.lesson_work(path) for path in LESSONS]
    minutes = {work.name: work.rounded_minutes for work in works}
    for group in plan.sessions(works):
        assert len(group) == 1 or sum(minutes[name] for name in group) <= plan.SESSION_WORK_MINUTES
