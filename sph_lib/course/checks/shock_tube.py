"""The checks of lesson 12 (gas dynamics and the Riemann problem)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ...hydro import courant_time_step, shock_tube_particles, sph_derivatives
from ...kernels import M4
from ...riemann import pressure_function, star_state
from .engine import (
    CheckFailed,
    _call,
    _close,
    _distinct,
    _number,
    _passed,
    _plain,
    _refuse_shortcuts,
)

__all__ = [
    "check_acceleration",
    "check_pressure_function",
    "check_star_pressure",
    "check_time_step",
]


# Toro (2009), Table 4.1: the five standard Riemann problems, (left, right) as (rho, u, p)
_TORO_TESTS = (
    ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1)),
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4)),
    ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)),
    ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0)),
    ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950)),
)


def _pressure_branches(p: float, rho_k: float, p_k: float, gamma: float) -> tuple[float, float]:
    """Toro's f_K on the shock branch and on the rarefaction branch, both at p."""
    a_k, b_k = 2 / ((gamma + 1) * rho_k), (gamma - 1) / (gamma + 1) * p_k
    shock = (p - p_k) * math.sqrt(a_k / (p + b_k))
    c_k = math.sqrt(gamma * p_k / rho_k)
    rarefaction = 2 * c_k / (gamma - 1) * ((p / p_k) ** ((gamma - 1) / (2 * gamma)) - 1)
    return shock, rarefaction


def check_pressure_function(my_pressure_function: Callable[..., Any]) -> None:
    """Check ``my_pressure_function(p, rho_k, p_k, gamma)``: Toro's f_K(p) for one side.

    Tolerance 1e-9 relative; one float. The library's Riemann solver (``pressure_function``,
    ``star_state``, ``exact_riemann``) is refused.

    Parameters
    ----------
    my_pressure_function : callable
        The student's f_K for one trial pressure (a float).

    Raises
    ------
    CheckFailed
        At the first (p, state) where it differs, naming the slip: the sign flipped on a
        branch, the branches swapped, or (else) what that branch is made of.
    """
    _refuse_shortcuts(
        my_pressure_function,
        ("riemann.*", "shock_tube.*", "hydro.*"),
        "write the two branches of f_K yourself",
    )
    cases = [
        (p, rho_k, p_k, gamma)
        for rho_k, p_k in ((1.0, 1.0), (0.125, 0.1), (5.0, 460.0))
        for p in (0.01 * p_k, 0.3 * p_k, p_k, 3.0 * p_k, 50.0 * p_k)
        for gamma in (1.4, 5.0 / 3.0)
    ]
    for p, rho_k, p_k, gamma in cases:
        expected = pressure_function(p, (rho_k, 0.0, p_k), gamma=gamma)[0]
        call = f"{my_pressure_function.__name__}({p:g}, {rho_k:g}, {p_k:g}, {gamma:.4g})"
        got = _number(_call(my_pressure_function, p, rho_k, p_k, gamma), call, "one number, f_K(p)")
        if _close(got, expected) or (expected == 0.0 and got == 0.0):
            continue
        shock, rarefaction = _pressure_branches(p, rho_k, p_k, gamma)
        is_shock = p > p_k
        other = rarefaction if is_shock else shock
        branch = "shock, p > p_K" if is_shock else "rarefaction, p <= p_K"
        if _close(got, -expected):
            hint = "the sign is flipped on this branch: f_K(p) is negative for p < p_K, "
            hint += "positive for p > p_K"
        elif _close(got, other):
            hint = (
                "that is the other branch's formula: the shock formula is for p > p_K, the "
                "rarefaction formula for p <= p_K"
            )
        elif is_shock:
            hint = "the shock branch is (p - p_K) sqrt(A_K / (p + B_K)): check A_K and B_K"
            hint += ", A_K = 2/((gamma+1) rho_K), B_K = (gamma-1)/(gamma+1) p_K"
        else:
            hint = (
                "the rarefaction branch is 2 c_K/(gamma-1) ((p/p_K)^((gamma-1)/(2 gamma)) - 1): "
                "check c_K = sqrt(gamma p_K / rho_K) and the exponent"
            )
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(f"{call} returned {shown}; expected {wanted} ({branch}): {hint}")
    _passed(f"your f_K(p) matches on both branches in {len(cases)} cases.")


