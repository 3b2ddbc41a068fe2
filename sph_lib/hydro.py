"""SPH hydrodynamics in 1D: the Sod shock tube (Price 2012, secs. 2-4; Phantom, Price et al. 2018).

Equal-mass particles fill [-0.5, 0.5]: the left state for x < 0, the right for x > 0, so the
spacing ratio is the density ratio. Each step:

1. **Density and h** (Price 2012, eqs. 10-12): :math:`\\rho_a = \\sum_b m W(x_{ab}, h_a)` with
   :math:`h_a = \\eta m / \\rho_a`, solved together by the library's safeguarded Newton step
   (:func:`~sph_lib.adaptive.newton_update`), started from the previous step's h. The grad-h
   term is :math:`\\Omega_a = 1 - \\frac{\\partial h_a}{\\partial \\rho_a} \\sum_b m
   \\frac{\\partial W_{ab}(h_a)}{\\partial h_a} = 1 + \\frac{h_a}{\\rho_a}
   \\frac{\\partial \\rho_a}{\\partial h_a}`
   (1D, where :math:`\\partial h/\\partial\\rho = -h/\\rho`).
2. **Forces from the Lagrangian** :math:`L = \\sum_a m (\\tfrac12 v_a^2 - u_a(\\rho_a))`
   (Price 2012, eqs. 33-35), with :math:`\\nabla_a W_{ab} = \\hat r_{ab} F_{ab}`,
   :math:`F = \\sigma_1 h^{-2} w'(q)`:

   .. math::

       \\frac{dv_a}{dt} = -\\sum_b m \\left[\\frac{P_a + q^a_{ab}}{\\Omega_a \\rho_a^2} F_{ab}(h_a)
           + \\frac{P_b + q^b_{ab}}{\\Omega_b \\rho_b^2} F_{ab}(h_b)\\right] \\hat r_{ab},
       \\qquad
       \\frac{du_a}{dt} = \\sum_b m \\frac{P_a + q^a_{ab}}{\\Omega_a \\rho_a^2}
           v_{ab} \\cdot \\hat r_{ab} F_{ab}(h_a) + \\Lambda_a.

3. **Artificial viscosity**, signal-velocity form (Monaghan 1997; as in Phantom, Price et al.
   2018, eqs. 40-41): for approaching pairs (:math:`v_{ab}\\cdot\\hat r_{ab} < 0`)
   :math:`q^a_{ab} = -\\tfrac12 \\rho_a v_{\\rm sig,a}\\, v_{ab}\\cdot\\hat r_{ab}` with
   :math:`v_{\\rm sig,a} = \\alpha c_a + \\beta |v_{ab}\\cdot\\hat r_{ab}|`; zero otherwise.
4. **Artificial conductivity** (Price 2008):
   :math:`\\Lambda_a = \\sum_b m \\alpha_u v^u_{\\rm sig} (u_a - u_b) \\tfrac12
   [F_{ab}(h_a)/(\\Omega_a\\rho_a) + F_{ab}(h_b)/(\\Omega_b\\rho_b)]`,
   :math:`v^u_{\\rm sig} = \\sqrt{|P_a - P_b| / \\bar\\rho_{ab}}`.
5. **Kick-drift-kick leapfrog** with :math:`\\Delta t = \\min_a C h_a / v^{\\rm dt}_{\\rm sig,a}`,
   :math:`v^{\\rm dt}_{\\rm sig,a} = \\max_b [\\max(c_a, c_b)
   + 2 \\max(0, -v_{ab}\\cdot\\hat r_{ab})]`,
   and a force limit :math:`0.25 \\sqrt{h_a / |a_a|}`.

**Walls: mirror ghosts.** Every particle within reach of a wall at x = -0.5 or 0.5 has a ghost
reflected across it, with the same density, h, thermal energy and pressure and the velocity
reversed. That is a reflecting wall exactly at the box edge: the ghost pairs cancel in the
energy (the walls do no work), the density next to the wall is the interior one (lesson 06),
and nothing has to be set by hand. Fixed boundary particles would need their own frozen state
and a layer of at least one kernel radius, and they do work on the gas if it moves. The walls
push on the gas (pressure 1 on the left, 0.1 on the right in Sod), so total momentum is not
conserved: it grows as :math:`(P_L - P_R)\\, t` while no wave has reached a wall.

Pairs are found per step in sorted order (offsets k = 1, 2, ... with shrinking active sets),
vectorised with numpy, so the cost per particle per step does not depend on N.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validation import (
    _describe,
    as_bounded_scalar,
    as_box,
    as_count,
    as_gamma,
    as_positive_scalar,
    as_real_array,
    as_state,
    check_allocation,
)
from .adaptive import newton_update
from .kernels import Kernel, get_kernel
from .neighbours import sorted_order
from .riemann import exact_riemann

__all__ = [
    "BOX",
    "MAX_COURANT",
    "MAX_DISSIPATION",
    "T_END_MAX",
    "SPHState",
    "ShockTubeParticles",
    "ShockTubeRun",
    "courant_time_step",
    "l1_errors",
    "run_shock_tube",
    "shock_tube_particles",
    "sph_derivatives",
]

BOX = (-0.5, 0.5)
"""The tube: walls at x = -0.5 and x = 0.5, the diaphragm at x = 0."""

MAX_COURANT = 0.6
"""Largest Courant factor accepted. Measured on Sod, n_left = 200, to t = 0.2: the energy error
is 1e-5 at C = 0.3 and 0.5, 1e-4 at 0.6, then 9e-3 at 0.8 and 1.1e-2 at 1.0, where only the force
limit on dt keeps the run from blowing up and the L1 errors grow by 60-70 %."""

MAX_DISSIPATION = {"alpha": 2.0, "beta": 4.0, "alpha_u": 2.0}
"""Largest alpha, beta and alpha_u accepted: twice the defaults. The time step does not grow
with them, so stronger dissipation needs a smaller step. Measured on Sod, n_left = 100, to
t = 0.2: energy conserved to 2.0e-5 at (1, 2, 1), 1.7e-5 at (2, 4, 2), 3.4e-4 at (3, 6, 3);
at (5, 10, 5) u turns negative at t = 0.022 and at (10, 20, 10) at t = 0.006."""

T_END_MAX = 1e100
"""Largest end time accepted (the step count is checked against max_steps before the run)."""

_BYTES_PER_PARTICLE = 4096
"""Memory per particle of a run (pair lists with their margin, temporaries), used to refuse a
run before allocating it: about three times the peak measured by tracemalloc on Sod (1.36 KB
per particle at n_left = 2000, 0.95 KB at 20000)."""

_MARGIN = 1.25  # pairs are searched to 1.25 x the support so h may grow before a rebuild
_H_TOLERANCE = 1e-6  # relative change of h at which the density iteration stops
_FORCE_FACTOR = 0.25  # the force time step 0.25 sqrt(h / |a|), as in Phantom


@dataclass(frozen=True)
class ShockTubeParticles:
    """One snapshot of the particles, sorted by position.

    Parameters
    ----------
    t : float
        Time.
    x : numpy.ndarray
        Positions, ascending.
    rho : numpy.ndarray
        Densities.
    v : numpy.ndarray
        Velocities.
    p : numpy.ndarray
        Pressures.
    u : numpy.ndarray
        Specific thermal energies.
    h : numpy.ndarray
        Smoothing lengths.
    m : float
        The mass of every particle.
    """

    t: float
    x: np.ndarray
    rho: np.ndarray
    v: np.ndarray
    p: np.ndarray
    u: np.ndarray
    h: np.ndarray
    m: float


@dataclass(frozen=True)
class ShockTubeRun:
    """Result of :func:`run_shock_tube`.

    Parameters
    ----------
    final : ShockTubeParticles
        The particles at ``t_end`` (also as ``run.x``, ``run.rho``, ``run.v``, ``run.p``,
        ``run.u``, ``run.h``).
    times : numpy.ndarray
        Time after each step, starting with 0.
    energy : numpy.ndarray
        Total energy :math:`\\sum m (v^2/2 + u)` at ``times``.
    momentum : numpy.ndarray
        Total momentum :math:`\\sum m v` at ``times``.
    snapshots : list of ShockTubeParticles
        The states at the requested times.
    left : tuple of float
        The initial (rho, v, p) left of x = 0.
    right : tuple of float
        The initial (rho, v, p) right of x = 0.
    gamma : float
        Ratio of specific heats.
    settings : dict
        The kernel, eta, alpha, beta, alpha_u, courant, n_left and n_right used.
    """

    final: ShockTubeParticles
    times: np.ndarray
    energy: np.ndarray
    momentum: np.ndarray
    snapshots: list[ShockTubeParticles]
    left: tuple[float, float, float]
    right: tuple[float, float, float]
    gamma: float
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def x(self) -> np.ndarray:
        return self.final.x

    @property
    def rho(self) -> np.ndarray:
        return self.final.rho

    @property
    def v(self) -> np.ndarray:
        return self.final.v

    @property
    def p(self) -> np.ndarray:
        return self.final.p

    @property
    def u(self) -> np.ndarray:
        return self.final.u

    @property
    def h(self) -> np.ndarray:
        return self.final.h

    @property
    def steps(self) -> int:
        """Number of time steps taken."""
        return self.times.size - 1

    @property
    def energy_error(self) -> float:
        """Largest relative change of the total energy over the run."""
        return float(np.max(np.abs(self.energy - self.energy[0])) / abs(self.energy[0]))


@dataclass(frozen=True)
class SPHState:
    """Everything :func:`sph_derivatives` computes for one configuration (sorted particles).

    Parameters
    ----------
    rho : numpy.ndarray
        Summation densities.
    h : numpy.ndarray
        Smoothing lengths, h = eta m / rho.
    omega : numpy.ndarray
        Grad-h terms Omega.
    p : numpy.ndarray
        Pressures (gamma - 1) rho u.
    c : numpy.ndarray
        Sound speeds.
    dvdt : numpy.ndarray
        Accelerations.
    dudt : numpy.ndarray
        Rates of change of the thermal energy.
    dt : float
        The time step allowed (Courant and force limits).
    pairs : int
        Number of pairs (ghost pairs included).
    """

    rho: np.ndarray
    h: np.ndarray
    omega: np.ndarray
    p: np.ndarray
    c: np.ndarray
    dvdt: np.ndarray
    dudt: np.ndarray
    dt: float
    pairs: int


def _min_per_side(kernel: Kernel, eta: float) -> int:
    """Particles each side needs: two kernel diameters, 2 * ceil(2 R eta)."""
    return 2 * math.ceil(2.0 * kernel.support * eta)


def shock_tube_particles(
    left: Any,
    right: Any,
    n_left: int = 400,
    gamma: float = 1.4,
    *,
    minimum: int = 2,
    reason: str = "",
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Equal-mass particles on [-0.5, 0.5]: positions, velocities, thermal energies, mass.

    The left half holds ``n_left`` particles at spacing 0.5 / n_left, so m = rho_L 0.5 / n_left;
    the right half holds round(0.5 rho_R / m) particles at even spacing (50 for Sod with
    n_left = 400). Both lattices are cell-centred, so mirror ghosts continue them at the walls.
    u = p / ((gamma - 1) rho) with each side's own density.

    Parameters
    ----------
    left, right : tuple of float
        (rho, v, p) of each side.
    n_left : int, default 400
        Particles in the left half.
    gamma : float, default 1.4
        Ratio of specific heats, > 1.
    minimum : int, default 2
        Fewest particles allowed on either side.
    reason : str, default ""
        Why ``minimum`` is what it is, for the message when a side has fewer.

    Returns
    -------
    tuple
        (x, v, u, m).

    Raises
    ------
    ValueError
        On bad states, gamma, or too few particles on a side (the message names n_left).

    Examples
    --------
    >>> x, v, u, m = shock_tube_particles((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 400)
    >>> x.size, m, float(x[400] - x[399]) > 0
    (450, 0.00125, True)
    """
    (rho_l, v_l, p_l), (rho_r, v_r, p_r) = as_state(left, "left"), as_state(right, "right")
    gamma = as_gamma(gamma)
    minimum = as_count(minimum, "minimum", minimum=2)
    n_left = as_count(n_left, "n_left", minimum=minimum)
    check_allocation(n_left * _BYTES_PER_PARTICLE, "n_left", n_left)  # before any float of it
    half = 0.5
    m = rho_l * half / n_left
    n_right = round(half * rho_r / m)
    densities = f"left rho = {rho_l!r}, right rho = {rho_r!r}"
    if n_right < minimum:
        need = math.ceil(minimum * rho_l / rho_r)
        raise ValueError(
            f"n_left must be >= {need} for these densities: n_left={n_left} leaves "
            f"{n_right} particle(s) on the right (need >= {minimum}"
            f"{': ' + reason if reason else ''}; {densities})"
        )
    try:
        check_allocation((n_left + n_right) * _BYTES_PER_PARTICLE, "n_left", n_left)
    except ValueError as error:
        raise ValueError(f"{error} ({n_left + n_right} particles: {densities})") from None
    dx_l, dx_r = half / n_left, half / n_right
    x = np.concatenate(
        [-half + (np.arange(n_left) + 0.5) * dx_l, (np.arange(n_right) + 0.5) * dx_r]
    )
    v = np.concatenate([np.full(n_left, v_l), np.full(n_right, v_r)])
    u_l, u_r = p_l / ((gamma - 1) * rho_l), p_r / ((gamma - 1) * rho_r)
    u = np.concatenate([np.full(n_left, u_l), np.full(n_right, u_r)])
    return x, v, u, m


