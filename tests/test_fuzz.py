"""Fuzz test of every public function: bad and extreme values in every argument.

The promise of the README, checked for each callable in ``sph_lib.__all__``: given a value
drawn from the catalogue below (numbers at the ends of the float range, values that are
not plain floats, arrays holding such numbers) in one argument and valid values in all the
others, a function either

* returns, and every number in what it returns (arrays, dataclass fields, tuples) is finite, or
* raises ``ValueError`` whose message names the argument that was given the bad value,

and nothing else: no ``TypeError``, ``OverflowError``, ``ZeroDivisionError``, no numpy warning
or other warning (they are turned into errors here), no NaN or inf in a result.

Functions are found in ``sph_lib.__all__``, so a function added later is fuzzed too. Its valid
arguments come from ``VALID`` (by parameter name) or, where a name is not enough, from its row
in ``CALLS``; a function whose required parameters have neither fails
``test_every_public_callable_has_a_recipe`` with the name to add.

Two tests per function: one over the fixed ``CATALOGUE`` (every value, every argument), one
drawing with hypothesis. The number of hypothesis examples follows the loaded profile: a
quarter of its ``max_examples`` per function (``course``: 15, so the whole file takes a few
seconds; ``pytest --hypothesis-profile=thorough tests/test_fuzz.py``: 250 per function, and
1000 for each of the two file tests).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import inspect
import math
import re
import warnings
from collections.abc import Callable
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any

import matplotlib as mpl
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import sph_lib as sph

X = sph.uniform_positions(10)
H = 0.1
RHO = sph.density(X, H)
SWEEP = sph.sweep_eta(X, [1.0, 2.0])
SOD = ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1))


# A short shock-tube run: 80 + 10 particles (the fewest M4 at eta = 1.2 allows for Sod) for a
# few steps; max_steps keeps a fuzzed value that asks for a long run to a refusal up front.
SHOCK_TUBE = {"n_left": 80, "t_end": 0.005, "max_steps": 20}


@functools.cache
def _small_run() -> sph.ShockTubeRun:
    """The run of SHOCK_TUBE for the functions that read one."""
    return sph.run_shock_tube(*SOD, **SHOCK_TUBE)


# Valid values by parameter name: a function whose parameters are all named here needs no row.
VALID: dict[str, Callable[[Path], Any]] = {
    "x": lambda _: X.copy(),
    "x0": lambda _: 0.5,
    "h": lambda _: H,
    "m": lambda _: 1.0,
    "eta": lambda _: 1.2,
    "etas": lambda _: [1.0, 2.0],
    "n": lambda _: 10,
    "seed": lambda _: 1,
    "amplitude": lambda _: 0.2,
    "kernel": lambda _: "M4",
    "reference": lambda _: "M4",
    "at": lambda _: np.array([0.25, 0.5]),
    "boundary": lambda _: "open",
    "box": lambda _: (0.0, 1.0),
    "rho": lambda _: RHO.copy(),
    "drho_dh": lambda _: -RHO / H,
    "tolerance": lambda _: 1e-4,
    "max_iterations": lambda _: 100,
    "r": lambda _: np.array([0.0, 0.05, 0.15]),
    "dim": lambda _: 1,
    "sweep": lambda _: SWEEP,
}

# Rows for the functions a parameter name does not describe: valid arguments that differ from
# VALID, parameters not fuzzed (with the reason), and other names a message may use.
CALLS: dict[str, dict[str, Any]] = {
    "read_results": {"valid": {"path": lambda tmp: sph.write_results(tmp / "good.txt", SWEEP)}},
    "write_results": {"valid": {"path": lambda tmp: tmp / "written.txt"}},
    "get_kernel": {"fixed": {"name": "the label used in the message, not an input"}},
    "newton_update": {
        "valid": {"h": lambda _: np.full(10, H), "m": lambda _: np.ones(10)},
    },
    "edge_zone": {"valid": {"tolerance": lambda _: 1e-9}},
    "ghost_positions": {"valid": {"reach": lambda _: 0.2}},
    "exact_riemann": {
        "valid": {"t": lambda _: 0.2, "left": lambda _: SOD[0], "right": lambda _: SOD[1]}
    },
    "run_shock_tube": {
        "valid": {
            "left": lambda _: SOD[0],
            "right": lambda _: SOD[1],
            **{name: (lambda _, v=value: v) for name, value in SHOCK_TUBE.items()},
        }
    },
    "l1_errors": {"valid": {"run": lambda _: _small_run()}},
    "plot_shock_tube": {"valid": {"run": lambda _: _small_run()}},
    "equal_mass_positions": {"valid": {"density_profile": lambda _: lambda x: 1.0 + x}},
    "interpolate": {"valid": {"A": lambda _: 2.0 * X + 1.0}},
    "self_gravity": {"valid": {"G": lambda _: 1.0}},
    "gravitational_energy": {"valid": {"G": lambda _: 1.0}},
    **{
        name: {"valid": {"q": lambda _: X.copy(), "t": lambda _: 0.1, "G": lambda _: 1.0}}
        for name in ("zeldovich_positions", "zeldovich_density")
    },
    # a few steps each: 8 particles per wavelength, 1.5 e-folds or one period
    "run_jeans": {
        "valid": {
            "k_over_kJ": lambda _: 0.5,
            "n_per_wavelength": lambda _: 8,
            "amplitude": lambda _: 1e-4,
            "G": lambda _: 1.0,
            "e_folds": lambda _: 1.5,  # the fit window still holds 20 steps
            "periods": lambda _: 1.0,
        }
    },
    "run_cold_collapse": {
        "valid": {
            "n": lambda _: 16,
            "amplitude": lambda _: 0.01,
            "t_end": lambda _: 0.01,
            "dt": lambda _: 0.005,
            "G": lambda _: 1.0,
        }
    },
    "ParticleIndex": {},  # a class whose constructor checks x, boundary and box: fuzzed
    "gradient": {"valid": {"A": lambda _: 2.0 * X + 1.0}},
}
# Iterative solvers: a setting that leaves them short of convergence (max_iterations = 1, a
# tolerance of 1e-100) is a RuntimeError that names it, not a ValueError (the input is valid).
CONVERGING = {"adaptive_smoothing_lengths"}
# Aliases: a message may name the argument by another name (one eta of etas).
ALIASES = {"etas": ("etas", "eta")}
# Public classes: result containers, built by the library and checked where they are used
# (write_results and plot_density_sweep check a DensitySweep); not fuzzed as callables.
CONTAINERS = {
    "AdaptiveSmoothing",
    "DensitySweep",
    "EdgeZone",
    "Kernel",
    "RiemannSolution",
    "ShockTubeRun",
    "CollapseRun",
    "JeansRun",
    "L1Errors",
    "StarState",
    "SweepRow",
}

EXTREMES = [
    math.nan,
    math.inf,
    -math.inf,
    5e-324,
    1e-310,
    1e-300,
    1e-101,
    1e101,
    1e300,
    1.7976931348623157e308,
    -1.7976931348623157e308,
    0.0,
    -0.0,
    -1.0,
]
# the catalogue: the ends of the float range, and values that are not plain floats
CATALOGUE: list[Any] = [
    *EXTREMES,
    10**400,
    -(10**400),
    2**63 - 1,
    2**62,
    2**40,
    True,
    "1.2",
    "a",
    "",
    b"1",
    1 + 2j,
    np.complex128(0.5),
    None,
    object(),
    [],
    [[0.1, 0.2]],
    [[0.1], [0.2, 0.3]],
    [0.1, "a"],
    [0.5, None],
    np.array([0.1, 0.2, 0.3]),
    np.array(["open", "mirror"]),
    np.ma.masked_array([0.1, 0.2], mask=[True, False]),
    np.ma.masked_array([0.1, 0.2]),
    np.ma.masked,
    {"a": 1},
    np.float32(0.5),
    np.int8(3),
    Fraction(1, 3),
    Decimal("0.5"),
    np.zeros((2, 2)),
    np.array([0.1, math.nan]),
    np.array([0.1, 1e308]),
    np.array([0.1, 5e-324]),
    np.array([-1e300, 0.0, 1e300]),
    X + 1j,
    "M7",
    "wall",
]


def _callables() -> dict[str, Callable[..., Any]]:
    """Every public callable of sph_lib, and the methods of its kernels that take input."""
    found = {}
    for name in sph.__all__:
        obj = getattr(sph, name)
        if name in CONTAINERS or not callable(obj):
            continue
        found[name] = obj
        if isinstance(obj, sph.Kernel) and name == "M4":  # the methods are shared by all kernels
            found["M4.normalisation"] = obj.normalisation
    return found


CALLABLES = _callables()
PER_FUNCTION = max(5, settings.default.max_examples // 4)
"""Hypothesis examples per function: a quarter of the loaded profile's (course: 15)."""


