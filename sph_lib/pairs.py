"""Kernel sums over pairs of sorted particles: the engine of density, interpolation and gradients.

Every SPH sum in this library has the form

.. math::

    S_i = \\sum_j c_j\\, f(q_{ij})\\, s_{ij}, \\qquad q_{ij} = |x_i - x_j| / h,

with per-particle weights :math:`c_j` (a mass, a volume times a field value, ...), a function
f of q (the kernel shape w, its derivative w', q w', ...) and a sign :math:`s_{ij}` that is 1
for an *even* sum (the density, an interpolant) or :math:`\\mathrm{sign}(x_i - x_j)` for an
*odd* one (a gradient: :math:`\\partial W_{ij} / \\partial x_i = (\\sigma / h^2) w'(q_{ij})
\\mathrm{sign}(x_i - x_j)`). The constant factors (:math:`\\sigma / h` and so on) are applied by
the callers. The particles are sorted once and pairs are visited by their offset k in sorted
order, with no Python loop over particles and memory bounded by the block size:

* one h for all (:func:`pair_sums` with a float ``inv_h``): the pair (i, i + k) is evaluated
  once and serves both particles, since f(q) is the same for both;
* one h per particle, the gather form (``inv_h`` an array): particle i needs its own
  :math:`h_i` for every pair, so each particle of a block walks out to its own reach on both
  sides, successor k and predecessor k; the walk stops for a particle when both lie beyond
  its reach, which is exact because the distance grows with k.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .kernels import ShapeFunction

__all__ = ["BLOCK", "Term", "pair_sums"]

BLOCK = 1 << 15
"""Particles per block: the temporaries of one block (256 KiB each) stay in the CPU cache."""


class Term(NamedTuple):
    """One sum of :func:`pair_sums`: the function f(q), its parity and its row of weights.

    Parameters
    ----------
    shape : callable
        f(q), zero beyond the kernel's support.
    odd : bool
        True for :math:`s_{ij} = \\mathrm{sign}(x_i - x_j)` (gradients), False for 1.
    row : int
        Which row of ``weights`` holds the :math:`c_j` (ignored when ``weights`` is None).
    minus : int, optional
        A row holding a field :math:`a`: the weight of a pair becomes :math:`c_j (a_j - a_i)`,
        the difference taken pair by pair (so a constant field gives exactly 0).
    """

    shape: ShapeFunction
    odd: bool = False
    row: int = 0
    minus: int | None = None


def pair_sums(
    xs: np.ndarray,
    weights: np.ndarray | None,
    inv_h: float | np.ndarray,
    reach: float | np.ndarray,
    terms: Sequence[Term],
    targets: np.ndarray | slice | None = None,
) -> np.ndarray:
    """:math:`\\sum_j c_j f(q_{ij}) s_{ij}` for every particle i and every term, self pair included.

    Parameters
    ----------
    xs : numpy.ndarray
        Positions, ascending (ghosts included).
    weights : numpy.ndarray or None
        Shape (rows, len(xs)): the :math:`c_j` of each row; None for all ones.
    inv_h : float or numpy.ndarray
        1 / h, one for all or one per particle (gather form: particle i uses its own h).
    reach : float or numpy.ndarray
        Largest distance inside the support (:func:`~sph_lib.neighbours.support_reach`), one
        for all or one per particle.
    terms : sequence of Term
        The sums wanted; shapes shared by several terms are evaluated once per pair.
    targets : numpy.ndarray or slice, optional
        Sorted indices, or a range, of the particles whose sums are wanted (per-particle h
        only); the other columns of the result are not complete sums.

    Returns
    -------
    numpy.ndarray
        Shape (len(terms), len(xs)).
    """
    out = np.zeros((len(terms), xs.size))
    for t, term in enumerate(terms):  # the self pair: q = 0, s_ii = 0 for an odd term
        if not term.odd and term.minus is None:
            f0 = float(term.shape(np.zeros(1))[0])
            out[t] = f0 if weights is None else f0 * weights[term.row]
    if np.ndim(inv_h) == 0:
        _symmetric_walk(xs, weights, float(inv_h), float(reach), terms, out)
    else:
        _gather_walk(xs, weights, inv_h, np.asarray(reach), terms, out, targets)
    return out


def _distinct_shapes(terms: Sequence[Term]) -> list[ShapeFunction]:
    shapes: list[ShapeFunction] = []
    for term in terms:
        if all(term.shape is not s for s in shapes):
            shapes.append(term.shape)
    return shapes


def _evaluate(shapes: list[ShapeFunction], q: np.ndarray) -> list[np.ndarray]:
    return [shape(q) for shape in shapes]


def _symmetric_walk(
    xs: np.ndarray,
    weights: np.ndarray | None,
    inv_h: float,
    reach: float,
    terms: Sequence[Term],
    out: np.ndarray,
) -> None:
    """One h: the pair (i, i + k) is evaluated once and added to both particles."""
    n = xs.size
    shapes = _distinct_shapes(terms)
    which = [next(s for s, f in enumerate(shapes) if f is term.shape) for term in terms]
    for start in range(0, n, BLOCK):
        stop = min(start + BLOCK, n)
        active: np.ndarray | None = None  # switches to an index list once few pairs remain
        for k in range(1, n - start):
            if active is None:
                end = min(stop, n - k)
                gap = xs[start + k : end + k] - xs[start:end]
                inside = gap <= reach
                n_inside = int(np.count_nonzero(inside))
                if n_inside == 0:
                    break
                values = _evaluate(shapes, gap * inv_h)  # zero for pairs beyond the support
                lo, hi = slice(start, end), slice(start + k, end + k)
                for t, term in enumerate(terms):
                    f = values[which[t]]
                    if term.minus is not None:  # a_j - a_i: +d for the lower, -d for the upper
                        f = (weights[term.minus, hi] - weights[term.minus, lo]) * f
                    if weights is None:
                        up, down = f, f
                    else:
                        up, down = weights[term.row, hi] * f, weights[term.row, lo] * f
                    if term.odd:  # x_i < x_{i+k}: sign(x_i - x_j) = -1 for the lower one
                        out[t, lo] -= up
                    else:
                        out[t, lo] += up
                    if term.minus is not None:
                        out[t, hi] -= down
                    else:
                        out[t, hi] += down
                if 2 * n_inside < end - start:
                    active = start + np.flatnonzero(inside)
            else:
                active = active[active + k < n]
                gap = xs[active + k] - xs[active]
                keep = gap <= reach
                active = active[keep]
                if active.size == 0:
                    break
                values = _evaluate(shapes, gap[keep] * inv_h)
                for t, term in enumerate(terms):  # indices are distinct for one k: += is exact
                    f = values[which[t]]
                    if term.minus is not None:
                        f = (weights[term.minus, active + k] - weights[term.minus, active]) * f
                    if weights is None:
                        up, down = f, f
                    else:
                        up, down = weights[term.row, active + k] * f, weights[term.row, active] * f
                    out[t, active] += -up if term.odd else up
                    out[t, active + k] += -down if term.minus is not None else down


def _gather_walk(
    xs: np.ndarray,
    weights: np.ndarray | None,
    inv_h: np.ndarray,
    reach: np.ndarray,
    terms: Sequence[Term],
    out: np.ndarray,
    targets: np.ndarray | slice | None,
) -> None:
    """One h per particle: each particle walks to its successors and predecessors in its reach."""
    n = xs.size
    shapes = _distinct_shapes(terms)
    which = [next(s for s, f in enumerate(shapes) if f is term.shape) for term in terms]

    def add(p: np.ndarray | slice, j: np.ndarray | slice, q: np.ndarray, sign: float) -> None:
        values = _evaluate(shapes, q)
        for t, term in enumerate(terms):
            f = values[which[t]] if weights is None else weights[term.row, j] * values[which[t]]
            if term.minus is not None:
                f = f * (weights[term.minus, j] - weights[term.minus, p])
            if term.odd and sign < 0:
                out[t, p] -= f
            else:
                out[t, p] += f

    if isinstance(targets, slice):
        first_target, last_target = targets.start or 0, n if targets.stop is None else targets.stop
        blocks = [
            (s, min(s + BLOCK, last_target), None) for s in range(first_target, last_target, BLOCK)
        ]
    elif targets is None:
        blocks = [(s, min(s + BLOCK, n), None) for s in range(0, n, BLOCK)]
    else:
        blocks = [
            (int(b[0]), int(b[-1]) + 1, b)
            for b in (targets[s : s + BLOCK] for s in range(0, targets.size, BLOCK))
        ]
    for start, stop, indices in blocks:
        dense = indices is None
        after = before = indices  # index lists, used once the walk is sparse
        for k in range(1, n):
            if dense:
                # successors: p in [start, end), j = p + k (sign(x_p - x_j) = -1);
                # predecessors: p in [first, stop), j = p - k
                end, first = min(stop, n - k), max(start, k)
                gap_after = xs[start + k : end + k] - xs[start:end]
                gap_before = xs[first:stop] - xs[first - k : stop - k]
                inside_after = gap_after <= reach[start:end]
                inside_before = gap_before <= reach[first:stop]
                n_after = int(np.count_nonzero(inside_after))
                n_before = int(np.count_nonzero(inside_before))
                if n_after + n_before == 0:
                    break
                if n_after + n_before >= stop - start:  # half the pairs or more: whole slices
                    if n_after:
                        p = slice(start, end)
                        add(p, slice(start + k, end + k), gap_after * inv_h[p], -1.0)
                    if n_before:
                        p = slice(first, stop)
                        add(p, slice(first - k, stop - k), gap_before * inv_h[p], 1.0)
                    continue
                dense = False  # few pairs left: index lists from this k on
                after = start + np.flatnonzero(inside_after)
                before = first + np.flatnonzero(inside_before)
                if after.size:
                    add(after, after + k, gap_after[after - start] * inv_h[after], -1.0)
                if before.size:
                    add(before, before - k, gap_before[before - first] * inv_h[before], 1.0)
                continue
            after = after[after + k < n]
            gap = xs[after + k] - xs[after]
            keep = gap <= reach[after]
            after = after[keep]
            if after.size:
                add(after, after + k, gap[keep] * inv_h[after], -1.0)
            before = before[before >= k]
            gap = xs[before] - xs[before - k]
            keep = gap <= reach[before]
            before = before[keep]
            if before.size:
                add(before, before - k, gap[keep] * inv_h[before], 1.0)
            if after.size == 0 and before.size == 0:
                break
