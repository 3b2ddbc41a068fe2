"""The Jeans instability and the cold collapse through the hydro driver, against theory."""

import functools
import math

import numpy as np
import pytest

from sph_lib.hydro import (
    jeans_theory,
    run_cold_collapse,
    run_jeans,
    zeldovich_density,
    zeldovich_positions,
)

UNSTABLE = (0.25, 0.5, 0.75, 0.9)
STABLE = (1.5, 2.0, 4.0)


@functools.cache
def jeans(k_over_kJ, n=128, viscosity=False):
    # stable modes: 1.25 periods hold three zero crossings, enough for the frequency
    return run_jeans(k_over_kJ, n, viscosity=viscosity, periods=1.25)


@functools.cache
def collapse():
    return run_cold_collapse(256, 0.01)


@pytest.mark.parametrize("k_over_kJ", UNSTABLE)
def test_growth_rate_within_1_percent_at_128_per_wavelength(k_over_kJ):
    run = jeans(k_over_kJ)
    assert run.unstable and run.frequency is None
    assert math.isclose(run.theory, math.sqrt(4 * math.pi) * math.sqrt(1 - k_over_kJ**2))
    assert abs(run.relative_error) < 0.01
    assert run.growth_rate < run.theory  # SPH's effective sound speed is a little too high


@pytest.mark.parametrize("k_over_kJ", STABLE)
def test_frequency_within_half_a_percent_at_128_per_wavelength(k_over_kJ):
    run = jeans(k_over_kJ)
    assert not run.unstable and run.growth_rate is None
    assert abs(run.relative_error) < 0.005
    assert run.frequency > run.theory


def test_growth_rate_error_falls_as_h_squared():
    errors = [abs(jeans(0.9, n).relative_error) for n in (32, 64, 128)]
    assert errors[0] / errors[1] > 3.5 and errors[1] / errors[2] > 3.5, errors


@pytest.mark.parametrize("k_over_kJ", (0.9, 2.0))
def test_momentum_and_energy_are_conserved_without_viscosity(k_over_kJ):
    run = jeans(k_over_kJ)
    assert run.momentum_error < 1e-13
    assert run.energy_error < 2e-3


def test_mode_grows_exponentially_from_the_initial_amplitude():
    run = jeans(0.5)
    assert math.isclose(run.mode_amplitude[0], 1e-4, rel_tol=1e-3)
    fit = run.mode_amplitude[0] * np.exp(run.growth_rate * run.times)
    late = run.times >= run.fit_window[0]
    assert np.max(np.abs(run.mode_amplitude[late] / fit[late] - 1)) < 2e-3


def test_viscosity_slows_the_growth():
    assert abs(jeans(0.9, 64, True).relative_error) > 1.5 * abs(jeans(0.9, 64).relative_error)


def test_zeldovich_solution_starts_at_the_perturbation_and_crosses_at_ln_1_over_A():
    q = (np.arange(1000) + 0.5) / 1000
    x0 = zeldovich_positions(q, 0.0, 0.01)
    assert np.allclose(np.gradient(x0, q), 1 - 0.01 * np.cos(2 * np.pi * q), atol=1e-5)
    t_c = math.log(100) / math.sqrt(4 * math.pi)
    slope = np.gradient(zeldovich_positions(q, t_c, 0.01), q)
    assert abs(slope.min()) < 1e-4  # dx/dq = 0 at q = 0: the first crossing
    rho = zeldovich_density(q, 0.5 * t_c, 0.01)
    assert np.allclose(rho, 1 / np.gradient(zeldovich_positions(q, 0.5 * t_c, 0.01), q), rtol=1e-4)


def test_cold_collapse_follows_zeldovich_to_shell_crossing():
    run = collapse()
    assert run.error_in_spacings(0.99) < 1e-3
    assert abs(run.crossing_time / run.crossing_time_theory - 1) < 1e-3
    assert run.momentum_error < 1e-13
    assert run.energy_error < 2e-3


def test_jeans_theory_is_the_dispersion_relation():
    assert math.isclose(jeans_theory(0.6), math.sqrt(4 * math.pi * 0.64))
    assert math.isclose(jeans_theory(2.0, G=2.0, rho0=0.5), math.sqrt(4 * math.pi * 3.0))


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        ((1.0,), {}, r"k_over_kJ must differ from 1"),
        ((-0.5,), {}, r"k_over_kJ must be a finite number > 0"),
        ((0.5, 4), {}, r"n_per_wavelength must be an integer >= 8"),
        ((0.5,), dict(amplitude=0.5), r"amplitude must be"),
        ((0.5,), dict(viscosity="yes"), r"viscosity must be True or False"),
        ((0.5,), dict(G=0), r"G must be a finite number > 0"),
    ],
)
def test_run_jeans_refuses_bad_input_by_name(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        run_jeans(*args, **kwargs)


def test_options_are_keyword_only():
    with pytest.raises(TypeError):
        run_cold_collapse(256, 0.01, 2.0)
    with pytest.raises(TypeError):
        zeldovich_positions([0.5], 0.0, 0.01, (0.0, 1.0))


def test_collapse_with_a_little_pressure_ends_in_a_dense_sheet():
    run = run_cold_collapse(32, 0.01, t_end=2.0, dt=0.02, sound_speed=0.2, snapshots=(2.0,))
    sheet = run.evolution.snapshots[-1]
    # pressure keeps the particles from passing: no shell crossing, a sheet tens of times
    # denser than the mean near the isothermal sheet's central density Sigma / (2 H) = 39
    assert run.crossing_time is None
    assert 10 < sheet.rho.max() < 80
    assert run.settings["sound_speed"] == 0.2


def test_collapse_refuses_a_negative_sound_speed():
    with pytest.raises(ValueError, match="sound_speed"):
        run_cold_collapse(32, sound_speed=-0.1)
