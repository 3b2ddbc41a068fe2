"""One driver for every problem: the derivatives of a configuration and the leapfrog.

:func:`derivatives` assembles a step: ghosts for the boundary, density with h and Omega
(:mod:`.density`), the equation of state (:mod:`.eos`), forces (:mod:`.forces`) and the time
step (:mod:`.timestep`). :func:`evolve` integrates with the kick-drift-kick leapfrog

.. math::

    v^{n+1/2} = v^n + \\tfrac12 \\Delta t\\, a^n, \\quad
    x^{n+1} = x^n + \\Delta t\\, v^{n+1/2}, \\quad
    v^{n+1} = v^{n+1/2} + \\tfrac12 \\Delta t\\, a^{n+1},

where :math:`a^{n+1}` is evaluated with the velocity (and u) predicted to the end of the step,
:math:`v^{n+1/2} + \\tfrac12 \\Delta t\\, a^n` (viscosity and conductivity depend on v), as in
Phantom. Every set-up (:func:`~sph_lib.hydro.run_shock_tube`, :func:`~sph_lib.hydro.run_jeans`,
:func:`~sph_lib.hydro.run_cold_collapse`) builds particles and a :class:`Scheme` and calls it.
The arrays are kept sorted by position (a sort only when particles crossed, or wrapped round
a periodic box); ``ids`` follow each particle.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validation import (
    _describe,
    as_bounded_scalar,
    as_callable,
    as_count,
    as_length_array,
    as_positions,
    as_positive_scalar,
    as_real_array,
)
from ..gravity import _energy
from ..kernels import M4, Kernel
from ..neighbours import sorted_order
from .boundaries import Periodic, Walls, _SupportTooWide
from .density import DensityNotConverged, solve_density
from .eos import Adiabatic, Isothermal
from .forces import gravity_acceleration, pair_forces
from .timestep import force_time_step, pairs_courant_step

__all__ = ["Evolution", "SPHState", "Scheme", "Snapshot", "derivatives", "evolve"]


@dataclass(frozen=True)
class Scheme:
    """What the particles obey: kernel, eta, equation of state, dissipation, gravity, boundary.

    Parameters
    ----------
    kernel : Kernel, default M4
        Smoothing kernel.
    eta : float, default 1.2
        The parameter of h = eta m / rho.
    eos : Adiabatic or Isothermal, default Adiabatic(1.4)
        Equation of state.
    alpha, beta : float, default 1.0, 2.0
        Artificial viscosity (0, 0: off).
    alpha_u : float, default 1.0
        Artificial conductivity (adiabatic only; 0: off).
    G : float or None, default None
        Self-gravity's constant; None: no gravity.
    boundary : Walls or Periodic, default Walls(-0.5, 0.5)
        Reflecting walls or a periodic box.
    courant : float, default 0.3
        Courant factor.
    h_tolerance : float, default 1e-6
        Relative change of h at which the density iteration stops. An isothermal gas's
        energy holds :math:`\\sum m c_s^2 \\ln\rho`, so a linear mode (kinetic energy ~ A^2)
        needs a tighter one (the Jeans set-up uses 1e-10).
    """

    kernel: Kernel = M4
    eta: float = 1.2
    eos: Adiabatic | Isothermal = field(default_factory=Adiabatic)
    alpha: float = 1.0
    beta: float = 2.0
    alpha_u: float = 1.0
    G: float | None = None
    boundary: Walls | Periodic = field(default_factory=Walls)
    courant: float = 0.3
    h_tolerance: float = 1e-6


@dataclass(frozen=True)
class Snapshot:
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
    u : numpy.ndarray or None
        Specific thermal energies (None for an isothermal gas).
    h : numpy.ndarray
        Smoothing lengths.
    m : float
        The mass of every particle.
    ids : numpy.ndarray or None
        Each particle's index at t = 0.
    """

    t: float
    x: np.ndarray
    rho: np.ndarray
    v: np.ndarray
    p: np.ndarray
    u: np.ndarray | None
    h: np.ndarray
    m: float
    ids: np.ndarray | None = None


