"""Input checks shared by the library.

Every public function turns bad input into a :class:`ValueError` whose message names the
argument and the value given, before any arithmetic can produce a NaN, an inf or a
traceback from deep inside numpy.
"""

from __future__ import annotations

import math
import operator
from typing import Any

import numpy as np

__all__ = [
    "as_box",
    "as_count",
    "as_masses",
    "as_positions",
    "as_positive_scalar",
    "as_smoothing_lengths",
]


def _describe(value: Any) -> str:
    """A short repr of ``value`` for an error message."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def as_count(value: Any, name: str, minimum: int) -> int:
    """Return ``value`` as an ``int`` of at least ``minimum``, or raise ``ValueError``."""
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
    return count


def as_positive_scalar(value: Any, name: str) -> float:
    """Return ``value`` as a finite ``float`` > 0, or raise ``ValueError``."""
    if isinstance(value, bool | np.bool_):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number > 0, got {_describe(value)}") from None
    if not math.isfinite(number) or number <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0, got {number!r}")
    return number


def _as_finite_array(value: Any, name: str) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be an array of real numbers, got {_describe(value)}"
        ) from None
    bad = ~np.isfinite(array)
    if bad.any():
        first = int(np.flatnonzero(bad.ravel())[0])
        raise ValueError(
            f"{name} must be finite: {int(bad.sum())} value(s) are NaN or inf "
            f"(first at index {first}: {float(array.ravel()[first])!r})"
        )
    return array


def as_positions(value: Any, name: str = "x", minimum: int = 2) -> np.ndarray:
    """Return ``value`` as a 1D float array of at least ``minimum`` finite positions."""
    array = _as_finite_array(value, name)
    if array.ndim == 0:
        array = array.reshape(1)
    if array.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got an array of shape {array.shape}")
    if array.size < minimum:
        raise ValueError(
            f"{name} must hold at least {minimum} position(s), got {array.size}: {_describe(value)}"
        )
    return array


def as_masses(value: Any, count: int, name: str = "m") -> float | np.ndarray:
    """Return ``value`` as a scalar mass or one mass per particle, all finite and >= 0."""
    array = _as_finite_array(value, name)
    if array.ndim == 0:
        mass = float(array)
        if mass < 0.0:
            raise ValueError(f"{name} must be >= 0, got {mass!r}")
        return mass
    return _per_particle(array, count, name, "mass", array < 0.0, ">= 0", "mass(es) are negative")


def as_smoothing_lengths(value: Any, count: int, name: str = "h") -> float | np.ndarray:
    """One smoothing length, or one per particle; every one finite and > 0."""
    if np.ndim(value) == 0:
        return as_positive_scalar(value, name)
    array = _as_finite_array(value, name)
    return _per_particle(array, count, name, "value", array <= 0.0, "> 0", "value(s) are not")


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
    """Return ``value`` as a box (a, b) of two finite numbers with a < b."""
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be two numbers (a, b) with a < b, got {_describe(value)}"
        ) from None
    if not (math.isfinite(a) and math.isfinite(b) and a < b):
        raise ValueError(f"{name} must be two finite numbers (a, b) with a < b, got ({a!r}, {b!r})")
    return a, b
