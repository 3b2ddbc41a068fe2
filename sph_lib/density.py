"""The SPH density estimate, equation (1) of the exercise: rho_i = sum_j m_j W(r_ij, h).

Two implementations that must agree:

* :func:`density` is the fast one. It sorts the particles once and visits pairs by their
  distance in sorted order: offset k = 1, 2, ... pairs particle i with particle i + k, as long as
  some pair is still inside the support. Each pair's kernel value is used twice (for rho_i and
  rho_{i+k}; W is symmetric), the work is vectorised over whole blocks of particles, there is no
  Python loop over particles, and the memory is bounded by the block size. Cost O(N log N) for
  the sort plus O(N x neighbours) for the sums.
* :func:`density_bruteforce` is equation (1) as written: for every i, sum over all j. O(N^2),
  kept as the reference the fast version is tested against.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._validation import (
    _is_text,
    as_box,
    as_count,
    as_masses,
    as_positions,
    as_positive_scalar,
    as_real_array,
    as_smoothing_lengths,
    check_mass_per_length,
    check_resolved,
    ndim,
)
from .index import BOUNDARIES, ParticleIndex, as_index
from .kernels import M4, Kernel, ShapeFunction, get_kernel
from .neighbours import support_reach
from .pairs import BLOCK, Term, pair_sums
from .particles import _smoothing_length_sorted

__all__ = [
    "BOUNDARIES",
    "DensitySweep",
    "EdgeZone",
    "SweepRow",
    "density",
    "density_bruteforce",
    "edge_zone",
    "ghost_positions",
    "shepard_density",
    "smoothed_top_hat",
    "sweep_eta",
]


def density(
    x: Any,
    h: Any,
    *,
    m: Any = 1.0,
    kernel: Kernel | str = M4,
    at: Any = None,
    boundary: str | None = None,
    box: Any = None,
) -> np.ndarray:
    """SPH density :math:`\\rho_i = \\sum_j m_j W(|x_i - x_j|, h)` (exercise, equation 1).

    The sum runs over the neighbours of i, the particles within the kernel's support (2h for
    M4, the exercise's neighbour step), i itself included. With ``at`` the same sum is taken
    at arbitrary points, which draws the continuous density field between the particles.

    With one h per particle the sum is the gather form :math:`\\rho_i = \\sum_j m_j
    W(r_{ij}, h_i)` (Price 2012, eq. 10). ``boundary`` adds ghost particles within the
    kernel's reach of the walls of ``box``: ``"mirror"`` reflects the particles across each
    wall, ``"periodic"`` copies them across the box; the ghosts carry the masses of their
    originals and only the real particles' densities are returned.

    Parameters
    ----------
    x : array_like or ParticleIndex
        Particle positions, in any order, or a :class:`~sph_lib.ParticleIndex` of them (sorted
        once, its ghosts built once, for several calls).
    h : float or array_like
        Smoothing length, > 0 (for example from :func:`~sph_lib.smoothing_length`), or one per
        particle (for example from :func:`~sph_lib.adaptive_smoothing_lengths`).
    m : float or array_like, default 1.0
        One mass for all particles, or one per particle; >= 0.
    kernel : Kernel or str, default M4
        Smoothing kernel W (equations 2 and 3 for M4), used with its 1D normalisation.
    at : array_like, optional
        Points at which to evaluate the density instead of at the particles (one h only).
    boundary : {"open", "mirror", "periodic"}, optional
        Treatment of the walls of ``box``; ``"open"`` (the default) is the exercise's (no
        ghosts). With an index: its own (a different one is refused).
    box : tuple of float, optional
        The walls (a, b), used by ``"mirror"`` and ``"periodic"``; the particles must lie in it.
        Default (0.0, 1.0), or the index's.

    Returns
    -------
    numpy.ndarray
        The density at each particle (in the order of ``x``) or at each point of ``at``, in
        mass per unit length. For ``uniform_positions(n)`` and mass 1 the interior value is n.

    Raises
    ------
    ValueError
        If ``x`` or ``at`` holds NaN or inf, ``h`` is not > 0 (or has the wrong length, or is
        an array with ``at``), ``m`` has the wrong length or a negative mass, the kernel or the
        boundary is unknown, a particle lies outside ``box`` with ghosts, or the support is
        longer than the box.

    See Also
    --------
    density_bruteforce : The same sum, written as equation (1) with a loop over i.
    shepard_density : The density normalised by the kernel sum (Shepard 1968).

    Examples
    --------
    >>> from sph_lib import smoothing_length, uniform_positions
    >>> x = uniform_positions(100)
    >>> round(float(density(x, smoothing_length(x, 2.0))[50]), 9)
    100.0
    """
    index = as_index(x, boundary, box)
    h = as_smoothing_lengths(h, index.size)
    masses = as_masses(m, index.size)
    kernel = get_kernel(kernel)
    targets = None if at is None else as_positions(at, "at", minimum=1)
    per_particle = np.ndim(h) != 0
    if per_particle and targets is not None:
        raise ValueError("h must be a single smoothing length when at= is given, got an array")
    _check_scales(index, h, masses, targets)
    if targets is not None:
        return _density_at(index, h, masses, kernel, targets)
    rho = _density_sorted(index, index.to_sorted(h), index.to_sorted(masses), kernel)
    return index.from_sorted(rho)


def _density_sorted(
    index: ParticleIndex, hs: float | np.ndarray, ms: float | np.ndarray, kernel: Kernel
) -> np.ndarray:
    """Equation (1) on checked input in sorted order: h and m sorted (or scalars), rho sorted.

    The library's own calls (the h solve, interpolation, Shepard) come here, not to
    :func:`density`: the input is not checked, sorted or given ghosts again.
    """
    sources = index.sources(kernel.support * float(np.max(hs)))
    sums = _kernel_sums(sources.x, sources.spread(ms), sources.spread(hs), kernel, sources.scale)[
        sources.real
    ]
    return (kernel.normalisation(1) / hs) * sums


def _density_at(
    index: ParticleIndex,
    h: float,
    masses: float | np.ndarray,
    kernel: Kernel,
    targets: np.ndarray,
) -> np.ndarray:
    """Equation (1) at the points ``targets`` (one h), on checked input."""
    sources = index.sources(kernel.support * h)
    scale = max(sources.scale, float(np.max(np.abs(targets))))
    reach = support_reach(h, kernel, scale)
    source_masses = sources.spread(index.to_sorted(masses))
    sums = _sums_at_points(sources.x, source_masses, targets, 1.0 / h, kernel.shape, reach)
    return (kernel.normalisation(1) / h) * sums


def _check_scales(
    index: ParticleIndex,
    h: float | np.ndarray,
    masses: float | np.ndarray,
    targets: np.ndarray | None,
) -> None:
    """Refuse an h the positions (with ``at`` and any ghosts) cannot resolve, or tiny m / h."""
    scale, where = index.scale, ["x"]
    if targets is not None:
        scale, where = max(scale, float(np.max(np.abs(targets)))), [*where, "at"]
    if index.boundary != "open":
        a, b = index.box
        scale = max(scale, abs(2 * a - b), abs(2 * b - a))  # ghosts lie in [2a - b, 2b - a]
        where.append("box")
    check_resolved(scale, float(np.min(h)), where=" and ".join(where))
    check_mass_per_length(masses, h)


def ghost_positions(
    x: Any, reach: Any, *, boundary: str | None = "mirror", box: Any = None
) -> np.ndarray:
    """The ghost particles :func:`density` adds for ``boundary``: those within ``reach`` of a wall.

    Mirror ghosts are the reflections :math:`2a - x_i` and :math:`2b - x_i` of the particles
    within ``reach`` of the walls a and b; periodic ghosts are the copies :math:`x_i \\mp (b - a)`
    of the particles within ``reach`` of the opposite wall (notebook 06, step 2).

    Parameters
    ----------
    x : array_like
        Particle positions, in any order, inside ``box``.
    reach : float
        How far from a wall a particle gets a ghost, > 0 (the kernel's support, 2h for M4).
    boundary : {"mirror", "periodic", "open"}, default "mirror"
        The treatment; ``"open"`` has no ghosts.
    box : tuple of float, default (0.0, 1.0)
        The walls (a, b).

    Returns
    -------
    numpy.ndarray
        The ghost positions, ascending.

    Raises
    ------
    ValueError
        If ``x`` holds NaN or inf or lies outside ``box``, ``reach`` is not > 0 or longer than
        the box, or the boundary is unknown.

    Examples
    --------
    >>> ghost_positions([0.05, 0.15, 0.5, 0.95], 0.12).tolist()
    [-0.05, 1.05]
    """
    reach = as_positive_scalar(reach, "reach")
    index = as_index(x, "mirror" if boundary is None else boundary, box)
    a, b = index.box
    if reach > b - a:
        raise ValueError(f"reach must be at most the box length {b - a!r}, got {reach!r}")
    if index.boundary == "open":
        return np.empty(0)
    sources = index.sources(reach)
    return np.concatenate([sources.x[: sources.real.start], sources.x[sources.real.stop :]])


def _kernel_sums(
    sources: np.ndarray,
    masses: float | np.ndarray,
    h: float | np.ndarray,
    kernel: Kernel,
    scale: float,
) -> np.ndarray:
    """sum_j m_j w(|x_i - x_j| / h) at every source i, by the pair walk of :mod:`.pairs`.

    ``h`` is one value, or one per source (gather form, the ghosts carrying their originals').
    """
    reach = support_reach(h, kernel, scale)
    weights = None if np.ndim(masses) == 0 else np.asarray(masses)[np.newaxis]
    sums = pair_sums(sources, weights, 1.0 / h, reach, (Term(kernel.shape),))[0]
    return sums * masses if weights is None else sums


def _sums_at_points(
    xs: np.ndarray,
    ms: float | np.ndarray,
    targets: np.ndarray,
    inv_h: float | np.ndarray,
    shape: ShapeFunction | tuple[ShapeFunction, ...],
    reach: float | np.ndarray,
) -> np.ndarray:
    """sum_j m_j w(|t - x_j| / h) at each target t, over its searchsorted window of xs.

    ``inv_h`` and ``reach`` are one value for all targets, or one per target (gather form).
    Given a tuple of shapes, the windows and distances are found once and one row of sums is
    returned per shape.
    """
    shapes = shape if isinstance(shape, tuple) else (shape,)
    scalar_mass = np.ndim(ms) == 0
    per_target = np.ndim(inv_h) != 0
    sums = np.zeros((len(shapes), targets.size))
    for start in range(0, targets.size, BLOCK):
        block = slice(start, start + BLOCK)
        t = targets[block]
        ih = inv_h[block] if per_target else inv_h
        rc = reach[block] if per_target else reach
        first = np.searchsorted(xs, t - rc, side="left")
        width = np.searchsorted(xs, t + rc, side="right") - first
        active = np.flatnonzero(width > 0)
        k = 0
        while active.size:
            j = first[active] + k
            q = np.abs(xs[j] - t[active]) * (ih[active] if per_target else ih)
            for row, function in zip(sums, shapes, strict=True):
                w = function(q)
                row[start + active] += w if scalar_mass else ms[j] * w
            k += 1
            active = active[width[active] > k]
    if scalar_mass:
        sums *= ms
    return sums if isinstance(shape, tuple) else sums[0]


def shepard_density(
    x: Any,
    h: Any,
    *,
    m: Any = 1.0,
    volumes: Any = None,
    kernel: Kernel | str = M4,
    boundary: str | None = None,
    box: Any = None,
) -> np.ndarray:
    """Shepard-normalised density :math:`\\sum_j m_j W_{ij} / \\sum_j V_j W_{ij}` (Shepard 1968).

    A normalised interpolation of :math:`m_j / V_j`: the denominator is the kernel sum that
    would be 1 for a complete kernel, so dividing by it removes any error that the numerator
    and the denominator share, such as neighbours missing beyond an open edge. The result
    reproduces a constant :math:`m_j / V_j` exactly, whatever the neighbours (zeroth-order
    consistency), and a linear one only approximately. It is only as good as the volumes
    :math:`V_j`, which must come from somewhere else:

    * ``volumes=None`` (one pass): :math:`V_j = m_j / \\rho_j` with :math:`\\rho_j` the
      uncorrected sum of equation (1). This is circular: near an edge those densities are
      themselves too low, so only part of the deficit goes, and the particles just inside the
      edge get worse (notebook 06, step 3).
    * ``volumes`` given: for example :math:`V_j = 1/n` on a lattice of spacing 1/n, or
      :math:`m_j / \\rho_j` with :math:`\\rho_j` evolved by the continuity equation, which is
      how SPH codes use a Shepard filter.

    Parameters
    ----------
    x : array_like or ParticleIndex
        Particle positions, in any order, or an index of them.
    h : float or array_like
        Smoothing length, or one per particle.
    m : float or array_like, default 1.0
        One mass for all particles, or one per particle; >= 0.
    volumes : float or array_like, optional
        The volumes :math:`V_j` (lengths, in 1D), one for all or one per particle in the order
        of ``x``; each > 0. None (the default) takes :math:`V_j = m_j / \\rho_j` from
        :func:`density`.
    kernel : Kernel or str, default M4
        Smoothing kernel.
    boundary : {"open", "mirror", "periodic"}, optional
        As in :func:`density`, for both sums (default "open", or the index's).
    box : tuple of float, optional
        The walls, for ``"mirror"`` and ``"periodic"`` (default (0.0, 1.0), or the index's).

    Returns
    -------
    numpy.ndarray
        The normalised density of each particle, in the order of ``x``.

    Raises
    ------
    ValueError
        On the bad input of :func:`density`, or if ``volumes`` is not > 0 and finite or has
        the wrong length.

    Examples
    --------
    >>> from sph_lib import smoothing_length, uniform_positions
    >>> x = uniform_positions(100)
    >>> h = smoothing_length(x, 2.0)
    >>> [round(float(v), 3) for v in shepard_density(x, h)[:3] / 100]
    [0.776, 0.853, 0.934]
    >>> [round(float(v), 9) for v in shepard_density(x, h, volumes=1 / 100)[:3] / 100]
    [1.0, 1.0, 1.0]
    """
    index = as_index(x, boundary, box)
    h = as_smoothing_lengths(h, index.size)
    masses = as_masses(m, index.size)
    kernel = get_kernel(kernel)
    if volumes is not None:
        volumes = as_smoothing_lengths(volumes, index.size, "volumes")
    _check_scales(index, h, masses, None)
    hs, ms = index.to_sorted(h), index.to_sorted(masses)
    rho = _density_sorted(index, hs, ms, kernel)
    if volumes is None:
        ms_all = np.broadcast_to(ms, rho.shape)
        vs: float | np.ndarray = np.divide(ms_all, rho, out=np.zeros_like(rho), where=rho > 0)
    else:
        vs = index.to_sorted(volumes)
    kernel_sum = _density_sorted(index, hs, vs, kernel)
    shepard = np.divide(rho, kernel_sum, out=np.zeros_like(rho), where=kernel_sum > 0)
    return index.from_sorted(shepard)


_TOP_HAT_POINTS_MAX = 10**7
"""Most trapezoid nodes :func:`smoothed_top_hat` accepts (the error is at round-off long before)."""


def smoothed_top_hat(
    at: Any,
    h: Any,
    *,
    kernel: Kernel | str = M4,
    box: Any = (0.0, 1.0),
    points: int = 4001,
) -> np.ndarray:
    """The continuum density of a top-hat, :math:`\\langle\\rho\\rangle / \\rho = (\\Pi * W)(x)`.

    A uniform density :math:`\\rho` on the box [a, b] and vacuum outside, smoothed by the
    kernel: :math:`\\langle\\rho\\rangle(x) / \\rho = \\int_a^b W(x - x', h)\\, dx'`. It is 1
    deeper than the support inside, 1/2 at a wall and falls to 0 outside. For M4 and a
    lattice of spacing :math:`\\Delta = h / \\eta`, half a spacing inside it is
    :math:`1/2 + 1/(3\\eta) - 1/(24\\eta^3) + 1/(128\\eta^4)` for :math:`\\eta \\ge 1/2`
    (notebooks 05 and 06); equation (1) on that lattice gives :math:`1/2 + 1/(3\\eta)` at integer
    :math:`\\eta`, the midpoint rule of the same integral.

    Parameters
    ----------
    at : array_like
        Points x at which to evaluate it.
    h : float
        Smoothing length, > 0.
    kernel : Kernel or str, default M4
        Smoothing kernel, 1D normalisation.
    box : tuple of float, default (0.0, 1.0)
        The top-hat's edges (a, b).
    points : int, default 4001
        Nodes of the trapezoid rule over the part of the support inside the box, an integer
        from 101 to 10**7 (the error is below 1e-7 with the default).

    Returns
    -------
    numpy.ndarray
        :math:`\\langle\\rho\\rangle / \\rho` at each point, between 0 and 1.

    Raises
    ------
    ValueError
        If ``at`` holds NaN or inf, ``h`` is not > 0, ``box`` is not (a, b) with a < b, or
        ``points`` is not an integer from 101 to 10**7.

    Examples
    --------
    >>> [round(float(v), 6) for v in smoothed_top_hat([0.0, 0.005, 0.5], 0.02)]
    [0.5, 0.661947, 1.0]
    """
    targets = as_positions(at, "at", minimum=1)
    h = as_positive_scalar(h, "h")
    kernel = get_kernel(kernel)
    a, b = as_box(box)
    points = as_count(points, "points", minimum=101, maximum=_TOP_HAT_POINTS_MAX)
    reach = kernel.support * h
    lower = np.clip(targets - reach, a, b)
    upper = np.clip(targets + reach, a, b)
    fraction = np.linspace(0.0, 1.0, points)
    result = np.empty(targets.size)
    rows = max(1, (1 << 20) // points)  # about 1e6 nodes at a time (256 rows at the default)
    for start in range(0, targets.size, rows):
        block = slice(start, start + rows)
        nodes = lower[block, None] + (upper - lower)[block, None] * fraction
        values = kernel(targets[block, None] - nodes, h)
        result[block] = np.trapezoid(values, nodes, axis=1)
    return result


def density_bruteforce(
    x: Any,
    h: float,
    *,
    m: Any = 1.0,
    kernel: Kernel | str = M4,
    at: Any = None,
) -> np.ndarray:
    """Equation (1) as written: :math:`\\rho_i = \\sum_{j=1}^{N} m_j W(r_{ij}, h)`, O(N^2).

    A loop over i; for each i the kernel is evaluated against all N particles (those beyond
    2h contribute W = 0, so no neighbour search is needed). Slow, obviously correct, and the
    reference :func:`density` is tested against.

    Parameters
    ----------
    x : array_like
        Particle positions, in any order.
    h : float or array_like
        Smoothing length, > 0, or one per particle (gather form, W(r_ij, h_i)).
    m : float or array_like, default 1.0
        One mass for all particles, or one per particle; >= 0.
    kernel : Kernel or str, default M4
        Smoothing kernel W, 1D normalisation.
    at : array_like, optional
        Points at which to evaluate the density instead of at the particles.

    Returns
    -------
    numpy.ndarray
        The density at each particle or at each point of ``at``.

    Raises
    ------
    ValueError
        On the same bad input as :func:`density`.
    """
    x = as_positions(x, "x", minimum=1)
    h = as_smoothing_lengths(h, x.size)
    masses = np.broadcast_to(as_masses(m, x.size), x.shape)
    kernel = get_kernel(kernel)
    if np.ndim(h) != 0 and at is not None:
        raise ValueError("h must be a single smoothing length when at= is given, got an array")
    targets = x if at is None else as_positions(at, "at", minimum=1)
    index = ParticleIndex._checked(x, "open", (0.0, 1.0))
    _check_scales(index, h, masses, None if at is None else targets)
    h_i = np.broadcast_to(h, targets.shape)
    rho = np.empty(targets.size)
    for i, x_i in enumerate(targets):
        r_ij = x_i - x  # equation (2): s = |r_ij| / h is formed inside the kernel
        rho[i] = np.sum(masses * kernel(r_ij, h_i[i], dim=1))  # equation (1)
    return rho


@dataclass(frozen=True)
class DensitySweep:
    """Densities of one particle set for several values of eta (the exercise's Figure 1).

    Parameters
    ----------
    x : numpy.ndarray
        Particle positions, ascending.
    etas : tuple of float
        The values of eta.
    smoothing_lengths : tuple of float
        The smoothing length h for each eta.
    rho : numpy.ndarray
        Densities, shape ``(len(x), len(etas))``: one column per eta.
    kernel : Kernel
        The kernel used.
    mass : float
        Mass of each particle.
    """

    x: np.ndarray
    etas: tuple[float, ...]
    smoothing_lengths: tuple[float, ...]
    rho: np.ndarray
    kernel: Kernel
    mass: float = 1.0

    @property
    def n(self) -> int:
        """Number of particles."""
        return int(self.x.size)

    def edge_and_interior(self) -> list[SweepRow]:
        """Return, per eta, the smoothing length and the density at the edge and the middle.

        Returns
        -------
        list of SweepRow
            One row per eta; the middle particle is the one nearest the centre of the
            particle set.
        """
        centre = 0.5 * (self.x[0] + self.x[-1])
        middle = int(np.argmin(np.abs(self.x - centre)))
        return [
            SweepRow(
                eta=eta,
                h=h,
                rho_edge=float(self.rho[0, k]),
                rho_interior=float(self.rho[middle, k]),
            )
            for k, (eta, h) in enumerate(zip(self.etas, self.smoothing_lengths, strict=True))
        ]


@dataclass(frozen=True)
class SweepRow:
    """One eta of a :class:`DensitySweep`: h and the density at the first and middle particle.

    Parameters
    ----------
    eta : float
        The parameter of h.
    h : float
        The smoothing length it gives.
    rho_edge : float
        The density of the first particle.
    rho_interior : float
        The density of the particle nearest the centre.
    """

    eta: float
    h: float
    rho_edge: float
    rho_interior: float


def sweep_eta(
    x: Any, etas: float | Iterable[float], *, m: float = 1.0, kernel: Kernel | str = M4
) -> DensitySweep:
    """Run the exercise for several eta: h from eta, then the density of every particle.

    For each eta: :math:`h = \\eta\\, \\mathrm{MEAN}[\\mathrm{MIN}\\, r_{ij}]`, then
    equation (1) with the kernel of equations (2) and (3).

    Parameters
    ----------
    x : array_like
        Particle positions (sorted into ascending order in the result).
    etas : float or iterable of float
        At least one value of eta, each in [1e-100, 1e100]; a single number is one eta.
    m : float, default 1.0
        Mass of each particle, >= 0.
    kernel : Kernel or str, default M4
        Smoothing kernel.

    Returns
    -------
    DensitySweep
        Positions, eta, h and one density column per eta.

    Raises
    ------
    ValueError
        If ``etas`` is empty or not numbers, or on any bad input of :func:`smoothing_length`
        or :func:`density`.
    """
    x = np.sort(as_positions(x, "x", minimum=2))
    eta_values: Sequence[float] = _as_etas(etas)
    if not eta_values:
        raise ValueError("etas must hold at least one value of eta, got none")
    mass = as_masses(m, x.size)
    if np.ndim(mass) != 0:
        raise ValueError(
            f"m must be a single mass for a sweep, got an array of shape {np.shape(m)}"
        )
    kernel = get_kernel(kernel)
    index = ParticleIndex._checked(x, "open", (0.0, 1.0))
    hs = tuple(_smoothing_length_sorted(x, eta) for eta in eta_values)
    for h in hs:
        _check_scales(index, h, mass, None)
    rho = np.column_stack([_density_sorted(index, h, mass, kernel) for h in hs])
    return DensitySweep(
        x=x, etas=tuple(eta_values), smoothing_lengths=hs, rho=rho, kernel=kernel, mass=float(mass)
    )


def _as_etas(etas: Any) -> list[float]:
    """One eta or an iterable of them, each checked (the message names ``eta``)."""
    if np.ma.isMaskedArray(etas):
        etas = as_real_array(etas, "etas")  # refuses masked entries, by name
    if ndim(etas) == 0 and not _is_text(etas):
        try:
            iter(etas)
        except TypeError:
            return [as_positive_scalar(etas, "eta")]
    if _is_text(etas) or ndim(etas) not in (0, 1):
        raise ValueError(f"etas must be a number or a list of numbers, got {etas!r}")
    try:
        values = list(etas)
    except TypeError:
        raise ValueError(f"etas must be a number or a list of numbers, got {etas!r}") from None
    return [as_positive_scalar(eta, "eta") for eta in values]


@dataclass(frozen=True)
class EdgeZone:
    """How deep and how far in the density deficit at the left edge of a lattice goes.

    Parameters
    ----------
    depth : float
        :math:`1 - \\rho_0 / \\rho_{\\rm mid}`: the fraction of the interior density the
        first particle lacks.
    affected : int
        Number of particles, counted from the edge, whose density differs from the middle
        particle's by more than the tolerance.
    width : float
        ``affected`` times the mean particle spacing: how far in the deficit reaches.
    """

    depth: float
    affected: int
    width: float


def edge_zone(x: Any, rho: Any, *, tolerance: float = 1e-9) -> EdgeZone:
    """Measure the edge deficit of equation (1) at the left end of a particle set.

    The particles near x = 0 have no neighbours beyond the edge, so their sum in equation (1)
    lacks terms (the exercise's first question). This counts them: a particle is affected when
    its density differs from the middle particle's by more than ``tolerance`` (relative).
    On a lattice with h = eta / n the affected particles are those with a missing neighbour
    closer than 2h, which gives :math:`\\lceil 2\\eta - 1 \\rceil` of them.

    Parameters
    ----------
    x : array_like
        Particle positions (sorted here).
    rho : array_like
        Their densities, in the order of ``x``.
    tolerance : float, default 1e-9
        Relative difference from the middle particle that counts as affected, > 0.

    Returns
    -------
    EdgeZone
        Depth, number of affected particles and width of the deficit zone.

    Raises
    ------
    ValueError
        If ``x`` and ``rho`` differ in length, hold NaN or inf, ``rho`` is negative or the
        middle particle's 0, or ``tolerance`` is not in [1e-100, 1e100].
    """
    x = as_positions(x, "x", minimum=2)
    rho = as_real_array(rho, "rho")
    if rho.shape != x.shape:
        raise ValueError(
            f"rho must hold one density per particle of x ({x.size}), got shape {rho.shape}"
        )
    if np.any(rho < 0):
        raise ValueError(f"rho must be >= 0 (a density), got {float(rho.min())!r}")
    tolerance = as_positive_scalar(tolerance, "tolerance")
    order = np.argsort(x, kind="stable")
    xs, values = x[order], rho[order]
    middle = values[xs.size // 2]
    if middle <= 0.0:
        raise ValueError(f"rho of the middle particle must be > 0, got {float(middle)!r}")
    with np.errstate(over="ignore"):
        ratios = values[: xs.size // 2] / middle
        depth = float(1.0 - values[0] / middle)
    if not np.isfinite(depth):
        raise ValueError(
            f"rho spans too wide a range: rho[0] / rho_mid = {float(values[0])!r} / "
            f"{float(middle)!r} overflows"
        )
    differs = np.abs(ratios - 1.0) > tolerance
    affected = int(np.argmin(differs)) if not differs.all() else int(differs.size)
    spacing = (xs[-1] - xs[0]) / (xs.size - 1)
    return EdgeZone(depth=depth, affected=affected, width=float(affected * spacing))
