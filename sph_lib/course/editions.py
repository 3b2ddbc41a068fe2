"""The two editions of the notebooks, and the nbgrader cell metadata that links them.

The notebooks in ``notebooks/`` are the instructor edition: every exercise's solution sits
between ``### BEGIN SOLUTION`` and ``### END SOLUTION`` in a code cell, followed by a check cell
tagged ``check``; markdown cells tagged ``answers`` hold the instructor's answers, with the
students' version (the questions alone) in ``metadata.student_source``.

Three jobs, one module:

* **Stamping** (:func:`stamp_notebook`, ``python -m sph_lib.course.editions --stamp notebooks``,
  ``make stamp``): derives the nbgrader cell metadata from those markers, deterministically and
  idempotently. Solution cells become nbgrader solution cells, check cells autograded test
  cells with points (locked), every other cell carries no nbgrader metadata. The grade ids
  are ``NN_exK_solution`` and ``NN_exK_check`` (NN from the file name, K the exercise's rank).
  The same pass tags each precomputed player (a cell calling ``precomputed_sweep``) and its
  "Without Python" note ``report-only`` and collapses them in JupyterLab
  (``metadata.jupyter.source_hidden`` / ``outputs_hidden``); the reports show them expanded.
* **The student edition** (:func:`write_student_edition`, ``make student``): made by nbgrader's
  own release preprocessors (the list of ``nbgrader generate_assignment``, less the three that
  need a course database or header files), so that ``make student`` and an nbgrader release
  strip exactly the same: solution blocks become :data:`CODE_STUB`, outputs are cleared, check
  cells are locked and checksummed. One preprocessor of ours joins both pipelines,
  :class:`StudentEditionPreprocessor`: it puts the questions in place of the answers and drops
  the saved widget state. :func:`configure_nbgrader` sets up an nbgrader course the same way.
* **Never losing a student's work**: regenerating writes new and untouched notebooks and
  refuses to overwrite one the student has changed (the edition's ``.edition.json`` holds the
  hash of each notebook as written), unless forced; forcing moves the student's copy to
  ``backups/<time>/`` first.
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import nbformat
from nbconvert.exporters import NotebookExporter
from nbconvert.preprocessors import Preprocessor
from traitlets import Bool

from ..io import atomic_write

__all__ = [
    "BEGIN",
    "CODE_STUB",
    "END",
    "REPORT_ONLY",
    "STUB",
    "EditionResult",
    "SkipReportOnlyPreprocessor",
    "StudentEditionPreprocessor",
    "configure_nbgrader",
    "main",
    "stamp_folder",
    "stamp_notebook",
    "student_notebook",
    "write_student_edition",
]

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
STUB = 'raise NotImplementedError("Exercise: replace this line with your solution")'
CODE_STUB = f"# YOUR CODE HERE\n{STUB}"
"""What a solution block becomes for students (nbgrader's ``ClearSolutions.code_stub``)."""

REPORT_ONLY = "report-only"
"""Tag of the cells that the live notebooks collapse and the reports show: the players."""

PLAYER_CALL = "precomputed_sweep("
PLAYER_NOTE = "**Without Python"
MANIFEST = ".edition.json"
POINTS = 1
"""Points of a check cell unless the cell says otherwise (``metadata.nbgrader.points``)."""


# --- stamping: nbgrader metadata and the collapsed players --------------------------------


def _exercise_prefix(name: str) -> str:
    stem = Path(name).stem
    match = re.match(r"(\d+)_", stem)
    return match.group(1) if match else re.sub(r"[^A-Za-z0-9_-]+", "_", stem)


def _solution_metadata(grade_id: str) -> dict[str, Any]:
    return {
        "grade": False,
        "grade_id": grade_id,
        "locked": False,
        "schema_version": 3,
        "solution": True,
        "task": False,
    }


def _check_metadata(grade_id: str, points: float) -> dict[str, Any]:
    return {
        "grade": True,
        "grade_id": grade_id,
        "locked": True,
        "points": points,
        "schema_version": 3,
        "solution": False,
        "task": False,
    }


def _is_player(cell: Any) -> bool:
    return cell.cell_type == "code" and PLAYER_CALL in cell.source


def _set_report_only(cell: Any, on: bool) -> None:
    tags = list(cell.metadata.get("tags", []))
    if on:
        if REPORT_ONLY not in tags:
            tags.append(REPORT_ONLY)
        cell.metadata["tags"] = tags
        hidden = {"source_hidden": True}
        if cell.cell_type == "code":
            hidden["outputs_hidden"] = True
        cell.metadata["jupyter"] = {**cell.metadata.get("jupyter", {}), **hidden}
    elif REPORT_ONLY in tags:  # no longer a player: undo what an earlier stamp did
        tags.remove(REPORT_ONLY)
        if tags:
            cell.metadata["tags"] = tags
        else:
            cell.metadata.pop("tags")
        jupyter = cell.metadata.get("jupyter", {})
        for key in ("source_hidden", "outputs_hidden"):
            jupyter.pop(key, None)
        if "jupyter" in cell.metadata and not jupyter:
            cell.metadata.pop("jupyter")


def stamp_notebook(notebook: nbformat.NotebookNode, name: str) -> int:
    """Set the nbgrader metadata and the player tags of one notebook, in place.

    Deterministic and idempotent: the result depends only on the cells' sources and tags (and
    on points a lecturer set on a check cell, which are kept), so stamping twice changes
    nothing. Cell sources and outputs are never touched.

    Parameters
    ----------
    notebook : nbformat.NotebookNode
        An instructor notebook.
    name : str
        Its file name; ``NN`` of ``NN_name.ipynb`` starts every grade id.

    Returns
    -------
    int
        The number of cells whose metadata changed.

    Raises
    ------
    ValueError
        If a cell is both a solution and a check, or a markdown cell holds a solution block.
    """
    prefix = _exercise_prefix(name)
    exercise, solutions, changed = 1, 0, 0
    cells = notebook.cells
    for index, cell in enumerate(cells):
        before = json.dumps(cell.metadata, sort_keys=True)
        is_check = cell.cell_type == "code" and "check" in cell.metadata.get("tags", [])
        is_solution = BEGIN in cell.source
        if is_solution and (is_check or cell.cell_type != "code"):
            kind = "check cell" if is_check else f"{cell.cell_type} cell"
            raise ValueError(f"{name}: cell {index} holds {BEGIN!r} but is a {kind}")
        if is_solution:
            solutions += 1
            suffix = "" if solutions == 1 else f"_{solutions}"
            cell.metadata["nbgrader"] = _solution_metadata(
                f"{prefix}_ex{exercise}_solution{suffix}"
            )
        elif is_check:
            old = cell.metadata.get("nbgrader", {})
            points = old.get("points", POINTS) if old.get("grade") else POINTS
            cell.metadata["nbgrader"] = _check_metadata(f"{prefix}_ex{exercise}_check", points)
            exercise, solutions = exercise + 1, 0
        else:
            cell.metadata.pop("nbgrader", None)
        following = cells[index + 1] if index + 1 < len(cells) else None
        note = (
            cell.cell_type == "markdown"
            and cell.source.lstrip().startswith(PLAYER_NOTE)
            and following is not None
            and _is_player(following)
        )
        _set_report_only(cell, _is_player(cell) or note)
        changed += json.dumps(cell.metadata, sort_keys=True) != before
    return changed


def stamp_folder(folder: Path, *, check: bool = False) -> list[Path]:
    """Stamp every ``NN_name.ipynb`` of a folder (see :func:`stamp_notebook`).

    Parameters
    ----------
    folder : pathlib.Path
        The instructor notebooks' folder.
    check : bool, default False
        Only report which notebooks would change; write nothing.

    Returns
    -------
    list of pathlib.Path
        The notebooks that changed (or would change).
    """
    changed = []
    for path in sorted(folder.glob("[0-9][0-9]_*.ipynb")):
        notebook = nbformat.read(path, as_version=4)
        if stamp_notebook(notebook, path.name):
            changed.append(path)
            if not check:
                with atomic_write(path) as handle:
                    nbformat.write(notebook, handle)
    return changed


# --- the student edition ------------------------------------------------------------------


class StudentEditionPreprocessor(Preprocessor):
    """The students' questions in place of the instructor's answers; no saved widget state.

    Runs in both pipelines, ``make student`` and ``nbgrader generate_assignment``
    (:func:`configure_nbgrader`); the solution blocks are stripped by nbgrader's
    ``ClearSolutions``.

    Parameters
    ----------
    **kw
        Passed to :class:`nbconvert.preprocessors.Preprocessor`.
    """

    enabled = Bool(True, help="on by default, as nbgrader's own preprocessors").tag(config=True)

    def preprocess(
        self, nb: nbformat.NotebookNode, resources: dict[str, Any]
    ) -> tuple[nbformat.NotebookNode, dict[str, Any]]:
        """Drop the saved widget state (it belongs to the solved run), then each cell.

        Parameters
        ----------
        nb : nbformat.NotebookNode
            The notebook.
        resources : dict
            The resources of nbconvert, passed through.

        Returns
        -------
        tuple
            The notebook and the resources.
        """
        nb.metadata.pop("widgets", None)
        return super().preprocess(nb, resources)

    def preprocess_cell(
        self, cell: Any, resources: dict[str, Any], index: int
    ) -> tuple[Any, dict[str, Any]]:
        """Replace an answers cell by its questions (``metadata.student_source``).

        Parameters
        ----------
        cell : nbformat.NotebookNode
            The cell.
        resources : dict
            The resources of nbconvert, passed through.
        index : int
            The cell's position in the notebook.

        Returns
        -------
        tuple
            The cell and the resources.
        """
        if cell.cell_type == "markdown" and "answers" in cell.metadata.get("tags", []):
            cell.source = cell.metadata.get("student_source", cell.source)
        cell.metadata.pop("student_source", None)
        return cell, resources


class SkipReportOnlyPreprocessor(Preprocessor):
    """The autograder leaves out the cells tagged ``report-only`` (the precomputed players).

    A player records a sweep of an explorer for the HTML reports and defines nothing that a
    later cell uses (tested on lessons 01 and 06 by the hub's end-to-end grading); it is most
    of a lesson's run time. :func:`configure_nbgrader` puts this step before nbgrader's
    ``Execute``, so autograde runs the lesson without them and the feedback shows a one-line
    note in their place.

    Parameters
    ----------
    **kw
        Passed to :class:`nbconvert.preprocessors.Preprocessor`.
    """

    enabled = Bool(True, help="on by default, as nbgrader's own preprocessors").tag(config=True)
    note = "# A player for the HTML reports (tagged report-only): not run by the autograder."

    def preprocess_cell(
        self, cell: Any, resources: dict[str, Any], index: int
    ) -> tuple[Any, dict[str, Any]]:
        """Replace a report-only code cell by :attr:`note`, without outputs.

        Parameters
        ----------
        cell : nbformat.NotebookNode
            The cell.
        resources : dict
            The resources of nbconvert, passed through.
        index : int
            The cell's position in the notebook.

        Returns
        -------
        tuple
            The cell and the resources.
        """
        if cell.cell_type == "code" and REPORT_ONLY in cell.metadata.get("tags", []):
            cell.source = self.note
            cell.outputs = []
            cell.execution_count = None
        return cell, resources


def _release_preprocessors() -> list[type]:
    """nbgrader's release pipeline, with ours after ClearSolutions."""
    from nbgrader.converters import GenerateAssignment
    from nbgrader.preprocessors import ClearSolutions

    pipeline = list(GenerateAssignment.class_traits()["preprocessors"].default())
    at = pipeline.index(ClearSolutions) + 1
    return [*pipeline[:at], StudentEditionPreprocessor, *pipeline[at:]]


def configure_nbgrader(c: Any) -> None:
    """Set up an nbgrader course: its release is the student edition; autograde skips the players.

    The players (cells tagged ``report-only``) are left out of autograde's run by
    :class:`SkipReportOnlyPreprocessor`. In the course's ``nbgrader_config.py``::

        from sph_lib.course.editions import configure_nbgrader
        c = get_config()
        c.CourseDirectory.course_id = "sph-density"
        configure_nbgrader(c)

    Parameters
    ----------
    c : traitlets.config.Config
        The configuration object of nbgrader (``get_config()``).
    """
    from nbgrader.converters import Autograde

    c.ClearSolutions.code_stub = {"python": CODE_STUB}
    # nbgrader's 30 s per cell is too short for the lessons on a busy machine (seen at a
    # load of 14); the reports allow 300 s too
    c.ExecutePreprocessor.timeout = 300
    c.GenerateAssignment.preprocessors = _release_preprocessors()
    c.Autograde.sanitize_preprocessors = [
        *Autograde.class_traits()["sanitize_preprocessors"].default(),
        SkipReportOnlyPreprocessor,
    ]


def student_notebook(source: Path) -> str:
    """The student edition of one notebook, as the text of an ``.ipynb`` file.

    nbgrader's release preprocessors, less those that need a course database or header files
    (``IncludeHeaderFooter``, ``InstantiateTests``, ``SaveCells``), with
    :class:`StudentEditionPreprocessor`.

    Parameters
    ----------
    source : pathlib.Path
        The instructor notebook (stamped: see :func:`stamp_notebook`).

    Returns
    -------
    str
        The student notebook.
    """
    from nbgrader.preprocessors import (
        ClearSolutions,
        IncludeHeaderFooter,
        InstantiateTests,
        SaveCells,
    )

    exporter = NotebookExporter()
    for kind in _release_preprocessors():
        if kind in (IncludeHeaderFooter, InstantiateTests, SaveCells):
            continue
        step = kind(code_stub={"python": CODE_STUB}) if kind is ClearSolutions else kind()
        exporter.register_preprocessor(step, enabled=True)
    notebook = nbformat.read(source, as_version=4)
    body, _ = exporter.from_notebook_node(notebook, resources={"nbgrader": {}})
    return body


def _digest(text: str | bytes) -> str:
    data = text.encode("utf-8") if isinstance(text, str) else text
    return hashlib.sha256(data).hexdigest()


@dataclass
class EditionResult:
    """What :func:`write_student_edition` did.

    Parameters
    ----------
    written : list of pathlib.Path
        Notebooks written (new, or replacing an untouched copy).
    unchanged : list of pathlib.Path
        Notebooks already up to date.
    kept : list of pathlib.Path
        Notebooks the student changed, left as they are.
    backups : list of pathlib.Path
        Copies of changed notebooks made before forcing.
    """

    written: list[Path] = field(default_factory=list)
    unchanged: list[Path] = field(default_factory=list)
    kept: list[Path] = field(default_factory=list)
    backups: list[Path] = field(default_factory=list)


def write_student_edition(source: Path, target: Path, *, force: bool = False) -> EditionResult:
    """Write or refresh the student edition of every ``NN_name.ipynb`` in ``source``.

    A notebook is written when it is new, or when the copy in ``target`` is the one this
    function wrote last (its hash is in ``target/.edition.json``). A copy the student changed
    (edited, or run and saved) is kept as it is, unless ``force``: then it is first moved to
    ``target/backups/<YYYYmmdd-HHMMSS>/``.

    Parameters
    ----------
    source : pathlib.Path
        The instructor notebooks' folder.
    target : pathlib.Path
        The student edition's folder (created).
    force : bool, default False
        Replace changed notebooks too, after backing them up.

    Returns
    -------
    EditionResult
        What was written, kept and backed up.
    """
    target.mkdir(parents=True, exist_ok=True)
    manifest_path = target / MANIFEST
    try:
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        manifest = {}
    result = EditionResult()
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    for path in sorted(source.glob("[0-9][0-9]_*.ipynb")):
        body = student_notebook(path)
        out = target / path.name
        if out.exists():
            current = out.read_bytes()
            if current == body.encode("utf-8"):
                manifest[path.name] = _digest(current)
                result.unchanged.append(out)
                continue
            if manifest.get(path.name) != _digest(current):  # the student's work
                if not force:
                    result.kept.append(out)
                    continue
                backup = target / "backups" / stamp / path.name
                backup.parent.mkdir(parents=True, exist_ok=True)
                backup.write_bytes(current)
                result.backups.append(backup)
        with atomic_write(out) as handle:
            handle.write(body)
        manifest[path.name] = _digest(body)
        result.written.append(out)
    with atomic_write(manifest_path) as handle:
        json.dump(dict(sorted(manifest.items())), handle, indent=1)
    return result


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: the student edition, or ``--stamp`` the instructor notebooks.

    ``python -m sph_lib.course.editions SOURCE_DIR TARGET_DIR [--force]`` writes the student
    edition, keeping (one line each) the notebooks the student changed: keeping them is a
    success. ``python -m sph_lib.course.editions --stamp DIR [--check]`` stamps the nbgrader
    metadata and the player tags.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments; ``sys.argv[1:]`` when omitted.

    Returns
    -------
    int
        0 on success, changed notebooks kept included; 1 when ``--check`` finds unstamped
        notebooks or a notebook could not be read or written (one line says which); 2 on bad
        arguments.
    """
    parser = argparse.ArgumentParser(
        prog="python -m sph_lib.course.editions",
        description="Write the student edition, or stamp the nbgrader metadata.",
    )
    parser.add_argument("folders", nargs="*", type=Path, help="SOURCE_DIR TARGET_DIR, or DIR")
    parser.add_argument("--stamp", action="store_true", help="stamp the notebooks in DIR")
    parser.add_argument("--check", action="store_true", help="with --stamp: only check")
    parser.add_argument(
        "--force", action="store_true", help="replace changed notebooks (backed up first)"
    )
    parser.add_argument(
        "--keep-changed",
        action="store_true",
        help="keep changed notebooks (the default; accepted for make lab)",
    )
    args = parser.parse_args(argv)
    wanted = 1 if args.stamp else 2
    if len(args.folders) != wanted or not args.folders[0].is_dir():
        shown = " ".join(map(str, args.folders)) or "nothing"
        usage = "--stamp DIR [--check]" if args.stamp else "SOURCE_DIR TARGET_DIR"
        print(f"editions: error: expected {usage}, got {shown}", file=sys.stderr)
        return 2
    if args.stamp:
        changed = stamp_folder(args.folders[0], check=args.check)
        verb = "needs stamping" if args.check else "stamped"
        for path in changed:
            print(f"{verb}: {path}")
        print(f"nbgrader metadata: {len(changed)} notebook(s) {verb} in {args.folders[0]}/")
        return 1 if args.check and changed else 0
    source, target = args.folders
    try:
        result = write_student_edition(source, target, force=args.force)
    except (OSError, ValueError) as error:  # an unreadable notebook, a folder not writable
        print(f"editions: error: {error}", file=sys.stderr)
        return 1
    for path in result.written:
        print(f"wrote {path}")
    for path in result.backups:
        print(f"backed up your changed notebook as {path}")
    for path in result.kept:
        print(
            f"kept {path}: you changed it, so it is not overwritten (make student FORCE=1 "
            f"replaces it after copying yours to {target}/backups/)"
        )
    total = len(result.written) + len(result.unchanged) + len(result.kept)
    print(
        f"student edition: {total} notebook(s) in {target}/ "
        f"({len(result.written)} written, {len(result.unchanged)} up to date, "
        f"{len(result.kept)} kept)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
