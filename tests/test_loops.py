"""The compiled loops (sph_lib/loops.py) against the same formulas written with numpy arrays.

Each loop claims to do numpy's arithmetic operation for operation and to sum in bincount's
order, so that the results are bit for bit those of the vectorised formulas: the references
here are those formulas, as the library computed them before the loops existed. Exact
equality is asserted (``np.array_equal``), on random inputs that reach every branch.
"""

from __future__ import annotations

import numpy as np
import pytest

import sph_lib as sph
from sph_lib import loops
from sph_lib.hydro import run_shock_tube
from sph_lib.hydro.boundaries import Periodic, Walls
from sph_lib.hydro.density import build_pairs, solve_density
from sph_lib.hydro.forces import pair_forces
from sph_lib.kernels import M4, M6
from sph_lib.neighbours import support_reach, within_support

SOD = ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1))


# --- the formulas with numpy arrays -----------------------------------------------------------


def newton_reference(h, rho, drho_dh, eta, m):
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        target = eta * m / h
        f = rho - target
        slope = drho_dh + target / h
        step = np.where(slope != 0, h - f / slope, np.where(f > 0, 0.8 * h, 1.2 * h))
    return np.clip(step, 0.8 * h, 1.2 * h)


def safeguarded_reference(h, rho, drho_dh, eta, m, low, high, tolerance):
    f = rho - eta * m / h
    newton = newton_reference(h, rho, drho_dh, eta, m)
    low = np.where(f < 0, np.maximum(low, h), low)
    high = np.where(f >= 0, np.minimum(high, h), high)
    towards = np.where(f > 0, 0.8 * h, 1.2 * h)
    right_way = np.sign(newton - h) == -np.sign(f)
    new = np.where(right_way, newton, towards)
    bracketed = np.isfinite(high) & (low > 0)
    outside = bracketed & ~((new > low) & (new < high))
    new = np.where(outside, 0.5 * (low + high), new)
    return new, low, high, np.abs(new - h) < tolerance * h


def pair_list_reference(xs, reach):
    n = xs.size
    first, second = [], []
    active = np.arange(n - 1)
    k = 1
    while active.size:
        d = xs[active + k] - xs[active]
        active = active[d < reach[active]]
        first.append(active)
        second.append(active + k)
        k += 1
        active = active[active + k < n]
    active = np.arange(1, n)
    k = 1
    while active.size:
        d = xs[active] - xs[active - k]
        inside = d < reach[active]
        active = active[inside]
        new = d[inside] >= reach[active - k]
        first.append(active[new] - k)
        second.append(active[new])
        k += 1
        active = active[active - k >= 0]
    return np.concatenate(first), np.concatenate(second)


def density_reference(pairs, m, h_guess, kernel, eta, tolerance):
    """The h-rho iteration of sph_lib.hydro.density on a fixed pair list, with numpy."""
    n = pairs.n
    sigma = kernel.normalisation(1)
    w0 = float(kernel.shape(np.zeros(1))[0])
    h = h_guess.copy()
    i, j, r = pairs.i, pairs.j, pairs.r
    targets = np.concatenate([i[i < n], j[j < n]])
    distances = np.concatenate([r[i < n], r[j < n]])
    active = np.ones(n, dtype=bool)
    rho, drho_dh = np.empty(n), np.empty(n)
    low, high = np.zeros(n), np.full(n, np.inf)
    for _ in range(100):
        q = distances / h[targets]
        w = kernel.shape(q)
        slope = w + q * kernel.shape_derivative(q)
        idx = np.flatnonzero(active)
        h_a = h[idx]
        rho[idx] = m * sigma / h_a * (w0 + np.bincount(targets, w, n)[idx])
        drho_dh[idx] = -m * sigma / h_a**2 * (w0 + np.bincount(targets, slope, n)[idx])
        new, low[idx], high[idx], done = safeguarded_reference(
            h_a, rho[idx], drho_dh[idx], eta, m, low[idx], high[idx], tolerance
        )
        h[idx[~done]] = new[~done]
        active[idx[done]] = False
        if not active.any():
            return rho, h
        keep = active[targets]
        targets, distances = targets[keep], distances[keep]
    raise AssertionError("the reference did not converge")


