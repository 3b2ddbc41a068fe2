"""The checks of lesson 16 (self-gravity, the Jeans instability and the cold collapse)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ...gravity import self_gravity
from ...hydro.jeans import fit_growth_rate
from .engine import (
    CheckFailed,
    _as_float_array,
    _call,
    _compare,
    _distinct,
    _number,
    _order_slip,
    _passed,
    _refuse_shortcuts,
)

__all__ = ["check_gravity_step", "check_growth_fit", "check_sheet_gravity"]

_GRAVITY = ("gravity.*", "hydro.*", "hydro.jeans.*", "hydro.integrator.*")
_HYDRO = ("hydro.*", "hydro.jeans.*", "hydro.integrator.*")


def _box_gravity(x: np.ndarray, m: np.ndarray, G: float, L: float, half: float) -> np.ndarray:
    """-4 pi G [M(<x) - rho0 (x - x_cm) - M/2] with ``half`` of m_i counted in M(<x_i)."""
    order = np.argsort(x, kind="stable")
    cumulative = np.empty_like(x)
    cumulative[order] = np.cumsum(m[order]) - (1.0 - half) * m[order]
    total = float(np.sum(m))
    centre = float(np.dot(m, x)) / total
    return -4.0 * math.pi * G * (cumulative - total / L * (x - centre) - 0.5 * total)


def check_sheet_gravity(my_sheet_gravity: Callable[[Any, Any, float, float], Any]) -> None:
    """Check ``my_sheet_gravity(x, m, G, L)``: the pull on every sheet in the periodic box [0, L).

    Equation (16.4): :math:`g_i = -4 \\pi G [M(<x_i) - \\rho_0 (x_i - x_{\\rm cm}) - M/2]`,
    half of :math:`m_i` in :math:`M(<x_i)`, :math:`\\rho_0 = M / L`. Compared with
    ``self_gravity(x, m=m, G=G, box=(0, L))`` to 1e-9 relative (of the largest pull) on six
    sets of unequal sheets in random order. Notebook 14, exercise 1.

    Parameters
    ----------
    my_sheet_gravity : callable
        The student's function.

    Raises
    ------
    CheckFailed
        Naming the first set where it differs and the slip when it is a common one: half of
        m_i not included (none or all of it), the mean density not subtracted (the isolated
        sheets' 2 pi G (M_right - M_left)), x_cm left out, the sign, 2 pi G for 4 pi G.
    """
    _refuse_shortcuts(
        my_sheet_gravity,
        _GRAVITY,
        "sort the sheets and build the cumulative mass yourself",
        ("np.argsort", "np.cumsum"),
    )
    rng = np.random.default_rng(14)
    cases = []
    for k in range(6):
        n = int(rng.integers(8, 60))
        L = (1.0, 2.5, 1.0, 0.7, 3.0, 1.0)[k]
        x = rng.random(n) * L
        m = rng.uniform(0.5, 2.0, n) if k % 2 else np.full(n, L / n)
        cases.append((x, m, (1.0, 0.5, 2.0, 1.0, 1.0 / (4 * math.pi), 1.0)[k], L))
    for x, m, G, L in cases:
        shown = f"<{x.size} positions>, <{x.size} masses>, {G:.6g}, {L:g}"
        call = f"{my_sheet_gravity.__name__}({shown})"
        got = _as_float_array(
            my_sheet_gravity,
            _call(my_sheet_gravity, x.copy(), m.copy(), G, L, shown=shown),
            call,
            (x.size,),
        )
        expected = self_gravity(x, m=m, G=G, box=(0.0, L))
        scale = float(np.max(np.abs(expected)))
        if np.allclose(got, expected, rtol=0.0, atol=1e-9 * scale):
            continue
        order = _order_slip(got, expected, x, 1e-9)
        if order:
            raise CheckFailed(f"{call}: {order}")
        isolated = self_gravity(x, m=m, G=G)
        total = float(np.sum(m))
        slips = {
            f"G is not used: that is the answer for G = 1 (this case has G = {G:.6g})": expected
            / G,
            "m_i itself is left out of M(<x_i): count half of the sheet's own mass (the sheet "
            "pulls as much to its left as to its right)": _box_gravity(x, m, G, L, 0.0),
            "all of m_i is counted in M(<x_i): count only half of the sheet's own "
            "mass": _box_gravity(x, m, G, L, 1.0),
            "that is the isolated sheets' 2 pi G (M_right - M_left): in the box the mean "
            "density is subtracted (the term rho0 (x_i - x_cm))": isolated,
            "x_cm is left out: the term is rho0 (x_i - x_cm), with x_cm the centre of mass": -4.0
            * math.pi
            * G
            * (
                _box_gravity(x, m, G, L, 0.5) / (-4.0 * math.pi * G)
                - total / L * float(np.dot(m, x)) / total
            ),
            "the sign is flipped: gravity pulls towards the mass, so g_i > 0 where more "
            "mass lies to the right": -expected,
            "2 pi G where 4 pi G belongs (or the M/2 form with the 2 pi G of one sheet): "
            "g is twice what came back": 0.5 * expected,
            "4 pi G where 2 pi G belongs: g is half what came back": 2.0 * expected,
        }
        for why, value in slips.items():
            if np.allclose(got, value, rtol=0.0, atol=1e-9 * scale):
                raise CheckFailed(f"{call}: {why}")
        _compare(call, got, expected, x, "x", rtol=1e-9, atol=1e-9 * scale)
    _passed(f"your sheet gravity matches the library on {len(cases)} sets of sheets (1e-9).")


def _mode_history(seed: int) -> tuple[np.ndarray, np.ndarray, float, tuple[float, float], float]:
    """Positions (times, n) of a growing plus a decaying mode, and the window to fit."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(32, 80))
    L = 1.0
    k = 2.0 * math.pi / L
    gamma = float(rng.uniform(1.0, 3.0))
    times = np.linspace(0.0, 4.0 / gamma, int(rng.integers(30, 60)))
    q = (np.arange(n) + 0.5) * L / n
    amplitude = 1e-4 * (0.5 * np.exp(gamma * times) + 0.5 * np.exp(-gamma * times))
    amplitude = amplitude * (1 + 0.02 * np.sin(7.0 * times))  # not a pure exponential
    amplitude = -amplitude if seed % 2 else amplitude  # a mode started with A < 0: delta_k < 0
    x = q[None, :] - (amplitude[:, None] / k) * np.sin(k * q)[None, :]
    return times, rng.permutation(x.T).T, k, (1.0 / gamma, 4.0 / gamma), gamma


def _amplitude(x: np.ndarray, k: float, what: str = "cos") -> np.ndarray:
    f = np.cos if what == "cos" else np.sin
    return 2.0 / x.shape[1] * np.sum(f(k * x), axis=1)


def check_growth_fit(my_growth_rate: Callable[[Any, Any, float, Any], Any]) -> None:
    """Check ``my_growth_rate(times, x, k, window)``: gamma from the Fourier amplitude.

    :math:`\\delta_k(t) = (2/N) \\sum_i \\cos k x_i(t)` (equation (16.8)) at every time
    (``x`` has shape (times, N)), then the least-squares slope of :math:`\\ln|\\delta_k|`
    against t over the times in ``window`` = (t0, t1), ends included. Compared with the
    library's fit to 1e-9 relative on four runs of a growing plus a decaying mode (so that
    a fit over the wrong window is off), two of them started with A < 0 (delta_k < 0, so
    that ln without the absolute value fails). Notebook 14, exercise 2.

    Parameters
    ----------
    my_growth_rate : callable
        The student's function.

    Raises
    ------
    CheckFailed
        Naming the slip when it is a common one: the fit over all times, log10 for ln, the
        slope of delta itself, sin for cos, the reciprocal of the rate.
    """
    _refuse_shortcuts(
        my_growth_rate,
        _HYDRO,
        "compute delta_k at each time and fit the line to ln|delta_k| yourself",
        ("np.polyfit",),
    )
    for seed in range(4):
        times, x, k, window, _ = _mode_history(100 + seed)
        shown = (
            f"<{times.size} times>, <positions {x.shape}>, {k:.6g}, ({window[0]:.4g}, "
            f"{window[1]:.4g})"
        )
        call = f"{my_growth_rate.__name__}({shown})"
        got = _number(
            _call(my_growth_rate, times.copy(), x.copy(), k, window, shown=shown),
            call,
            "one growth rate",
        )
        delta = _amplitude(x, k)
        expected = fit_growth_rate(times, delta, window)
        if math.isclose(got, expected, rel_tol=1e-9):
            continue
        log_delta = np.log(np.abs(delta))
        inside = (times >= window[0]) & (times <= window[1])
        slips = {
            "that is the fit over all times: fit only over the window, where the growing "
            "mode has taken over": float(np.polyfit(times, log_delta, 1)[0]),
            "log10 was used: the growth rate is the slope of the natural log, ln|delta|": expected
            / math.log(10.0),
            "that is the slope of delta itself: fit a line to ln|delta| (the growth is "
            "exponential)": float(np.polyfit(times[inside], delta[inside], 1)[0]),
            "that is the growth time 1/gamma: return the rate gamma": 1.0 / expected,
            "the window's ends are left out: include t0 and t1 (t0 <= t <= t1)": float(
                np.polyfit(
                    *(a[(times > window[0]) & (times < window[1])] for a in (times, log_delta)), 1
                )[0]
            ),
        }
        for why, value in slips.items():
            if math.isclose(got, value, rel_tol=1e-6):
                raise CheckFailed(f"{call}: {why}")
        if not math.isfinite(got):
            raise CheckFailed(
                f"{call} returned {got}: take ln of |delta_k|, its absolute value: delta_k is "
                "negative in this run (a mode started with A < 0)"
            )
        shown_got, wanted = _distinct(got, expected)
        raise CheckFailed(f"{call} returned {shown_got}; expected {wanted}")
    _passed("your growth-rate fit matches the library on 4 runs (1e-9).")


def _kick_drift_kick(
    x: np.ndarray, v: np.ndarray, m: np.ndarray, G: float, L: float, dt: float, order: str
) -> tuple[np.ndarray, np.ndarray]:
    """One step of the sheets in ``order``: "kdk" (the exercise) or a named slip."""

    def g(p: np.ndarray) -> np.ndarray:
        pull = self_gravity(np.mod(p, L), m=m, G=G, box=(0.0, L))
        return -pull if order == "minus g" else pull

    if order in ("kdk", "minus g"):
        v_half = v + 0.5 * dt * g(x)
        x_new = np.mod(x + dt * v_half, L)
        return x_new, v_half + 0.5 * dt * g(x_new)
    if order == "dkd":
        x_half = x + 0.5 * dt * v
        v_new = v + dt * g(x_half)
        return np.mod(x_half + 0.5 * dt * v_new, L), v_new
    if order == "old kick":
        a = g(x)
        v_half = v + 0.5 * dt * a
        return np.mod(x + dt * v_half, L), v_half + 0.5 * dt * a
    if order == "symplectic euler":
        v_new = v + dt * g(x)
        return np.mod(x + dt * v_new, L), v_new
    if order == "euler":
        return np.mod(x + dt * v, L), v + dt * g(x)
    v_half = v + 0.5 * dt * g(x)  # "no wrap"
    x_new = x + dt * v_half
    return x_new, v_half + 0.5 * dt * g(np.mod(x_new, L))


def check_gravity_step(my_step: Callable[..., Any]) -> None:
    """Check ``my_step(x, v, m, G, L, dt)``: one kick-drift-kick step of sheets under gravity.

    Equation (9) of lesson 16: kick with g(x) for dt/2, drift for dt (positions wrapped into
    [0, L)), kick with the new g for dt/2; returns (x, v). Compared with the same step built on
    ``self_gravity`` (allowed here, as is the student's own ``my_sheet_gravity``) to 1e-10
    of the largest value, on four sets of moving sheets. Notebook 14, exercise 3.

    Parameters
    ----------
    my_step : callable
        The student's function.

    Raises
    ------
    CheckFailed
        Naming the slip when it is a common one: drift before kick, both kicks with the old
        g, a full kick then a drift (symplectic Euler), explicit Euler, positions not
        wrapped into the box.
    """
    _refuse_shortcuts(
        my_step,
        _HYDRO,
        "write the kick, the drift and the kick yourself",
        ("sph.self_gravity", "your my_sheet_gravity"),
    )
    rng = np.random.default_rng(41)
    for k in range(4):
        n = int(rng.integers(16, 50))
        L = (1.0, 2.0, 1.0, 1.5)[k]
        x = np.sort(rng.random(n)) * L
        x[-1] = L * (1 - 1e-3)  # one sheet drifts through the wall
        v = rng.normal(0.0, 0.3, n)
        v[-1] = 0.5
        m = np.full(n, L / n) if k % 2 == 0 else rng.uniform(0.5, 1.5, n) / n
        G, dt = (1.0, 0.5, 2.0, 1.0)[k], (0.05, 0.1, 0.03, 0.08)[k]
        shown = f"<{n} positions>, <{n} velocities>, <{n} masses>, {G:g}, {L:g}, {dt:g}"
        call = f"{my_step.__name__}({shown})"
        result = _call(my_step, x.copy(), v.copy(), m.copy(), G, L, dt, shown=shown)
        if not isinstance(result, tuple | list) or len(result) != 2:
            raise CheckFailed(f"{call} must return two arrays, (x, v)")
        got_x = _as_float_array(my_step, result[0], call + ", x,", (n,))
        got_v = _as_float_array(my_step, result[1], call + ", v,", (n,))
        want_x, want_v = _kick_drift_kick(x, v, m, G, L, dt, "kdk")
        scale_x, scale_v = L, float(np.max(np.abs(want_v)))

        def same(a: np.ndarray, b: np.ndarray, scale: float) -> bool:
            return bool(np.allclose(a, b, rtol=0.0, atol=1e-10 * scale))

        if same(got_x, want_x, scale_x) and same(got_v, want_v, scale_v):
            continue
        slips = {
            "dkd": "drift before kick: this step is kick (dt/2), drift (dt), kick (dt/2), "
            "with g at the start and at the new positions",
            "old kick": "both kicks used g at the old positions: the second kick needs g at "
            "the new positions",
            "symplectic euler": "a full kick then a drift: kick by dt/2 only, drift, then "
            "kick by dt/2 with the new g",
            "euler": "explicit Euler (x and v both from the old state): kick, drift, kick",
            "no wrap": "the positions are not wrapped into the box: x mod L after the drift",
        }
        for order, why in slips.items():
            sx, sv = _kick_drift_kick(x, v, m, G, L, dt, order)
            if same(got_x, sx, scale_x) and same(got_v, sv, scale_v):
                raise CheckFailed(f"{call}: {why}")
        sx, sv = _kick_drift_kick(x, v, m, G, L, dt, "minus g")
        if same(got_x, sx, scale_x) and same(got_v, sv, scale_v):
            raise CheckFailed(
                f"{call}: the kicks go the wrong way: gravity pulls towards the mass, v += g dt/2 "
                "with g of (4), not -g"
            )
        if same(got_x, want_v, scale_v) and same(got_v, want_x, scale_x):
            raise CheckFailed(f"{call} returned (v, x): return (x, v), in that order")
        _compare(call + ", x", got_x, want_x, x, "x", rtol=0.0, atol=1e-10 * scale_x)
        _compare(call + ", v", got_v, want_v, x, "x", rtol=0.0, atol=1e-10 * scale_v)
    _passed("your kick-drift-kick step matches on 4 sets of moving sheets (1e-10).")
