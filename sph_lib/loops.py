"""Compiled loops (numba) for the per-particle work of the h solve and of a hydro step.

numpy evaluates the kernels, vectorised over the pairs, for any :class:`~sph_lib.Kernel`; these
loops do what follows in one pass each, where numpy needed a call (and a temporary array) per
operation: the safeguarded Newton step of h (:mod:`sph_lib.adaptive`), the gather sums and the
bookkeeping of the density iteration (:mod:`sph_lib.hydro.density`), and the pair forces with
the Courant signal speeds (:mod:`sph_lib.hydro.forces`). Each loop does numpy's arithmetic
operation for operation and sums in the order ``numpy.bincount`` does (pair by pair, from 0.0),
so the numbers are bit for bit those of the vectorised formulas in those modules' docstrings
(``tests/test_loops.py`` checks them against the formulas written in numpy).

They are compiled on first use and cached next to this file (or in the user's cache when it
is not writable), so a fresh process loads them in a fraction of a second (``make`` compiles
them once when it installs the environment: :func:`compile_all`). They take checked
float64 and int64 arrays only: the public functions check their input first.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numba import njit

__all__ = [
    "compile_all",
    "density_iteration",
    "newton_steps",
    "pair_arrays",
    "pair_forces_loop",
    "pair_list",
    "safeguarded_steps",
    "signal_speeds",
]

_OPTIONS = {"error_model": "numpy", "nogil": True}
"""numpy's floating-point rules: inf and nan, never a ZeroDivisionError."""


def _compiled(function: Callable) -> Callable:
    """``numba.njit``, cached on disk where numba finds a writable place, else per process.

    numba caches next to this file, or in the user's cache folder when this one is not
    writable; a user with neither (no home folder) gets the loops compiled in each process.
    """
    try:
        return njit(cache=True, **_OPTIONS)(function)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return njit(cache=False, **_OPTIONS)(function)


@_compiled
def _sign(a: float) -> float:
    """np.sign: 1.0, -1.0, or a itself for 0.0, -0.0 and nan."""
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return -1.0
    return a


@_compiled
def _newton(h: float, rho: float, drho_dh: float, eta: float, m: float) -> tuple:
    """One Newton step for h_a = eta m / rho_a, clamped to [0.8 h, 1.2 h].

    With f = rho - eta m / h and f' = d rho / dh + eta m / h^2, the step is h - f / f'; where
    f' = 0 it goes 20 % the way the sign of f says. Returns the step, f, and that 20 % step.
    """
    target = eta * m / h  # the rho that h stands for
    f = rho - target
    slope = drho_dh + target / h
    lower = 0.8 * h
    upper = 1.2 * h
    towards = lower if f > 0 else upper
    step = h - f / slope if slope != 0 else towards
    if step < lower:
        step = lower
    if step > upper:
        step = upper
    return step, f, towards


@_compiled
def _safeguarded(
    h: float, rho: float, drho_dh: float, eta: float, m: float, low: float, high: float, tol: float
) -> tuple:
    """One safeguarded Newton step: the new h, the bracket [low, high] and whether converged.

    f < 0 means h is too small, f > 0 too large, so the sign of f says which way the root
    lies: the Newton step is taken only when it goes that way, else the largest allowed step
    that way; once the root is bracketed, a step that leaves the bracket is a bisection.
    """
    newton, f, towards = _newton(h, rho, drho_dh, eta, m)
    if f < 0:
        low = max(low, h)
    if f >= 0:
        high = min(high, h)
    new = newton if _sign(newton - h) == -_sign(f) else towards
    if np.isfinite(high) and low > 0 and not (new > low and new < high):
        new = 0.5 * (low + high)
    return new, low, high, abs(new - h) < tol * h


@_compiled
def newton_steps(
    h: np.ndarray, rho: np.ndarray, drho_dh: np.ndarray, eta: float, m: np.ndarray
) -> np.ndarray:
    """The clamped Newton step of every h (1D arrays of one length; m of that length)."""
    out = np.empty(h.size)
    for a in range(h.size):
        out[a] = _newton(h[a], rho[a], drho_dh[a], eta, m[a])[0]
    return out


@_compiled
def safeguarded_steps(
    h: np.ndarray,
    rho: np.ndarray,
    drho_dh: np.ndarray,
    eta: float,
    m: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    tolerance: float,
) -> tuple:
    """The safeguarded step of every h: new h, low, high and converged (m one per h)."""
    n = h.size
    new, low_out, high_out = np.empty(n), np.empty(n), np.empty(n)
    done = np.empty(n, dtype=np.bool_)
    for a in range(n):
        new[a], low_out[a], high_out[a], done[a] = _safeguarded(
            h[a], rho[a], drho_dh[a], eta, m[a], low[a], high[a], tolerance
        )
    return new, low_out, high_out, done