def forces_reference(pairs, m, v, u, rho, h, omega, p, c, kernel, alpha, beta, alpha_u):
    n = pairs.n
    sigma = kernel.normalisation(1)
    i, j, pi, pj, r = pairs.i, pairs.j, pairs.pi, pairs.pj, pairs.r
    real_i, real_j = (i < n).astype(float), (j < n).astype(float)
    ti, tj = np.where(i < n, i, 0), np.where(j < n, j, 0)
    unit = np.sign(pairs.dx)
    hi, hj = h[pi], h[pj]
    fi = sigma / hi**2 * kernel.shape_derivative(r / hi)
    fj = sigma / hj**2 * kernel.shape_derivative(r / hj)
    vr = (v[pi] * pairs.sign_i - v[pj] * pairs.sign_j) * unit
    approaching = np.minimum(vr, 0.0)
    rhoi, rhoj = rho[pi], rho[pj]
    qi = -0.5 * rhoi * (alpha * c[pi] + beta * np.abs(vr)) * approaching
    qj = -0.5 * rhoj * (alpha * c[pj] + beta * np.abs(vr)) * approaching
    gi = fi / (omega[pi] * rhoi**2)
    gj = fj / (omega[pj] * rhoj**2)
    force = m * ((p[pi] + qi) * gi + (p[pj] + qj) * gj) * unit
    dvdt = np.bincount(ti, -force * real_i, n) + np.bincount(tj, force * real_j, n)
    work_i = m * (p[pi] + qi) * gi * vr
    work_j = m * (p[pj] + qj) * gj * vr
    dudt = np.bincount(ti, work_i * real_i, n) + np.bincount(tj, work_j * real_j, n)
    vsig_u = np.sqrt(np.abs(p[pi] - p[pj]) / (0.5 * (rhoi + rhoj)))
    bracket = 0.5 * (fi / (omega[pi] * rhoi) + fj / (omega[pj] * rhoj))
    heat = m * alpha_u * vsig_u * (u[pi] - u[pj]) * bracket
    dudt += np.bincount(ti, heat * real_i, n) - np.bincount(tj, heat * real_j, n)
    vsig_pair = np.maximum(c[pi], c[pj]) + 2.0 * np.abs(approaching)
    return dvdt, dudt, approaching, vsig_pair


# --- the tests --------------------------------------------------------------------------------


def random_newton_input(rng, n):
    h = rng.uniform(0.01, 1.0, n)
    eta, m = 1.2, rng.uniform(0.1, 2.0, n)
    rho = eta * m / h * rng.uniform(0.5, 1.5, n)
    rho[rng.random(n) < 0.1] = 0.0
    drho_dh = -rng.uniform(0.0, 100.0, n)
    drho_dh[rng.random(n) < 0.1] = 0.0
    flat = rng.random(n) < 0.05
    drho_dh[flat] = -((eta * m / h) / h)[flat]  # f' = 0 exactly: the 20 % step
    root = rng.random(n) < 0.1
    rho[root] = (eta * m / h)[root]  # f = 0: converged
    low = np.where(rng.random(n) < 0.5, 0.0, 0.9 * h)
    high = np.where(rng.random(n) < 0.5, np.inf, 1.1 * h)
    return h, rho, drho_dh, eta, m, low, high


@pytest.mark.parametrize("seed", range(20))
def test_the_safeguarded_step_is_the_numpy_formula_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    h, rho, drho_dh, eta, m, low, high = random_newton_input(rng, 500)
    expected = safeguarded_reference(h, rho, drho_dh, eta, m, low, high, 1e-6)
    got = loops.safeguarded_steps(h, rho, drho_dh, eta, m, low, high, 1e-6)
    for name, a, b in zip(("h", "low", "high", "done"), expected, got, strict=True):
        assert np.array_equal(a, b), name
    assert got[3].any() and not got[3].all()  # both branches of the stopping rule seen


def test_newton_update_broadcasts_and_is_the_numpy_formula():
    rng = np.random.default_rng(5)
    h = rng.uniform(0.01, 1.0, (3, 40))
    rho = rng.uniform(0.1, 10.0, (3, 40))
    drho_dh = -rng.uniform(0.0, 100.0, 40)
    drho_dh[::7] = 0.0
    got = sph.newton_update(h, rho, drho_dh, eta=1.2, m=0.7)
    assert got.shape == (3, 40)
    assert np.array_equal(got, newton_reference(h, rho, drho_dh, 1.2, 0.7))
    assert type(sph.newton_update(0.1, 10.0, -50.0, eta=1.2)) is np.float64
    assert np.array_equal(
        sph.newton_update(0.1, 10.0, -50.0, eta=1.2),
        newton_reference(np.float64(0.1), 10.0, -50.0, 1.2, 1.0),
    )


