"""Self-checks for the notebooks' exercises.

Each ``check_*`` function calls the student's function on many inputs and compares it with the
library. Right: it prints one sentence starting "Correct:". Wrong: it raises
:class:`CheckFailed`, an ``AssertionError`` (so autograders such as nbgrader count it) that
Jupyter shows as one plain sentence: which input, what was expected, what came back. A student
function that still raises ``NotImplementedError`` (the stub of the student edition) is not
caught: that error is the message.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..adaptive import adaptive_smoothing_lengths
from ..density import density, edge_zone, shepard_density
from ..hydro import courant_time_step, shock_tube_particles, sph_derivatives
from ..interpolation import gradient, interpolate
from ..kernels import M4, M6, get_kernel, matched_eta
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


def _call(function: Callable[..., Any], *args: Any) -> Any:
    """Call the student's function; turn any error but NotImplementedError into one sentence."""
    try:
        return function(*args)
    except NotImplementedError:
        raise
    except Exception as error:  # the student's code may fail in any way: report it plainly
        shown = ", ".join(_short(a) for a in args)
        raise CheckFailed(
            f"{function.__name__}({shown}) raised {type(error).__name__}: {error}"
        ) from error


def _short(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return f"<array of {value.size}>" if value.size > 4 else np.array2string(value, precision=4)
    if isinstance(value, float):
        return f"{value:.6g}"
    return repr(value)


def _as_float_array(function: Callable[..., Any], result: Any, call: str) -> np.ndarray:
    """The student's result as a float64 array; lists and tuples are accepted as they are.

    A result in a low-precision float type (float16, float32) is refused with a sentence that
    says so: it carries about 7 digits, far fewer than the checks' tolerances.
    """
    if result is None:
        raise CheckFailed(f"{call} returned None: the function needs a return statement")
    dtype = getattr(result, "dtype", None)
    if dtype is None and isinstance(result, list | tuple) and result:
        dtype = getattr(result[0], "dtype", None)
    if dtype is not None and np.issubdtype(dtype, np.floating) and np.finfo(dtype).bits < 64:
        raise CheckFailed(
            f"{call} returned {np.dtype(dtype).name} values, which carry only about "
            f"{np.finfo(dtype).precision} digits, too few for this check: compute in float64, "
            "numpy's default (drop the dtype=np.float32 or the .astype)"
        )
    try:
        return np.asarray(result, dtype=float)
    except (TypeError, ValueError):
        raise CheckFailed(f"{call} returned {result!r}, which is not an array of numbers") from None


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
        raise CheckFailed(f"{call} returned {got.size} values; expected {expected.size}")
    worst = _worst(got, expected, rtol, atol)
    if worst is not None:
        k, count, hint = worst
        shown, wanted = _distinct(float(got[k]), float(expected[k]))
        raise CheckFailed(
            f"{call}: at {label} = {at[k]:.6g} got {shown}; expected {wanted}, off by "
            f"{got[k] - expected[k]:+.3g} (the largest difference; {count} of {got.size} "
            f"value(s) are outside the tolerance, {rtol:g} relative){hint}"
        )


def _matches(got: Any, expected: float, rel_tol: float = 0.0) -> bool:
    """Whether a student's answer is one real number close to ``expected`` (equal if rel_tol=0).

    Anything else (an array, a string, None) is simply not a match: the check then says what
    came back, rather than failing inside ``float()``.
    """
    if np.ndim(got) != 0 or isinstance(got, str | bytes | bool | np.bool_):
        return False
    try:
        value = float(got)
    except (TypeError, ValueError):
        return False
    return value == expected if rel_tol == 0.0 else math.isclose(value, expected, rel_tol=rel_tol)


def _passed(sentence: str) -> None:
    print(f"Correct: {sentence}")


def _random_positions(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.permutation(rng.random(n))


def check_positions(my_positions: Callable[[int], Any]) -> None:
    """Check ``my_positions(n)``: n evenly spaced positions in (0, 1), spacing 1/n.

    Parameters
    ----------
    my_positions : callable
        The student's function of n.

    Raises
    ------
    CheckFailed
        If it returns the wrong number of positions or wrong values.
    """
    sizes = (2, 3, 7, 10, 100, 1001)
    for n in sizes:
        call = f"{my_positions.__name__}({n})"
        got = _as_float_array(my_positions, _call(my_positions, n), call)
        expected = uniform_positions(n)
        if got.shape != expected.shape:
            raise CheckFailed(f"{call} returned {got.size} position(s); expected {n}")
        if got[0] <= 0.0 or got[-1] >= 1.0:
            raise CheckFailed(
                f"{call} puts a particle at {got[0]:.6g} and one at {got[-1]:.6g}: "
                "they must lie strictly inside (0, 1)"
            )
        bad = np.flatnonzero(~np.isclose(np.sort(got), expected, rtol=1e-12, atol=0))
        if bad.size:
            k = int(bad[0])
            raise CheckFailed(
                f"{call}: position {k} is {np.sort(got)[k]:.10g}; expected (k + 1/2)/n = "
                f"{expected[k]:.10g} (spacing 1/n, so that the interior density is n)"
            )
    _passed(f"the positions are (i + 1/2)/n for n = {', '.join(map(str, sizes))}.")


def check_smoothing_length(my_smoothing_length: Callable[[Any, float], Any]) -> None:
    """Check ``my_smoothing_length(x, eta)`` against eta * MEAN_i MIN_j |x_i - x_j|.

    Parameters
    ----------
    my_smoothing_length : callable
        The student's function of positions and eta.

    Raises
    ------
    CheckFailed
        If a value differs from the library's by more than 1e-9 relative.
    """
    rng = np.random.default_rng(2022)
    cases = [(uniform_positions(10), 1.2), (uniform_positions(100), 1.0)]
    cases += [
        (_random_positions(rng, int(rng.integers(2, 60))), float(rng.uniform(0.5, 3)))
        for _ in range(20)
    ]
    for x, eta in cases:
        call = f"{my_smoothing_length.__name__}({_short(x)}, {eta:.4g})"
        got = _call(my_smoothing_length, x.copy(), eta)
        expected = smoothing_length(x, eta)
        if not _matches(got, expected, rel_tol=1e-9):
            hint = ""
            if _matches(got, eta * np.mean(np.diff(np.sort(x))), rel_tol=1e-9):
                hint = " (that is eta times the mean gap to the right-hand neighbour; use each "
                hint += "particle's nearest neighbour on either side)"
            raise CheckFailed(f"{call} returned {got!r}; expected {expected:.10g}{hint}")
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
        (w, "that is w(q) without the normalisation 2/(3h)"),
    )
    for wrong, reason in slips:
        if not math.isclose(wrong, expected, rel_tol=1e-9, abs_tol=1e-12) and math.isclose(
            value, wrong, rel_tol=1e-6, abs_tol=1e-12
        ):
            return reason
    if r < 0 and math.isclose(float(_call(my_kernel, -r, h)), expected, rel_tol=1e-9):
        return "W must depend on |r|: use s = |r_ij| / h (abs), or negative r gets the wrong piece"
    piece = "q <= 1" if q <= 1 else "1 <= q <= 2" if q <= 2 else "q > 2"
    return f"q = |r|/h = {q:g} is in the piece for {piece} of equation (3): check that piece"


def check_kernel(my_kernel: Callable[[float, float], Any]) -> None:
    """Check ``my_kernel(r, h)``: the 1D M4 kernel W(r, h) of equations (2) and (3).

    Tolerance 1e-9 relative (1e-12 absolute). The common slips are named: no 1/h, ``2//(3*h)``,
    ``2/3*h``, the exercise's 3D prefactor 1/(pi h^3), no normalisation, no ``abs``.

    Parameters
    ----------
    my_kernel : callable
        The student's W(r, h) for one separation r (an array may also work).

    Raises
    ------
    CheckFailed
        At the first (r, h) where it differs from the library, saying how.
    """
    checked = 0
    for h in (0.1, 0.5, 1.0, 3.0):
        for q in (0.0, 0.25, 0.5, 0.99, 1.0, 1.01, 1.5, 1.99, 2.0, 2.5, 4.0):
            for sign in (1.0, -1.0):
                r = sign * q * h
                call = f"{my_kernel.__name__}({r:.6g}, {h:g})"
                got = _as_float_array(my_kernel, _call(my_kernel, r, h), call)
                expected = float(M4(r, h))
                checked += 1
                if got.size != 1:
                    raise CheckFailed(
                        f"{call} returned {got.size} values; expected one number, W(r, h)"
                    )
                value = float(got)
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
    for name, shape, support, dim, expected in cases:
        call = f"{my_normalisation.__name__}({name}, {support:g}, {dim})"
        got = _call(my_normalisation, shape, support, dim)
        if not _matches(got, expected, rel_tol=1e-6):
            hint = ""
            typed = [M4.normalisation(d) for d in (1, 2, 3)]
            if name != "M4.shape" and any(_matches(got, t, rel_tol=1e-6) for t in typed):
                hint = (
                    ": that is M4's constant; integrate the shape you are given (the check "
                    "also passes shapes whose constants no table lists)"
                )
            elif _matches(got, 1 / expected, rel_tol=1e-6):
                hint = ": that is the integral itself; sigma is one over it"
            elif any(
                _matches(got, c[4], rel_tol=1e-6) for c in cases if c[0] == name and c[3] != dim
            ):
                hint = (
                    f": that is sigma for another dimension; in {dim}D the measure is "
                    + {1: "2 dq (both signs of q)", 2: "2 pi q dq", 3: "4 pi q^2 dq"}[dim]
                )
            raise CheckFailed(
                f"{call} returned {got!r}; expected sigma_{dim} = {expected:.8g}{hint}"
            )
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
    either way. Then lattices at integer eta, where a neighbour sits at exactly 2h in exact
    arithmetic: it must be counted (lesson 03, step 4), whatever the round-off. The answer must
    be a list (or array) of indices in ascending order, each once.

    Parameters
    ----------
    my_neighbours : callable
        The student's neighbour search.

    Raises
    ------
    CheckFailed
        Naming the first particle that is missing or wrongly included, or the order.
    """
    rng = np.random.default_rng(7)
    trials: list[tuple[np.ndarray, float, float, bool]] = []
    for _ in range(15):
        x = _random_positions(rng, int(rng.integers(5, 80)))
        h = smoothing_length(x, float(rng.uniform(0.8, 3.0)))
        trials += [
            (x, h, float(x0), False) for x0 in (*x[rng.integers(0, x.size, 3)], rng.random())
        ]
    trials += [(x, h, float(x[i]), True) for x, h, i in _lattice_cases()]
    for x, h, x0, lattice in trials:
        call = f"{my_neighbours.__name__}(<{x.size} positions>, {x0:.6g}, {h:.6g})"
        result = _call(my_neighbours, x.copy(), x0, h)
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
        try:
            listed = [int(j) for j in result]
        except (TypeError, ValueError):
            raise CheckFailed(f"{call} returned {result!r}, not a list of indices") from None
        got = set(listed)
        distance = np.abs(x - x0)
        at_2h = np.abs(distance - 2 * h) <= 2e-9 * h
        strictly_inside = distance < 2 * h * (1 - 1e-9)
        inside = set(np.flatnonzero(strictly_inside | (at_2h & lattice)).tolist())
        either = set() if lattice else set(np.flatnonzero(at_2h).tolist())
        missing, extra = inside - got, got - inside - either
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

    Parameters
    ----------
    my_lattice_count : callable
        The student's formula in eta.

    Raises
    ------
    CheckFailed
        At the first eta where the formula disagrees with a count on a lattice.
    """
    x = uniform_positions(400)
    etas = (0.3, 0.5, 0.7, 0.8, 1.0, 1.2, 1.5, 1.75, 2.0, 2.2, 2.5, 3.0, 4.0)
    for eta in etas:
        counted = int(neighbour_counts(x, smoothing_length(x, eta))[200])
        got = _call(my_lattice_count, eta)
        if not _matches(got, counted):
            raise CheckFailed(
                f"{my_lattice_count.__name__}({eta:g}) returned {got!r}; a lattice particle has "
                f"{counted} neighbours within 2h at eta = {eta:g}, itself included"
            )
    _passed(f"your formula gives the lattice neighbour count for all {len(etas)} values of eta.")


def check_density(my_density: Callable[[Any, float, Any], Any]) -> None:
    """Check ``my_density(x, h, m)``: equation (1) at every particle.

    Parameters
    ----------
    my_density : callable
        The student's density function.

    Raises
    ------
    CheckFailed
        Naming the first particle where it differs from the library by more than 1e-9.
    """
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
        got = _as_float_array(my_density, _call(my_density, x.copy(), h, m.copy()), call)
        expected = density(x, h, m)
        if got.shape != expected.shape:
            raise CheckFailed(
                f"{call} returned {got.size} values; expected one per particle, {x.size}"
            )
        worst = _worst(got, expected, rtol=1e-9, atol=0.0)
        if worst is not None:
            i, count, precision = worst
            self_term = m[i] * float(M4(0.0, h))
            hint = ""
            if math.isclose(got[i], expected[i] - self_term, rel_tol=1e-9):
                hint = ": the j = i term is missing (a particle is its own neighbour)"
            shown, wanted = _distinct(float(got[i]), float(expected[i]))
            raise CheckFailed(
                f"{call}: rho[{i}] is {shown}; expected {wanted}, off by "
                f"{got[i] - expected[i]:+.3g} (the largest difference; {count} of {x.size} are "
                f"outside 1e-9 relative){hint or precision}"
            )
    _passed(f"your density matches equation (1) on {len(cases)} particle sets with unequal masses.")


def check_density_field(my_density_field: Callable[[Any, float, Any], Any]) -> None:
    """Check ``my_density_field(x, h, at)``: equation (1) at arbitrary points ``at``.

    Parameters
    ----------
    my_density_field : callable
        The student's function of positions, h and evaluation points.

    Raises
    ------
    CheckFailed
        Naming the first point where it differs from the library by more than 1e-9.
    """
    rng = np.random.default_rng(13)
    for _ in range(6):
        x = _random_positions(rng, int(rng.integers(2, 60)))
        h = smoothing_length(x, float(rng.uniform(0.8, 3)))
        at = np.sort(rng.uniform(-0.1, 1.1, 40))
        call = f"{my_density_field.__name__}(<{x.size} positions>, {h:.6g}, <{at.size} points>)"
        got = _as_float_array(
            my_density_field, _call(my_density_field, x.copy(), h, at.copy()), call
        )
        _compare(call, got, density(x, h, at=at), at, "x")
    _passed("your density field matches equation (1) at 240 points, inside and outside (0, 1).")


def check_edge_deficit(my_edge_deficit: Callable[[int], Any]) -> None:
    """Check ``my_edge_deficit(eta)``: the edge deficit 1 - rho_0 / rho_mid at integer eta.

    The reference is measured on a 400-particle lattice (:func:`~sph_lib.density.edge_zone`),
    for eta = 1, 2, ..., 6 and 10; the answer must agree to 1e-9 relative. Notebook 05,
    exercise 1: the closed form 1/2 - 1/(3 eta).

    Parameters
    ----------
    my_edge_deficit : callable
        The student's formula as a function of an integer eta.

    Raises
    ------
    CheckFailed
        At the first eta where it differs, naming the slip when it is a common one: no self
        term (1/2), the whole self term subtracted (1/2 - 2/(3 eta)), the ratio instead of the
        deficit (1/2 + 1/(3 eta)), or W(0) without its 2/3 (1/2 - 1/(2 eta)).
    """
    x = uniform_positions(400)
    etas = (1, 2, 3, 4, 5, 6, 10)
    for eta in etas:
        measured = edge_zone(x, density(x, smoothing_length(x, float(eta)))).depth
        got = _call(my_edge_deficit, eta)
        if _matches(got, measured, rel_tol=1e-9):
            continue
        slips = {
            "half a kernel is missing, but the edge particle's own term W(0) is not: only half "
            "of the self term's share is lost": 0.5,
            "you subtracted the whole self term; the interior sum holds W(0) once and the "
            "missing half of the neighbours is (1 - Delta W(0)) / 2": 0.5 - 2 / (3 * eta),
            "that is the ratio rho_0 / rho_mid, not the deficit 1 - rho_0 / rho_mid": 0.5
            + 1 / (3 * eta),
            "W(0) = 2/(3h), so Delta W(0) = 2/(3 eta); the 2/3 is missing": 0.5 - 1 / (2 * eta),
        }
        named = [why for why, value in slips.items() if _matches(got, value, rel_tol=1e-9)]
        hint = f": {named[0]}" if named else ""
        raise CheckFailed(
            f"{my_edge_deficit.__name__}({eta}) returned {_short(got)}; the measured deficit "
            f"at eta = {eta} is {measured:.10f} (tolerance 1e-9 relative){hint}"
        )
    _passed(f"your formula gives the measured edge deficit at eta = {', '.join(map(str, etas))}.")


def check_affected_count(my_affected_count: Callable[[float], Any]) -> None:
    """Check ``my_affected_count(eta)``: how many particles at an edge feel the edge.

    The reference is measured: on a 200-particle lattice, the particles at the left edge whose
    density differs from the middle particle's by more than 1e-9 relative
    (:func:`~sph_lib.density.edge_zone`). The answer must be that integer exactly.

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
    x = uniform_positions(200)
    etas = (0.5, 0.7, 1.0, 1.2, 1.5, 2.0, 2.3, 2.5, 3.0, 4.0)
    for eta in etas:
        measured = edge_zone(x, density(x, smoothing_length(x, eta))).affected
        got = _call(my_affected_count, eta)
        if not _matches(got, measured):
            hint = ""
            if 2 * eta == int(2 * eta) and _matches(got, 2 * eta):
                hint = (
                    f" (one too many: at eta = {eta:g} the particle whose nearest missing site "
                    f"is exactly 2h away loses only W(2h) = 0)"
                )
            elif 2 * eta != int(2 * eta) and _matches(got, math.floor(2 * eta - 1)):
                hint = " (rounded down: particle i feels the edge while i + 1 < 2 eta)"
            raise CheckFailed(
                f"{my_affected_count.__name__}({eta:g}) returned {_short(got)}; at eta = {eta:g}, "
                f"{measured} particle(s) at each edge have a density that differs from the "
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
    for x, eta in cases:
        h = smoothing_length(x, eta)
        call = f"{my_mirror_density.__name__}(<{x.size} positions>, {h:.6g})"
        got = _as_float_array(my_mirror_density, _call(my_mirror_density, x.copy(), h), call)
        expected = density(x, h, boundary="mirror")
        if got.shape != expected.shape:
            raise CheckFailed(
                f"{call} returned {got.size} densities; expected {x.size}, one per real "
                f"particle in the order of x (the ghosts are neighbours, not particles)"
            )
        if np.allclose(got, expected, rtol=1e-9, atol=0.0):
            continue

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
    for x, h, volumes in cases:
        call = f"{my_shepard.__name__}(<{x.size} positions>, {h:.6g}, <{x.size} volumes>)"
        result = _call(my_shepard, x.copy(), h, volumes.copy())
        got = _as_float_array(my_shepard, result, call)
        expected = shepard_density(x, h, volumes=volumes)
        if got.shape == expected.shape and np.allclose(got, expected, rtol=1e-9, atol=0.0):
            continue
        rho = density(x, h)
        kernel_sum = density(x, h, volumes)
        slips = {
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


def _numbers(got: Any, count: int) -> tuple[float, ...] | None:
    """The answer as ``count`` finite floats (a tuple, list or array), or None."""
    if isinstance(got, str | bytes) or np.ndim(got) != 1:
        return None
    try:
        values = tuple(float(v) for v in got)
    except (TypeError, ValueError):
        return None
    return values if len(values) == count and all(map(math.isfinite, values)) else None


def check_bias_and_scatter(my_bias_and_scatter: Callable[[Any, float], Any]) -> None:
    """Check ``my_bias_and_scatter(x, eta)``: h in spacings, bias and scatter of rho/n - 1.

    The exercise's h = eta * MEAN_i MIN_j |x_i - x_j|, unit masses, the periodic box [0, 1)
    (minimum image), then the mean (bias) and the standard deviation (scatter) of rho_i/n - 1
    over all particles. Relative tolerance 1e-6 (absolute 1e-9); np.std with ddof 0 or 1.

    Parameters
    ----------
    my_bias_and_scatter : callable
        The student's function of the positions and eta, returning three numbers.

    Raises
    ------
    CheckFailed
        At the first particle set where an answer is off, naming the slip when it is a common
        one (h = eta/n, the self term left out, the rms for the scatter, open walls).
    """
    cases = [
        ("jittered", jittered_positions(200, 0.3, seed=0), 1.0),
        ("jittered", jittered_positions(300, 0.45, seed=1), 1.5),
        ("jittered", jittered_positions(150, 0.1, seed=2), 2.0),
        ("random", random_positions(200, seed=3), 1.2),
        ("random", random_positions(120, seed=4), 3.0),
    ]
    for kind, x, eta in cases:
        n = x.size
        call = f"{my_bias_and_scatter.__name__}(<{n} {kind} positions>, {eta:g})"
        got = _numbers(_call(my_bias_and_scatter, x.copy(), eta), 3)
        if got is None:
            raise CheckFailed(f"{call} must return three numbers (h in spacings, bias, scatter)")
        h = smoothing_length(x, eta)
        bias, scatter = _bias_and_scatter(_periodic_density(x, h))
        scatters = (scatter, _bias_and_scatter(_periodic_density(x, h), ddof=1)[1])

        def close(value: float, expected: float) -> bool:
            return math.isclose(value, expected, rel_tol=1e-6, abs_tol=1e-9)

        spacings, my_bias, my_scatter = got
        if close(my_bias, bias) and any(close(my_scatter, s) for s in scatters):
            if close(spacings, h * n):
                continue
            if close(spacings, h):
                raise CheckFailed(f"{call} returned h = {spacings:.6g}; give h in spacings, h n")
            raise CheckFailed(
                f"{call}: bias and scatter are right, but h in spacings is {h * n:.6f}, "
                f"not {spacings:.6g}"
            )
        eta_over_n = _bias_and_scatter(_periodic_density(x, eta / n))
        no_self = _bias_and_scatter(_periodic_density(x, h, self_term=False))
        open_walls = _bias_and_scatter(density(x, h))
        if close(my_bias, eta_over_n[0]) and close(my_scatter, eta_over_n[1]):
            slip = (
                "that is h = eta/n; the exercise's h is eta times the mean nearest-neighbour "
                "distance, which disorder shortens"
            )
        elif close(my_bias, no_self[0]):
            slip = "the j = i term m W(0) is missing: each particle is its own neighbour"
        elif close(my_bias, bias) and close(my_scatter, math.hypot(bias, scatter)):
            slip = "your scatter is the rms, which holds the bias too: take the standard deviation"
        elif close(my_bias, open_walls[0]):
            slip = "that is with open walls: wrap the separations, r - round(r), for periodic ones"
        else:
            slip = "bias is the mean and scatter the standard deviation of rho_i/n - 1"
        raise CheckFailed(
            f"{call} returned bias {my_bias:.6g}, scatter {my_scatter:.6g}; expected "
            f"{bias:.6f} and {scatter:.6f} (h = {h * n:.4f} spacings): {slip}"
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
    rng = np.random.default_rng(29)
    sigma = M4.normalisation(1)
    cases = []
    for _ in range(8):
        x = jittered_positions(int(rng.integers(20, 80)), float(rng.uniform(0, 0.45)), seed=7)
        i = int(rng.integers(0, x.size))
        cases.append((x - x[i], smoothing_length(x, float(rng.uniform(0.9, 3.0)))))
    for r, h in cases:
        call = f"{my_drho_dh.__name__}(<{r.size} separations>, {h:.6g})"
        got = _call(my_drho_dh, r.copy(), h)
        q = np.abs(r) / h
        w, slope = M4.shape(q), q * M4.shape_derivative(q)
        expected = -sigma / h**2 * float(np.sum(w + slope))
        if _matches(got, expected, rel_tol=1e-9):
            continue
        if _matches(got, -expected, rel_tol=1e-9):
            slip = "the sign is wrong: d(1/h)/dh and dq/dh = -q/h both bring a minus sign"
        elif _matches(got, -sigma / h**2 * float(np.sum(slope)), rel_tol=1e-9):
            slip = "the derivative of the prefactor 2/(3h), -2/(3h^2) w(q), is missing"
        elif _matches(got, -sigma / h**2 * float(np.sum(w)), rel_tol=1e-9):
            slip = "the term q w'(q) from dq/dh = -q/h is missing"
        elif _matches(got, expected + sigma / h**2, rel_tol=1e-9):
            slip = "the j = i term is missing: its w(0) = 1 changes with h too"
        else:
            slip = "differentiate (2/(3h)) w(|r|/h) with respect to h for each j and sum"
        raise CheckFailed(f"{call} returned {_short(got)}; expected {expected:.10g}: {slip}")
    _passed(f"your d rho/dh matches -2/(3h^2) sum [w + q w'(q)] for {len(cases)} particles.")


def _newton_one(
    x: np.ndarray, i: int, eta: float, *, self_term: bool = True, start: float | None = None
) -> tuple[float, int]:
    """The loop of 07's exercise 3 (or with a slip: no self term, another start): h_i, steps."""
    sigma = M4.normalisation(1)
    r = np.abs((np.delete(x, i) if not self_term else x) - x[i])
    h = smoothing_length(x, eta) if start is None else start
    for step in range(1, 101):
        q = r / h
        rho = sigma / h * float(np.sum(M4.shape(q)))
        drho = -sigma / h**2 * float(np.sum(M4.shape(q) + q * M4.shape_derivative(q)))
        new = min(max(h - (rho - eta / h) / (drho + eta / h**2), 0.8 * h), 1.2 * h)
        if abs(new - h) < 1e-10 * h:
            return new, step
        h = new
    return h, 100


def check_adaptive_h(my_adaptive_h: Callable[[Any, int, float], Any]) -> None:
    """Check ``my_adaptive_h(x, i, eta)``: (h_i, steps) with h_i = eta / rho_i(h_i), open walls.

    Unit masses; start from the exercise's h, Newton-Raphson steps clamped to [0.8 h, 1.2 h],
    stop when a step changes h by less than 1e-10 h. h_i must agree to 1e-8 relative with
    :func:`~sph_lib.adaptive.adaptive_smoothing_lengths` converged to 1e-12, and the number of
    steps (the last, small one included) with the same loop's to within one: a wrong f' still
    finds the root, only more slowly.

    Parameters
    ----------
    my_adaptive_h : callable
        The student's Newton-Raphson loop for particle ``i``, returning h_i and the steps made.

    Raises
    ------
    CheckFailed
        At the first case that is off, naming the slip when it is a common one (no iteration,
        the self term left out, a wrong f' such as the sign of d rho/dh).
    """
    cases = [
        (uniform_positions(40), 20, 1.2),
        (jittered_positions(100, 0.3, seed=4), 50, 1.2),
        (jittered_positions(100, 0.3, seed=4), 0, 1.2),
        (jittered_positions(60, 0.2, seed=5), 31, 2.0),
        (jittered_positions(80, 0.45, seed=6), 7, 1.5),
    ]
    sigma = M4.normalisation(1)
    for x, i, eta in cases:
        call = f"{my_adaptive_h.__name__}(<{x.size} positions>, {i}, {eta:g})"
        got = _call(my_adaptive_h, x.copy(), i, eta)
        pair = _numbers(got, 2)
        if pair is None or not pair[0] > 0:
            raise CheckFailed(f"{call} must return two numbers, h_i > 0 and the steps made")
        h, steps = pair
        expected = float(adaptive_smoothing_lengths(x, 1.0, eta, tolerance=1e-12).h[i])
        _, newton_steps = _newton_one(x, i, eta)
        if math.isclose(h, expected, rel_tol=1e-8):
            if abs(steps - newton_steps) <= 1:
                continue
            if abs(steps - _newton_one(x, i, eta, start=eta / x.size)[1]) <= 1:
                slip = "that is the count from h = eta/n; start from the exercise's h, eta times "
                slip += "the mean nearest-neighbour distance"
            elif steps > newton_steps:
                slip = "f' = d rho/dh + eta/h^2 is off (check the sign of d rho/dh)"
            else:
                slip = "start from the exercise's h and stop when a step is below 1e-10 h"
            raise CheckFailed(
                f"{call} found h_i = {h:.10g} in {steps:g} steps where Newton-Raphson needs "
                f"{newton_steps}: {slip}"
            )
        if math.isclose(h, smoothing_length(x, eta), rel_tol=1e-9):
            slip = "that is the starting h: iterate h <- h - f/f' until the step is below 1e-10 h"
        elif math.isclose(h, _newton_one(x, i, eta, self_term=False)[0], rel_tol=1e-6):
            slip = "the j = i term is missing from rho (a particle is its own neighbour)"
        else:
            ratio = sigma * float(np.sum(M4.shape(np.abs(x - x[i]) / h))) / eta
            slip = f"there rho h / eta = {ratio:.6g}, not 1: check f, f' and the clamp"
        raise CheckFailed(f"{call} returned h_i = {h:.10g}; expected {expected:.10g}: {slip}")
    _passed(f"your Newton-Raphson loop finds h_i = eta / rho_i for {len(cases)} particles to 1e-8.")


def check_kernel_shape(my_shape: Callable[[Any], Any], kernel: str) -> None:
    """Check ``my_shape(q)`` against the dimensionless shape w(q) of a library kernel.

    Parameters
    ----------
    my_shape : callable
        The student's w(q) for a numpy array of q >= 0.
    kernel : str
        The kernel's name, for example ``"M6"``.

    Raises
    ------
    CheckFailed
        At the first q where it differs.
    """
    reference = get_kernel(kernel)
    q = np.linspace(0.0, reference.support + 1.0, 701)
    call = f"{my_shape.__name__}(q)"
    got = _as_float_array(my_shape, _call(my_shape, q.copy()), call)
    _compare(call, got, reference.shape(q), q, "q")
    _passed(
        f"your shape matches {reference.name}'s w(q) at {q.size} points, "
        f"0 <= q <= {reference.support + 1:g}."
    )


def check_matched_eta(my_matched_eta: Callable[[str, float], Any]) -> None:
    """Check ``my_matched_eta(kernel, eta)``: the eta with the same kernel width as M4 at eta.

    Parameters
    ----------
    my_matched_eta : callable
        The student's function of a kernel name and M4's eta.

    Raises
    ------
    CheckFailed
        At the first case off by more than 1e-3 relative.
    """
    cases = [("M5", 1.2), ("M6", 1.2), ("WendlandC2", 1.2), ("Gaussian", 1.2), ("M6", 2.0)]
    for name, eta in cases:
        expected = matched_eta(name, eta)
        got = _call(my_matched_eta, name, eta)
        if not _matches(got, expected, rel_tol=1e-3):
            raise CheckFailed(
                f"{my_matched_eta.__name__}({name!r}, {eta:g}) returned {got!r}; expected "
                f"{expected:.4f} (eta times M4's width over {name}'s width)"
            )
    _passed(f"your matched eta is right for {len(cases)} kernels and etas, to 1e-3.")


# Toro (2009), Table 4.1: the five standard Riemann problems, (left, right) as (rho, u, p)
_TORO_TESTS = (
    ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1)),
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4)),
    ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)),
    ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0)),
    ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950)),
)


