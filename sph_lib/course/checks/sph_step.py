"""The capstone's checks (lessons 14 and 15): the SPH step the student writes, a function at a time.

The four functions build on each other: in lesson 14 ``my_density`` (the summation density
with the h-rho iteration and Omega, mirror ghosts at both walls) and ``my_derivatives``
(equations (4), (5), (6), (7) and (8) of lesson 12 with the ghosts), in lesson 15 ``my_step``
(one kick-drift-kick step) and ``my_run`` (the run, checked on the 112-particle Sod tube).
Each is compared with the library's own step (``sph_lib.hydro``), which the student may not
call. ``library_density`` and ``library_derivatives`` are that step in the shape of the
student's functions: lesson 15 uses them in place of a lesson-14 function not yet done
(:mod:`sph_lib.course.answers`).

Tolerances. The h-rho iteration stops when a step is below 1e-6 h, so the h it returns
depends on where it started by up to about 1e-7 (relative). The density and derivative checks
start both iterations within 5 % of the converged h, where they take the same path and agree
to round-off (1e-8 asked). The run starts from h = 1.2 spacings, where the library's path
differs (it grows h by 44 % at the interface and rebuilds its pair list on the way): after
the first step the fields agree to about 1e-7 of their largest value (1e-5 asked), after the
146 steps to t = 0.2 to about 6e-9 (1e-7 asked). The single step of ``check_sph_update``
starts from the library's converged h and agrees to round-off (1e-8 asked).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import numpy as np

from ... import hydro
from ...riemann import exact_riemann
from .engine import (
    CheckFailed,
    _as_float_array,
    _call,
    _called_answer_failure,
    _distinct,
    _integer,
    _number,
    _passed,
    _references,
    _refuse_shortcuts,
)

__all__ = [
    "check_sph_density",
    "check_sph_derivatives",
    "check_sph_run",
    "check_sph_update",
    "library_density",
    "library_derivatives",
]

SOD = ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1))
N_LEFT = 100  # 100 + 12 particles
TOLERANCE = 1e-8  # one evaluation of the step
RUN_TOLERANCE = 1e-7  # after the whole run (a correct step agrees to about 1e-8)
FIRST_STEP_TOLERANCE = 1e-5  # the first h solve depends on its path (module docstring)
_FORBIDDEN = (
    "hydro.*",
    "shock_tube.*",
    "density.*",
    "adaptive.*",
    "interpolation.*",
    "pairs.*",
    "riemann.*",
)
_ALLOWED = ("sph.M4 (its shape and shape_derivative)",)


def library_derivatives(
    x: np.ndarray,
    v: np.ndarray,
    u: np.ndarray,
    m: float,
    h: np.ndarray,
    alpha: float,
    beta: float,
    alpha_u: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """The library's step in the shape of the student's ``my_derivatives``.

    ``(rho, h, dvdt, dudt, dt)`` from :func:`sph_lib.hydro.sph_derivatives` (which wants the
    particles in ascending order: they are sorted for it and the results put back in the
    order given). It stands in for a ``my_derivatives`` the student has not written yet
    (:mod:`sph_lib.course.answers`).
    """
    x, v, u, h = (np.asarray(a, dtype=float) for a in (x, v, u, h))
    order = np.argsort(x, kind="stable")
    state = hydro.sph_derivatives(
        x[order], v[order], u[order], m, h[order], alpha=alpha, beta=beta, alpha_u=alpha_u
    )
    back = np.empty_like(order)
    back[order] = np.arange(order.size)
    return state.rho[back], state.h[back], state.dvdt[back], state.dudt[back], float(state.dt)


def library_density(
    x: np.ndarray, m: float, h: np.ndarray, eta: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The library's ``(rho, h, omega)`` in the shape of the student's ``my_density``.

    The density step of :func:`sph_lib.hydro.sph_derivatives` at that ``eta`` (the rates it
    also makes are dropped), in the order of ``x`` given.
    """
    x, h = np.asarray(x, dtype=float), np.asarray(h, dtype=float)
    order = np.argsort(x, kind="stable")
    state = hydro.sph_derivatives(x[order], np.zeros_like(x), np.ones_like(x), m, h[order], eta=eta)
    back = np.empty_like(order)
    back[order] = np.arange(order.size)
    return state.rho[back], state.h[back], state.omega[back]


