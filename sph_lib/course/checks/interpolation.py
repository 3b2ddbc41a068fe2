"""The checks of lesson 10 (SPH interpolation and its errors): the interpolant and Shepard's
correction.

The per-particle helpers (:func:`_field_cases`, :func:`_field_mismatch`, :func:`_field_result`)
serve the gradient checks of lesson 11 too (:mod:`.gradients`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ...density import density
from ...interpolation import interpolate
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
    _distinct,
    _passed,
    _random_positions,
    _refuse_shortcuts,
)

__all__ = [
    "check_interpolant",
    "check_shepard_interpolant",
]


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
    """Check ``my_interpolate(x, h, A, m=m, rho=rho)``: equation (10.2) at every particle.

    Parameters
    ----------
    my_interpolate : callable
        The student's sum :math:`\\sum_j (m_j / \\rho_j) A_j W(x_i - x_j, h)`.

    Raises
    ------
    CheckFailed
        Naming the first particle where it differs by more than 1e-9 relative, and the slip if
        the whole result is a common one (the volume m_j / rho_j left out or taken at i, the
        sum divided by rho_i, A_i in place of A_j, the j = i term missing, periodic images
        added, x assumed sorted).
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
        expected = interpolate(x, h, A, m=m, rho=rho)
        slips = {
            "the volume m_j / rho_j is missing (you summed m_j A_j W_ij)": density(x, h, m=m * A),
            "the volume m_j / rho_j is missing (you summed A_j W_ij)": density(x, h, m=A),
            "the volume is taken at i (m_i / rho_i) instead of at j": (m / rho)
            * density(x, h, m=A),
            "you divided by rho_i: the volume is m_j / rho_j, the neighbour's density": density(
                x, h, m=m * A
            )
            / rho,
            "A_i stands in the sum where A_j belongs": A * density(x, h, m=m / rho),
            "the j = i term is missing (a particle is its own neighbour)": expected
            - m / rho * A * float(M4(0.0, h)),
            "sum over the given particles only: open walls, no periodic images or ghosts": (
                interpolate(x, h, A, m=m, rho=rho, boundary="periodic")
            ),
        }
        _field_mismatch(my_interpolate, call, got, expected, case, slips, "your result", 1e-12)
    _passed(f"your interpolant matches equation (10.2) on {len(cases)} particle sets.")


def check_shepard_interpolant(my_shepard: Callable[..., Any]) -> None:
    """Check ``my_shepard(x, h, A, m, rho)``: Shepard's correction (10.5) at every particle.

    Parameters
    ----------
    my_shepard : callable
        The student's :math:`\\sum_j V_j A_j W_{ij} / \\sum_j V_j W_{ij}`, with the volumes
        :math:`V_j = m_j / \\rho_j`.

    Raises
    ------
    CheckFailed
        Naming the first particle where it differs by more than 1e-9 relative, and the slip if
        the whole result is a common one (not divided at all, divided by the density sum or by
        a sum without the volumes, the volumes left out of both sums, the j = i term missing,
        periodic images added, x assumed sorted).
    """
    _refuse_shortcuts(
        my_shepard,
        _DENSITY_SUMS,
        "write both sums yourself: sum_j V_j A_j W_ij and sum_j V_j W_ij, V_j = m_j / rho_j",
        ("sph.M4", "sph.cubic_spline"),
    )
    cases = _field_cases(43)
    for case in cases:
        x, h, A, m, rho = case
        call = f"{my_shepard.__name__}(<array of {x.size}>, {h:.6g}, A, m, rho)"
        result = _call(my_shepard, x.copy(), h, A.copy(), m.copy(), rho.copy())
        got = _field_result(call, my_shepard, result, x.size)
        expected = interpolate(x, h, A, m=m, rho=rho, correction="shepard")
        plain = interpolate(x, h, A, m=m, rho=rho)
        unity = interpolate(x, h, np.ones(x.size), m=m, rho=rho)
        self_term = m / rho * float(M4(0.0, h))
        with np.errstate(divide="ignore", invalid="ignore"):  # a particle alone in its kernel
            no_self = (plain - self_term * A) / (unity - self_term)
        slips = {
            "that is the plain interpolant (10.2): divide it by the zeroth moment "
            "sum_j (m_j / rho_j) W_ij": plain,
            "the denominator is the density sum sum_j m_j W_ij; it needs the volumes, "
            "sum_j (m_j / rho_j) W_ij": plain / density(x, h, m=m),
            "the denominator sum_j W_ij has no volumes; it needs sum_j (m_j / rho_j) W_ij": (
                plain / density(x, h, m=1.0)
            ),
            "the volumes m_j / rho_j are missing from both sums": (
                density(x, h, m=A) / density(x, h, m=1.0)
            ),
            "the j = i term is missing (a particle is its own neighbour)": no_self,
            "sum over the given particles only: open walls, no periodic images or ghosts": (
                interpolate(x, h, A, m=m, rho=rho, boundary="periodic", correction="shepard")
            ),
        }
        _field_mismatch(my_shepard, call, got, expected, case, slips, "your result", 1e-12)
    _passed(
        f"your Shepard-corrected interpolant matches equation (10.5) on {len(cases)} particle sets."
    )
