"""The course plan: how much student work each lesson asks for, and the 90-minute sessions.

A lesson's student time is estimated from the **student edition** (what a student works:
the questions in place of the answers, a stub in place of each solution, no precomputed
players) by counting what a student does in it and pricing each piece:

* reading the prose, at :data:`READING_WORDS_PER_MINUTE` (inline mathematics counts as one
  word, each display equation costs :data:`MINUTES_PER_EQUATION` to follow);
* running each code cell and looking at what it prints or draws,
  :data:`MINUTES_PER_CODE_CELL`;
* each exercise: reading it and running its check, :data:`MINUTES_PER_EXERCISE`, plus
  :data:`MINUTES_PER_SOLUTION_LINE` for every line of code the reference solution needs
  (blank lines and comments not counted): writing, running and correcting it;
* each quiz question, :data:`MINUTES_PER_QUESTION`.

The rates are stated here, so the estimate can be argued with and re-priced; the counts are
measured from the notebooks. Each lesson states its time in its first cell as
``Time: about N minutes of student work``; ``tests/test_plan.py`` holds that line to this
estimate (rounded to 5 minutes) and to the :data:`SESSION_MINUTES` budget.

``python -m sph_lib.course.plan [notebooks]`` prints the table.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import nbformat

from .editions import BEGIN, END, REPORT_ONLY

__all__ = [
    "LESSON_MINUTES",
    "MINUTES_PER_CODE_CELL",
    "MINUTES_PER_EQUATION",
    "MINUTES_PER_EXERCISE",
    "MINUTES_PER_QUESTION",
    "MINUTES_PER_SOLUTION_LINE",
    "READING_WORDS_PER_MINUTE",
    "SESSION_MINUTES",
    "SESSION_WORK_MINUTES",
    "LessonWork",
    "lesson_work",
    "main",
    "sessions",
    "stated_minutes",
]

READING_WORDS_PER_MINUTE = 150.0
"""Careful reading of technical prose (general prose is read at 200 to 250 words a minute)."""
MINUTES_PER_EQUATION = 0.5
MINUTES_PER_CODE_CELL = 0.5
MINUTES_PER_EXERCISE = 5.0
MINUTES_PER_SOLUTION_LINE = 1.0
MINUTES_PER_QUESTION = 2.0
SESSION_MINUTES = 90
"""A class: 90 minutes."""
LESSON_MINUTES = 60
"""The most student work one lesson may ask for (about: the stated time is rounded to 5)."""
SESSION_WORK_MINUTES = 80
"""The most student work one session holds, leaving 10 minutes for the lecturer's start and end."""

TIME_LINE = re.compile(r"Time: about (\d+) minutes of student work")
_DISPLAY = re.compile(r"\$\$.*?\$\$", flags=re.S)
_INLINE = re.compile(r"\$[^$\n]+\$")
_WORD = re.compile(r"[A-Za-z0-9']+")
_QUESTION = re.compile(r"^\s*\d+\.\s", flags=re.M)
_SOLUTION = re.compile(re.escape(BEGIN) + r"\n(.*?)" + re.escape(END), flags=re.S)


@dataclass(frozen=True)
class LessonWork:
    """What a lesson's student edition asks of a student, counted, and its priced time.

    Parameters
    ----------
    name : str
        The notebook's file name.
    words : int
        Words of prose (inline mathematics one word each).
    equations : int
        Display equations.
    code_cells : int
        Code cells to run, other than solutions and checks.
    exercises : int
        Exercises (check cells).
    solution_lines : int
        Lines of code in the reference solutions, blank lines and comments not counted.
    questions : int
        Quiz questions.
    """

    name: str
    words: int
    equations: int
    code_cells: int
    exercises: int
    solution_lines: int
    questions: int

    @property
    def minutes(self) -> float:
        """The estimated student time in minutes, from the rates of this module."""
        return (
            self.words / READING_WORDS_PER_MINUTE
            + self.equations * MINUTES_PER_EQUATION
            + self.code_cells * MINUTES_PER_CODE_CELL
            + self.exercises * MINUTES_PER_EXERCISE
            + self.solution_lines * MINUTES_PER_SOLUTION_LINE
            + self.questions * MINUTES_PER_QUESTION
        )

    @property
    def rounded_minutes(self) -> int:
        """:attr:`minutes` rounded to the nearest 5, as the lesson states it."""
        return int(5 * round(self.minutes / 5))


