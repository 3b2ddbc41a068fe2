"""Density, h and the grad-h term Omega (Price 2012, eqs. 10-12), on a pair list.

:math:`\\rho_a = \\sum_b m W(x_{ab}, h_a)` with :math:`h_a = \\eta m / \\rho_a` (1D), solved
together by the library's safeguarded Newton step (:mod:`sph_lib.adaptive`: Newton clamped to
[0.8 h, 1.2 h], bisection inside a bracket of the root once it has one), started from the
previous step's h. The grad-h term is

.. math::

    \\Omega_a = 1 - \\frac{\\partial h_a}{\\partial \\rho_a} \\sum_b m
    \\frac{\\partial W_{ab}(h_a)}{\\partial h_a}
    = 1 + \\frac{h_a}{\\rho_a} \\frac{\\partial \\rho_a}{\\partial h_a}

(1D, where :math:`\\partial h/\\partial\\rho = -h/\\rho`).

Pairs are found in sorted order, each particle walking out by offsets k = 1, 2, ... to its
first one out of reach (:func:`sph_lib.loops.pair_list`, compiled), so the cost per particle
per step does not depend on N. They are searched to ``MARGIN`` times the support so that h
may grow before the list is rebuilt. numpy evaluates the kernel over the gather entries; the
sums and the Newton step are one compiled pass (:func:`sph_lib.loops.density_iteration`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..kernels import Kernel

__all__ = [
    "HEADROOM",
    "H_TOLERANCE",
    "MARGIN",
    "MAX_ITERATIONS",
    "Pairs",
    "solve_density",
]

MARGIN = 1.25
"""Pairs are searched to 1.25 x the support so h may grow before a rebuild."""

H_TOLERANCE = 1e-6
"""Relative change of h at which the density iteration stops."""

MAX_ITERATIONS = 100
"""Iterations of the density before the scheme gives up."""

HEADROOM = 1.05
"""A list is reused only if it would still hold with every h 5 % larger: the iteration moves
h, and a list that stops holding after it means the iteration is done again on a new one."""


@functools.cache
def _self_value(shape: Callable[[np.ndarray], np.ndarray]) -> float:
    """w(0) of a kernel's shape, computed once per shape."""
    return float(shape(np.zeros(1))[0])


class DensityNotConverged(Exception):
    """The h-rho iteration did not converge (the integrator names the step and t)."""


@dataclass
class Pairs:
    """Pairs (i, j) of particles and ghosts, by label (real particles 0..n-1, ghosts >= n).

    ``dx`` is x_i - x_j, ``r`` = |dx|; ``pi``, ``pj`` the parents (the real particle whose
    state a ghost carries); ``sign_i``, ``sign_j`` the velocity signs (-1 for a mirror ghost).
    What the sums need of the labels alone is kept with them, for every step that reuses the
    list: ``ti``, ``tj`` the bins of a pair's ends (0 for a ghost), ``real_i``, ``real_j``
    1.0 for a real end and 0.0 for a ghost; ``gather`` the entries (i, then j, real ends
    only) of the density's gather sums, as indices into the pairs, and ``gather_targets``
    their particles.
    """

    i: np.ndarray
    j: np.ndarray
    dx: np.ndarray
    r: np.ndarray
    pi: np.ndarray
    pj: np.ndarray
    sign_i: np.ndarray
    sign_j: np.ndarray
    n: int
    si: np.ndarray  # the pair's ends in the extended, sorted list
    sj: np.ndarray
    ext_parent: np.ndarray  # per extended entry: its particle, the sign and shift of x
    ext_sign: np.ndarray
    ext_shift: np.ndarray
    x_build: np.ndarray  # the positions and the h the list was built for
    h_build: np.ndarray
    ti: np.ndarray
    tj: np.ndarray
    real_i: np.ndarray
    real_j: np.ndarray
    gather: np.ndarray
    gather_targets: np.ndarray

    def moved_to(self, x: np.ndarray) -> Pairs:
        """The same pairs with the separations of positions ``x`` (same order and ghosts)."""
        xe = self.ext_shift + self.ext_sign * x[self.ext_parent]
        dx = xe[self.si] - xe[self.sj]
        return replace(self, dx=dx, r=np.abs(dx))

    def still_holds(self, x: np.ndarray, h: np.ndarray, support: float) -> bool:
        """Every pair within the support of h at x is in the list (see :func:`solve_density`).

        A pair (or ghost) missing from the list was at least ``MARGIN`` times the support of
        its wider end apart when the list was built, and has closed in by at most twice the
        largest displacement since. So the list holds while, for every particle a,
        support h_a + 2 max|x - x_build| < ``MARGIN`` support h_a(build).
        """
        moved = float(np.abs(x - self.x_build).max())
        slack = float((support * h - support * MARGIN * self.h_build).max())
        return slack + 2.0 * moved < 0.0


