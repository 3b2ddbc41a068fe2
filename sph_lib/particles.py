"""Particle set-up: positions in (0, 1) and the exercise's smoothing length."""

from __future__ import annotations

from typing import Any

import numpy as np

from ._validation import (
    SCALE_MAX,
    SCALE_MIN,
    _as_real_number,
    as_count,
    as_positions,
    as_positive_scalar,
    check_allocation,
    check_resolved,
)

__all__ = [
    "jittered_positions",
    "nearest_neighbour_distances",
    "random_positions",
    "smoothing_length",
    "uniform_positions",
]


def _particle_count(n: Any) -> int:
    """``n`` as an int >= 2 whose positions (8 bytes each, twice while built) fit in memory."""
    n = as_count(n, "n", minimum=2)
    check_allocation(16 * n, "n", n)
    return n


def uniform_positions(n: int) -> np.ndarray:
    """Return n evenly spaced positions in (0, 1): :math:`x_i = (i + 1/2)/n`.

    The exercise asks for n evenly spaced particles between 0 and 1 but not at 0 or 1
    (section 1, "Initialization of the particles"). Cell-centred positions have spacing
    exactly 1/n, so with mass 1 each the interior density is n. (``linspace(0, 1, n + 2)[1:-1]``
    has spacing 1/(n + 1) and gives n + 1.)

    Parameters
    ----------
    n : int
        Number of particles, >= 2.

    Returns
    -------
    numpy.ndarray
        ``n`` positions, ascending, the first at 1/(2n) and the last at 1 - 1/(2n).

    Raises
    ------
    ValueError
        If ``n`` is not an integer >= 2, or its positions would not fit in the memory
        available.

    Examples
    --------
    >>> uniform_positions(4)
    array([0.125, 0.375, 0.625, 0.875])
    """
    n = _particle_count(n)
    return (np.arange(n, dtype=float) + 0.5) / n


def jittered_positions(n: int, amplitude: float, seed: int) -> np.ndarray:
    """The lattice of :func:`uniform_positions`, each particle shifted at random.

    :math:`x_i = (i + 1/2 + a\\,u_i)/n` with :math:`u_i` uniform in [-1, 1): the particles
    stay in their own cells and in order, and inside (0, 1).

    Parameters
    ----------
    n : int
        Number of particles, >= 2.
    amplitude : float
        Largest shift a, in particle spacings, 0 <= a < 0.5.
    seed : int
        Seed of numpy's default generator: the same seed gives the same positions.

    Returns
    -------
    numpy.ndarray
        ``n`` positions, ascending.

    Raises
    ------
    ValueError
        If ``n`` is not an integer >= 2, ``amplitude`` is not in [0, 0.5) or ``seed`` is not
        an integer >= 0.

    Examples
    --------
    >>> x = jittered_positions(5, 0.3, seed=1)
    >>> bool(np.all(np.abs(x - uniform_positions(5)) <= 0.3 / 5))
    True
    """
    n = _particle_count(n)
    shift = _as_real_number(amplitude, "amplitude", "a number in [0, 0.5)")
    if not 0.0 <= shift < 0.5:
        raise ValueError(f"amplitude must be a number in [0, 0.5), got {shift!r}")
    rng = np.random.default_rng(as_count(seed, "seed", minimum=0))
    return uniform_positions(n) + shift * rng.uniform(-1.0, 1.0, n) / n


def random_positions(n: int, seed: int) -> np.ndarray:
    """Return n positions drawn uniformly at random in (0, 1), sorted; reproducible from the seed.

    Parameters
    ----------
    n : int
        Number of particles, >= 2.
    seed : int
        Seed of numpy's default generator.

    Returns
    -------
    numpy.ndarray
        ``n`` positions, ascending, none at 0.

    Raises
    ------
    ValueError
        If ``n`` is not an integer >= 2 or ``seed`` is not an integer >= 0.
    """
    n = _particle_count(n)
    rng = np.random.default_rng(as_count(seed, "seed", minimum=0))
    return np.sort(1.0 - rng.random(n))  # random() is in [0, 1): 1 - it is in (0, 1]


def nearest_neighbour_distances(x: Any) -> np.ndarray:
    """Return :math:`\\min_{j \\ne i} |x_i - x_j|` for every particle i.

    Sorting once makes this O(N log N): in sorted order the nearest other particle is the
    left or the right neighbour.

    Parameters
    ----------
    x : array_like
        Positions, at least two, in any order.

    Returns
    -------
    numpy.ndarray
        The nearest-neighbour distance of each particle, in the order of ``x``.

    Raises
    ------
    ValueError
        If ``x`` holds fewer than two positions, or NaN or inf.
    """
    x = as_positions(x, "x", minimum=2)
    order = np.argsort(x)
    result = np.empty_like(x)
    result[order] = _nearest_in_sorted_order(x[order])
    return result


def _nearest_in_sorted_order(xs: np.ndarray) -> np.ndarray:
    """Nearest-neighbour distances of ascending positions: the smaller of the two gaps."""
    gaps = np.diff(xs)
    nearest = np.empty_like(xs)
    nearest[0] = gaps[0]
    nearest[-1] = gaps[-1]
    np.minimum(gaps[:-1], gaps[1:], out=nearest[1:-1])
    return nearest


def smoothing_length(x: Any, eta: float) -> float:
    """The exercise's smoothing length :math:`h = \\eta\\, \\mathrm{MEAN}[\\mathrm{MIN}\\, r_{ij}]`.

    Section 1 of the exercise, "Determination of the smoothing length": one h for all
    particles, eta times the mean over particles of the distance to the nearest other one.
    For ``uniform_positions(n)`` this is eta / n.

    Parameters
    ----------
    x : array_like
        Positions, at least two distinct ones, in any order.
    eta : float
        Free parameter of order unity, > 0.

    Returns
    -------
    float
        The smoothing length h > 0.

    Raises
    ------
    ValueError
        If ``eta`` is not in [1e-100, 1e100], ``x`` holds NaN or inf or fewer than two
        positions, every particle sits on top of another one (h would be 0), or h would be
        below 1e-100 or too small for the positions to resolve (max|x| > 1e12 h).

    Examples
    --------
    >>> round(smoothing_length(uniform_positions(100), 1.2), 15)  # 1.2 * 0.01
    0.012
    """
    eta = as_positive_scalar(eta, "eta")
    xs = np.sort(as_positions(x, "x", minimum=2))  # the mean needs no per-particle order
    mean_nearest = float(np.mean(_nearest_in_sorted_order(xs)))
    if mean_nearest <= 0.0:
        raise ValueError(
            "x must contain at least two distinct positions with separate neighbours: every "
            "particle coincides with another, so the mean nearest-neighbour distance and h are 0"
        )
    h = eta * mean_nearest
    told = (
        f"eta = {eta!r} times the mean nearest-neighbour distance {mean_nearest!r} "
        f"gives h = {h!r}"
    )
    if not SCALE_MIN <= h <= SCALE_MAX:
        raise ValueError(
            f"eta does not fit these positions: {told}, outside [{SCALE_MIN:g}, {SCALE_MAX:g}]"
        )
    check_resolved(float(max(abs(xs[0]), abs(xs[-1]))), h, "eta", told, where="x")
    return h