def check_pressure_function(my_pressure_function: Callable[..., Any]) -> None:
    """Check ``my_pressure_function(p, rho_k, p_k, gamma)``: Toro's f_K(p) for one side.

    Parameters
    ----------
    my_pressure_function : callable
        The student's f_K for one trial pressure (a float).

    Raises
    ------
    CheckFailed
        At the first (p, state) where it differs by more than 1e-9 relative.
    """
    cases = [
        (p, rho_k, p_k, gamma)
        for rho_k, p_k in ((1.0, 1.0), (0.125, 0.1), (5.0, 460.0))
        for p in (0.01 * p_k, 0.3 * p_k, p_k, 3.0 * p_k, 50.0 * p_k)
        for gamma in (1.4, 5.0 / 3.0)
    ]
    for p, rho_k, p_k, gamma in cases:
        expected = pressure_function(p, (rho_k, 0.0, p_k), gamma)[0]
        got = _call(my_pressure_function, p, rho_k, p_k, gamma)
        if not _matches(got, expected, rel_tol=1e-9) and not (
            expected == 0.0 and _matches(got, 0.0)
        ):
            branch = "shock, p > p_K" if p > p_k else "rarefaction, p <= p_K"
            raise CheckFailed(
                f"{my_pressure_function.__name__}({p:g}, {rho_k:g}, {p_k:g}, {gamma:.4g}) "
                f"returned {got!r}; expected {expected:.8g} ({branch}): check which branch "
                f"you take, A_K = 2/((gamma+1) rho_K), B_K = (gamma-1)/(gamma+1) p_K and the "
                f"exponent (gamma-1)/(2 gamma)"
            )
    _passed(f"your f_K(p) matches on both branches in {len(cases)} cases.")


