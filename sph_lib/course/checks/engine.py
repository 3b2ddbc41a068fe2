"""The engine shared by every lesson's checks.

Refusing shortcuts to the library (:func:`_refuse_shortcuts`), calling the student's function
with the stub of the student edition kept a ``NotImplementedError`` (:func:`_call`), reading
an answer as a number, a count or an array (:func:`_number`, :func:`_integer`,
:func:`_as_float_array`), the worst mismatch (:func:`_worst`, :func:`_compare`) and
:class:`CheckFailed`, the one exception a wrong answer raises. The rules are listed in
:mod:`sph_lib.course.checks`.
"""

from __future__ import annotations

import contextlib
import io
import math
import re
from collections.abc import Callable
from typing import Any

__all__ = ["CheckFailed"]

import numpy as np


class CheckFailed(AssertionError):
    """The answer to an exercise is not right yet; the message says where."""

    def _render_traceback_(self) -> list[str]:
        # IPython shows this instead of a traceback: the sentence is the whole message
        return [f"Not yet: {self}"]


_MISSING = object()

# Groups of library names that do an exercise's job, relative to the package sph_lib.
# "module.*" stands for every function and object defined in that module.
_DENSITY_SUMS = ("density.*", "pairs.*", "interpolation.*", "adaptive.*", "hydro.*")


def _library_object(spec: str) -> Any:
    """The sph_lib object named by ``spec`` ("density", "riemann.star_state") or a module."""
    import importlib

    module_name, _, attribute = spec.rpartition(".") if "." in spec else ("", "", spec)
    if attribute == "*":
        return importlib.import_module(f"sph_lib.{module_name}")
    package = importlib.import_module(f"sph_lib.{module_name}" if module_name else "sph_lib")
    return getattr(package, attribute)


def _is_forbidden(value: Any, forbidden: tuple[str, ...]) -> bool:
    for spec in forbidden:
        target = _library_object(spec)
        if spec.endswith(".*"):
            home = getattr(value, "__module__", None)
            inside = home == target.__name__ or str(home).startswith(target.__name__ + ".")
            if inside and not isinstance(value, type(math)):
                return True  # defined in that module or package (a module is not the shortcut)
        elif value is target:
            return True
    return False


def _from_library(function: Any) -> bool:
    """Whether ``function`` is itself a function (or bound method) of sph_lib."""
    home = getattr(function, "__module__", None) or ""
    return home == "sph_lib" or home.startswith("sph_lib.")


