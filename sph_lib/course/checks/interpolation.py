"""The checks of lesson 09 (SPH interpolation and gradients)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ...density import density
from ...interpolation import gradient, interpolate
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
    _close,
    _distinct,
    _number,
    _passed,
    _random_positions,
    _refuse_shortcuts,
)

__all__ = [
    "check_convergence_order",
    "check_difference_gradient",
    "check_gradient_order",
    "check_interpolant",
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