def _start() -> tuple[np.ndarray, np.ndarray, np.ndarray, float, np.ndarray]:
    """The Sod tube at t = 0: x, v, u, m and the starting h = 1.2 spacings."""
    x, v, u, m = hydro.shock_tube_particles(*SOD, n_left=N_LEFT)
    spacing = np.where(x < 0, 0.5 / N_LEFT, 0.5 / (x.size - N_LEFT))
    return x, v, u, m, 1.2 * spacing


def _moving_tube() -> tuple[np.ndarray, np.ndarray, np.ndarray, float, np.ndarray]:
    """A disordered, unevenly heated tube in motion (pairs approach and recede, also at walls)."""
    rng = np.random.default_rng(5)
    x, v, u, m, h = _start()
    spacing = h / 1.2
    x = np.sort(x + rng.uniform(-0.2, 0.2, x.size) * spacing)
    v = 0.6 * np.sin(3 * np.pi * x) + rng.normal(0.0, 0.1, x.size)
    u = u * rng.uniform(0.8, 1.2, x.size)
    return x, v, u, m, h


def _near_converged(
    case: tuple[np.ndarray, np.ndarray, np.ndarray, float, np.ndarray],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, np.ndarray]:
    """The case with a starting h within 5 % of the converged one.

    The iteration stops when a step is below 1e-6 h, so the h it returns depends on where it
    started, by up to about 1e-7 (relative); from a start this close the library's iteration
    takes the same path as the student's, and the two agree to round-off.
    """
    x, v, u, m, h = case
    rng = np.random.default_rng(7)
    converged = hydro.sph_derivatives(x, v, u, m, h).h
    return x, v, u, m, converged * rng.uniform(0.95, 1.05, x.size)


def _near_walls(x: np.ndarray, h: np.ndarray) -> np.ndarray:
    return (x < -0.5 + 2 * h) | (x > 0.5 - 2 * h)


def _arrays(function: Callable[..., Any], result: Any, call: str, n: int, names: str) -> list:
    """The student's tuple of results, each an array of n values or one number."""
    count = len(names.split(", "))
    if not isinstance(result, tuple | list) or len(result) != count:
        raise CheckFailed(f"{call} must return {count} results, ({names}); got {_short(result)}")
    return list(result)


def _compare_scaled(
    call: str, got: np.ndarray, wanted: np.ndarray, x: np.ndarray, tolerance: float
) -> None:
    """Raise CheckFailed where got differs from wanted by more than tolerance x max|wanted|."""
    scale = float(np.max(np.abs(wanted))) or 1.0
    error = np.nan_to_num(np.abs(got - wanted), nan=np.inf) / scale
    if np.max(error) <= tolerance:
        return
    k = int(np.argmax(error))
    shown, expected = _distinct(float(got[k]), float(wanted[k]))
    raise CheckFailed(
        f"{call}: at x = {x[k]:.6g} got {shown}; expected {expected}, off by "
        f"{got[k] - wanted[k]:+.3g} ({np.count_nonzero(error > tolerance)} of {got.size} values "
        f"differ by more than {tolerance:g} of the largest, {scale:.4g})"
    )


def _short(value: Any) -> str:
    if isinstance(value, tuple | list):
        return f"a {type(value).__name__} of {len(value)}"
    return type(value).__name__


