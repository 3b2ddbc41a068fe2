"""Self-checks for the notebooks' exercises.

Each ``check_*`` function calls the student's function on many inputs and compares it with the
library. Right: it prints one sentence starting "Correct:". Wrong: it raises
:class:`CheckFailed`, an ``AssertionError`` (so autograders such as nbgrader count it) that
Jupyter shows as one plain sentence: which input, what was expected, what came back, and the
common slip by name when it is one.

Rules shared by every check:

* A student function that hands the exercise's job to the library is refused before it runs
  (:func:`_refuse_shortcuts`: each check names the sph_lib functions it forbids and the ones it
  allows; numpy is always allowed).
* An answer that is one number may be a Python or numpy float or int or a 0-d array; an array
  of shape (1,) is refused everywhere with the same sentence, "return one number, not an
  array" (:func:`_number`). A count must be an int (:func:`_integer`). An array answer must
  have the expected shape; a column (50, 1) for (50,) is named (:func:`_as_float_array`).
* Numbers are printed plainly (no ``np.float64(...)``), with enough digits to differ.
* A student function that still raises ``NotImplementedError`` (the stub of the student
  edition) raises ``NotImplementedError`` again, with a one-line message naming the function.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from typing import Any

import numpy as np

from ..adaptive import adaptive_smoothing_lengths
from ..density import density, edge_zone, shepard_density
from ..hydro import courant_time_step, shock_tube_particles, sph_derivatives
from ..interpolation import gradient, interpolate
from ..kernels import M4, M6, get_kernel
from ..neighbours import neighbour_counts
from ..particles import (
    jittered_positions,
    random_positions,
    smoothing_length,
    uniform_positions,
)
from ..riemann import pressure_function, star_state

__all__ = [
    "CheckFailed",
    "check_acceleration",
    "check_adaptive_h",
    "check_affected_count",
    "check_bias_and_scatter",
    "check_convergence_order",
    "check_density",
    "check_density_field",
    "check_difference_gradient",
    "check_drho_dh",
    "check_edge_deficit",
    "check_gradient_order",
    "check_interpolant",
    "check_kernel",
    "check_kernel_shape",
    "check_lattice_count",
    "check_matched_eta",
    "check_mirror_density",
    "check_neighbours",
    "check_normalisation",
    "check_positions",
    "check_pressure_function",
    "check_shepard",
    "check_smoothing_length",
    "check_star_pressure",
    "check_time_step",
]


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
            if home == target.__name__ and not isinstance(value, type(math)):
                return True  # defined in that module (a module itself is not the shortcut)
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


def _call(function: Callable[..., Any], *args: Any, shown: str | None = None) -> Any:
    """Call the student's function; turn any error into one sentence.

    A ``NotImplementedError`` (the stub of the student edition) stays one, with the same
    type (the student edition's test and nbgrader look for ``NotImplementedError``) and a
    short message naming the function; IPython shows it as that one line.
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
            f"value{'s' if got.size != 1 else ''} outside the tolerance, {rtol:g} "
            f"relative){hint}"
        )


def _close(value: float, expected: float, rel_tol: float = 1e-9, abs_tol: float = 0.0) -> bool:
    return math.isclose(value, expected, rel_tol=rel_tol, abs_tol=abs_tol)


def _passed(sentence: str) -> None:
    print(f"Correct: {sentence}")


