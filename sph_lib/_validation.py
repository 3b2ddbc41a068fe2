"""Input checks shared by the library.

Every public function turns bad input into a :class:`ValueError` whose message names the
argument and the value given, before any arithmetic can produce a NaN, an inf or a
traceback from deep inside numpy.

The accepted ranges (README, "Bad input and faults") are chosen so that every quantity the
library forms stays a finite, normal float with most of its digits:

* a length or parameter (h, eta, a tolerance) lies in [``SCALE_MIN``, ``SCALE_MAX``] =
  [1e-100, 1e100], so the kernel's :math:`\\sigma_d / h^d` (d <= 3) lies in about
  [1e-300, 1e300];
* a position satisfies :math:`|x| \\le` ``POSITION_MAX`` = 1e100, and with a smoothing length
  :math:`\\max |x| \\le` ``RESOLUTION`` :math:`h` (1e12 h): beyond that, neighbouring floats
  near :math:`|x|` are more than 2.2e-4 h apart, and the support test's round-off allowance
  (8 machine epsilons of :math:`2h + \\max|x|`) would exceed 2e-3 h;
* a mass is 0 or a normal float up to ``MASS_MAX`` = 1e100, and every positive mass over the
  largest h is at least ``MASS_PER_LENGTH_MIN`` = 1e-300, so no density underflows.

With these, :math:`|x|/h`, :math:`m/h` and every density are finite.

For the gas dynamics (:mod:`sph_lib.riemann`, :mod:`sph_lib.hydro`):

* a state (rho, u, p) has rho and p in [``STATE_MIN``, ``STATE_MAX``] = [1e-30, 1e30] and
  :math:`|u| \\le` ``VELOCITY_MAX`` = 1e30, so sound speeds, star pressures
  (:math:`\\sim \\rho\\, \\Delta u^2 \\le` 1e91) and energies stay finite;
* gamma lies in [1 + ``GAMMA_EXCESS_MIN``, ``GAMMA_MAX``] = [1 + 1e-6, 10]: closer to 1,
  2 / (gamma - 1) and u = p / ((gamma - 1) rho) lose their digits.
"""

from __future__ import annotations

import math
import numbers
import operator
import os
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "GAMMA_EXCESS_MIN",
    "GAMMA_MAX",
    "MASS_MAX",
    "MASS_PER_LENGTH_MIN",
    "POSITION_MAX",
    "RESOLUTION",
    "SCALE_MAX",
    "SCALE_MIN",
    "STATE_MAX",
    "STATE_MIN",
    "VELOCITY_MAX",
    "as_bounded_scalar",
    "as_box",
    "as_callable",
    "as_choice",
    "as_count",
    "as_gamma",
    "as_length_array",
    "as_mass_array",
    "as_masses",
    "as_path",
    "as_positions",
    "as_positive_scalar",
    "as_real_array",
    "as_smoothing_lengths",
    "as_state",
    "check_allocation",
    "check_mass_per_length",
    "check_resolved",
    "ndim",
]

SCALE_MIN = 1e-100
"""Smallest accepted smoothing length, eta or tolerance."""
SCALE_MAX = 1e100
"""Largest accepted smoothing length, eta or tolerance."""
POSITION_MAX = 1e100
"""Largest accepted :math:`|x|` of a position (particles, ``at=`` points, box walls)."""
RESOLUTION = 1e12
"""Largest accepted :math:`\\max|x| / h`: the positions must resolve the kernel."""
MASS_MAX = 1e100
"""Largest accepted mass."""
MASS_PER_LENGTH_MIN = 1e-300
"""Smallest accepted (positive mass) / (largest h): below it a density would underflow."""
STATE_MIN = 1e-30
"""Smallest accepted density or pressure of a gas state."""
STATE_MAX = 1e30
"""Largest accepted density or pressure of a gas state."""
VELOCITY_MAX = 1e30
"""Largest accepted :math:`|u|` of a gas state."""
GAMMA_MAX = 10.0
"""Largest accepted ratio of specific heats."""
GAMMA_EXCESS_MIN = 1e-6
"""Smallest accepted gamma - 1."""
_TINY = float(np.finfo(float).tiny)


