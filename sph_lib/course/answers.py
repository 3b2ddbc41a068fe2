"""A student's answers from an earlier lesson, read from that lesson's notebook.

A lesson that builds on the functions a student wrote in an earlier one (the second part of the
capstone runs the first part's ``my_density`` and ``my_derivatives``) takes them with
:func:`from_lesson`. It reads the earlier notebook *as last saved*, in the same folder (a
student's own, the release's, or a hand-in being graded), runs only its imports and ``def``
statements (no experiment of the student's is re-run) and returns the functions asked for.

A function that is missing, or still the student edition's stub, is replaced by the library's
stand-in with the same arguments (:data:`STAND_INS`), and a note says so and what to do, so the
later lesson's own exercise can still be done and graded.
"""

from __future__ import annotations

import ast
from collections.abc import Callable
from pathlib import Path
from typing import Any

import nbformat

from .checks.sph_step import library_density, library_derivatives

__all__ = ["STAND_INS", "from_lesson"]

STAND_INS: dict[str, Callable[..., Any]] = {
    "my_density": library_density,
    "my_derivatives": library_derivatives,
}


def _is_stub(function: ast.FunctionDef) -> bool:
    """Whether a ``def`` is the student edition's stub: its body only raises NotImplementedError."""
    body = [s for s in function.body if not isinstance(s, ast.Expr | ast.Pass)]
    if len(body) != 1 or not isinstance(body[0], ast.Raise):
        return False
    raised = body[0].exc
    if isinstance(raised, ast.Call):
        raised = raised.func
    return isinstance(raised, ast.Name) and raised.id == "NotImplementedError"


def _definitions(notebook: nbformat.NotebookNode) -> tuple[ast.Module, set[str]]:
    """The imports and top-level ``def``s of every code cell, and the names of the stubs."""
    kept: list[ast.stmt] = []
    stubs: set[str] = set()
    for cell in notebook.cells:
        if cell.cell_type != "code":
            continue
        lines = cell.source.splitlines()
        lines = [line for line in lines if not line.lstrip().startswith(("%", "!"))]  # magics
        try:
            tree = ast.parse("\n".join(lines))
        except SyntaxError:
            continue  # a cell that does not parse defines nothing usable; its lesson says so
        for statement in tree.body:
            if isinstance(statement, ast.Import | ast.ImportFrom):
                kept.append(statement)
            elif isinstance(statement, ast.FunctionDef):
                kept.append(statement)
                if _is_stub(statement):
                    stubs.add(statement.name)
                else:
                    stubs.discard(statement.name)
    return ast.Module(body=kept, type_ignores=[]), stubs


def from_lesson(notebook: str | Path, *names: str) -> tuple[Callable[..., Any], ...]:
    """The functions ``names`` as defined in an earlier lesson's saved notebook.

    Parameters
    ----------
    notebook : str or pathlib.Path
        The earlier lesson's notebook, usually a file name in the current folder.
    *names : str
        The functions to take, each one of :data:`STAND_INS` (so that one can stand in).

    Returns
    -------
    tuple of callable
        The functions, in the order of ``names``: the student's own where the notebook defines
        it (and it is not the stub), else the library's stand-in. One line is printed per
        function saying which it is.

    Raises
    ------
    ValueError
        If no name is given or a name has no stand-in.
    """
    if not names:
        raise ValueError("names = (): name at least one function to take from the lesson")
    unknown = [name for name in names if name not in STAND_INS]
    if unknown:
        raise ValueError(
            f"names = {unknown!r}: no stand-in for it; one of {sorted(STAND_INS)!r} expected"
        )
    path = Path(notebook)
    namespace: dict[str, Any] = {"__name__": "__main__"}
    stubs: set[str] = set()
    problem = ""
    if not path.is_file():
        problem = f"{path.name} is not in this folder"
    else:
        module, stubs = _definitions(nbformat.read(path, as_version=4))
        try:
            exec(compile(module, str(path), "exec"), namespace)  # the student's own defs
        except Exception as error:  # an import of the student's that fails here
            problem = f"its definitions did not run ({type(error).__name__}: {error})"
            namespace = {}
    found = []
    for name in names:
        own = namespace.get(name)
        if callable(own) and name not in stubs:
            print(f"{name}: yours, from {path.name} (the notebook as last saved)")
            found.append(own)
            continue
        if problem:
            why = problem
        elif name in stubs:
            why = f"it is still the stub in {path.name}"
        else:
            why = f"{path.name} has no {name}"
        print(
            f"{name}: the library's stand-in ({why}); to use yours, write it in {path.name}, "
            "save that notebook and run this cell again"
        )
        found.append(STAND_INS[name])
    return tuple(found)
