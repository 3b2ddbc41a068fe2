"""The checks of lesson 13 (the Sod shock tube): the L1 error, by hand."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ...hydro import run_shock_tube
from ...riemann import exact_riemann
from .engine import CheckFailed, _call, _close, _distinct, _number, _passed, _refuse_shortcuts

__all__ = ["check_particle_l1", "check_volume_l1"]

_SOD = ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1))
_WINDOW = 0.4


def _cases() -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float, str]]:
    """(x, values, exact values, rho, m, name): Sod at t = 0.2 and a lopsided made-up field."""
    run = run_shock_tube(*_SOD, n_left=80, t_end=0.2)
    ex = exact_riemann(run.x, 0.2, *_SOD)
    rng = np.random.default_rng(12)
    x = np.sort(rng.uniform(-0.5, 0.5, 40))
    rho = rng.uniform(0.2, 2.0, 40)
    values = np.where(x > 0.3, 5.0, 0.0) + rng.normal(0.0, 0.1, 40)
    return [
        (run.x, run.rho, ex.rho, run.rho, float(run.final.m), "Sod density, 90 particles"),
        (run.x, run.v, ex.v, run.rho, float(run.final.m), "Sod velocity, 90 particles"),
        (x, values, np.zeros(40), rho, 0.01, "40 random particles, error 5 beyond x = 0.3"),
    ]


def _particle(x, a, e):
    inside = np.abs(x) < _WINDOW
    return float(np.mean(np.abs(a[inside] - e[inside])))


def _volume(x, a, e, rho, m):
    inside = np.abs(x) < _WINDOW
    v = m / rho[inside]
    return float(np.sum(v * np.abs(a[inside] - e[inside])) / np.sum(v))


def _slip(got: float, x, a, e, rho, m, volume: bool) -> str:
    inside = np.abs(x) < _WINDOW
    d = a - e
    if _close(got, float(np.mean(np.abs(d))) if not volume else _volume(x * 0, a, e, rho, m)):
        return "that is the mean over every particle: keep only -0.4 < x < 0.4"
    if _close(got, abs(float(np.mean(d[inside])))) or _close(got, float(np.mean(d[inside]))):
        return "take |A_a - A(x_a)| before the mean, or errors of both signs cancel"
    if _close(got, float(np.sum(np.abs(d[inside])) / x.size)):
        return "divide by the N_w particles in the window, not by all N"
    if volume:
        if _close(got, _particle(x, a, e)):
            return "that is the mean over particles (1): weight each by its volume V_a = m/rho_a"
        w = rho[inside] / m
        if _close(got, float(np.sum(w * np.abs(d[inside])) / np.sum(w))):
            return "the weight is the volume m/rho_a, not the density rho_a/m"
        weighted = float(np.sum(m / rho[inside] * np.abs(d[inside])))
        if _close(got, weighted):
            return "divide by the window's total volume, the sum of V_a"
        if _close(got, weighted / float(np.sum(m / rho))):
            return "the denominator is the sum of V_a over the window, not over every particle"
        if _close(got, weighted / int(inside.sum())) or _close(got, weighted / (2 * _WINDOW)):
            return "the denominator is the window's total volume, the sum of its V_a"
        return (
            "equation (2): V_a |A_a - A(x_a)| summed over the window, over the window's sum of V_a"
        )
    d_in = np.abs(d[inside])
    if _close(got, float(np.max(d_in))):
        return "that is the largest error, not the mean: (1) is the mean of |A_a - A(x_a)|"
    if _close(got, float(np.sqrt(np.mean(d_in**2)))):
        return "that is the rms error, not the mean of |A_a - A(x_a)|"
    one_sided = x < _WINDOW
    if _close(got, float(np.mean(np.abs(d[one_sided])))):
        return "the window is -0.4 < x < 0.4, both ends: |x_a| < 0.4"
    return "equation (1): the window -0.4 < x < 0.4, |A_a - A(x_a)|, then the mean"


def _check(function: Callable[..., Any], volume: bool) -> None:
    for x, a, e, rho, m, name in _cases():
        args = (x, a, e, rho, m) if volume else (x, a, e)
        call = f"{function.__name__}(...) on {name}"
        got = _number(_call(function, *args, shown=call), call, "one number, the L1 error")
        expected = _volume(x, a, e, rho, m) if volume else _particle(x, a, e)
        if not _close(got, expected):
            shown, wanted = _distinct(got, expected)
            hint = _slip(got, x, a, e, rho, m, volume)
            raise CheckFailed(f"{call} returned {shown}; expected {wanted}: {hint}")


def check_particle_l1(my_particle_l1: Callable[..., Any]) -> None:
    """Check ``my_particle_l1(x, values, exact_values)``: equation (1) of lesson 13.

    The mean of ``|values - exact_values|`` over the particles with ``|x| < 0.4``; one float,
    to 1e-9 relative, on the Sod tube at t = 0.2 and on a made-up field. ``l1_errors`` is
    refused.

    Parameters
    ----------
    my_particle_l1 : callable
        The student's function.

    Raises
    ------
    CheckFailed
        At the first case that differs, naming the slip: no window, no absolute value,
        divided by all N.
    """
    _refuse_shortcuts(
        my_particle_l1,
        ("l1_errors", "hydro.*", "shock_tube.*"),
        "write the mean of |A_a - A(x_a)| yourself",
    )
    _check(my_particle_l1, volume=False)
    _passed("your particle-mean L1 (1) matches on the Sod tube and on a made-up field.")


def check_volume_l1(my_volume_l1: Callable[..., Any]) -> None:
    """Check ``my_volume_l1(x, values, exact_values, rho, m)``: equation (2) of lesson 13.

    The mean of ``|values - exact_values|`` weighted by ``m / rho`` over ``|x| < 0.4``; one
    float, to 1e-9 relative. ``l1_errors`` is refused.

    Parameters
    ----------
    my_volume_l1 : callable
        The student's function.

    Raises
    ------
    CheckFailed
        At the first case that differs, naming the slip: the particle mean, weights rho
        instead of 1/rho, not divided by the total volume, no window.
    """
    _refuse_shortcuts(
        my_volume_l1,
        ("l1_errors", "hydro.*", "shock_tube.*"),
        "write the volume-weighted mean yourself",
    )
    _check(my_volume_l1, volume=True)
    _passed("your volume-weighted L1 (2) matches on the Sod tube and on a made-up field.")
