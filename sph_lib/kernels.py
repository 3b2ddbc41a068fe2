"""Smoothing kernels: the M4 cubic spline of the exercise, as a small kernel object.

A kernel in SPH is written (exercise, equations 2 and 3; Price 2012, eq. 6)

.. math::

    W(r, h) = \\frac{\\sigma_d}{h^d}\\, w(q), \\qquad q = \\frac{|r|}{h},

with a dimensionless shape :math:`w(q)` that vanishes for :math:`q` beyond the support
:math:`R` (in units of :math:`h`), and a normalisation :math:`\\sigma_d` chosen so that
:math:`W` integrates to one over the line, the plane or the volume (:math:`d = 1, 2, 3`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validation import _describe, as_count, as_positive_scalar, as_real_array

__all__ = [
    "GAUSSIAN",
    "KERNELS",
    "M4",
    "M5",
    "M6",
    "WENDLAND_C2",
    "Kernel",
    "cubic_spline",
    "get_kernel",
    "kernel_width",
    "matched_eta",
]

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
        known = ", ".join(str(d) for d in sorted(self.normalisation_by_dim))
        try:
            number = as_count(dim, "dim", minimum=1)
        except ValueError:
            number = None
        if number not in self.normalisation_by_dim:
            raise ValueError(
                f"dim must be one of {known} for kernel {self.name}, got {_describe(dim)}"
            )
        return self.normalisation_by_dim[number]

    def __call__(self, r: Any, h: float, *, dim: int = 1) -> np.ndarray:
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
            If ``h`` is not in [1e-100, 1e100], ``r`` is not an array of finite real numbers,
            or ``dim`` is unknown. Any finite ``r`` is accepted: far beyond the support W = 0.
        """
        sigma = self.normalisation(dim)
        h = as_positive_scalar(h, "h")
        separations = as_real_array(r, "r")
        with np.errstate(over="ignore"):  # |r|/h beyond the float range is inf: w(inf) = 0
            q = np.abs(separations) / h
        power = as_count(dim, "dim", minimum=1)  # a plain int, once normalisation() took it
        return (sigma / h**power) * self.shape(q)


def _m4_shape(q: np.ndarray) -> np.ndarray:
    """M4 shape written as truncated powers: 1/4 (2 - q)_+^3 - (1 - q)_+^3.

    For q <= 1 this is 1 - 3/2 q^2 + 3/4 q^3, for 1 <= q <= 2 it is 1/4 (2 - q)^3, and it is
    0 beyond q = 2: equation (3) of the exercise, without a branch per element.
    """
    q = np.asarray(q, dtype=float)
    outer = np.maximum(2.0 - q, 0.0)
    inner = np.maximum(1.0 - q, 0.0)
    w = outer * outer  # in place from here on: the walks call this on blocks of 10^4 values,
    w *= outer  # where every fresh temporary costs as much as the arithmetic
    w *= 0.25
    inner_cube = inner * inner
    inner_cube *= inner
    w -= inner_cube
    return w


def _m4_shape_derivative(q: np.ndarray) -> np.ndarray:
    """dw/dq of M4: -3 q + 9/4 q^2 (q <= 1), -3/4 (2 - q)^2 (1 <= q <= 2), 0 beyond."""
    q = np.asarray(q, dtype=float)
    outer = np.maximum(2.0 - q, 0.0)
    inner = np.maximum(1.0 - q, 0.0)
    slope = -0.75 * outer  # in place from here on, as in _m4_shape
    slope *= outer
    inner_part = 3.0 * inner
    inner_part *= inner
    slope += inner_part
    return slope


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


def _power(t: np.ndarray, k: int) -> np.ndarray:
    """``t**k`` for a small integer k by repeated multiplication."""
    result = t.copy()
    for _ in range(k - 1):
        result *= t
    return result


