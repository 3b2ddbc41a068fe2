"""Self-gravitating set-ups: the Jeans instability and the cold (pressureless) collapse.

**Jeans instability** (Jeans 1902; Binney & Tremaine 2008, sec. 5.1). An isothermal gas of
density :math:`\\rho_0` and sound speed :math:`c_s` in a periodic box with the mean density
subtracted from Poisson's equation (:mod:`sph_lib.gravity`). A small perturbation
:math:`\\delta \\propto \\cos kx` obeys :math:`\\ddot\\delta = (4 \\pi G \\rho_0 - c_s^2 k^2)
\\delta`: :math:`\\omega^2 = c_s^2 k^2 - 4 \\pi G \\rho_0`, so modes longer than the Jeans
length, :math:`k < k_J = \\sqrt{4 \\pi G \\rho_0} / c_s`, grow as :math:`e^{\\gamma t}`,
:math:`\\gamma = \\sqrt{4 \\pi G \\rho_0 - c_s^2 k^2}`, and shorter ones oscillate with
:math:`\\omega = \\sqrt{c_s^2 k^2 - 4 \\pi G \\rho_0}`. :func:`run_jeans` puts one wavelength in
the box [0, 1) (k = 2 pi) and sets :math:`c_s` from ``k_over_kJ``.

Initial conditions: equal-mass particles on the cell-centred lattice q_i = (i + 1/2) / n moved
by the Zel'dovich displacement :math:`\\psi(q) = -(A / k) \\sin kq`, so that
:math:`\\delta = -\\partial\\psi/\\partial q = A \\cos kq` to first order. An unstable mode
starts with the growing mode's velocity :math:`v = \\gamma \\psi` (so
:math:`\\delta = A e^{\\gamma t}`), a stable one at rest (:math:`\\delta = A \\cos \\omega t`).
The mode amplitude is the Fourier amplitude of the particles' density,
:math:`\\delta_k = (2/N) \\sum_i \\cos k x_i` (the sine part stays zero by symmetry).

**Cold collapse** (Zel'dovich 1970). Without pressure, before any two sheets cross, the mass
left of a sheet does not change, so in the periodic box every sheet obeys
:math:`\\ddot\\psi = 4 \\pi G \\rho_0 \\psi` exactly: the Zel'dovich solution
:math:`x(q, t) = q + \\psi(q) e^{\\omega_0 t}`, :math:`\\omega_0 = \\sqrt{4 \\pi G \\rho_0}`,
is exact in 1D, also far into the non-linear regime, until the first shell crossing at
:math:`\\partial x / \\partial q = 0`: :math:`A e^{\\omega_0 t_c} = 1`,
:math:`t_c = \\ln(1/A) / \\omega_0` (at q = a, the trough of the displacement's slope).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validation import as_bounded_scalar, as_box, as_count, as_positive_scalar, as_real_array
from ..kernels import Kernel, get_kernel
from .boundaries import Periodic
from .eos import Isothermal
from .integrator import Evolution, Scheme, _evolve

__all__ = [
    "CollapseRun",
    "JeansRun",
    "fit_frequency",
    "fit_growth_rate",
    "jeans_theory",
    "run_cold_collapse",
    "run_jeans",
    "zeldovich_density",
    "zeldovich_positions",
]

COLLAPSE_MAX_STEPS = 1e6
"""The most (largest) steps :func:`run_cold_collapse` takes: 200 times its default run."""
COLLAPSE_MAX_PARTICLES = 10**6
"""The most particles :func:`run_cold_collapse` takes (their positions are kept every step)."""
"""The most particles :func:`run_cold_collapse` takes (its positions are kept at every step)."""
"""The most (largest) steps :func:`run_cold_collapse` takes: 200 times its default run."""

JEANS_BOX = (0.0, 1.0)
"""The box of :func:`run_jeans`: one wavelength, k = 2 pi."""


@dataclass(frozen=True)
class JeansRun:
    """Result of :func:`run_jeans`.

    Parameters
    ----------
    k_over_kJ : float
        The wavenumber in units of the Jeans wavenumber.
    unstable : bool
        True when k < k_J: the mode grows.
    times : numpy.ndarray
        Time after each step, starting with 0.
    mode_amplitude : numpy.ndarray
        :math:`\\delta_k(t) = (2/N) \\sum_i \\cos k x_i` at ``times``.
    growth_rate : float or None
        The fitted :math:`\\gamma` (unstable modes), else None.
    frequency : float or None
        The fitted :math:`\\omega` (stable modes), else None.
    fit_window : tuple of float
        The times the fit used.
    theory : float
        :math:`\\sqrt{4 \\pi G \\rho_0 - c_s^2 k^2}` or :math:`\\sqrt{c_s^2 k^2 - 4 \\pi G
        \\rho_0}`.
    sound_speed : float
        :math:`c_s`.
    energy_error : float
        Largest :math:`|E - E_0|` over the run, relative to the peak kinetic energy
        (E: kinetic + gravitational + :math:`\\sum m c_s^2 \\ln\\rho`).
    momentum_error : float
        Largest :math:`|\\sum m v|` over the run relative to the largest :math:`\\sum m |v|`.
    evolution : Evolution
        The driver's full record (energies, momenta, final particles).
    settings : dict
        The n_per_wavelength, amplitude, viscosity, G, rho0, kernel, eta and courant used.
    """

    k_over_kJ: float
    unstable: bool
    times: np.ndarray
    mode_amplitude: np.ndarray
    growth_rate: float | None
    frequency: float | None
    fit_window: tuple[float, float]
    theory: float
    sound_speed: float
    energy_error: float
    momentum_error: float
    evolution: Evolution
    settings: dict[str, Any]

    @property
    def measured(self) -> float:
        """The fitted growth rate or frequency."""
        return self.growth_rate if self.unstable else self.frequency

    @property
    def relative_error(self) -> float:
        """(measured - theory) / theory."""
        return (self.measured - self.theory) / self.theory


@dataclass(frozen=True)
class CollapseRun:
    """Result of :func:`run_cold_collapse`.

    Parameters
    ----------
    q : numpy.ndarray
        The particles' unperturbed (Lagrangian) positions.
    times : numpy.ndarray
        Time after each step, starting with 0.
    positions : numpy.ndarray
        Shape (times, n): each particle's position, in the order of ``q``, not wrapped into
        the box (x - q is the displacement).
    zeldovich : numpy.ndarray
        :func:`zeldovich_positions` at the same times and q.
    crossing_time : float or None
        The first time two neighbours in q swap places (interpolated between steps); None if
        none did by the end.
    crossing_time_theory : float
        :math:`\\ln(1/A) / \\sqrt{4 \\pi G \\rho_0}`.
    spacing : float
        The mean spacing L / n.
    energy_error : float
        As in :class:`JeansRun` (E: kinetic + gravitational).
    momentum_error : float
        As in :class:`JeansRun`.
    evolution : Evolution
        The driver's full record.
    settings : dict
        The n, amplitude, G, rho0, dt, kernel and eta used.
    """

    q: np.ndarray
    times: np.ndarray
    positions: np.ndarray
    zeldovich: np.ndarray
    crossing_time: float | None
    crossing_time_theory: float
    spacing: float
    energy_error: float
    momentum_error: float
    evolution: Evolution
    settings: dict[str, Any]

    def error_in_spacings(self, until: float = 0.99) -> float:
        """Largest |x - x_Zel'dovich| / spacing over the steps with t <= until * t_c."""
        within = self.times <= until * self.crossing_time_theory
        return float(np.max(np.abs(self.positions[within] - self.zeldovich[within]))) / (
            self.spacing
        )