def _describe(value: Any) -> str:
    """A short repr of ``value`` for an error message."""
    try:
        text = repr(value)
    except Exception:  # a repr that fails must not hide the real error
        text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    return text if len(text) <= 60 else text[:57] + "..."


def _is_text(value: Any) -> bool:
    return isinstance(value, str | bytes | bytearray | np.str_ | np.bytes_)


def ndim(value: Any) -> int:
    """``numpy.ndim(value)``, or -1 for a ragged nesting numpy cannot make an array of."""
    try:
        return int(np.ndim(value))
    except (ValueError, TypeError):
        return -1


def as_count(value: Any, name: str, minimum: int, maximum: int | None = None) -> int:
    """Return ``value`` as an ``int`` of at least ``minimum`` (and at most ``maximum``)."""
    if isinstance(value, bool | np.bool_):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    try:
        count = operator.index(value)
    except TypeError:
        raise ValueError(
            f"{name} must be an integer >= {minimum}, got {_describe(value)}"
        ) from None
    if count < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {count}")
    if maximum is not None and count > maximum:
        raise ValueError(f"{name} must be an integer <= {maximum}, got {count}")
    return count


def _as_real_number(value: Any, name: str, rule: str) -> float:
    """``float(value)`` for a real number (not a bool, string, complex or array)."""
    if np.ma.isMaskedArray(value):  # a masked constant, or a 0-d masked array
        value = as_real_array(value, name)
    if isinstance(value, np.ndarray) and value.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be {rule}, got {_describe(value)} (dtype {value.dtype})")
    if (
        isinstance(value, bool | np.bool_)
        or _is_text(value)
        or isinstance(value, complex | np.complexfloating)
        or ndim(value) != 0
        or not isinstance(value, numbers.Real | np.ndarray)
    ):
        kind = "a string" if _is_text(value) else type(value).__name__
        raise ValueError(f"{name} must be {rule}, got {_describe(value)} ({kind})")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(
            f"{name} must be {rule}, got {_describe(value)}: too large for a float"
        ) from None
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {rule}, got {_describe(value)}") from None


def as_positive_scalar(value: Any, name: str) -> float:
    """Return ``value`` as a float in [``SCALE_MIN``, ``SCALE_MAX``], or raise ``ValueError``."""
    number = _as_real_number(value, name, "a finite number > 0")
    if not math.isfinite(number) or number <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0, got {number!r}")
    if not SCALE_MIN <= number <= SCALE_MAX:
        raise ValueError(
            f"{name} must be between {SCALE_MIN:g} and {SCALE_MAX:g}, got {number!r} "
            f"(outside this range the kernel's sigma/h^d would overflow or lose its digits)"
        )
    return number


def as_bounded_scalar(
    value: Any, name: str, low: float, high: float, *, open_low: bool = False
) -> float:
    """Return ``value`` as a finite float in [low, high] ((low, high] if ``open_low``).

    The same refusals as :func:`as_positive_scalar` (strings, booleans, complex numbers,
    arrays, numbers beyond the float range), for parameters with a range of their own (a
    Courant factor, a viscosity, a position).
    """
    bracket = "(" if open_low else "["
    rule = f"a finite number in {bracket}{low:g}, {high:g}]"
    number = _as_real_number(value, name, rule)
    above_low = number > low if open_low else number >= low
    if not (math.isfinite(number) and above_low):
        sign = ">" if open_low else ">="
        raise ValueError(f"{name} must be a finite number {sign} {low:g}, got {number!r}")
    if number > high:
        raise ValueError(f"{name} must be at most {high:g}, got {number!r}")
    return number