@functools.cache
def _parameters(name: str) -> list[inspect.Parameter]:
    return list(inspect.signature(CALLABLES[name]).parameters.values())


def _valid_arguments(name: str, tmp: Path) -> dict[str, Any]:
    row = CALLS.get(name, {})
    arguments = {}
    for parameter in _parameters(name):
        if parameter.kind in (parameter.VAR_POSITIONAL, parameter.VAR_KEYWORD):
            continue
        make = row.get("valid", {}).get(parameter.name) or VALID.get(parameter.name)
        if make is not None:
            arguments[parameter.name] = make(tmp)
        elif parameter.default is parameter.empty:
            raise LookupError(parameter.name)
    return arguments


def _fuzzed(name: str) -> list[str]:
    fixed = CALLS.get(name, {}).get("fixed", {})
    return [
        p.name
        for p in _parameters(name)
        if p.name not in fixed and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
    ]


def _non_finite(value: Any, where: str = "result") -> str | None:
    """Where ``value`` holds a NaN or an inf, or None."""
    if isinstance(value, bool | int | str | bytes | Path | type(None)):
        return None
    if isinstance(value, float | np.floating):
        return None if math.isfinite(value) else f"{where} = {value!r}"
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc" and not np.isfinite(value).all():
            return f"{where} holds NaN or inf"
        return None
    if dataclasses.is_dataclass(value) and not isinstance(value, sph.Kernel):
        for field in dataclasses.fields(value):
            found = _non_finite(getattr(value, field.name), f"{where}.{field.name}")
            if found:
                return found
        return None
    if isinstance(value, tuple | list):
        for k, item in enumerate(value):
            found = _non_finite(item, f"{where}[{k}]")
            if found:
                return found
    return None


