"""The SPH shock tube: accuracy against the exact solution, conservation, dissipation switches."""

import functools
import math

import numpy as np
import pytest

from sph_lib import KERNELS
from sph_lib.hydro import (
    MAX_COURANT,
    l1_errors,
    run_shock_tube,
    shock_tube_particles,
    sph_derivatives,
)
from sph_lib.riemann import exact_riemann

SOD = ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1))

# Sod to t = 0.2 with the defaults (M4, eta 1.2, alpha 1, beta 2, alpha_u 1, C 0.3), recorded
# from the single-module shock tube before it became a set-up of the hydro driver
SOD_REFERENCE = {
    100: dict(
        rho=0.013705212081079068,
        v=0.02410466797361654,
        p=0.01486651304024224,
        u=0.03666927680314655,
        steps=146,
        energy=1.3699730541431516,
        momentum=0.18091177159658298,
    ),
    200: dict(
        rho=0.007246896279594102,
        v=0.013512833580674607,
        p=0.0076193444805697525,
        u=0.0215109048811844,
        steps=284,
        energy=1.3749869597995579,
        momentum=0.17999834244295562,
    ),
    400: dict(
        rho=0.004139075740780609,
        v=0.0076117613868653625,
        p=0.004140690123313643,
        u=0.012566527115854613,
        steps=556,
        energy=1.374993553119112,
        momentum=0.1799999998070521,
    ),
    800: dict(
        rho=0.00253241596305816,
        v=0.0032348749660460942,
        p=0.00238892993664705,
        u=0.006646417846816995,
        steps=1094,
        energy=1.3749968501662881,
        momentum=0.18000000000000063,
    ),
}


@functools.cache
def sod(n_left=400, **kwargs):
    return run_shock_tube(*SOD, n_left=n_left, **kwargs)


def _contact_blip(run):
    """Largest |P - P*| / P* within 0.03 of the contact."""
    exact = exact_riemann(run.x, run.final.t, run.left, run.right, gamma=run.gamma)
    near = np.abs(run.x - exact.v_star * run.final.t) < 0.03
    return float(np.max(np.abs(run.p[near] - exact.p_star)) / exact.p_star)


def _post_shock_ripple(run):
    """rms of v - v_exact between the contact and the shock (0.03 clear of both)."""
    exact = exact_riemann(run.x, run.final.t, run.left, run.right, gamma=run.gamma)
    t = run.final.t
    between = (run.x > exact.v_star * t + 0.03) & (run.x < exact.speeds["right_head"] * t - 0.02)
    return float(np.sqrt(np.mean((run.v[between] - exact.v[between]) ** 2)))


def test_setup_equal_masses_spacing_ratio_is_density_ratio():
    x, v, u, m = shock_tube_particles(*SOD, n_left=400)
    assert x.size == 450 and m == 0.00125
    left, right = np.diff(x[:400]), np.diff(x[400:])
    assert np.allclose(left, 0.00125) and np.allclose(right, 0.01)
    assert np.allclose(u[:400], 2.5) and np.allclose(u[400:], 2.0)  # P / ((gamma - 1) rho)
    assert np.all(v == 0)


def test_sod_at_t_02_meets_the_issue_targets():
    run = sod(400)
    assert run.x.size == 450 and run.final.t == 0.2
    errors = l1_errors(run)
    assert errors["rho"] <= 0.005 and errors["v"] <= 0.008 and errors["p"] <= 0.005
    for name in ("x", "rho", "v", "p", "u", "h"):
        assert np.all(np.isfinite(getattr(run, name)))


@pytest.mark.parametrize("n_left", sorted(SOD_REFERENCE))
def test_sod_through_the_driver_gives_the_recorded_numbers(n_left):
    run, reference = sod(n_left), SOD_REFERENCE[n_left]
    errors = l1_errors(run)
    for name in ("rho", "v", "p", "u"):
        assert abs(errors[name] - reference[name]) < 1e-10, name
    assert run.steps == reference["steps"]
    assert abs(run.energy[-1] - reference["energy"]) < 1e-10
    assert abs(run.momentum[-1] - reference["momentum"]) < 1e-10


def test_l1_errors_fall_with_resolution():
    errors = [l1_errors(sod(n)) for n in (200, 400, 800)]
    for name in ("rho", "v", "p", "u"):
        values = [e[name] for e in errors]
        assert values[0] > values[1] > values[2], (name, values)
    # measured order of the density error between 200 and 800: about 0.8 (shocks limit it to 1)
    order = math.log(errors[0]["rho"] / errors[2]["rho"]) / math.log(4)
    assert 0.5 < order < 1.2


def test_energy_is_conserved_and_momentum_grows_by_the_wall_pressures():
    run = sod(400)
    assert run.energy_error < 1e-3
    # mirror walls push with P_L = 1 and P_R = 0.1 while no wave has reached them
    assert np.allclose(run.momentum, (1.0 - 0.1) * run.times, atol=1e-6)
    assert np.all(np.diff(run.times) > 0) and run.times[0] == 0