def as_real_array(value: Any, name: str, noun: str = "real numbers") -> np.ndarray:
    """``value`` as a float array of finite real numbers, or a ``ValueError`` naming ``name``.

    Refused on purpose: strings (also numeric ones), booleans, complex numbers, masked arrays
    with masked entries, numbers beyond the float range, NaN and inf.
    """
    if np.ma.isMaskedArray(value):
        if np.ma.is_masked(value):
            raise ValueError(
                f"{name} is a masked array with {int(np.ma.count_masked(value))} masked "
                f"value(s): fill or compress it first"
            )
        value = np.ma.getdata(value)
    if _is_text(value):
        raise ValueError(f"{name} must be an array of {noun}, got {_describe(value)} (a string)")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be an array of {noun}, got {_describe(value)}") from None
    kind = raw.dtype.kind
    if kind == "O":
        flat = raw.ravel()
        for item in flat:
            if not isinstance(item, numbers.Real) or isinstance(item, bool | np.bool_):
                raise ValueError(
                    f"{name} must be an array of {noun}, got {_describe(value)} "
                    f"(holds {_describe(item)})"
                )
    elif kind not in "iuf":
        what = {
            "b": "booleans",
            "c": "complex numbers",
            "U": "strings",
            "S": "bytes",
        }.get(kind, f"dtype {raw.dtype}")
        raise ValueError(f"{name} must be an array of {noun}, got {_describe(value)} ({what})")
    try:
        array = np.asarray(raw, dtype=float)
    except OverflowError:
        raise ValueError(
            f"{name} holds a number too large for a float (beyond 1.8e308): {_describe(value)}"
        ) from None
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of {noun}, got {_describe(value)}") from None
    bad = ~np.isfinite(array)
    if bad.any():
        first = int(np.flatnonzero(bad.ravel())[0])
        raise ValueError(
            f"{name} must be finite: {int(bad.sum())} value(s) are NaN or inf "
            f"(first at index {first}: {float(array.ravel()[first])!r})"
        )
    return array


def _as_finite_array(value: Any, name: str) -> np.ndarray:
    return as_real_array(value, name)


def as_positions(value: Any, name: str = "x", minimum: int = 2) -> np.ndarray:
    """Return ``value`` as a 1D float array of at least ``minimum`` finite positions.

    Every position lies in [-``POSITION_MAX``, ``POSITION_MAX``].
    """
    array = as_real_array(value, name)
    if array.ndim == 0:
        array = array.reshape(1)
    if array.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got an array of shape {array.shape}")
    if array.size < minimum:
        raise ValueError(
            f"{name} must hold at least {minimum} position(s), got {array.size}: {_describe(value)}"
        )
    far = np.abs(array) > POSITION_MAX
    if far.any():
        first = int(np.flatnonzero(far)[0])
        raise ValueError(
            f"{name} must lie within +-{POSITION_MAX:g}: {int(far.sum())} position(s) do not "
            f"(first at index {first}: {float(array[first])!r})"
        )
    return array


def as_masses(value: Any, count: int, name: str = "m") -> float | np.ndarray:
    """Return ``value`` as a scalar mass or one mass per particle: 0 or in [tiny, ``MASS_MAX``]."""
    array = as_real_array(value, name)
    if array.ndim == 0:
        mass = float(array)
        if mass < 0.0:
            raise ValueError(f"{name} must be >= 0, got {mass!r}")
        _check_mass_range(np.array([mass]), name)
        return mass
    checked = _per_particle(
        array, count, name, "mass", array < 0.0, ">= 0", "mass(es) are negative"
    )
    _check_mass_range(checked, name)
    return checked


def _check_mass_range(masses: np.ndarray, name: str) -> None:
    bad = (masses > MASS_MAX) | ((masses > 0.0) & (masses < _TINY))
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"{name} must be 0 or a normal float up to {MASS_MAX:g}: {int(bad.sum())} mass(es) "
            f"are not (first at index {first}: {float(masses[first])!r}); a subnormal mass "
            f"has too few digits and a larger one would overflow the density"
        )


def as_smoothing_lengths(value: Any, count: int, name: str = "h") -> float | np.ndarray:
    """One smoothing length, or one per particle; every one in [``SCALE_MIN``, ``SCALE_MAX``]."""
    if np.ma.isMaskedArray(value):
        value = as_real_array(value, name)  # refuses masked entries
    if ndim(value) == 0:
        return as_positive_scalar(value, name)
    array = as_real_array(value, name)
    checked = _per_particle(array, count, name, "value", array <= 0.0, "> 0", "value(s) are not")
    bad = (checked < SCALE_MIN) | (checked > SCALE_MAX)
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"{name} must be between {SCALE_MIN:g} and {SCALE_MAX:g}: {int(bad.sum())} value(s) "
            f"are not (first at index {first}: {float(checked[first])!r})"
        )
    return checked


