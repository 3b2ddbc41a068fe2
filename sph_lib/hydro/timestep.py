"""The time step: Courant, force (pressure and gravity) and an optional cap.

:math:`\\Delta t = \\min_a C h_a / v^{\\rm dt}_{\\rm sig,a}`,
:math:`v^{\\rm dt}_{\\rm sig,a} = \\max_b [\\max(c_a, c_b) + 2 \\max(0, -v_{ab}\\cdot\\hat r_{ab})]`
over b = a and the neighbours within the support of :math:`h_a` (the library's one support
test, :func:`~sph_lib.neighbours.within_support`), and the force limit
:math:`0.25 \\sqrt{h_a / |a_a|}` (as in Phantom), where :math:`a_a` includes self-gravity:
that is the gravity limit, which sets the step of a cold (pressureless) collapse.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..kernels import Kernel, get_kernel
from ..neighbours import support_reach, within_support
from .density import Pairs

__all__ = ["FORCE_FACTOR", "courant_time_step", "force_time_step"]

FORCE_FACTOR = 0.25
"""The force time step 0.25 sqrt(h / |a|), as in Phantom."""


def _courant_step(
    c: np.ndarray,
    h: np.ndarray,
    targets_i: np.ndarray,
    targets_j: np.ndarray,
    inside_i: np.ndarray,
    inside_j: np.ndarray,
    vsig_pair: np.ndarray,
    courant: float,
) -> float:
    """C min_a h_a / v_sig,a with v_sig,a the largest of c_a and its pairs' signal speeds.

    ``targets_i``, ``targets_j`` are the pairs' ends; only those ``inside_i``, ``inside_j``
    (real, and within the support of their own h) count.
    """
    from ..loops import signal_speeds  # compiled on first use

    vsig = signal_speeds(c, targets_i, targets_j, inside_i, inside_j, vsig_pair)
    with np.errstate(divide="ignore"):  # vsig = 0: no Courant limit (dust at rest)
        return courant * float((h / vsig).min())


def pairs_courant_step(
    pairs: Pairs,
    x_scale: float,
    h: np.ndarray,
    c: np.ndarray,
    vsig_pair: np.ndarray,
    kernel: Kernel,
    courant: float,
) -> float:
    """The Courant step of the particles from their pair list (module docstring)."""
    n = pairs.n
    i, j = pairs.i, pairs.j
    reach = support_reach(h, kernel, x_scale)  # each particle's, as its pairs' ends need it
    inside_i = (i < n) & within_support(pairs.r, reach[pairs.pi])
    inside_j = (j < n) & within_support(pairs.r, reach[pairs.pj])
    return _courant_step(c, h, i, j, inside_i, inside_j, vsig_pair, courant)


def force_time_step(h: np.ndarray, dvdt: np.ndarray) -> float:
    """:math:`0.25 \\min_a \\sqrt{h_a / |a_a|}` (inf when no particle accelerates)."""
    with np.errstate(divide="ignore"):
        return FORCE_FACTOR * float(np.sqrt(h / np.abs(dvdt)).min())


def courant_time_step(
    x: Any, v: Any, c: Any, h: Any, *, courant: float = 0.3, kernel: Kernel | str = "M4"
) -> float:
    """The Courant time step (module docstring) of particles with open boundaries.

    Parameters
    ----------
    x, v, c, h : array_like
        Positions (ascending), velocities, sound speeds and smoothing lengths.
    courant : float, default 0.3
        The Courant factor C.
    kernel : Kernel or str, default "M4"
        Sets the support.

    Returns
    -------
    float
        The time step.

    Examples
    --------
    >>> round(courant_time_step([0.0, 0.1, 0.2], [0.0, 0.0, 0.0], [1.0, 1.0, 2.0], [0.1] * 3), 4)
    0.015
    """
    x, v, c, h = (np.asarray(a, dtype=float) for a in (x, v, c, h))
    kernel = get_kernel(kernel)
    scale = float(np.max(np.abs(x)))
    from ..loops import pair_list

    i, j = pair_list(x, support_reach(h, kernel, scale))
    r = x[j] - x[i]
    vr = (v[i] - v[j]) * np.sign(x[i] - x[j])
    vsig_pair = np.maximum(c[i], c[j]) + 2.0 * np.abs(np.minimum(vr, 0.0))
    inside_i = within_support(r, support_reach(h[i], kernel, scale))
    inside_j = within_support(r, support_reach(h[j], kernel, scale))
    return _courant_step(c, h, i, j, inside_i, inside_j, vsig_pair, courant)
