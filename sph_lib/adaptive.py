"""Per-particle smoothing lengths, solved together with the density (Price 2012, sec. 2.3).

Modern SPH codes do not use the exercise's single h. Each particle gets its own,

.. math::

    h_i = \\eta \\left(\\frac{m_i}{\\rho_i}\\right)^{1/d}, \\qquad
    \\rho_i = \\sum_j m_j W(r_{ij}, h_i),

two equations that depend on each other. They are solved for every particle at once by
Newton-Raphson on :math:`f(h_i) = \\rho_i(h_i) - m_i (\\eta / h_i)^d`, safeguarded by
bisection inside a bracket of the root, with
:math:`\\partial \\rho_i / \\partial h_i = -\\sum_j m_j \\sigma_d h_i^{-d-1}
[d\\,w(q) + q\\,w'(q)]`. As in Phantom (``dens.F90``), each step is clamped to
[0.8 h, 1.2 h], the iteration stops at a relative change below the tolerance (1e-4), and at
most 100 iterations are made. On an even lattice with periodic walls and integer eta the
result is the exercise's h.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._validation import (
    as_count,
    as_length_array,
    as_mass_array,
    as_masses,
    as_positive_scalar,
    as_real_array,
    check_mass_per_length,
)
from .density import _check_scales, _density_sorted
from .index import ParticleIndex, as_index
from .kernels import M4, Kernel, get_kernel
from .neighbours import support_reach
from .pairs import BLOCK, Term, pair_sums
from .particles import _smoothing_length_sorted

__all__ = ["AdaptiveSmoothing", "adaptive_smoothing_lengths", "newton_update"]


@dataclass(frozen=True)
class AdaptiveSmoothing:
    """Result of :func:`adaptive_smoothing_lengths`.

    Parameters
    ----------
    h : numpy.ndarray
        One smoothing length per particle, in the order of the input.
    rho : numpy.ndarray
        The density of each particle with its own h (gather form).
    iterations : int
        Newton-Raphson iterations made (for the slowest particle).
    """

    h: np.ndarray
    rho: np.ndarray
    iterations: int


def newton_update(h: Any, rho: Any, drho_dh: Any, *, eta: float, m: Any = 1.0) -> np.ndarray:
    """One Newton-Raphson step for h (1D), clamped to [0.8 h, 1.2 h] as in Phantom.

    With :math:`f(h) = \\rho(h) - \\eta m / h` and :math:`f'(h) = \\partial\\rho/\\partial h
    + \\eta m / h^2`, the step is :math:`h - f / f'`, limited to 20 % either way.

    Parameters
    ----------
    h : array_like
        Current smoothing lengths, > 0.
    rho : array_like
        :math:`\\rho_i(h_i)`, the density each particle gets with its current h.
    drho_dh : array_like
        :math:`\\partial \\rho_i / \\partial h_i`.
    eta : float
        The parameter of h = eta m / rho.
    m : float or array_like, default 1.0
        The particles' masses.

    Returns
    -------
    numpy.ndarray
        The new smoothing lengths (a step with f' = 0 goes 20 % the way the sign of f says),
        always finite and within [0.8 h, 1.2 h].

    Raises
    ------
    ValueError
        If ``h`` is not in [1e-100, 1e100], ``rho`` is negative, any argument is not finite
        real numbers, ``eta`` is not in [1e-100, 1e100], ``m`` is not a valid mass, or the
        shapes do not broadcast together.
    """
    h = as_length_array(h, "h")
    rho = as_real_array(rho, "rho")
    if np.any(rho < 0):
        raise ValueError(f"rho must be >= 0 (a density), got {float(rho.min())!r}")
    drho_dh = as_real_array(drho_dh, "drho_dh")
    eta = as_positive_scalar(eta, "eta")
    m = as_mass_array(m, "m")
    try:
        np.broadcast_shapes(h.shape, rho.shape, drho_dh.shape, m.shape)
    except ValueError:
        raise ValueError(
            f"h, rho, drho_dh and m must have shapes that broadcast together, got {h.shape}, "
            f"{rho.shape}, {drho_dh.shape} and {m.shape}"
        ) from None
    return _newton_step(h, rho, drho_dh, eta, m)


def _newton_step(
    h: np.ndarray, rho: np.ndarray, drho_dh: np.ndarray, eta: float, m: float | np.ndarray
) -> np.ndarray:
    """:func:`newton_update` on checked input, of any shapes that broadcast together.

    On checked input no step is NaN: eta m / h <= 1e300, so f is finite, and f' is finite or
    +inf (then the step is 0); the clamp keeps every step within [0.8 h, 1.2 h].
    """
    from .loops import newton_steps  # compiled on first use: `import sph_lib` stays light

    h, rho, drho_dh, m = np.broadcast_arrays(h, rho, drho_dh, np.asarray(m, dtype=float))
    flat = [np.ascontiguousarray(a, dtype=float).ravel() for a in (h, rho, drho_dh, m)]
    steps = newton_steps(flat[0], flat[1], flat[2], float(eta), flat[3]).reshape(h.shape)
    return steps[()] if steps.ndim == 0 else steps  # a number for numbers, as numpy gives


def _safeguarded_step(
    h: np.ndarray,
    rho: np.ndarray,
    drho_dh: np.ndarray,
    eta: float,
    m: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    tolerance: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One safeguarded Newton step (:mod:`sph_lib.loops`): new h, bracket [low, high], done.

    f < 0 means h is too small, f > 0 too large: the Newton step is taken only when it goes
    the way the sign of f says, else the largest allowed step that way; once the root is
    bracketed, a step that leaves the bracket is a bisection.
    """
    from .loops import safeguarded_steps

    masses = np.ascontiguousarray(np.broadcast_to(np.asarray(m, dtype=float), h.shape))
    return safeguarded_steps(h, rho, drho_dh, float(eta), masses, low, high, float(tolerance))


def adaptive_smoothing_lengths(
    x: Any,
    *,
    m: Any = 1.0,
    eta: float = 1.2,
    kernel: Kernel | str = M4,
    boundary: str | None = None,
    box: Any = None,
    tolerance: float = 1e-4,
    max_iterations: int = 100,
) -> AdaptiveSmoothing:
    """Solve :math:`h_i = \\eta m_i / \\rho_i`, :math:`\\rho_i = \\sum_j m_j W(r_{ij}, h_i)` in 1D.

    Starts from :math:`h_i = \\eta m_i / \\rho_i`, with :math:`\\rho_i` the density at the
    exercise's h (eta times the mean nearest-neighbour distance), and iterates Newton-Raphson
    for all particles at once.

    Parameters
    ----------
    x : array_like or ParticleIndex
        Particle positions, at least two distinct, in any order, or an index of them.
    m : float or array_like, default 1.0
        One mass for all particles, or one per particle; > 0.
    eta : float, default 1.2
        The parameter of h = eta (m / rho).
    kernel : Kernel or str, default M4
        Smoothing kernel.
    boundary : {"open", "mirror", "periodic"}, optional
        Walls, as in :func:`~sph_lib.density` (default "open", or the index's).
    box : tuple of float, optional
        The walls, for ``"mirror"`` and ``"periodic"`` (default (0.0, 1.0), or the index's).
    tolerance : float, default 1e-4
        Converged when the relative change of h in a step is below this.
    max_iterations : int, default 100
        Iterations before giving up.

    Returns
    -------
    AdaptiveSmoothing
        The smoothing lengths, the densities and the number of iterations.

    Raises
    ------
    ValueError
        On bad input (the message names the argument and the value).
    RuntimeError
        When some particles have not converged within ``max_iterations`` to ``tolerance``:
        the message names them (their indices in ``x``) and both settings.

    Examples
    --------
    >>> from sph_lib import uniform_positions
    >>> solved = adaptive_smoothing_lengths(uniform_positions(50), eta=2.0, boundary="periodic")
    >>> round(float(solved.h[0]) * 50, 6), solved.iterations
    (2.0, 1)
    """
    index = as_index(x, boundary, box, minimum=2)
    eta = as_positive_scalar(eta, "eta")
    tolerance = as_positive_scalar(tolerance, "tolerance")
    max_iterations = as_count(max_iterations, "max_iterations", minimum=1)
    masses = np.broadcast_to(as_masses(m, index.size), index.x.shape).astype(float)
    if np.any(masses <= 0):
        raise ValueError("m must be > 0 for adaptive smoothing lengths (h = eta m / rho)")
    kernel = get_kernel(kernel)
    self_term = kernel.normalisation(1) * float(kernel.shape(np.zeros(1))[0])
    if eta <= self_term:
        raise ValueError(
            f"eta must exceed the kernel's self-contribution sigma_1 w(0) = {self_term:.4g} "
            f"for h = eta m / rho to have a solution, got {eta!r}"
        )
    if index.boundary == "open" and self_term * masses.sum() <= eta * masses.max():
        raise ValueError(
            f"x holds too few particles for eta = {eta!r}: with open walls rho_i tends to "
            f"sigma_1 w(0) M / h = {self_term * masses.sum():.4g} / h, never above "
            f"eta m_i / h = {eta * masses.max():.4g} / h, so h would grow without bound"
        )
    h, rho, iterations = _solve(
        index, index.to_sorted(masses), eta, kernel, tolerance, max_iterations
    )
    return AdaptiveSmoothing(
        h=index.from_sorted(h), rho=index.from_sorted(rho), iterations=iterations
    )


def _solve(
    index: ParticleIndex,
    ms: np.ndarray,
    eta: float,
    kernel: Kernel,
    tolerance: float,
    max_iterations: int,
) -> tuple[np.ndarray, np.ndarray, int]:
    """The h solve on checked input, in sorted order: h, rho and the iterations made.

    One index for the whole solve: the positions are sorted once, and the ghosts are built
    once for the largest h a step can reach (a ghost beyond the reach adds exactly 0).
    """
    xs = index.sorted
    sigma = kernel.normalisation(1)
    # start from h_i = eta m_i / rho_i with rho_i the density at the exercise's one h: one cheap
    # pass (one kernel value per pair) that puts most particles a Newton step from the root
    h_exercise = _smoothing_length_sorted(xs, eta)
    if index.boundary != "open":
        h_exercise = min(h_exercise, (index.box[1] - index.box[0]) / kernel.support)
    _check_scales(index, h_exercise, ms, None)
    h = eta * ms / _density_sorted(index, h_exercise, ms, kernel)
    as_length_array(h, "m (the starting h_i = eta m_i / rho_i)")
    check_mass_per_length(ms, h)

    def q_dw(q: np.ndarray) -> np.ndarray:  # q w'(q); the slope sums d w + q w'(q), d = 1
        return q * kernel.shape_derivative(q)

    active = np.arange(xs.size)
    low, high = np.zeros_like(h), np.full_like(h, np.inf)
    iterations = 0
    terms = (Term(kernel.shape), Term(q_dw))
    equal_masses = bool(np.all(ms == ms[0]))
    for iterations in range(1, max_iterations + 1):  # noqa: B007 - reported below
        # ghosts for the largest h a step can reach; they carry their originals' h
        sources = index.sources(1.2 * kernel.support * float(h.max()))
        real = sources.real
        source_h = sources.spread(h)
        reach = support_reach(source_h, kernel, sources.scale)
        weights = None if equal_masses else sources.spread(ms)[np.newaxis]  # one mass: sum w
        dense = active.size == xs.size  # every particle active: slices, no index lists
        h_a = h if dense else h[active]
        columns = real if dense else active + real.start
        # while more than half are active, whole blocks are cheaper than index lists
        targets = real if 2 * active.size > xs.size else columns
        sums, q_dw_sums = pair_sums(sources.x, weights, 1.0 / source_h, reach, terms, targets)[
            :, columns
        ] * (ms[0] if weights is None else 1.0)
        done = np.empty(active.size, dtype=bool)
        for start in range(0, active.size, BLOCK):  # in blocks: the temporaries stay in cache
            part = slice(start, start + BLOCK)
            chunk = part if dense else active[part]
            h_c = h_a[part]
            h[chunk], low[chunk], high[chunk], done[part] = _safeguarded_step(
                h_c,
                sigma / h_c * sums[part],
                -sigma / h_c**2 * (sums[part] + q_dw_sums[part]),
                eta,
                ms[chunk],
                low[chunk],
                high[chunk],
                tolerance,
            )
        active = active[~done]
        if active.size == 0:
            break
    if active.size:
        shown = ", ".join(str(int(i)) for i in index.order[active[:8]])
        more = "" if active.size <= 8 else f" and {active.size - 8} more"
        raise RuntimeError(
            f"adaptive_smoothing_lengths did not converge: h_i = eta m_i / rho_i for "
            f"{active.size} particle(s) of x (indices {shown}{more}) still changed by more "
            f"than tolerance={tolerance!r} after max_iterations={max_iterations}"
        )
    # the density with the final h, for every particle
    sources = index.sources(kernel.support * float(h.max()))
    source_h = sources.spread(h)
    reach = support_reach(source_h, kernel, sources.scale)
    real = sources.real
    rho = (
        sigma
        / h
        * pair_sums(
            sources.x, sources.spread(ms)[np.newaxis], 1.0 / source_h, reach, terms[:1], real
        )[0, real]
    )
    return h, rho, iterations