def _density_slip(x, h, got, expected) -> str:
    """The slip behind a density mismatch, as a clause ('' if none is recognised)."""
    (rho, h_got, omega), (rho_ex, h_ex, omega_ex) = got, expected
    if np.allclose(h_got, h, rtol=1e-12) and not np.allclose(h_ex, h, rtol=1e-8):
        return (
            "h came back as it went in: iterate h <- h - f/f' (f = rho - eta m/h, clipped to "
            "[0.8 h, 1.2 h]) until the step is below 1e-6 h"
        )
    off = ~np.isclose(rho, rho_ex, rtol=1e-6)
    if off.any() and np.all(_near_walls(x, h_ex)[off]):
        return (
            "only the particles near a wall are off: add the mirror ghosts across both walls "
            "(x -> -1 - x and x -> 1 - x) to the sum"
        )
    if not off.any() and np.allclose(omega, 1.0):
        return "Omega is 1 everywhere: Omega = 1 + (h/rho) d rho/dh, equation (12.3)"
    if not off.any() and np.allclose(omega, 2.0 - omega_ex, rtol=1e-8):
        return "the sign of Omega's correction is flipped: Omega = 1 + (h/rho) d rho/dh"
    if not off.any() and not np.allclose(h_got, h_ex, rtol=1e-5):
        return "rho is right but h is not: return the h the density was summed with"
    if not off.any() and np.allclose(h_got, h_ex, rtol=1e-5):
        return (
            "close, but not the same stopping point: a particle whose step is below 1e-6 h "
            "keeps its h (and its rho) from then on, and the others go on (rule 4); iterating "
            "further or less ends elsewhere by about 1e-8"
        )
    return ""


def check_sph_density(my_density: Callable[..., Any]) -> None:
    """Check ``my_density(x, m, h, eta)``: (rho, h, omega) with the h-rho iteration and ghosts.

    Compared with the library's step on the Sod tube at t = 0 and on a disordered, moving tube,
    to 1e-8 relative. The library's hydro, density, adaptive and pair modules are refused.

    Parameters
    ----------
    my_density : callable
        The student's density, h and Omega for positions, one mass, starting h and eta.

    Raises
    ------
    CheckFailed
        Naming the slip: h not iterated, no ghosts at the walls, Omega left out or with the
        wrong sign, an h that is not the one rho was summed with.
    """
    _refuse_shortcuts(
        my_density, _FORBIDDEN, "write the density sum and the h iteration yourself", _ALLOWED
    )
    cases = (
        ("the Sod tube at t = 0", _near_converged(_start())),
        ("a moving tube", _near_converged(_moving_tube())),
    )
    for label, (x, v, u, m, h) in cases:
        expected = hydro.sph_derivatives(x, v, u, m, h)
        call = f"{my_density.__name__}(x, m, h, 1.2) on {label}"
        result = _call(my_density, x.copy(), m, h.copy(), 1.2, shown="x, m, h, 1.2")
        parts = _arrays(my_density, result, call, x.size, "rho, h, omega")
        got = [_as_float_array(my_density, p, call, x.shape) for p in parts]
        wanted = (expected.rho, expected.h, expected.omega)
        for name, g, e in zip(("rho", "h", "omega"), got, wanted, strict=True):
            try:
                _compare_scaled(f"{call}, {name}", g, e, x, TOLERANCE)
            except CheckFailed as error:
                slip = _density_slip(x, h, got, wanted)
                raise CheckFailed(f"{error}{': ' + slip if slip else ''}") from None
    _passed(
        "your density, h and Omega match the library's on the Sod tube and on a moving tube "
        "(ghosts at both walls included)."
    )