def check_star_pressure(my_star_pressure: Callable[..., Any]) -> None:
    """Check ``my_star_pressure(left, right, gamma)``: p* by Newton-Raphson on f(p) = 0.

    Parameters
    ----------
    my_star_pressure : callable
        The student's solver, for states (rho, u, p).

    Raises
    ------
    CheckFailed
        At the first of Toro's five tests where p* is off by more than 1e-6 relative.
    """
    for k, (left, right) in enumerate(_TORO_TESTS, start=1):
        expected = star_state(left, right, 1.4)[0]
        got = _call(my_star_pressure, left, right, 1.4)
        if not _matches(got, expected, rel_tol=1e-6):
            raise CheckFailed(
                f"{my_star_pressure.__name__}(left, right, 1.4) returned {got!r} for Toro's "
                f"test {k}; expected p* = {expected:.6g}: f(p) = f_L(p) + f_R(p) + (u_R - u_L) "
                f"needs both sides and the velocity jump, each Newton step is p - f/f', and it "
                f"must iterate until p stops changing"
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


def check_acceleration(my_acceleration: Callable[..., Any]) -> None:
    """Check ``my_acceleration(i, x, rho, p, omega, h, m)``: dv_i/dt from the pressure forces.

    Parameters
    ----------
    my_acceleration : callable
        The student's momentum equation for particle ``i`` (grad-h form, no viscosity).

    Raises
    ------
    CheckFailed
        At the first particle where it differs by more than 1e-8 relative.
    """
    x, m, state = _tube_state()
    inside = np.flatnonzero(np.abs(x) < 0.3)
    for i in inside[:: max(1, inside.size // 12)]:
        expected = float(state.dvdt[i])
        got = _call(
            my_acceleration,
            int(i),
            x.copy(),
            state.rho.copy(),
            state.p.copy(),
            state.omega.copy(),
            state.h.copy(),
            m,
        )
        if not _matches(got, expected, rel_tol=1e-8):
            raise CheckFailed(
                f"{my_acceleration.__name__}({int(i)}, x, rho, p, omega, h, m) returned "
                f"{got!r}; expected {expected:.8g}: the usual slips are a missing 1/Omega, one "
                f"h for both kernel gradients (P_i goes with h_i, P_j with h_j), "
                f"dW/dr = (2/3) w'(q) / h^2 without its 1/h^2, or the sign of x_i - x_j"
            )
    _passed("your momentum equation matches the library's on 12 particles of a disordered tube.")


def check_time_step(my_time_step: Callable[..., Any]) -> None:
    """Check ``my_time_step(x, v, c, h, courant)``: the Courant time step of the shock tube.

    Parameters
    ----------
    my_time_step : callable
        The student's dt for sorted positions, velocities, sound speeds and h.

    Raises
    ------
    CheckFailed
        At the first configuration where dt differs by more than 1e-9 relative.
    """
    rng = np.random.default_rng(11)
    for trial in range(6):
        n = 40
        x = np.sort(rng.uniform(0.0, 1.0, n))
        v = rng.normal(0.0, 1.0, n) * (trial > 0)
        c = rng.uniform(0.5, 2.0, n)
        h = rng.uniform(0.02, 0.06, n)
        expected = courant_time_step(x, v, c, h, 0.3)
        got = _call(my_time_step, x.copy(), v.copy(), c.copy(), h.copy(), 0.3)
        if not _matches(got, expected, rel_tol=1e-9):
            raise CheckFailed(
                f"{my_time_step.__name__}(x, v, c, h, 0.3) returned {got!r} for "
                f"{'particles at rest' if trial == 0 else 'moving particles'}; expected "
                f"{expected:.8g}: take the min over particles of C h_a / v_sig,a, with v_sig,a "
                f"the max over neighbours within 2 h_a of max(c_a, c_b) + 2 max(0, -v_ab.r_ab), "
                f"only approaching pairs adding to it"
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
        got = _call(my_order, n.copy(), errors.copy())
        if _matches(got, expected, rel_tol=1e-9):
            continue
        ends = -float(np.log(errors[-1] / errors[0]) / np.log(n[-1] / n[0]))
        hint = ""
        if _matches(got, -expected, rel_tol=1e-9):
            hint = ": that is the slope; the order is minus the slope (errors fall as N^-p)"
        elif _matches(got, ends, rel_tol=1e-9) and not math.isclose(ends, expected):
            hint = ": that uses only the first and last points; fit a line through all of them"
        raise CheckFailed(
            f"{my_order.__name__}(N = {np.array2string(n, precision=0)}, errors) returned "
            f"{got!r}; expected {expected:.6f}{hint}"
        )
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