def _names(message: str, parameter: str) -> bool:
    return any(
        re.search(rf"(?<![\w.]){re.escape(alias)}(?!\w)", message)
        for alias in ALIASES.get(parameter, (parameter,))
    )


def _short(value: Any) -> str:
    text = " ".join(repr(value).split())
    return text if len(text) <= 50 else text[:47] + "..."


def _keep_style(name: str) -> contextlib.AbstractContextManager:
    """matplotlib's settings restored after a plotting function (they are global)."""
    plotting = getattr(CALLABLES[name], "__module__", "") == "sph_lib.plotting"
    return mpl.rc_context() if plotting else contextlib.nullcontext()


def judge_call(name: str, tmp: Path) -> str | None:
    """Call ``name`` with its valid arguments only; return what broke the promise, or None."""
    return judge(name, None, None, tmp)


def judge(name: str, parameter: str | None, value: Any, tmp: Path) -> str | None:
    """Call ``name`` with ``value`` for ``parameter``; return what broke the promise, or None."""
    arguments = _valid_arguments(name, tmp)
    if parameter is not None:
        arguments[parameter] = value
    call = f"{name}({parameter}={_short(value)})"
    try:
        raising = np.errstate(over="raise", divide="raise", invalid="raise")  # underflow is fine
        with warnings.catch_warnings(), _keep_style(name), raising:
            warnings.simplefilter("error")  # a warning on the way is a promise half kept
            result = CALLABLES[name](**arguments)
    except ValueError as error:
        if parameter is None or not _names(str(error), parameter):
            return f"{call}: ValueError does not name {parameter!r}: {error}"
        return None
    except RuntimeError as error:  # a solver that did not converge: it names the setting
        if name not in CONVERGING or parameter is None or not _names(str(error), parameter):
            return f"{call}: RuntimeError: {error}"
        return None
    except Exception as error:  # the promise: a ValueError naming the argument, nothing else
        return f"{call}: {type(error).__name__}: {error}"
    finally:
        import matplotlib.pyplot as plt

        plt.close("all")
    found = _non_finite(result)
    return f"{call}: returned {found}" if found else None