def _references(function: Any) -> list[tuple[str, Any, str]]:
    """Every name the function's code loads, resolved: (as written, object, in which function).

    The walk covers the function's code, the code nested in it (inner functions, lambdas,
    comprehensions) and, recursively, the functions it calls that are defined alongside it
    (the notebook's own helpers, in the same global namespace). ``sph.KERNELS["M6"]``,
    imports inside the function and closures are resolved too.
    """
    import builtins
    import dis
    import types

    found: list[tuple[str, Any, str]] = []
    seen: set[int] = set()

    def visit(func: Any) -> None:
        func = getattr(func, "func", func)  # functools.partial
        func = getattr(func, "__func__", func)  # bound methods
        code = getattr(func, "__code__", None)
        if not isinstance(code, types.CodeType) or id(code) in seen:
            return
        space = getattr(func, "__globals__", {})
        cells = dict(zip(code.co_freevars, func.__closure__ or (), strict=False))
        walk(code, space, cells, func.__name__)

    def walk(code: Any, space: dict[str, Any], cells: dict[str, Any], owner: str) -> None:
        if id(code) in seen:
            return
        seen.add(id(code))
        local: dict[str, tuple[str, Any]] = {}
        text, value, constant = "", _MISSING, _MISSING

        def record(name: str, obj: Any) -> None:
            found.append((name, obj, owner))
            if (
                isinstance(obj, types.FunctionType)
                and not _from_library(obj)
                and (obj.__globals__ is space or obj.__module__ == "__main__")
            ):
                visit(obj)

        for ins in dis.get_instructions(code):
            op = ins.opname
            if op in ("LOAD_GLOBAL", "LOAD_NAME"):
                text = str(ins.argval)
                value = space.get(text, getattr(builtins, text, _MISSING))
            elif op in ("LOAD_DEREF", "LOAD_CLASSDEREF") and ins.argval in cells:
                text = str(ins.argval)
                try:
                    value = cells[text].cell_contents
                except ValueError:
                    value = _MISSING
            elif op == "LOAD_FAST" and ins.argval in local:
                text, value = local[ins.argval]
            elif op in ("LOAD_ATTR", "LOAD_METHOD", "IMPORT_FROM") and value is not _MISSING:
                text = f"{text}.{ins.argval}"
                value = getattr(value, str(ins.argval), _MISSING)
                if op == "IMPORT_FROM":
                    text = str(ins.argval)
            elif op == "IMPORT_NAME" and str(ins.argval).split(".")[0] == "sph_lib":
                import importlib

                text = str(ins.argval)
                value = importlib.import_module(text)
                found.append((text, value, owner))
                continue
            elif op == "LOAD_CONST" and value is not _MISSING:
                constant = ins.argval
                continue
            elif op == "BINARY_SUBSCR" and value is not _MISSING and constant is not _MISSING:
                text = f"{text}[{constant!r}]"
                try:
                    value = value[constant]
                except Exception:
                    value = _MISSING
            elif op in ("STORE_FAST", "STORE_NAME") and value is not _MISSING:
                local[str(ins.argval)] = (text, value)
                value, constant = _MISSING, _MISSING
                continue
            else:
                if op not in ("PRECALL", "CACHE", "PUSH_NULL", "COPY", "POP_TOP"):
                    value = _MISSING
                constant = _MISSING
                continue
            constant = _MISSING
            if value is not _MISSING:
                record(text, value)
        for inner in code.co_consts:
            if isinstance(inner, types.CodeType):
                walk(inner, space, cells, owner)
        for cell in cells.values():
            try:
                contents = cell.cell_contents
            except ValueError:
                continue
            if isinstance(contents, types.FunctionType) and not _from_library(contents):
                visit(contents)

    visit(function)
    return found


def _failure_of(check: Callable[[Any], None], function: Any) -> str:
    """'' if ``function`` passes ``check`` (its lines silenced), else the first line of why not."""
    quiet = io.StringIO()
    try:
        with contextlib.redirect_stdout(quiet), contextlib.redirect_stderr(quiet):
            check(function)
    except Exception as error:  # a student's function may fail in any way: say how, one line
        return str(error).splitlines()[0] if str(error) else type(error).__name__
    return ""


def _called_answer_failure(
    function: Any, name: str, check: Callable[[Any], None], exercise: str
) -> str:
    """The sentence when the student's own ``name`` that ``function`` calls fails ``check``.

    '' when ``function`` calls no such function of the student's, or it passes: the checks of
    a later exercise use it to point back to the earlier one instead of blaming the later.
    """
    for text, value, _ in _references(function):
        if text == name and callable(value) and not _from_library(value):
            failed = _failure_of(check, value)
            if failed:
                return (
                    f"your {name} does not pass {exercise}'s check yet, so fix it first ({failed})"
                )
    return ""


def _refuse_shortcuts(
    function: Any, forbidden: tuple[str, ...], job: str, allowed: tuple[str, ...] = ()
) -> None:
    """Refuse a student function that hands the exercise's job to the library.

    ``forbidden`` names the sph_lib functions that do the exercise for the student (relative
    to the package: "density", "riemann.star_state", "pairs.*" for a whole module); the
    function's code, the code nested in it and the notebook's own functions it calls are
    searched for them (:func:`_references`). ``job`` says what to write instead, ``allowed``
    which library names may be used. numpy is always allowed.
    """
    name = getattr(function, "__name__", "your function")
    may = f" (allowed here: {', '.join(allowed)}; numpy is fine)" if allowed else " (numpy is fine)"
    if _from_library(function) or _is_forbidden(function, forbidden):
        own = getattr(function, "__qualname__", name)
        if "<lambda>" in own:
            own = f"function from {getattr(function, '__module__', 'sph_lib')}"
        raise CheckFailed(
            f"the function given is the library's own {own}, which does the exercise for you: "
            f"{job}{may}"
        )
    for text, value, owner in _references(function):
        if _is_forbidden(value, forbidden):
            where = "" if owner == name else f" (in {owner}, which it calls)"
            raise CheckFailed(
                f"{name} uses {text}{where}, which does the exercise for you: {job}{may}"
            )


