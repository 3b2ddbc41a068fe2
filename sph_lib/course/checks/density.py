"""The checks of lesson 04 (the density sum)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ...density import density
from ...kernels import M4
from ...particles import (
    smoothing_length,
    uniform_positions,
)
from .engine import (
    _DENSITY_SUMS,
    CheckFailed,
    _as_float_array,
    _call,
    _compare,
    _distinct,
    _order_slip,
    _passed,
    _random_positions,
    _refuse_shortcuts,
    _worst,
)

__all__ = ["check_density", "check_density_field"]


_TWO_H = (
    "that is the sum with W(r, 2h): pass h itself to the kernel, which reaches 2h by its own "
    "q = |r|/h <= 2"
)
_ONLY_H = (
    "that is the sum over the particles within h only: the kernel reaches 2h, so sum over "
    "|x_i - x_j| <= 2h (find_neighbours(x, x0, h) searches 2h)"
)


def _within(x: np.ndarray, h: float, m: Any, at: np.ndarray) -> np.ndarray:
    """The density sum at ``at`` cut at |r| <= h: the slip of taking h for the kernel's reach."""
    r = at[:, None] - x[None, :]
    weights = np.where(np.abs(r) <= h, M4(r, h), 0.0)
    return weights @ np.broadcast_to(np.asarray(m, dtype=float), x.shape)


def check_density(my_density: Callable[[Any, float, Any], Any]) -> None:
    """Check ``my_density(x, h, m=m)``: equation (1) at every particle, in the order of x.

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
        2D or 3D prefactor, 2h passed to the kernel as h, the sum cut at h instead of 2h).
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
        expected = density(x, h, m=m)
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
                _TWO_H: density(x, 2 * h, m=m),
                _ONLY_H: _within(x, h, m, x),
                "h is computed again inside the function (eta = 1.2): use the h the call "
                "passes in": density(x, smoothing_length(x, 1.2), m=m),
                "that is rho / n, divided by the number of particles: return rho itself": expected
                / x.size,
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
    for trial in range(6):
        x = _random_positions(rng, int(rng.integers(2, 60)))
        h = smoothing_length(x, float(rng.uniform(0.8, 3)))
        at = np.sort(rng.uniform(-0.1, 1.1, 40))
        at[rng.choice(40, size=min(4, x.size), replace=False)] = x[: min(4, x.size)]
        at = np.sort(at) if trial % 2 == 0 else rng.permutation(at)  # half of them unsorted
        call = f"{my_density_field.__name__}(<{x.size} positions>, {h:.6g}, <{at.size} points>)"
        result = _call(
            my_density_field, x.copy(), h, at.copy(), shown=call[call.index("(") + 1 : -1]
        )
        got = _as_float_array(my_density_field, result, call, shape=at.shape)
        expected = density(x, h, at=at)
        for why, value in ((_TWO_H, density(x, 2 * h, at=at)), (_ONLY_H, _within(x, h, 1, at))):
            if np.allclose(got, value, rtol=1e-9, atol=1e-12) and not np.allclose(
                value, expected, rtol=1e-9, atol=1e-12
            ):
                raise CheckFailed(f"{call} is off at {at.size} points: {why}")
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
        order = np.argsort(at, kind="stable")
        if not np.allclose(got, expected, rtol=1e-9, atol=1e-12) and np.allclose(
            got, expected[order], rtol=1e-9, atol=1e-12
        ):
            raise CheckFailed(
                f"{call} gives the right values in the order of sorted points, but at is not "
                "sorted here: return one value per point of at, in the order given"
            )
        _compare(call, got, expected, at, "x")
    _passed("your density field matches equation (1) at 240 points, inside and outside (0, 1).")
