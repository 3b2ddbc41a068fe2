"""Neighbour search: which particles lie within the kernel's support of a point.

The exercise defines particle j as a neighbour of i when :math:`|r_{ij}| \\le 2h` (section 1,
"Determination of particles neighbours"); 2 is the support of the M4 kernel in units of h.

Round-off at exactly 2h. On a lattice at integer eta, a neighbour sits at exactly 2h in exact
arithmetic, but h and :math:`x_j - x_i` carry round-off of a few units in the last place, so a
strict floating-point ``<=`` keeps or drops it by chance (for 11 lattice points with spacing 0.1
and eta = 2, h comes out as 0.19999999999999998, and a strict test finds 7 neighbours of the
middle point instead of 9: both at 4 spacings are dropped).
This library decides on purpose: the support boundary is closed and tested with a tolerance of
``ROUND_OFF * (R h + max|x|)``, with ``ROUND_OFF`` = 8 machine epsilons, so such a neighbour is
always counted. The tolerance is a few 1e-15 in absolute terms, far below any particle spacing
the library can resolve, and since :math:`W(2h) = 0` it changes neighbour counts, never densities.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._validation import _describe, as_positions, as_positive_scalar, check_resolved, ndim
from .kernels import M4, Kernel, get_kernel

__all__ = [
    "ROUND_OFF",
    "find_neighbours",
    "neighbour_counts",
    "sorted_order",
    "support_reach",
    "support_window",
    "within_support",
]

ROUND_OFF = 8.0 * np.finfo(float).eps
"""Relative tolerance of the support test (see the module docstring)."""


def support_reach(h: float, kernel: Kernel, scale: float) -> float:
    """The largest :math:`|r|` counted as inside the support: :math:`R h` plus round-off.

    Parameters
    ----------
    h : float
        Smoothing length.
    kernel : Kernel
        Kernel whose support :math:`R` (in units of h) is used.
    scale : float
        Largest magnitude of the positions involved, which sets the round-off of a difference.

    Returns
    -------
    float
        ``R h + ROUND_OFF * (R h + scale)``.
    """
    radius = kernel.support * h
    return radius + ROUND_OFF * (radius + scale)


def within_support(separation: Any, reach: Any) -> np.ndarray:
    """The one support test of the library: :math:`|x_j - x_i| \\le` ``reach``.

    ``separation`` is the floating-point difference ``x_j - x_i``. Rounding a difference is
    symmetric (``x_j - x_i == -(x_i - x_j)`` exactly), so j is inside the support of i exactly
    when i is inside that of j, and it is monotone in ``x_j``, so in sorted order the particles
    that pass form one window (:func:`support_window`).

    Parameters
    ----------
    separation : array_like
        Differences ``x_j - x_i``.
    reach : float or array_like
        The largest :math:`|r|` counted, from :func:`support_reach`.

    Returns
    -------
    numpy.ndarray
        Booleans, True inside the (closed) support.
    """
    return np.abs(separation) <= reach


def support_window(
    xs: np.ndarray, targets: np.ndarray, reach: float, scale: float
) -> tuple[np.ndarray, np.ndarray]:
    """For each target t, the window ``[first, stop)`` of sorted ``xs`` inside its support.

    Two binary searches find a window a few units in the last place too wide; its ends are
    then trimmed with :func:`within_support` itself, so ``xs[first:stop]`` are exactly the
    positions with ``within_support(xs[j] - t, reach)``.

    Parameters
    ----------
    xs : numpy.ndarray
        Positions, ascending.
    targets : numpy.ndarray
        The points whose supports are wanted.
    reach : float
        From :func:`support_reach`.
    scale : float
        The largest :math:`|x|` of ``xs`` and ``targets``.

    Returns
    -------
    tuple of numpy.ndarray
        ``first`` and ``stop``, integer arrays with the shape of ``targets``.
    """
    pad = reach + 4.0 * np.finfo(float).eps * (reach + scale)  # covers rounding t +- reach
    first = np.searchsorted(xs, targets - pad, side="left")
    stop = np.searchsorted(xs, targets + pad, side="right")
    top = xs.size - 1
    # trim from the left while the first position fails the test (equal values fail together);
    # the first pass looks at every window, the few that fail are followed one by one
    todo = np.flatnonzero(
        (first < stop) & ~within_support(xs[np.minimum(first, top)] - targets, reach)
    )
    while todo.size:
        first[todo] = np.searchsorted(xs, xs[first[todo]], side="right")
        todo = todo[first[todo] < stop[todo]]
        todo = todo[~within_support(xs[first[todo]] - targets[todo], reach)]
    todo = np.flatnonzero(
        (first < stop) & ~within_support(xs[np.maximum(stop - 1, 0)] - targets, reach)
    )
    while todo.size:
        stop[todo] = np.searchsorted(xs, xs[stop[todo] - 1], side="left")
        todo = todo[first[todo] < stop[todo]]
        todo = todo[~within_support(xs[stop[todo] - 1] - targets[todo], reach)]
    return first, np.maximum(stop, first)


def sorted_order(x: np.ndarray) -> np.ndarray | None:
    """Return the permutation that sorts ``x``, or ``None`` if ``x`` is already ascending.

    Parameters
    ----------
    x : numpy.ndarray
        1D positions.

    Returns
    -------
    numpy.ndarray or None
        ``argsort(x)``, skipped (``None``) when a single O(N) pass finds ``x`` sorted.
    """
    if x.size < 2 or bool(np.all(x[1:] >= x[:-1])):
        return None
    return np.argsort(x)


def find_neighbours(x: Any, x0: float, h: float, *, kernel: Kernel | str = M4) -> np.ndarray:
    """Indices j, ascending, of the particles with :math:`|x_j - x_0| \\le 2h`.

    The exercise's neighbour step (section 1): the particles that contribute to the density
    at ``x0`` in equation (1). For M4 the reach is 2h; for another kernel it is its support
    R h. The boundary is closed and forgives round-off of a few units in the last place, so a
    lattice neighbour at exactly 2h is included (see the module docstring).

    Parameters
    ----------
    x : array_like
        Particle positions, in any order.
    x0 : float
        The point whose neighbours are wanted (often a particle's own position, which is then
        its own neighbour).
    h : float
        Smoothing length, > 0.
    kernel : Kernel or str, default M4
        Kernel whose support sets the reach.

    Returns
    -------
    numpy.ndarray
        Integer indices into ``x``, ascending.

    Raises
    ------
    ValueError
        If ``x`` or ``x0`` is not finite, ``x`` is empty, ``h`` is not in [1e-100, 1e100] or
        too small for the positions (max|x| > 1e12 h), or the kernel is unknown.

    Examples
    --------
    >>> from sph_lib import smoothing_length, uniform_positions
    >>> x = uniform_positions(10)
    >>> find_neighbours(x, x[4], smoothing_length(x, 1.0))
    array([2, 3, 4, 5, 6])
    """
    x = as_positions(x, "x", minimum=1)
    if ndim(x0) != 0:
        raise ValueError(f"x0 must be a single position, got {_describe(x0)}")
    centre = float(as_positions(x0, "x0", minimum=1)[0])
    h = as_positive_scalar(h, "h")
    kernel = get_kernel(kernel)
    scale = max(float(np.max(np.abs(x))), abs(centre))
    check_resolved(scale, h, where="x and x0")
    return np.flatnonzero(within_support(x - centre, support_reach(h, kernel, scale)))


def neighbour_counts(x: Any, h: float, *, kernel: Kernel | str = M4) -> np.ndarray:
    """Number of neighbours of every particle, itself included, in O(N log N).

    Sorts the positions once and finds each particle's window of neighbours with two binary
    searches (``numpy.searchsorted``), trimmed by the same support test as
    :func:`find_neighbours` (:func:`within_support`); the count is the window's width. So it
    agrees with ``len(find_neighbours(x, x[i], h))`` for every i, also for a pair at 2h
    within round-off. Inside a lattice with spacing 1/n and
    h = eta/n the count is :math:`2\\lfloor 2\\eta \\rfloor + 1`, so :math:`4\\eta + 1` at
    integer eta.

    Parameters
    ----------
    x : array_like or ParticleIndex
        Particle positions, in any order, or an index of them (its ghosts are not counted:
        the real particles' neighbours among themselves).
    h : float
        Smoothing length, > 0.
    kernel : Kernel or str, default M4
        Kernel whose support sets the reach.

    Returns
    -------
    numpy.ndarray
        One integer count per particle, in the order of ``x``.

    Raises
    ------
    ValueError
        If ``x`` is not finite or empty, ``h`` is not in [1e-100, 1e100] or too small for the
        positions (max|x| > 1e12 h), or the kernel is unknown.
    """
    from .index import ParticleIndex  # the index sorts with this module's helpers

    index = x if isinstance(x, ParticleIndex) else None
    positions = index.sorted if index is not None else as_positions(x, "x", minimum=1)
    h = as_positive_scalar(h, "h")
    kernel = get_kernel(kernel)
    if index is None:
        order = sorted_order(positions)
        xs = positions if order is None else positions[order]
    else:
        xs = positions
    scale = float(np.max(np.abs(xs)))
    check_resolved(scale, h)
    first, stop = support_window(xs, xs, support_reach(h, kernel, scale), scale)
    counts = stop - first
    if index is not None:
        return index.from_sorted(counts)
    if order is None:
        return counts
    result = np.empty_like(counts)
    result[order] = counts
    return result