def jeans_theory(k_over_kJ: float, *, G: float = 1.0, rho0: float = 1.0) -> float:
    """The growth rate (k < k_J) or the frequency (k > k_J) of a Jeans mode, from linear theory.

    :math:`\\sqrt{|4 \\pi G \\rho_0 - c_s^2 k^2|} = \\sqrt{4 \\pi G \\rho_0}\\,
    \\sqrt{|1 - (k/k_J)^2|}`.

    Parameters
    ----------
    k_over_kJ : float
        The ratio k / k_J, > 0.
    G : float, default 1.0
        The gravitational constant.
    rho0 : float, default 1.0
        The mean density.

    Returns
    -------
    float
        The growth rate or the angular frequency.
    """
    ratio = as_positive_scalar(k_over_kJ, "k_over_kJ")
    G, rho0 = as_positive_scalar(G, "G"), as_positive_scalar(rho0, "rho0")
    return math.sqrt(4.0 * math.pi * G * rho0) * math.sqrt(abs(1.0 - ratio * ratio))


def fit_growth_rate(times: Any, amplitude: Any, window: Any) -> float:
    """The least-squares slope of :math:`\\ln|\\delta|` against t over ``window`` = (t0, t1).

    Parameters
    ----------
    times : array_like
        The times of the amplitudes.
    amplitude : array_like
        The mode amplitude at each time.
    window : tuple of float
        (t0, t1), the times to fit; it must hold at least 3 of ``times``.

    Returns
    -------
    float
        The growth rate.
    """
    t, a = np.asarray(times, dtype=float), np.abs(np.asarray(amplitude, dtype=float))
    t0, t1 = as_box(window, "window")
    inside = (t >= t0) & (t <= t1) & (a > 0)
    if inside.sum() < 3:
        raise ValueError(f"window ({t0!r}, {t1!r}) holds {int(inside.sum())} times: need >= 3")
    return float(np.polyfit(t[inside], np.log(a[inside]), 1)[0])


