"""SPH interpolation of any field and of its gradient (lessons 10 and 11).

The density sum is one case of a general rule. Any field A is first smoothed by the kernel,

.. math::

    \\langle A \\rangle(x) = \\int A(x') W(x - x', h)\\, dx',                      \\tag{9.1}

and the integral is then replaced by a sum over particles of volume :math:`V_j = m_j / \\rho_j`,

.. math::

    A_i \\approx \\sum_j \\frac{m_j}{\\rho_j} A_j W(x_i - x_j, h).                \\tag{9.2}

With A = rho this is the density sum, equation (1) of the exercise. The gradient moves onto
the kernel, :math:`\\partial W_{ij} / \\partial x_i = (\\sigma / h^2)\\, w'(q_{ij})\\,
\\mathrm{sign}(x_i - x_j)`, in one of the forms a student meets:

.. math::

    \\text{plain:}\\quad (\\partial_x A)_i = \\sum_j V_j A_j \\partial_i W_{ij}      \\tag{10.1}

    \\text{difference:}\\quad (\\partial_x A)_i = \\sum_j V_j (A_j - A_i) \\partial_i W_{ij}
    \\tag{10.2}

    \\text{symmetric:}\\quad (\\partial_x A)_i = \\rho_i \\sum_j m_j
    \\left(\\frac{A_i}{\\rho_i^2} + \\frac{A_j}{\\rho_j^2}\\right) \\partial_i W_{ij}  \\tag{10.3}

    \\text{linear:}\\quad (\\partial_x A)_i = \\frac{\\sum_j V_j (A_j - A_i) \\partial_i W_{ij}}
    {\\sum_j V_j (x_j - x_i) \\partial_i W_{ij}}                                     \\tag{10.4}

(11.2) is exact for a constant field, (11.4) for a linear one as well, at any particle
positions and at an open edge; (11.3) is the form of the momentum equation, whose pair forces
are equal and opposite *only with one h for all particles*: with one h per particle (gather,
:math:`\\partial_i W(r_{ij}, h_i)`) the pair terms no longer cancel and (11.3) does not conserve
momentum (a conservative code symmetrises :math:`W_{ij}` or uses the grad-h form, lessons 12
and 12).
All sums use the pair walks of :mod:`sph_lib.pairs`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ._validation import as_masses, as_positions, as_smoothing_lengths
from .density import _check_scales, _density_sorted, _sums_at_points
from .index import ParticleIndex, as_index
from .kernels import M4, Kernel, get_kernel
from .neighbours import support_reach
from .pairs import Term, pair_sums

__all__ = ["CORRECTIONS", "GRADIENT_FORMS", "gradient", "interpolate"]

GRADIENT_FORMS = ("plain", "difference", "symmetric", "linear")
"""The forms of :func:`gradient`: equations (11.1) to (11.4)."""

CORRECTIONS = ("none", "shepard", "linear")
"""Corrections of :func:`interpolate`: none, zeroth moment (Shepard), first moment (linear)."""


def _as_field(value: Any, count: int, name: str = "A") -> np.ndarray:
    """One finite value of the field per particle."""
    values = as_positions(value, name, minimum=0)
    if values.size != count:
        raise ValueError(
            f"{name} must hold one value per particle ({count}), got {values.size} "
            f"(x holds {count} positions)"
        )
    return values


def _as_choice(value: Any, choices: Sequence[str], name: str) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(choices)}, got {value!r}")
    return value


def _prepare(
    x: Any, h: Any, A: Any, m: Any, rho: Any, kernel: Kernel | str, boundary: Any, box: Any
) -> tuple[ParticleIndex, float | np.ndarray, np.ndarray, np.ndarray, np.ndarray, Kernel]:
    """The door: the inputs checked as :func:`~sph_lib.density` checks them, once.

    Returns the index and h, the field, the masses and rho per particle, all in *sorted*
    order (h a scalar or sorted), and the kernel.
    """
    index = as_index(x, boundary, box)
    h = as_smoothing_lengths(h, index.size)
    masses = np.broadcast_to(as_masses(m, index.size), index.x.shape).astype(float)
    field = _as_field(A, index.size)
    kernel = get_kernel(kernel)
    if rho is not None:
        rho = np.broadcast_to(as_smoothing_lengths(rho, index.size, "rho"), index.x.shape)
    _check_scales(index, h, masses, None)
    hs, ms = index.to_sorted(h), index.to_sorted(masses)
    rho = _density_sorted(index, hs, ms, kernel) if rho is None else index.to_sorted(rho)
    if np.any(rho <= 0):
        raise ValueError("rho must be > 0 at every particle (the volumes are m / rho), got 0")
    return index, hs, index.to_sorted(field), ms, rho, kernel


def _particle_sums(
    index: ParticleIndex,
    hs: float | np.ndarray,
    rows: np.ndarray,
    terms: Sequence[Term],
    kernel: Kernel,
) -> np.ndarray:
    """The sums of ``terms`` (weights ``rows``, sorted order) at every particle, sorted order.

    The ghosts of the index's boundary carry the weights, and the h, of their parents.
    """
    sources = index.sources(kernel.support * float(np.max(hs)))
    source_h = sources.spread(hs)
    reach = support_reach(source_h, kernel, sources.scale)
    targets = None if np.ndim(hs) == 0 else sources.real
    sums = pair_sums(sources.x, sources.spread(rows), 1.0 / source_h, reach, terms, targets)
    return sums[:, sources.real]


def _shapes(kernel: Kernel) -> dict[str, Any]:
    """f(q) of the sums: w, q w, q^2 w, w' and q w'."""
    w, dw = kernel.shape, kernel.shape_derivative
    return {
        "w": w,
        "qw": lambda q: q * w(q),
        "qqw": lambda q: q * q * w(q),
        "dw": dw,
        "qdw": lambda q: q * dw(q),
    }


def interpolate(
    x: Any,
    h: Any,
    A: Any,
    *,
    m: Any = 1.0,
    rho: Any = None,
    kernel: Kernel | str = M4,
    at: Any = None,
    boundary: str | None = None,
    box: Any = None,
    correction: str = "none",
) -> np.ndarray:
    """SPH estimate of the field A: :math:`\\sum_j (m_j / \\rho_j) A_j W(x - x_j, h)` (10.2).

    With ``correction="shepard"`` the sum is divided by the partition of unity
    :math:`\\sum_j V_j W_{ij}` (exact for a constant field); with ``"linear"`` the weights
    :math:`V_j W_{ij}` are corrected with the first two moments so that a linear field is
    reproduced exactly, also at an open edge:
    :math:`A_i = (M_2 S_0 - M_1 S_1) / (M_0 M_2 - M_1^2)`, with
    :math:`M_k = \\sum_j V_j u_{ij}^k W_{ij}`, :math:`S_k = \\sum_j V_j A_j u_{ij}^k W_{ij}`,
    :math:`u_{ij} = (x_j - x_i) / h` (Shepard's value for a particle with no neighbour).

    Parameters
    ----------
    x : array_like or ParticleIndex
        Particle positions, in any order, or an index of them.
    h : float or array_like
        Smoothing length, > 0, or one per particle (gather form, :math:`W(r_{ij}, h_i)`).
    A : array_like
        The field at the particles, one finite value each.
    m : float or array_like, default 1.0
        Masses, >= 0.
    rho : float or array_like, optional
        Densities at the particles, > 0, for the volumes :math:`m_j / \\rho_j`; by default
        :func:`~sph_lib.density` with the same h, kernel and boundary.
    kernel : Kernel or str, default M4
        Smoothing kernel.
    at : array_like, optional
        Points at which to evaluate the estimate instead of at the particles (one h only;
        corrections "none" and "shepard").
    boundary : {"open", "mirror", "periodic"}, optional
        Walls as in :func:`~sph_lib.density` (default "open", or the index's); ghosts carry
        the field of their originals.
    box : tuple of float, optional
        The walls, for "mirror" and "periodic" (default (0.0, 1.0), or the index's).
    correction : {"none", "shepard", "linear"}, default "none"
        Which moments of the weights are corrected.

    Returns
    -------
    numpy.ndarray
        The estimate at each particle, in the order of ``x``, or at each point of ``at``.

    Raises
    ------
    ValueError
        On the bad input of :func:`~sph_lib.density`, if ``A`` or ``rho`` has the wrong length
        or a non-finite value, ``rho`` is not > 0, or ``correction`` is unknown.

    Examples
    --------
    >>> from sph_lib import smoothing_length, uniform_positions
    >>> x = uniform_positions(100)
    >>> a = interpolate(x, smoothing_length(x, 2.0), 3.0 * x, boundary="periodic")
    >>> round(float(a[50]), 12) == round(3.0 * float(x[50]), 12)
    True
    """
    index, h, field, masses, rho, kernel = _prepare(x, h, A, m, rho, kernel, boundary, box)
    correction = _as_choice(correction, CORRECTIONS, "correction")
    volumes = masses / rho
    rows = (
        (volumes * field)[np.newaxis]
        if correction == "none"
        else np.stack([volumes * field, volumes])
    )
    f = _shapes(kernel)
    sigma = kernel.normalisation(1)
    if at is not None:
        if np.ndim(h) != 0:
            raise ValueError("h must be a single smoothing length when at= is given, got an array")
        if correction == "linear":
            raise ValueError('correction="linear" is computed at the particles only, not at=')
        targets = as_positions(at, "at", minimum=1)
        sources = index.sources(kernel.support * h)
        scale = max(sources.scale, float(np.max(np.abs(targets))))
        reach = support_reach(h, kernel, scale)
        source_rows = sources.spread(rows)
        s0 = _sums_at_points(sources.x, source_rows[0], targets, 1.0 / h, f["w"], reach)
        if correction == "none":
            return (sigma / h) * s0
        return s0 / _sums_at_points(sources.x, source_rows[1], targets, 1.0 / h, f["w"], reach)
    if correction == "none":
        (s0,) = _particle_sums(index, h, rows, (Term(f["w"], False, 0),), kernel)
        return index.from_sorted((sigma / h) * s0)
    if correction == "shepard":
        terms = (Term(f["w"], False, 0), Term(f["w"], False, 1))
        s0, m0 = _particle_sums(index, h, rows, terms, kernel)
        return index.from_sorted(s0 / m0)
    terms = (
        Term(f["w"], False, 0),
        Term(f["qw"], True, 0),
        Term(f["w"], False, 1),
        Term(f["qw"], True, 1),
        Term(f["qqw"], False, 1),
    )
    s0, s1, m0, m1, m2 = _particle_sums(index, h, rows, terms, kernel)
    s1, m1 = -s1, -m1  # the odd sums carry sign(x_i - x_j); u_ij = (x_j - x_i) / h
    determinant = m0 * m2 - m1 * m1  # 0 for a particle with no neighbour: Shepard there
    linear = np.divide(m2 * s0 - m1 * s1, determinant, out=np.zeros_like(s0), where=determinant > 0)
    return index.from_sorted(np.where(determinant > 0, linear, s0 / m0))


def gradient(
    x: Any,
    h: Any,
    A: Any,
    *,
    m: Any = 1.0,
    rho: Any = None,
    form: str = "difference",
    kernel: Kernel | str = M4,
    boundary: str | None = None,
    box: Any = None,
) -> np.ndarray:
    """Estimate dA/dx at the particles, in one of the forms (11.1) to (11.4).

    ``"plain"`` differentiates (10.2) as it stands; ``"difference"`` subtracts :math:`A_i`
    times the gradient of the partition of unity (exact for a constant field); ``"symmetric"``
    is the form of the SPH momentum equation, conservative (:math:`\\sum_i V_i (\\partial_x A)_i
    = 0` on a periodic box) only with a scalar ``h``: with one h per particle the pair terms
    :math:`\\partial_i W(r_{ij}, h_i)` and :math:`\\partial_j W(r_{ji}, h_j)` differ, and the total
    is not 0 (use the grad-h momentum equation of lessons 12 and 13 for that); ``"linear"``
    divides the difference form by the discrete first moment
    :math:`\\sum_j V_j (x_j - x_i) \\partial_i W_{ij}`, which is 1 for the integral but not for
    a sum, so that a linear field is exact everywhere (a particle with no neighbour in its
    support gets 0 there).

    Parameters
    ----------
    x : array_like or ParticleIndex
        Particle positions, in any order, or an index of them.
    h : float or array_like
        Smoothing length, > 0, or one per particle (gather form,
        :math:`\\partial_i W(r_{ij}, h_i)`).
    A : array_like
        The field at the particles, one finite value each.
    m : float or array_like, default 1.0
        Masses, >= 0.
    rho : float or array_like, optional
        Densities, > 0; by default :func:`~sph_lib.density` with the same h, kernel, boundary.
    form : {"plain", "difference", "symmetric", "linear"}, default "difference"
        Which of (11.1) to (11.4).
    kernel : Kernel or str, default M4
        Smoothing kernel (its dw/dq).
    boundary : {"open", "mirror", "periodic"}, optional
        Walls as in :func:`~sph_lib.density` (default "open", or the index's); ghosts carry
        the field of their originals (a mirror ghost is an even reflection, so dA/dx of a
        mirrored field vanishes at the wall).
    box : tuple of float, optional
        The walls, for "mirror" and "periodic" (default (0.0, 1.0), or the index's).

    Returns
    -------
    numpy.ndarray
        The estimate of dA/dx at each particle, in the order of ``x``.

    Raises
    ------
    ValueError
        On the bad input of :func:`interpolate`, or if ``form`` is unknown.

    Examples
    --------
    >>> from sph_lib import jittered_positions, smoothing_length
    >>> x = jittered_positions(200, 0.3, seed=1)
    >>> g = gradient(x, smoothing_length(x, 1.2), 2.0 * x + 1.0, form="linear")
    >>> bool(abs(g - 2.0).max() < 1e-9)
    True
    """
    index, h, field, masses, rho, kernel = _prepare(x, h, A, m, rho, kernel, boundary, box)
    form = _as_choice(form, GRADIENT_FORMS, "form")
    volumes = masses / rho
    f = _shapes(kernel)
    scale = kernel.normalisation(1) / (np.asarray(h) ** 2)  # dW/dx = sigma / h^2 w'(q) sign
    if form == "plain":
        rows = (volumes * field)[np.newaxis]
        (s,) = _particle_sums(index, h, rows, (Term(f["dw"], True, 0),), kernel)
        return index.from_sorted(scale * s)
    if form == "symmetric":
        rows = np.stack([masses, masses * field / rho**2])
        terms = (Term(f["dw"], True, 0), Term(f["dw"], True, 1))
        own, others = _particle_sums(index, h, rows, terms, kernel)
        return index.from_sorted(scale * rho * (field / rho**2 * own + others))
    rows = np.stack([volumes, field])
    terms = [Term(f["dw"], True, 0, minus=1)]  # V_j (A_j - A_i), the difference pair by pair
    if form == "linear":
        terms.append(Term(f["qdw"], False, 0))
    sums = _particle_sums(index, h, rows, terms, kernel)
    difference = sums[0]
    if form == "difference":
        return index.from_sorted(scale * difference)
    # sum_j V_j (x_j - x_i) dW_ij/dx_i = -(sigma / h) sum_j V_j q w'(q); it is 0 only for a
    # particle with no neighbour, whose slope is unknown: 0 there
    moment = np.asarray(h) * sums[1]
    slope = np.divide(-difference, moment, out=np.zeros_like(difference), where=moment != 0)
    return index.from_sorted(slope)