_SETTINGS = (
    ("no dissipation", dict(alpha=0.0, beta=0.0, alpha_u=0.0)),
    ("viscosity", dict(alpha=1.0, beta=2.0, alpha_u=0.0)),
    ("viscosity and conductivity", dict(alpha=1.0, beta=2.0, alpha_u=1.0)),
)
_TERM_HINTS = {
    "no dissipation": (
        "the pressure terms of (12.4) and (12.5): P_a / (Omega_a rho_a^2) with F(h_a), "
        "P_b / (Omega_b rho_b^2) with F(h_b), r_hat = sign(x_a - x_b), and ghosts with the "
        "opposite velocity"
    ),
    "viscosity": (
        "the viscosity (12.6): only approaching pairs (v_ab . r_hat < 0) get "
        "q^a = -1/2 rho_a (alpha c_a + beta |v_ab . r_hat|) v_ab . r_hat, added to P_a in both "
        "(12.4) and (12.5)"
    ),
    "viscosity and conductivity": (
        "the conductivity (12.7): alpha_u sqrt(|P_a - P_b| / mean rho) (u_a - u_b) times the "
        "mean of F(h_a)/(Omega_a rho_a) and F(h_b)/(Omega_b rho_b), summed with m"
    ),
}


def _compare_dt(call: str, dt: float, expected: hydro.SPHState) -> None:
    """The student's dt against the library's, naming the force limit when it sets dt."""
    if np.isclose(dt, expected.dt, rtol=TOLERANCE):
        return
    with np.errstate(divide="ignore"):
        force_limit = 0.25 * float(np.min(np.sqrt(expected.h / np.abs(expected.dvdt))))
    hint = (
        "dt = min(0.3 min_a h_a / v_sig,a, 0.25 min_a sqrt(h_a / |dv_a/dt|)), v_sig,a of "
        "(12.8) over b = a and every particle or ghost within 2 h_a"
    )
    if force_limit <= expected.dt and dt > expected.dt:
        hint = "the force limit 0.25 sqrt(h_a / |dv_a/dt|) sets dt here and is missing: " + hint
    raise CheckFailed(f"{call} gave dt = {dt:.10g}; expected {expected.dt:.10g}: {hint}")


def check_sph_derivatives(my_derivatives: Callable[..., Any]) -> None:
    """Check ``my_derivatives(x, v, u, m, h, alpha, beta, alpha_u)``: (rho, h, dvdt, dudt, dt).

    On a disordered, moving tube with mirror ghosts, first without dissipation, then with
    viscosity, then with conductivity too, so a mismatch names the term it is in; each to 1e-8
    of the largest value. The sign of the viscosity and of the conductivity is recognised.

    Parameters
    ----------
    my_derivatives : callable
        The student's rates and time step, calling their own ``my_density``.

    Raises
    ------
    CheckFailed
        At the first setting and quantity that differ, naming the term.
    """
    _refuse_shortcuts(
        my_derivatives, _FORBIDDEN, "write the sums of the SPH step yourself", _ALLOWED
    )
    x, v, u, m, h = _near_converged(_moving_tube())
    previous = None
    for label, options in _SETTINGS:
        expected = hydro.sph_derivatives(x, v, u, m, h, **options)
        args = ", ".join(f"{k}={v:g}" for k, v in options.items())
        call = f"{my_derivatives.__name__}(x, v, u, m, h, {args})"
        result = _call(
            my_derivatives,
            x.copy(),
            v.copy(),
            u.copy(),
            m,
            h.copy(),
            *options.values(),
            shown=f"x, v, u, m, h, {args}",
        )
        parts = _arrays(my_derivatives, result, call, x.size, "rho, h, dvdt, dudt, dt")
        _, _, dvdt, dudt = (_as_float_array(my_derivatives, p, call, x.shape) for p in parts[:4])
        dt = _number(parts[4], call, "one number, dt, as the fifth result")
        for name, got, wanted in (("dvdt", dvdt, expected.dvdt), ("dudt", dudt, expected.dudt)):
            scale = float(np.max(np.abs(wanted)))
            try:
                _compare_scaled(f"{call}, {name}", got, wanted, x, TOLERANCE)
            except CheckFailed as error:
                hint = f"check {_TERM_HINTS[label]}"
                density_slip = _called_answer_failure(
                    my_derivatives, "my_density", check_sph_density, "Exercise 1"
                )
                if density_slip:
                    raise CheckFailed(f"{error}: {density_slip}") from None
                if previous is not None:
                    flipped = 2 * getattr(previous, name) - wanted
                    if np.allclose(got, flipped, rtol=1e-6, atol=1e-6 * scale):
                        term = "conductivity" if options["alpha_u"] else "viscosity"
                        hint = f"the {term} has the wrong sign: {_TERM_HINTS[label]}"
                if label == "no dissipation":
                    off = ~np.isclose(got, wanted, rtol=1e-6, atol=1e-6 * scale)
                    if np.all(_near_walls(x, expected.h)[off]):
                        hint = (
                            "only the particles near a wall are off: every ghost carries its "
                            "particle's rho, h, Omega, u and P, and the opposite velocity"
                        )
                raise CheckFailed(f"{error}: {hint}") from None
        _compare_dt(call, dt, expected)
        previous = expected
    # a tube where the force limit sets dt: the Sod tube's start with ten times the left pressure
    x, v, u, m, h = _near_converged(_start())
    u = np.where(x < 0, 10 * u, u)
    expected = hydro.sph_derivatives(x, v, u, m, h)
    shown = "x, v, u, m, h, alpha=1, beta=2, alpha_u=1"
    call = f"{my_derivatives.__name__}({shown}) on the Sod tube with ten times the left pressure"
    result = _call(
        my_derivatives, x.copy(), v.copy(), u.copy(), m, h.copy(), 1.0, 2.0, 1.0, shown=shown
    )
    parts = _arrays(my_derivatives, result, call, x.size, "rho, h, dvdt, dudt, dt")
    _compare_dt(call, _number(parts[4], call, "one number, dt, as the fifth result"), expected)
    _passed(
        "your dv/dt, du/dt and dt match the library's on a moving tube with ghosts, with and "
        "without viscosity and conductivity, and dt where the force limit sets it."
    )