@_compiled
def density_iteration(
    targets: np.ndarray,
    distances: np.ndarray,
    q: np.ndarray,
    w: np.ndarray,
    dw: np.ndarray,
    active: np.ndarray,
    h: np.ndarray,
    rho: np.ndarray,
    drho_dh: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    m: float,
    sigma: float,
    w0: float,
    eta: float,
    tolerance: float,
) -> tuple:
    """One pass of the h-rho iteration on gather entries (target particle, distance).

    For the active particles a: :math:`\\rho_a = (m \\sigma / h_a)(w(0) + \\sum w)` and
    :math:`\\partial\\rho_a/\\partial h_a = (-m \\sigma / h_a^2)(w(0) + \\sum (w + q w'))`
    over the entries of a (``w``, ``dw`` = w(q), w'(q) at ``q`` = distance / h_target), then
    the safeguarded step. A particle that converged keeps its h (its rho is rho(h)) and leaves
    ``active``; the others take the step. Updates the per-particle arrays in place and returns
    the entries of the particles still active with their new q, and how many are active.
    """
    n = h.size
    sums = np.zeros(n)
    slopes = np.zeros(n)
    for e in range(targets.size):
        t = targets[e]
        sums[t] += w[e]
        slopes[t] += w[e] + q[e] * dw[e]
    m_sigma = m * sigma
    minus_m_sigma = -m * sigma
    remaining = 0
    for a in range(n):
        if not active[a]:
            continue
        h_a = h[a]
        rho[a] = m_sigma / h_a * (w0 + sums[a])
        drho_dh[a] = minus_m_sigma / (h_a * h_a) * (w0 + slopes[a])
        new, low[a], high[a], done = _safeguarded(
            h_a, rho[a], drho_dh[a], eta, m, low[a], high[a], tolerance
        )
        if done:
            active[a] = False
        else:
            h[a] = new
            remaining += 1
    if remaining == 0:
        return targets[:0], distances[:0], q[:0], 0
    keep = 0
    for e in range(targets.size):
        if active[targets[e]]:
            keep += 1
    new_targets = np.empty(keep, dtype=targets.dtype)
    new_distances = np.empty(keep)
    new_q = np.empty(keep)
    k = 0
    for e in range(targets.size):
        t = targets[e]
        if active[t]:
            new_targets[k] = t
            new_distances[k] = distances[e]
            new_q[k] = distances[e] / h[t]
            k += 1
    return new_targets, new_distances, new_q, remaining


