"""Boundaries: reflecting walls (mirror ghosts) and a periodic box (shifted ghosts).

**Walls** at a and b: every particle within reach of a wall has a ghost reflected across it,
with the same density, h, thermal energy and pressure and the velocity reversed. That is a
reflecting wall exactly at the box edge: the ghost pairs cancel in the energy (the walls do
no work), the density next to the wall is the interior one (lesson 06), and nothing has to be
set by hand. The walls push on the gas, so total momentum is not conserved (in Sod it grows
as :math:`(P_L - P_R)\\, t` while no wave has reached a wall).

**Periodic**: the particles within reach of one end get a copy shifted by the box length
beyond the other end, with the same state. Momentum is conserved exactly (pairwise forces).

Both build the extended particle list already in ascending order (ghosts of the left end,
the particles, ghosts of the right end), so no sort is needed.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

__all__ = ["Periodic", "Walls"]


@dataclass(frozen=True)
class Walls:
    """Reflecting walls at ``a`` and ``b`` (mirror ghosts).

    Parameters
    ----------
    a, b : float, default -0.5 and 0.5
        The walls' positions.
    """

    a: float = -0.5
    b: float = 0.5
    periodic = False

    @property
    def box(self) -> tuple[float, float]:
        return (self.a, self.b)

    def extend(
        self, x: np.ndarray, reach: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Sorted positions with ghosts, and per entry its label, its parent and the v sign.

        Labels: real particles keep their index 0..n-1; the ghosts of the left wall are
        n..n+kl-1 (in the order of their parents), those of the right wall follow.
        """
        n = x.size
        kl = int(np.searchsorted(x, self.a + reach, side="left"))  # x < a + reach
        kr = n - int(np.searchsorted(x, self.b - reach, side="right"))  # x > b - reach
        left, right, labels, parent, sign_v = _mirror_labels(n, kl, kr)
        xe = np.concatenate([2 * self.a - x[left], x, 2 * self.b - x[right]])
        return xe, labels, parent, sign_v

    def wrap(self, x: np.ndarray) -> np.ndarray:
        """Walls keep x as it is."""
        return x


@dataclass(frozen=True)
class Periodic:
    """A periodic box [a, b).

    Parameters
    ----------
    a, b : float, default 0.0 and 1.0
        The box's ends.
    """

    a: float = 0.0
    b: float = 1.0
    periodic = True

    @property
    def box(self) -> tuple[float, float]:
        return (self.a, self.b)

    def extend(
        self, x: np.ndarray, reach: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """As :meth:`Walls.extend`, with copies shifted by the box length."""
        n = x.size
        length = self.b - self.a
        if reach >= length:
            raise _SupportTooWide(reach, length)
        kl = int(np.searchsorted(x, self.a + reach, side="left"))  # copied beyond b
        kr = n - int(np.searchsorted(x, self.b - reach, side="right"))  # copied before a
        xe = np.concatenate([x[n - kr :] - length, x, x[:kl] + length])
        return (xe, *_periodic_labels(n, kl, kr))

    def wrap(self, x: np.ndarray) -> np.ndarray:
        """Positions brought back into [a, b)."""
        length = self.b - self.a
        out = np.where(x >= self.b, x - length, x)
        out = np.where(out < self.a, out + length, out)
        return out


@functools.lru_cache(maxsize=16)
def _mirror_labels(n: int, kl: int, kr: int) -> tuple[np.ndarray, ...]:
    """The walls' mirrored particles (left, right, nearest the wall first), and the labels,
    parents and velocity signs of the extended list: the same while n, kl and kr are.

    The arrays are shared between calls, so they are read-only.
    """
    left = np.arange(kl)[::-1]
    right = np.arange(n - kr, n)[::-1]
    labels = np.concatenate([n + np.arange(kl)[::-1], np.arange(n), n + kl + np.arange(kr)[::-1]])
    parent = np.concatenate([np.arange(n), np.arange(kl), np.arange(n - kr, n)])
    sign_v = np.concatenate([np.ones(n), -np.ones(kl + kr)])
    return _read_only(left, right, labels, parent, sign_v)


@functools.lru_cache(maxsize=16)
def _periodic_labels(n: int, kl: int, kr: int) -> tuple[np.ndarray, ...]:
    """As :func:`_mirror_labels`, for the periodic box's shifted copies."""
    labels = np.concatenate([n + kl + np.arange(kr), np.arange(n), n + np.arange(kl)])
    parent = np.concatenate([np.arange(n), np.arange(kl), np.arange(n - kr, n)])
    return _read_only(labels, parent, np.ones(n + kl + kr))


def _read_only(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    """The arrays, made read-only (a cached array must not be changed by a caller)."""
    for array in arrays:
        array.flags.writeable = False
    return arrays


class _SupportTooWide(Exception):
    """The kernel's reach exceeds the periodic box (a ghost would need several images)."""

    def __init__(self, reach: float, length: float) -> None:
        super().__init__(
            f"the kernel's reach {reach:.4g} is not below the box length {length:.4g}: "
            f"use more particles or a smaller eta"
        )
