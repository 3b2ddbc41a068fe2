"""The checks of lesson 02 (the cubic-spline kernel)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ...kernels import M4, M6
from .engine import (
    CheckFailed,
    _call,
    _close,
    _distinct,
    _number,
    _passed,
    _refuse_shortcuts,
)

__all__ = ["check_kernel", "check_normalisation"]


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
    if expected != 0.0:  # the same factor at other q: the shape is right, the prefactor is not
        ratio = value / expected
        others = []
        for other in (0.3, 0.8, 1.3, 1.7):
            try:
                others.append(float(my_kernel(other * h, h)) / float(M4(other * h, h)))
            except Exception:
                others = []
                break
        if others and all(math.isclose(o, ratio, rel_tol=1e-6) for o in others):
            which = ""
            if math.isclose(ratio, 1 / h, rel_tol=1e-6):
                which = " (1/h too many: 2/(3h^2) for 2/(3h))"
            elif math.isclose(ratio, 2.0, rel_tol=1e-6):
                which = " (a stray factor 2)"
            return (
                f"off by the same factor {ratio:.6g} at every q{which}: the pieces w(q) are "
                "right, the prefactor is not; W = 2/(3h) w(q)"
            )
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


def _both_signs(shape: Callable[..., Any], support: float) -> float:
    """1 / the integral of ``shape`` over -support..support: the slip of using q < 0."""
    q = np.linspace(-support, support, 200_001)
    return float(1 / np.trapezoid(shape(q), q))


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
        If a constant is off by more than 1e-6 relative, naming the slip when it is a common
        one: M4's constant typed in, the integral itself, another dimension's measure, the
        factor 2 of the line left out (or put on the plane or in space), the shape taken at
        q < 0 (an integral over -R..R).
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
            elif dim == 1 and _close(got, 2 * expected, rel_tol=1e-6):
                hint = (
                    ": the factor 2 on the line is missing, the line has q of both signs: "
                    "integrate 2 w(q) dq from 0 to the support"
                )
            elif dim > 1 and _close(got, expected / 2, rel_tol=1e-6):
                hint = (
                    f": the factor 2 is the line's alone; in {dim}D the measure is "
                    + {2: "2 pi q dq", 3: "4 pi q^2 dq"}[dim]
                )
            elif dim == 1 and _close(got, _both_signs(shape, support), rel_tol=1e-4):
                hint = (
                    ": that integrates the shape over -support..support, but shape(q) is for "
                    "q >= 0 (not 0 below): integrate from 0 and double it, the factor 2 on the line"
                )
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