def test_no_viscosity_rings_behind_the_shock():
    with_av, without = sod(400), sod(400, alpha=0.0, beta=0.0)
    assert _post_shock_ripple(with_av) < 0.01
    assert _post_shock_ripple(without) > 10 * _post_shock_ripple(with_av)
    assert l1_errors(without)["v"] > 5 * l1_errors(with_av)["v"]


def test_no_conductivity_leaves_a_pressure_blip_at_the_contact():
    with_ac, without = sod(400), sod(400, alpha_u=0.0)
    assert _contact_blip(with_ac) < 0.05
    assert _contact_blip(without) > 0.1
    assert _contact_blip(without) > 3 * _contact_blip(with_ac)


def test_snapshots_land_on_the_requested_times():
    run = run_shock_tube(*SOD, n_left=100, t_end=0.1, snapshots=[0.0, 0.05, 0.1])
    assert [s.t for s in run.snapshots] == [0.0, 0.05, 0.1]
    assert np.array_equal(run.snapshots[-1].x, run.x)
    assert np.all(run.snapshots[0].v == 0)
    assert 0.05 in run.times.tolist()


def test_grad_h_terms_and_density_on_a_uniform_lattice():
    x, v, u, m = shock_tube_particles((1.0, 0.0, 1.0), (1.0, 0.0, 1.0), n_left=50)
    state = sph_derivatives(x, v, u, m, np.full(x.size, 1.2 / 100))
    # a uniform lattice with mirror walls: rho is the lattice sum at eta = 1.2 everywhere,
    # h = eta m / rho, Omega = 1 + (h / rho) d rho / dh, and no force or heating
    assert np.allclose(state.rho, state.rho[0]) and abs(state.rho[0] - 1.0018) < 1e-3
    assert np.allclose(state.h, 1.2 * m / state.rho)
    assert np.all(np.abs(state.omega - 1) < 0.05)
    assert np.max(np.abs(state.dvdt)) < 1e-10 and np.max(np.abs(state.dudt)) < 1e-10


def test_momentum_and_energy_derivatives_conserve_with_equal_wall_pressures():
    # random velocities in the middle, the same pressure at both walls: sum m dv/dt = 0
    # (pairwise forces) and d/dt sum m (v^2/2 + u) = 0, with viscosity and conductivity on
    rng = np.random.default_rng(1)
    x, v, u, m = shock_tube_particles((1.0, 0.0, 1.0), (0.5, 0.0, 1.0), n_left=100)
    middle = np.abs(x) < 0.3
    v = np.where(middle, rng.normal(0, 0.3, x.size), 0.0)
    u = u * (1 + 0.2 * middle * rng.random(x.size))
    state = sph_derivatives(x, v, u, m, np.full(x.size, 0.006))
    assert abs(np.sum(m * state.dvdt)) < 1e-10
    power = np.sum(m * (v * state.dvdt + state.dudt))
    assert abs(power) < 1e-10 * np.sum(m * np.abs(state.dudt))


def test_courant_factor_above_the_limit_is_refused_and_at_the_limit_conserves():
    run = run_shock_tube(*SOD, n_left=100, courant=MAX_COURANT)
    assert run.energy_error < 1e-3
    with pytest.raises(ValueError, match=r"courant must be in \(0, 0.6\] for a stable leapfrog"):
        run_shock_tube(*SOD, n_left=100, courant=0.8)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(left=(0.0, 0.0, 1.0)), r"left density must be a finite number > 0"),
        (dict(right=(0.125, 0.0, 0.0)), r"right pressure must be a finite number > 0"),
        (dict(gamma=1.0), r"gamma must be > 1"),
        (dict(t_end=0.0), r"t_end must be a finite number > 0, got 0.0"),
        (dict(t_end=-1), r"t_end must be a finite number > 0"),
        (dict(n_left=5), r"n_left must be an integer >= 10, got 5"),
        (dict(n_left=40), r"n_left must be >= 80 for these densities: n_left=40 leaves 5"),
        (dict(n_left=2.5), r"n_left must be an integer"),
        (dict(courant=0.0), r"courant must be a finite number > 0"),
        (dict(courant=1.0), r"courant must be in \(0, 0.6\]"),
        (dict(alpha=-1.0), r"alpha must be a finite number >= 0, got -1.0"),
        (dict(alpha_u=math.nan), r"alpha_u must be a finite number >= 0"),
        (dict(eta=0.5), r"eta must exceed sigma_1 w\(0\)"),
        (dict(kernel="M7"), r"kernel"),
        (dict(snapshots=[0.3]), r"snapshots must lie in \[0, t_end=0.2\], got 0.3"),
    ],
)
def test_bad_input_names_the_argument(kwargs, match):
    args = dict(left=SOD[0], right=SOD[1], n_left=100)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        run_shock_tube(**args)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(alpha=2.5), r"alpha must be at most 2, got 2.5"),
        (dict(beta=4.5), r"beta must be at most 4, got 4.5"),
        (dict(alpha_u="1"), r"alpha_u must be a finite number in \[0, 2\], got '1' \(a string\)"),
        (dict(gamma=11.0), r"gamma must be between 1 \+ 1e-06 and 10"),
        (dict(left=(1e31, 0.0, 1.0)), r"left density must be between 1e-30 and 1e\+30"),
        (dict(t_end=1e101), r"t_end must be at most 1e\+100"),
        (dict(snapshots=[[0.1]]), r"snapshots must be a sequence of times"),
        (dict(snapshots=[0.1, math.nan]), r"snapshots must be finite"),
        (dict(max_steps=2**70), None),  # accepted: an int of any size (the run needs few)
        # the start alone needs more steps than allowed: refused before the run, by name
        (dict(t_end=0.2, max_steps=10), r"max_steps = 10 is too few for t_end = 0.2: the first"),
        (dict(courant=1e-9), r"set by left, right, gamma, n_left, eta and courant"),
        (dict(left=(1.0, -1e6, 1.0)), r"run needs at least 2.2e\+06 steps"),
        (dict(n_left=10**12), r"n_left = 1000000000000 needs about .* of memory"),
        (
            dict(right=(1e-20, 0.0, 0.1)),
            r"n_left=100 leaves 0 particle.*left rho = 1.0, right rho = 1e-20",
        ),
        (dict(eta=5.0), r"need >= 40: two kernel diameters per side for kernel M4 at eta = 5.0"),
    ],
)
def test_out_of_range_input_is_refused_up_front_by_name(kwargs, match):
    args = dict(left=SOD[0], right=SOD[1], n_left=100, t_end=0.001)
    args.update(kwargs)
    if match is None:
        assert run_shock_tube(**args).final.t == args["t_end"]
        return
    with pytest.raises(ValueError, match=match):
        run_shock_tube(**args)