def _random_positions(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.permutation(rng.random(n))


def check_positions(my_positions: Callable[[int], Any]) -> None:
    """Check ``my_positions(n)``: n evenly spaced positions in (0, 1), spacing 1/n, ascending.

    The library's particle placers (``sph.uniform_positions`` and the like) are refused: the
    exercise is to write the formula.

    Parameters
    ----------
    my_positions : callable
        The student's function of n.

    Raises
    ------
    CheckFailed
        If it returns the wrong number of positions, wrong values or another order.
    """
    _refuse_shortcuts(my_positions, ("particles.*",), "write the formula (i + 1/2)/n yourself")
    sizes = (2, 3, 7, 10, 100, 1001)
    for n in sizes:
        call = f"{my_positions.__name__}({n})"
        got = _as_float_array(my_positions, _call(my_positions, n), call, shape=(n,))
        expected = (np.arange(n) + 0.5) / n
        if got[0] <= 0.0 or got[-1] >= 1.0:
            raise CheckFailed(
                f"{call} puts a particle at {got[0]:.6g} and one at {got[-1]:.6g}: "
                "they must lie strictly inside (0, 1)"
            )
        if np.allclose(np.sort(got), expected, rtol=1e-12, atol=0) and not np.allclose(
            got, expected, rtol=1e-12, atol=0
        ):
            raise CheckFailed(
                f"{call} returns the right positions in another order: particle i = 0 first, "
                "at 1/(2n), ascending"
            )
        bad = np.flatnonzero(~np.isclose(got, expected, rtol=1e-12, atol=0))
        if bad.size:
            k = int(bad[0])
            raise CheckFailed(
                f"{call}: position {k} is {got[k]:.10g}; expected (k + 1/2)/n = "
                f"{expected[k]:.10g} (spacing 1/n, so that the interior density is n)"
            )
    _passed(f"the positions are (i + 1/2)/n for n = {', '.join(map(str, sizes))}.")


def check_smoothing_length(my_smoothing_length: Callable[[Any, float], Any]) -> None:
    """Check ``my_smoothing_length(x, eta)`` against eta * MEAN_i MIN_j |x_i - x_j|.

    Tolerance 1e-9 relative; the answer is one float (see :func:`_number`). The library's
    ``sph.smoothing_length`` and ``sph.nearest_neighbour_distances`` are refused.

    Parameters
    ----------
    my_smoothing_length : callable
        The student's function of positions and eta.

    Raises
    ------
    CheckFailed
        If a value differs from the library's by more than 1e-9 relative, naming the common
        slips (eta/n, j = i included, the right-hand gap only, one h per particle).
    """
    _refuse_shortcuts(
        my_smoothing_length,
        ("particles.*", "neighbours.*"),
        "compute each particle's nearest-neighbour distance yourself",
    )
    rng = np.random.default_rng(2022)
    cases = [(uniform_positions(10), 1.2), (uniform_positions(100), 1.0)]
    cases += [
        (_random_positions(rng, int(rng.integers(2, 60))), float(rng.uniform(0.5, 3)))
        for _ in range(20)
    ]
    for x, eta in cases:
        call = f"{my_smoothing_length.__name__}({_short(x)}, {eta:.4g})"
        result = _call(my_smoothing_length, x.copy(), eta)
        expected = smoothing_length(x, eta)
        if np.ndim(result) == 1 and np.size(result) == x.size and x.size > 1:
            raise CheckFailed(
                f"{call} returned {x.size} values, one per particle; h is one number: eta "
                "times the MEAN over i of each particle's nearest-neighbour distance"
            )
        got = _number(result, call, "one number, h")
        if _close(got, expected):
            continue
        slips = {
            "that is eta times the lattice spacing 1/n: compute the mean nearest-neighbour "
            "distance of the x you are given (disorder changes it)": eta / x.size,
            "that is eta times the mean gap to the right-hand neighbour; use each particle's "
            "nearest neighbour on either side": eta * np.mean(np.diff(np.sort(x))),
        }
        hint = next((f" ({why})" for why, v in slips.items() if _close(got, float(v))), "")
        if got == 0.0:
            hint = (
                " (j = i included: the distance of a particle to itself is 0; leave j = i out "
                "of the min)"
            )
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(f"{call} returned {shown}; expected {wanted}{hint}")
    _passed(f"h matches eta * MEAN[MIN r_ij] on {len(cases)} particle sets, sorted and unsorted.")


def _kernel_slip(value: float, r: float, h: float, my_kernel: Callable[..., Any]) -> str:
    """Name the common slip that turns the 1D M4 kernel into ``value`` at (r, h), if one does."""
    q = abs(r) / h
    w = float(M4.shape(np.array(q)))
    expected = float(M4(r, h))
    slips = (
        ((2 / 3) * w, "the 1/h is missing: W = 2/(3h) w(q), not (2/3) w(q)"),
        ((2 // (3 * h)) * w, "2//(3*h) is floor division (it rounds down); write 2 / (3 * h)"),
        ((2 / 3) * h * w, "2/3*h is (2/3) h, not 2/(3h): put 3 * h in brackets"),
        (
            w / (math.pi * h**3),
            "that is the exercise's prefactor 1/(pi h^3), the 3D constant; in 1D it is 2/(3h)",
        ),
        (
            10 / (7 * math.pi * h**2) * w,
            "that is the 2D constant 10/(7 pi h^2); in 1D it is 2/(3h)",
        ),
        (w, "that is w(q) without the normalisation 2/(3h)"),
        (
            2 / (3 * h) * float(M4.shape(np.array(2 * q))),
            "q is |r|/h, not 2|r|/h (the support 2h is already in the pieces q <= 1, q <= 2)",
        ),
        (
            2 / (3 * h) * float(M4.shape(np.array(abs(r) * h))),
            "q is |r| / h, not |r| * h",
        ),
    )
    for wrong, reason in slips:
        if not math.isclose(wrong, expected, rel_tol=1e-9, abs_tol=1e-12) and math.isclose(
            value, wrong, rel_tol=1e-6, abs_tol=1e-12
        ):
            return reason
    if r < 0:
        try:
            mirror = float(my_kernel(-r, h))
        except Exception:
            mirror = math.nan
        if math.isclose(mirror, expected, rel_tol=1e-9):
            return "W must depend on |r|: use q = |r| / h (abs), or negative r gets the wrong piece"
    piece = "q <= 1" if q <= 1 else "1 <= q <= 2" if q <= 2 else "q > 2"
    return f"q = |r|/h = {q:g} is in the piece for {piece} of equation (3): check that piece"


def check_kernel(my_kernel: Callable[[float, float], Any]) -> None:
    """Check ``my_kernel(r, h)``: the 1D M4 kernel W(r, h) of equations (2) and (3).

    Tolerance 1e-9 relative (1e-12 absolute); the answer is one number (see :func:`_number`).
    The library's kernels (``sph.cubic_spline``, ``sph.M4``, ...) are refused. The common slips
    are named: no 1/h, ``2//(3*h)``, ``2/3*h``, the 3D and 2D prefactors, no normalisation, q
    written as 2|r|/h or |r| h, no ``abs``.

    Parameters
    ----------
    my_kernel : callable
        The student's W(r, h) for one separation r (an array may also work).

    Raises
    ------
    CheckFailed
        At the first (r, h) where it differs from the library, saying how.
    """
    _refuse_shortcuts(
        my_kernel, ("kernels.*", "density.*", "interpolation.*"), "write the pieces of (3) yourself"
    )
    checked = 0
    for h in (0.1, 0.5, 1.0, 3.0):
        for q in (0.0, 0.25, 0.5, 0.99, 1.0, 1.01, 1.5, 1.99, 2.0, 2.5, 4.0):
            for sign in (1.0, -1.0):
                r = sign * q * h
                call = f"{my_kernel.__name__}({r:.6g}, {h:g})"
                value = _number(_call(my_kernel, r, h), call, "one number, W(r, h)")
                expected = float(M4(r, h))
                checked += 1
                if math.isclose(value, expected, rel_tol=1e-9, abs_tol=1e-12):
                    continue
                shown, wanted = _distinct(value, expected)
                reason = _kernel_slip(value, r, h, my_kernel)
                raise CheckFailed(f"{call} returned {shown}; expected {wanted}: {reason}")
    _passed(f"your kernel matches the 1D M4 W(r, h) at {checked} separations, h from 0.1 to 3.")


def _trial_shape(q: np.ndarray) -> np.ndarray:
    """A made-up kernel shape, (1 - q/1.7)^2 for q < 1.7: no table lists its constants."""
    return np.where(q < 1.7, (1 - np.asarray(q) / 1.7) ** 2, 0.0)


_TRIAL_SIGMA = {1: 3 / (2 * 1.7), 2: 6 / (math.pi * 1.7**2), 3: 15 / (2 * math.pi * 1.7**3)}


def check_normalisation(my_normalisation: Callable[[Callable[..., Any], float, int], Any]) -> None:
    """Check ``my_normalisation(shape, support, dim)``: sigma_d = 1 / integral of w over d dims.

    It is called with M4's shape (sigma = 2/3, 10/(7 pi), 1/pi), M6's, and a made-up shape
    (1 - q/1.7)^2 whose constants are known exactly but listed nowhere, so typed-in constants
    do not pass. Tolerance 1e-6 relative.

    Parameters
    ----------
    my_normalisation : callable
        The student's function of a shape w(q) (numpy array in, array out), its support R
        (w = 0 for q > R) and the dimension (1, 2 or 3).

    Raises
    ------
    CheckFailed
        If a constant is off by more than 1e-6 relative.
    """
    cases = [("M4.shape", M4.shape, M4.support, d, M4.normalisation(d)) for d in (1, 2, 3)]
    cases += [("M6.shape", M6.shape, M6.support, d, M6.normalisation(d)) for d in (1, 3)]
    cases += [("trial_shape", _trial_shape, 1.7, d, _TRIAL_SIGMA[d]) for d in (1, 2, 3)]
    _refuse_shortcuts(
        my_normalisation,
        ("kernels.*",),
        "integrate the shape you are given",
    )
    for name, shape, support, dim, expected in cases:
        call = f"{my_normalisation.__name__}({name}, {support:g}, {dim})"
        got = _number(
            _call(my_normalisation, shape, support, dim, shown=f"{name}, {support:g}, {dim}"),
            call,
            "one number, sigma",
        )
        if not _close(got, expected, rel_tol=1e-6):
            hint = ""
            typed = [M4.normalisation(d) for d in (1, 2, 3)]
            if name != "M4.shape" and any(_close(got, t, rel_tol=1e-6) for t in typed):
                hint = (
                    ": that is M4's constant; integrate the shape you are given (the check "
                    "also passes shapes whose constants no table lists)"
                )
            elif _close(got, 1 / expected, rel_tol=1e-6):
                hint = ": that is the integral itself; sigma is one over it"
            elif any(
                _close(got, c[4], rel_tol=1e-6) for c in cases if c[0] == name and c[3] != dim
            ):
                hint = (
                    f": that is sigma for another dimension; in {dim}D the measure is "
                    + {1: "2 dq (both signs of q)", 2: "2 pi q dq", 3: "4 pi q^2 dq"}[dim]
                )
            shown, wanted = _distinct(got, expected)
            raise CheckFailed(f"{call} returned {shown}; expected sigma_{dim} = {wanted}{hint}")
    _passed(
        f"your sigma_d is right for M4 (2/3, 10/(7 pi), 1/pi), M6 and a made-up shape, "
        f"{len(cases)} cases, to 1e-6."
    )


def _lattice_cases() -> list[tuple[np.ndarray, float, int]]:
    """Lattices at integer eta where a neighbour sits at exactly 2h (positions, h, centre).

    With n = 64 the computed distance equals the computed 2h exactly (only a strict ``<`` drops
    it); for the others round-off puts it a hair beyond 2h (a plain ``<=`` drops it too).
    """
    cases = []
    for n, eta in ((64, 1.0), (64, 2.0), (20, 1.0), (50, 2.0), (100, 3.0)):
        x = uniform_positions(n)
        cases += [(x, smoothing_length(x, eta), i) for i in (n // 2, n // 3)]
    return cases


def check_neighbours(my_neighbours: Callable[[Any, float, float], Any]) -> None:
    """Check ``my_neighbours(x, x0, h)``: the indices j with |x_j - x0| <= 2h, ascending.

    Random positions first: there a particle within 1e-9 h of the boundary 2h may be counted
    either way, and sets with a particle placed at 2h (1 + 1e-6) (must be left out) and at
    2h (1 - 1e-6) (must be in), so that a tolerance of 1e-6 or more fails. Then lattices at
    integer eta, where a neighbour sits at exactly 2h in exact arithmetic: it must be counted
    (lesson 03, step 4), whatever the round-off. The answer must be a list (or array) of
    integer indices (0-based) in ascending order, each once. The library's search
    (``sph.find_neighbours``, ``sph.neighbour_counts``) is refused; numpy (np.flatnonzero) is fine.

    Parameters
    ----------
    my_neighbours : callable
        The student's neighbour search.

    Raises
    ------
    CheckFailed
        Naming the first particle that is missing or wrongly included, or the order.
    """
    _refuse_shortcuts(
        my_neighbours,
        ("neighbours.*", "density.*", "pairs.*"),
        "compare |x_j - x0| with 2h yourself, in a loop or with numpy",
    )
    rng = np.random.default_rng(7)
    trials: list[tuple[np.ndarray, float, float, bool]] = []
    for _ in range(15):
        x = _random_positions(rng, int(rng.integers(5, 80)))
        h = smoothing_length(x, float(rng.uniform(0.8, 3.0)))
        trials += [
            (x, h, float(x0), False) for x0 in (*x[rng.integers(0, x.size, 3)], rng.random())
        ]
    del trials[-3:]  # three searches with a particle a hair beyond or inside 2h instead
    for factor in (1 + 1e-6, 1 - 1e-6, 1 + 1e-8):
        x = _random_positions(rng, 30)
        h = smoothing_length(x, 1.5)
        x0 = 0.4
        x[int(np.argmin(np.abs(x - x0 - 2 * h)))] = x0 + 2 * h * factor
        trials.append((x, h, x0, False))
    trials += [(x, h, float(x[i]), True) for x, h, i in _lattice_cases()]
    for x, h, x0, lattice in trials:
        call = f"{my_neighbours.__name__}(<{x.size} positions>, {x0:.6g}, {h:.6g})"
        result = _call(
            my_neighbours, x.copy(), x0, h, shown=f"<{x.size} positions>, {x0:.6g}, {h:.6g}"
        )
        if result is None:
            raise CheckFailed(f"{call} returned None: the function needs a return statement")
        if isinstance(result, set | frozenset | dict):
            raise CheckFailed(
                f"{call} returned a {type(result).__name__}, which has no order: return a list "
                "(or numpy array) of the indices in ascending order"
            )
        if np.asarray(result).dtype == bool and np.size(result) == x.size:
            raise CheckFailed(
                f"{call} returned a True/False mask, one per particle; return the indices of "
                "the True ones (np.flatnonzero(mask), or j in the loop)"
            )
        if isinstance(result, str | bytes) or np.ndim(result) != 1:
            raise CheckFailed(
                f"{call} returned {_plain(result)}, not a list of indices"
                + (f" (shape {np.shape(result)})" if np.ndim(result) > 1 else "")
            )
        items = list(result)
        if any(isinstance(j, bool | np.bool_) for j in items) or not all(
            isinstance(j, int | np.integer) for j in items
        ):
            numbers = np.asarray([float(j) for j in items if isinstance(j, float | np.floating)])
            if numbers.size and np.all(np.isin(numbers, x)):
                raise CheckFailed(
                    f"{call} returned positions ({_plain(numbers[0])}, ...), not indices: return "
                    "j, the index of each neighbour, not x[j]"
                )
            raise CheckFailed(
                f"{call} returned {_plain(items[0])} among the indices; return integer indices "
                "j (0, 1, 2, ...), not floats"
            )
        listed = [int(j) for j in items]
        got = set(listed)
        distance = np.abs(x - x0)
        at_2h = np.abs(distance - 2 * h) <= 2e-9 * h
        strictly_inside = distance < 2 * h * (1 - 1e-9)
        inside = set(np.flatnonzero(strictly_inside | (at_2h & lattice)).tolist())
        either = set() if lattice else set(np.flatnonzero(at_2h).tolist())
        missing, extra = inside - got, got - inside - either
        if (missing or extra) and got and {j - 1 for j in got} == inside:
            raise CheckFailed(
                f"{call} returned 1-based indices (1, 2, ...): Python counts from 0, the first "
                "particle is j = 0"
            )
        if missing:
            j = min(missing)
            if lattice and at_2h[j]:
                how = (
                    "a strict < drops it: the support is closed, |r| <= 2h"
                    if distance[j] <= 2 * h
                    else f"it lies at 2h up to round-off (|r| computes as "
                    f"{float(distance[j])!r}, 2h as {float(2 * h)!r}), so a plain <= drops it by "
                    "chance: allow a relative tolerance, about 1e-12 (up to 1e-9 passes), as in "
                    "step 4"
                )
                raise CheckFailed(
                    f"{call} misses particle {j}, a lattice neighbour at exactly 2h "
                    f"(integer eta): {how}"
                )
            raise CheckFailed(
                f"{call} misses particle {j} at |r| = {distance[j]:.6g} <= 2h = {2 * h:.6g}"
            )
        if extra:
            j = min(extra)
            if 0 <= j < x.size and distance[j] <= 2 * h * (1 + 1e-3):
                raise CheckFailed(
                    f"{call} includes particle {j} at |r| = 2h (1 + "
                    f"{distance[j] / (2 * h) - 1:.1g}), beyond 2h: a round-off tolerance must be "
                    "tiny, about 1e-12 relative (1e-9 at most), not a tolerance that takes in "
                    "real particles"
                )
            where = (
                f"at |r| = {distance[j]:.6g} > 2h = {2 * h:.6g}"
                if 0 <= j < x.size
                else "(no such index)"
            )
            raise CheckFailed(f"{call} includes particle {j} {where}")
        if len(listed) != len(got):
            twice = next(j for j in listed if listed.count(j) > 1)
            raise CheckFailed(f"{call} lists particle {twice} more than once: each index once")
        if listed != sorted(listed):
            k = next(k for k in range(len(listed) - 1) if listed[k] > listed[k + 1])
            raise CheckFailed(
                f"{call} finds the right particles but not in ascending order ({listed[k]} "
                f"before {listed[k + 1]}): return them sorted, as a loop over j = 0, 1, ... does"
            )
    _passed(
        f"your search finds exactly the particles within 2h, in ascending order, in "
        f"{len(trials)} searches (random positions, and lattices with a neighbour at exactly 2h)."
    )


def check_lattice_count(my_lattice_count: Callable[[float], Any]) -> None:
    """Check ``my_lattice_count(eta)``: the neighbours (self included) inside a lattice.

    The answer is an int, exact (a float such as 5.0 is refused with its own sentence). A
    failure does not print the count at that eta (it would give the answer away); it names the
    slip: the particle itself left out, the two at exactly 2h left out, ceil instead of floor,
    no rounding. The library's ``sph.neighbour_counts`` / ``sph.find_neighbours`` are refused.

    Parameters
    ----------
    my_lattice_count : callable
        The student's formula in eta.

    Raises
    ------
    CheckFailed
        At the first eta where the formula disagrees with a count on a lattice.
    """
    _refuse_shortcuts(
        my_lattice_count,
        ("neighbours.*", "density.*", "particles.*"),
        "derive the count as a formula in eta",
    )
    x = uniform_positions(400)
    etas = (0.3, 0.5, 0.7, 0.8, 1.0, 1.2, 1.5, 1.75, 2.0, 2.2, 2.5, 3.0, 4.0)
    for eta in etas:
        counted = int(neighbour_counts(x, smoothing_length(x, eta))[200])
        call = f"{my_lattice_count.__name__}({eta:g})"
        got = _integer(_call(my_lattice_count, eta), call, "the neighbour count")
        if got == counted:
            continue
        whole = 2 * eta == int(2 * eta)
        if got == counted - 1:
            hint = "one short: the particle itself is one of its neighbours (|r| = 0 <= 2h)"
        elif whole and got == counted - 2:
            hint = (
                f"at eta = {eta:g}, 2 eta is a whole number: the two particles at exactly 2h are "
                "neighbours too (|r| <= 2h)"
            )
        elif not whole and got == 2 * math.ceil(2 * eta) + 1:
            hint = "rounded up: a particle k spacings away is a neighbour while k <= 2 eta"
        elif got == counted + 1 or got == counted - 2:
            hint = "the count is odd: k particles on each side plus the particle itself"
        else:
            hint = (
                "count the lattice sites k spacings away on each side with k <= 2 eta (h = eta "
                "spacings), then add the particle itself"
            )
        raise CheckFailed(
            f"{call} returned {got}, not the number of neighbours (itself included) a lattice "
            f"particle has at eta = {eta:g}: {hint}"
        )
    _passed(f"your formula gives the lattice neighbour count for all {len(etas)} values of eta.")


def check_density(my_density: Callable[[Any, float, Any], Any]) -> None:
    """Check ``my_density(x, h, m)``: equation (1) at every particle, in the order of x.

    Tolerance 1e-9 relative. The library's density sums (``sph.density`` and the like) are
    refused; the kernel and the neighbour search of lessons 02 and 03 are allowed.

    Parameters
    ----------
    my_density : callable
        The student's density function.

    Raises
    ------
    CheckFailed
        Naming the worst particle where it differs from the library by more than 1e-9, and the
        slip when it is a common one (j = i left out, sorted order, m_i for m_j, no masses, the
        2D or 3D prefactor).
    """
    _refuse_shortcuts(
        my_density,
        _DENSITY_SUMS,
        "write the sum over j yourself",
        ("sph.cubic_spline", "sph.M4", "sph.find_neighbours", "sph.smoothing_length"),
    )
    rng = np.random.default_rng(11)
    lattice = uniform_positions(50)
    cases = [(lattice, smoothing_length(lattice, 1.2), np.ones(50))]
    for _ in range(8):
        x = _random_positions(rng, int(rng.integers(2, 70)))
        cases.append(
            (x, smoothing_length(x, float(rng.uniform(0.8, 3))), rng.uniform(0.1, 2, x.size))
        )
    for x, h, m in cases:
        call = f"{my_density.__name__}(<{x.size} positions>, {h:.6g}, <{x.size} masses>)"
        result = _call(my_density, x.copy(), h, m.copy(), shown=call[call.index("(") + 1 : -1])
        got = _as_float_array(my_density, result, call, shape=x.shape)
        expected = density(x, h, m)
        worst = _worst(got, expected, rtol=1e-9, atol=0.0)
        if worst is not None:
            i, count, precision = worst
            unit = density(x, h)
            slips = {
                "the j = i term is missing (a particle is its own neighbour)": expected
                - m * float(M4(0.0, h)),
                "the masses are missing: rho_i = sum_j m_j W_ij": unit,
                "that is m_i sum_j W_ij: the mass in the sum is m_j, the neighbour's": m * unit,
                "that is the 3D prefactor 1/(pi h^3); in 1D W = 2/(3h) w(q)": expected
                * 3
                / (2 * math.pi * h**2),
                "that is the 2D prefactor 10/(7 pi h^2); in 1D W = 2/(3h) w(q)": expected
                * 15
                / (7 * math.pi * h),
            }
            hint = _order_slip(got, expected, x, 1e-9)
            hint = f": {hint}" if hint else ""
            for why, value in slips.items():
                if not hint and np.allclose(got, value, rtol=1e-9, atol=0.0):
                    if not np.allclose(value, expected, rtol=1e-9, atol=0.0):
                        hint = f": {why}"
            shown, wanted = _distinct(float(got[i]), float(expected[i]))
            raise CheckFailed(
                f"{call}: rho[{i}] is {shown}; expected {wanted}, off by "
                f"{got[i] - expected[i]:+.3g} (the largest difference; {count} of {x.size} are "
                f"outside 1e-9 relative){hint or precision}"
            )
    _passed(f"your density matches equation (1) on {len(cases)} particle sets with unequal masses.")


def check_density_field(my_density_field: Callable[[Any, float, Any], Any]) -> None:
    """Check ``my_density_field(x, h, at)``: equation (1) at arbitrary points ``at``.

    The points include some that coincide with particles (there W(0) counts). Tolerance 1e-9
    relative. The library's density sums are refused; the kernel is allowed.

    Parameters
    ----------
    my_density_field : callable
        The student's function of positions, h and evaluation points.

    Raises
    ------
    CheckFailed
        Naming the worst point where it differs from the library by more than 1e-9.
    """
    _refuse_shortcuts(
        my_density_field,
        _DENSITY_SUMS,
        "write the sum over the particles yourself",
        ("sph.cubic_spline", "sph.M4", "sph.find_neighbours", "sph.smoothing_length"),
    )
    rng = np.random.default_rng(13)
    for _ in range(6):
        x = _random_positions(rng, int(rng.integers(2, 60)))
        h = smoothing_length(x, float(rng.uniform(0.8, 3)))
        at = np.sort(rng.uniform(-0.1, 1.1, 40))
        at[rng.choice(40, size=min(4, x.size), replace=False)] = x[: min(4, x.size)]
        at = np.sort(at)
        call = f"{my_density_field.__name__}(<{x.size} positions>, {h:.6g}, <{at.size} points>)"
        result = _call(
            my_density_field, x.copy(), h, at.copy(), shown=call[call.index("(") + 1 : -1]
        )
        got = _as_float_array(my_density_field, result, call, shape=at.shape)
        expected = density(x, h, at=at)
        on_particle = np.isin(at, x)
        dropped = expected - on_particle * float(M4(0.0, h))
        if not np.allclose(got, expected, rtol=1e-9, atol=1e-12) and np.allclose(
            got, dropped, rtol=1e-9, atol=1e-12
        ):
            k = int(np.flatnonzero(on_particle)[0])
            raise CheckFailed(
                f"{call}: at x = {at[k]:.6g}, where a particle sits, the particle itself is left "
                "out: a particle on the evaluation point counts too (r = 0, W(0))"
            )
        _compare(call, got, expected, at, "x")
    _passed("your density field matches equation (1) at 240 points, inside and outside (0, 1).")


def check_edge_deficit(my_edge_deficit: Callable[[int], Any]) -> None:
    """Check ``my_edge_deficit(eta)``: the edge deficit 1 - rho_0 / rho_mid at integer eta.

    The reference is measured on a 400-particle lattice (:func:`~sph_lib.density.edge_zone`),
    for eta = 1, 2, ..., 6 and 10; the answer must be one number (a fraction, not percent)
    agreeing to 1e-9 relative. Notebook 05, exercise 1: the closed form 1/2 - 1/(3 eta). The
    library's density and edge measurement are refused.

    Parameters
    ----------
    my_edge_deficit : callable
        The student's formula as a function of an integer eta.

    Raises
    ------
    CheckFailed
        At the first eta where it differs, naming the slip when it is a common one. A slip is
        named only when it matches the answers at every eta (one eta cannot tell them apart:
        at eta = 1 the sign flip and the whole self term both give -1/6): no self term (1/2),
        the whole self term subtracted (1/2 - 2/(3 eta)), the ratio instead of the deficit,
        the sign flipped, W(0) without its 2/3, floor division ``1//(3*eta)``, percent.
    """
    _refuse_shortcuts(
        my_edge_deficit,
        (*_DENSITY_SUMS, "particles.*"),
        "derive the closed form in eta and return it",
    )
    x = uniform_positions(400)
    etas = (1, 2, 3, 4, 5, 6, 10)
    measured = {
        eta: edge_zone(x, density(x, smoothing_length(x, float(eta)))).depth for eta in etas
    }
    answers: dict[int, float] = {}
    for eta in etas:
        call = f"{my_edge_deficit.__name__}({eta})"
        answers[eta] = _number(
            _call(my_edge_deficit, eta), call, "one number, the deficit as a fraction"
        )
    for eta in etas:
        got = answers[eta]
        if _close(got, measured[eta]):
            continue
        floor_division = _uses_operator(my_edge_deficit, "//")
        slips: dict[str, Callable[[int], float]] = {
            "1//(3*eta) is floor division, 0 for eta >= 1: write 1 / (3 * eta)": (
                (lambda e: 0.5) if floor_division else (lambda e: math.nan)
            ),
            "half a kernel is missing, but the edge particle's own term W(0) is not: only half "
            "of the self term's share is lost": lambda e: 0.5,
            "the sign is flipped: the deficit 1 - rho_0 / rho_mid is positive (rho_0 / rho_mid "
            "- 1, the table's 'first / n - 1', is its negative)": lambda e: -(0.5 - 1 / (3 * e)),
            "you subtracted the whole self term; the interior sum holds W(0) once and the "
            "missing half of the neighbours is (1 - Delta W(0)) / 2": lambda e: 0.5 - 2 / (3 * e),
            "that is the ratio rho_0 / rho_mid, not the deficit 1 - rho_0 / rho_mid": lambda e: (
                0.5 + 1 / (3 * e)
            ),
            "W(0) = 2/(3h), so Delta W(0) = 2/(3 eta); the 2/3 is missing": lambda e: (
                0.5 - 1 / (2 * e)
            ),
            "that is in percent: return the fraction (0.1667, not 16.67)": lambda e: (
                100 * (0.5 - 1 / (3 * e))
            ),
        }
        named = [
            why for why, value in slips.items() if all(_close(answers[e], value(e)) for e in etas)
        ]
        hint = f": {named[0]}" if named else ""
        shown, wanted = _distinct(got, measured[eta])
        raise CheckFailed(
            f"{my_edge_deficit.__name__}({eta}) returned {shown}; the measured deficit "
            f"at eta = {eta} is {wanted} (tolerance 1e-9 relative){hint}"
        )
    _passed(f"your formula gives the measured edge deficit at eta = {', '.join(map(str, etas))}.")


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


def check_affected_count(my_affected_count: Callable[[float], Any]) -> None:
    """Check ``my_affected_count(eta)``: how many particles at an edge feel the edge.

    The reference is measured: on a 200-particle lattice, the particles at the left edge whose
    density differs from the middle particle's by more than 1e-9 relative
    (:func:`~sph_lib.density.edge_zone`). The answer must be that integer exactly, as an int
    (a float such as 3.0 is refused with its own sentence). The library's density and edge
    measurement are refused.

    Parameters
    ----------
    my_affected_count : callable
        The student's prediction as a function of eta.

    Raises
    ------
    CheckFailed
        At the first eta where the prediction disagrees with the measurement, naming the
        common slips: one too many at integer 2 eta (floor(2 eta) or ceil(2 eta); the particle
        whose nearest missing site is exactly 2h away loses only W(2h) = 0), or 2 eta - 1
        rounded down.
    """
    _refuse_shortcuts(
        my_affected_count,
        (*_DENSITY_SUMS, "particles.*"),
        "reason out which particles lose a neighbour and return the count",
    )
    x = uniform_positions(200)
    etas = (0.5, 0.7, 1.0, 1.2, 1.5, 2.0, 2.3, 2.5, 3.0, 4.0)
    for eta in etas:
        measured = edge_zone(x, density(x, smoothing_length(x, eta))).affected
        call = f"{my_affected_count.__name__}({eta:g})"
        got = _integer(_call(my_affected_count, eta), call, "the number of particles")
        if got != measured:
            hint = ""
            if 2 * eta == int(2 * eta) and got == 2 * eta:
                hint = (
                    f" (one too many: at eta = {eta:g} the particle whose nearest missing site "
                    f"is exactly 2h away loses only W(2h) = 0)"
                )
            elif 2 * eta != int(2 * eta) and got == math.floor(2 * eta - 1):
                hint = " (rounded down: particle i feels the edge while i + 1 < 2 eta)"
            raise CheckFailed(
                f"{call} returned {got}; at eta = {eta:g}, "
                f"{measured} particle{'s' if measured != 1 else ''} at each edge "
                f"{'have' if measured != 1 else 'has'} a density that differs from the "
                f"interior{hint}"
            )
    _passed(f"your prediction matches the measured edge zone for all {len(etas)} values of eta.")


def _summed_with(x: np.ndarray, h: float, ghosts: np.ndarray) -> np.ndarray:
    """Equation (1) at the particles x with the extra neighbours ``ghosts`` (mass 1 each)."""
    return np.sum(M4(x[:, None] - np.r_[x, ghosts][None, :], h), axis=1)


def check_mirror_density(my_mirror_density: Callable[[Any, float], Any]) -> None:
    """Check ``my_mirror_density(x, h)``: equation (1) with mirror ghosts, box [0, 1], mass 1.

    Compared with ``density(x, h, boundary="mirror")`` at every particle to 1e-9 relative,
    on two lattices and six disordered sets (jitter 0.45 spacings) given in random order.
    Notebook 06, exercise 1.

    Parameters
    ----------
    my_mirror_density : callable
        The student's function of the positions and h.

    Raises
    ------
    CheckFailed
        Naming the first set where it differs, and the slip when it is a common one: the
        ghosts' own densities returned too, no ghosts (the open sum), ghosts at one wall only,
        ghosts only within h (the support is 2h), periodic copies instead of mirror images.
    """
    rng = np.random.default_rng(23)
    cases = [(uniform_positions(50), 1.2), (uniform_positions(40), 2.0)]
    for seed in range(6):  # disordered: particles near both walls, not mirror-symmetric
        x = jittered_positions(int(rng.integers(20, 80)), 0.45, seed=seed)
        cases.append((rng.permutation(x), 1.5))
    _refuse_shortcuts(
        my_mirror_density,
        _DENSITY_SUMS,
        "build the ghosts and sum over particles and ghosts yourself",
        ("sph.cubic_spline", "sph.M4", "your my_density of lesson 04"),
    )
    for x, eta in cases:
        h = smoothing_length(x, eta)
        call = f"{my_mirror_density.__name__}(<{x.size} positions>, {h:.6g})"
        result = _call(my_mirror_density, x.copy(), h, shown=f"<{x.size} positions>, {h:.6g}")
        got = _as_float_array(my_mirror_density, result, call)
        expected = density(x, h, boundary="mirror")
        if got.shape != expected.shape:
            raise CheckFailed(
                _shape_message(call, got.shape, expected.shape)
                + ": one density per real particle in the order of x (the ghosts are "
                "neighbours, not particles)"
            )
        if np.allclose(got, expected, rtol=1e-9, atol=0.0):
            continue
        order = _order_slip(got, expected, x, 1e-9)
        if order:
            raise CheckFailed(f"{call}: {order}")

        near_0, near_1 = x[x < 2 * h], x[x > 1 - 2 * h]
        slips = {
            "no ghosts were added: that is the open sum of equation (1)": density(x, h),
            "ghosts only at x = 0: the wall at x = 1 needs its own, 2 - x_i": _summed_with(
                x, h, -near_0
            ),
            "ghosts only at x = 1: the wall at x = 0 needs its own, -x_i": _summed_with(
                x, h, 2 - near_1
            ),
            "ghosts only for particles within h of a wall; the kernel reaches 2h": _summed_with(
                x, h, np.r_[-x[x < h], 2 - x[x > 1 - h]]
            ),
            "those are periodic copies (x_i - 1, x_i + 1), not mirror images": density(
                x, h, boundary="periodic"
            ),
            "ghosts at 1 - x_i reflect x_i in the middle of the box: the image of x_i in the "
            "wall x = 0 is -x_i, in the wall x = 1 it is 2 - x_i": _summed_with(x, h, 1 - x),
            "the ghosts at the wall x = 1 are at 1 - x_i; the image of x_i in x = 1 is "
            "2 - x_i": _summed_with(x, h, np.r_[-near_0, 1 - near_1]),
            "the ghosts at the wall x = 0 are at 1 - x_i; the image of x_i in x = 0 is "
            "-x_i": _summed_with(x, h, np.r_[1 - near_0, 2 - near_1]),
        }
        for why, value in slips.items():
            if np.allclose(got, value, rtol=1e-9, atol=0.0):
                raise CheckFailed(f"{call}: {why}")
        _compare(call, got, expected, x, "x")
    _passed(f"your density with mirror ghosts matches on {len(cases)} particle sets (1e-9).")


def check_shepard(my_shepard: Callable[[Any, float, Any], Any]) -> None:
    """Check ``my_shepard(x, h, volumes)``: sum_j W_ij / sum_j V_j W_ij, mass 1 per particle.

    Compared with ``shepard_density(x, h, volumes=volumes)`` at every particle to 1e-9
    relative: on a lattice with V_j = 1/n and with the one-pass V_j = 1/rho_j, and on random
    particle sets with random volumes. Notebook 06, exercise 2.

    Parameters
    ----------
    my_shepard : callable
        The student's function of the positions, h and one volume per particle.

    Raises
    ------
    CheckFailed
        Naming the first set where it differs, and the slip when it is a common one: the
        volumes left out of the denominator, the fraction upside down, the plain density
        (no denominator), the given volumes ignored in favour of 1/rho_j.
    """
    rng = np.random.default_rng(19)
    lattice = uniform_positions(50)
    h = smoothing_length(lattice, 2.0)
    cases = [(lattice, h, np.full(50, 1 / 50)), (lattice, h, 1.0 / density(lattice, h))]
    for _ in range(4):
        x = rng.permutation(rng.random(int(rng.integers(10, 80))))
        cases.append((x, smoothing_length(x, 1.8), rng.uniform(0.5, 1.5, x.size) / x.size))
    _refuse_shortcuts(
        my_shepard,
        _DENSITY_SUMS,
        "write both sums over j yourself",
        ("sph.cubic_spline", "sph.M4"),
    )
    for x, h, volumes in cases:
        call = f"{my_shepard.__name__}(<{x.size} positions>, {h:.6g}, <{x.size} volumes>)"
        result = _call(
            my_shepard, x.copy(), h, volumes.copy(), shown=call[call.index("(") + 1 : -1]
        )
        got = _as_float_array(my_shepard, result, call, shape=x.shape)
        expected = shepard_density(x, h, volumes=volumes)
        if np.allclose(got, expected, rtol=1e-9, atol=0.0):
            continue
        order = _order_slip(got, expected, x, 1e-9)
        if order:
            raise CheckFailed(f"{call}: {order}")
        rho = density(x, h)
        kernel_sum = density(x, h, volumes)
        self_w = float(M4(0.0, h))
        slips = {
            "the volume is taken at i: the denominator is sum_j V_j W_ij, with each "
            "neighbour's own V_j inside the sum": 1.0 / volumes,
            "that uses one mean volume for every particle; use each neighbour's V_j": np.full(
                x.size, 1.0 / np.mean(volumes)
            ),
            "the j = i term is missing from both sums (a particle is its own neighbour)": (
                rho - self_w
            )
            / (kernel_sum - volumes * self_w),
            "the denominator needs the volumes: sum_j V_j W_ij, not sum_j W_ij": rho / rho,
            "the fraction is upside down: sum_j m_j W_ij goes on top": kernel_sum / rho,
            "that is the plain density of equation (1): divide it by sum_j V_j W_ij": rho,
            "the volumes argument was ignored (you used V_j = 1/rho_j)": shepard_density(x, h),
        }
        for why, value in slips.items():
            if got.shape == value.shape and np.allclose(got, value, rtol=1e-9, atol=0.0):
                if not np.allclose(value, expected, rtol=1e-9, atol=0.0):
                    raise CheckFailed(f"{call}: {why}")
        _compare(call, got, expected, x, "x")
    _passed(
        f"your Shepard density matches sum_j W_ij / sum_j V_j W_ij on {len(cases)} sets (1e-9)."
    )


def _periodic_density(x: np.ndarray, h: float, *, self_term: bool = True) -> np.ndarray:
    """rho_i of unit masses in the periodic box [0, 1), by the minimum-image convention."""
    r = x[:, None] - x[None, :]
    r -= np.round(r)
    rho = M4(r, h).sum(axis=1)
    return rho if self_term else rho - float(M4(0.0, h))


def _bias_and_scatter(rho: np.ndarray, ddof: int = 0) -> tuple[float, float]:
    error = rho / rho.size - 1.0
    return float(np.mean(error)), float(np.std(error, ddof=ddof))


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


def check_bias_and_scatter(my_bias_and_scatter: Callable[[Any, float], Any]) -> None:
    """Check ``my_bias_and_scatter(x, eta)``: h in spacings, bias and scatter of rho/n - 1.

    The exercise's h = eta * MEAN_i MIN_j |x_i - x_j| (the plain nearest-neighbour distances,
    not periodic ones), unit masses, the periodic box [0, 1) (minimum image), then the mean
    (bias) and the standard deviation (scatter) of rho_i/n - 1 over all particles, as
    fractions (not percent). Relative tolerance 1e-6 (absolute 1e-9). np.std with ddof 0 or 1
    both pass: at n >= 120 they differ by 0.4 % at most, far more than 1e-6, so both are
    accepted by name, not by the tolerance. h is checked first. The library's density sums
    are refused; sph.smoothing_length and the kernel are allowed.

    Parameters
    ----------
    my_bias_and_scatter : callable
        The student's function of the positions and eta, returning three numbers.

    Raises
    ------
    CheckFailed
        At the first particle set where an answer is off, naming the slip when it is a common
        one (h = eta/n, h from periodic distances, the self term left out, the rms for the
        scatter, open walls, r - floor(r) for the wrap, percent).
    """
    _refuse_shortcuts(
        my_bias_and_scatter,
        _DENSITY_SUMS,
        "write the periodic sum over j yourself",
        ("sph.smoothing_length", "sph.cubic_spline", "sph.M4"),
    )
    cases = [
        ("jittered", jittered_positions(200, 0.3, seed=0), 1.0),
        ("jittered", jittered_positions(300, 0.45, seed=1), 1.5),
        ("jittered", jittered_positions(150, 0.1, seed=2), 2.0),
        ("random", random_positions(200, seed=3), 1.2),
        ("random", random_positions(120, seed=4), 3.0),
    ]

    def close(value: float, expected: float) -> bool:
        return math.isclose(value, expected, rel_tol=1e-6, abs_tol=1e-9)

    for kind, x, eta in cases:
        n = x.size
        call = f"{my_bias_and_scatter.__name__}(<{n} {kind} positions>, {eta:g})"
        got = _numbers(
            _call(my_bias_and_scatter, x.copy(), eta, shown=f"<{n} {kind} positions>, {eta:g}"),
            3,
            call,
            "three numbers (h in spacings, bias, scatter)",
        )
        h = smoothing_length(x, eta)
        spacings, my_bias, my_scatter = got
        if not close(spacings, h * n):
            r = np.abs(x[:, None] - x[None, :])
            r = np.minimum(r, 1 - r)
            np.fill_diagonal(r, np.inf)
            periodic_h = eta * float(np.mean(r.min(axis=1)))
            if close(spacings, h):
                slip = "that is h itself; give h in spacings, h n"
            elif close(spacings, eta):
                slip = "that is eta, the h of a lattice; disorder shortens the nearest distances"
            elif close(spacings, periodic_h * n):
                slip = (
                    "that is with periodic nearest-neighbour distances; the exercise's h uses "
                    "the plain ones, sph.smoothing_length(x, eta)"
                )
            else:
                slip = "h = eta * MEAN_i MIN_j |x_i - x_j|, in spacings h n"
            raise CheckFailed(
                f"{call} returned h = {spacings:.8g} spacings; expected {h * n:.8g}: {slip} "
                "(h is checked first: bias and scatter depend on it)"
            )
        bias, scatter = _bias_and_scatter(_periodic_density(x, h))
        scatters = (scatter, _bias_and_scatter(_periodic_density(x, h), ddof=1)[1])
        if close(my_bias, bias) and any(close(my_scatter, s) for s in scatters):
            continue
        r = x[:, None] - x[None, :]
        floor_wrap = _bias_and_scatter(M4(r - np.floor(r), h).sum(axis=1))
        no_self = _bias_and_scatter(_periodic_density(x, h, self_term=False))
        open_walls = _bias_and_scatter(density(x, h))
        if close(my_bias, 100 * bias) or close(my_scatter, 100 * scatter):
            slip = "that is in percent: return fractions (0.088, not 8.8)"
        elif close(my_bias, no_self[0]):
            slip = "the j = i term m W(0) is missing: each particle is its own neighbour"
        elif close(my_bias, bias) and close(my_scatter, math.hypot(bias, scatter)):
            slip = "your scatter is the rms, which holds the bias too: take the standard deviation"
        elif close(my_bias, floor_wrap[0]):
            slip = (
                "r - floor(r) puts every separation in [0, 1), so a neighbour just to the left "
                "lands near 1: the nearest image is r - round(r)"
            )
        elif close(my_bias, open_walls[0]):
            slip = "that is with open walls: wrap the separations, r - round(r), for periodic ones"
        else:
            slip = (
                "bias is the mean and scatter the standard deviation of rho_i/n - 1 (np.std "
                "with ddof 0 or 1 both pass)"
            )
        raise CheckFailed(
            f"{call} returned bias {my_bias:.8g}, scatter {my_scatter:.8g}; expected "
            f"{bias:.8g} and {scatter:.8g} (h = {h * n:.4f} spacings): {slip}"
        )
    _passed(
        f"h in spacings, bias and scatter are right for {len(cases)} jittered and random sets, "
        "to 1e-6."
    )


def check_drho_dh(my_drho_dh: Callable[[Any, float], Any]) -> None:
    """Check ``my_drho_dh(r, h)``: d rho/dh = -2/(3 h^2) sum_j [w(q_j) + q_j w'(q_j)], unit masses.

    ``r`` holds the separations x_j - x_i from one particle to every particle, its own 0 included.
    Relative tolerance 1e-9.

    Parameters
    ----------
    my_drho_dh : callable
        The student's derivative of equation (1) with respect to h, for unit masses.

    Raises
    ------
    CheckFailed
        At the first case that is off, naming the slip when it is a common one (the sign, the
        derivative of the prefactor 2/(3h) left out, the self term left out).
    """
    _refuse_shortcuts(
        my_drho_dh,
        ("adaptive.*", "hydro.*", "density.*"),
        "differentiate equation (1) with respect to h and sum the terms yourself",
        ("sph.M4 (its shape and shape_derivative)", "sph.cubic_spline"),
    )
    rng = np.random.default_rng(29)
    sigma = M4.normalisation(1)
    cases = []
    for _ in range(8):
        x = jittered_positions(int(rng.integers(20, 80)), float(rng.uniform(0, 0.45)), seed=7)
        i = int(rng.integers(0, x.size))
        cases.append((x - x[i], smoothing_length(x, float(rng.uniform(0.9, 3.0)))))
    for r, h in cases:
        call = f"{my_drho_dh.__name__}(<{r.size} separations>, {h:.6g})"
        got = _number(
            _call(my_drho_dh, r.copy(), h, shown=f"<{r.size} separations>, {h:.6g}"),
            call,
            "one number, d rho/dh",
        )
        q = np.abs(r) / h
        w, slope = M4.shape(q), q * M4.shape_derivative(q)
        expected = -sigma / h**2 * float(np.sum(w + slope))
        if _close(got, expected):
            continue
        if _close(got, -expected, rel_tol=1e-9):
            slip = "the sign is wrong: d(1/h)/dh and dq/dh = -q/h both bring a minus sign"
        elif _close(got, -sigma / h**2 * float(np.sum(slope)), rel_tol=1e-9):
            slip = "the derivative of the prefactor 2/(3h), -2/(3h^2) w(q), is missing"
        elif _close(got, -sigma / h**2 * float(np.sum(w)), rel_tol=1e-9):
            slip = "the term q w'(q) from dq/dh = -q/h is missing"
        elif _close(got, expected + sigma / h**2, rel_tol=1e-9):
            slip = "the j = i term is missing: its w(0) = 1 changes with h too"
        else:
            slip = "differentiate (2/(3h)) w(|r|/h) with respect to h for each j and sum"
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(f"{call} returned {shown}; expected {wanted}: {slip}")
    _passed(f"your d rho/dh matches -2/(3h^2) sum [w + q w'(q)] for {len(cases)} particles.")


def _newton_one(
    x: np.ndarray,
    i: int,
    eta: float,
    *,
    self_term: bool = True,
    start: float | None = None,
    update: str = "newton",
    max_steps: int = 100,
) -> tuple[float, int]:
    """The loop of 07's exercise 3, or one with a slip: h_i and the steps made.

    ``update`` is "newton" (the exercise), "flipped" (d rho/dh with the wrong sign) or
    "fixed" (the fixed-point update h <- eta / rho, no f'); ``self_term=False`` leaves j = i
    out; ``start`` another first h; ``max_steps`` stops early (1: one Newton step only).
    """
    sigma = M4.normalisation(1)
    r = np.abs((np.delete(x, i) if not self_term else x) - x[i])
    h = smoothing_length(x, eta) if start is None else start
    for step in range(1, max_steps + 1):
        q = r / h
        rho = sigma / h * float(np.sum(M4.shape(q)))
        drho = -sigma / h**2 * float(np.sum(M4.shape(q) + q * M4.shape_derivative(q)))
        if update == "fixed":
            guess = eta / rho
        else:
            guess = h - (rho - eta / h) / ((-drho if update == "flipped" else drho) + eta / h**2)
        new = min(max(guess, 0.8 * h), 1.2 * h)
        if abs(new - h) < 1e-10 * h:
            return new, step
        h = new
    return h, max_steps


def check_adaptive_h(my_adaptive_h: Callable[[Any, int, float], Any]) -> None:
    """Check ``my_adaptive_h(x, i, eta)``: (h_i, steps) with h_i = eta / rho_i(h_i), open walls.

    Unit masses; start from the exercise's h, Newton-Raphson steps clamped to [0.8 h, 1.2 h],
    stop when a step changes h by less than 1e-10 h. h_i (one float, not an array of shape
    (1,)) must agree to 1e-8 relative with :func:`~sph_lib.adaptive.adaptive_smoothing_lengths`
    converged to 1e-12, and the number of steps (the last, small one included) with the same
    loop's to within one, by design: counting the last step or not both pass, and so does a
    loop without the clamp (on these particle sets an unclamped loop finds the same h_i in
    the same number of steps, within one; tests/test_checks_07.py runs it). The library's
    adaptive solver is refused; sph.smoothing_length, the kernel and the student's own
    my_drho_dh are allowed.

    Parameters
    ----------
    my_adaptive_h : callable
        The student's Newton-Raphson loop for particle ``i``, returning h_i and the steps made.

    Raises
    ------
    CheckFailed
        At the first case that is off, naming the slip when it is a common one (no iteration,
        a single Newton step, the fixed-point update without f', the self term left out, the
        sign of d rho/dh in f', a miscounted loop).
    """
    _refuse_shortcuts(
        my_adaptive_h,
        ("adaptive.*", "hydro.*", "density.*"),
        "write the Newton-Raphson loop for one particle yourself",
        ("sph.smoothing_length", "sph.cubic_spline", "sph.M4", "your my_drho_dh"),
    )
    cases = [
        (uniform_positions(40), 20, 1.2),
        (jittered_positions(100, 0.3, seed=4), 50, 1.2),
        (jittered_positions(100, 0.3, seed=4), 0, 1.2),
        (jittered_positions(60, 0.2, seed=5), 31, 2.0),
        (jittered_positions(80, 0.45, seed=6), 7, 1.5),
    ]
    sigma = M4.normalisation(1)
    answers = []
    for x, i, eta in cases:
        call = f"{my_adaptive_h.__name__}(<{x.size} positions>, {i}, {eta:g})"
        got = _call(my_adaptive_h, x.copy(), i, eta, shown=f"<{x.size} positions>, {i}, {eta:g}")
        h, steps = _numbers(got, 2, call, "two numbers, h_i > 0 and the steps made")
        if not h > 0:
            raise CheckFailed(f"{call} returned h_i = {h:.10g}; h_i must be > 0")
        answers.append((call, h, steps))
    expected_h = [
        float(adaptive_smoothing_lengths(x, 1.0, eta, tolerance=1e-12).h[i]) for x, i, eta in cases
    ]
    counts = [_newton_one(x, i, eta)[1] for x, i, eta in cases]
    for (x, i, eta), (call, h, steps), expected, newton_steps in zip(
        cases, answers, expected_h, counts, strict=True
    ):
        if math.isclose(h, expected, rel_tol=1e-8):
            if abs(steps - newton_steps) <= 1:
                continue
            # a slip is named when it explains the counts of every case whose h_i is right
            right = [
                (c, a)
                for c, a, e in zip(cases, answers, expected_h, strict=True)
                if math.isclose(a[1], e, rel_tol=1e-8)
            ]

            def explains(right: list[Any] = right, **variant: Any) -> bool:
                return all(abs(a[2] - _newton_one(*c, **variant)[1]) <= 1 for c, a in right)

            if all(abs(a[2] - _newton_one(*c, start=c[2] / c[0].size)[1]) <= 1 for c, a in right):
                slip = "that is the count from h = eta/n; start from the exercise's h, eta times "
                slip += "the mean nearest-neighbour distance"
            elif explains(update="flipped"):
                slip = "f' = d rho/dh + eta/h^2 is off (check the sign of d rho/dh)"
            elif explains(update="fixed"):
                slip = (
                    "that is the count of the fixed-point update h <- eta/rho (no f'); "
                    "Newton-Raphson divides f by f' = d rho/dh + eta/h^2"
                )
            else:
                slip = (
                    "h_i is right, so the count is off: count each update once, the last small "
                    "one included (one more or less passes)"
                )
            raise CheckFailed(
                f"{call} found h_i = {h:.10g} in {steps:g} steps where Newton-Raphson needs "
                f"{newton_steps}: {slip}"
            )
        if math.isclose(h, smoothing_length(x, eta), rel_tol=1e-9):
            slip = "that is the starting h: iterate h <- h - f/f' until the step is below 1e-10 h"
        elif math.isclose(h, _newton_one(x, i, eta, max_steps=1)[0], rel_tol=1e-9):
            slip = "that is h after one Newton step: repeat the step until it is below 1e-10 h"
        elif math.isclose(h, _newton_one(x, i, eta, self_term=False)[0], rel_tol=1e-6):
            slip = "the j = i term is missing from rho (a particle is its own neighbour)"
        else:
            ratio = sigma * float(np.sum(M4.shape(np.abs(x - x[i]) / h))) / eta
            slip = f"there rho h / eta = {ratio:.6g}, not 1: check f, f' and the clamp"
        shown, wanted = _distinct(h, expected)
        raise CheckFailed(f"{call} returned h_i = {shown}; expected {wanted}: {slip}")
    _passed(f"your Newton-Raphson loop finds h_i = eta / rho_i for {len(cases)} particles to 1e-8.")


def check_kernel_shape(my_shape: Callable[[Any], Any], kernel: str) -> None:
    """Check ``my_shape(q)`` against the dimensionless shape w(q) of a library kernel.

    Tolerance 1e-9 relative (1e-12 absolute), the worst point reported. The library's kernel
    objects (``sph.M6.shape``, ``sph.KERNELS["M6"]``, ``sph.get_kernel``) are refused.

    Parameters
    ----------
    my_shape : callable
        The student's w(q) for a numpy array of q >= 0.
    kernel : str
        The kernel's name, for example ``"M6"``.

    Raises
    ------
    CheckFailed
        At the worst q where it differs.
    """
    _refuse_shortcuts(my_shape, ("kernels.*",), "write the truncated powers yourself")
    reference = get_kernel(kernel)
    q = np.linspace(0.0, reference.support + 1.0, 701)
    call = f"{my_shape.__name__}(q)"
    got = _as_float_array(my_shape, _call(my_shape, q.copy(), shown="q"), call, shape=q.shape)
    _compare(call, got, reference.shape(q), q, "q")
    _passed(
        f"your shape matches {reference.name}'s w(q) at {q.size} points, "
        f"0 <= q <= {reference.support + 1:g}."
    )


def _trial_kernel() -> Any:
    """A made-up kernel, w = (1 - q/1.7)^2 for q < 1.7, that no table lists (1D only)."""
    from ..kernels import Kernel

    return Kernel(
        name="Trial",
        description="a made-up kernel of the check, (1 - q/1.7)^2",
        support=1.7,
        normalisation_by_dim={1: _TRIAL_SIGMA[1]},
        normalisation_text={1: "3/3.4"},
        shape=_trial_shape,
        shape_derivative=lambda q: np.where(np.asarray(q) < 1.7, -2 / 1.7 * (1 - q / 1.7), 0.0),
    )


def check_matched_eta(my_matched_eta: Callable[[str, float], Any]) -> None:
    """Check ``my_matched_eta(kernel, eta)``: the eta with the same kernel width as M4 at eta.

    Five library kernels and etas, then a made-up kernel "Trial", w = (1 - q/1.7)^2, at
    eta = 1.37: while the check runs it is in ``sph.KERNELS`` (and ``sph.get_kernel``), so a
    function that computes the widths from the kernel passes and typed-in numbers do not.
    Tolerance 1e-3 relative; one float. ``sph.matched_eta`` and ``sph.kernel_width`` are
    refused; the kernels (``sph.KERNELS[name]``, its shape, support and normalisation) are
    allowed.

    Parameters
    ----------
    my_matched_eta : callable
        The student's function of a kernel name and M4's eta.

    Raises
    ------
    CheckFailed
        At the first case off by more than 1e-3 relative, naming the support ratio, the
        normalisation counted twice or left out, and typed-in numbers.
    """
    from ..kernels import KERNELS, kernel_width

    _refuse_shortcuts(
        my_matched_eta,
        ("kernels.matched_eta", "kernels.kernel_width"),
        "compute the two widths from the kernels' shapes yourself",
        ("sph.KERNELS[name] and sph.M4: .shape, .support, .normalisation(1)",),
    )
    trial = _trial_kernel()
    cases = [("M5", 1.2), ("M6", 1.2), ("WendlandC2", 1.2), ("Gaussian", 1.2), ("M6", 2.0)]
    cases += [("Trial", 1.37)]
    for name, eta in cases:
        kernel = trial if name == "Trial" else get_kernel(name)
        call = f"{my_matched_eta.__name__}({name!r}, {eta:g})"
        KERNELS["Trial"] = trial
        try:
            result = _call(my_matched_eta, name, eta, shown=f"{name!r}, {eta:g}")
        except CheckFailed as error:
            if name == "Trial":
                raise CheckFailed(
                    f"{error}: the check also passes a made-up kernel, 'Trial', that no table "
                    "lists (it is in sph.KERNELS while the check runs): compute the widths from "
                    "the kernel's shape"
                ) from None
            raise
        finally:
            del KERNELS["Trial"]
        got = _number(result, call, "one number, the matched eta")
        expected = eta * kernel_width(M4) / kernel_width(kernel)
        if _close(got, expected, rel_tol=1e-3):
            continue
        s4, sk = M4.normalisation(1), kernel.normalisation(1)
        ratio = kernel_width(M4) / kernel_width(kernel)
        slips = {
            "that is the ratio of the supports, eta R_M4 / R (for the B-splines also the ratio "
            "of the variances): match the widths, the standard deviations, the square root of "
            "the second moment": eta * M4.support / kernel.support,
            "the normalisation is counted twice: kernel(q, 1.0) already holds sigma / h, so do "
            "not multiply by normalisation(1) again": eta * ratio * math.sqrt(s4 / sk),
            "the normalisation sigma_1 is missing from the second moment": eta
            * ratio
            * math.sqrt(sk / s4),
            "that is the ratio of the variances: the width is the square root of the second "
            "moment": eta * ratio**2,
        }
        hint = next((f": {why}" for why, v in slips.items() if _close(got, v, rel_tol=1e-3)), "")
        if not hint and name == "Trial":
            hint = (
                ": 'Trial' is a made-up kernel no table lists; compute both widths from the "
                "kernels' shapes"
            )
        raise CheckFailed(
            f"{call} returned {got:.6g}; expected {expected:.6g} (eta times M4's width over "
            f"{name}'s width){hint}"
        )
    _passed(
        f"your matched eta is right for {len({c[0] for c in cases})} kernels and etas, to 1e-3."
    )


# Toro (2009), Table 4.1: the five standard Riemann problems, (left, right) as (rho, u, p)
_TORO_TESTS = (
    ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1)),
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4)),
    ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)),
    ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0)),
    ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950)),
)


