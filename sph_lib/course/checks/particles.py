"""The checks of lesson 01 (particles and the smoothing length)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ...particles import (
    smoothing_length,
    uniform_positions,
)
from .engine import (
    CheckFailed,
    _as_float_array,
    _call,
    _close,
    _distinct,
    _number,
    _passed,
    _random_positions,
    _refuse_shortcuts,
    _short,
)

__all__ = ["check_positions", "check_smoothing_length"]


def check_positions(my_positions: Callable[[int], Any]) -> None:
    """Check ``my_positions(n)``: n evenly spaced positions in (0, 1), spacing 1/n, ascending.

    The library's particle placers (``sph.uniform_positions`` and the like) are refused: the
    exercise is to write the formula.

    Parameters
    ----------
    my_positions : callable
        The student's function of n.

    Raises
    ------
    CheckFailed
        If it returns the wrong number of positions, wrong values or another order.
    """
    _refuse_shortcuts(my_positions, ("particles.*",), "write the formula (i + 1/2)/n yourself")
    sizes = (2, 3, 7, 10, 100, 1001)
    for n in sizes:
        call = f"{my_positions.__name__}({n})"
        got = _as_float_array(my_positions, _call(my_positions, n), call, shape=(n,))
        expected = (np.arange(n) + 0.5) / n
        if got[0] <= 0.0 or got[-1] >= 1.0:
            raise CheckFailed(
                f"{call} puts a particle at {got[0]:.6g} and one at {got[-1]:.6g}: "
                "they must lie strictly inside (0, 1)"
            )
        if np.allclose(np.sort(got), expected, rtol=1e-12, atol=0) and not np.allclose(
            got, expected, rtol=1e-12, atol=0
        ):
            raise CheckFailed(
                f"{call} returns the right positions in another order: particle i = 0 first, "
                "at 1/(2n), ascending"
            )
        bad = np.flatnonzero(~np.isclose(got, expected, rtol=1e-12, atol=0))
        if bad.size:
            k = int(bad[0])
            raise CheckFailed(
                f"{call}: position {k} is {got[k]:.10g}; expected (k + 1/2)/n = "
                f"{expected[k]:.10g} (spacing 1/n, so that the interior density is n)"
            )
    _passed(f"the positions are (i + 1/2)/n for n = {', '.join(map(str, sizes))}.")


def check_smoothing_length(my_smoothing_length: Callable[[Any, float], Any]) -> None:
    """Check ``my_smoothing_length(x, eta)`` against eta * MEAN_i MIN_j |x_i - x_j|.

    Tolerance 1e-9 relative; the answer is one float (see :func:`_number`). The library's
    ``sph.smoothing_length`` and ``sph.nearest_neighbour_distances`` are refused.

    Parameters
    ----------
    my_smoothing_length : callable
        The student's function of positions and eta.

    Raises
    ------
    CheckFailed
        If a value differs from the library's by more than 1e-9 relative, naming the common
        slips (eta/n, j = i included, the right-hand gap only, one h per particle).
    """
    _refuse_shortcuts(
        my_smoothing_length,
        ("particles.*", "neighbours.*"),
        "compute each particle's nearest-neighbour distance yourself",
    )
    rng = np.random.default_rng(2022)
    cases = [(uniform_positions(10), 1.2), (uniform_positions(100), 1.0)]
    cases += [
        (_random_positions(rng, int(rng.integers(2, 60))), float(rng.uniform(0.5, 3)))
        for _ in range(20)
    ]
    for x, eta in cases:
        call = f"{my_smoothing_length.__name__}({_short(x)}, {eta:.4g})"
        result = _call(my_smoothing_length, x.copy(), eta)
        expected = smoothing_length(x, eta)
        if np.ndim(result) == 1 and np.size(result) == x.size and x.size > 1:
            raise CheckFailed(
                f"{call} returned {x.size} values, one per particle; h is one number: eta "
                "times the MEAN over i of each particle's nearest-neighbour distance"
            )
        got = _number(result, call, "one number, h")
        if _close(got, expected):
            continue
        slips = {
            "that is eta times the lattice spacing 1/n: compute the mean nearest-neighbour "
            "distance of the x you are given (disorder changes it)": eta / x.size,
            "that is eta times the mean gap to the right-hand neighbour; use each particle's "
            "nearest neighbour on either side": eta * np.mean(np.diff(np.sort(x))),
        }
        hint = next((f" ({why})" for why, v in slips.items() if _close(got, float(v))), "")
        if got == 0.0:
            hint = (
                " (j = i included: the distance of a particle to itself is 0; leave j = i out "
                "of the min)"
            )
        shown, wanted = _distinct(got, expected)
        raise CheckFailed(f"{call} returned {shown}; expected {wanted}{hint}")
    _passed(f"h matches eta * MEAN[MIN r_ij] on {len(cases)} particle sets, sorted and unsorted.")