def test_every_public_callable_has_a_recipe(tmp_path):
    missing = []
    for name in CALLABLES:
        try:
            _valid_arguments(name, tmp_path)
        except LookupError as error:
            missing.append(f"{name} (parameter {error.args[0]!r})")
    assert not missing, (
        "add a row to CALLS (or the parameter to VALID) in tests/test_fuzz.py for: "
        + ", ".join(missing)
    )
    for name in sph.__all__:  # a new public class is a container or gets a row
        if isinstance(getattr(sph, name), type):
            assert name in CONTAINERS or name in CALLS, f"{name}: add it to CONTAINERS or fuzz it"


def test_valid_calls_are_valid(tmp_path):
    """Each recipe's valid call succeeds, so a refusal in the fuzz is the bad value's doing."""
    for name in CALLABLES:
        with mpl.rc_context():
            result = CALLABLES[name](**_valid_arguments(name, tmp_path))
        assert _non_finite(result) is None, name


@pytest.mark.parametrize("name", sorted(CALLABLES))
def test_catalogue(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a string drawn as a path is written here, nowhere else
    broken = [
        problem
        for parameter in _fuzzed(name)
        for value in CATALOGUE
        if (problem := judge(name, parameter, value, tmp_path))
    ]
    assert not broken, f"{len(broken)} broken promise(s):\n" + "\n".join(broken[:30])


def _bad_values() -> st.SearchStrategy[Any]:
    floats = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True)
    return st.one_of(
        st.sampled_from(CATALOGUE),
        floats,
        st.integers(-(2**70), 2**70).filter(lambda n: not 10**6 < abs(n) < 2**40),
        st.complex_numbers(max_magnitude=1e10),
        hnp.arrays(np.float64, st.integers(0, 6), elements=floats),
        st.lists(floats, max_size=6),
        st.text(max_size=6),
        st.lists(st.integers(-(2**70), 2**70), min_size=1, max_size=4),
    )


@pytest.mark.parametrize("name", sorted(CALLABLES))
@settings(
    max_examples=PER_FUNCTION,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(data=st.data())
def test_property_fuzz(name, tmp_path, monkeypatch, data):
    monkeypatch.chdir(tmp_path)
    if not _fuzzed(name):  # nothing to draw: the one call there is must keep the promise
        assert judge_call(name, tmp_path) is None
        return
    parameter = data.draw(st.sampled_from(_fuzzed(name)), label="parameter")
    value = data.draw(_bad_values(), label="value")
    problem = judge(name, parameter, value, tmp_path)
    assert problem is None, problem


# files: whatever the bytes, read_results returns a whole sweep or names the file
@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_property_read_results_of_damaged_files(tmp_path, data):
    path = sph.write_results(tmp_path / "damaged.txt", sph.sweep_eta(X[:4], [1.0, 2.0]))
    good = bytearray(path.read_bytes())
    change = data.draw(st.sampled_from(["truncate", "replace", "insert", "drop line"]))
    at = data.draw(st.integers(0, len(good) - 1))
    if change == "truncate":
        damaged = good[:at]
    elif change == "replace":
        damaged = good[:at] + bytes([data.draw(st.integers(0, 255))]) + good[at + 1 :]
    elif change == "insert":
        damaged = good[:at] + data.draw(st.binary(min_size=1, max_size=8)) + good[at:]
    else:
        lines = bytes(good).splitlines(keepends=True)
        del lines[at % len(lines)]
        damaged = b"".join(lines)
    path.write_bytes(bytes(damaged))
    try:
        back = sph.read_results(path)
    except ValueError as error:
        assert str(path) in str(error), str(error)
        return
    assert back.rho.shape == (back.n, len(back.etas)) and len(back.smoothing_lengths) == len(
        back.etas
    )
    assert _non_finite(back) is None


# check what you write: a damaged sweep is refused by write_results or read back whole
@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_property_write_results_writes_only_what_it_can_read(tmp_path, data):
    field = data.draw(st.sampled_from(["x", "etas", "smoothing_lengths", "rho", "mass"]))
    value = data.draw(_bad_values())
    sweep = dataclasses.replace(SWEEP, **{field: value})
    path = tmp_path / "w.txt"
    path.unlink(missing_ok=True)  # the folder is shared by all the examples
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            sph.write_results(path, sweep)
    except ValueError as error:
        assert re.search(r"\bsweep\b", str(error)), str(error)
        assert not path.exists()
        return
    back = sph.read_results(path)
    np.testing.assert_array_equal(back.rho, np.asarray(sweep.rho, dtype=float))
