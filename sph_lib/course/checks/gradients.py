"""The checks of lesson 11 (gradients and convergence): the difference-form gradient, the
least-squares order, and the convergence study on a lattice."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ...density import density
from ...interpolation import gradient
from ...kernels import M4
from ...particles import uniform_positions
from .engine import (
    _DENSITY_SUMS,
    CheckFailed,
    _call,
    _called_answer_failure,
    _close,
    _distinct,
    _number,
    _passed,
    _refuse_shortcuts,
)
from .interpolation import _field_cases, _field_mismatch, _field_result

__all__ = [
    "check_convergence_order",
    "check_difference_gradient",
    "check_gradient_order",
]


def check_difference_gradient(my_gradient: Callable[..., Any]) -> None:
    """Check ``my_gradient(x, h, A, m, rho)``: the difference form (11.2) at every particle.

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
        expected = gradient(x, h, A, m=m, rho=rho, form="difference")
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
            "the sign is flipped: either A_i - A_j for A_j - A_i, or sign(x_j - x_i) for "
            "sign(x_i - x_j) in dW/dx_i": -expected,
            "A_i is not subtracted: that is the plain form (11.1)": gradient(
                x, h, A, m=m, rho=rho, form="plain"
            ),
            "the volume is taken at i (m_i / rho_i) instead of at j": (m / rho)
            * gradient(x, h, A, m=1.0, rho=1.0, form="difference"),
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
            "that is the symmetric form (11.3); the exercise asks for the difference form (11.2)": (
                gradient(x, h, A, m=m, rho=rho, form="symmetric")
            ),
            "that is the linear form (11.4), divided by D_i; the exercise asks for (11.2)": (
                gradient(x, h, A, m=m, rho=rho, form="linear")
            ),
            "sum over the given particles only: open walls, no periodic images or ghosts": (
                gradient(x, h, A, m=m, rho=rho, form="difference", boundary="periodic")
            ),
            "np.gradient is a finite difference of neighbouring values, not the SPH sum (11.2)": (
                finite
            ),
        }
        _field_mismatch(my_gradient, call, got, expected, case, slips, "dA/dx", 1e-9)
    _passed(f"your difference-form gradient matches equation (11.2) on {len(cases)} particle sets.")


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
    """The order of the difference-form gradient of sin 2 pi x on open lattices (exercise 2).

    Errors are the largest |dA/dx - 2 pi cos 2 pi x| over the particles more than 2h from both
    walls (``interior=False``: over all of them); volumes 1/N (``rho="sum"``: m / rho from the
    density sum); ``fit="ends"`` joins the first and last points instead of a least-squares line.
    """
    errors = []
    for n in sizes:
        x = uniform_positions(int(n))
        h = eta / n
        density_here = 1.0 if rho == "one" else density(x, h, m=1.0 / n)
        slope = gradient(x, h, np.sin(2 * np.pi * x), m=1.0 / n, rho=density_here)
        error = np.abs(slope - 2 * np.pi * np.cos(2 * np.pi * x))
        inside = (x > 2 * h) & (x < 1 - 2 * h) if interior else np.ones(x.size, dtype=bool)
        errors.append(float(error[inside].max()))
    logs = np.log(np.asarray(sizes, dtype=float)), np.log(errors)
    if fit == "ends":
        return -float((logs[1][-1] - logs[1][0]) / (logs[0][-1] - logs[0][0]))
    return -float(np.polyfit(*logs, 1)[0])


def check_gradient_order(my_order: Callable[[Any, float], Any]) -> None:
    """Check ``my_order(sizes, eta)``: the measured order of the gradient (11.2) on a lattice.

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
        if not hint:
            failed = _called_answer_failure(
                my_order, "my_gradient", check_difference_gradient, "Exercise 1"
            )
            hint = f": {failed}" if failed else ""
        raise CheckFailed(f"{call} returned {value:.6f}; expected {expected:.6f} (to 1e-6){hint}")
    _passed(f"your convergence study matches the measured order in {len(cases)} cases.")
