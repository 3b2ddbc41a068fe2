"""The Sod shock tube as a set-up of the hydro driver (Price 2012, secs. 2-4; Phantom).

Equal-mass particles fill [-0.5, 0.5] between reflecting walls (:class:`.boundaries.Walls`):
the left state for x < 0, the right for x > 0, so the spacing ratio is the density ratio.
An adiabatic gas (:class:`.eos.Adiabatic`) with viscosity and conductivity; the step is the
driver's (:func:`.integrator.evolve`: density with h and Omega, forces, time step, leapfrog).
While no wave has reached a wall, :func:`l1_errors` compares with the exact Riemann solution
(:func:`~sph_lib.riemann.exact_riemann`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validation import (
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
from ..kernels import Kernel, get_kernel
from ..riemann import exact_riemann
from .boundaries import Walls
from .eos import Adiabatic
from .integrator import Scheme, SchemeFailure, Snapshot, SPHState, _evolve, derivatives
from .timestep import courant_time_step

__all__ = [
    "BOX",
    "MAX_COURANT",
    "MAX_DISSIPATION",
    "MIN_WINDOW_PARTICLES",
    "T_END_MAX",
    "L1Errors",
    "SPHState",
    "ShockTubeParticles",
    "ShockTubeRun",
    "clean_window",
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


ShockTubeParticles = Snapshot
"""One snapshot of the shock tube's particles (a :class:`~.integrator.Snapshot`)."""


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


def _min_per_side(kernel: Kernel, eta: float) -> int:
    """Particles each side needs: two kernel diameters, 2 * ceil(2 R eta)."""
    return 2 * math.ceil(2.0 * kernel.support * eta)