def as_length_array(value: Any, name: str) -> np.ndarray:
    """An array (any shape) of lengths, each in [``SCALE_MIN``, ``SCALE_MAX``]."""
    array = as_real_array(value, name)
    bad = ~((array >= SCALE_MIN) & (array <= SCALE_MAX))
    if bad.any():
        first = int(np.flatnonzero(bad.ravel())[0])
        raise ValueError(
            f"{name} must be > 0 and between {SCALE_MIN:g} and {SCALE_MAX:g}: {int(bad.sum())} "
            f"value(s) are not (first at index {first}: {float(array.ravel()[first])!r})"
        )
    return array


def as_mass_array(value: Any, name: str = "m") -> np.ndarray:
    """An array (any shape) of masses, each 0 or a normal float up to ``MASS_MAX``."""
    array = as_real_array(value, name)
    if np.any(array < 0.0):
        raise ValueError(f"{name} must be >= 0, got {float(array.min())!r}")
    _check_mass_range(array.ravel(), name)
    return array


def _per_particle(
    array: np.ndarray, count: int, name: str, noun: str, bad: np.ndarray, rule: str, told: str
) -> np.ndarray:
    """``array`` if it holds one entry per particle and none is ``bad``; else a ValueError."""
    if array.shape != (count,):
        raise ValueError(
            f"{name} must be a scalar or hold one {noun} per particle ({count}), "
            f"got an array of shape {array.shape}"
        )
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"{name} must be {rule}: {int(bad.sum())} {told} "
            f"(first at index {first}: {float(array[first])!r})"
        )
    return array


def as_box(value: Any, name: str = "box") -> tuple[float, float]:
    """Return ``value`` as a box (a, b) of two finite positions with a < b."""
    rule = "two numbers (a, b) with a < b"
    if _is_text(value) or ndim(value) != 1 or np.shape(value) != (2,):
        raise ValueError(f"{name} must be {rule}, got {_describe(value)}")
    a, b = (float(v) for v in as_real_array(value, name))
    if not a < b:
        raise ValueError(f"{name} must be two finite numbers (a, b) with a < b, got ({a!r}, {b!r})")
    if max(abs(a), abs(b)) > POSITION_MAX:
        raise ValueError(f"{name} must lie within +-{POSITION_MAX:g}, got ({a!r}, {b!r})")
    return a, b