def _star_pressure(
    left: tuple[float, float, float],
    right: tuple[float, float, float],
    gamma: float,
    *,
    jump: float = 1.0,
    steps: int = 200,
    floor: bool = True,
) -> float:
    """p* by Newton from the mean pressure, the velocity term times ``jump`` (a slip if not 1).

    Each step is kept above 1e-3 p; with ``floor=False`` it is not, and the first step that
    takes p to 0 or below is returned as it is.
    """
    p = 0.5 * (left[2] + right[2])
    for _ in range(steps):
        f_l, d_l = pressure_function(p, (left[0], 0.0, left[2]), gamma=gamma)
        f_r, d_r = pressure_function(p, (right[0], 0.0, right[2]), gamma=gamma)
        new = p - (f_l + f_r + jump * (right[1] - left[1])) / (d_l + d_r)
        if not floor and not new > 0:
            return new
        new = max(new, 1e-3 * p)
        if abs(new - p) < 1e-14 * p:
            return new
        p = new
    return p


def check_star_pressure(my_star_pressure: Callable[..., Any]) -> None:
    """Check ``my_star_pressure(left, right, gamma)``: p* by Newton-Raphson on f(p) = 0.

    Tolerance 1e-6 relative; one float. The library's ``star_state``, ``exact_riemann`` and
    ``pressure_function`` are refused; the student's own f_K of exercise 1 is allowed.

    Parameters
    ----------
    my_star_pressure : callable
        The student's solver, for states (rho, u, p).

    Raises
    ------
    CheckFailed
        At the first of Toro's five tests where p* is off, naming the slip: one Newton step
        only, the velocity jump written u_L - u_R, the velocity jump left out, the starting
        guess returned, p let go to 0 or below (test 2, where p* = 0.0019: a NaN, a complex
        number or an error from the rarefaction branch's power of a negative p).
    """
    _refuse_shortcuts(
        my_star_pressure,
        ("riemann.*", "shock_tube.*", "hydro.*"),
        "write the Newton-Raphson iteration on f(p) yourself",
        ("your my_pressure_function of exercise 1",),
    )
    for k, (left, right) in enumerate(_TORO_TESTS, start=1):
        expected = star_state(left, right, gamma=1.4).p_star
        call = f"{my_star_pressure.__name__}(left, right, 1.4)"
        keep = ""
        if not _star_pressure(left, right, 1.4, floor=False) > 0:
            keep = (
                f"a Newton step takes p below 0 in Toro's test {k} (p* = {expected:.2g} is "
                "small): keep p > 0, for example p = max(p - f/f', 1e-3 p)"
            )
        raw = _call(
            my_star_pressure,
            left,
            right,
            1.4,
            shown="left, right, 1.4",
            slips={Exception: keep} if keep else None,
        )
        real = isinstance(raw, float | int | np.floating | np.integer)
        if keep and (isinstance(raw, complex | np.complexfloating) or (real and not raw > 0)):
            shown = _plain(raw)
            raise CheckFailed(f"{call} returned {shown}; expected p* = {expected:.8g}: {keep}")
        got = _number(raw, call, "one number, p*")
        if _close(got, expected, rel_tol=1e-6):
            continue
        slips = {
            "the velocity jump v_R - v_L is missing from f(p)": _star_pressure(
                left, right, 1.4, jump=0.0
            ),
            "the velocity jump has the wrong sign: the term is v_R - v_L": _star_pressure(
                left, right, 1.4, jump=-1.0
            ),
            "that is p after one Newton step: repeat the step until p stops changing": (
                _star_pressure(left, right, 1.4, steps=1)
            ),
            "that is the starting guess: iterate p <- p - f(p)/f'(p)": 0.5 * (left[2] + right[2]),
        }
        hint = next(
            (
                why
                for why, v in slips.items()
                if _close(got, v, rel_tol=1e-4) and not _close(v, expected, rel_tol=1e-6)
            ),
            "check f(p), its derivative and the stopping rule",
        )
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(
            f"{call} returned {shown} for Toro's test {k}; expected p* = {wanted}: {hint}"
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


def _acceleration(
    i: int,
    x: np.ndarray,
    rho: np.ndarray,
    p: np.ndarray,
    omega: np.ndarray,
    h: np.ndarray,
    m: Any,
    slip: str = "",
) -> float:
    """dv_i/dt of the grad-h momentum equation (no viscosity), or with one named slip."""
    r = x[i] - x
    power = 1 if slip == "1/h" else 2
    h_j = np.full_like(h, h[i]) if slip == "one h" else h
    f_i = (2 / 3) / h[i] ** power * M4.shape_derivative(np.abs(r) / h[i])
    f_j = (2 / 3) / h_j**power * M4.shape_derivative(np.abs(r) / h_j)
    om = np.ones_like(omega) if slip == "omega" else omega
    rho_power = 1 if slip == "rho" else 2
    mass = 1.0 if slip == "mass" else m
    terms = mass * (p[i] / (om[i] * rho[i] ** rho_power) * f_i + p / (om * rho**rho_power) * f_j)
    value = -float(np.sum(terms * np.sign(r)))
    return -value if slip == "sign" else value


_ACCELERATION_SLIPS = {
    "omega": "the 1/Omega of the grad-h terms is missing (P_i / (Omega_i rho_i^2))",
    "one h": "one h for both kernel gradients: the P_i term uses h_i, the P_j term h_j",
    "1/h": "dW/dr = (2/3) w'(q) / h^2 in 1D: a 1/h is missing (1/h instead of 1/h^2)",
    "sign": "the sign is flipped: r_ij = x_i - x_j, and dv_i/dt = -sum_j ...",
    "rho": "P/rho appears where P/rho^2 belongs",
    "mass": "the mass m_j is missing from the sum",
}


def check_acceleration(my_acceleration: Callable[..., Any]) -> None:
    """Check ``my_acceleration(i, x, rho, p, omega, h, m)``: dv_i/dt from the pressure forces.

    Tolerance 1e-8 relative; one float (the sum over j). The library's SPH derivatives
    (``sph_lib.hydro``) are refused; ``sph.M4`` (its shape_derivative) is allowed.

    Parameters
    ----------
    my_acceleration : callable
        The student's momentum equation for particle ``i`` (grad-h form, no viscosity).

    Raises
    ------
    CheckFailed
        At the first particle where it differs, naming the slip: 1/Omega missing, one h for
        both gradients, 1/h for 1/h^2, the sign, P/rho for P/rho^2, m_j missing.
    """
    _refuse_shortcuts(
        my_acceleration,
        ("hydro.*", "shock_tube.*", "density.*", "interpolation.*", "pairs.*"),
        "write the sum over j of the momentum equation yourself",
        ("sph.M4 (its shape_derivative)",),
    )
    x, m, state = _tube_state()
    inside = np.flatnonzero(np.abs(x) < 0.3)
    for i in inside[:: max(1, inside.size // 12)]:
        expected = float(state.dvdt[i])
        call = f"{my_acceleration.__name__}({int(i)}, x, rho, p, omega, h, m)"
        args = (x.copy(), state.rho.copy(), state.p.copy(), state.omega.copy(), state.h.copy())
        result = _call(my_acceleration, int(i), *args, m, shown=f"{int(i)}, x, rho, p, omega, h, m")
        got = _number(result, call, "one number, dv_i/dt (the sum over j, not its terms)")
        if _close(got, expected, rel_tol=1e-8):
            continue
        hint = next(
            (
                why
                for slip, why in _ACCELERATION_SLIPS.items()
                if _close(got, _acceleration(int(i), x, *args[1:], m, slip), rel_tol=1e-8)
            ),
            "check each factor of equation (12.4) against the text",
        )
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(f"{call} returned {shown}; expected {wanted}: {hint}")
    _passed("your momentum equation matches the library's on 12 particles of a disordered tube.")


def _time_step(
    x: np.ndarray, v: np.ndarray, c: np.ndarray, h: np.ndarray, courant: float, slip: str = ""
) -> float:
    """The Courant time step of 11's exercise 4, or with one named slip."""
    r = x[:, None] - x[None, :]
    reach = (1.0 if slip == "reach h" else 2.0) * h[:, None]
    near = (np.abs(r) < reach) & ~np.eye(x.size, dtype=bool)
    approach = (v[:, None] - v[None, :]) * np.sign(r)
    term = {
        "abs": 2 * np.abs(approach),
        "beta 1": np.maximum(0.0, -approach),
        "no term": 0.0 * approach,
    }.get(slip, 2 * np.maximum(0.0, -approach))
    sound = c[:, None] + 0.0 * r if slip == "c_a only" else np.maximum(c[:, None], c[None, :])
    pair = np.where(near, sound + term, -np.inf)
    vsig = np.maximum(c, pair.max(axis=1))
    if slip == "sound only":
        vsig = c
    if slip == "global":
        return courant * float(np.min(h) / np.max(vsig))
    return (1.0 if slip == "no courant" else courant) * float(np.min(h / vsig))


_TIME_STEP_SLIPS = {
    "sound only": "that is C min h_a / c_a: v_sig,a also takes the neighbours' sound speeds and "
    "the approach term",
    "no term": "the approach term 2 max(0, -v_ab.r_ab) is missing from v_sig",
    "c_a only": "max(c_a, c_b) is the larger of the pair's sound speeds, not c_a alone",
    "abs": "|v_ab.r_ab| counts receding pairs too: only approaching pairs add, max(0, -v_ab.r_ab)",
    "beta 1": "the approach term has the factor beta = 2 (2 max(0, -v_ab.r_ab)), not 1",
    "reach h": "the neighbours are those within 2 h_a, the kernel's support, not h_a",
    "global": "that is C min(h) / max(v_sig): take the min over particles of h_a / v_sig,a",
    "no courant": "the Courant factor C is missing",
}


def check_time_step(my_time_step: Callable[..., Any]) -> None:
    """Check ``my_time_step(x, v, c, h, courant)``: the Courant time step of the shock tube.

    Tolerance 1e-9 relative; one float. The library's ``courant_time_step`` (``sph_lib.hydro``)
    is refused.

    Parameters
    ----------
    my_time_step : callable
        The student's dt for sorted positions, velocities, sound speeds and h.

    Raises
    ------
    CheckFailed
        At the first configuration where dt differs, naming the slip: no signal velocity,
        c_a alone, |v.r|, beta = 1, the reach h, a global min/max, C forgotten.
    """
    _refuse_shortcuts(
        my_time_step,
        ("hydro.*", "shock_tube.*"),
        "write the signal velocities and the minimum yourself",
    )
    rng = np.random.default_rng(11)
    for trial in range(6):
        n = 40
        x = np.sort(rng.uniform(0.0, 1.0, n))
        v = rng.normal(0.0, 1.0, n) * (trial > 0)
        c = rng.uniform(0.5, 2.0, n)
        h = rng.uniform(0.02, 0.06, n)
        expected = courant_time_step(x, v, c, h, courant=0.3)
        call = f"{my_time_step.__name__}(x, v, c, h, 0.3)"
        got = _number(
            _call(
                my_time_step, x.copy(), v.copy(), c.copy(), h.copy(), 0.3, shown="x, v, c, h, 0.3"
            ),
            call,
            "one number, dt",
        )
        if _close(got, expected):
            continue
        hint = next(
            (
                why
                for slip, why in _TIME_STEP_SLIPS.items()
                if _close(got, _time_step(x, v, c, h, 0.3, slip))
                and not _close(_time_step(x, v, c, h, 0.3, slip), expected)
            ),
            "dt = C min_a h_a / v_sig,a: check v_sig,a against equation (12.8)",
        )
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(
            f"{call} returned {shown} for "
            f"{'particles at rest' if trial == 0 else 'moving particles'}; expected {wanted}: "
            f"{hint}"
        )
    _passed("your Courant time step matches in 6 configurations, at rest and moving.")