def fit_frequency(times: Any, amplitude: Any) -> tuple[float, tuple[float, float]]:
    """The angular frequency from the zero crossings of ``amplitude``, and their time span.

    Crossings are found by linear interpolation between steps (accurate to third order, since
    :math:`\\ddot\\delta = -\\omega^2 \\delta` vanishes there); successive crossings are half a
    period apart, so :math:`\\omega = \\pi /` the least-squares slope of their times.

    Parameters
    ----------
    times : array_like
        The times of the amplitudes.
    amplitude : array_like
        The mode amplitude at each time; it must change sign at least twice.

    Returns
    -------
    tuple
        The angular frequency, and (first, last) crossing time.
    """
    t, a = np.asarray(times, dtype=float), np.asarray(amplitude, dtype=float)
    change = np.flatnonzero(np.sign(a[1:]) * np.sign(a[:-1]) < 0)
    if change.size < 2:
        raise ValueError(
            f"amplitude changes sign {change.size} time(s): need >= 2 to measure a frequency"
        )
    crossings = t[change] - a[change] * (t[change + 1] - t[change]) / (a[change + 1] - a[change])
    slope = np.polyfit(np.arange(crossings.size), crossings, 1)[0]
    return float(math.pi / slope), (float(crossings[0]), float(crossings[-1]))


def _lattice(n: int, box: tuple[float, float]) -> np.ndarray:
    a, b = box
    return a + (np.arange(n) + 0.5) * (b - a) / n


def _displacement(q: np.ndarray, amplitude: float, box: tuple[float, float]) -> np.ndarray:
    """:math:`\\psi(q) = -(A/k) \\sin k (q - a)`: :math:`\\delta = A \\cos k (q - a)`."""
    k = 2.0 * math.pi / (box[1] - box[0])
    return -(amplitude / k) * np.sin(k * (q - box[0]))


def _zeldovich_arguments(
    q: Any, t: Any, amplitude: Any, box: Any, G: Any, rho0: Any
) -> tuple[np.ndarray, float, tuple[float, float]]:
    """The checked arguments of the Zel'dovich solution: q, :math:`A e^{\\omega_0 t}`, the box.

    The solution holds only up to the first shell crossing, :math:`A e^{\\omega_0 t} = 1`,
    i.e. :math:`t_c = \\ln(1/A) / \\omega_0`; a later t, or a q outside the box (one
    wavelength of sheets), is refused by name.
    """
    q = as_real_array(q, "q")
    t = as_bounded_scalar(t, "t", 0.0, 1e100)
    amplitude = as_bounded_scalar(amplitude, "amplitude", 0.0, 1.0, open_low=True)
    box = as_box(box, "box")
    if q.size and (q.min() < box[0] or q.max() > box[1]):
        raise ValueError(
            f"q must lie in the box [{box[0]:g}, {box[1]:g}] (one wavelength of sheets); "
            f"got values in [{q.min():g}, {q.max():g}]"
        )
    omega = math.sqrt(4.0 * math.pi * as_positive_scalar(G, "G") * as_positive_scalar(rho0, "rho0"))
    t_cross = math.log(1.0 / amplitude) / omega
    if t > t_cross * (1.0 + 1e-12):
        raise ValueError(
            f"t = {t:g} is past the first shell crossing at t_c = ln(1/A) / omega_0 = "
            f"{t_cross:g} (amplitude={amplitude:g}, G * rho0 = {omega**2 / (4 * math.pi):g}), "
            f"where the Zel'dovich solution ends"
        )
    return q, min(amplitude * math.exp(omega * t), 1.0), box


