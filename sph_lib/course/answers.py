"""A student's answers from an earlier lesson, read from that lesson's notebook.

A lesson that builds on the functions a student wrote in an earlier one (the second part of the
capstone runs the first part's ``my_density`` and ``my_derivatives``) takes them with
:func:`from_lesson`. It reads the earlier notebook *as last saved*, in the same folder (a
student's own, the release's, or a hand-in being graded), runs only its imports, its plain
constants (assignments without calls) and its ``def`` statements (no experiment of the
student's is re-run), runs each function through its own lesson's check (:data:`CHECKS`) and
returns the functions asked for.

A function that is missing, still the student edition's stub, failing its check, or in a cell
that does not parse is replaced by the library's stand-in with the same arguments
(:data:`STAND_INS`), also for the student's other functions that call it; a line says so and
what to do, so the later lesson's own exercise can still be done and graded.
"""

from __future__ import annotations

import ast
from collections.abc import Callable
from pathlib import Path
from typing import Any

import nbformat

from .checks.engine import _failure_of
from .checks.sph_step import (
    check_sph_density,
    check_sph_derivatives,
    library_density,
    library_derivatives,
)

__all__ = ["CHECKS", "STAND_INS", "from_lesson"]

STAND_INS: dict[str, Callable[..., Any]] = {
    "my_density": library_density,
    "my_derivatives": library_derivatives,
}
CHECKS: dict[str, Callable[[Callable[..., Any]], None]] = {
    "my_density": check_sph_density,
    "my_derivatives": check_sph_derivatives,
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


def _is_plain_constant(statement: ast.stmt) -> bool:
    """An assignment without calls (``GAMMA = 1.4``, ``LEFT = (1.0, 0.0, 1.0)``): no effects."""
    if not isinstance(statement, ast.Assign | ast.AnnAssign) or statement.value is None:
        return False
    return not any(isinstance(node, ast.Call) for node in ast.walk(statement.value))


def _definitions(
    notebook: nbformat.NotebookNode,
) -> tuple[list[ast.Module], set[str], dict[str, str]]:
    """The imports, plain constants and top-level ``def``s of every code cell, the stubs, and
    for a function whose cell does not parse, the syntax error."""
    kept: list[ast.Module] = []
    stubs: set[str] = set()
    unparsed: dict[str, str] = {}
    for cell in notebook.cells:
        if cell.cell_type != "code":
            continue
        lines = cell.source.splitlines()
        lines = [line for line in lines if not line.lstrip().startswith(("%", "!"))]  # magics
        try:
            tree = ast.parse("\n".join(lines))
        except SyntaxError as error:  # nothing in it runs: say so for the functions it holds
            for name in STAND_INS:
                if f"def {name}(" in cell.source:
                    unparsed[name] = f"line {error.lineno} of its cell: {error.msg}"
            continue
        for statement in tree.body:
            if isinstance(statement, ast.FunctionDef):
                if _is_stub(statement):
                    stubs.add(statement.name)
                else:
                    stubs.discard(statement.name)
            elif not (
                isinstance(statement, ast.Import | ast.ImportFrom) or _is_plain_constant(statement)
            ):
                continue
            kept.append(ast.Module(body=[statement], type_ignores=[]))
    return kept, stubs, unparsed


def from_lesson(notebook: str | Path, *names: str) -> tuple[Callable[..., Any], ...]:
    """The functions ``names`` as defined in an earlier lesson's saved notebook.

    Each function the notebook defines is run through its own check (quietly); one that is
    missing, still the stub, or fails its check is replaced by the library's stand-in, in
    the namespace of the notebook's functions too, so that a function of the student's that
    calls it calls the stand-in. One line is printed per function saying which it is and why.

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
        it, it is not the stub and it passes its check, else the library's stand-in.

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
    unparsed: dict[str, str] = {}
    missing_file = not path.is_file()
    if not missing_file:
        statements, stubs, unparsed = _definitions(nbformat.read(path, as_version=4))
        for statement in statements:
            try:
                exec(compile(statement, str(path), "exec"), namespace)  # the student's own code
            except Exception:  # an import or a constant that fails here: the check says so
                continue
    replaced: list[str] = []
    for name in STAND_INS:  # in the order they build on each other
        own = namespace.get(name)
        if missing_file:
            why = f"{path.name} is not in this folder"
        elif name in stubs:
            why = f"it is still the stub in {path.name}"
        elif not callable(own) and name in unparsed:
            why = f"its cell in {path.name} does not run, a SyntaxError at {unparsed[name]}"
        elif not callable(own):
            why = f"{path.name} has no {name}"
        else:
            failed = _failure_of(CHECKS[name], own)
            if not failed:
                if name in names:
                    helped = f" (with the library's stand-in for {', '.join(replaced)})"
                    print(
                        f"{name}: yours, from {path.name}, which passes its check"
                        + (helped if replaced else "")
                    )
                continue
            why = f"yours does not pass its check in {path.name} yet: {failed}"
        namespace[name] = STAND_INS[name]
        replaced.append(name)
        if name in names:
            print(
                f"{name}: the library's stand-in ({why}); to use yours, finish it in "
                f"{path.name}, save that notebook and run this cell again"
            )
    return tuple(namespace[name] for name in names)