def lesson_work(path: Path) -> LessonWork:
    """Count the student work in the lesson at ``path`` (an instructor notebook).

    Parameters
    ----------
    path : Path
        An instructor notebook (``notebooks/NN_name.ipynb``).

    Returns
    -------
    LessonWork
        The counts, read as the student edition shows them.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"path = {str(path)!r} is not a notebook file")
    notebook = nbformat.read(path, as_version=4)
    words = equations = code = exercises = lines = questions = 0
    for cell in notebook.cells:
        tags = cell.metadata.get("tags", [])
        if REPORT_ONLY in tags:
            continue
        if cell.cell_type == "markdown":
            source = cell.metadata.get("student_source", cell.source)
            equations += len(_DISPLAY.findall(source))
            text = _INLINE.sub(" x ", _DISPLAY.sub(" ", source))
            words += len(_WORD.findall(text))
            if "answers" in tags:
                questions += len(_QUESTION.findall(source))
        elif cell.cell_type == "code":
            if "check" in tags:
                exercises += 1
                continue
            solution = _SOLUTION.search(cell.source)
            if solution is None:
                code += 1
                continue
            lines += sum(
                1
                for line in solution.group(1).splitlines()
                if line.strip() and not line.strip().startswith("#")
            )
    return LessonWork(path.name, words, equations, code, exercises, lines, questions)


def stated_minutes(path: Path) -> int | None:
    """The time the lesson states in its first cell, or None where it states none.

    Parameters
    ----------
    path : Path
        An instructor notebook.

    Returns
    -------
    int or None
        The minutes of ``Time: about N minutes of student work``.
    """
    notebook = nbformat.read(Path(path), as_version=4)
    if not notebook.cells:
        return None
    found = TIME_LINE.search(notebook.cells[0].source)
    return int(found.group(1)) if found else None


def sessions(work: Sequence[LessonWork], budget: float = SESSION_WORK_MINUTES) -> list[list[str]]:
    """Group the lessons, in order, into sessions of at most ``budget`` minutes of student work.

    Each session takes the next lesson, and the one after it too while the two fit the budget;
    a lesson longer than the budget has a session of its own.

    Parameters
    ----------
    work : sequence of LessonWork
        The lessons, in the order they are taught.
    budget : float, default SESSION_WORK_MINUTES
        Student minutes a session holds.

    Returns
    -------
    list of list of str
        The lessons' names, session by session.

    Examples
    --------
    >>> a, b, c = (LessonWork(name, 0, 0, 0, 0, minutes, 0) for name, minutes in
    ...            (("01", 30), ("02", 40), ("03", 70)))
    >>> sessions([a, b, c])
    [['01', '02'], ['03']]
    """
    groups: list[list[str]] = []
    total = budget + 1.0
    for lesson in work:
        if groups and total + lesson.rounded_minutes <= budget:
            groups[-1].append(lesson.name)
            total += lesson.rounded_minutes
        else:
            groups.append([lesson.name])
            total = lesson.rounded_minutes
    return groups


def main(argv: Sequence[str] | None = None) -> int:
    """Print the student-work table of every lesson in a folder.

    Parameters
    ----------
    argv : sequence of str, optional
        The command line (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status, 0.
    """
    parser = argparse.ArgumentParser(
        prog="python -m sph_lib.course.plan",
        description="Student work per lesson, counted from the student edition and priced.",
    )
    parser.add_argument("folder", nargs="?", default="notebooks", type=Path)
    args = parser.parse_args(argv)
    paths = sorted(args.folder.glob("[0-9][0-9]_*.ipynb"))
    if not paths:
        parser.error(f"folder = {str(args.folder)!r} holds no lesson (NN_name.ipynb)")
    print(
        f"{'lesson':42} {'words':>6} {'eqs':>4} {'cells':>5} {'ex':>3} {'lines':>5} "
        f"{'quiz':>4} {'minutes':>8} {'stated':>7}"
    )
    for path in paths:
        work = lesson_work(path)
        stated = stated_minutes(path)
        print(
            f"{work.name[:42]:42} {work.words:6d} {work.equations:4d} {work.code_cells:5d} "
            f"{work.exercises:3d} {work.solution_lines:5d} {work.questions:4d} "
            f"{work.minutes:8.0f} {stated if stated is not None else '-':>7}"
        )
    works = [lesson_work(path) for path in paths]
    minutes = {work.name: work.rounded_minutes for work in works}
    print(
        f"\nSessions of {SESSION_MINUTES} minutes, at most {SESSION_WORK_MINUTES} of student work:"
    )
    for k, group in enumerate(sessions(works), start=1):
        names = " + ".join(name[:2] for name in group)
        print(f"  session {k:2d}: {names:10} {sum(minutes[n] for n in group):4d} minutes")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