def zeldovich_positions(
    q: Any, t: float, amplitude: float, *, box: Any = (0.0, 1.0), G: float = 1.0, rho0: float = 1.0
) -> np.ndarray:
    """The exact pressureless (Zel'dovich) positions, valid until the first shell crossing.

    :math:`x(q, t) = q - (A / k) \\sin(k (q - a))\\, e^{\\omega_0 t}`, k = 2 pi / (b - a),
    :math:`\\omega_0 = \\sqrt{4 \\pi G \\rho_0}` (module docstring): the growing mode whose
    density contrast starts as :math:`A \\cos k (q - a)`; the velocity is
    :math:`\\omega_0 (x - q)`. Not wrapped into the box.

    Parameters
    ----------
    q : array_like
        Lagrangian (unperturbed) positions.
    t : float
        Time, >= 0.
    amplitude : float
        A, the initial density contrast, in (0, 1).
    box : tuple of float, default (0, 1)
        The periodic box (one wavelength).
    G : float, default 1.0
        The gravitational constant.
    rho0 : float, default 1.0
        The mean density.

    Returns
    -------
    numpy.ndarray
        The positions at time t.

    Raises
    ------
    ValueError
        For a t past the first shell crossing :math:`t_c = \\ln(1/A)/\\omega_0`, a q outside
        the box, or an argument out of its range, by name.

    Examples
    --------
    >>> x = zeldovich_positions([0.25], 0.0, 0.01)
    >>> round(float(x[0]), 6)  # q - A / (2 pi)
    0.248408
    """
    q, growth, box = _zeldovich_arguments(q, t, amplitude, box, G, rho0)
    return q + _displacement(q, amplitude, box) * (growth / amplitude)


def zeldovich_density(
    q: Any, t: float, amplitude: float, *, box: Any = (0.0, 1.0), G: float = 1.0, rho0: float = 1.0
) -> np.ndarray:
    """The exact density at the sheet q before shell crossing: mass conservation,
    :math:`\rho = \rho_0 / (\\partial x / \\partial q) = \rho_0 / (1 - A e^{\\omega_0 t}
    \\cos k (q - a))`.

    Parameters
    ----------
    q : array_like
        Lagrangian (unperturbed) positions.
    t : float
        Time, >= 0.
    amplitude : float
        A, the initial density contrast, in (0, 1).
    box : tuple of float, default (0, 1)
        The periodic box (one wavelength).
    G : float, default 1.0
        The gravitational constant.
    rho0 : float, default 1.0
        The mean density.

    Returns
    -------
    numpy.ndarray
        The density at the sheets' positions :func:`zeldovich_positions` (inf at a caustic).

    Raises
    ------
    ValueError
        For a t past the first shell crossing :math:`t_c = \\ln(1/A)/\\omega_0`, a q outside
        the box, or an argument out of its range, by name.

    Examples
    --------
    >>> float(zeldovich_density([0.0], 0.0, 0.01)[0])  # 1 / (1 - A)
    1.0101010101010102
    """
    q, growth, box = _zeldovich_arguments(q, t, amplitude, box, G, rho0)
    k = 2.0 * math.pi / (box[1] - box[0])
    with np.errstate(divide="ignore"):
        return float(rho0) / np.abs(1.0 - growth * np.cos(k * (q - box[0])))