@functools.cache
def _library_run(t_end: float) -> hydro.ShockTubeRun:
    return hydro.run_shock_tube(*SOD, n_left=N_LEFT, t_end=t_end)


def _first_step() -> float:
    x, v, u, m, h = _start()
    return float(hydro.sph_derivatives(x, v, u, m, h).dt)


def _run_result(
    function: Callable[..., Any], t_end: float
) -> tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
    x, v, u, m, h = _start()
    call = f"{function.__name__}(x, v, u, m, h, {t_end:.6g}) on the Sod tube"
    result = _call(function, x, v, u, m, h, t_end, shown=f"x, v, u, m, h, {t_end:.6g}")
    parts = _arrays(function, result, call, x.size, "x, v, rho, u, steps")
    x, v, rho, u = (_as_float_array(function, p, call, x.shape) for p in parts[:4])
    steps = _integer(parts[4], call, "the number of steps, an int, as the fifth result")
    order = np.argsort(x, kind="stable")
    return call, x[order], v[order], rho[order], u[order], steps


_RUN_HINT = (
    "each step is: kick v and u by dt/2 with the old rates, drift x by dt with the kicked v, "
    "predict v and u at the new time (kicked value + dt/2 old rate), new rates from "
    "my_derivatives, kick again by dt/2; then dt comes from those new rates"
)


def _stand_in_note(function: Callable[..., Any]) -> str:
    """' (with the library's stand-in for ...)' when the function calls one, else ''."""
    used = sorted(
        {
            text
            for text, value, _ in _references(function)
            if value is library_density or value is library_derivatives
        }
    )
    if not used:
        return ""
    return (
        f" (with the library's stand-in for {' and '.join(used)}, not your own: finish "
        "lesson 14 to run a code that is all yours)"
    )