def _truncated_powers(
    q: np.ndarray, knots: tuple[float, ...], weights: tuple[float, ...], degree: int
) -> np.ndarray:
    """sum_k weights[k] * (knots[k] - q)_+^degree: the B-spline kernels in one line each."""
    q = np.asarray(q, dtype=float)
    total = np.zeros_like(q)
    for knot, weight in zip(knots, weights, strict=True):
        total += weight * _power(np.maximum(knot - q, 0.0), degree)
    return total


M5 = Kernel(
    name="M5",
    description="M5 quartic spline (Price 2012, eq. 7), support 2.5h",
    support=2.5,
    normalisation_by_dim={1: 1 / 24, 2: 96 / (1199 * math.pi), 3: 1 / (20 * math.pi)},
    normalisation_text={1: "1/24", 2: "96/(1199 pi)", 3: "1/(20 pi)"},
    shape=lambda q: _truncated_powers(q, (2.5, 1.5, 0.5), (1.0, -5.0, 10.0), 4),
    shape_derivative=lambda q: _truncated_powers(q, (2.5, 1.5, 0.5), (-4.0, 20.0, -40.0), 3),
)
"""The M5 quartic spline: (5/2 - q)^4 - 5 (3/2 - q)^4 + 10 (1/2 - q)^4, truncated powers."""

M6 = Kernel(
    name="M6",
    description="M6 quintic spline (Price 2012, eq. 8), support 3h",
    support=3.0,
    normalisation_by_dim={1: 1 / 120, 2: 7 / (478 * math.pi), 3: 1 / (120 * math.pi)},
    normalisation_text={1: "1/120", 2: "7/(478 pi)", 3: "1/(120 pi)"},
    shape=lambda q: _truncated_powers(q, (3.0, 2.0, 1.0), (1.0, -6.0, 15.0), 5),
    shape_derivative=lambda q: _truncated_powers(q, (3.0, 2.0, 1.0), (-5.0, 30.0, -75.0), 4),
)
"""The M6 quintic spline: (3 - q)^5 - 6 (2 - q)^5 + 15 (1 - q)^5, truncated powers."""


def _wendland_c2_1d(q: np.ndarray) -> np.ndarray:
    q = np.minimum(np.asarray(q, dtype=float), 2.0)  # w = 0 beyond 2, also for huge or inf q
    t = 1.0 - 0.5 * q
    return t * t * t * (1.0 + 1.5 * q)


def _wendland_c2_1d_derivative(q: np.ndarray) -> np.ndarray:
    q = np.minimum(np.asarray(q, dtype=float), 2.0)
    t = 1.0 - 0.5 * q
    return -3.0 * q * t * t


WENDLAND_C2 = Kernel(
    name="WendlandC2",
    description="Wendland C2, its 1D form (1 - q/2)^3 (1 + 3q/2) (Wendland 1995), support 2h",
    support=2.0,
    normalisation_by_dim={1: 5 / 8},
    normalisation_text={1: "5/8"},
    shape=_wendland_c2_1d,
    shape_derivative=_wendland_c2_1d_derivative,
)
"""The 1D Wendland C2 kernel; defined here in one dimension only (its 2D/3D form differs)."""

_GAUSS_CUT = 3.0
_GAUSS_LOST = math.exp(-(_GAUSS_CUT**2))


def _gaussian(q: np.ndarray) -> np.ndarray:
    q = np.minimum(np.asarray(q, dtype=float), _GAUSS_CUT)  # no inf * 0 beyond the cut
    return np.where(q < _GAUSS_CUT, np.exp(-q * q), 0.0)


def _gaussian_derivative(q: np.ndarray) -> np.ndarray:
    q = np.minimum(np.asarray(q, dtype=float), _GAUSS_CUT)
    return np.where(q < _GAUSS_CUT, -2.0 * q * np.exp(-q * q), 0.0)