def _pressure_branches(p: float, rho_k: float, p_k: float, gamma: float) -> tuple[float, float]:
    """Toro's f_K on the shock branch and on the rarefaction branch, both at p."""
    a_k, b_k = 2 / ((gamma + 1) * rho_k), (gamma - 1) / (gamma + 1) * p_k
    shock = (p - p_k) * math.sqrt(a_k / (p + b_k))
    c_k = math.sqrt(gamma * p_k / rho_k)
    rarefaction = 2 * c_k / (gamma - 1) * ((p / p_k) ** ((gamma - 1) / (2 * gamma)) - 1)
    return shock, rarefaction


def check_pressure_function(my_pressure_function: Callable[..., Any]) -> None:
    """Check ``my_pressure_function(p, rho_k, p_k, gamma)``: Toro's f_K(p) for one side.

    Tolerance 1e-9 relative; one float. The library's Riemann solver (``pressure_function``,
    ``star_state``, ``exact_riemann``) is refused.

    Parameters
    ----------
    my_pressure_function : callable
        The student's f_K for one trial pressure (a float).

    Raises
    ------
    CheckFailed
        At the first (p, state) where it differs, naming the slip: the sign flipped on a
        branch, the branches swapped, or (else) what that branch is made of.
    """
    _refuse_shortcuts(
        my_pressure_function,
        ("riemann.*", "shock_tube.*", "hydro.*"),
        "write the two branches of f_K yourself",
    )
    cases = [
        (p, rho_k, p_k, gamma)
        for rho_k, p_k in ((1.0, 1.0), (0.125, 0.1), (5.0, 460.0))
        for p in (0.01 * p_k, 0.3 * p_k, p_k, 3.0 * p_k, 50.0 * p_k)
        for gamma in (1.4, 5.0 / 3.0)
    ]
    for p, rho_k, p_k, gamma in cases:
        expected = pressure_function(p, (rho_k, 0.0, p_k), gamma)[0]
        call = f"{my_pressure_function.__name__}({p:g}, {rho_k:g}, {p_k:g}, {gamma:.4g})"
        got = _number(_call(my_pressure_function, p, rho_k, p_k, gamma), call, "one number, f_K(p)")
        if _close(got, expected) or (expected == 0.0 and got == 0.0):
            continue
        shock, rarefaction = _pressure_branches(p, rho_k, p_k, gamma)
        is_shock = p > p_k
        other = rarefaction if is_shock else shock
        branch = "shock, p > p_K" if is_shock else "rarefaction, p <= p_K"
        if _close(got, -expected):
            hint = "the sign is flipped on this branch: f_K(p) is negative for p < p_K, "
            hint += "positive for p > p_K"
        elif _close(got, other):
            hint = (
                "that is the other branch's formula: the shock formula is for p > p_K, the "
                "rarefaction formula for p <= p_K"
            )
        elif is_shock:
            hint = "the shock branch is (p - p_K) sqrt(A_K / (p + B_K)): check A_K and B_K"
            hint += ", A_K = 2/((gamma+1) rho_K), B_K = (gamma-1)/(gamma+1) p_K"
        else:
            hint = (
                "the rarefaction branch is 2 c_K/(gamma-1) ((p/p_K)^((gamma-1)/(2 gamma)) - 1): "
                "check c_K = sqrt(gamma p_K / rho_K) and the exponent"
            )
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(f"{call} returned {shown}; expected {wanted} ({branch}): {hint}")
    _passed(f"your f_K(p) matches on both branches in {len(cases)} cases.")