@pytest.mark.parametrize("seed", range(40))
def test_the_pair_list_is_the_sweep_over_offsets_in_the_same_order(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 400))
    xs = np.sort(rng.random(n) * 10 ** rng.uniform(-3, 3) + rng.choice([0.0, 1e3, -5.0]))
    if seed % 5 == 0:
        xs = np.sort(np.round(xs, 2))  # repeated positions
    reach = rng.random(n) * rng.choice([0.001, 0.1, 1.0, 100.0]) * (xs[-1] - xs[0] + 1e-9)
    if seed % 7 == 0:
        reach[:] = reach[0]
    for a, b in zip(pair_list_reference(xs, reach), loops.pair_list(xs, reach), strict=True):
        assert np.array_equal(a, b)


@pytest.mark.parametrize(
    ("kernel", "boundary"), [(M4, Walls()), (M6, Walls()), (M4, Periodic(-0.5, 0.5))]
)
def test_the_density_iteration_is_the_numpy_iteration(kernel, boundary):
    rng = np.random.default_rng(1)
    n = 300
    x = np.sort(-0.5 + (np.arange(n) + 0.5 + rng.uniform(-0.3, 0.3, n)) / n)
    x[: n // 2] = -0.5 + (x[: n // 2] + 0.5) * 0.5  # a denser half: h varies by two
    h_guess = 1.2 * np.gradient(x) * rng.uniform(0.9, 1.1, n)
    rho, h, _, pairs = solve_density(x, 1.0 / n, h_guess, kernel, 1.2, boundary)
    assert np.array_equal(pairs.h_build, h_guess)  # one list, built for the guess
    expected_rho, expected_h = density_reference(pairs, 1.0 / n, h_guess, kernel, 1.2, 1e-6)
    assert np.array_equal(rho, expected_rho)
    assert np.array_equal(h, expected_h)
    assert not np.array_equal(h, h_guess)


def test_the_pair_forces_and_signal_speeds_are_the_numpy_formulas():
    rng = np.random.default_rng(2)
    n = 200
    x = np.sort(rng.uniform(-0.49, 0.49, n))
    h = 1.2 * np.gradient(x) * rng.uniform(0.8, 1.2, n)
    pairs = build_pairs(x, h, M4, Walls())
    v, u = rng.normal(0, 1, n), rng.uniform(0.5, 2.5, n)
    rho, omega = rng.uniform(0.1, 1.0, n), rng.uniform(0.8, 1.2, n)
    p = 0.4 * rho * u
    c = np.sqrt(1.4 * p / rho)
    got = pair_forces(pairs, 1.0 / n, v, u, rho, h, omega, p, c, M4, 1.0, 2.0, 1.0)
    dvdt, dudt, approaching, vsig_pair = forces_reference(
        pairs, 1.0 / n, v, u, rho, h, omega, p, c, M4, 1.0, 2.0, 1.0
    )
    assert np.array_equal(got.dvdt, dvdt)
    assert np.array_equal(got.dudt, dudt)
    assert np.array_equal(np.abs(got.approaching), np.abs(approaching))
    assert np.array_equal(got.vsig, vsig_pair)
    # the Courant step's speeds: np.maximum.at over the pairs inside each end's support
    scale = 0.5
    inside_i = (pairs.i < n) & within_support(pairs.r, support_reach(h[pairs.pi], M4, scale))
    inside_j = (pairs.j < n) & within_support(pairs.r, support_reach(h[pairs.pj], M4, scale))
    expected = c.copy()
    np.maximum.at(expected, pairs.i[inside_i], vsig_pair[inside_i])
    np.maximum.at(expected, pairs.j[inside_j], vsig_pair[inside_j])
    speeds = loops.signal_speeds(c, pairs.i, pairs.j, inside_i, inside_j, vsig_pair)
    assert np.array_equal(speeds, expected)
    assert (speeds > c).any()


def test_a_shock_tube_run_is_unchanged_by_the_loops():
    """The default Sod run's numbers, bit for bit, as the library gave them with numpy alone."""
    run = run_shock_tube(*SOD)
    assert run.steps == 556
    assert run.energy_error == 4.8001071746093445e-06
    assert float(run.rho.sum()) == 338.7220381114814
    assert float(run.x[100]) == -0.374375


def test_without_a_writable_cache_the_loops_are_compiled_per_process(monkeypatch):
    """numba refuses cache=True when it finds no writable folder (a user without a home)."""
    calls = []
    real = loops.njit

    def njit(**options):
        calls.append(options["cache"])
        if options["cache"]:
            raise RuntimeError("cannot cache function 'f': no locator available for file 'x'")
        return real(**options)

    monkeypatch.setattr(loops, "njit", njit)
    twice = loops._compiled(lambda a: 2.0 * a)
    assert calls == [True, False]
    assert twice(1.5) == 3.0
