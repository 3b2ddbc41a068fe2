"""Smoothing kernels: the M4 cubic spline of the exercise, as a small kernel object.

A kernel in SPH is written (exercise, equations 2 and 3; Price 2012, eq. 6)

.. math::

    W(r, h) = \\frac{\\sigma_d}{h^d}\\, w(q), \\qquad q = \\frac{|r|}{h},

with a dimensionless shape :math:`w(q)` that vanishes for :math:`q` beyond the support
:math:`R` (in units of :math:`h`), and a normalisation :math:`\\sigma_d` chosen so that
:math:`W` integrates to one over the line, the plane or the volume (:math:`d = 1, 2, 3`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validation import as_positive_scalar

__all__ = ["M4", "Kernel", "cubic_spline", "get_kernel"]

ShapeFunction = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Kernel:
    """A compactly supported SPH smoothing kernel :math:`W = \\sigma_d h^{-d} w(|r|/h)`.

    Parameters
    ----------
    name : str
        Short name, for example ``"M4"``.
    description : str
        One line saying what the kernel is.
    support : float
        Radius :math:`R` beyond which :math:`w(q) = 0`, in units of :math:`h`.
    normalisation_by_dim : Mapping[int, float]
        :math:`\\sigma_d` for each dimension :math:`d` the kernel is defined in.
    normalisation_text : Mapping[int, str]
        The same constants written exactly, for headers and notebooks (``"2/3"``).
    shape : callable
        The dimensionless shape :math:`w(q)` for an array of :math:`q \\ge 0`.
    shape_derivative : callable
        Its derivative :math:`dw/dq`.
    """

    name: str
    description: str
    support: float
    normalisation_by_dim: Mapping[int, float] = field(repr=False)
    normalisation_text: Mapping[int, str] = field(repr=False)
    shape: ShapeFunction = field(repr=False)
    shape_derivative: ShapeFunction = field(repr=False)

    def normalisation(self, dim: int = 1) -> float:
        """Return :math:`\\sigma_d`, the constant that makes :math:`W` integrate to one.

        Parameters
        ----------
        dim : int, default 1
            Number of spatial dimensions.

        Returns
        -------
        float
            :math:`\\sigma_d` (for M4: 2/3, 10/(7 pi), 1/pi in 1, 2, 3 dimensions).

        Raises
        ------
        ValueError
            If the kernel is not defined in ``dim`` dimensions.
        """
        if isinstance(dim, bool) or dim not in self.normalisation_by_dim:
            known = ", ".join(str(d) for d in sorted(self.normalisation_by_dim))
            raise ValueError(f"dim must be one of {known} for kernel {self.name}, got {dim!r}")
        return self.normalisation_by_dim[dim]

    def __call__(self, r: Any, h: float, dim: int = 1) -> np.ndarray:
        """Evaluate :math:`W(r, h) = \\sigma_d h^{-d} w(|r|/h)` (exercise, equations 2-3).

        Parameters
        ----------
        r : array_like
            Separations :math:`r_{ij}` (any sign; only :math:`|r|` matters).
        h : float
            Smoothing length, > 0.
        dim : int, default 1
            Number of spatial dimensions, which sets :math:`\\sigma_d / h^d`.

        Returns
        -------
        numpy.ndarray
            :math:`W` with the shape of ``r``, in units of 1 / length^dim.

        Raises
        ------
        ValueError
            If ``h`` is not a finite number > 0, ``r`` holds NaN or inf, or ``dim`` is unknown.
        """
        sigma = self.normalisation(dim)
        h = as_positive_scalar(h, "h")
        q = np.abs(np.asarray(r, dtype=float)) / h
        if not np.isfinite(q).all():
            raise ValueError("r must be finite: it holds NaN or inf")
        return (sigma / h**dim) * self.shape(q)


def _cube(t: np.ndarray) -> np.ndarray:
    """``t**3`` by two multiplications (numpy has no fast path for the power 3)."""
    return t * t * t


def _m4_shape(q: np.ndarray) -> np.ndarray:
    """M4 shape written as truncated powers: 1/4 (2 - q)_+^3 - (1 - q)_+^3.

    For q <= 1 this is 1 - 3/2 q^2 + 3/4 q^3, for 1 <= q <= 2 it is 1/4 (2 - q)^3, and it is
    0 beyond q = 2: equation (3) of the exercise, without a branch per element.
    """
    q = np.asarray(q, dtype=float)
    outer = np.maximum(2.0 - q, 0.0)
    inner = np.maximum(1.0 - q, 0.0)
    return 0.25 * _cube(outer) - _cube(inner)


def _m4_shape_derivative(q: np.ndarray) -> np.ndarray:
    """dw/dq of M4: -3 q + 9/4 q^2 (q <= 1), -3/4 (2 - q)^2 (1 <= q <= 2), 0 beyond."""
    q = np.asarray(q, dtype=float)
    outer = np.maximum(2.0 - q, 0.0)
    inner = np.maximum(1.0 - q, 0.0)
    return -0.75 * outer * outer + 3.0 * inner * inner


M4 = Kernel(
    name="M4",
    description="M4 cubic spline (Schoenberg 1946; Monaghan & Lattanzio 1985)",
    support=2.0,
    normalisation_by_dim={1: 2.0 / 3.0, 2: 10.0 / (7.0 * math.pi), 3: 1.0 / math.pi},
    normalisation_text={1: "2/3", 2: "10/(7 pi)", 3: "1/pi"},
    shape=_m4_shape,
    shape_derivative=_m4_shape_derivative,
)
"""The M4 cubic spline of the exercise (equation 3), support 2h."""

KERNELS: dict[str, Kernel] = {M4.name: M4}


def get_kernel(kernel: Kernel | str) -> Kernel:
    """Return a :class:`Kernel`, given one or its name.

    Parameters
    ----------
    kernel : Kernel or str
        A kernel object, or the name of one (case-insensitive): ``"M4"``.

    Returns
    -------
    Kernel
        The kernel.

    Raises
    ------
    ValueError
        If ``kernel`` is neither a :class:`Kernel` nor a known name.
    """
    if isinstance(kernel, Kernel):
        return kernel
    if isinstance(kernel, str):
        for name, known in KERNELS.items():
            if name.lower() == kernel.lower():
                return known
    raise ValueError(f"kernel must be one of {', '.join(KERNELS)} or a Kernel, got {kernel!r}")


def cubic_spline(r: Any, h: float, dim: int = 1) -> np.ndarray:
    """The M4 cubic spline kernel :math:`W(r, h)` of the exercise (equations 2 and 3).

    .. math::

        W(r, h) = \\frac{\\sigma_d}{h^d} \\begin{cases}
            1 - \\tfrac32 q^2 + \\tfrac34 q^3 & 0 \\le q \\le 1 \\\\
            \\tfrac14 (2 - q)^3 & 1 \\le q \\le 2 \\\\
            0 & q > 2 \\end{cases}, \\qquad q = |r| / h,

    with :math:`\\sigma_1 = 2/3`, :math:`\\sigma_2 = 10/(7\\pi)`, :math:`\\sigma_3 = 1/\\pi`.
    Equation (3) of the exercise prints the prefactor as :math:`1/(\\pi h^3)`: that is the
    3D constant. In 1D it makes every density :math:`3/(2\\pi h^2)` times too large (about
    3.3e3 for n = 100, eta = 1.2); the exercise's own text uses the correct 1D factor
    :math:`2/(3h)`, which is the default here.

    Parameters
    ----------
    r : array_like
        Separations :math:`r_{ij} = x_i - x_j`.
    h : float
        Smoothing length, > 0.
    dim : int, default 1
        Number of dimensions (1, 2 or 3).

    Returns
    -------
    numpy.ndarray
        :math:`W(r, h)` with the shape of ``r``.

    Raises
    ------
    ValueError
        If ``h`` is not a finite number > 0, ``r`` is not finite or ``dim`` is not 1, 2 or 3.

    Examples
    --------
    >>> float(cubic_spline(0.0, 1.0))  # 2/3 * w(0) = 2/3
    0.6666666666666666
    """
    return M4(r, h, dim=dim)