def shock_tube_particles(
    left: Any,
    right: Any,
    *,
    n_left: int = 400,
    gamma: float = 1.4,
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
    >>> x, v, u, m = shock_tube_particles((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), n_left=400)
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
    scheme = Scheme(
        kernel=get_kernel(kernel),
        eta=eta,
        eos=Adiabatic(gamma),
        alpha=alpha,
        beta=beta,
        alpha_u=alpha_u,
        boundary=Walls(*BOX),
        courant=courant,
    )
    try:
        return derivatives(
            np.asarray(x, dtype=float),
            np.asarray(v, dtype=float),
            np.asarray(u, dtype=float),
            m,
            np.asarray(h_guess, dtype=float),
            scheme,
        )
    except SchemeFailure as error:
        raise RuntimeError(
            f"sph_derivatives ({scheme.kernel.name} kernel, eta = {eta!r}): {error}"
        ) from None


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
    *,
    n_left: int = 400,
    t_end: float = 0.2,
    gamma: float = 1.4,
    kernel: Kernel | str = "M4",
    eta: float = 1.2,
    alpha: float = 1.0,
    beta: float = 2.0,
    alpha_u: float = 1.0,
    snapshots: Sequence[float] | None = None,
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
    x, v, u, m = shock_tube_particles(
        left, right, n_left=n_left, gamma=gamma, minimum=minimum, reason=reason
    )
    n_right = x.size - n_left
    _check_steps(left, right, gamma, eta, courant, t_end, max_steps, n_left, n_right)
    dx0 = np.where(x < 0, 0.5 / n_left, 0.5 / n_right)
    scheme = Scheme(
        kernel=kernel,
        eta=eta,
        eos=Adiabatic(gamma),
        alpha=alpha,
        beta=beta,
        alpha_u=alpha_u,
        boundary=Walls(*BOX),
        courant=courant,
    )
    run = _evolve(
        x,
        v,
        u,
        m,
        eta * dx0,
        scheme,
        t_end,
        snapshots=times_wanted,
        max_steps=max_steps,
        name="run_shock_tube",
    )
    settings = dict(kernel=kernel.name, eta=eta, alpha=alpha, beta=beta, alpha_u=alpha_u)
    settings.update(courant=courant, n_left=n_left, n_right=n_right)
    return ShockTubeRun(
        final=run.final,
        times=run.times,
        energy=run.energy,
        momentum=run.momentum,
        snapshots=run.snapshots,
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


MIN_WINDOW_PARTICLES = 10
"""Fewest particles :func:`l1_errors` averages over."""


@dataclass(frozen=True)
class L1Errors:
    """Result of :func:`l1_errors`: mean |SPH - exact| over the particles in ``window``.

    Parameters
    ----------
    rho, v, p, u : float
        The L1 errors of density, velocity, pressure and specific thermal energy.
    count : int
        The particles measured.
    window : tuple of float
        The window used.

    Notes
    -----
    ``errors["rho"]`` works too (the fields by name).
    """

    rho: float
    v: float
    p: float
    u: float
    count: int
    window: tuple[float, float]

    def __getitem__(self, name: str) -> float:
        return getattr(self, name)


def clean_window(run: ShockTubeRun, t: float) -> tuple[float, float]:
    """The part of the tube that no wave reflected from a wall can have reached by time t.

    A wall is first hit when the outermost wave of the exact solution arrives (at t = 0 if
    the gas next to it moves). A reflected wave then travels back at most at twice the largest
    signal speed :math:`|v| + c` of the exact solution's states (a generous bound: the
    reflection of a shock is a stronger shock, whose speed is not known beforehand).

    Parameters
    ----------
    run : ShockTubeRun
        Supplies the states, gamma and the walls (at -0.5 and 0.5).
    t : float
        The time.

    Returns
    -------
    tuple of float
        (a, b): positions strictly between them are untouched by the walls at t.
    """
    (rho_l, v_l, p_l), (rho_r, v_r, p_r), gamma = run.left, run.right, run.gamma
    exact = exact_riemann([0.0], 1.0, run.left, run.right, gamma=gamma)
    p_star, v_star = exact.p_star, exact.v_star
    speeds = [
        abs(v_l) + math.sqrt(gamma * p_l / rho_l),
        abs(v_r) + math.sqrt(gamma * p_r / rho_r),
        abs(v_star) + math.sqrt(gamma * p_star / exact.rho_star_left),
        abs(v_star) + math.sqrt(gamma * p_star / exact.rho_star_right),
    ]
    reflected = 2.0 * max(speeds)
    wall_a, wall_b = BOX
    slowest, fastest = min(exact.speeds.values()), max(exact.speeds.values())
    hit_a = 0.0 if v_l != 0 else (wall_a / slowest if slowest < 0 else math.inf)
    hit_b = 0.0 if v_r != 0 else (wall_b / fastest if fastest > 0 else math.inf)
    return (
        wall_a + reflected * max(0.0, t - hit_a),
        wall_b - reflected * max(0.0, t - hit_b),
    )


def l1_errors(
    run: ShockTubeRun, particles: ShockTubeParticles | None = None, *, window: Any = (-0.4, 0.4)
) -> L1Errors:
    """L1 errors against the exact solution: the mean over particles in ``window`` of |SPH - exact|.

    The exact solution knows no walls: the comparison is fair only while no wave reflected
    from a wall has reached the window (:func:`clean_window`); for Sod to t = 0.2 none has.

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
    L1Errors
        ``rho``, ``v``, ``p``, ``u`` errors, ``count``, the particles measured, and the window.

    Raises
    ------
    ValueError
        If ``run`` or ``particles`` is not what :func:`run_shock_tube` returns, or ``window``
        is not (a, b) with a < b, holds fewer than 10 particles, or reaches where waves
        reflected from the walls may be (the message names ``window`` and the clean part).
    """
    snap = _checked_snapshot(run, particles)
    a, b = as_box(window, "window")
    clean_a, clean_b = clean_window(run, snap.t)
    if a < clean_a or b > clean_b:
        raise ValueError(
            f"window ({a!r}, {b!r}) reaches where waves reflected from the walls may be at "
            f"t = {snap.t:g}: the exact solution knows no walls; use a window inside "
            f"({clean_a:.4g}, {clean_b:.4g})"
        )
    inside = (snap.x > a) & (snap.x < b)
    count = int(inside.sum())
    if count < MIN_WINDOW_PARTICLES:
        raise ValueError(
            f"window ({a!r}, {b!r}) holds {count} particle(s): need >= {MIN_WINDOW_PARTICLES} "
            f"for a mean (the particles lie in [{float(snap.x[0])!r}, {float(snap.x[-1])!r}])"
        )
    exact = exact_riemann(snap.x[inside], snap.t, run.left, run.right, gamma=run.gamma)
    return L1Errors(
        rho=float(np.mean(np.abs(snap.rho[inside] - exact.rho))),
        v=float(np.mean(np.abs(snap.v[inside] - exact.v))),
        p=float(np.mean(np.abs(snap.p[inside] - exact.p))),
        u=float(np.mean(np.abs(snap.u[inside] - exact.thermal_energy))),
        count=count,
        window=(a, b),
    )