def _star_pressure(
    left: tuple[float, float, float],
    right: tuple[float, float, float],
    gamma: float,
    *,
    jump: float = 1.0,
    steps: int = 200,
) -> float:
    """p* by Newton from the mean pressure, the velocity term times ``jump`` (a slip if not 1)."""
    p = 0.5 * (left[2] + right[2])
    for _ in range(steps):
        f_l, d_l = pressure_function(p, (left[0], 0.0, left[2]), gamma)
        f_r, d_r = pressure_function(p, (right[0], 0.0, right[2]), gamma)
        new = max(p - (f_l + f_r + jump * (right[1] - left[1])) / (d_l + d_r), 1e-3 * p)
        if abs(new - p) < 1e-14 * p:
            return new
        p = new
    return p


def check_star_pressure(my_star_pressure: Callable[..., Any]) -> None:
    """Check ``my_star_pressure(left, right, gamma)``: p* by Newton-Raphson on f(p) = 0.

    Tolerance 1e-6 relative; one float. The library's ``star_state``, ``exact_riemann`` and
    ``pressure_function`` are refused; the student's own f_K of exercise 1 is allowed.

    Parameters
    ----------
    my_star_pressure : callable
        The student's solver, for states (rho, u, p).

    Raises
    ------
    CheckFailed
        At the first of Toro's five tests where p* is off, naming the slip: one Newton step
        only, the velocity jump written u_L - u_R, the velocity jump left out, the starting
        guess returned.
    """
    _refuse_shortcuts(
        my_star_pressure,
        ("riemann.*", "shock_tube.*", "hydro.*"),
        "write the Newton-Raphson iteration on f(p) yourself",
        ("your my_pressure_function of exercise 1",),
    )
    for k, (left, right) in enumerate(_TORO_TESTS, start=1):
        expected = star_state(left, right, 1.4)[0]
        call = f"{my_star_pressure.__name__}(left, right, 1.4)"
        got = _number(
            _call(my_star_pressure, left, right, 1.4, shown="left, right, 1.4"),
            call,
            "one number, p*",
        )
        if _close(got, expected, rel_tol=1e-6):
            continue
        slips = {
            "the velocity jump u_R - u_L is missing from f(p)": _star_pressure(
                left, right, 1.4, jump=0.0
            ),
            "the velocity jump has the wrong sign: the term is u_R - u_L": _star_pressure(
                left, right, 1.4, jump=-1.0
            ),
            "that is p after one Newton step: repeat the step until p stops changing": (
                _star_pressure(left, right, 1.4, steps=1)
            ),
            "that is the starting guess: iterate p <- p - f(p)/f'(p)": 0.5 * (left[2] + right[2]),
        }
        hint = next(
            (
                why
                for why, v in slips.items()
                if _close(got, v, rel_tol=1e-4) and not _close(v, expected, rel_tol=1e-6)
            ),
            "check f(p), its derivative and the stopping rule",
        )
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(
            f"{call} returned {shown} for Toro's test {k}; expected p* = {wanted}: {hint}"
        )
    _passed("your Newton iteration finds p* of Toro's five tests to 1e-6.")


