"""Forces: pressure (from the Lagrangian), artificial viscosity and conductivity, self-gravity.

**Pressure** (Price 2012, eqs. 33-35), from :math:`L = \\sum_a m (\\tfrac12 v_a^2 -
u_a(\\rho_a))`, with :math:`\\nabla_a W_{ab} = \\hat r_{ab} F_{ab}`,
:math:`F = \\sigma_1 h^{-2} w'(q)`:

.. math::

    \\frac{dv_a}{dt} = -\\sum_b m \\left[\\frac{P_a + q^a_{ab}}{\\Omega_a \\rho_a^2} F_{ab}(h_a)
        + \\frac{P_b + q^b_{ab}}{\\Omega_b \\rho_b^2} F_{ab}(h_b)\\right] \\hat r_{ab},
    \\qquad
    \\frac{du_a}{dt} = \\sum_b m \\frac{P_a + q^a_{ab}}{\\Omega_a \\rho_a^2}
        v_{ab} \\cdot \\hat r_{ab} F_{ab}(h_a) + \\Lambda_a.

**Artificial viscosity**, signal-velocity form (Monaghan 1997; as in Phantom, Price et al.
2018, eqs. 40-41): for approaching pairs (:math:`v_{ab}\\cdot\\hat r_{ab} < 0`)
:math:`q^a_{ab} = -\\tfrac12 \\rho_a v_{\\rm sig,a}\\, v_{ab}\\cdot\\hat r_{ab}` with
:math:`v_{\\rm sig,a} = \\alpha c_a + \\beta |v_{ab}\\cdot\\hat r_{ab}|`; zero otherwise.

**Artificial conductivity** (Price 2008), adiabatic gas only:
:math:`\\Lambda_a = \\sum_b m \\alpha_u v^u_{\\rm sig} (u_a - u_b) \\tfrac12
[F_{ab}(h_a)/(\\Omega_a\\rho_a) + F_{ab}(h_b)/(\\Omega_b\\rho_b)]`,
:math:`v^u_{\\rm sig} = \\sqrt{|P_a - P_b| / \\bar\\rho_{ab}}`.

**Self-gravity**: the sheets' field of :mod:`sph_lib.gravity` (isolated between walls,
mean-subtracted in a periodic box), added to dv/dt.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..gravity import _gravity
from ..kernels import Kernel
from .density import Pairs

__all__ = ["PairForces", "gravity_acceleration", "pair_forces"]


@dataclass
class PairForces:
    """dv/dt and du/dt from the pairs, and what the time step needs per pair."""

    dvdt: np.ndarray
    dudt: np.ndarray
    approaching: np.ndarray  # min(0, v_ab . r_ab-hat) per pair
    ci: np.ndarray
    cj: np.ndarray


def pair_forces(
    pairs: Pairs,
    m: float,
    v: np.ndarray,
    u: np.ndarray | None,
    rho: np.ndarray,
    h: np.ndarray,
    omega: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    kernel: Kernel,
    alpha: float,
    beta: float,
    alpha_u: float,
) -> PairForces:
    """Pressure, viscosity and (with ``u``) the thermal energy equation and conductivity."""
    n = pairs.n
    sigma = kernel.normalisation(1)
    pi, pj, r = pairs.pi, pairs.pj, pairs.r
    real_i, real_j, ti, tj = pairs.real_i, pairs.real_j, pairs.ti, pairs.tj
    unit = np.sign(pairs.dx)
    hi, hj = h[pi], h[pj]
    fi = sigma / hi**2 * kernel.shape_derivative(r / hi)  # dW/dr with h_i, <= 0
    fj = sigma / hj**2 * kernel.shape_derivative(r / hj)
    vi, vj = v[pi] * pairs.sign_i, v[pj] * pairs.sign_j
    vr = (vi - vj) * unit  # v_ij . r_ij-hat
    approaching = np.minimum(vr, 0.0)
    speed = np.abs(vr)
    ci, cj = c[pi], c[pj]
    rhoi, rhoj = rho[pi], rho[pj]
    omegai, omegaj = omega[pi], omega[pj]
    pressure_i, pressure_j = p[pi], p[pj]
    qi = -0.5 * rhoi * (alpha * ci + beta * speed) * approaching
    qj = -0.5 * rhoj * (alpha * cj + beta * speed) * approaching
    gi = fi / (omegai * rhoi**2)
    gj = fj / (omegaj * rhoj**2)
    stress_i, stress_j = pressure_i + qi, pressure_j + qj  # P + q at either end
    force = m * (stress_i * gi + stress_j * gj) * unit
    dvdt = np.bincount(ti, -force * real_i, n) + np.bincount(tj, force * real_j, n)
    if u is None:
        return PairForces(dvdt=dvdt, dudt=np.zeros(n), approaching=approaching, ci=ci, cj=cj)
    work_i = m * stress_i * gi * vr
    work_j = m * stress_j * gj * vr
    dudt = np.bincount(ti, work_i * real_i, n) + np.bincount(tj, work_j * real_j, n)
    if alpha_u > 0:
        vsig_u = np.sqrt(np.abs(pressure_i - pressure_j) / (0.5 * (rhoi + rhoj)))
        bracket = 0.5 * (fi / (omegai * rhoi) + fj / (omegaj * rhoj))
        heat = m * alpha_u * vsig_u * (u[pi] - u[pj]) * bracket
        dudt += np.bincount(ti, heat * real_i, n) - np.bincount(tj, heat * real_j, n)
    return PairForces(dvdt=dvdt, dudt=dudt, approaching=approaching, ci=ci, cj=cj)


def gravity_acceleration(x: np.ndarray, m: float, G: float, boundary) -> np.ndarray:
    """The sheets' field: isolated between walls, mean-subtracted in a periodic box."""
    box = boundary.box if boundary.periodic else None
    return _gravity(x, m, G, box)
