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

from ..adaptive import newton_update
from ..density import density, edge_zone, shepard_density
from ..interpolation import gradient, interpolate
from ..kernels import M4, get_kernel, matched_eta
from ..neighbours import neighbour_counts
from ..particles import jittered_positions, smoothing_length, uniform_positions

__all__ = [
    "CheckFailed",
    "check_affected_count",
    "check_convergence_order",
    "check_density",
    "check_density_field",
    "check_difference_gradient",
    "check_edge_ratio",
    "check_interpolant",
    "check_kernel",
    "check_kernel_shape",
    "check_lattice_count",
    "check_matched_eta",
    "check_mirror_ghosts",
    "check_neighbours",
    "check_newton_update",
    "check_noise",
    "check_normalisation",
    "check_positions",
    "check_shepard",
    "check_smoothing_length",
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
    try:
        return np.asarray(result, dtype=float)
    except (TypeError, ValueError):
        raise CheckFailed(f"{call} returned {result!r}, which is not an array of numbers") from None


def _compare(
    call: str,
    got: np.ndarray,
    expected: np.ndarray,
    at: np.ndarray,
    label: str,
    rtol: float = 1e-9,
    atol: float = 1e-12,
) -> None:
    """Raise CheckFailed at the first element of ``got`` that differs from ``expected``."""
    if got.shape != expected.shape:
        raise CheckFailed(f"{call} returned {got.size} values; expected {expected.size}")
    bad = np.flatnonzero(~np.isclose(got, expected, rtol=rtol, atol=atol))
    if bad.size:
        k = int(bad[0])
        raise CheckFailed(
            f"{call}: at {label} = {at[k]:.6g} got {got[k]:.8g}; expected {expected[k]:.8g}"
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


def check_kernel(my_kernel: Callable[[float, float], Any]) -> None:
    """Check ``my_kernel(r, h)``: the 1D M4 kernel W(r, h) of equations (2) and (3).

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
                if got.size == 1 and math.isclose(
                    float(got), expected, rel_tol=1e-9, abs_tol=1e-12
                ):
                    continue
                value = float(got) if got.size == 1 else float("nan")
                shape = float(M4.shape(np.array(q)))
                if expected and math.isclose(
                    value, expected * 3 / (2 * math.pi * h**2), rel_tol=1e-6
                ):
                    reason = (
                        "that is the exercise's prefactor 1/(pi h^3), the 3D constant; "
                        "in 1D it is 2/(3h)"
                    )
                elif shape and math.isclose(value, shape, rel_tol=1e-9):
                    reason = "that is w(q) without the normalisation 2/(3h)"
                elif sign < 0 and math.isclose(
                    float(_call(my_kernel, -r, h)), expected, rel_tol=1e-9
                ):
                    reason = "W must depend on |r|: use s = |r_ij| / h"
                else:
                    piece = "q <= 1" if q <= 1 else "1 <= q <= 2" if q <= 2 else "q > 2"
                    reason = f"q = |r|/h = {q:g} is in the piece for {piece} of equation (3)"
                raise CheckFailed(f"{call} returned {value:.8g}; expected {expected:.8g}: {reason}")
    _passed(f"your kernel matches the 1D M4 W(r, h) at {checked} separations, h from 0.1 to 3.")


def check_normalisation(my_normalisation: Callable[[int], Any]) -> None:
    """Check ``my_normalisation(dim)``: the constant sigma_d for d = 1, 2, 3.

    Parameters
    ----------
    my_normalisation : callable
        The student's function of the dimension.

    Raises
    ------
    CheckFailed
        If a constant is off by more than 1e-6 relative.
    """
    for dim, text in M4.normalisation_text.items():
        call = f"{my_normalisation.__name__}({dim})"
        got = _call(my_normalisation, dim)
        expected = M4.normalisation(dim)
        if not _matches(got, expected, rel_tol=1e-6):
            raise CheckFailed(
                f"{call} returned {got!r}; expected sigma_{dim} = {text} = {expected:.8g}"
            )
    _passed("sigma_1 = 2/3, sigma_2 = 10/(7 pi) and sigma_3 = 1/pi, to 1e-6.")


def check_neighbours(my_neighbours: Callable[[Any, float, float], Any]) -> None:
    """Check ``my_neighbours(x, x0, h)``: the indices j with |x_j - x0| <= 2h.

    A particle within 1e-9 h of the boundary 2h may be counted either way (round-off).

    Parameters
    ----------
    my_neighbours : callable
        The student's neighbour search.

    Raises
    ------
    CheckFailed
        Naming the first particle that is missing or wrongly included.
    """
    rng = np.random.default_rng(7)
    trials = 0
    for _ in range(15):
        x = _random_positions(rng, int(rng.integers(5, 80)))
        h = smoothing_length(x, float(rng.uniform(0.8, 3.0)))
        for x0 in (*x[rng.integers(0, x.size, 3)], float(rng.random())):
            trials += 1
            call = f"{my_neighbours.__name__}(<{x.size} positions>, {x0:.6g}, {h:.6g})"
            result = _call(my_neighbours, x.copy(), float(x0), h)
            try:
                got = {int(j) for j in result}
            except (TypeError, ValueError):
                raise CheckFailed(f"{call} returned {result!r}, not a list of indices") from None
            distance = np.abs(x - x0)
            inside = set(np.flatnonzero(distance < 2 * h * (1 - 1e-9)).tolist())
            either = set(np.flatnonzero(np.abs(distance - 2 * h) <= 2e-9 * h).tolist())
            missing, extra = inside - got, got - inside - either
            if missing:
                j = min(missing)
                raise CheckFailed(
                    f"{call} misses particle {j} at |r| = {distance[j]:.6g} <= 2h = {2 * h:.6g}"
                )
            if extra:
                j = min(extra)
                where = (
                    f"at |r| = {distance[j]:.6g} > 2h = {2 * h:.6g}"
                    if j < x.size
                    else "(no such index)"
                )
                raise CheckFailed(f"{call} includes particle {j} {where}")
    _passed(f"your search finds exactly the particles within 2h in {trials} searches.")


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
        bad = np.flatnonzero(~np.isclose(got, expected, rtol=1e-9, atol=0))
        if bad.size:
            i = int(bad[0])
            self_term = m[i] * float(M4(0.0, h))
            hint = ""
            if math.isclose(got[i], expected[i] - self_term, rel_tol=1e-9):
                hint = ": the j = i term is missing (a particle is its own neighbour)"
            raise CheckFailed(f"{call}: rho[{i}] is {got[i]:.8g}; expected {expected[i]:.8g}{hint}")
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


def check_edge_ratio(my_edge_ratio: Callable[[int, float], Any]) -> None:
    """Check ``my_edge_ratio(n, eta)``: rho of the first particle over rho of the middle one.

    Parameters
    ----------
    my_edge_ratio : callable
        The student's function of n and eta.

    Raises
    ------
    CheckFailed
        At the first (n, eta) where it differs from the library by more than 1e-6.
    """
    cases = [(100, 1.0), (100, 1.2), (100, 2.0), (50, 3.0), (400, 0.7), (1000, 1.5)]
    for n, eta in cases:
        x = uniform_positions(n)
        rho = density(x, smoothing_length(x, eta))
        expected = rho[0] / rho[n // 2]
        got = _call(my_edge_ratio, n, eta)
        if not _matches(got, expected, rel_tol=1e-6):
            raise CheckFailed(
                f"{my_edge_ratio.__name__}({n}, {eta:g}) returned {got!r}; expected {expected:.6f}"
            )
    _passed(f"your edge / interior ratio is right for {len(cases)} pairs of n and eta.")


def check_affected_count(my_affected_count: Callable[[float], Any]) -> None:
    """Check ``my_affected_count(eta)``: how many particles at an edge feel the edge.

    The reference is measured: on a 200-particle lattice, the particles at the left edge whose
    density differs from the middle particle's (:func:`~sph_lib.density.edge_zone`).

    Parameters
    ----------
    my_affected_count : callable
        The student's prediction as a function of eta.

    Raises
    ------
    CheckFailed
        At the first eta where the prediction disagrees with the measurement.
    """
    x = uniform_positions(200)
    etas = (0.5, 0.7, 1.0, 1.2, 1.5, 2.0, 2.3, 2.5, 3.0, 4.0)
    for eta in etas:
        measured = edge_zone(x, density(x, smoothing_length(x, eta))).affected
        got = _call(my_affected_count, eta)
        if not _matches(got, measured):
            raise CheckFailed(
                f"{my_affected_count.__name__}({eta:g}) returned {got!r}; at eta = {eta:g}, "
                f"{measured} particle(s) at each edge have a density that differs from the interior"
            )
    _passed(f"your prediction matches the measured edge zone for all {len(etas)} values of eta.")


def check_mirror_ghosts(my_mirror_ghosts: Callable[[Any, float], Any]) -> None:
    """Check ``my_mirror_ghosts(x, reach)``: the mirror images of the particles near the walls.

    For the box [0, 1]: -x_i for every x_i < reach and 2 - x_i for every x_i > 1 - reach.

    Parameters
    ----------
    my_mirror_ghosts : callable
        The student's function; any order of the ghosts is accepted.

    Raises
    ------
    CheckFailed
        Naming the first ghost that is missing or wrong.
    """
    rng = np.random.default_rng(17)
    for _ in range(8):
        x = rng.permutation(rng.random(int(rng.integers(3, 60))))
        reach = float(rng.uniform(0.02, 0.4))
        call = f"{my_mirror_ghosts.__name__}(<{x.size} positions>, {reach:.4g})"
        result = _call(my_mirror_ghosts, x.copy(), reach)
        got = np.sort(_as_float_array(my_mirror_ghosts, result, call))
        expected = np.sort(np.concatenate([-x[x < reach], 2 - x[x > 1 - reach]]))
        if got.size != expected.size:
            raise CheckFailed(
                f"{call} returned {got.size} ghost(s); expected {expected.size}: one for each "
                f"particle within {reach:.4g} of a wall"
            )
        _compare(call, got, expected, np.arange(got.size), "ghost number")
    _passed("your ghosts are the mirror images across x = 0 and x = 1, for 8 particle sets.")


def check_shepard(my_shepard: Callable[[Any, float], Any]) -> None:
    """Check ``my_shepard(x, h)``: the Shepard-normalised density, mass 1 per particle.

    Parameters
    ----------
    my_shepard : callable
        The student's function.

    Raises
    ------
    CheckFailed
        Naming the first particle where it differs from the library by more than 1e-9.
    """
    rng = np.random.default_rng(19)
    cases = [uniform_positions(50)]
    cases += [rng.permutation(rng.random(int(rng.integers(5, 80)))) for _ in range(6)]
    for x in cases:
        h = smoothing_length(x, float(rng.uniform(1.0, 2.5)))
        call = f"{my_shepard.__name__}(<{x.size} positions>, {h:.6g})"
        got = _as_float_array(my_shepard, _call(my_shepard, x.copy(), h), call)
        _compare(call, got, shepard_density(x, h), x, "x")
    _passed(f"your Shepard density matches rho_i / sum_j (m_j/rho_j) W_ij on {len(cases)} sets.")


def check_noise(my_noise: Callable[[int, float, float, int], Any]) -> None:
    """Check ``my_noise(n, eta, amplitude, seed)``: rms of rho/n - 1, jittered, periodic walls.

    Parameters
    ----------
    my_noise : callable
        The student's function.

    Raises
    ------
    CheckFailed
        At the first case where it differs from the library by more than 1e-6 relative.
    """
    cases = [(200, 1.0, 0.3, 0), (500, 2.0, 0.3, 1), (300, 3.0, 0.2, 2), (400, 1.5, 0.45, 3)]
    for n, eta, amplitude, seed in cases:
        x = jittered_positions(n, amplitude, seed)
        rho = density(x, smoothing_length(x, eta), boundary="periodic")
        expected = float(np.sqrt(np.mean((rho / n - 1) ** 2)))
        got = _call(my_noise, n, eta, amplitude, seed)
        if not _matches(got, expected, rel_tol=1e-6):
            raise CheckFailed(
                f"{my_noise.__name__}({n}, {eta:g}, {amplitude:g}, {seed}) returned {got!r}; "
                f"expected {expected:.6f}"
            )
    _passed(f"your rms density error is right for {len(cases)} jittered lattices.")


def check_newton_update(my_newton_update: Callable[..., Any]) -> None:
    """Check ``my_newton_update(h, rho, drho_dh, eta, m)``: one clamped Newton-Raphson step.

    Parameters
    ----------
    my_newton_update : callable
        The student's step, for numpy arrays.

    Raises
    ------
    CheckFailed
        At the first element that differs from the library's step.
    """
    rng = np.random.default_rng(23)
    h = rng.uniform(0.5, 2.0, 200)
    m = rng.uniform(0.5, 2.0, 200)
    rho = 1.2 * m / h * rng.uniform(0.7, 1.3, 200)  # near the target, some far: clamped
    drho_dh = -rho / h * rng.uniform(0.2, 1.5, 200)
    call = f"{my_newton_update.__name__}(h, rho, drho_dh, 1.2, m)"
    result = _call(my_newton_update, h.copy(), rho.copy(), drho_dh.copy(), 1.2, m.copy())
    got = _as_float_array(my_newton_update, result, call)
    _compare(call, got, newton_update(h, rho, drho_dh, 1.2, m), h, "h")
    _passed("your Newton-Raphson step, clamped to [0.8 h, 1.2 h], matches on 200 particles.")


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


def check_interpolant(my_interpolate: Callable[..., Any]) -> None:
    """Check ``my_interpolate(x, h, A, m, rho)``: equation (9.2) at every particle.

    Parameters
    ----------
    my_interpolate : callable
        The student's sum :math:`\\sum_j (m_j / \\rho_j) A_j W(x_i - x_j, h)`.

    Raises
    ------
    CheckFailed
        Naming the first particle where it differs by more than 1e-9, and the slip if it is a
        common one (the volume m_j / rho_j left out or taken at i, the j = i term missing).
    """
    cases = _field_cases(31)
    for x, h, A, m, rho in cases:
        call = f"{my_interpolate.__name__}(<{x.size} positions>, {h:.6g}, A, m, rho)"
        result = _call(my_interpolate, x.copy(), h, A.copy(), m.copy(), rho.copy())
        got = _as_float_array(my_interpolate, result, call)
        expected = interpolate(x, h, A, m, rho)
        if got.shape != expected.shape:
            raise CheckFailed(f"{call} returned {got.size} values; expected {x.size}")
        bad = np.flatnonzero(~np.isclose(got, expected, rtol=1e-9, atol=1e-12))
        if bad.size:
            i = int(bad[0])
            slips = {
                "the volume m_j / rho_j is missing (you summed m_j A_j W_ij)": density(x, h, m * A),
                "the volume is taken at i (m_i / rho_i) instead of at j": (m / rho)
                * density(x, h, A),
                "the j = i term is missing (a particle is its own neighbour)": expected
                - m / rho * A * float(M4(0.0, h)),
            }
            hint = next(
                (f": {why}" for why, value in slips.items() if math.isclose(got[i], value[i])), ""
            )
            raise CheckFailed(f"{call}: A[{i}] is {got[i]:.8g}; expected {expected[i]:.8g}{hint}")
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
        Naming the first particle where it differs by more than 1e-9, and the slip if it is a
        common one (the sign of r_ij flipped, A_i not subtracted, dW/dq without 1/h^2).
    """
    cases = _field_cases(37)
    for x, h, A, m, rho in cases:
        call = f"{my_gradient.__name__}(<{x.size} positions>, {h:.6g}, A, m, rho)"
        result = _call(my_gradient, x.copy(), h, A.copy(), m.copy(), rho.copy())
        got = _as_float_array(my_gradient, result, call)
        expected = gradient(x, h, A, m, rho, form="difference")
        if got.shape != expected.shape:
            raise CheckFailed(f"{call} returned {got.size} values; expected {x.size}")
        bad = np.flatnonzero(~np.isclose(got, expected, rtol=1e-9, atol=1e-9))
        if bad.size:
            i = int(bad[0])
            slips = {
                "the sign is flipped: dW/dx_i has the sign of r_ij = x_i - x_j": -expected,
                "A_i is not subtracted: that is the plain form (9.3)": gradient(
                    x, h, A, m, rho, form="plain"
                ),
                "dW/dx is sigma / h^2 times dw/dq: a factor 1/h is missing": expected * h,
            }
            hint = next(
                (f": {why}" for why, value in slips.items() if math.isclose(got[i], value[i])), ""
            )
            raise CheckFailed(
                f"{call}: dA/dx[{i}] is {got[i]:.8g}; expected {expected[i]:.8g}{hint}"
            )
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
