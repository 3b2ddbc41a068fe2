"""Self-gravity in 1D: every particle is an infinite sheet (Binney & Tremaine 2008, sec. 5.1).

A sheet of surface mass m pulls with :math:`2 \\pi G m` towards itself whatever the distance,
so the pull on particle i depends only on how much mass lies on each side of it:

.. math::

    g_i = -2 \\pi G \\sum_{j \\ne i} m_j\\, \\mathrm{sign}(x_i - x_j)
        = 2 \\pi G \\left(M_{\\rm right}(x_i) - M_{\\rm left}(x_i)\\right)
    \\qquad \\text{(isolated sheets, } \\phi'' = 4 \\pi G \\rho).

**Periodic box** :math:`[a, b)`, :math:`L = b - a`. A periodic potential exists only for a
mean density of zero, so the mean is taken out (the Jeans swindle):
:math:`\\phi'' = 4 \\pi G (\\rho - \\rho_0)`, :math:`\\rho_0 = M / L`. The Green's function of
one sheet over the box is :math:`\\phi(d) = 2 \\pi G m (|d| - d^2 / L)` on the raw separation
:math:`d \\in (-L, L)` of two positions in the box (periodic: it equals
:math:`2 \\pi G m\\, d' (L - d') / L` with :math:`d' = d \\bmod L`), so

.. math::

    g_i = -2 \\pi G \\sum_j m_j \\left(\\mathrm{sign}(x_i - x_j) - \\frac{2 (x_i - x_j)}{L}\\right)
        = -4 \\pi G \\left[M(<x_i) - \\rho_0 (x_i - x_{\\rm cm}) - \\frac{M}{2}\\right],

with :math:`M(<x_i)` the mass left of :math:`x_i` plus half of the mass at :math:`x_i`
(particle i's own included). Both fields come from the sorted cumulative mass, O(N log N), and
the total force :math:`\\sum_i m_i g_i` vanishes (each pair's two terms cancel; to round-off).

The energy is :math:`W = \\tfrac12 \\sum_i \\sum_{j \\ne i} m_i m_j \\phi(x_i - x_j) / m_j`, with
:math:`\\phi/m = 2 \\pi G |d|` (isolated) or :math:`2 \\pi G (|d| - d^2 / L)` (periodic): the
constant of the potential is chosen so that two sheets at one place have zero energy.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ._validation import as_box, as_masses, as_positions, as_positive_scalar
from .neighbours import sorted_order

__all__ = [
    "direct_gravitational_energy",
    "direct_self_gravity",
    "gravitational_energy",
    "self_gravity",
]


def _checked(
    x: Any, m: Any, G: Any, box: Any
) -> tuple[np.ndarray, np.ndarray, float, tuple[float, float] | None]:
    """Validated positions, one mass per particle, G and the box (None when isolated)."""
    x = as_positions(x, "x", minimum=1)
    masses = np.broadcast_to(np.asarray(as_masses(m, x.size), dtype=float), x.shape)
    G = as_positive_scalar(G, "G")
    if box is None:
        return x, masses, G, None
    box = as_box(box, "box")
    outside = (x < box[0]) | (x > box[1])
    if outside.any():
        first = int(np.flatnonzero(outside)[0])
        raise ValueError(
            f"x must lie in the periodic box [{box[0]!r}, {box[1]!r}]: {int(outside.sum())} "
            f"position(s) do not (first at index {first}: {float(x[first])!r})"
        )
    return x, masses, G, box


def _gravity(
    x: np.ndarray, m: np.ndarray | float, G: float, box: tuple[float, float] | None
) -> np.ndarray:
    """:func:`self_gravity` on checked input (the hydro step calls this; ``m`` may be a float).

    Equal masses without coincident positions (the common case) need no cumulative sum:
    the mass strictly left of the i-th sorted sheet is i m.
    """
    order = sorted_order(x)
    xs = x if order is None else x[order]
    n = xs.size
    equal = np.ndim(m) == 0
    ms = m if equal or order is None else m[order]
    distinct = np.empty(n, dtype=bool)
    distinct[0] = True
    np.not_equal(xs[1:], xs[:-1], out=distinct[1:])
    ties = not distinct.all()
    if equal and not ties:
        total = float(m) * n
        # M_right - M_left = (n - 1 - i) m - i m
        g = (2.0 * math.pi * G * float(m)) * (n - 1.0 - 2.0 * np.arange(n))
    else:
        ms = np.broadcast_to(ms, (n,))
        cumulative = np.concatenate(([0.0], np.cumsum(ms)))
        total = float(cumulative[-1])
        if ties:  # a run of equal positions [first, stop) shares one mass on each side
            index = np.arange(n)
            first = np.maximum.accumulate(np.where(distinct, index, 0))
            last = np.empty(n, dtype=bool)
            last[-1] = True
            last[:-1] = distinct[1:]
            stop = np.minimum.accumulate(np.where(last, index + 1, n)[::-1])[::-1]
            left, right = cumulative[first], total - cumulative[stop]
        else:
            left, right = cumulative[:-1], total - cumulative[1:]
        g = 2.0 * math.pi * G * (right - left)
    if box is not None:
        length = box[1] - box[0]
        moment = float(np.sum(xs - box[0])) * float(m) if equal else float(np.dot(ms, xs - box[0]))
        centre = moment / total if total > 0 else 0.0
        g += 4.0 * math.pi * G * total / length * ((xs - box[0]) - centre)
    if total > 0:  # the pair terms cancel exactly; take out what round-off leaves
        g -= (float(np.sum(g)) * float(m) if equal else float(np.dot(ms, g))) / total
    if order is None:
        return g
    out = np.empty_like(g)
    out[order] = g
    return out


def self_gravity(x: Any, *, m: Any = 1.0, G: float = 1.0, box: Any = None) -> np.ndarray:
    """The gravitational acceleration of every particle (sheet) in 1D (module docstring).

    Parameters
    ----------
    x : array_like
        Positions, any order; inside ``box`` when it is given.
    m : float or array_like, default 1.0
        One mass for all, or one per particle; >= 0.
    G : float, default 1.0
        The gravitational constant, > 0.
    box : tuple of float, optional
        ``(a, b)``: a periodic box with the mean density subtracted
        (:math:`\\phi'' = 4 \\pi G (\\rho - \\rho_0)`). ``None``: isolated sheets.

    Returns
    -------
    numpy.ndarray
        :math:`g_i`, in the order of ``x``; :math:`\\sum_i m_i g_i = 0` to round-off.

    Raises
    ------
    ValueError
        Naming the argument: positions not finite or beyond 1e100, a negative mass or a wrong
        number of masses, G not > 0, a box that is not (a, b) with a < b or a position outside it.

    Examples
    --------
    >>> self_gravity([0.0, 1.0], m=1.0, G=1.0 / (2 * np.pi)).tolist()  # pulled together
    [1.0, -1.0]
    >>> g = self_gravity((np.arange(8) + 0.5) / 8, m=0.125, box=(0.0, 1.0))
    >>> bool(abs(g).max() < 1e-14)  # an even lattice: the mean is all there is, no force
    True
    """
    x, masses, G, box = _checked(x, m, G, box)
    equal = masses.size == 0 or bool(np.all(masses == masses[0]))
    return _gravity(x, float(masses[0]) if equal and masses.size else masses, G, box)


def direct_self_gravity(x: Any, *, m: Any = 1.0, G: float = 1.0, box: Any = None) -> np.ndarray:
    """:func:`self_gravity` by the direct O(N^2) sum over pairs (the reference for tests).

    Parameters
    ----------
    x : array_like
        Positions, any order; inside ``box`` when it is given.
    m : float or array_like, default 1.0
        One mass for all, or one per particle; >= 0.
    G : float, default 1.0
        The gravitational constant, > 0.
    box : tuple of float, optional
        ``(a, b)``: a periodic box with the mean density subtracted; ``None``: isolated.

    Returns
    -------
    numpy.ndarray
        :math:`-2 \\pi G \\sum_j m_j [\\mathrm{sign}(d_{ij}) - 2 d_{ij} / L]`,
        :math:`d_{ij} = x_i - x_j` (the second term only in a box).
    """
    x, masses, G, box = _checked(x, m, G, box)
    d = x[:, None] - x[None, :]
    kernel = np.sign(d)
    if box is not None:
        kernel = kernel - 2.0 * d / (box[1] - box[0])
    return -2.0 * math.pi * G * (kernel @ masses)


def gravitational_energy(x: Any, *, m: Any = 1.0, G: float = 1.0, box: Any = None) -> float:
    """The gravitational energy W of the sheets (module docstring), O(N log N).

    :math:`W = 2 \\pi G \\sum_{i<j} m_i m_j (|d_{ij}| - d_{ij}^2 / L)` (no second term when
    isolated); :math:`-\\partial W / \\partial x_i = m_i g_i` with g from :func:`self_gravity`.

    Parameters
    ----------
    x : array_like
        Positions, any order; inside ``box`` when it is given.
    m : float or array_like, default 1.0
        One mass for all, or one per particle; >= 0.
    G : float, default 1.0
        The gravitational constant, > 0.
    box : tuple of float, optional
        ``(a, b)``: a periodic box with the mean density subtracted; ``None``: isolated.

    Returns
    -------
    float
        W (>= 0 for isolated sheets).

    Examples
    --------
    >>> round(gravitational_energy([0.0, 1.0], m=1.0, G=1.0 / (2 * np.pi)), 12)
    1.0
    """
    x, masses, G, box = _checked(x, m, G, box)
    return _energy(x, masses, G, box)


def _energy(x: np.ndarray, m: np.ndarray, G: float, box: tuple[float, float] | None) -> float:
    """:func:`gravitational_energy` on checked input."""
    order = sorted_order(x)
    ms = m if order is None else m[order]
    origin = box[0] if box is not None else float(np.median(x))
    xs = (x if order is None else x[order]) - origin
    before = np.cumsum(ms) - ms  # mass of the particles before each, in sorted order
    moment_before = np.cumsum(ms * xs) - ms * xs
    # sum_{i<j} m_i m_j (x_j - x_i) for sorted x (ties add zero either way)
    spread = float(np.sum(ms * (xs * before - moment_before)))
    energy = spread
    if box is not None:
        total = float(ms.sum())
        mean = float(np.dot(ms, xs)) / total if total > 0 else 0.0
        # sum_{i<j} m_i m_j d_ij^2 = M sum m (x - x_cm)^2
        energy -= total * float(np.dot(ms, (xs - mean) ** 2)) / (box[1] - box[0])
    return 2.0 * math.pi * G * energy


def direct_gravitational_energy(x: Any, *, m: Any = 1.0, G: float = 1.0, box: Any = None) -> float:
    """:func:`gravitational_energy` by the direct O(N^2) sum over pairs (the reference).

    Parameters
    ----------
    x : array_like
        Positions, any order; inside ``box`` when it is given.
    m : float or array_like, default 1.0
        One mass for all, or one per particle; >= 0.
    G : float, default 1.0
        The gravitational constant, > 0.
    box : tuple of float, optional
        ``(a, b)``: a periodic box with the mean density subtracted; ``None``: isolated.

    Returns
    -------
    float
        :math:`\\pi G \\sum_i \\sum_j m_i m_j (|d_{ij}| - d_{ij}^2 / L)`.
    """
    x, masses, G, box = _checked(x, m, G, box)
    d = np.abs(x[:, None] - x[None, :])
    pair = d if box is None else d - d * d / (box[1] - box[0])
    return float(math.pi * G * masses @ pair @ masses)