def test_l1_errors_checks_run_and_window():
    run = sod(100, t_end=0.01)
    with pytest.raises(ValueError, match=r"run must be a ShockTubeRun"):
        l1_errors(None)
    with pytest.raises(ValueError, match=r"particles must be a snapshot of the run"):
        l1_errors(run, particles=run)
    with pytest.raises(ValueError, match=r"window \(0.6, 0.7\) reaches where waves reflected"):
        l1_errors(run, window=(0.6, 0.7))
    with pytest.raises(ValueError, match=r"window \(0.1, 0.15\) holds 2 particle\(s\): need >= 10"):
        l1_errors(run, window=(0.1, 0.15))
    with pytest.raises(ValueError, match=r"window must be two numbers"):
        l1_errors(run, window=0.4)


def test_l1_errors_refuses_a_window_that_reflected_waves_have_reached():
    # Sod's shock reaches the right wall at t = 0.285 and comes back: by t = 0.35 the window
    # (-0.4, 0.4) is no longer clean, the left part still is
    run = sod(100, t_end=0.35)
    with pytest.raises(ValueError, match=r"window \(-0.4, 0.4\) reaches where waves reflected"):
        l1_errors(run)
    assert l1_errors(run, window=(-0.4, 0.0)).count >= 10
    # a moving left state starts a wave at the wall at once
    moving = run_shock_tube((1.0, 0.5, 1.0), (0.125, 0.0, 0.1), n_left=100, t_end=0.1)
    with pytest.raises(ValueError, match=r"window"):
        l1_errors(moving, window=(-0.45, 0.2))
    errors = l1_errors(sod(100))
    assert errors.window == (-0.4, 0.4) and errors["rho"] == errors.rho


@pytest.mark.parametrize("kernel", sorted(KERNELS))
def test_every_kernel_runs_sod_to_t_02(kernel):
    minimum = 8 * 2 * math.ceil(2 * KERNELS[kernel].support * 1.2)  # two diameters on the right
    run = run_shock_tube(*SOD, n_left=minimum, kernel=kernel)
    assert run.final.t == 0.2 and run.energy_error < 1e-3
    assert l1_errors(run).rho < 0.03


def test_gaussian_kernel_converges_at_eta_1():
    # the bare Newton step used to oscillate here (the truncated Gaussian's density jumps
    # when a neighbour crosses 3h); the safeguarded one bisects inside a bracket
    run = run_shock_tube(*SOD, n_left=100, kernel="Gaussian", eta=1.0)
    assert run.final.t == 0.2 and run.energy_error < 1e-3


def test_a_failure_of_the_scheme_names_kernel_eta_step_and_t(monkeypatch):
    from sph_lib.hydro import density

    monkeypatch.setattr(density, "MAX_ITERATIONS", 1)
    with pytest.raises(
        RuntimeError,
        match=r"run_shock_tube \(M4 kernel, eta = 1.2\): the "
        r"density iteration did not converge .* at step 0, t = 0",
    ):
        run_shock_tube(*SOD, n_left=100)


def test_options_after_the_states_are_keyword_only():
    with pytest.raises(TypeError):
        run_shock_tube(*SOD, 100)
    with pytest.raises(TypeError):
        shock_tube_particles(*SOD, 100)