def build_pairs(x: np.ndarray, h: np.ndarray, kernel: Kernel, boundary) -> Pairs:
    """The pairs within ``MARGIN`` times the support of either end, ghosts included."""
    from ..loops import pair_arrays, pair_list  # compiled on first use

    n = x.size
    xe, labels, parent, sign_v = boundary.extend(x, kernel.support * MARGIN * float(h.max()))
    reach = kernel.support * MARGIN * h[parent[labels]]
    si, sj = pair_list(xe, reach)
    i, j, si, sj, dx, r, pi, pj, sign_i, sign_j, ti, tj, real_i, real_j, gather, targets = (
        pair_arrays(si, sj, xe, labels, parent, sign_v, n)
    )
    ext_parent, ext_sign = parent[labels], sign_v[labels]
    return Pairs(
        i=i,
        j=j,
        dx=dx,
        r=r,
        pi=pi,
        pj=pj,
        sign_i=sign_i,
        sign_j=sign_j,
        n=n,
        si=si,
        sj=sj,
        ext_parent=ext_parent,
        ext_sign=ext_sign,
        ext_shift=xe - ext_sign * x[ext_parent],
        x_build=x.copy(),
        h_build=h.copy(),
        ti=ti,
        tj=tj,
        real_i=real_i,
        real_j=real_j,
        gather=gather,
        gather_targets=targets,
    )


def solve_density(
    x: np.ndarray,
    m: float,
    h_guess: np.ndarray,
    kernel: Kernel,
    eta: float,
    boundary,
    tolerance: float = H_TOLERANCE,
    previous: Pairs | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, Pairs]:
    """rho, h, Omega and the pair list for sorted x (module docstring).

    The list of the previous step (``previous``, same order of the particles) is used again
    while it still holds every pair within the support: while each particle's support plus
    twice the largest displacement since the list was built stays below ``MARGIN`` times
    the support it was built for (a Verlet list, :meth:`Pairs.still_holds`), with
    ``HEADROOM`` for the h the iteration is about to find. Pairs beyond the support add
    exact zeros, so reusing changes no number.

    Raises
    ------
    DensityNotConverged
        If some h has not converged in ``MAX_ITERATIONS`` iterations.
    """
    from ..loops import density_iteration  # compiled on first use

    sigma = kernel.normalisation(1)
    w0 = _self_value(kernel.shape)
    n = x.size
    h = h_guess.copy()
    support = kernel.support
    reuse = previous is not None and previous.still_holds(x, HEADROOM * h, support)
    while True:  # build pairs for h up to MARGIN x h_build; rebuild if h outgrows them
        if reuse:
            pairs = previous.moved_to(x)
        else:
            h_build = h.copy()
            pairs = build_pairs(x, h_build, kernel, boundary)
        # density iteration on the fixed pair list (gather: each particle with its own h);
        # after each pass only the pairs of the particles not yet converged are summed again
        targets, distances = pairs.gather_targets, pairs.r[pairs.gather]
        q = distances / h[targets]
        active = np.ones(n, dtype=bool)
        rho, drho_dh = np.empty(n), np.empty(n)
        low, high = np.zeros(n), np.full(n, np.inf)
        for _ in range(MAX_ITERATIONS):
            # numpy evaluates the kernel (any kernel); the sums and the Newton step are one
            # compiled pass (sph_lib.loops), which drops the particles that converged
            targets, distances, q, remaining = density_iteration(
                targets,
                distances,
                q,
                kernel.shape(q),
                kernel.shape_derivative(q),
                active,
                h,
                rho,
                drho_dh,
                low,
                high,
                m,
                sigma,
                w0,
                eta,
                tolerance,
            )
            if remaining == 0:
                break
        else:
            raise DensityNotConverged(
                f"the density iteration did not converge for {int(active.sum())} particle(s) "
                f"in {MAX_ITERATIONS} iterations"
            )
        if reuse:
            if pairs.still_holds(x, h, support):
                break
            reuse = False
            h = h_guess.copy()
        elif (h <= MARGIN * h_build).all():
            break
    omega = 1.0 + h / rho * drho_dh
    return rho, h, omega, pairs
