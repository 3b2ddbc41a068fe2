"""Particle set-up: positions in (0, 1) and the exercise's smoothing length."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ._validation import (
    SCALE_MAX,
    SCALE_MIN,
    _as_real_number,
    as_box,
    as_callable,
    as_count,
    as_positions,
    as_positive_scalar,
    check_allocation,
    check_resolved,
)

__all__ = [
    "equal_mass_positions",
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
    # random() is in [0, 1), so 1 - it is in (0, 1]; the one value that would sit on the wall
    # (probability 2^-53 a draw) moves to the largest float below 1: the positions are in (0, 1)
    return np.sort(np.minimum(1.0 - rng.random(n), np.nextafter(1.0, 0.0)))


_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(8)
_EQUAL_MASS_BYTES = 512
"""Bytes per particle while :func:`equal_mass_positions` refines them (8 Gauss nodes each)."""
_CELLS = 4096
"""Cells of the table of the cumulative mass; each is integrated by 8-point Gauss-Legendre."""


def equal_mass_positions(
    density_profile: Callable[[np.ndarray], Any], n: int, *, box: Any = (0.0, 1.0)
) -> np.ndarray:
    """Place n particles of equal mass so that their density follows ``density_profile``.

    The cumulative mass :math:`M(x) = \\int_a^x \\rho(x')\\,dx'` is inverted at the
    cell centres of the mass: :math:`M(x_i) = (i + 1/2) M(b) / n`, the way SPH sets up a
    non-uniform medium. For a constant profile this is :func:`uniform_positions`. Each particle
    then carries the mass :math:`M(b) / n`. M is tabulated on 4096 cells (8-point
    Gauss-Legendre each), then each position is refined by Newton steps on
    :math:`M(x) - M_i` inside its cell, to round-off.

    Parameters
    ----------
    density_profile : callable
        :math:`\\rho(x)`, vectorised over a numpy array, finite and > 0 in the box.
    n : int
        Number of particles, >= 2.
    box : tuple of float, default (0.0, 1.0)
        The interval (a, b).

    Returns
    -------
    numpy.ndarray
        ``n`` positions, ascending, inside (a, b).

    Raises
    ------
    ValueError
        If ``density_profile`` is not callable, returns the wrong shape, a value that is not
        finite or not > 0; if ``n`` is not an integer >= 2; if ``box`` is not (a, b), a < b.

    Examples
    --------
    >>> x = equal_mass_positions(lambda x: 1.0 + 0 * x, 4)
    >>> [round(float(v), 12) for v in x]
    [0.125, 0.375, 0.625, 0.875]
    """
    density_profile = as_callable(density_profile, "density_profile", "a callable rho(x)")
    n = _particle_count(n)
    check_allocation(_EQUAL_MASS_BYTES * n, "n", n)
    a, b = as_box(box)

    def profile(points: np.ndarray) -> np.ndarray:
        values = np.asarray(density_profile(points))
        if values.dtype.kind not in "iuf":
            raise ValueError(f"density_profile must return real numbers, got dtype {values.dtype}")
        values = values.astype(float)
        if values.shape != points.shape:
            raise ValueError(
                f"density_profile must return one value per point (shape {points.shape}), "
                f"got shape {values.shape}"
            )
        bad = ~(np.isfinite(values) & (values > 0))
        if bad.any():
            first = int(np.flatnonzero(bad.ravel())[0])
            raise ValueError(
                f"density_profile must be finite and > 0 in box ({a!r}, {b!r}), got "
                f"{float(values.ravel()[first])!r} at x = {float(points.ravel()[first])!r}"
            )
        return values

    def mass_between(left: np.ndarray, right: np.ndarray) -> np.ndarray:
        half = 0.5 * (right - left)
        nodes = (0.5 * (left + right))[:, np.newaxis] + half[:, np.newaxis] * _GAUSS_NODES
        return half * (profile(nodes) @ _GAUSS_WEIGHTS)

    edges = np.linspace(a, b, _CELLS + 1)
    cumulative = np.concatenate([[0.0], np.cumsum(mass_between(edges[:-1], edges[1:]))])
    wanted = (np.arange(n) + 0.5) * (cumulative[-1] / n)
    cell = np.clip(np.searchsorted(cumulative, wanted, side="right") - 1, 0, _CELLS - 1)
    left, right = edges[cell], edges[cell + 1]
    inside = (wanted - cumulative[cell]) / (cumulative[cell + 1] - cumulative[cell])
    x = left + inside * (right - left)  # linear in the cell, then Newton on M(x) = wanted
    for _ in range(4):
        residual = cumulative[cell] + mass_between(left, x) - wanted
        x = np.clip(x - residual / profile(x), left, right)
    return x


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
    return _smoothing_length_sorted(xs, eta)


def _smoothing_length_sorted(xs: np.ndarray, eta: float) -> float:
    """:func:`smoothing_length` of checked, ascending positions and a checked eta."""
    mean_nearest = float(np.mean(_nearest_in_sorted_order(xs)))
    if mean_nearest <= 0.0:
        raise ValueError(
            "x must contain at least two distinct positions with separate neighbours: every "
            "particle coincides with another, so the mean nearest-neighbour distance and h are 0"
        )
    h = eta * mean_nearest
    told = (
        f"eta = {eta!r} times the mean nearest-neighbour distance {mean_nearest!r} gives h = {h!r}"
    )
    if not SCALE_MIN <= h <= SCALE_MAX:
        raise ValueError(
            f"eta does not fit these positions: {told}, outside [{SCALE_MIN:g}, {SCALE_MAX:g}]"
        )
    check_resolved(float(max(abs(xs[0]), abs(xs[-1]))), h, "eta", told, where="x")
    return h