def run_jeans(
    k_over_kJ: float,
    n_per_wavelength: int = 128,
    amplitude: float = 1e-4,
    viscosity: bool = False,
    *,
    G: float = 1.0,
    rho0: float = 1.0,
    kernel: Kernel | str = "M4",
    eta: float = 1.2,
    courant: float = 0.3,
    e_folds: float = 4.0,
    periods: float = 2.0,
) -> JeansRun:
    """One Jeans mode in a periodic isothermal self-gravitating gas (module docstring).

    Parameters
    ----------
    k_over_kJ : float
        The ratio k / k_J, > 0 and not 1 (k = 2 pi: one wavelength in the box [0, 1)).
    n_per_wavelength : int, default 128
        Particles in the box.
    amplitude : float, default 1e-4
        The initial density contrast A, in [1e-12, 0.1] (linear: keep A e^{e_folds} well
        below 1).
    viscosity : bool, default False
        Artificial viscosity (alpha 1, beta 2) on or off.
    G : float, default 1.0
        Gravitational constant.
    rho0 : float, default 1.0
        Mean density.
    kernel : Kernel or str, default "M4"
        Smoothing kernel.
    eta : float, default 1.2
        The parameter of h = eta m / rho.
    courant : float, default 0.3
        Courant factor, in [0.01, 0.6].
    e_folds : float, default 4
        In [1.5, 10]. An unstable run lasts e_folds / gamma; the growth rate is fitted from
        1 / gamma on
        (at least 20 steps: the time step is capped at a twentieth of the fit window, and at
        a twentieth of a period for a stable mode).
    periods : float, default 2
        In [1, 10]. A stable run lasts this many periods; the frequency is fitted from all
        zero crossings
        (two per period).

    Returns
    -------
    JeansRun
        The mode amplitude against time, the fitted rate, the theory, conservation.

    Raises
    ------
    ValueError
        Naming the argument (k_over_kJ = 1 is marginal: neither growth nor oscillation).
    RuntimeError
        On a failure of the scheme (named kernel, eta, step and t).

    Examples
    --------
    >>> run = run_jeans(0.5, n_per_wavelength=64)
    >>> abs(run.relative_error) < 0.01
    True
    """
    ratio = as_positive_scalar(k_over_kJ, "k_over_kJ")
    if abs(ratio - 1.0) < 1e-3:
        raise ValueError(
            f"k_over_kJ must differ from 1 by at least 1e-3 (a marginal mode neither grows nor "
            f"oscillates), got {k_over_kJ!r}"
        )
    n = as_count(n_per_wavelength, "n_per_wavelength", minimum=8, maximum=COLLAPSE_MAX_PARTICLES)
    amplitude = as_bounded_scalar(amplitude, "amplitude", 1e-12, 0.1)
    if not isinstance(viscosity, bool):
        raise ValueError(f"viscosity must be True or False, got {viscosity!r}")
    G, rho0 = as_positive_scalar(G, "G"), as_positive_scalar(rho0, "rho0")
    kernel = get_kernel(kernel)
    # below about eta = 0.8 the density sum breaks down
    eta = as_bounded_scalar(eta, "eta", 0.8, 1e100)
    if kernel.support * eta > 0.5 * n:
        raise ValueError(
            f"eta = {eta!r} with n_per_wavelength = {n}: the kernel's reach "
            f"{kernel.support * eta:g} spacings exceeds half the box"
        )
    courant = as_bounded_scalar(courant, "courant", 0.01, 0.6)
    e_folds = as_bounded_scalar(e_folds, "e_folds", 1.5, 10.0)
    periods = as_bounded_scalar(periods, "periods", 1.0, 10.0)

    box = JEANS_BOX
    k = 2.0 * math.pi / (box[1] - box[0])
    omega0 = math.sqrt(4.0 * math.pi * G * rho0)
    c_s = omega0 * ratio / k
    theory = omega0 * math.sqrt(abs(1.0 - ratio * ratio))
    unstable = ratio < 1.0
    q = _lattice(n, box)
    psi = _displacement(q, amplitude, box)
    x = q + psi
    v = theory * psi if unstable else np.zeros(n)
    m = rho0 * (box[1] - box[0]) / n
    scheme = Scheme(
        kernel=kernel,
        eta=eta,
        eos=Isothermal(c_s),
        alpha=1.0 if viscosity else 0.0,
        beta=2.0 if viscosity else 0.0,
        alpha_u=0.0,
        G=G,
        boundary=Periodic(*box),
        courant=courant,
        h_tolerance=1e-10,
    )
    t_end = e_folds / theory if unstable else periods * 2.0 * math.pi / theory

    def mode(snap) -> float:
        return 2.0 / n * float(np.sum(np.cos(k * (snap.x - box[0]))))

    evolution = _evolve(
        x,
        v,
        None,
        m,
        np.full(n, eta * m / rho0),
        scheme,
        t_end,
        record={"mode": mode},
        dt_max=(t_end - 1.0 / theory) / 20 if unstable else 2.0 * math.pi / theory / 20,
        name="run_jeans",
    )
    times, delta = evolution.times, evolution.recorded["mode"]
    if unstable:
        window = (1.0 / theory, t_end)
        growth, frequency = fit_growth_rate(times, delta, window), None
    else:
        frequency, window = fit_frequency(times, delta)
        growth = None
    settings = dict(
        n_per_wavelength=n,
        amplitude=amplitude,
        viscosity=viscosity,
        G=G,
        rho0=rho0,
        kernel=kernel.name,
        eta=eta,
        courant=courant,
    )
    return JeansRun(
        k_over_kJ=ratio,
        unstable=unstable,
        times=times,
        mode_amplitude=delta,
        growth_rate=growth,
        frequency=frequency,
        fit_window=window,
        theory=theory,
        sound_speed=c_s,
        energy_error=_energy_error(evolution),
        momentum_error=_momentum_error(evolution),
        evolution=evolution,
        settings=settings,
    )