def _call(
    function: Callable[..., Any],
    *args: Any,
    shown: str | None = None,
    slips: dict[type[BaseException], str] | None = None,
) -> Any:
    """Call the student's function; turn any error into one sentence.

    A ``NotImplementedError`` (the stub of the student edition) stays one, with the same
    type (the student edition's test and nbgrader look for ``NotImplementedError``) and a
    short message naming the function; IPython shows it as that one line. ``slips`` maps an
    error type to the slip it means on this input; the sentence then names it.
    """
    name = getattr(function, "__name__", "your function")
    try:
        return function(*args)
    except NotImplementedError as error:
        stub = NotImplementedError(
            f"write {name} first (it still raises NotImplementedError: {error})"
        )
        stub._render_traceback_ = lambda: [f"Not yet: {stub}"]  # type: ignore[attr-defined]
        raise stub from None
    except Exception as error:  # the student's code may fail in any way: report it plainly
        shown = shown if shown is not None else ", ".join(_short(a) for a in args)
        hint = ""
        text = str(error)
        if re.search(r"got array\(\[[^,\]]*\]\)", text):
            hint = (
                ": a number that should be one float is an array of shape (1,) (from an input "
                "given as an array, or a sum kept as an array): use float(value) or value[0]"
            )
        for kind, slip in (slips or {}).items():
            if isinstance(error, kind):
                hint = f": {slip}"
        raise CheckFailed(f"{name}({shown}) raised {type(error).__name__}: {error}{hint}") from None