def _tube_state(seed: int = 3) -> tuple[np.ndarray, float, Any]:
    """A disordered, unevenly heated tube and its SPH state without dissipation."""
    rng = np.random.default_rng(seed)
    x, v, u, m = shock_tube_particles((1.0, 0.0, 1.0), (0.5, 0.0, 0.6), n_left=80)
    spacing = np.diff(x).min()
    x = x + rng.uniform(-0.2, 0.2, x.size) * spacing
    u = u * rng.uniform(0.8, 1.2, x.size)
    state = sph_derivatives(x, v, u, m, 1.2 * np.gradient(x), alpha=0.0, beta=0.0, alpha_u=0.0)
    return x, m, state


def _acceleration(
    i: int,
    x: np.ndarray,
    rho: np.ndarray,
    p: np.ndarray,
    omega: np.ndarray,
    h: np.ndarray,
    m: Any,
    slip: str = "",
) -> float:
    """dv_i/dt of the grad-h momentum equation (no viscosity), or with one named slip."""
    r = x[i] - x
    power = 1 if slip == "1/h" else 2
    h_j = np.full_like(h, h[i]) if slip == "one h" else h
    f_i = (2 / 3) / h[i] ** power * M4.shape_derivative(np.abs(r) / h[i])
    f_j = (2 / 3) / h_j**power * M4.shape_derivative(np.abs(r) / h_j)
    om = np.ones_like(omega) if slip == "omega" else omega
    rho_power = 1 if slip == "rho" else 2
    mass = 1.0 if slip == "mass" else m
    terms = mass * (p[i] / (om[i] * rho[i] ** rho_power) * f_i + p / (om * rho**rho_power) * f_j)
    value = -float(np.sum(terms * np.sign(r)))
    return -value if slip == "sign" else value