def _first_step_hint(name: str, got: np.ndarray, start: tuple, tolerance: float) -> str:
    """The slip behind a first step's wrong field, or the whole recipe if none is recognised.

    ``start`` is (x, v, u, m, h, dvdt, dudt, dt) at t = 0 with the library's rates; the
    variants (v and u not predicted, the last kick with the old rates, no drift) are made from
    it and compared with ``got`` to ``tolerance`` of their largest value.
    """
    x0, v0, u0, m, h, dvdt, dudt, dt = start
    v_half, u_half = v0 + 0.5 * dt * dvdt, u0 + 0.5 * dt * dudt
    unpredicted = library_derivatives(x0 + dt * v_half, v_half, u_half, m, h, 1.0, 2.0, 1.0)
    variants = {
        "v and u were not predicted: the new rates need v and u at the end of the step, "
        "v_half + dt/2 dv/dt and u_half + dt/2 du/dt with the old rates": v_half
        + 0.5 * dt * unpredicted[2],
        "v got the whole step with the old rates: the last half kick takes the new rates "
        "from my_derivatives": v0 + dt * dvdt,
    }
    if name.startswith("x") and np.all(got == 0.0):
        return "x did not move: drift with the kicked v (v + dt/2 dv/dt), not the old v"
    if name == "v":
        for why, value in variants.items():
            scale = float(np.max(np.abs(value)))
            if np.allclose(got, value, rtol=0.0, atol=tolerance * scale):
                return why
    return _RUN_HINT


def check_sph_update(my_step: Callable[..., Any]) -> None:
    """Check ``my_step(x, v, u, m, h, dvdt, dudt, dt)``: one kick-drift-kick step.

    From the Sod tube at t = 0 with the library's rates and first time step, the student's
    step must return ``(x, v, u, rho, h, dvdt, dudt, dt)`` at the end of the step, compared
    with one step of ``run_shock_tube`` to 1e-8 of each field's largest value (the
    step starts from the library's converged h, so a correct step agrees to round-off); the
    next dt must be a number.

    Parameters
    ----------
    my_step : callable
        The student's step, calling their own ``my_derivatives`` for the new rates.

    Raises
    ------
    CheckFailed
        Naming the slip: no drift, drift before kick, the new rates unused in the last kick.
    """
    _refuse_shortcuts(
        my_step,
        _FORBIDDEN,
        "write the kick, drift, predict and kick yourself, calling your my_derivatives",
        (*_ALLOWED, "your my_derivatives and my_density"),
    )
    x0, v0, u0, m, h0 = _start()
    rho, h, dvdt, dudt, dt = library_derivatives(x0, v0, u0, m, h0, 1.0, 2.0, 1.0)
    call = f"{my_step.__name__}(x, v, u, m, h, dvdt, dudt, dt) at the Sod tube's t = 0"
    result = _call(
        my_step,
        x0.copy(),
        v0.copy(),
        u0.copy(),
        m,
        h.copy(),
        dvdt.copy(),
        dudt.copy(),
        dt,
        shown="x, v, u, m, h, dvdt, dudt, dt",
    )
    parts = _arrays(my_step, result, call, x0.size, "x, v, u, rho, h, dvdt, dudt, dt")
    x, v, u, rho = (_as_float_array(my_step, p, call, x0.shape) for p in parts[:4])
    _number(parts[7], call, "one number, the next dt, as the eighth result")
    library = _library_run(dt)
    fields = (("x - x(t = 0)", x - x0, library.x - x0), ("v", v, library.v))
    fields += (("u", u, library.u), ("rho", rho, library.rho))
    start = (x0, v0, u0, m, h, dvdt, dudt, dt)
    for name, got, wanted in fields:
        try:
            _compare_scaled(f"{call}, {name}", got, wanted, library.x, TOLERANCE)
        except CheckFailed as error:
            hint = _first_step_hint(name, got, start, TOLERANCE)
            raise CheckFailed(f"{error}: {hint}") from None
    _passed(
        "your kick-drift-kick step matches the library's first step of the Sod tube "
        f"(x, v, u and rho to {TOLERANCE:g}){_stand_in_note(my_step)}."
    )


