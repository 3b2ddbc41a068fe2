"""Equations of state: adiabatic (an ideal gas) and isothermal.

* **Adiabatic**: :math:`P = (\\gamma - 1) \\rho u`, :math:`c = \\sqrt{\\gamma P / \\rho}`; the
  specific thermal energy u is evolved (Price 2012, eq. 35).
* **Isothermal**: :math:`P = c_s^2 \\rho`, :math:`c = c_s`; u is not evolved. The energy that the
  Lagrangian conserves is then :math:`\\sum_a m\\, c_s^2 \\ln \\rho_a`, since
  :math:`du/d\\rho = P / \\rho^2 = c_s^2 / \\rho`. A sound speed of 0 is pressureless (dust).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Adiabatic", "Isothermal"]


@dataclass(frozen=True)
class Adiabatic:
    """An ideal gas with ratio of specific heats ``gamma`` (> 1); u is evolved.

    Parameters
    ----------
    gamma : float, default 1.4
        The ratio of specific heats.
    """

    gamma: float = 1.4
    evolves_u = True

    def pressure(self, rho: np.ndarray, u: np.ndarray | None) -> np.ndarray:
        """:math:`P = (\\gamma - 1) \\rho u`."""
        return (self.gamma - 1.0) * rho * u

    def sound_speed(self, rho: np.ndarray, p: np.ndarray) -> np.ndarray:
        """:math:`c = \\sqrt{\\gamma P / \\rho}`."""
        return np.sqrt(self.gamma * p / rho)

    def thermal_energy(self, m: float, rho: np.ndarray, u: np.ndarray | None) -> float:
        """:math:`\\sum_a m u_a`."""
        return m * float(np.sum(u))


@dataclass(frozen=True)
class Isothermal:
    """A fixed sound speed ``c_s`` (>= 0; 0 is pressureless); u is not evolved.

    Parameters
    ----------
    c_s : float, default 1.0
        The sound speed.
    """

    c_s: float = 1.0
    evolves_u = False

    def pressure(self, rho: np.ndarray, u: np.ndarray | None) -> np.ndarray:
        """:math:`P = c_s^2 \\rho`."""
        return self.c_s**2 * rho

    def sound_speed(self, rho: np.ndarray, p: np.ndarray) -> np.ndarray:
        """:math:`c = c_s`."""
        return np.full(rho.shape, float(self.c_s))

    def thermal_energy(self, m: float, rho: np.ndarray, u: np.ndarray | None) -> float:
        """:math:`\\sum_a m c_s^2 \\ln \\rho_a` (the constant of u is arbitrary)."""
        return m * self.c_s**2 * float(np.sum(np.log(rho)))

    @property
    def gamma(self) -> float:
        """1: an isothermal gas."""
        return 1.0


def _describe_eos(eos: Adiabatic | Isothermal) -> str:
    if isinstance(eos, Adiabatic):
        return f"adiabatic, gamma = {eos.gamma!r}"
    return f"isothermal, c_s = {eos.c_s!r}"