_ACCELERATION_SLIPS = {
    "omega": "the 1/Omega of the grad-h terms is missing (P_i / (Omega_i rho_i^2))",
    "one h": "one h for both kernel gradients: the P_i term uses h_i, the P_j term h_j",
    "1/h": "dW/dr = (2/3) w'(q) / h^2 in 1D: a 1/h is missing (1/h instead of 1/h^2)",
    "sign": "the sign is flipped: r_ij = x_i - x_j, and dv_i/dt = -sum_j ...",
    "rho": "P/rho appears where P/rho^2 belongs",
    "mass": "the mass m_j is missing from the sum",
}


def check_acceleration(my_acceleration: Callable[..., Any]) -> None:
    """Check ``my_acceleration(i, x, rho, p, omega, h, m)``: dv_i/dt from the pressure forces.

    Tolerance 1e-8 relative; one float (the sum over j). The library's SPH derivatives
    (``sph_lib.hydro``) are refused; ``sph.M4`` (its shape_derivative) is allowed.

    Parameters
    ----------
    my_acceleration : callable
        The student's momentum equation for particle ``i`` (grad-h form, no viscosity).

    Raises
    ------
    CheckFailed
        At the first particle where it differs, naming the slip: 1/Omega missing, one h for
        both gradients, 1/h for 1/h^2, the sign, P/rho for P/rho^2, m_j missing.
    """
    _refuse_shortcuts(
        my_acceleration,
        ("hydro.*", "shock_tube.*", "density.*", "interpolation.*", "pairs.*"),
        "write the sum over j of the momentum equation yourself",
        ("sph.M4 (its shape_derivative)",),
    )
    x, m, state = _tube_state()
    inside = np.flatnonzero(np.abs(x) < 0.3)
    for i in inside[:: max(1, inside.size // 12)]:
        expected = float(state.dvdt[i])
        call = f"{my_acceleration.__name__}({int(i)}, x, rho, p, omega, h, m)"
        args = (x.copy(), state.rho.copy(), state.p.copy(), state.omega.copy(), state.h.copy())
        result = _call(my_acceleration, int(i), *args, m, shown=f"{int(i)}, x, rho, p, omega, h, m")
        got = _number(result, call, "one number, dv_i/dt (the sum over j, not its terms)")
        if _close(got, expected, rel_tol=1e-8):
            continue
        hint = next(
            (
                why
                for slip, why in _ACCELERATION_SLIPS.items()
                if _close(got, _acceleration(int(i), x, *args[1:], m, slip), rel_tol=1e-8)
            ),
            "check each factor of equation (10.5) against the text",
        )
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(f"{call} returned {shown}; expected {wanted}: {hint}")
    _passed("your momentum equation matches the library's on 12 particles of a disordered tube.")


def _time_step(
    x: np.ndarray, v: np.ndarray, c: np.ndarray, h: np.ndarray, courant: float, slip: str = ""
) -> float:
    """The Courant time step of 10's exercise 4, or with one named slip."""
    r = x[:, None] - x[None, :]
    reach = (1.0 if slip == "reach h" else 2.0) * h[:, None]
    near = (np.abs(r) < reach) & ~np.eye(x.size, dtype=bool)
    approach = (v[:, None] - v[None, :]) * np.sign(r)
    term = {
        "abs": 2 * np.abs(approach),
        "beta 1": np.maximum(0.0, -approach),
        "no term": 0.0 * approach,
    }.get(slip, 2 * np.maximum(0.0, -approach))
    sound = c[:, None] + 0.0 * r if slip == "c_a only" else np.maximum(c[:, None], c[None, :])
    pair = np.where(near, sound + term, -np.inf)
    vsig = np.maximum(c, pair.max(axis=1))
    if slip == "sound only":
        vsig = c
    if slip == "global":
        return courant * float(np.min(h) / np.max(vsig))
    return (1.0 if slip == "no courant" else courant) * float(np.min(h / vsig))


_TIME_STEP_SLIPS = {
    "sound only": "that is C min h_a / c_a: v_sig,a also takes the neighbours' sound speeds and "
    "the approach term",
    "no term": "the approach term 2 max(0, -v_ab.r_ab) is missing from v_sig",
    "c_a only": "max(c_a, c_b) is the larger of the pair's sound speeds, not c_a alone",
    "abs": "|v_ab.r_ab| counts receding pairs too: only approaching pairs add, max(0, -v_ab.r_ab)",
    "beta 1": "the approach term has the factor beta = 2 (2 max(0, -v_ab.r_ab)), not 1",
    "reach h": "the neighbours are those within 2 h_a, the kernel's support, not h_a",
    "global": "that is C min(h) / max(v_sig): take the min over particles of h_a / v_sig,a",
    "no courant": "the Courant factor C is missing",
}


def check_time_step(my_time_step: Callable[..., Any]) -> None:
    """Check ``my_time_step(x, v, c, h, courant)``: the Courant time step of the shock tube.

    Tolerance 1e-9 relative; one float. The library's ``courant_time_step`` (``sph_lib.hydro``)
    is refused.

    Parameters
    ----------
    my_time_step : callable
        The student's dt for sorted positions, velocities, sound speeds and h.

    Raises
    ------
    CheckFailed
        At the first configuration where dt differs, naming the slip: no signal velocity,
        c_a alone, |v.r|, beta = 1, the reach h, a global min/max, C forgotten.
    """
    _refuse_shortcuts(
        my_time_step,
        ("hydro.*", "shock_tube.*"),
        "write the signal velocities and the minimum yourself",
    )
    rng = np.random.default_rng(11)
    for trial in range(6):
        n = 40
        x = np.sort(rng.uniform(0.0, 1.0, n))
        v = rng.normal(0.0, 1.0, n) * (trial > 0)
        c = rng.uniform(0.5, 2.0, n)
        h = rng.uniform(0.02, 0.06, n)
        expected = courant_time_step(x, v, c, h, 0.3)
        call = f"{my_time_step.__name__}(x, v, c, h, 0.3)"
        got = _number(
            _call(
                my_time_step, x.copy(), v.copy(), c.copy(), h.copy(), 0.3, shown="x, v, c, h, 0.3"
            ),
            call,
            "one number, dt",
        )
        if _close(got, expected):
            continue
        hint = next(
            (
                why
                for slip, why in _TIME_STEP_SLIPS.items()
                if _close(got, _time_step(x, v, c, h, 0.3, slip))
                and not _close(_time_step(x, v, c, h, 0.3, slip), expected)
            ),
            "dt = C min_a h_a / v_sig,a: check v_sig,a against equation (8)",
        )
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(
            f"{call} returned {shown} for "
            f"{'particles at rest' if trial == 0 else 'moving particles'}; expected {wanted}: "
            f"{hint}"
        )
    _passed("your Courant time step matches in 6 configurations, at rest and moving.")


def _field_cases(seed: int) -> list[tuple[np.ndarray, float, np.ndarray, np.ndarray, np.ndarray]]:
    """Particle sets with unequal masses, a field and densities: (x, h, A, m, rho)."""
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(6):
        n = int(rng.integers(5, 60))
        x = uniform_positions(n) if k == 0 else _random_positions(rng, n)
        h = smoothing_length(x, float(rng.uniform(1.0, 3.0)))
        m = rng.uniform(0.5, 1.5, n)
        cases.append((x, h, np.sin(3 * x) + x**2, m, rng.uniform(0.5 * n, 1.5 * n, n)))
    return cases


def _field_mismatch(
    function: Callable[..., Any],
    call: str,
    got: np.ndarray,
    expected: np.ndarray,
    case: tuple[np.ndarray, float, np.ndarray, np.ndarray, np.ndarray],
    slips: dict[str, np.ndarray],
    what: str,
    atol: float,
) -> None:
    """Raise CheckFailed if ``got`` is not ``expected``, naming a slip the whole result matches.

    A slip is named only when the student's whole result equals it (not one particle that
    happens to agree); a result that is right for the same particles sorted is named as the
    slip of summing over index neighbours only.
    """
    close = np.isclose(got, expected, rtol=1e-9, atol=atol)
    if close.all():
        return
    x, h, A, m, rho = case
    i = int(np.flatnonzero(~close)[0])
    hint = next(
        (
            f": {why}"
            for why, value in slips.items()
            if value.shape == got.shape
            and np.allclose(got, value, rtol=1e-7, atol=atol, equal_nan=False)
        ),
        "",
    )
    if not hint and np.isnan(got).any():
        hint = (
            ": a NaN, where r / |r| is 0/0 on the j = i term: use np.sign(r), which is 0 there "
            "(the particle itself adds nothing)"
        )
    order = np.argsort(x)
    if not hint and np.any(order != np.arange(x.size)):
        result = _call(function, x[order], h, A[order], m[order], rho[order])
        resorted = np.empty(x.size)
        try:
            resorted[order] = np.asarray(result, dtype=float).reshape(x.size)
        except (TypeError, ValueError):
            resorted[:] = np.nan
        if np.allclose(resorted, expected, rtol=1e-9, atol=atol):
            hint = (
                ": it is right for the same particles sorted, but x is not sorted here: sum "
                "over every j (not the index neighbours i-3..i+3) and return the values in the "
                "order of x"
            )
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = np.abs(got - expected) / np.abs(expected)
    relative = float(np.max(ratios)) if np.isfinite(ratios).all() else np.inf
    if not hint and 0 < relative < 1e-4:
        hint = (
            f": every value is within {relative:.1g} relative: is the kernel's derivative taken "
            "numerically (a finite difference), or a float32 used? use the exact "
            "sph.M4.shape_derivative(q)"
            if what == "dA/dx"
            else f": every value is within {relative:.1g} relative: is a float32 used?"
        )
    shown, wanted = _distinct(float(got[i]), float(expected[i]))
    raise CheckFailed(
        f"{call}: {what} at particle {i} (x = {x[i]:.6g}) is {shown}; expected {wanted}, "
        f"{int(np.count_nonzero(~close))} of {x.size} values off (tolerance 1e-9 relative){hint}"
    )


def _field_result(call: str, function: Callable[..., Any], result: Any, n: int) -> np.ndarray:
    """The student's per-particle result as n floats, or a sentence saying what came back."""
    got = _as_float_array(function, result, call)
    if got.ndim == 0:
        raise CheckFailed(
            f"{call} returned one number; expected an array of {n} values, one per particle "
            "in the order of x"
        )
    if got.shape != (n,):
        raise CheckFailed(
            f"{call} returned an array of shape {got.shape}; expected a 1-D array of {n} "
            "values, one per particle in the order of x (flatten it, or sum over axis=1)"
        )
    return got


def check_interpolant(my_interpolate: Callable[..., Any]) -> None:
    """Check ``my_interpolate(x, h, A, m, rho)``: equation (9.2) at every particle.

    Parameters
    ----------
    my_interpolate : callable
        The student's sum :math:`\\sum_j (m_j / \\rho_j) A_j W(x_i - x_j, h)`.

    Raises
    ------
    CheckFailed
        Naming the first particle where it differs by more than 1e-9 relative, and the slip if
        the whole result is a common one (the volume m_j / rho_j left out or taken at i, A_i in
        place of A_j, the j = i term missing, periodic images added, x assumed sorted).
    """
    _refuse_shortcuts(
        my_interpolate,
        _DENSITY_SUMS,
        "write the sum over j of (m_j / rho_j) A_j W_ij yourself",
        ("sph.M4", "sph.cubic_spline"),
    )
    cases = _field_cases(31)
    for case in cases:
        x, h, A, m, rho = case
        call = f"{my_interpolate.__name__}(<array of {x.size}>, {h:.6g}, A, m, rho)"
        result = _call(my_interpolate, x.copy(), h, A.copy(), m.copy(), rho.copy())
        got = _field_result(call, my_interpolate, result, x.size)
        expected = interpolate(x, h, A, m, rho)
        slips = {
            "the volume m_j / rho_j is missing (you summed m_j A_j W_ij)": density(x, h, m * A),
            "the volume m_j / rho_j is missing (you summed A_j W_ij)": density(x, h, A),
            "the volume is taken at i (m_i / rho_i) instead of at j": (m / rho) * density(x, h, A),
            "A_i stands in the sum where A_j belongs": A * density(x, h, m / rho),
            "the j = i term is missing (a particle is its own neighbour)": expected
            - m / rho * A * float(M4(0.0, h)),
            "sum over the given particles only: open walls, no periodic images or ghosts": (
                interpolate(x, h, A, m, rho, boundary="periodic")
            ),
        }
        _field_mismatch(my_interpolate, call, got, expected, case, slips, "your result", 1e-12)
    _passed(f"your interpolant matches equation (9.2) on {len(cases)} particle sets.")


def check_difference_gradient(my_gradient: Callable[..., Any]) -> None:
    """Check ``my_gradient(x, h, A, m, rho)``: the difference form (9.4) at every particle.

    Parameters
    ----------
    my_gradient : callable
        The student's :math:`\\sum_j (m_j / \\rho_j) (A_j - A_i) \\partial W_{ij} / \\partial x_i`.

    Raises
    ------
    CheckFailed
        Naming the first particle where it differs by more than 1e-9 relative, and the slip if
        the whole result is a common one (the sign of r_ij flipped or missing, A_i not
        subtracted, the volume at i, sigma or a power of 1/h wrong, W for w', q without its
        absolute value, another form, periodic images, np.gradient, x assumed sorted).
    """
    _refuse_shortcuts(
        my_gradient,
        _DENSITY_SUMS,
        "write the sum over j of (m_j / rho_j) (A_j - A_i) dW_ij/dx_i yourself",
        ("sph.M4 (its shape_derivative)", "sph.cubic_spline"),
    )
    cases = _field_cases(37)
    for case in cases:
        x, h, A, m, rho = case
        call = f"{my_gradient.__name__}(<array of {x.size}>, {h:.6g}, A, m, rho)"
        result = _call(my_gradient, x.copy(), h, A.copy(), m.copy(), rho.copy())
        got = _field_result(call, my_gradient, result, x.size)
        expected = gradient(x, h, A, m, rho, form="difference")
        r = x[:, None] - x[None, :]
        sigma = M4.normalisation(1)
        pairs = (m / rho)[None, :] * (A[None, :] - A[:, None])

        def difference_sum(dw: np.ndarray, pairs: np.ndarray = pairs) -> np.ndarray:
            return np.sum(pairs * dw, axis=1)

        order = np.argsort(x)
        finite = np.full(x.size, np.nan)
        if x.size > 1:
            finite[order] = np.gradient(A[order], x[order])
        slips = {
            "the factor sign(x_i - x_j) is missing from dW/dx_i = (sigma / h^2) w'(q) sign": (
                difference_sum(sigma / h**2 * M4.shape_derivative(np.abs(r) / h))
            ),
            "the sign is flipped: dW/dx_i has the sign of r_ij = x_i - x_j": -expected,
            "A_i is not subtracted: that is the plain form (9.3)": gradient(
                x, h, A, m, rho, form="plain"
            ),
            "the volume is taken at i (m_i / rho_i) instead of at j": (m / rho)
            * gradient(x, h, A, 1.0, 1.0, form="difference"),
            "sigma = 2/3 is missing: dW/dx = (sigma / h^2) w'(q)": expected / sigma,
            "dW/dx is sigma / h^2 times dw/dq: a factor 1/h is missing": expected * h,
            "dW/dx is sigma / h^2 times dw/dq: the 1/h^2 is missing": expected * h**2,
            "dW/dx is sigma / h^2 times dw/dq, not / h^3 (that is 3D's power)": expected / h,
            "that uses the shape w(q); the gradient needs its derivative w'(q), "
            "sph.M4.shape_derivative": difference_sum(
                sigma / h**2 * M4.shape(np.abs(r) / h) * np.sign(r)
            ),
            "q = |x_i - x_j| / h needs the absolute value": difference_sum(
                sigma / h**2 * M4.shape_derivative(r / h) * np.sign(r)
            ),
            "that is the symmetric form (9.5); the exercise asks for the difference form (9.4)": (
                gradient(x, h, A, m, rho, form="symmetric")
            ),
            "that is the linear form (9.6), divided by D_i; the exercise asks for (9.4)": (
                gradient(x, h, A, m, rho, form="linear")
            ),
            "sum over the given particles only: open walls, no periodic images or ghosts": (
                gradient(x, h, A, m, rho, form="difference", boundary="periodic")
            ),
            "np.gradient is a finite difference of neighbouring values, not the SPH sum (9.4)": (
                finite
            ),
        }
        _field_mismatch(my_gradient, call, got, expected, case, slips, "dA/dx", 1e-9)
    _passed(f"your difference-form gradient matches equation (9.4) on {len(cases)} particle sets.")


def check_convergence_order(my_order: Callable[[Any, Any], Any]) -> None:
    """Check ``my_order(N, errors)``: the order p of errors ~ N^-p from a least-squares fit.

    Parameters
    ----------
    my_order : callable
        The student's function of the particle numbers and the errors (arrays).

    Raises
    ------
    CheckFailed
        At the first case off by more than 1e-9 relative, naming the slip if it is a common
        one (the slope returned with its sign, only the two ends used).
    """
    rng = np.random.default_rng(41)
    cases = [(np.array([50.0, 100, 200, 400]), 3e-2 * np.array([50.0, 100, 200, 400]) ** -2.0)]
    for _ in range(4):
        n = np.sort(rng.choice(np.arange(20, 5000), size=int(rng.integers(4, 8)), replace=False))
        p = float(rng.uniform(0.5, 3.0))
        errors = n**-p * np.exp(rng.normal(0.0, 0.1, n.size))
        cases.append((n.astype(float), errors))
    for n, errors in cases:
        expected = -float(np.polyfit(np.log(n), np.log(errors), 1)[0])
        call = f"{my_order.__name__}(N = {np.array2string(n, precision=0)}, errors)"
        got = _number(
            _call(my_order, n.copy(), errors.copy(), shown=call[call.index("(") + 1 : -1]),
            call,
            "one number, the order p",
        )
        if _close(got, expected):
            continue
        ends = -float(np.log(errors[-1] / errors[0]) / np.log(n[-1] / n[0]))
        hint = ""
        if _close(got, -expected):
            hint = ": that is the slope; the order is minus the slope (errors fall as N^-p)"
        elif _close(got, ends) and not math.isclose(ends, expected):
            hint = ": that uses only the first and last points; fit a line through all of them"
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(f"{call} returned {shown}; expected {wanted}{hint}")
    _passed(f"your least-squares order matches on {len(cases)} error tables.")


def _lattice_gradient_order(
    sizes: np.ndarray, eta: float, *, interior: bool = True, rho: str = "one", fit: str = "all"
) -> float:
    """The order of the difference-form gradient of sin 2 pi x on open lattices (exercise 3).

    Errors are the largest |dA/dx - 2 pi cos 2 pi x| over the particles more than 2h from both
    walls (``interior=False``: over all of them); volumes 1/N (``rho="sum"``: m / rho from the
    density sum); ``fit="ends"`` joins the first and last points instead of a least-squares line.
    """
    errors = []
    for n in sizes:
        x = uniform_positions(int(n))
        h = eta / n
        density_here = 1.0 if rho == "one" else density(x, h, 1.0 / n)
        slope = gradient(x, h, np.sin(2 * np.pi * x), 1.0 / n, density_here)
        error = np.abs(slope - 2 * np.pi * np.cos(2 * np.pi * x))
        inside = (x > 2 * h) & (x < 1 - 2 * h) if interior else np.ones(x.size, dtype=bool)
        errors.append(float(error[inside].max()))
    logs = np.log(np.asarray(sizes, dtype=float)), np.log(errors)
    if fit == "ends":
        return -float((logs[1][-1] - logs[1][0]) / (logs[0][-1] - logs[0][0]))
    return -float(np.polyfit(*logs, 1)[0])


def check_gradient_order(my_order: Callable[[Any, float], Any]) -> None:
    """Check ``my_order(sizes, eta)``: the measured order of the gradient (9.4) on a lattice.

    Parameters
    ----------
    my_order : callable
        The student's convergence study: for each N in ``sizes``, the difference-form gradient
        of sin 2 pi x on ``uniform_positions(N)``, h = eta / N, masses 1/N, rho = 1, open walls;
        the largest |error| more than 2h from both walls; then minus the slope of the
        least-squares line of log(error) against log N, as a float.

    Raises
    ------
    CheckFailed
        At the first (sizes, eta) whose order is off by more than 1e-6, naming the slip if it
        is a common one (the slope's sign, the wall particles included, volumes from a density
        sum, only the two ends fitted, an array returned).
    """
    _refuse_shortcuts(
        my_order,
        _DENSITY_SUMS,
        "compute each gradient with your own my_gradient (the difference-form sum)",
        ("sph.uniform_positions", "sph.M4 (its shape_derivative)", "sph.cubic_spline"),
    )
    cases = [
        (np.array([40, 80, 160, 320]), 1.0),
        (np.array([40, 80, 160, 320]), 1.2),
        (np.array([30, 60, 120, 240]), 2.0),
        (np.array([25, 50, 100, 200, 300]), 1.5),
    ]
    for sizes, eta in cases:
        expected = _lattice_gradient_order(sizes, eta)
        call = f"{my_order.__name__}({np.array2string(sizes, separator=', ')}, {eta:g})"
        got = _call(my_order, sizes.copy(), eta)
        value = None  # the student's answer as one real number, if it is one
        if np.ndim(got) == 0 and not isinstance(got, str | bytes | bool | np.bool_):
            try:
                value = float(got)
            except (TypeError, ValueError):
                value = None
        if value is not None and abs(value - expected) <= 1e-6:
            continue
        if value is None:
            kind = "an array" if np.ndim(got) != 0 else type(got).__name__
            raise CheckFailed(
                f"{call} returned {got!r} ({kind}); return one number, a float: float(p)"
            )
        slips = {
            "that is the slope; the order is minus it (errors fall as N^-p)": -expected,
            "the particles within 2h of a wall are included: take the largest error only where "
            "x > 2h and x < 1 - 2h": _lattice_gradient_order(sizes, eta, interior=False),
            "the volumes are 1/N here (rho = 1), not m / rho from a density sum": (
                _lattice_gradient_order(sizes, eta, rho="sum")
            ),
            "that uses only the first and last points; fit a line through all of them": (
                _lattice_gradient_order(sizes, eta, fit="ends")
            ),
        }
        hint = next(
            (
                f": {why}"
                for why, slip in slips.items()
                if abs(value - slip) <= 1e-6 and abs(slip - expected) > 1e-6
            ),
            "",
        )
        raise CheckFailed(f"{call} returned {value:.6f}; expected {expected:.6f} (to 1e-6){hint}")
    _passed(f"your convergence study matches the measured order in {len(cases)} cases.")