def check_sph_run(my_run: Callable[..., Any]) -> None:
    """Check ``my_run(x, v, u, m, h, t_end)``: (x, v, rho, u, steps) of the student's own run.

    The Sod tube of ``run_shock_tube`` at t = 0 (100 + 12 particles of mass 0.005, v = 0,
    u = 2.5 and 2, h = 1.2 spacings) goes in. First one step (t_end = the first time step), then
    the whole run to t = 0.2, each against
    ``run_shock_tube`` with the same settings (112 particles, alpha = 1, beta = 2,
    alpha_u = 1, C = 0.3) to 1e-7 of each field's largest value; then prints the run's L1
    errors against the exact solution next to the library's.

    Parameters
    ----------
    my_run : callable
        The student's kick-drift-kick loop, calling their own ``my_derivatives``.

    Raises
    ------
    CheckFailed
        Naming the slip: drift before kick in the first step, a different number of steps
        (the time step rule or the landing on t_end), the fields off after the run.
    """
    _refuse_shortcuts(
        my_run,
        _FORBIDDEN,
        "write the kick-drift-kick loop yourself, calling your my_derivatives",
        (*_ALLOWED, "your my_derivatives and my_density"),
    )
    first = _first_step()
    for t_end in (first, 0.2):
        library = _library_run(t_end)
        call, x, v, rho, u, steps = _run_result(my_run, t_end)
        if steps != library.steps:
            what = "one step" if t_end == first else f"{library.steps} steps"
            raise CheckFailed(
                f"{call} took {steps} steps; the library takes {what} to t = {t_end:.6g}: dt is "
                "recomputed after every step from the new rates (the smaller of the Courant and "
                "the force limits), and the last step is shortened to land on t_end"
            )
        x0 = _start()[0]
        tolerance = FIRST_STEP_TOLERANCE if t_end == first else RUN_TOLERANCE
        moved = x - x0 if t_end == first else x
        fields = (("x", moved, library.x - x0 if t_end == first else library.x),)
        fields += (("v", v, library.v), ("rho", rho, library.rho), ("u", u, library.u))
        for name, got, wanted in fields:
            shown = f"{call}, {'x - x(t = 0)' if name == 'x' and t_end == first else name}"
            try:
                _compare_scaled(shown, got, wanted, library.x, tolerance)
            except CheckFailed as error:
                hint = _RUN_HINT
                if t_end == first and name == "x" and np.all(got == 0.0):
                    hint = "x did not move in the first step: drift with the kicked v (kick "
                    hint += "first, v + dt/2 dv/dt), not with the old v; " + _RUN_HINT
                elif t_end == first:
                    x0, v0, u0, m, h0 = _start()
                    rates = library_derivatives(x0, v0, u0, m, h0, 1.0, 2.0, 1.0)
                    start = (x0, v0, u0, m, rates[1], rates[2], rates[3], rates[4])
                    hint = _first_step_hint(name, got, start, tolerance)
                    if hint != _RUN_HINT:
                        hint = f"in the first step, {hint}"
                raise CheckFailed(f"{error}: {hint}") from None
    inside = np.abs(x) < 0.4
    exact = exact_riemann(x[inside], 0.2, *SOD)
    p = 0.4 * rho * u
    mine = {
        "rho": np.mean(np.abs(rho[inside] - exact.rho)),
        "v": np.mean(np.abs(v[inside] - exact.v)),
        "p": np.mean(np.abs(p[inside] - exact.p)),
        "u": np.mean(np.abs(u[inside] - exact.thermal_energy)),
    }
    theirs = hydro.l1_errors(_library_run(0.2))
    _passed(
        f"your SPH run matches the library's in all {steps} steps to t = 0.2 ({x.size} "
        f"particles, to {RUN_TOLERANCE:g}). Your L1 errors against the exact solution over "
        f"-0.4 < x < 0.4 ({int(inside.sum())} particles): "
        + ", ".join(f"{k} {mine[k]:.5f} (library {theirs[k]:.5f})" for k in mine)
        + f"{_stand_in_note(my_run)}."
    )