@_compiled
def pair_forces_loop(
    pi: np.ndarray,
    pj: np.ndarray,
    ti: np.ndarray,
    tj: np.ndarray,
    real_i: np.ndarray,
    real_j: np.ndarray,
    dx: np.ndarray,
    sign_i: np.ndarray,
    sign_j: np.ndarray,
    dw_i: np.ndarray,
    dw_j: np.ndarray,
    h: np.ndarray,
    v: np.ndarray,
    u: np.ndarray,
    rho: np.ndarray,
    omega: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    m: float,
    sigma: float,
    alpha: float,
    beta: float,
    alpha_u: float,
    thermal: bool,
) -> tuple:
    """dv/dt, du/dt and, per pair, min(0, v_ab . r_ab-hat) and max(c_a, c_b) + 2 |that|.

    The formulas of :func:`sph_lib.hydro.forces.pair_forces` (its module docstring), pair by
    pair; ``dw_i``, ``dw_j`` are w'(r / h) with each end's h. A ghost end (``real`` 0.0)
    adds a zero to particle 0, as the bincounts of the vectorised form do.
    """
    n = h.size
    acc_vi, acc_vj = np.zeros(n), np.zeros(n)
    acc_ui, acc_uj = np.zeros(n), np.zeros(n)
    acc_hi, acc_hj = np.zeros(n), np.zeros(n)
    approaching = np.empty(dx.size)
    vsig = np.empty(dx.size)
    heat_on = thermal and alpha_u > 0
    m_alpha_u = m * alpha_u
    for k in range(dx.size):
        a, b = pi[k], pj[k]
        unit = _sign(dx[k])
        ha, hb = h[a], h[b]
        fa = sigma / (ha * ha) * dw_i[k]  # dW/dr with h_a, <= 0
        fb = sigma / (hb * hb) * dw_j[k]
        vr = (v[a] * sign_i[k] - v[b] * sign_j[k]) * unit  # v_ab . r_ab-hat
        close = vr if vr < 0.0 else 0.0
        if np.isnan(vr):
            close = vr
        approaching[k] = close
        speed = abs(vr)
        ca, cb = c[a], c[b]
        rho_a, rho_b = rho[a], rho[b]
        q_a = -0.5 * rho_a * (alpha * ca + beta * speed) * close
        q_b = -0.5 * rho_b * (alpha * cb + beta * speed) * close
        g_a = fa / (omega[a] * (rho_a * rho_a))
        g_b = fb / (omega[b] * (rho_b * rho_b))
        stress_a, stress_b = p[a] + q_a, p[b] + q_b
        force = m * (stress_a * g_a + stress_b * g_b) * unit
        acc_vi[ti[k]] += -force * real_i[k]
        acc_vj[tj[k]] += force * real_j[k]
        vsig[k] = max(ca, cb) + 2.0 * abs(close)
        if thermal:
            acc_ui[ti[k]] += m * stress_a * g_a * vr * real_i[k]
            acc_uj[tj[k]] += m * stress_b * g_b * vr * real_j[k]
        if heat_on:
            vsig_u = np.sqrt(abs(p[a] - p[b]) / (0.5 * (rho_a + rho_b)))
            bracket = 0.5 * (fa / (omega[a] * rho_a) + fb / (omega[b] * rho_b))
            heat = m_alpha_u * vsig_u * (u[a] - u[b]) * bracket
            acc_hi[ti[k]] += heat * real_i[k]
            acc_hj[tj[k]] += heat * real_j[k]
    dvdt = acc_vi + acc_vj
    dudt = acc_ui + acc_uj
    if heat_on:
        dudt += acc_hi - acc_hj
    return dvdt, dudt, approaching, vsig


@_compiled
def pair_list(xs: np.ndarray, reach: np.ndarray) -> tuple:
    """All pairs (i < j) of sorted ``xs`` with x_j - x_i < max(reach_i, reach_j).

    Forward, i finds j = i + k while x_j - x_i < reach_i; backward, j finds i = j - k while
    x_j - x_i < reach_j, and keeps the pairs not already found (x_j - x_i >= reach_i). The
    distance grows with k, so each walk stops at its first offset out of reach. The forward
    pairs come first, ordered by k and then i, the backward ones by k and then j: the order
    in which the sums add them.
    """
    n = xs.size
    forward = np.zeros(n, dtype=np.int64)  # offsets in reach of each i, forward
    for i in range(n):
        k = 1
        while i + k < n and xs[i + k] - xs[i] < reach[i]:
            k += 1
        forward[i] = k - 1
    backward = np.zeros(n + 1, dtype=np.int64)  # pairs per offset, backward (new ones only)
    longest = 0
    for j in range(n):
        k = 1
        while j - k >= 0 and xs[j] - xs[j - k] < reach[j]:
            if xs[j] - xs[j - k] >= reach[j - k]:
                backward[k] += 1
            k += 1
        longest = max(longest, k - 1)
    longest = max(longest, int(forward.max()) if n else 0)
    per_k_forward = np.zeros(longest + 2, dtype=np.int64)
    for i in range(n):
        for k in range(1, forward[i] + 1):
            per_k_forward[k] += 1
    total_forward = per_k_forward.sum()
    total = total_forward + backward[: longest + 2].sum()
    first, second = np.empty(total, dtype=np.int64), np.empty(total, dtype=np.int64)
    cursor = np.zeros(longest + 2, dtype=np.int64)
    start = 0
    for k in range(1, longest + 1):
        cursor[k] = start
        start += per_k_forward[k]
    for i in range(n):
        for k in range(1, forward[i] + 1):
            first[cursor[k]], second[cursor[k]] = i, i + k
            cursor[k] += 1
    for k in range(1, longest + 1):
        cursor[k] = start
        start += backward[k]
    for j in range(n):
        k = 1
        while j - k >= 0 and xs[j] - xs[j - k] < reach[j]:
            if xs[j] - xs[j - k] >= reach[j - k]:
                first[cursor[k]], second[cursor[k]] = j - k, j
                cursor[k] += 1
            k += 1
    return first, second


