"""One sorted particle index, built once and queried many times (as ``scipy.spatial.KDTree`` is).

Every sum of the library walks the particles in sorted order, and the walls add ghost
particles next to the real ones. :class:`ParticleIndex` does that work once for a set of
positions: it checks them, sorts them (the permutation and its inverse are kept), and builds
on request the ghosts of its boundary, mirror images or periodic copies, each with the
index of its parent (the real particle it copies). :func:`~sph_lib.density`,
:func:`~sph_lib.adaptive_smoothing_lengths`, :func:`~sph_lib.interpolate`,
:func:`~sph_lib.gradient` and :func:`~sph_lib.neighbour_counts` take an index in place of the
positions, so a lesson or a time step that asks several questions of one particle set sorts it
once::

    index = ParticleIndex(x, boundary="periodic")
    h = adaptive_smoothing_lengths(index, eta=1.2).h
    rho = density(index, h)
    slope = gradient(index, h, A, rho=rho)

A moving set re-sorts from its last order (:meth:`ParticleIndex.moved`): numpy's stable sort
(timsort) finds the long runs that are still in order, so only what crossed costs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._validation import as_box, as_choice, as_positions

__all__ = ["BOUNDARIES", "ParticleIndex", "Sources"]

BOUNDARIES = ("open", "mirror", "periodic")
"""Boundary treatments: none, ghosts mirrored at the walls, or wrapped."""


@dataclass(frozen=True, eq=False)
class Sources:
    """The sorted positions with the ghosts of a boundary: what every pair walk runs over.

    Parameters
    ----------
    x : numpy.ndarray
        Ascending positions: the left ghosts, the real particles (sorted), the right ghosts.
    parent : numpy.ndarray or None
        For each entry of ``x``, the sorted index of the real particle it is (or copies);
        None when there are no ghosts (then it would be ``arange(len(x))``).
    real : slice
        Where the real particles lie in ``x``.
    reach : float
        How far from a wall a particle got a ghost.
    """

    x: np.ndarray
    parent: np.ndarray | None
    real: slice
    reach: float

    @property
    def scale(self) -> float:
        """The largest ``|x|`` of the sources, ghosts included."""
        return max(abs(float(self.x[0])), abs(float(self.x[-1])))

    def spread(self, values: Any) -> Any:
        """Per-particle ``values`` (sorted order) extended to the ghosts; a scalar as it is.

        Parameters
        ----------
        values : float or numpy.ndarray
            One value, or one per real particle in sorted order (the last axis).

        Returns
        -------
        float or numpy.ndarray
            The value of each source: a ghost carries its parent's.
        """
        if self.parent is None or np.ndim(values) == 0:
            return values
        return np.asarray(values)[..., self.parent]


class ParticleIndex:
    """Sorted positions of one particle set, with the ghosts of its boundary.

    Parameters
    ----------
    x : array_like
        Particle positions, in any order (at least one; finite, ``|x| <= 1e100``).
    boundary : {"open", "mirror", "periodic"}, default "open"
        The walls: none, or ghosts mirrored at them, or periodic copies.
    box : tuple of float, default (0.0, 1.0)
        The walls (a, b) for ``"mirror"`` and ``"periodic"``; the particles must lie in it.

    Attributes
    ----------
    x : numpy.ndarray
        The positions, in the order given (a read-only float64 copy).
    sorted : numpy.ndarray
        The positions, ascending.
    order : numpy.ndarray
        The permutation with ``sorted == x[order]``.
    inverse : numpy.ndarray
        Its inverse: ``x == sorted[inverse]``.
    boundary : str
        The boundary treatment.
    box : tuple of float
        The walls.
    scale : float
        The largest ``|x|`` of the particles (it sets the round-off of a difference).

    Raises
    ------
    ValueError
        If ``x`` holds NaN or inf or nothing, the boundary is unknown, ``box`` is not (a, b)
        with a < b, or a particle lies outside ``box`` with ghosts.

    Examples
    --------
    >>> index = ParticleIndex([0.7, 0.1, 0.4], boundary="mirror")
    >>> index.sorted.tolist(), index.order.tolist()
    ([0.1, 0.4, 0.7], [1, 2, 0])
    >>> index.sources(0.35).x.tolist()
    [-0.1, 0.1, 0.4, 0.7, 1.3]
    """

    def __init__(self, x: Any, *, boundary: str = "open", box: Any = (0.0, 1.0)) -> None:
        positions = as_positions(x, "x", minimum=1).copy()
        boundary = as_choice(boundary, "boundary", BOUNDARIES)
        self._build(positions, boundary, as_box(box), None)
        positions.setflags(write=False)  # the index's own copy: sorted once, never changed

    @classmethod
    def _checked(
        cls,
        x: np.ndarray,
        boundary: str,
        box: tuple[float, float],
        order: np.ndarray | None = None,
    ) -> ParticleIndex:
        """An index of checked float64 positions (the library's own calls: no checks again)."""
        index = cls.__new__(cls)
        index._build(x, boundary, box, order)
        return index

    def _build(
        self, x: np.ndarray, boundary: str, box: tuple[float, float], hint: np.ndarray | None
    ) -> None:
        if hint is None:
            if x.size < 2 or bool(np.all(x[1:] >= x[:-1])):
                order = np.arange(x.size)
                self._identity = True
            else:
                order = np.argsort(x)
                self._identity = False
        else:  # from the last order: timsort finds the runs still in order
            nearly = x[hint]
            if bool(np.all(nearly[1:] >= nearly[:-1])):
                order = hint
            else:
                order = hint[np.argsort(nearly, kind="stable")]
            self._identity = bool(np.all(order == np.arange(x.size)))
        self.x = x
        self.order = order
        self.sorted = x if self._identity else x[order]
        self.boundary = boundary
        self.box = box
        a, b = box
        if boundary != "open" and (self.sorted[0] < a or self.sorted[-1] > b):
            raise ValueError(
                f"x must lie in box [{a!r}, {b!r}] for boundary={boundary!r}, "
                f"got positions from {float(self.sorted[0])!r} to {float(self.sorted[-1])!r}"
            )
        self.scale = max(abs(float(self.sorted[0])), abs(float(self.sorted[-1])))
        self._inverse: np.ndarray | None = None
        self._sources: Sources | None = None

    def __repr__(self) -> str:
        return (
            f"ParticleIndex({self.x.size} particles, boundary={self.boundary!r}, box={self.box!r})"
        )

    @property
    def size(self) -> int:
        """Number of (real) particles."""
        return int(self.x.size)

    @property
    def inverse(self) -> np.ndarray:
        """The rank of each particle: ``x == sorted[inverse]``."""
        if self._inverse is None:
            inverse = np.empty_like(self.order)
            inverse[self.order] = np.arange(self.order.size)
            self._inverse = inverse
        return self._inverse

    def to_sorted(self, values: Any) -> Any:
        """Per-particle ``values`` (order of ``x``, last axis) in sorted order; a scalar as is."""
        if np.ndim(values) == 0 or self._identity:
            return values
        return np.asarray(values)[..., self.order]

    def from_sorted(self, values: np.ndarray) -> np.ndarray:
        """Per-particle ``values`` in sorted order (the last axis) back in the order of ``x``."""
        if self._identity:
            return values
        out = np.empty_like(values)
        out[..., self.order] = values
        return out

    def sources(self, reach: float) -> Sources:
        """The sorted positions with a ghost for every particle within ``reach`` of a wall.

        Mirror ghosts are the reflections 2a - x and 2b - x across the nearer wall; periodic
        ghosts are copies shifted by the box length, of the particles near the opposite wall.
        The last answer is kept: a later call with the same or a smaller reach returns it
        (a ghost beyond the kernel's reach adds exactly 0 to every sum).

        Parameters
        ----------
        reach : float
            The kernel's reach (its support times the largest h), at most the box length.

        Returns
        -------
        Sources
            Positions, parents and the slice of the real particles.

        Raises
        ------
        ValueError
            If ``reach`` is longer than the box, with ghosts.
        """
        xs = self.sorted
        if self.boundary == "open":
            if self._sources is None:
                self._sources = Sources(xs, None, slice(0, xs.size), np.inf)
            return self._sources
        cached = self._sources
        if cached is not None and reach <= cached.reach:
            return cached
        a, b = self.box
        length = b - a
        if reach > length:
            raise ValueError(
                f"h is too large for boundary={self.boundary!r}: the kernel reaches {reach!r}, "
                f"more than the box length {length!r}"
            )
        n_a = int(np.searchsorted(xs, a + reach, side="left"))  # xs < a + reach
        first_b = int(np.searchsorted(xs, b - reach, side="right"))  # xs > b - reach
        near_a, near_b = np.arange(n_a), np.arange(first_b, xs.size)
        if self.boundary == "mirror":
            left, right = near_a[::-1], near_b[::-1]
            ghosts = (2 * a - xs[left], 2 * b - xs[right])
        else:
            left, right = near_b, near_a
            ghosts = (xs[left] - length, xs[right] + length)
        positions = np.concatenate([ghosts[0], xs, ghosts[1]])
        parent = np.concatenate([left, np.arange(xs.size), right])
        real = slice(ghosts[0].size, ghosts[0].size + xs.size)
        self._sources = Sources(positions, parent, real, float(reach))
        return self._sources

    def moved(self, x: Any) -> ParticleIndex:
        """The index of the same particles at new positions, sorted from the last order.

        Parameters
        ----------
        x : array_like
            The new positions, one per particle, in the order of the original ``x``.

        Returns
        -------
        ParticleIndex
            A new index with the same boundary and box; only particles that crossed one
            another are moved in the sort.

        Raises
        ------
        ValueError
            If ``x`` holds NaN or inf, has the wrong length, or leaves the box with ghosts.
        """
        positions = as_positions(x, "x", minimum=1)
        if positions.shape != self.x.shape:
            raise ValueError(
                f"x must hold one position per particle ({self.x.size}), got {positions.size}"
            )
        return ParticleIndex._checked(positions.copy(), self.boundary, self.box, self.order)


def as_index(x: Any, boundary: str | None, box: Any, minimum: int = 1) -> ParticleIndex:
    """The door of every public function: positions checked and sorted once, or a given index.

    With an index, ``boundary`` and ``box`` must be None or the index's own.
    """
    if isinstance(x, ParticleIndex):
        if boundary is not None and as_choice(boundary, "boundary", BOUNDARIES) != x.boundary:
            raise ValueError(
                f"boundary={boundary!r} differs from the index's boundary={x.boundary!r}: "
                "build the index with the boundary you want"
            )
        if box is not None and as_box(box) != x.box:
            raise ValueError(f"box={box!r} differs from the index's box={x.box!r}")
        if x.size < minimum:
            raise ValueError(f"x must hold at least {minimum} position(s), got {x.size}")
        return x
    positions = as_positions(x, "x", minimum=minimum)
    checked_boundary = "open" if boundary is None else as_choice(boundary, "boundary", BOUNDARIES)
    checked_box = (0.0, 1.0) if box is None else as_box(box)
    return ParticleIndex._checked(positions, checked_boundary, checked_box)