GAUSSIAN = Kernel(
    name="Gaussian",
    description="Gaussian exp(-q^2) truncated at 3h and renormalised (jump of e^-9 at 3h)",
    support=_GAUSS_CUT,
    normalisation_by_dim={
        1: 1 / (math.sqrt(math.pi) * math.erf(_GAUSS_CUT)),
        2: 1 / (math.pi * (1 - _GAUSS_LOST)),
        3: 1 / (math.pi**1.5 * math.erf(_GAUSS_CUT) - 2 * math.pi * _GAUSS_CUT * _GAUSS_LOST),
    },
    normalisation_text={
        1: "1/(sqrt(pi) erf(3))",
        2: "1/(pi (1 - e^-9))",
        3: "1/(pi^(3/2) erf(3) - 6 pi e^-9)",
    },
    shape=_gaussian,
    shape_derivative=_gaussian_derivative,
)
"""The Gaussian kernel cut at q = 3, its constants renormalised so that it integrates to 1."""

KERNELS: dict[str, Kernel] = {k.name: k for k in (M4, M5, M6, WENDLAND_C2, GAUSSIAN)}


def get_kernel(kernel: Kernel | str, name: str = "kernel") -> Kernel:
    """Return a :class:`Kernel`, given one or its name.

    Parameters
    ----------
    kernel : Kernel or str
        A kernel object, or the name of one (case-insensitive): ``"M4"``, ``"M5"``, ``"M6"``,
        ``"WendlandC2"`` or ``"Gaussian"``.
    name : str, default "kernel"
        The argument named in the error message (``"reference"`` for :func:`matched_eta`).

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
        for known_name, known in KERNELS.items():
            if known_name.lower() == kernel.lower():
                return known
    raise ValueError(
        f"{name} must be one of {', '.join(KERNELS)} or a Kernel, got {_describe(kernel)}"
    )


def cubic_spline(r: Any, h: float, *, dim: int = 1) -> np.ndarray:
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
        If ``h`` is not in [1e-100, 1e100], ``r`` is not finite or ``dim`` is not 1, 2 or 3.

    Examples
    --------
    >>> float(cubic_spline(0.0, 1.0))  # 2/3 * w(0) = 2/3
    0.6666666666666666
    """
    return M4(r, h, dim=dim)


def kernel_width(kernel: Kernel | str) -> float:
    """Standard deviation of the 1D kernel in units of h: sqrt(sigma_1 * integral q^2 w(|q|) dq).

    Kernels with different supports smooth alike when their widths, not their supports, agree.

    Parameters
    ----------
    kernel : Kernel or str
        The kernel (1D normalisation).

    Returns
    -------
    float
        The width in units of h (M4: 1/sqrt(3) = 0.577).
    """
    kernel = get_kernel(kernel)
    nodes, weights = np.polynomial.legendre.leggauss(40)
    pieces = np.linspace(0.0, kernel.support, int(2 * kernel.support) + 1)
    second_moment = 0.0
    for a, b in itertools.pairwise(pieces):  # exact for the piecewise polynomials
        q = 0.5 * (b - a) * nodes + 0.5 * (a + b)
        second_moment += 0.5 * (b - a) * float(np.sum(weights * q * q * kernel.shape(q)))
    return math.sqrt(2.0 * kernel.normalisation(1) * second_moment)


def matched_eta(kernel: Kernel | str, eta: float = 1.2, *, reference: Kernel | str = M4) -> float:
    """The eta that gives ``kernel`` the same width as ``reference`` has at ``eta``.

    Parameters
    ----------
    kernel : Kernel or str
        The kernel to match.
    eta : float, default 1.2
        The eta of the reference kernel.
    reference : Kernel or str, default M4
        The reference kernel.

    Returns
    -------
    float
        The eta * width(reference) / width(kernel): M5 1.07, M6 0.98, Wendland C2 1.12.

    Raises
    ------
    ValueError
        If ``eta`` is not a finite number > 0 or a kernel is unknown.
    """
    kernel = get_kernel(kernel, "kernel")
    reference = get_kernel(reference, "reference")
    eta = as_positive_scalar(eta, "eta")
    return eta * kernel_width(reference) / kernel_width(kernel)