@_compiled
def signal_speeds(
    c: np.ndarray,
    targets_i: np.ndarray,
    targets_j: np.ndarray,
    inside_i: np.ndarray,
    inside_j: np.ndarray,
    vsig_pair: np.ndarray,
) -> np.ndarray:
    """v_sig,a: the largest of c_a and the signal speeds of a's pairs inside its support."""
    vsig = c.copy()
    for k in range(vsig_pair.size):
        if inside_i[k]:
            a = targets_i[k]
            vsig[a] = max(vsig[a], vsig_pair[k])
        if inside_j[k]:
            b = targets_j[k]
            vsig[b] = max(vsig[b], vsig_pair[k])
    return vsig


@_compiled
def pair_arrays(
    si: np.ndarray,
    sj: np.ndarray,
    xe: np.ndarray,
    labels: np.ndarray,
    parent: np.ndarray,
    sign_v: np.ndarray,
    n: int,
) -> tuple:
    """What a step needs of each pair (si, sj) of the extended list, ghost-ghost pairs dropped.

    Labels below ``n`` are real particles, the others ghosts; ``parent`` and ``sign_v`` are
    per label. Returns, per pair kept: the labels i, j, the entries si, sj, dx = x_i - x_j,
    r = |dx|, the parents, the velocity signs, the bins ti, tj (0 for a ghost) and 1.0 or 0.0
    for a real or a ghost end; then the density's gather entries (the pairs with a real i,
    then those with a real j) and their particles.
    """
    kept = 0
    real_ends = 0
    for k in range(si.size):
        a, b = labels[si[k]], labels[sj[k]]
        if a < n or b < n:
            kept += 1
            real_ends += (a < n) + (b < n)
    i, j = np.empty(kept, np.int64), np.empty(kept, np.int64)
    ki, kj = np.empty(kept, np.int64), np.empty(kept, np.int64)
    dx, r = np.empty(kept), np.empty(kept)
    pi, pj = np.empty(kept, np.int64), np.empty(kept, np.int64)
    sign_i, sign_j = np.empty(kept), np.empty(kept)
    ti, tj = np.empty(kept, np.int64), np.empty(kept, np.int64)
    real_i, real_j = np.empty(kept), np.empty(kept)
    gather, gather_targets = np.empty(real_ends, np.int64), np.empty(real_ends, np.int64)
    p = 0
    for k in range(si.size):
        a, b = labels[si[k]], labels[sj[k]]
        if not (a < n or b < n):
            continue
        i[p], j[p], ki[p], kj[p] = a, b, si[k], sj[k]
        dx[p] = xe[si[k]] - xe[sj[k]]
        r[p] = abs(dx[p])
        pi[p], pj[p] = parent[a], parent[b]
        sign_i[p], sign_j[p] = sign_v[a], sign_v[b]
        ti[p] = a if a < n else 0
        tj[p] = b if b < n else 0
        real_i[p] = 1.0 if a < n else 0.0
        real_j[p] = 1.0 if b < n else 0.0
        p += 1
    g = 0
    for p in range(kept):
        if i[p] < n:
            gather[g], gather_targets[g] = p, i[p]
            g += 1
    for p in range(kept):
        if j[p] < n:
            gather[g], gather_targets[g] = p, j[p]
            g += 1
    return (
        i,
        j,
        ki,
        kj,
        dx,
        r,
        pi,
        pj,
        sign_i,
        sign_j,
        ti,
        tj,
        real_i,
        real_j,
        gather,
        gather_targets,
    )


def compile_all() -> float:
    """Compile every loop for the argument types the library passes, and cache it on disk.

    ``make`` runs this once when it installs the environment, so that no lesson waits for the
    compiler (about 5 s on the 2-core machine) and parallel test processes do not compile the
    same loops side by side. Returns the seconds it took (a fraction of one when cached).
    """
    import time

    from .adaptive import adaptive_smoothing_lengths, newton_update
    from .hydro import run_shock_tube
    from .hydro.timestep import courant_time_step
    from .particles import uniform_positions

    start = time.perf_counter()
    run_shock_tube((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), n_left=80, t_end=0.01)
    x = uniform_positions(64)
    adaptive_smoothing_lengths(x, eta=1.2)
    adaptive_smoothing_lengths(x, m=np.linspace(1.0, 2.0, x.size), eta=1.2)
    newton_update([0.1, 0.2], [10.0, 5.0], [-50.0, -10.0], eta=1.2)
    courant_time_step(x, np.zeros(x.size), np.ones(x.size), np.full(x.size, 0.02))
    return time.perf_counter() - start
