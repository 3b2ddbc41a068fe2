"""The checks of lesson 03 (neighbours)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ...neighbours import neighbour_counts
from ...particles import (
    smoothing_length,
    uniform_positions,
)
from .engine import (
    CheckFailed,
    _call,
    _integer,
    _passed,
    _plain,
    _random_positions,
    _refuse_shortcuts,
)

__all__ = ["check_lattice_count", "check_neighbours"]


def _lattice_cases() -> list[tuple[np.ndarray, float, int]]:
    """Lattices where a neighbour sits at exactly 2h, 2 eta whole (positions, h, centre).

    With n = 64 the computed distance equals the computed 2h exactly (only a strict ``<`` drops
    it); for the others round-off puts it a hair beyond 2h (a plain ``<=`` drops it too). At
    n = 200 000 the round-off of x_j - x0 (about eps |x|) is several 1e-12 of 2h, so a
    tolerance relative to 2h alone fails there; the library's 8 eps (2h + max|x|) does not.
    """
    cases = []
    cases_at = ((64, 1.0), (64, 2.0), (20, 1.0), (50, 2.0), (100, 3.0), (40, 1.5), (30, 0.5))
    for n, eta in (*cases_at, (200_000, 1.0)):
        x = uniform_positions(n)
        cases += [(x, smoothing_length(x, eta), i) for i in (n // 2, n // 3)]
    return cases


def check_neighbours(my_neighbours: Callable[[Any, float, float], Any]) -> None:
    """Check ``my_neighbours(x, x0, h)``: the indices j with |x_j - x0| <= 2h, ascending.

    Random positions first: there a particle within 1e-9 h of the boundary 2h may be counted
    either way, and sets with a particle placed at 2h (1 + 1e-6) (must be left out) and at
    2h (1 - 1e-6) (must be in), so that a tolerance of 1e-6 or more fails. Then lattices at
    integer eta, where a neighbour sits at exactly 2h in exact arithmetic: it must be counted
    (lesson 03, step 4), whatever the round-off. The answer must be a list (or array) of
    integer indices (0-based) in ascending order, each once. The library's search
    (``sph.find_neighbours``, ``sph.neighbour_counts``) is refused; numpy (np.flatnonzero) is fine.

    Parameters
    ----------
    my_neighbours : callable
        The student's neighbour search.

    Raises
    ------
    CheckFailed
        Naming the first particle that is missing or wrongly included, or the order.
    """
    _refuse_shortcuts(
        my_neighbours,
        ("neighbours.*", "density.*", "pairs.*"),
        "compare |x_j - x0| with 2h yourself, in a loop or with numpy",
    )
    rng = np.random.default_rng(7)
    trials: list[tuple[np.ndarray, float, float, bool]] = []
    for _ in range(15):
        x = _random_positions(rng, int(rng.integers(5, 80)))
        h = smoothing_length(x, float(rng.uniform(0.8, 3.0)))
        trials += [
            (x, h, float(x0), False) for x0 in (*x[rng.integers(0, x.size, 3)], rng.random())
        ]
    del trials[-3:]  # three searches with a particle a hair beyond or inside 2h instead
    for factor in (1 + 1e-6, 1 - 1e-6, 1 + 1e-8):
        x = _random_positions(rng, 30)
        h = smoothing_length(x, 1.5)
        x0 = 0.4
        x[int(np.argmin(np.abs(x - x0 - 2 * h)))] = x0 + 2 * h * factor
        trials.append((x, h, x0, False))
    trials += [(x, h, float(x[i]), True) for x, h, i in _lattice_cases()]
    for x, h, x0, lattice in trials:
        call = f"{my_neighbours.__name__}(<{x.size} positions>, {x0:.6g}, {h:.6g})"
        result = _call(
            my_neighbours, x.copy(), x0, h, shown=f"<{x.size} positions>, {x0:.6g}, {h:.6g}"
        )
        if result is None:
            raise CheckFailed(f"{call} returned None: the function needs a return statement")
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
        if isinstance(result, str | bytes) or np.ndim(result) != 1:
            raise CheckFailed(
                f"{call} returned {_plain(result)}, not a list of indices"
                + (f" (shape {np.shape(result)})" if np.ndim(result) > 1 else "")
            )
        items = list(result)
        if any(isinstance(j, bool | np.bool_) for j in items) or not all(
            isinstance(j, int | np.integer) for j in items
        ):
            numbers = np.asarray([float(j) for j in items if isinstance(j, float | np.floating)])
            if numbers.size and np.all(np.isin(numbers, x)):
                raise CheckFailed(
                    f"{call} returned positions ({_plain(numbers[0])}, ...), not indices: return "
                    "j, the index of each neighbour, not x[j]"
                )
            raise CheckFailed(
                f"{call} returned {_plain(items[0])} among the indices; return integer indices "
                "j (0, 1, 2, ...), not floats"
            )
        listed = [int(j) for j in items]
        got = set(listed)
        distance = np.abs(x - x0)
        at_2h = np.abs(distance - 2 * h) <= 2e-9 * h
        strictly_inside = distance < 2 * h * (1 - 1e-9)
        inside = set(np.flatnonzero(strictly_inside | (at_2h & lattice)).tolist())
        either = set() if lattice else set(np.flatnonzero(at_2h).tolist())
        missing, extra = inside - got, got - inside - either
        if missing or extra:
            ordered = np.abs(np.sort(x) - x0)
            in_sorted = (ordered < 2 * h * (1 - 1e-9)) | (np.abs(ordered - 2 * h) <= 2e-9 * h)
            if got == set(np.flatnonzero(in_sorted).tolist()):
                raise CheckFailed(
                    f"{call} returned indices into a sorted copy of x: return the indices j of "
                    "x as it was given (x is not sorted here)"
                )
        if (missing or extra) and got and {j - 1 for j in got} == inside:
            raise CheckFailed(
                f"{call} returned 1-based indices (1, 2, ...): Python counts from 0, the first "
                "particle is j = 0"
            )
        if missing:
            j = min(missing)
            if lattice and at_2h[j]:
                how = (
                    "a strict < drops it: the support is closed, |r| <= 2h"
                    if distance[j] <= 2 * h
                    else f"it lies at 2h up to round-off (|r| computes as "
                    f"{float(distance[j])!r}, 2h as {float(2 * h)!r}), so a plain <= drops it by "
                    "chance: allow for round-off as sph_lib does (step 4), 8 eps (2h + max|x|); a "
                    "tolerance relative to 2h alone is too small on a large lattice, where the "
                    "round-off of x_j - x0 grows with |x|"
                )
                raise CheckFailed(
                    f"{call} misses particle {j}, a lattice neighbour at exactly 2h "
                    f"(2 eta a whole number): {how}"
                )
            raise CheckFailed(
                f"{call} misses particle {j} at |r| = {distance[j]:.6g} <= 2h = {2 * h:.6g}"
            )
        if extra:
            j = min(extra)
            if 0 <= j < x.size and distance[j] <= 2 * h * (1 + 1e-3):
                raise CheckFailed(
                    f"{call} includes particle {j} at |r| = 2h (1 + "
                    f"{distance[j] / (2 * h) - 1:.1g}), beyond 2h: a round-off tolerance must be "
                    "tiny, sph_lib's 8 eps (2h + max|x|) (1e-9 of 2h at most), not a tolerance "
                    "that takes in real particles"
                )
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

    The answer is an int, exact (a float such as 5.0 is refused with its own sentence). A
    failure does not print the count at that eta (it would give the answer away); it names the
    slip: the particle itself left out, the two at exactly 2h left out, ceil instead of floor,
    no rounding. The library's ``sph.neighbour_counts`` / ``sph.find_neighbours`` are refused.

    Parameters
    ----------
    my_lattice_count : callable
        The student's formula in eta.

    Raises
    ------
    CheckFailed
        At the first eta where the formula disagrees with a count on a lattice.
    """
    _refuse_shortcuts(
        my_lattice_count,
        ("neighbours.*", "density.*", "particles.*"),
        "derive the count as a formula in eta",
    )
    x = uniform_positions(400)
    etas = (0.3, 0.5, 0.7, 0.8, 1.0, 1.2, 1.5, 1.75, 2.0, 2.2, 2.5, 3.0, 4.0)
    for eta in etas:
        counted = int(neighbour_counts(x, smoothing_length(x, eta))[200])
        call = f"{my_lattice_count.__name__}({eta:g})"
        got = _integer(_call(my_lattice_count, eta), call, "the neighbour count")
        if got == counted:
            continue
        whole = 2 * eta == int(2 * eta)
        try:  # the student's formula at every eta, to recognise a whole wrong formula
            formula = [my_lattice_count(e) for e in etas]
        except Exception:
            formula = []
        if formula == [2 * math.floor(e) + 1 for e in etas]:
            hint = (
                "that counts the sites within h, not 2h: the kernel reaches 2h = 2 eta "
                "spacings, so k runs up to 2 eta"
            )
        elif got == counted - 1:
            hint = "one short: the particle itself is one of its neighbours (|r| = 0 <= 2h)"
        elif whole and got == counted - 2:
            hint = (
                f"at eta = {eta:g}, 2 eta is a whole number: the two particles at exactly 2h are "
                "neighbours too (|r| <= 2h)"
            )
        elif not whole and got == 2 * math.ceil(2 * eta) + 1:
            hint = "rounded up: a particle k spacings away is a neighbour while k <= 2 eta"
        elif got == counted + 1 or got == counted - 2:
            hint = "the count is odd: k particles on each side plus the particle itself"
        else:
            hint = (
                "count the lattice sites k spacings away on each side with k <= 2 eta (h = eta "
                "spacings), then add the particle itself"
            )
        raise CheckFailed(
            f"{call} returned {got}, not the number of neighbours (itself included) a lattice "
            f"particle has at eta = {eta:g}: {hint}"
        )
    _passed(f"your formula gives the lattice neighbour count for all {len(etas)} values of eta.")
