"""The checks of lesson 06 (fixing the edges: mirrors and Shepard)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ...density import density, shepard_density
from ...kernels import M4
from ...particles import (
    jittered_positions,
    smoothing_length,
    uniform_positions,
)
from .engine import (
    _DENSITY_SUMS,
    CheckFailed,
    _as_float_array,
    _call,
    _compare,
    _order_slip,
    _passed,
    _refuse_shortcuts,
    _shape_message,
)

__all__ = ["check_mirror_density", "check_shepard"]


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
    _refuse_shortcuts(
        my_mirror_density,
        _DENSITY_SUMS,
        "build the ghosts and sum over particles and ghosts yourself",
        ("sph.cubic_spline", "sph.M4", "a density sum of your own, defined in this notebook"),
    )
    for x, eta in cases:
        h = smoothing_length(x, eta)
        call = f"{my_mirror_density.__name__}(<{x.size} positions>, {h:.6g})"
        result = _call(my_mirror_density, x.copy(), h, shown=f"<{x.size} positions>, {h:.6g}")
        got = _as_float_array(my_mirror_density, result, call)
        expected = density(x, h, boundary="mirror")
        if got.shape != expected.shape:
            raise CheckFailed(
                _shape_message(call, got.shape, expected.shape)
                + ": one density per real particle in the order of x (the ghosts are "
                "neighbours, not particles)"
            )
        if np.allclose(got, expected, rtol=1e-9, atol=0.0):
            continue
        order = _order_slip(got, expected, x, 1e-9)
        if order:
            raise CheckFailed(f"{call}: {order}")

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
            "ghosts at 1 - x_i reflect x_i in the middle of the box: the image of x_i in the "
            "wall x = 0 is -x_i, in the wall x = 1 it is 2 - x_i": _summed_with(x, h, 1 - x),
            "the ghosts at the wall x = 1 are at 1 - x_i; the image of x_i in x = 1 is "
            "2 - x_i": _summed_with(x, h, np.r_[-near_0, 1 - near_1]),
            "the ghosts at the wall x = 0 are at 1 - x_i; the image of x_i in x = 0 is "
            "-x_i": _summed_with(x, h, np.r_[1 - near_0, 2 - near_1]),
        }
        for why, value in slips.items():
            if np.allclose(got, value, rtol=1e-9, atol=0.0):
                raise CheckFailed(f"{call}: {why}")
        _compare(call, got, expected, x, "x")
    _passed(f"your density with mirror ghosts matches on {len(cases)} particle sets (1e-9).")


def _shepard_slips(
    x: np.ndarray,
    h: float,
    volumes: np.ndarray,
    rho: np.ndarray,
    kernel_sum: np.ndarray,
    self_w: float,
) -> dict[str, np.ndarray]:
    """The common wrong Shepard densities, by the slip that makes each."""
    return {
        "the volume is taken at i: the denominator is sum_j V_j W_ij, with each "
        "neighbour's own V_j inside the sum": 1.0 / volumes,
        "that uses one mean volume for every particle; use each neighbour's V_j": np.full(
            x.size, 1.0 / np.mean(volumes)
        ),
        "the j = i term is missing from both sums (a particle is its own neighbour)": (rho - self_w)
        / (kernel_sum - volumes * self_w),
        "the denominator needs the volumes: sum_j V_j W_ij, not sum_j W_ij": rho / rho,
        "the fraction is upside down: sum_j m_j W_ij goes on top": kernel_sum / rho,
        "that is the plain density of equation (1): divide it by sum_j V_j W_ij": rho,
        "the volumes argument was ignored (you used V_j = 1/rho_j)": shepard_density(x, h),
    }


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
    _refuse_shortcuts(
        my_shepard,
        _DENSITY_SUMS,
        "write both sums over j yourself",
        ("sph.cubic_spline", "sph.M4"),
    )
    for x, h, volumes in cases:
        call = f"{my_shepard.__name__}(<{x.size} positions>, {h:.6g}, <{x.size} volumes>)"
        result = _call(
            my_shepard, x.copy(), h, volumes.copy(), shown=call[call.index("(") + 1 : -1]
        )
        got = _as_float_array(my_shepard, result, call, shape=x.shape)
        expected = shepard_density(x, h, volumes=volumes)
        if np.allclose(got, expected, rtol=1e-9, atol=0.0):
            continue
        order = _order_slip(got, expected, x, 1e-9)
        if order:
            raise CheckFailed(f"{call}: {order}")
        rho = density(x, h)
        kernel_sum = density(x, h, m=volumes)
        self_w = float(M4(0.0, h))
        with np.errstate(all="ignore"):  # a slip's formula may divide by 0: it then matches nothing
            slips = _shepard_slips(x, h, volumes, rho, kernel_sum, self_w)
        for why, value in slips.items():
            if got.shape == value.shape and np.allclose(got, value, rtol=1e-9, atol=0.0):
                if not np.allclose(value, expected, rtol=1e-9, atol=0.0):
                    raise CheckFailed(f"{call}: {why}")
        _compare(call, got, expected, x, "x")
    _passed(
        f"your Shepard density matches sum_j W_ij / sum_j V_j W_ij on {len(cases)} sets (1e-9)."
    )