def _mirror_ghosts(x: np.ndarray, reach: float) -> np.ndarray:
    """Indices of the particles that get a ghost at the left wall, then at the right wall."""
    a, b = BOX
    return np.concatenate([np.flatnonzero(x < a + reach), np.flatnonzero(x > b - reach)])


def _pair_list(xs: np.ndarray, reach: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All pairs (i < j) of sorted ``xs`` with x_j - x_i < max(reach_i, reach_j).

    Two sweeps over offsets k in sorted order: forward, i finds j = i + k within reach_i;
    backward, j finds i = j - k within reach_j but beyond reach_i (so no pair comes twice).
    A particle leaves a sweep at its first offset out of reach, so the work is O(N neighbours).
    """
    n = xs.size
    first, second = [], []
    active = np.arange(n - 1)
    k = 1
    while active.size:
        d = xs[active + k] - xs[active]
        inside = d < reach[active]
        active = active[inside]
        first.append(active)
        second.append(active + k)
        k += 1
        active = active[active + k < n]
    active = np.arange(1, n)
    k = 1
    while active.size:
        d = xs[active] - xs[active - k]
        inside = d < reach[active]
        active = active[inside]
        new = d[inside] >= reach[active - k]
        first.append(active[new] - k)
        second.append(active[new])
        k += 1
        active = active[active - k >= 0]
    return np.concatenate(first), np.concatenate(second)


def _courant_step(
    c: np.ndarray,
    h: np.ndarray,
    targets_i: np.ndarray,
    targets_j: np.ndarray,
    inside_i: np.ndarray,
    inside_j: np.ndarray,
    vsig_pair: np.ndarray,
    courant: float,
) -> float:
    """C min_a h_a / v_sig,a with v_sig,a the largest of c_a and its pairs' signal speeds."""
    vsig = c.copy()
    np.maximum.at(vsig, targets_i, vsig_pair[inside_i])
    np.maximum.at(vsig, targets_j, vsig_pair[inside_j])
    return courant * float(np.min(h / vsig))


def courant_time_step(
    x: Any, v: Any, c: Any, h: Any, courant: float = 0.3, kernel: Kernel | str = "M4"
) -> float:
    """The Courant time step of the shock tube (module docstring, item 5), open boundaries.

    :math:`\\Delta t = C \\min_a h_a / v_{\\rm sig,a}`, :math:`v_{\\rm sig,a} = \\max_b
    [\\max(c_a, c_b) + 2 \\max(0, -v_{ab} \\cdot \\hat r_{ab})]` over b = a and the neighbours
    within the support of :math:`h_a`.

    Parameters
    ----------
    x, v, c, h : array_like
        Positions (ascending), velocities, sound speeds and smoothing lengths.
    courant : float, default 0.3
        The Courant factor C.
    kernel : Kernel or str, default "M4"
        Sets the support.

    Returns
    -------
    float
        The time step.

    Examples
    --------
    >>> round(courant_time_step([0.0, 0.1, 0.2], [0.0, 0.0, 0.0], [1.0, 1.0, 2.0], [0.1] * 3), 4)
    0.015
    """
    x, v, c, h = (np.asarray(a, dtype=float) for a in (x, v, c, h))
    support = get_kernel(kernel).support
    i, j = _pair_list(x, support * h)
    r = x[j] - x[i]
    vr = (v[i] - v[j]) * np.sign(x[i] - x[j])
    vsig_pair = np.maximum(c[i], c[j]) + 2.0 * np.abs(np.minimum(vr, 0.0))
    inside_i, inside_j = r < support * h[i], r < support * h[j]
    return _courant_step(c, h, i[inside_i], j[inside_j], inside_i, inside_j, vsig_pair, courant)


def sph_derivatives(
    x: np.ndarray,
    v: np.ndarray,
    u: np.ndarray,
    m: float,
    h_guess: np.ndarray,
    *,
    gamma: float = 1.4,
    kernel: Kernel | str = "M4",
    eta: float = 1.2,
    alpha: float = 1.0,
    beta: float = 2.0,
    alpha_u: float = 1.0,
    courant: float = 0.3,
) -> SPHState:
    """Density, h, Omega, pressure and the time derivatives of v and u for sorted particles.

    Parameters
    ----------
    x, v, u : numpy.ndarray
        Positions (ascending, inside the box), velocities and specific thermal energies.
    m : float
        The particle mass.
    h_guess : numpy.ndarray
        Starting smoothing lengths (the previous step's).
    gamma : float, default 1.4
        Ratio of specific heats.
    kernel : Kernel or str, default "M4"
        Smoothing kernel.
    eta : float, default 1.2
        The parameter of h = eta m / rho.
    alpha : float, default 1.0
        Viscosity parameter alpha (0: off).
    beta : float, default 2.0
        Viscosity parameter beta.
    alpha_u : float, default 1.0
        Conductivity parameter (0: off).
    courant : float, default 0.3
        Courant factor of the time step.

    Returns
    -------
    SPHState
        The densities, h, Omega, pressures, sound speeds, dv/dt, du/dt and the time step.
    """
    kernel = get_kernel(kernel)
    sigma, support = kernel.normalisation(1), kernel.support
    w0 = float(kernel.shape(np.zeros(1))[0])
    n = x.size
    h = h_guess.copy()
    while True:  # build pairs for h up to _MARGIN x h_build; rebuild if h outgrows them
        h_build = h.copy()
        ghosts = _mirror_ghosts(x, support * _MARGIN * float(h.max()))
        a, b = BOX
        parent = np.concatenate([np.arange(n), ghosts])
        gx = np.where(x[ghosts] < 0.5 * (a + b), 2 * a - x[ghosts], 2 * b - x[ghosts])
        xe = np.concatenate([x, gx])
        sign_v = np.concatenate([np.ones(n), -np.ones(ghosts.size)])
        order = sorted_order(xe)
        order = np.arange(xe.size) if order is None else order
        reach = support * _MARGIN * h_build[parent[order]]
        i, j = _pair_list(xe[order], reach)
        i, j = order[i], order[j]
        keep = (i < n) | (j < n)  # no ghost-ghost pairs
        i, j = i[keep], j[keep]
        dx = xe[i] - xe[j]
        r = np.abs(dx)
        real_i, real_j = (i < n).astype(float), (j < n).astype(float)
        pi, pj = parent[i], parent[j]
        ti, tj = np.where(i < n, i, 0), np.where(j < n, j, 0)  # ghost ends add zero weight
        # density iteration on the fixed pair list (gather: each particle with its own h);
        # after each pass only the pairs of the particles not yet converged are summed again
        real_i_mask, real_j_mask = i < n, j < n
        targets = np.concatenate([i[real_i_mask], j[real_j_mask]])
        distances = np.concatenate([r[real_i_mask], r[real_j_mask]])
        active = np.ones(n, dtype=bool)
        rho, drho_dh = np.empty(n), np.empty(n)
        for _ in range(100):
            q = distances / h[targets]
            w = kernel.shape(q)
            slope = w + q * kernel.shape_derivative(q)
            idx = np.flatnonzero(active)
            h_a = h[idx]
            rho[idx] = m * sigma / h_a * (w0 + np.bincount(targets, w, n)[idx])
            drho_dh[idx] = -m * sigma / h_a**2 * (w0 + np.bincount(targets, slope, n)[idx])
            new = newton_update(h_a, rho[idx], drho_dh[idx], eta, m)
            done = np.abs(new - h_a) < _H_TOLERANCE * h_a
            h[idx[~done]] = new[~done]
            active[idx[done]] = False
            if not active.any():
                break
            keep = active[targets]
            targets, distances = targets[keep], distances[keep]
        else:
            raise ValueError("sph_derivatives: the density iteration did not converge")
        if np.all(h <= _MARGIN * h_build):
            break
    omega = 1.0 + h / rho * drho_dh
    p = (gamma - 1.0) * rho * u
    c = np.sqrt(gamma * p / rho)

    unit = np.sign(dx)
    hi, hj = h[pi], h[pj]
    fi = sigma / hi**2 * kernel.shape_derivative(r / hi)  # dW/dr with h_i, <= 0
    fj = sigma / hj**2 * kernel.shape_derivative(r / hj)
    vi, vj = v[pi] * sign_v[i], v[pj] * sign_v[j]
    vr = (vi - vj) * unit  # v_ij . r_ij-hat
    approaching = np.minimum(vr, 0.0)
    ci, cj = c[pi], c[pj]
    rhoi, rhoj = rho[pi], rho[pj]
    qi = -0.5 * rhoi * (alpha * ci + beta * np.abs(vr)) * approaching
    qj = -0.5 * rhoj * (alpha * cj + beta * np.abs(vr)) * approaching
    gi = fi / (omega[pi] * rhoi**2)
    gj = fj / (omega[pj] * rhoj**2)
    force = m * ((p[pi] + qi) * gi + (p[pj] + qj) * gj) * unit
    dvdt = np.bincount(ti, -force * real_i, n) + np.bincount(tj, force * real_j, n)
    work_i = m * (p[pi] + qi) * gi * vr
    work_j = m * (p[pj] + qj) * gj * vr
    dudt = np.bincount(ti, work_i * real_i, n) + np.bincount(tj, work_j * real_j, n)
    if alpha_u > 0:
        vsig_u = np.sqrt(np.abs(p[pi] - p[pj]) / (0.5 * (rhoi + rhoj)))
        bracket = 0.5 * (fi / (omega[pi] * rhoi) + fj / (omega[pj] * rhoj))
        heat = m * alpha_u * vsig_u * (u[pi] - u[pj]) * bracket
        dudt += np.bincount(ti, heat * real_i, n) - np.bincount(tj, heat * real_j, n)
    # time step: signal speed over each particle's neighbours (only pairs within its support)
    dt_courant = _courant_step(
        c,
        h,
        ti[(real_i > 0) & (r < support * hi)],
        tj[(real_j > 0) & (r < support * hj)],
        (real_i > 0) & (r < support * hi),
        (real_j > 0) & (r < support * hj),
        np.maximum(ci, cj) + 2.0 * np.abs(approaching),
        courant,
    )
    accel = np.abs(dvdt)
    with np.errstate(divide="ignore"):
        dt_force = _FORCE_FACTOR * float(np.min(np.sqrt(h / accel)))
    return SPHState(
        rho=rho,
        h=h,
        omega=omega,
        p=p,
        c=c,
        dvdt=dvdt,
        dudt=dudt,
        dt=min(dt_courant, dt_force),
        pairs=int(i.size),
    )


def _as_snapshot_times(snapshots: Any, t_end: float) -> list[float]:
    """The requested snapshot times, ascending, each in [0, t_end]."""
    if snapshots is None:
        return []
    times = as_real_array(snapshots, "snapshots", "times")
    if times.ndim > 1:
        raise ValueError(f"snapshots must be a sequence of times, got shape {times.shape}")
    for t in sorted(float(t) for t in np.atleast_1d(times)):
        if not 0.0 <= t <= t_end:
            raise ValueError(f"snapshots must lie in [0, t_end={t_end!r}], got {t!r}")
    return sorted(float(t) for t in np.atleast_1d(times))


def _check_steps(
    left: tuple[float, float, float],
    right: tuple[float, float, float],
    gamma: float,
    eta: float,
    courant: float,
    t_end: float,
    max_steps: int,
    n_left: int,
    n_right: int,
) -> None:
    """Refuse a run whose very first time step already needs more than ``max_steps`` steps.

    The first step is at most :math:`C h_a / v_{\\rm sig,a}` for every particle a: one in the
    interior of each side (the sound speed), the one at each wall (its mirror ghost approaches
    at twice its speed into the wall) and the pair across the diaphragm.
    """
    (rho_l, v_l, p_l), (rho_r, v_r, p_r) = left, right
    c_l, c_r = math.sqrt(gamma * p_l / rho_l), math.sqrt(gamma * p_r / rho_r)
    h_l, h_r = eta * 0.5 / n_left, eta * 0.5 / n_right
    dt = courant * min(
        h_l / (c_l + 4.0 * max(0.0, -v_l)),
        h_r / (c_r + 4.0 * max(0.0, v_r)),
        max(h_l, h_r) / (max(c_l, c_r) + 2.0 * max(0.0, v_l - v_r)),
    )
    dt *= 1.01  # h converges to within its tolerance, not exactly to eta dx
    if t_end / dt > max_steps:
        raise ValueError(
            f"max_steps = {max_steps} is too few for t_end = {t_end!r}: the first time step is "
            f"at most {dt:.3g} (set by left, right, gamma, n_left, eta and courant), so the "
            f"run needs at least {t_end / dt:.3g} steps"
        )


def run_shock_tube(
    left: Any = (1.0, 0.0, 1.0),
    right: Any = (0.125, 0.0, 0.1),
    n_left: int = 400,
    t_end: float = 0.2,
    gamma: float = 1.4,
    kernel: Kernel | str = "M4",
    eta: float = 1.2,
    alpha: float = 1.0,
    beta: float = 2.0,
    alpha_u: float = 1.0,
    snapshots: Sequence[float] | None = None,
    *,
    courant: float = 0.3,
    max_steps: int = 1_000_000,
) -> ShockTubeRun:
    """Run an SPH shock tube on [-0.5, 0.5] to ``t_end`` (Sod by default).

    Parameters
    ----------
    left : tuple of float, default Sod's (1, 0, 1)
        The (rho, v, p) left of x = 0; rho > 0, p > 0.
    right : tuple of float, default Sod's (0.125, 0, 0.1)
        The (rho, v, p) right of x = 0.
    n_left : int, default 400
        Particles in the left half (the right half gets round(n_left rho_R / rho_L)).
    t_end : float, default 0.2
        End time, > 0.
    gamma : float, default 1.4
        Ratio of specific heats, > 1.
    kernel : Kernel or str, default "M4"
        Smoothing kernel.
    eta : float, default 1.2
        The parameter of h = eta m / rho.
    alpha : float, default 1.0
        Artificial viscosity, the sound-speed term, in [0, 2]; alpha = beta = 0 switches it off.
    beta : float, default 2.0
        Artificial viscosity, the approach-speed term, in [0, 4].
    alpha_u : float, default 1
        Artificial conductivity, in [0, 2]; 0 switches it off.
    snapshots : sequence of float, optional
        Times in [0, t_end] at which to keep the particles (the steps land on them exactly).
    courant : float, default 0.3
        Courant factor C of dt = C h / v_sig, in (0, MAX_COURANT].
    max_steps : int, default 1000000
        Steps before giving up.

    Returns
    -------
    ShockTubeRun
        Final particles, times, total energy and momentum per step, snapshots.

    Raises
    ------
    ValueError
        Naming the argument: a density or pressure outside [1e-30, 1e30] or a velocity beyond
        1e30 (``left``, ``right``), gamma outside [1 + 1e-6, 10], t_end outside (0, 1e100],
        too few particles for the kernel (two kernel diameters per side), more particles than
        fit in memory, a Courant factor outside (0, MAX_COURANT], alpha, beta, alpha_u outside
        [0, MAX_DISSIPATION], snapshot times outside [0, t_end]; ``max_steps`` too few for
        ``t_end`` (checked from the first time step before the run, and when it runs out).
    RuntimeError
        If the run goes non-finite or a thermal energy turns non-positive (named step and t).

    Examples
    --------
    >>> run = run_shock_tube(n_left=100, t_end=0.05)
    >>> run.x.size, run.final.t, run.energy_error < 1e-3
    (112, 0.05, True)
    """
    left, right = as_state(left, "left"), as_state(right, "right")
    gamma = as_gamma(gamma)
    t_end = as_bounded_scalar(t_end, "t_end", 0.0, T_END_MAX, open_low=True)
    kernel = get_kernel(kernel)
    eta = as_positive_scalar(eta, "eta")
    self_term = kernel.normalisation(1) * float(kernel.shape(np.zeros(1))[0])
    if eta <= self_term:
        raise ValueError(f"eta must exceed sigma_1 w(0) = {self_term:.4g}, got {eta!r}")
    alpha, beta, alpha_u = (
        as_bounded_scalar(value, name, 0.0, MAX_DISSIPATION[name])
        for name, value in (("alpha", alpha), ("beta", beta), ("alpha_u", alpha_u))
    )
    courant = as_positive_scalar(courant, "courant")
    if courant > MAX_COURANT:
        raise ValueError(
            f"courant must be in (0, {MAX_COURANT}] for a stable leapfrog, got {courant!r}"
        )
    max_steps = as_count(max_steps, "max_steps", minimum=1)
    times_wanted = _as_snapshot_times(snapshots, t_end)
    minimum = _min_per_side(kernel, eta)
    reason = f"two kernel diameters per side for kernel {kernel.name} at eta = {eta!r}"
    try:
        n_left = as_count(n_left, "n_left", minimum=minimum)
    except ValueError as error:
        raise ValueError(f"{error} ({reason})") from None
    x, v, u, m = shock_tube_particles(left, right, n_left, gamma, minimum=minimum, reason=reason)
    n_right = x.size - n_left
    _check_steps(left, right, gamma, eta, courant, t_end, max_steps, n_left, n_right)
    dx0 = np.where(x < 0, 0.5 / n_left, 0.5 / n_right)
    options = dict(gamma=gamma, kernel=kernel, eta=eta, alpha=alpha, beta=beta)
    options.update(alpha_u=alpha_u, courant=courant)
    state = sph_derivatives(x, v, u, m, eta * dx0, **options)

    def snapshot(t: float) -> ShockTubeParticles:
        return ShockTubeParticles(
            t=t, x=x.copy(), rho=state.rho, v=v.copy(), p=state.p, u=u.copy(), h=state.h, m=m
        )

    t = 0.0
    times, energy, momentum = [0.0], [m * np.sum(0.5 * v * v + u)], [m * np.sum(v)]
    kept = []
    pending = list(times_wanted)
    while pending and pending[0] <= 0.0:
        kept.append(snapshot(pending.pop(0)))
    for step in range(1, max_steps + 1):
        target = pending[0] if pending else t_end
        dt = state.dt
        if t + dt >= target * (1 - 1e-12) or target - (t + dt) < 1e-3 * dt:
            dt, landed = target - t, True
        else:
            landed = False
        v_half = v + 0.5 * dt * state.dvdt
        u_half = u + 0.5 * dt * state.dudt
        x = x + dt * v_half
        order = sorted_order(x)
        if order is not None:  # particles crossed: keep arrays sorted by position
            x, v_half, u_half = x[order], v_half[order], u_half[order]
            dvdt_old, dudt_old, h_old = state.dvdt[order], state.dudt[order], state.h[order]
        else:
            dvdt_old, dudt_old, h_old = state.dvdt, state.dudt, state.h
        if x[0] <= BOX[0] or x[-1] >= BOX[1]:
            raise RuntimeError(f"run_shock_tube: a particle left the box at step {step}, t={t:g}")
        v_pred = v_half + 0.5 * dt * dvdt_old
        u_pred = u_half + 0.5 * dt * dudt_old
        if not (np.all(np.isfinite(u_pred)) and np.all(u_pred > 0)):
            raise RuntimeError(
                f"run_shock_tube: thermal energy went non-positive or non-finite at step "
                f"{step}, t={t:g}; lower courant"
            )
        state = sph_derivatives(x, v_pred, u_pred, m, h_old, **options)
        v = v_half + 0.5 * dt * state.dvdt
        u = u_half + 0.5 * dt * state.dudt
        t = target if landed else t + dt
        if not (np.all(np.isfinite(v)) and np.all(np.isfinite(u)) and np.all(u > 0)):
            raise RuntimeError(
                f"run_shock_tube: the state went non-finite or u <= 0 at step {step}, t={t:g}; "
                f"lower courant"
            )
        times.append(t)
        energy.append(m * np.sum(0.5 * v * v + u))
        momentum.append(m * np.sum(v))
        if landed and pending:
            while pending and pending[0] <= t:
                pending.pop(0)
                kept.append(snapshot(t))
        if landed and t >= t_end:
            break
    else:
        raise ValueError(
            f"max_steps = {max_steps} is too few for t_end = {t_end!r}: the run reached "
            f"t = {t:g} (the last step was {dt:.3g})"
        )
    settings = dict(kernel=kernel.name, eta=eta, alpha=alpha, beta=beta, alpha_u=alpha_u)
    settings.update(courant=courant, n_left=n_left, n_right=n_right)
    return ShockTubeRun(
        final=snapshot(t),
        times=np.asarray(times),
        energy=np.asarray(energy),
        momentum=np.asarray(momentum),
        snapshots=kept,
        left=left,
        right=right,
        gamma=gamma,
        settings=settings,
    )


def _checked_snapshot(run: Any, particles: Any) -> ShockTubeParticles:
    """The snapshot to measure or draw: ``particles``, or the final one of ``run``."""
    if not isinstance(run, ShockTubeRun):
        raise ValueError(f"run must be a ShockTubeRun from run_shock_tube, got {_describe(run)}")
    if particles is None:
        return run.final
    if not isinstance(particles, ShockTubeParticles):
        raise ValueError(
            f"particles must be a snapshot of the run (ShockTubeParticles) or None, "
            f"got {_describe(particles)}"
        )
    return particles


def l1_errors(
    run: ShockTubeRun, particles: ShockTubeParticles | None = None, window: Any = (-0.4, 0.4)
) -> dict[str, float]:
    """L1 errors against the exact solution: the mean over particles in ``window`` of |SPH - exact|.

    The exact solution knows no walls: the comparison is fair while no wave from a wall has
    reached the window (for Sod to t = 0.2 none has; a left state moving away from the left
    wall starts a rarefaction there at t = 0).

    Parameters
    ----------
    run : ShockTubeRun
        Supplies the initial states and gamma.
    particles : ShockTubeParticles, optional
        The snapshot to measure (default: the final one).
    window : tuple of float, default (-0.4, 0.4)
        Only particles with window[0] < x < window[1] count (away from the walls).

    Returns
    -------
    dict
        ``rho``, ``v``, ``p``, ``u`` errors and ``count``, the particles measured.

    Raises
    ------
    ValueError
        If ``run`` or ``particles`` is not what :func:`run_shock_tube` returns, or ``window``
        is not (a, b) with a < b or holds no particle.
    """
    snap = _checked_snapshot(run, particles)
    a, b = as_box(window, "window")
    inside = (snap.x > a) & (snap.x < b)
    if not inside.any():
        raise ValueError(
            f"window ({a!r}, {b!r}) holds no particle: they lie in "
            f"[{float(snap.x[0])!r}, {float(snap.x[-1])!r}]"
        )
    exact = exact_riemann(snap.x[inside], snap.t, run.left, run.right, run.gamma)
    return {
        "rho": float(np.mean(np.abs(snap.rho[inside] - exact.rho))),
        "v": float(np.mean(np.abs(snap.v[inside] - exact.u))),
        "p": float(np.mean(np.abs(snap.p[inside] - exact.p))),
        "u": float(np.mean(np.abs(snap.u[inside] - exact.thermal_energy))),
        "count": int(inside.sum()),
    }