def _energy_error(evolution: Evolution) -> float:
    peak = float(np.max(evolution.kinetic))
    return float(np.max(np.abs(evolution.energy - evolution.energy[0]))) / peak


def _momentum_error(evolution: Evolution) -> float:
    scale = max(float(np.max(evolution.absolute_momentum)), np.finfo(float).tiny)
    return float(np.max(np.abs(evolution.momentum))) / scale


def run_cold_collapse(
    n: int = 256,
    amplitude: float = 0.01,
    *,
    t_end: float | None = None,
    dt: float | None = None,
    sound_speed: float = 0.0,
    snapshots: Any = (),
    G: float = 1.0,
    rho0: float = 1.0,
    kernel: Kernel | str = "M4",
    eta: float = 1.2,
) -> CollapseRun:
    """The pressureless collapse of one growing mode in the periodic box [0, 1) (module docstring).

    SPH particles with zero pressure and no viscosity (an isothermal gas with c_s = 0: dust),
    so only self-gravity moves them and the driver skips the SPH sums (the snapshots' rho and
    h are nan in the steps; the final particles get their SPH density, and
    :func:`zeldovich_density` gives the exact one); they start on the
    Zel'dovich solution at t = 0.

    Parameters
    ----------
    n : int, default 256
        Particles.
    amplitude : float, default 0.01
        The initial density contrast A, in [1e-12, 0.5].
    t_end : float, optional
        End time (default 1.05 times the crossing time, so the first crossing is seen).
    dt : float, optional
        The fixed time step (default 0.005 / sqrt(4 pi G rho0); the leapfrog's error is
        ~ dt^2). Fixed, since dust feels only gravity, whose field has no length scale: the
        Courant and h-based force limits would stall at the caustic, where h tends to 0.
        With ``sound_speed`` > 0 it is the largest step; the Courant and force limits
        of the driver set it where they are smaller.
    sound_speed : float, default 0
        0 (dust), or in [1e-6, 1]: a little pressure: an isothermal gas with this sound
        speed, with artificial viscosity (alpha 1, beta 2) for the shocks that bound the
        sheet after shell crossing. Before crossing it changes the Zel'dovich motion by the
        pressure force, small while :math:`c_s k \\ll \\sqrt{4 \\pi G \\rho_0}`; after it,
        pressure stops the particles that pass through each other without it: a dense sheet forms.
    snapshots : sequence of float, default ()
        Times at which full particle states are kept (``evolution.snapshots``).
    G : float, default 1.0
        Gravitational constant.
    rho0 : float, default 1.0
        Mean density.
    kernel : Kernel or str, default "M4"
        Smoothing kernel (recorded only: without pressure or viscosity it moves nothing).
    eta : float, default 1.2
        The parameter of h = eta m / rho (recorded only).

    Returns
    -------
    CollapseRun
        Positions in Lagrangian order against the Zel'dovich solution, the crossing time.

    Examples
    --------
    >>> run = run_cold_collapse(n=64, t_end=0.5)
    >>> run.error_in_spacings() < 1e-3
    True
    """
    n = as_count(n, "n", minimum=16, maximum=COLLAPSE_MAX_PARTICLES)
    # below 1e-12 the displacement (A / k) sin kq is lost in the positions' round-off
    amplitude = as_bounded_scalar(amplitude, "amplitude", 1e-12, 0.5)
    G, rho0 = as_positive_scalar(G, "G"), as_positive_scalar(rho0, "rho0")
    kernel = get_kernel(kernel)
    # below about eta = 0.8 the density sum breaks down
    eta = as_bounded_scalar(eta, "eta", 0.8, 1e100)
    sound_speed = as_bounded_scalar(sound_speed, "sound_speed", 0.0, 1.0)
    if 0.0 < sound_speed < 1e-6:
        raise ValueError(f"sound_speed must be 0 (dust) or in [1e-6, 1], got {sound_speed!r}")
    try:
        snapshots = list(snapshots)
    except TypeError:
        raise ValueError(f"snapshots must be a sequence of times, got {snapshots!r}") from None
    omega0 = math.sqrt(4.0 * math.pi * G * rho0)
    t_cross = math.log(1.0 / amplitude) / omega0
    t_end = 1.05 * t_cross if t_end is None else as_positive_scalar(t_end, "t_end")
    dt = 0.005 / omega0 if dt is None else as_positive_scalar(dt, "dt")
    if t_end > 10.0 * t_cross:
        raise ValueError(
            f"t_end = {t_end!r} is more than 10 shell-crossing times (t_c = {t_cross:.6g}, set "
            f"by amplitude = {amplitude!r}, G = {G!r} and rho0 = {rho0!r})"
        )
    if kernel.support * eta > 0.5 * n:
        raise ValueError(
            f"eta = {eta!r} with n = {n}: the kernel's reach {kernel.support * eta:g} spacings "
            f"exceeds half the box"
        )
    if t_end / dt > COLLAPSE_MAX_STEPS:
        raise ValueError(
            f"t_end = {t_end!r} and dt = {dt!r} make {t_end / dt:.3g} steps, more than "
            f"{COLLAPSE_MAX_STEPS:g}: shorten t_end or lengthen dt"
        )
    snapshots = [as_bounded_scalar(s, "snapshots", 0.0, t_end) for s in snapshots]
    box = JEANS_BOX
    length = box[1] - box[0]
    q = _lattice(n, box)
    psi = _displacement(q, amplitude, box)
    m = rho0 * length / n
    scheme = Scheme(
        kernel=kernel,
        eta=eta,
        eos=Isothermal(sound_speed),
        alpha=1.0 if sound_speed > 0 else 0.0,
        beta=2.0 if sound_speed > 0 else 0.0,
        alpha_u=0.0,
        G=G,
        boundary=Periodic(*box),
    )
    pressure = sound_speed > 0

    def unwrapped(snap) -> np.ndarray:
        out = np.empty(n)
        out[snap.ids] = snap.x
        shift = out - q
        return q + shift - length * np.round(shift / length)

    evolution = _evolve(
        q + psi,
        omega0 * psi,
        None,
        m,
        np.full(n, eta * m / rho0),
        scheme,
        t_end,
        snapshots=snapshots,
        fixed_dt=None if pressure else dt,
        dt_max=dt,
        max_steps=100 * math.ceil(t_end / dt) if pressure else math.ceil(t_end / dt) + 10,
        record={"x": unwrapped},
        name="run_cold_collapse",
    )
    times, positions = evolution.times, evolution.recorded["x"]
    exact = q + psi * np.exp(omega0 * times)[:, None]
    gaps = np.concatenate(
        [np.diff(positions, axis=1), (positions[:, :1] + length) - positions[:, -1:]], axis=1
    ).min(axis=1)
    crossed = np.flatnonzero(gaps < 0)
    if crossed.size:
        s = int(crossed[0])
        t0, t1, g0, g1 = times[s - 1], times[s], gaps[s - 1], gaps[s]
        crossing = float(t0 + (t1 - t0) * g0 / (g0 - g1))
    else:
        crossing = None
    return CollapseRun(
        q=q,
        times=times,
        positions=positions,
        zeldovich=exact,
        crossing_time=crossing,
        crossing_time_theory=t_cross,
        spacing=length / n,
        energy_error=_energy_error(evolution),
        momentum_error=_momentum_error(evolution),
        evolution=evolution,
        settings=dict(
            n=n,
            amplitude=amplitude,
            G=G,
            rho0=rho0,
            dt=dt,
            sound_speed=sound_speed,
            kernel=kernel.name,
            eta=eta,
        ),
    )