def as_choice(value: Any, name: str, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of the strings ``choices``, else a ``ValueError``."""
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(choices)}, got {_describe(value)}")
    return value


def as_callable(value: Any, name: str, what: str = "a callable") -> Any:
    """Return ``value`` if it can be called (a function of x, a profile), else a ``ValueError``."""
    if not callable(value):
        raise ValueError(f"{name} must be {what}, got {_describe(value)}")
    return value


def as_state(value: Any, name: str) -> tuple[float, float, float]:
    """Return a gas state (rho, u, p) as three floats, or a ``ValueError`` naming ``name``.

    rho and p must lie in [``STATE_MIN``, ``STATE_MAX``], :math:`|u|` up to ``VELOCITY_MAX``;
    the refusals of :func:`as_real_array` (strings, booleans, complex, masked entries) apply.
    """
    rule = "three numbers (rho, u, p)"
    if _is_text(value) or ndim(value) != 1 or np.shape(value) != (3,):
        raise ValueError(f"{name} must be {rule}, got {_describe(value)}")
    if np.ma.isMaskedArray(value):
        value = as_real_array(value, name, rule)  # refuses masked entries, by name
    items = [_as_real_number(v, name, rule) for v in np.asarray(value, dtype=object)]
    rho, u, p = items
    for symbol, noun, number in (("rho", "density", rho), ("p", "pressure", p)):
        if not (math.isfinite(number) and number > 0):
            raise ValueError(
                f"{name} {noun} must be a finite number > 0, got {symbol} = {number!r}"
            )
        if not STATE_MIN <= number <= STATE_MAX:
            raise ValueError(
                f"{name} {noun} must be between {STATE_MIN:g} and {STATE_MAX:g}, got "
                f"{symbol} = {number!r} (beyond, sound speeds and star pressures overflow)"
            )
    if not math.isfinite(u):
        raise ValueError(f"{name} velocity must be finite, got u = {u!r}")
    if abs(u) > VELOCITY_MAX:
        raise ValueError(f"{name} velocity must be within +-{VELOCITY_MAX:g}, got u = {u!r}")
    return rho, u, p


def as_gamma(value: Any, name: str = "gamma") -> float:
    """Return a ratio of specific heats in [1 + ``GAMMA_EXCESS_MIN``, ``GAMMA_MAX``]."""
    gamma = as_positive_scalar(value, name)
    if gamma <= 1.0:
        raise ValueError(f"{name} must be > 1 for an ideal gas, got {gamma!r}")
    if gamma - 1.0 < GAMMA_EXCESS_MIN or gamma > GAMMA_MAX:
        raise ValueError(
            f"{name} must be between 1 + {GAMMA_EXCESS_MIN:g} and {GAMMA_MAX:g}, got {gamma!r} "
            f"(closer to 1, 2 / (gamma - 1) and p / ((gamma - 1) rho) lose their digits)"
        )
    return gamma


def check_resolved(
    scale: float, h: float, name: str = "h", told: str = "", where: str = "x"
) -> None:
    """Refuse an ``h`` the positions cannot resolve: ``scale`` (max|x|) > ``RESOLUTION`` h.

    Parameters
    ----------
    scale : float
        The largest :math:`|x|` of the positions involved.
    h : float
        The smallest smoothing length.
    name : str, default "h"
        The argument to blame.
    told : str, default ""
        How ``h`` came about, for the message (``"eta = 1.2 gives h = ..."``).
    where : str, default "x"
        The arguments that hold the positions (``"x and at"``), named too.
    """
    if scale > RESOLUTION * h:
        given = told or f"{name} = {h!r}"
        raise ValueError(
            f"{name} is too small for the positions in {where}: {given}, but they reach "
            f"|x| = {scale:.6g}, more than {RESOLUTION:g} h, where floats cannot resolve the "
            f"kernel; shift the positions towards 0 (the density is translation invariant) "
            f"or use a larger {name}"
        )


def check_mass_per_length(
    masses: float | np.ndarray, h: float | np.ndarray, name: str = "m"
) -> None:
    """Refuse masses so small against h that the densities would underflow."""
    positive = np.asarray(masses, dtype=float)
    positive = positive[positive > 0.0]
    if positive.size == 0:
        return
    smallest = float(positive.min())
    largest_h = float(np.max(h))
    if smallest / largest_h < MASS_PER_LENGTH_MIN:
        raise ValueError(
            f"{name} is too small for h: m / h = {smallest!r} / {largest_h!r} is below "
            f"{MASS_PER_LENGTH_MIN:g}, so the density would underflow and lose all its digits"
        )


def _available_memory() -> int | None:
    """Bytes of memory available now (Linux MemAvailable), or None when unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def _size(nbytes: float) -> str:
    try:
        nbytes = float(nbytes)
    except OverflowError:
        return "1e308+ bytes"
    for unit in ("bytes", "KB", "MB", "GB", "TB", "PB", "EB"):
        if nbytes < 1000 or unit == "EB":
            return f"{nbytes:.3g} {unit}"
        nbytes /= 1000
    return f"{nbytes:.3g} EB"  # pragma: no cover


def check_allocation(nbytes: float, name: str, value: Any) -> None:
    """Refuse a request for more memory than is available, before allocating it.

    Parameters
    ----------
    nbytes : int or float
        Estimated bytes the request needs (an int may exceed the float range).
    name : str
        The argument that sets the size (``"n"``).
    value : object
        Its value, for the message.
    """
    available = _available_memory()
    if available is not None and nbytes > available:
        raise ValueError(
            f"{name} = {_describe(value)} needs about {_size(nbytes)} of memory, more than the "
            f"{_size(available)} available"
        )


def as_path(value: Any, name: str = "path") -> Path:
    """Return ``value`` (a str or path-like naming a file) as a :class:`~pathlib.Path`."""
    try:
        text = os.fspath(value)
    except TypeError:
        raise ValueError(
            f"{name} must be a file name (str or path-like), got {_describe(value)} "
            f"({type(value).__name__})"
        ) from None
    if not isinstance(text, str):
        raise ValueError(f"{name} must be a file name as text, not bytes, got {_describe(value)}")
    if "\x00" in text:
        raise ValueError(f"{name} must not contain a NUL byte, got {_describe(text)}")
    if not text:
        raise ValueError(f"{name} must be a file name, got an empty string")
    return Path(text)
