"""Self-gravity of sheets: the sorted cumulative-mass field against the direct sum and theory."""

import math

import numpy as np
import pytest

from sph_lib.gravity import (
    direct_gravitational_energy,
    direct_self_gravity,
    gravitational_energy,
    self_gravity,
)

BOXES = [None, (0.0, 1.0), (-2.0, 3.0)]


def _particles(seed, n=400, box=(0.0, 1.0), ties=True):
    rng = np.random.default_rng(seed)
    a, b = box
    x = rng.uniform(a, b, n)
    if ties:  # sheets at one place pull each other not at all
        x[10:20] = x[5]
    return x, rng.uniform(0.5, 1.5, n)


@pytest.mark.parametrize("box", BOXES)
def test_field_matches_the_direct_sum(box):
    x, m = _particles(1, box=box or (-1.0, 2.0))
    g, reference = self_gravity(x, m=m, G=0.7, box=box), direct_self_gravity(x, m=m, G=0.7, box=box)
    assert np.max(np.abs(g - reference)) < 1e-12 * np.max(np.abs(reference))


@pytest.mark.parametrize("box", BOXES)
def test_total_force_vanishes(box):
    x, m = _particles(2, box=box or (0.0, 1.0))
    g = self_gravity(x, m=m, box=box)
    assert abs(np.dot(m, g)) < 1e-15 * np.dot(m, np.abs(g))


def test_isolated_sheets_pull_with_2_pi_G_m_whatever_the_distance():
    for d in (1e-3, 1.0, 1e3):
        g = self_gravity([0.0, d], m=[2.0, 3.0], G=1.0)
        assert np.allclose(g, [2 * math.pi * 3.0, -2 * math.pi * 2.0], rtol=1e-15)


def test_periodic_field_of_a_sinusoidal_density_is_the_analytic_one():
    # equal masses placed so that rho(x) = rho0 (1 + A cos kx) exactly; Poisson with the mean
    # taken out, phi'' = 4 pi G (rho - rho0), gives g = -(4 pi G rho0 A / k) sin kx
    n, amplitude, k, rho0 = 512, 0.3, 2 * math.pi, 2.0
    target = (np.arange(n) + 0.5) / n  # M(<x) / M = x + (A / k) sin kx
    x = target.copy()
    for _ in range(50):
        x -= (x + amplitude / k * np.sin(k * x) - target) / (1 + amplitude * np.cos(k * x))
    g = self_gravity(x, m=rho0 / n, G=1.5, box=(0.0, 1.0))
    analytic = -4 * math.pi * 1.5 * rho0 * amplitude / k * np.sin(k * x)
    assert np.max(np.abs(g - analytic)) < 1e-12 * np.max(np.abs(analytic))


def test_uniform_lattice_feels_no_force_in_a_periodic_box():
    x = (np.arange(64) + 0.5) / 64
    assert np.max(np.abs(self_gravity(x, m=1 / 64, box=(0.0, 1.0)))) < 1e-13


def test_input_order_is_kept():
    x, m = _particles(3, n=50, ties=False)
    order = np.argsort(x)
    g_sorted = self_gravity(x[order], m=m[order], box=(0.0, 1.0))
    assert np.allclose(self_gravity(x, m=m, box=(0.0, 1.0))[order], g_sorted, rtol=0, atol=1e-13)


@pytest.mark.parametrize("box", BOXES)
def test_energy_matches_the_direct_sum_and_is_the_potential_of_the_field(box):
    x, m = _particles(4, n=300, box=box or (0.0, 1.0))
    energy = gravitational_energy(x, m=m, box=box)
    assert abs(energy - direct_gravitational_energy(x, m=m, box=box)) < 1e-12 * abs(energy)
    g = self_gravity(x, m=m, box=box)
    for i in (7, 150):  # -dW/dx_i = m_i g_i, by central differences (round-off aside)
        step = 1e-5  # W is quadratic in x_i between neighbours: the difference is exact
        up, down = x.copy(), x.copy()
        up[i] += step
        down[i] -= step
        slope = gravitational_energy(up, m=m, box=box) - gravitational_energy(down, m=m, box=box)
        assert abs(-slope / (2 * step) - m[i] * g[i]) < 1e-6 * abs(m[i] * g[i])


def test_two_isolated_sheets_have_energy_2_pi_G_m1_m2_d():
    assert math.isclose(gravitational_energy([0.0, 2.0], m=[1.0, 3.0]), 2 * math.pi * 6.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(m=-1.0), r"m must be >= 0"),
        (dict(m=[1.0, 2.0]), r"m"),
        (dict(G=0.0), r"G must be a finite number > 0"),
        (dict(box=(1.0, 0.0)), r"box must be two finite numbers \(a, b\) with a < b"),
        (dict(box=(0.0, 0.5)), r"x must lie in the periodic box \[0.0, 0.5\]: 1 position"),
        (dict(box="periodic"), r"box must be two numbers"),
    ],
)
@pytest.mark.parametrize("function", [self_gravity, gravitational_energy])
def test_bad_input_names_the_argument(function, kwargs, match):
    with pytest.raises(ValueError, match=match):
        function([0.1, 0.3, 0.7], **kwargs)


def test_options_are_keyword_only():
    with pytest.raises(TypeError):
        self_gravity([0.1, 0.2], 1.0)
    with pytest.raises(ValueError, match=r"x must be finite"):
        self_gravity([0.1, math.nan])