@dataclass(frozen=True)
class SPHState:
    """Everything the driver's derivatives compute for one configuration (sorted particles).

    Parameters
    ----------
    rho, h, omega, p, c : numpy.ndarray
        Summation densities, smoothing lengths (h = eta m / rho), grad-h terms, pressures
        and sound speeds.
    dvdt : numpy.ndarray
        Accelerations (pressure, viscosity and gravity).
    dudt : numpy.ndarray
        Rates of change of the thermal energy (zeros for an isothermal gas).
    dt : float
        The time step allowed (Courant and force limits).
    pairs : int
        Number of pairs (ghost pairs included).
    gravity : numpy.ndarray or None
        The gravitational part of dvdt.
    pair_list : object, optional
        The pairs, for the next step to reuse while they are still valid.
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
    gravity: np.ndarray | None = None
    pair_list: Any = None  # the pairs, for the next step to reuse


@dataclass(frozen=True)
class Evolution:
    """Result of :func:`evolve`.

    Parameters
    ----------
    final : Snapshot
        The particles at the end.
    times : numpy.ndarray
        Time after each step, starting with 0.
    energy : numpy.ndarray
        Total energy: kinetic + thermal (adiabatic :math:`\\sum m u`, isothermal
        :math:`\\sum m c_s^2 \\ln\\rho`) + gravitational, at ``times``.
    kinetic : numpy.ndarray
        :math:`\\sum m v^2 / 2` at ``times``.
    momentum : numpy.ndarray
        :math:`\\sum m v` at ``times``.
    absolute_momentum : numpy.ndarray
        :math:`\\sum m |v|` at ``times`` (the scale of momentum round-off).
    snapshots : list of Snapshot
        The states at the requested times.
    recorded : dict of str to numpy.ndarray
        The values of the ``record`` callables at ``times``.
    """

    final: Snapshot
    times: np.ndarray
    energy: np.ndarray
    kinetic: np.ndarray
    momentum: np.ndarray
    absolute_momentum: np.ndarray
    snapshots: list[Snapshot]
    recorded: dict[str, np.ndarray]

    @property
    def steps(self) -> int:
        """Number of time steps taken."""
        return self.times.size - 1


class SchemeFailure(Exception):
    """A failure of the scheme inside a step (the integrator names the kernel, eta, step, t)."""


def derivatives(
    x: np.ndarray,
    v: np.ndarray,
    u: np.ndarray | None,
    m: float,
    h_guess: np.ndarray,
    scheme,
    previous: Any = None,
) -> SPHState:
    """Density, h, Omega, pressure, the time derivatives and the time step of sorted particles.

    Raises
    ------
    SchemeFailure
        If the density iteration does not converge, or the kernel's reach exceeds a
        periodic box.
    """
    kernel, boundary = scheme.kernel, scheme.boundary
    if _is_dust(scheme):
        return _dust_derivatives(x, m, scheme)
    try:
        rho, h, omega, pairs = solve_density(
            x, m, h_guess, kernel, scheme.eta, boundary, scheme.h_tolerance, previous
        )
    except (DensityNotConverged, _SupportTooWide) as error:
        raise SchemeFailure(str(error)) from None
    u_used = u if scheme.eos.evolves_u else None
    p = scheme.eos.pressure(rho, u_used)
    c = scheme.eos.sound_speed(rho, p)
    forces = pair_forces(
        pairs, m, v, u_used, rho, h, omega, p, c, kernel, scheme.alpha, scheme.beta, scheme.alpha_u
    )
    dvdt, gravity = forces.dvdt, None
    if boundary.periodic:
        # pairwise forces cancel exactly in sum; take out what round-off leaves (equal masses)
        dvdt -= float(np.mean(dvdt))
    if scheme.G is not None:
        gravity = gravity_acceleration(x, m, scheme.G, boundary)
        dvdt = dvdt + gravity
    scale = max(abs(boundary.a), abs(boundary.b))
    dt_courant = pairs_courant_step(pairs, scale, h, c, forces.vsig, kernel, scheme.courant)
    return SPHState(
        rho=rho,
        h=h,
        omega=omega,
        p=p,
        c=c,
        dvdt=dvdt,
        dudt=forces.dudt,
        dt=min(dt_courant, force_time_step(h, dvdt)),
        pairs=int(pairs.i.size),
        gravity=gravity,
        pair_list=pairs,
    )


def _is_dust(scheme: Scheme) -> bool:
    """Pressureless and inviscid: no hydrodynamic force at all, only gravity moves it."""
    eos = scheme.eos
    return isinstance(eos, Isothermal) and eos.c_s == 0 and scheme.alpha == scheme.beta == 0


def _dust_derivatives(x: np.ndarray, m: float, scheme: Scheme) -> SPHState:
    """Dust: the SPH sums would all vanish, so they are skipped in the steps (rho, h, Omega
    are nan there, and in what ``record`` sees); the snapshots kept get their SPH density.

    The time step is then set by the caller (``dt``): gravity's field has no length scale, and
    the h-based limits would stall at a caustic, where h tends to 0.
    """
    n = x.size
    nan = np.full(n, np.nan)
    zeros = np.zeros(n)
    if scheme.G is None:
        gravity = zeros
    else:
        gravity = gravity_acceleration(x, m, scheme.G, scheme.boundary)
    return SPHState(
        rho=nan,
        h=nan,
        omega=nan,
        p=zeros,
        c=zeros,
        dvdt=gravity,
        dudt=zeros,
        dt=math.inf,
        pairs=0,
        gravity=None if scheme.G is None else gravity,
    )


def _energies(
    x: np.ndarray, v: np.ndarray, u: np.ndarray | None, m: float, state: SPHState, scheme
) -> tuple[float, float]:
    """(total, kinetic) energy of a configuration."""
    if scheme.eos.evolves_u:  # kept as one sum: the shock tube's numbers do not change
        total = m * (0.5 * v * v + u).sum()
        kinetic = m * float((0.5 * v * v).sum())
    else:
        kinetic = m * float((0.5 * v * v).sum())
        total = (
            kinetic if _is_dust(scheme) else kinetic + scheme.eos.thermal_energy(m, state.rho, None)
        )
    if scheme.G is not None:
        box = scheme.boundary.box if scheme.boundary.periodic else None
        total += _energy(x, np.full(x.size, m), scheme.G, box)
    return float(total), kinetic


def _evolve(
    x: np.ndarray,
    v: np.ndarray,
    u: np.ndarray | None,
    m: float,
    h: np.ndarray,
    scheme: Scheme,
    t_end: float,
    *,
    snapshots: Sequence[float] = (),
    max_steps: int = 1_000_000,
    dt_max: float = math.inf,
    record: Mapping[str, Callable[[Snapshot], float]] | None = None,
    name: str = "evolve",
    ids: np.ndarray | None = None,
    fixed_dt: float | None = None,
) -> Evolution:
    """:func:`evolve` on checked input, with sorted x inside the box."""
    record = dict(record or {})
    boundary = scheme.boundary
    where = f"{name} ({scheme.kernel.name} kernel, eta = {scheme.eta!r})"
    evolves_u = scheme.eos.evolves_u
    ids = np.arange(x.size) if ids is None else ids
    if not evolves_u:
        u = None

    def fail(message: str, step: int, t: float) -> RuntimeError:
        return RuntimeError(f"{where}: {message} at step {step}, t = {t:g}")

    try:
        state = derivatives(x, v, u, m, h, scheme)
    except SchemeFailure as error:
        raise fail(str(error), 0, 0.0) from None

    dust = _is_dust(scheme)

    def snapshot(t: float, light: bool = False) -> Snapshot:
        rho, h_now = state.rho, state.h
        if dust and not light:  # the SPH density of dust, for the snapshots kept only
            try:
                rho, h_now, _, _ = solve_density(
                    x, m, scheme.eta * np.gradient(x), scheme.kernel, scheme.eta, boundary
                )
            except (DensityNotConverged, _SupportTooWide) as error:
                raise fail(str(error), len(times) - 1, t) from None
        return Snapshot(
            t=t,
            x=x.copy(),
            rho=rho,
            v=v.copy(),
            p=state.p,
            u=None if u is None else u.copy(),
            h=h_now,
            m=m,
            ids=ids.copy(),
        )

    t = 0.0
    times: list[float] = []
    total, kinetic = _energies(x, v, u, m, state, scheme)
    times.append(0.0)
    energy, kinetics = [total], [kinetic]
    momentum, absolute = [m * np.sum(v)], [m * float(np.sum(np.abs(v)))]
    recorded: dict[str, list[np.ndarray]] = {key: [] for key in record}

    def measure() -> None:
        if record:
            snap = snapshot(t, light=True)
            for key, function in record.items():
                recorded[key].append(np.asarray(function(snap), dtype=float))

    measure()
    kept = []
    pending = sorted(snapshots)
    while pending and pending[0] <= 0.0:
        kept.append(snapshot(pending.pop(0)))
    dt = 0.0
    for step in range(1, max_steps + 1):
        target = pending[0] if pending else t_end
        dt = min(state.dt, dt_max) if fixed_dt is None else fixed_dt
        if not math.isfinite(dt):
            raise fail("no time step limits this state (give dt)", step, t)
        if t + dt >= target * (1 - 1e-12) or target - (t + dt) < 1e-3 * dt:
            dt, landed = target - t, True
        else:
            landed = False
        v_half = v + 0.5 * dt * state.dvdt
        u_half = u + 0.5 * dt * state.dudt if evolves_u else None
        x = boundary.wrap(x + dt * v_half)
        order = sorted_order(x)
        if order is not None:  # particles crossed or wrapped: keep arrays sorted by position
            x, v_half, ids = x[order], v_half[order], ids[order]
            u_half = u_half[order] if evolves_u else None
            dvdt_old, dudt_old, h_old = state.dvdt[order], state.dudt[order], state.h[order]
            previous = None
        else:
            dvdt_old, dudt_old, h_old = state.dvdt, state.dudt, state.h
            previous = state.pair_list
        if not boundary.periodic and (x[0] <= boundary.a or x[-1] >= boundary.b):
            raise fail("a particle left the box", step, t)
        v_pred = v_half + 0.5 * dt * dvdt_old
        if evolves_u:
            u_pred = u_half + 0.5 * dt * dudt_old
            if not (np.isfinite(u_pred).all() and (u_pred > 0).all()):
                raise fail("thermal energy went non-positive or non-finite; lower courant", step, t)
        else:
            u_pred = None
        try:
            state = derivatives(x, v_pred, u_pred, m, h_old, scheme, previous)
        except SchemeFailure as error:
            raise fail(str(error), step, t) from None
        v = v_half + 0.5 * dt * state.dvdt
        if evolves_u:
            u = u_half + 0.5 * dt * state.dudt
        t = target if landed else t + dt
        finite = np.isfinite(v).all() and (
            not evolves_u or (np.isfinite(u).all() and (u > 0).all())
        )
        if not finite:
            raise fail("the state went non-finite or u <= 0; lower courant", step, t)
        times.append(t)
        total, kinetic = _energies(x, v, u, m, state, scheme)
        energy.append(total)
        kinetics.append(kinetic)
        momentum.append(m * v.sum())
        absolute.append(m * float(np.abs(v).sum()))
        measure()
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
    return Evolution(
        final=snapshot(t),
        times=np.asarray(times),
        energy=np.asarray(energy),
        kinetic=np.asarray(kinetics),
        momentum=np.asarray(momentum),
        absolute_momentum=np.asarray(absolute),
        snapshots=kept,
        recorded={key: np.array(values) for key, values in recorded.items()},
    )


def evolve(
    x: Any,
    v: Any,
    *,
    m: float,
    t_end: float,
    scheme: Scheme | None = None,
    u: Any = None,
    h: Any = None,
    snapshots: Sequence[float] | None = None,
    max_steps: int = 1_000_000,
    dt_max: float | None = None,
    dt: float | None = None,
    record: Mapping[str, Callable[[Snapshot], float]] | None = None,
) -> Evolution:
    """Integrate equal-mass SPH particles to ``t_end`` (module docstring): the one hydro driver.

    Parameters
    ----------
    x : array_like
        Positions, inside the scheme's box (strictly between walls; in [a, b) when periodic).
    v : array_like
        Velocities, one per particle.
    m : float
        The mass of every particle, > 0.
    t_end : float
        End time, > 0.
    scheme : Scheme, optional
        Kernel, eta, equation of state, dissipation, gravity, boundary, Courant factor
        (default ``Scheme()``: M4, eta 1.2, adiabatic gamma 1.4, walls at -0.5 and 0.5).
    u : array_like, optional
        Specific thermal energies, > 0 (required for an adiabatic gas, ignored otherwise).
    h : array_like, optional
        Starting smoothing lengths (default eta times the local spacing).
    snapshots : sequence of float, optional
        Times in [0, t_end] at which to keep the particles (the steps land on them exactly).
    max_steps : int, default 1000000
        Steps before giving up.
    dt_max : float, optional
        Largest time step (a cap on the Courant and force limits).
    dt : float, optional
        A fixed time step instead of the limits (needed for dust: an isothermal gas with
        c_s = 0 and no viscosity, whose SPH sums are skipped).
    record : dict of str to callable, optional
        Functions of a :class:`Snapshot` to record at every step (e.g. a mode amplitude); each
        returns a number or an array of one shape. For dust the snapshot they see has no
        density: rho and h are nan.

    Returns
    -------
    Evolution
        The final particles, times, energies, momenta, snapshots and recorded values.

    Raises
    ------
    ValueError
        Naming the argument, on bad input.
    RuntimeError
        On a failure of the scheme: the message names the kernel, eta, the step and t.
    """
    scheme = Scheme() if scheme is None else scheme
    if not isinstance(scheme, Scheme):
        raise ValueError(f"scheme must be a Scheme, got {_describe(scheme)}")
    x = as_positions(x, "x", minimum=2)
    a, b = scheme.boundary.box
    inside = (x >= a) & (x < b) if scheme.boundary.periodic else (x > a) & (x < b)
    if not inside.all():
        first = int(np.flatnonzero(~inside)[0])
        raise ValueError(
            f"x must lie inside the box ({a!r}, {b!r}) of the scheme's boundary: "
            f"{int((~inside).sum())} position(s) do not (first at index {first}: "
            f"{float(x[first])!r})"
        )
    v = _per_particle_values(v, x.size, "v")
    m = as_positive_scalar(m, "m")
    t_end = as_bounded_scalar(t_end, "t_end", 0.0, 1e100, open_low=True)
    max_steps = as_count(max_steps, "max_steps", minimum=1)
    dt_max = math.inf if dt_max is None else as_positive_scalar(dt_max, "dt_max")
    fixed_dt = None if dt is None else as_positive_scalar(dt, "dt")
    order = np.argsort(x, kind="stable")
    x, v = x[order], v[order]
    if scheme.eos.evolves_u:
        if u is None:
            raise ValueError("u must be given for an adiabatic gas (one u > 0 per particle)")
        u = _per_particle_values(u, x.size, "u")[order]
        if np.any(u <= 0):
            raise ValueError(f"u must be > 0, got {float(u.min())!r}")
    else:
        u = None
    if h is None:
        h = scheme.eta * np.gradient(x)
    else:
        h = as_length_array(h, "h")
        h = np.broadcast_to(h, x.shape)[order].astype(float)
    times = [] if snapshots is None else [float(t) for t in np.atleast_1d(snapshots)]
    for t in times:
        if not 0.0 <= t <= t_end:
            raise ValueError(f"snapshots must lie in [0, t_end={t_end!r}], got {t!r}")
    if record is not None:
        for key, function in dict(record).items():
            as_callable(function, f"record[{key!r}]")
    return _evolve(
        x,
        v,
        u,
        m,
        h,
        scheme,
        t_end,
        snapshots=times,
        max_steps=max_steps,
        dt_max=dt_max,
        record=record,
        ids=order,
        fixed_dt=fixed_dt,
    )


def _per_particle_values(value: Any, count: int, name: str) -> np.ndarray:
    """One finite real number per particle."""
    array = as_real_array(value, name)
    if array.shape != (count,):
        raise ValueError(
            f"{name} must hold one value per particle ({count}), got shape {array.shape}"
        )
    return array.astype(float)
