"""A hand-in without a hub: one zip of a student's notebooks and their HTML reports.

``make handin`` or ``python -m sph_lib.course.handin [--id ID] [--notebooks DIR] [--out DIR]``
executes the student's lessons and exports their reports with
:func:`.reports.build_reports` (errors allowed: an exercise not done yet shows its error), and
writes ``handin/<ID>.zip`` atomically (a temporary file renamed into place, as
:func:`sph_lib.io.atomic_write` does), so there is never a half-written zip. Inside it::

    <ID>/NN_name.ipynb           the student's notebooks, as saved
    <ID>/reports/NN_name.html    their reports
    <ID>/reports/index.html      the index, with every exercise that failed

The instructor imports a folder of these with nbgrader's ``zip_collect`` and grades them with
``autograde``: :func:`configure_zip_collect` sets the collector's :data:`NAMED_REGEXP`, which
reads the student's ID from the folder inside the zip (so a learning platform may rename the
zip files themselves).
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..io import atomic_write
from .reports import ReportError, build_reports

__all__ = [
    "ID_PATTERN",
    "NAMED_REGEXP",
    "HandinError",
    "check_student_id",
    "configure_zip_collect",
    "main",
    "write_handin_zip",
]

ID_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9._@-]{0,63}")
"""A student ID that is a safe file name on every system: ASCII letters, digits, ``. _ - @``,
starting with a letter or a digit, at most 64 characters."""
ID_RULE = "letters, digits, '.', '_', '-' or '@', starting with a letter or digit, at most 64"
NAMED_REGEXP = (
    r".*[/\\](?P<student_id>[A-Za-z0-9][A-Za-z0-9._@-]*)[/\\]"
    r"(?P<file_id>[0-9][0-9]_[^/\\]+\.ipynb)$"
)
"""nbgrader's ``FileNameCollectorPlugin.named_regexp`` for these zips: the student ID is the
folder that holds the notebook, the file id the notebook's name. zip_collect matches it against
each extracted file's full path, ``downloaded/<assignment>/extracted/<zip name>/<ID>/NN_x.ipynb``;
the reports (``.html``) are skipped by the collector's ``valid_ext``."""
LESSON_GLOB = "[0-9][0-9]_*.ipynb"


class HandinError(ValueError):
    """Bad input for the hand-in: the message names the argument and the value."""


def check_student_id(student_id: str) -> str:
    """Return the ID if it is a safe file name (:data:`ID_PATTERN`), else raise.

    Parameters
    ----------
    student_id : str
        The student's ID, as typed.

    Returns
    -------
    str
        The same ID.

    Raises
    ------
    HandinError
        If it is empty, or not a safe file name.
    """
    if not student_id:
        raise HandinError("--id must not be empty, got ''")
    if ID_PATTERN.fullmatch(student_id) is None:
        raise HandinError(f"--id must be a safe file name ({ID_RULE}), got {student_id!r}")
    return student_id


def write_handin_zip(
    student_id: str, notebooks: Sequence[Path], reports: Sequence[Path], target: Path
) -> Path:
    """Write the hand-in zip atomically: ``<ID>/`` the notebooks, ``<ID>/reports/`` the reports.

    Parameters
    ----------
    student_id : str
        The student's ID (checked with :func:`check_student_id`).
    notebooks : sequence of pathlib.Path
        The student's notebooks.
    reports : sequence of pathlib.Path
        Their HTML reports and the index.
    target : pathlib.Path
        The zip to write; its folder must exist. If anything fails, an earlier ``target``
        stays as it was and no temporary file is left.

    Returns
    -------
    pathlib.Path
        ``target``.
    """
    check_student_id(student_id)
    with atomic_write(target, "wb") as handle:
        with zipfile.ZipFile(handle, "w", compression=zipfile.ZIP_DEFLATED) as archive:
            for path in notebooks:
                archive.write(path, f"{student_id}/{path.name}")
            for path in reports:
                archive.write(path, f"{student_id}/reports/{path.name}")
    return target


def configure_zip_collect(c: Any) -> None:
    """Set up nbgrader's ``zip_collect`` for these hand-ins.

    In the course's ``nbgrader_config.py``, next to :func:`.editions.configure_nbgrader`::

        from sph_lib.course.handin import configure_zip_collect
        configure_zip_collect(c)

    which amounts to::

        c.FileNameCollectorPlugin.named_regexp = NAMED_REGEXP
        c.FileNameCollectorPlugin.valid_ext = [".ipynb"]
        c.ZipCollectApp.strict = True

    ``strict`` skips notebooks that are not in the assignment's release (a student hands in
    every lesson; an assignment may be one of them).

    Parameters
    ----------
    c : traitlets.config.Config
        The configuration object of nbgrader (``get_config()``).
    """
    c.FileNameCollectorPlugin.named_regexp = NAMED_REGEXP
    c.FileNameCollectorPlugin.valid_ext = [".ipynb"]
    c.ZipCollectApp.strict = True


def _default_notebooks() -> Path:
    """``student/`` in the course repository (``make student``), else the current folder."""
    student = Path("student")
    return student if student.is_dir() and any(student.glob(LESSON_GLOB)) else Path(".")


def _ask_id() -> str:
    if not sys.stdin.isatty():
        raise HandinError(
            "--id is needed when standard input is not a terminal to ask for it, got none"
        )
    try:
        return input("Your student ID: ").strip()
    except EOFError:
        return ""


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``python -m sph_lib.course.handin [--id ID] [--notebooks DIR] [--out DIR]``.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments; ``sys.argv[1:]`` when omitted.

    Returns
    -------
    int
        0 on success, 1 when the reports cannot be built, 2 on bad input, 130 on Ctrl-C.
    """
    parser = argparse.ArgumentParser(
        prog="python -m sph_lib.course.handin",
        description="Write handin/<ID>.zip: your notebooks and their HTML reports.",
    )
    parser.add_argument("--id", help="your student ID (asked for when not given)")
    parser.add_argument(
        "--notebooks",
        type=Path,
        help="the folder of your lessons (default: student/ if it holds lessons, else .)",
    )
    parser.add_argument("--out", type=Path, default=Path("handin"), help="where the zip goes")
    args = parser.parse_args(argv)
    folder = args.notebooks if args.notebooks is not None else _default_notebooks()
    try:
        notebooks = sorted(folder.glob(LESSON_GLOB)) if folder.is_dir() else []
        if not notebooks:
            raise HandinError(
                f"--notebooks must be a folder holding your lessons ({LESSON_GLOB}), "
                f"got {str(folder)!r}"
            )
        if args.out.exists() and not args.out.is_dir():
            raise HandinError(f"--out must be a folder, got {str(args.out)!r}, a file")
        student_id = check_student_id(_ask_id() if args.id is None else args.id)
    except HandinError as error:
        print(f"handin: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(file=sys.stderr)
        return 130
    target = args.out / f"{student_id}.zip"
    try:
        args.out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(prefix=".handin-", dir=args.out) as scratch:
            reports = build_reports(notebooks, Path(scratch), allow_errors=True)
            write_handin_zip(student_id, notebooks, reports, target)
    except KeyboardInterrupt:
        print("\nhandin: interrupted; no zip written", file=sys.stderr)
        return 130
    except (ReportError, OSError) as error:
        print(f"\nhandin: error: {error}; no zip written", file=sys.stderr)
        return 1
    size = target.stat().st_size / 2**20
    print(
        f"handed in: {target} ({len(notebooks)} notebook(s) and their reports, {size:.1f} MB): "
        "upload this file where your lecturer asks"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
