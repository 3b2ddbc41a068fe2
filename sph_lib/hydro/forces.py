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
    vsig: np.ndarray  # max(c_a, c_b) + 2 |approaching| per pair, for the Courant step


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
    from ..loops import pair_forces_loop  # compiled on first use

    sigma = kernel.normalisation(1)
    pi, pj, r = pairs.pi, pairs.pj, pairs.r
    # numpy evaluates the kernel (any kernel); the rest is one compiled pass over the pairs
    both = kernel.shape_derivative(np.concatenate([r / h[pi], r / h[pj]]))  # one call
    dw_i, dw_j = both[: r.size], both[r.size :]
    thermal = u is not None
    dvdt, dudt, approaching, vsig = pair_forces_loop(
        pi,
        pj,
        pairs.ti,
        pairs.tj,
        pairs.real_i,
        pairs.real_j,
        pairs.dx,
        pairs.sign_i,
        pairs.sign_j,
        dw_i,
        dw_j,
        h,
        v,
        u if thermal else v,
        rho,
        omega,
        p,
        c,
        float(m),
        float(sigma),
        float(alpha),
        float(beta),
        float(alpha_u),
        thermal,
    )
    return PairForces(dvdt=dvdt, dudt=dudt, approaching=approaching, vsig=vsig)


def gravity_acceleration(x: np.ndarray, m: float, G: float, boundary) -> np.ndarray:
    """The sheets' field: isolated between walls, mean-subtracted in a periodic box."""
    box = boundary.box if boundary.periodic else None
    return _gravity(x, m, G, box)
