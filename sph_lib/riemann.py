"""The exact Riemann solver for an ideal gas (Toro 2009, *Riemann Solvers and Numerical Methods
for Fluid Dynamics*, chapter 4).

Two constant states, ``left = (rho_L, v_L, p_L)`` for x < x0 and ``right = (rho_R, v_R, p_R)``
for x > x0, meet at t = 0. The solution is self-similar in xi = (x - x0) / t: a left wave
(shock or rarefaction), a contact, a right wave. The star pressure p* between them is the
root of the pressure function (Toro eq. 4.5)

.. math::

    f(p) = f_L(p; W_L) + f_R(p; W_R) + (v_R - v_L) = 0,

    f_K(p) = \\begin{cases}
        (p - p_K) \\sqrt{A_K / (p + B_K)} & p > p_K \\text{ (shock)}, \\\\
        \\frac{2 c_K}{\\gamma - 1} \\left[(p / p_K)^{(\\gamma - 1)/(2\\gamma)} - 1\\right]
            & p \\le p_K \\text{ (rarefaction)},
    \\end{cases}

with :math:`A_K = 2 / ((\\gamma + 1) \\rho_K)`, :math:`B_K = p_K (\\gamma - 1)/(\\gamma + 1)`
and :math:`c_K = \\sqrt{\\gamma p_K / \\rho_K}` (Toro eqs. 4.6, 4.7). It is found by
Newton-Raphson from the two-rarefaction guess (Toro eq. 4.46); then
:math:`v^* = \\tfrac12 (v_L + v_R) + \\tfrac12 [f_R(p^*) - f_L(p^*)]` (eq. 4.9).
Vacuum is generated when :math:`2 (c_L + c_R) / (\\gamma - 1) \\le v_R - v_L` (eq. 4.40):
then there is no star state and :func:`exact_riemann` raises ``ValueError``. It does so too
when p* falls below ``NEAR_VACUUM`` = 1e-12 times the smaller initial pressure, where the star
densities would lose their digits. Newton starts from the smaller of the two-rarefaction guess
(computed in logarithms) and an upper bound of p* from the shock branches, and never drops p
by more than a factor of ten in one step, so it converges over the whole accepted range
(rho and p in [1e-30, 1e30], :math:`|v| \\le` 1e30, gamma in [1 + 1e-6, 10]; a property test).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._validation import (
    POSITION_MAX,
    SCALE_MAX,
    as_bounded_scalar,
    as_gamma,
    as_positions,
    as_state,
)

__all__ = ["RiemannSolution", "StarState", "exact_riemann", "pressure_function", "star_state"]

State = tuple[float, float, float]

NEAR_VACUUM = 1e-12
"""Smallest star pressure accepted, relative to the smaller initial pressure: below it the
states are refused as (nearly) vacuum generating, since rho* and c* would lose their digits."""


def pressure_function(p: float, state: State, *, gamma: float = 1.4) -> tuple[float, float]:
    """:math:`f_K(p)` and :math:`f_K'(p)` for one side (Toro eqs. 4.6, 4.7, 4.37).

    Parameters
    ----------
    p : float
        Trial star pressure, > 0.
    state : tuple of float
        (rho_K, v_K, p_K) of the side.
    gamma : float, default 1.4
        Ratio of specific heats.

    Returns
    -------
    tuple of float
        The value and the derivative: a shock branch for p > p_K, a rarefaction branch else.

    Examples
    --------
    >>> f, df = pressure_function(0.30313, (1.0, 0.0, 1.0))   # Sod: left rarefaction
    >>> round(f, 4), round(df, 4)
    (-0.9275, 2.351)
    """
    rho_k, _, p_k = state
    c_k = math.sqrt(gamma * p_k / rho_k)
    if p > p_k:  # shock
        a_k = 2.0 / ((gamma + 1.0) * rho_k)
        b_k = (gamma - 1.0) / (gamma + 1.0) * p_k
        root = math.sqrt(a_k / (p + b_k))
        return (p - p_k) * root, root * (1.0 - 0.5 * (p - p_k) / (b_k + p))
    ratio = p / p_k
    exponent = (gamma - 1.0) / (2.0 * gamma)
    # expm1: (p / p_K)^z - 1 without cancellation when z = (gamma - 1) / (2 gamma) is small
    value = 2.0 * c_k / (gamma - 1.0) * math.expm1(exponent * math.log(ratio))
    return value, ratio ** (-(gamma + 1.0) / (2.0 * gamma)) / (rho_k * c_k)


@dataclass(frozen=True)
class StarState:
    """Result of :func:`star_state`: the state between the two waves.

    Parameters
    ----------
    p_star : float
        The star pressure.
    v_star : float
        The star velocity (the contact's speed).
    iterations : int
        Newton-Raphson iterations made.

    Notes
    -----
    Unpacks as ``p_star, v_star, iterations = star_state(...)``.
    """

    p_star: float
    v_star: float
    iterations: int

    def __iter__(self):
        return iter((self.p_star, self.v_star, self.iterations))


def star_state(left: Any, right: Any, *, gamma: float = 1.4, tolerance: float = 1e-12) -> StarState:
    """The star pressure and velocity by Newton-Raphson on f(p) = 0 (Toro sec. 4.3.2).

    Parameters
    ----------
    left, right : tuple of float
        (rho, v, p) on each side; rho > 0, p > 0.
    gamma : float, default 1.4
        Ratio of specific heats, > 1.
    tolerance : float, default 1e-12
        Stop when the relative change of p between iterations is below this.

    Returns
    -------
    StarState
        The star pressure and velocity and the iterations made.

    Raises
    ------
    ValueError
        On bad states, gamma or tolerance (in [1e-15, 0.1]), or if the states generate vacuum
        (eq. 4.40) or a star pressure below ``NEAR_VACUUM`` times the smaller pressure.
    RuntimeError
        If Newton-Raphson for the star pressure does not converge (never seen: f is monotone
        and concave).

    Examples
    --------
    >>> star = star_state((1.0, 0.0, 1.0), (0.125, 0.0, 0.1))   # Sod, Toro Table 4.3
    >>> round(star.p_star, 5), round(star.v_star, 5)
    (0.30313, 0.92745)
    """
    left, right, gamma = as_state(left, "left"), as_state(right, "right"), as_gamma(gamma)
    tolerance = as_bounded_scalar(tolerance, "tolerance", 1e-15, 0.1)
    return StarState(*_star_state(left, right, gamma, tolerance))


def _star_state(
    left: State, right: State, gamma: float, tolerance: float = 1e-12
) -> tuple[float, float, int]:
    """:func:`star_state` for checked states."""
    (rho_l, v_l, p_l), (rho_r, v_r, p_r) = left, right
    c_l, c_r = math.sqrt(gamma * p_l / rho_l), math.sqrt(gamma * p_r / rho_r)
    du = v_r - v_l
    critical = 2.0 * (c_l + c_r) / (gamma - 1.0)
    if critical <= du:
        raise ValueError(
            f"left, right: these states generate vacuum (Toro eq. 4.40): "
            f"2 (c_L + c_R) / (gamma - 1) = {critical:.6g} <= v_R - v_L = {du:.6g}; "
            f"there is no star state"
        )
    # two-rarefaction guess (Toro eq. 4.46): exact when both waves are rarefactions, and an
    # upper bound of p* otherwise (the shock branch of f lies above the rarefaction branch);
    # in logarithms, since 1/z = 2 gamma / (gamma - 1) can be large
    z = (gamma - 1.0) / (2.0 * gamma)
    ratio = (c_l + c_r - 0.5 * (gamma - 1.0) * du) / (c_l / p_l**z + c_r / p_r**z)
    log_p = math.log(ratio) / z
    smallest = min(p_l, p_r)
    if log_p < math.log(NEAR_VACUUM * smallest):  # then p* is this guess, both rarefactions
        raise ValueError(
            f"left, right: these states nearly generate vacuum: the star pressure "
            f"p* = exp({log_p:.6g}) is below {NEAR_VACUUM:g} of the smaller pressure "
            f"{smallest!r}, where the star densities lose all their digits"
        )
    # an upper bound too: for p >= 2 max(p_L, p_R) each shock branch is >= sqrt(A_K p / 8),
    # so f(p) >= 0 once p >= 8 max(0, -du)^2 / (sqrt(A_L) + sqrt(A_R))^2
    a_l, a_r = 2.0 / ((gamma + 1.0) * rho_l), 2.0 / ((gamma + 1.0) * rho_r)
    ceiling = max(2.0 * max(p_l, p_r), 8.0 * (min(du, 0.0) / (a_l**0.5 + a_r**0.5)) ** 2)
    p = math.exp(min(log_p, math.log(ceiling)))
    p = max(p, 1e-14 * max(p_l, p_r))
    for iterations in range(1, 101):  # noqa: B007 - returned below
        f_l, df_l = pressure_function(p, left, gamma=gamma)
        f_r, df_r = pressure_function(p, right, gamma=gamma)
        new = p - (f_l + f_r + du) / (df_l + df_r)
        # keep the pressure positive (near-vacuum middle states): at most a tenfold drop
        new = max(new, 0.1 * p)
        change = 2.0 * abs(new - p) / (new + p)
        p = new
        if change < tolerance:
            break
    else:  # pragma: no cover - f is monotone and concave: Newton always converges
        raise RuntimeError(
            f"star_state: Newton-Raphson for the star pressure did not converge in 100 "
            f"iterations (left = {left}, right = {right}, gamma = {gamma!r}, last p = {p!r})"
        )
    f_l, _ = pressure_function(p, left, gamma=gamma)
    f_r, _ = pressure_function(p, right, gamma=gamma)
    return p, 0.5 * (v_l + v_r) + 0.5 * (f_r - f_l), iterations


@dataclass(frozen=True)
class RiemannSolution:
    """The exact solution at positions x and time t (see :func:`exact_riemann`).

    Parameters
    ----------
    x : numpy.ndarray
        The positions asked for.
    t : float
        The time.
    rho : numpy.ndarray
        Density at x.
    v : numpy.ndarray
        Velocity at x.
    p : numpy.ndarray
        Pressure at x.
    p_star : float
        Pressure between the two waves.
    v_star : float
        Velocity between the two waves (the contact's speed).
    rho_star_left : float
        Density left of the contact.
    rho_star_right : float
        Density right of the contact.
    left_wave : str
        ``"shock"`` or ``"rarefaction"``.
    right_wave : str
        ``"shock"`` or ``"rarefaction"``.
    speeds : dict of str to float
        Wave speeds: ``left_head``, ``left_tail`` (equal for a shock), ``contact``,
        ``right_tail``, ``right_head`` (equal for a shock).
    gamma : float
        Ratio of specific heats.
    """

    x: np.ndarray
    t: float
    rho: np.ndarray
    v: np.ndarray
    p: np.ndarray
    p_star: float
    v_star: float
    rho_star_left: float
    rho_star_right: float
    left_wave: str
    right_wave: str
    speeds: dict[str, float]
    gamma: float

    @property
    def thermal_energy(self) -> np.ndarray:
        """Specific thermal energy e = p / ((gamma - 1) rho)."""
        return self.p / ((self.gamma - 1.0) * self.rho)


def _star_density(rho_k: float, p_k: float, p_star: float, gamma: float) -> float:
    """rho* behind a shock (Toro eq. 4.50) or after a rarefaction (isentropic, eq. 4.53)."""
    ratio = p_star / p_k
    if p_star > p_k:
        g = (gamma - 1.0) / (gamma + 1.0)
        return rho_k * (ratio + g) / (g * ratio + 1.0)
    return rho_k * ratio ** (1.0 / gamma)


def _wave_speeds(
    state: State, sign: float, p_star: float, v_star: float, rho_star: float, gamma: float
) -> tuple[float, float]:
    """(head, tail) speeds of one wave; sign = -1 for the left wave, +1 for the right."""
    rho_k, v_k, p_k = state
    c_k = math.sqrt(gamma * p_k / rho_k)
    if p_star > p_k:  # shock speed (Toro eqs. 4.52, 4.59)
        s = v_k + sign * c_k * math.sqrt(
            (gamma + 1.0) / (2.0 * gamma) * p_star / p_k + (gamma - 1.0) / (2.0 * gamma)
        )
        return s, s
    c_star = math.sqrt(gamma * p_star / rho_star)
    return v_k + sign * c_k, v_star + sign * c_star  # eqs. 4.55, 4.62


def exact_riemann(
    x: Any, t: float, left: Any, right: Any, *, gamma: float = 1.4, x0: float = 0.0
) -> RiemannSolution:
    """The exact solution of the Riemann problem for an ideal gas (Toro, chapter 4).

    Parameters
    ----------
    x : array_like
        Positions at which to sample the solution.
    t : float
        Time, >= 0 (at t = 0 the initial states are returned).
    left, right : tuple of float
        (rho, v, p) left and right of ``x0``; rho > 0, p > 0.
    gamma : float, default 1.4
        Ratio of specific heats, > 1.
    x0 : float, default 0.0
        Position of the initial discontinuity.

    Returns
    -------
    RiemannSolution
        The density, velocity and pressure at x, the star state and the wave speeds.

    Raises
    ------
    ValueError
        Naming the argument: a density or pressure outside [1e-30, 1e30], a velocity beyond
        1e30, gamma outside [1 + 1e-6, 10], t outside [0, 1e100], x or x0 not finite or beyond
        1e100, or states that generate vacuum or come within ``NEAR_VACUUM`` of it.

    Examples
    --------
    >>> sod = exact_riemann([-0.3, -0.1, 0.2, 0.4], 0.2, (1.0, 0.0, 1.0), (0.125, 0.0, 0.1))
    >>> sod.left_wave, sod.right_wave, round(sod.rho_star_left, 5), round(sod.rho_star_right, 5)
    ('rarefaction', 'shock', 0.42632, 0.26557)
    >>> np.round(sod.rho, 4).tolist()
    [1.0, 0.6029, 0.2656, 0.125]
    """
    left, right, gamma = as_state(left, "left"), as_state(right, "right"), as_gamma(gamma)
    t = as_bounded_scalar(t, "t", 0.0, SCALE_MAX)
    x0 = as_bounded_scalar(x0, "x0", -POSITION_MAX, POSITION_MAX)
    x = as_positions(x, "x", minimum=1)

    p_star, v_star, _ = _star_state(left, right, gamma)
    rho_sl = _star_density(left[0], left[2], p_star, gamma)
    rho_sr = _star_density(right[0], right[2], p_star, gamma)
    left_head, left_tail = _wave_speeds(left, -1.0, p_star, v_star, rho_sl, gamma)
    right_head, right_tail = _wave_speeds(right, 1.0, p_star, v_star, rho_sr, gamma)
    speeds = {
        "left_head": left_head,
        "left_tail": left_tail,
        "contact": v_star,
        "right_tail": right_tail,
        "right_head": right_head,
    }
    rho, v, p = (np.empty_like(x) for _ in range(3))
    if t == 0.0:
        xi = np.where(x < x0, -np.inf, np.inf)
    else:
        with np.errstate(over="ignore"):  # far from x0 at a tiny t: +-inf, beyond every wave
            xi = (x - x0) / t
    g1, g2 = (gamma - 1.0) / (gamma + 1.0), 2.0 / (gamma + 1.0)
    for side, state, rho_s, head, tail, sign in (
        (xi < v_star, left, rho_sl, left_head, left_tail, -1.0),
        (xi >= v_star, right, rho_sr, right_head, right_tail, 1.0),
    ):
        rho_k, v_k, p_k = state
        c_k = math.sqrt(gamma * p_k / rho_k)
        outside = side & (sign * (xi - head) >= 0)  # not reached by the wave yet
        star = side & (sign * (xi - tail) < 0)
        fan = side & ~outside & ~star  # inside a rarefaction (empty for a shock)
        rho[outside], v[outside], p[outside] = rho_k, v_k, p_k
        rho[star], v[star], p[star] = rho_s, v_star, p_star
        # Toro eqs. 4.56 (left fan) and 4.63 (right fan)
        base = g2 - sign * g1 / c_k * (v_k - xi[fan])
        rho[fan] = rho_k * base ** (2.0 / (gamma - 1.0))
        v[fan] = g2 * (-sign * c_k + 0.5 * (gamma - 1.0) * v_k + xi[fan])
        p[fan] = p_k * base ** (2.0 * gamma / (gamma - 1.0))
    return RiemannSolution(
        x=x,
        t=t,
        rho=rho,
        v=v,
        p=p,
        p_star=p_star,
        v_star=v_star,
        rho_star_left=rho_sl,
        rho_star_right=rho_sr,
        left_wave="shock" if p_star > left[2] else "rarefaction",
        right_wave="shock" if p_star > right[2] else "rarefaction",
        speeds=speeds,
        gamma=gamma,
    )
