"""The student edition of the notebooks, made with nbconvert's preprocessor machinery.

The notebooks in ``notebooks/`` are the instructor edition: every exercise's solution sits
between ``### BEGIN SOLUTION`` and ``### END SOLUTION`` (the markers nbgrader uses). The student
edition replaces each such block by a stub that raises ``NotImplementedError``, replaces each
markdown cell tagged ``answers`` by its questions alone (kept in ``metadata.student_source``),
clears every output and execution count, and keeps everything else, check cells included.

Command line: ``python -m sph_lib.course.editions SOURCE_DIR TARGET_DIR`` (``make student``).
"""

from __future__ import annotations

import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import nbformat
from nbconvert.exporters import NotebookExporter
from nbconvert.preprocessors import ClearOutputPreprocessor, Preprocessor

__all__ = ["BEGIN", "END", "STUB", "StudentEditionPreprocessor", "main", "make_student_edition"]

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
STUB = 'raise NotImplementedError("Exercise: replace this line with your solution")'

_BLOCK = re.compile(
    rf"^(?P<indent>[ \t]*){re.escape(BEGIN)}[^\n]*\n.*?^[ \t]*{re.escape(END)}[^\n]*(\n|$)",
    re.MULTILINE | re.DOTALL,
)


def strip_solutions(source: str) -> str:
    """Replace every solution block of a cell's source by the stub, at the block's indent.

    Parameters
    ----------
    source : str
        A code cell's source.

    Returns
    -------
    str
        The source with ``# YOUR CODE HERE`` and the stub in place of each block.

    Raises
    ------
    ValueError
        If a ``BEGIN`` marker has no ``END`` (or the other way round).
    """
    stripped = _BLOCK.sub(lambda m: f"{m['indent']}# YOUR CODE HERE\n{m['indent']}{STUB}\n", source)
    if BEGIN in stripped or END in stripped:
        raise ValueError(f"source has unmatched solution markers: {source[:80]!r}")
    return stripped


class StudentEditionPreprocessor(Preprocessor):
    """The nbconvert preprocessor of the student edition.

    Solution blocks become stubs and answer cells become their questions.

    Parameters
    ----------
    **kw
        Passed to :class:`nbconvert.preprocessors.Preprocessor`.
    """

    def preprocess_cell(
        self, cell: Any, resources: dict[str, Any], index: int
    ) -> tuple[Any, dict[str, Any]]:
        """Strip the solutions of one code cell.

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
            # the instructor's answers give way to the questions alone (metadata.student_source)
            cell.source = cell.metadata.get("student_source", cell.source)
        cell.metadata.pop("student_source", None)
        if cell.cell_type == "code" and BEGIN in cell.source:
            cell.source = strip_solutions(cell.source)
            cell.metadata.setdefault("tags", [])
            if "solution" not in cell.metadata["tags"]:
                cell.metadata["tags"].append("solution")
        return cell, resources


def make_student_edition(source: Path, target: Path) -> Path:
    """Write the student edition of one notebook.

    Parameters
    ----------
    source : pathlib.Path
        The instructor notebook.
    target : pathlib.Path
        Where to write the student notebook.

    Returns
    -------
    pathlib.Path
        ``target``.
    """
    exporter = NotebookExporter()
    exporter.register_preprocessor(ClearOutputPreprocessor(), enabled=True)
    exporter.register_preprocessor(StudentEditionPreprocessor(), enabled=True)
    notebook = nbformat.read(source, as_version=4)
    notebook.metadata.pop("widgets", None)  # saved widget state belongs to the solved run
    body, _ = exporter.from_notebook_node(notebook)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(body, encoding="utf-8")
    return target


def main(argv: Sequence[str] | None = None) -> int:
    """Make the student edition of every notebook in a folder.

    Parameters
    ----------
    argv : sequence of str, optional
        ``SOURCE_DIR TARGET_DIR``; ``sys.argv[1:]`` when omitted.

    Returns
    -------
    int
        0 on success, 2 on bad arguments.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 2 or not Path(args[0]).is_dir():
        print("usage: python -m sph_lib.course.editions SOURCE_DIR TARGET_DIR", file=sys.stderr)
        return 2
    source, target = Path(args[0]), Path(args[1])
    notebooks = sorted(source.glob("[0-9][0-9]_*.ipynb"))
    for notebook in notebooks:
        written = make_student_edition(notebook, target / notebook.name)
        print(f"wrote {written}")
    print(f"student edition: {len(notebooks)} notebook(s) in {target}/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