def _short(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return f"<array of {value.size}>" if value.size > 4 else np.array2string(value, precision=4)
    if isinstance(value, float | np.floating):
        return f"{float(value):.6g}"
    if callable(value):
        return getattr(value, "__name__", "a function")
    return repr(value)


def _plain(value: Any) -> str:
    """A student's answer written plainly: numbers as numbers (no np.float64(...), array(...))."""
    if isinstance(value, bool | np.bool_):
        return str(bool(value))
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return f"{float(value):.10g}"
    if isinstance(value, np.ndarray):
        if value.ndim == 0:
            return _plain(value[()])
        if value.size > 6:
            return f"an array of shape {value.shape}"
        return np.array2string(value, precision=10, separator=", ")
    if isinstance(value, list | tuple) and len(value) <= 6:
        inner = ", ".join(_plain(v) for v in value)
        return f"[{inner}]" if isinstance(value, list) else f"({inner})"
    if isinstance(value, list | tuple):
        return f"a {type(value).__name__} of {len(value)} values"
    return repr(value)


def _low_precision(dtype: Any) -> bool:
    return dtype is not None and np.issubdtype(dtype, np.floating) and np.finfo(dtype).bits < 64


def _precision_message(call: str, dtype: Any) -> str:
    return (
        f"{call} returned {np.dtype(dtype).name} values, which carry only about "
        f"{np.finfo(dtype).precision} digits, too few for this check: compute in float64, "
        "numpy's default (drop the dtype=np.float32 or the .astype)"
    )


def _number(got: Any, call: str, what: str = "one number") -> float:
    """The student's answer as one float, or CheckFailed saying plainly what came back.

    One rule for every check whose answer is a number: a Python or numpy float or int, or a
    0-d array (what np.sum returns), is a number; an array of shape (1,) is not (it is refused
    with its own sentence, "return one number, not an array"); nor are None, a string, True or
    False, or a low-precision float (float16, float32).
    """
    if got is None:
        raise CheckFailed(f"{call} returned None: the function needs a return statement")
    if isinstance(got, str | bytes):
        raise CheckFailed(f"{call} returned the text {got!r}; return {what}, not a string")
    if isinstance(got, bool | np.bool_):
        raise CheckFailed(f"{call} returned {bool(got)}; expected {what}, not True/False")
    if _low_precision(getattr(got, "dtype", None)):
        raise CheckFailed(_precision_message(call, got.dtype))
    shape = np.shape(got) if isinstance(got, np.ndarray | list | tuple) else ()
    if shape == (1,):
        raise CheckFailed(
            f"{call} returned {_plain(got)}, an array of shape (1,); return {what}, not an "
            "array (float(value[0]); it often comes from an input given as an array, or "
            "np.atleast_1d)"
        )
    if shape != ():
        raise CheckFailed(f"{call} returned {_plain(got)} (shape {shape}); expected {what}")
    try:
        value = float(got)
    except (TypeError, ValueError):
        raise CheckFailed(f"{call} returned {got!r}, which is not {what}") from None
    if isinstance(got, complex | np.complexfloating):
        raise CheckFailed(f"{call} returned the complex number {got!r}; expected {what}")
    return value


def _integer(got: Any, call: str, what: str = "a count") -> int:
    """The student's answer as an int: the answer is a count, exact; a float is refused.

    ``5`` and ``np.int64(5)`` pass; ``5.0`` (for example from np.floor) gets "return an int".
    """
    if isinstance(got, int | np.integer) and not isinstance(got, bool | np.bool_):
        return int(got)
    value = _number(got, call, f"{what}, an integer")
    if value == int(value) if math.isfinite(value) else False:
        raise CheckFailed(
            f"{call} returned {value!r}, a float; {what} is an integer: return an int "
            "(int(...) around np.floor/np.ceil, which return floats)"
        )
    raise CheckFailed(f"{call} returned {value:.10g}, not a whole number; {what} is an integer")


def _as_float_array(
    function: Callable[..., Any], result: Any, call: str, shape: tuple[int, ...] | None = None
) -> np.ndarray:
    """The student's result as a float64 array; lists and tuples are accepted as they are.

    A result in a low-precision float type (float16, float32) is refused with a sentence that
    says so: it carries about 7 digits, far fewer than the checks' tolerances. With ``shape``,
    an array of another shape is refused with both shapes named (a column (50, 1) for (50,)).
    """
    if result is None:
        raise CheckFailed(f"{call} returned None: the function needs a return statement")
    if isinstance(result, str | bytes):
        raise CheckFailed(f"{call} returned the text {result!r}; return numbers, not a string")
    dtype = getattr(result, "dtype", None)
    if dtype is None and isinstance(result, list | tuple) and result:
        dtype = getattr(result[0], "dtype", None)
    if _low_precision(dtype):
        raise CheckFailed(_precision_message(call, dtype))
    try:
        array = np.asarray(result, dtype=float)
    except (TypeError, ValueError):
        raise CheckFailed(
            f"{call} returned {_plain(result)}, which is not an array of numbers"
        ) from None
    if shape is not None and array.shape != shape:
        raise CheckFailed(_shape_message(call, array.shape, shape))
    return array


def _shape_message(call: str, got: tuple[int, ...], expected: tuple[int, ...]) -> str:
    if got == ():
        return f"{call} returned one number; expected an array of shape {expected}"
    message = f"{call} returned an array of shape {got}; expected shape {expected}"
    if len(got) == 2 and 1 in got and math.prod(got) == math.prod(expected):
        message += " (a column or a row: drop the [:, None], or .ravel() it)"
    elif len(got) == 1 and len(expected) == 1 and got[0] > expected[0]:
        message += " (more values than asked for)"
    return message


def _distinct(got: float, expected: float) -> tuple[str, str]:
    """Format two different numbers with just enough digits (8 to 17) that they read apart."""
    for digits in range(8, 18):
        shown = f"{got:.{digits}g}", f"{expected:.{digits}g}"
        if shown[0] != shown[1]:
            return shown
    return repr(float(got)), repr(float(expected))


def _worst(
    got: np.ndarray, expected: np.ndarray, rtol: float, atol: float
) -> tuple[int, int, str] | None:
    """The worst mismatch: its index, how many elements are off, and a hint ('' or a clause).

    ``None`` when every element is within ``atol + rtol |expected|`` of ``expected``. Among the
    elements outside, the worst is the one with the largest difference (a NaN or an infinity
    first). When every difference is of the size float32 round-off leaves (relative 1e-8 to
    1e-5), the hint says so.
    """
    error = np.abs(got - expected)
    bad = ~(error <= atol + rtol * np.abs(expected))
    if not bad.any():
        return None
    k = int(np.argmax(np.where(bad, np.nan_to_num(error, nan=np.inf), -1.0)))
    hint = ""
    with np.errstate(divide="ignore", invalid="ignore"):
        relative = np.max(np.where(bad, error / np.abs(expected), 0.0))
    if 1e-8 < relative < 1e-5:
        hint = (
            f"; every difference is below {relative:.1g} relative, the size single-precision "
            "(float32) round-off leaves: is a float32 used somewhere?"
        )
    return k, int(np.count_nonzero(bad)), hint


def _order_slip(got: np.ndarray, expected: np.ndarray, x: np.ndarray, rtol: float) -> str:
    """'' or the sentence for values that are right but in sorted order, not the order of x."""
    if got.shape == expected.shape and got.ndim == 1 and not np.all(np.diff(x) >= 0):
        if np.allclose(got, expected[np.argsort(x, kind="stable")], rtol=rtol, atol=1e-12):
            return (
                "the values are right but in sorted order: return them in the order of x "
                "(value i for x[i]; x is not sorted)"
            )
    return ""


def _compare(
    call: str,
    got: np.ndarray,
    expected: np.ndarray,
    at: np.ndarray,
    label: str,
    rtol: float = 1e-9,
    atol: float = 1e-12,
) -> None:
    """Raise CheckFailed at the worst element of ``got`` that differs from ``expected``.

    The message gives that element's place, both values with enough digits to tell them apart,
    the difference, and how many elements are off in all.
    """
    if got.shape != expected.shape:
        raise CheckFailed(_shape_message(call, got.shape, expected.shape))
    worst = _worst(got, expected, rtol, atol)
    if worst is not None:
        k, count, hint = worst
        shown, wanted = _distinct(float(got[k]), float(expected[k]))
        raise CheckFailed(
            f"{call}: at {label} = {at[k]:.6g} got {shown}; expected {wanted}, off by "
            f"{got[k] - expected[k]:+.3g} (the largest difference; {count} of {got.size} "
            f"value{'s' if got.size != 1 else ''} outside the tolerance, "
            f"{f'{rtol:g} relative' if rtol else f'{atol:g} absolute'}){hint}"
        )


def _close(value: float, expected: float, rel_tol: float = 1e-9, abs_tol: float = 0.0) -> bool:
    return math.isclose(value, expected, rel_tol=rel_tol, abs_tol=abs_tol)


def _passed(sentence: str) -> None:
    print(f"Correct: {sentence}")


def _random_positions(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.permutation(rng.random(n))


def _uses_operator(function: Any, symbol: str) -> bool:
    """Whether the function's code (or code nested in it) applies the binary operator ``symbol``."""
    import dis
    import types

    def walk(code: types.CodeType) -> bool:
        if any(
            ins.opname.startswith("BINARY_") and ins.argrepr.strip() == symbol
            for ins in dis.get_instructions(code)
        ):
            return True
        return any(walk(c) for c in code.co_consts if isinstance(c, types.CodeType))

    code = getattr(function, "__code__", None)
    return isinstance(code, types.CodeType) and walk(code)


def _numbers(got: Any, count: int, call: str, what: str) -> tuple[float, ...]:
    """The answer as ``count`` numbers (a tuple, list or array), each by the rule of _number."""
    if got is None:
        raise CheckFailed(f"{call} returned None: the function needs a return statement")
    if isinstance(got, str | bytes) or not isinstance(got, tuple | list | np.ndarray):
        raise CheckFailed(f"{call} returned {_plain(got)}; it must return {what}")
    if isinstance(got, np.ndarray) and got.ndim != 1:
        raise CheckFailed(f"{call} returned an array of shape {got.shape}; it must return {what}")
    if len(got) != count:
        raise CheckFailed(f"{call} returned {len(got)} values; it must return {what}")
    values = tuple(
        _number(v, f"{call}, item {k} of {what},", "one number") for k, v in enumerate(got)
    )
    if not all(map(math.isfinite, values)):
        raise CheckFailed(f"{call} returned {_plain(got)}; it must return {what}, all finite")
    return values
