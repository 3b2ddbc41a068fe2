"""The checks of lesson 05 (results and discussion: the edge)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from ...density import density, edge_zone
from ...particles import (
    smoothing_length,
    uniform_positions,
)
from .engine import (
    _DENSITY_SUMS,
    CheckFailed,
    _call,
    _close,
    _distinct,
    _integer,
    _number,
    _passed,
    _refuse_shortcuts,
    _uses_operator,
)

__all__ = ["check_affected_count", "check_edge_deficit"]


def check_edge_deficit(my_edge_deficit: Callable[[int], Any]) -> None:
    """Check ``my_edge_deficit(eta)``: the edge deficit 1 - rho_0 / rho_mid at integer eta.

    The reference is measured on a 400-particle lattice (:func:`~sph_lib.density.edge_zone`),
    for eta = 1, 2, ..., 6 and 10; the answer must be one number (a fraction, not percent)
    agreeing to 1e-9 relative (notebook 05, exercise 1; neither this text nor a message gives
    the closed form). The library's density and edge measurement are refused.

    Parameters
    ----------
    my_edge_deficit : callable
        The student's formula as a function of an integer eta.

    Raises
    ------
    CheckFailed
        At the first eta where it differs, naming the slip when it is a common one. A slip is
        named only when it matches the answers at every eta (one eta cannot tell two slips
        apart): the self term ignored (1/2), the whole self term taken off (1/2 - 2/(3 eta)),
        both sides' neighbours taken off (1 - 2/(3 eta)), the ratio instead of the deficit,
        the sign flipped, W(0) without its 2/3, floor division ``1//(3*eta)``, percent.
    """
    _refuse_shortcuts(
        my_edge_deficit,
        (*_DENSITY_SUMS, "particles.*"),
        "derive the closed form in eta and return it",
    )
    x = uniform_positions(400)
    etas = (1, 2, 3, 4, 5, 6, 10)
    measured = {
        eta: edge_zone(x, density(x, smoothing_length(x, float(eta)))).depth for eta in etas
    }
    answers: dict[int, float] = {}
    for eta in etas:
        call = f"{my_edge_deficit.__name__}({eta})"
        answers[eta] = _number(
            _call(my_edge_deficit, eta), call, "one number, the deficit as a fraction"
        )
    for eta in etas:
        got = answers[eta]
        if _close(got, measured[eta]):
            continue
        floor_division = _uses_operator(my_edge_deficit, "//")
        slips: dict[str, Callable[[int], float]] = {
            "1//(3*eta) is floor division, 0 for eta >= 1: write 1 / (3 * eta)": (
                (lambda e: 0.5) if floor_division else (lambda e: math.nan)
            ),
            "1/2 is half the whole sum, the self term included, but the edge particle keeps its "
            "own term: only the terms k <= -1 are missing": lambda e: 0.5,
            "the sign is flipped: the deficit 1 - rho_0 / rho_mid is positive (rho_0 / rho_mid "
            "- 1, the table's 'first / n - 1', is its negative)": lambda e: -(0.5 - 1 / (3 * e)),
            "the whole self term Delta W(0) is taken off, but the edge particle keeps its own "
            "term: only the terms k <= -1 are missing": lambda e: 0.5 - 2 / (3 * e),
            "that takes off the neighbours on both sides, leaving the self term alone; at the "
            "edge only one side, the terms k <= -1, is missing": lambda e: 1 - 2 / (3 * e),
            "that is the ratio rho_0 / rho_mid, not the deficit 1 - rho_0 / rho_mid": lambda e: (
                0.5 + 1 / (3 * e)
            ),
            "W(0) = 2/(3h), so Delta W(0) = 2/(3 eta); the 2/3 is missing": lambda e: (
                0.5 - 1 / (2 * e)
            ),
            "that is in percent: return the fraction (divide by 100)": lambda e: (
                100 * (0.5 - 1 / (3 * e))
            ),
        }
        named = [
            why for why, value in slips.items() if all(_close(answers[e], value(e)) for e in etas)
        ]
        hint = f": {named[0]}" if named else ""
        shown, wanted = _distinct(got, measured[eta])
        raise CheckFailed(
            f"{my_edge_deficit.__name__}({eta}) returned {shown}; the measured deficit "
            f"at eta = {eta} is {wanted} (tolerance 1e-9 relative){hint}"
        )
    _passed(f"your formula gives the measured edge deficit at eta = {', '.join(map(str, etas))}.")


def check_affected_count(my_affected_count: Callable[[float], Any]) -> None:
    """Check ``my_affected_count(eta)``: how many particles at an edge feel the edge.

    The reference is measured: on a 200-particle lattice, the particles at the left edge whose
    density differs from the middle particle's by more than 1e-9 relative
    (:func:`~sph_lib.density.edge_zone`). The answer must be that integer exactly, as an int
    (a float such as 3.0 is refused with its own sentence). The library's density and edge
    measurement are refused.

    Parameters
    ----------
    my_affected_count : callable
        The student's prediction as a function of eta.

    Raises
    ------
    CheckFailed
        At the first eta where the prediction disagrees with the measurement, naming the
        common slips without giving the rule: one too many where 2 eta is an integer (the
        particle whose nearest missing site is exactly 2h away loses only W(2h) = 0), or one
        too few elsewhere (rounded down).
    """
    _refuse_shortcuts(
        my_affected_count,
        (*_DENSITY_SUMS, "particles.*"),
        "reason out which particles lose a neighbour and return the count",
    )
    x = uniform_positions(200)
    etas = (0.5, 0.7, 1.0, 1.2, 1.5, 2.0, 2.3, 2.5, 3.0, 4.0)
    for eta in etas:
        measured = edge_zone(x, density(x, smoothing_length(x, eta))).affected
        call = f"{my_affected_count.__name__}({eta:g})"
        got = _integer(_call(my_affected_count, eta), call, "the number of particles")
        if got != measured:
            hint = ""
            try:  # the student's rule at every eta, to recognise a rule in h instead of 2h
                rule = [my_affected_count(e) for e in etas]
            except Exception:
                rule = []
            if rule == [math.ceil(e) - 1 for e in etas]:
                hint = (
                    " (that rule measures the reach in h: the kernel reaches 2h, so a particle "
                    "feels the edge while its nearest missing site is closer than 2h)"
                )
            elif 2 * eta == int(2 * eta) and got == 2 * eta:
                hint = (
                    f" (one too many: at eta = {eta:g} the particle whose nearest missing site "
                    f"is exactly 2h away loses only W(2h) = 0)"
                )
            elif 2 * eta != int(2 * eta) and got == math.floor(2 * eta - 1):
                hint = (
                    " (one too few, rounded down: every particle whose nearest missing site is "
                    "closer than 2h feels the edge)"
                )
            raise CheckFailed(
                f"{call} returned {got}; at eta = {eta:g}, "
                f"{measured} particle{'s' if measured != 1 else ''} at each edge "
                f"{'have' if measured != 1 else 'has'} a density that differs from the "
                f"interior{hint}"
            )
    _passed(f"your prediction matches the measured edge zone for all {len(etas)} values of eta.")
