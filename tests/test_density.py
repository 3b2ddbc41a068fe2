"""Equation (1): the density, against the reference numbers, the brute force and symmetries."""

import importlib
import itertools

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import sph_lib as sph

# sph_lib.density is the function; the module is reached through importlib
density_module = importlib.import_module("sph_lib.density")


def lattice_density(n, eta, **kwargs):
    x = sph.uniform_positions(n)
    return sph.density(x, sph.smoothing_length(x, eta), **kwargs)


@pytest.mark.parametrize("eta", [1, 2, 3, 4])
@pytest.mark.parametrize("n", [50, 100, 1000, 10_000])
def test_interior_is_n_at_integer_eta(n, eta):
    rho = lattice_density(n, eta)
    interior = rho[2 * eta : n - 2 * eta]
    np.testing.assert_allclose(interior, n, rtol=1e-12, atol=0)


@pytest.mark.parametrize("eta", np.linspace(1.0, 3.0, 41))
def test_interior_within_half_a_percent_for_eta_1_to_3(eta):
    n = 200
    rho = lattice_density(n, eta)
    interior = rho[int(np.ceil(2 * eta)) : n - int(np.ceil(2 * eta))]
    assert np.max(np.abs(interior / n - 1)) < 5e-3


@pytest.mark.parametrize("eta", [0.9, 1.0, 1.2, 2.0, 3.0])
def test_edge_is_lower(eta):
    rho = lattice_density(100, eta)
    assert rho[0] < rho[50] and rho[-1] < rho[50]
    assert rho[0] == pytest.approx(rho[-1], rel=1e-12)  # mirror symmetry of the lattice


# FACTS.md, "Reference numbers for M4, positions (i + 1/2)/n, n = 100, mass 1"
REFERENCE = [
    (0.5, 133.333, 133.333),
    (1.0, 100.0, 83.333),
    (1.2, 100.180, 77.868),
    (2.0, 100.0, 66.667),
    (3.0, 100.0, 61.111),
]


@pytest.mark.parametrize("eta, interior, edge", REFERENCE)
def test_reference_numbers(eta, interior, edge):
    rho = lattice_density(100, eta)
    assert rho[50] == pytest.approx(interior, abs=5e-4)
    assert rho[0] == pytest.approx(edge, abs=5e-4)


def test_edge_over_interior_falls_towards_one_half():
    ratios = [lattice_density(400, eta)[0] / 400 for eta in (1, 2, 4, 8, 16)]
    assert all(a > b for a, b in itertools.pairwise(ratios))
    assert 0.5 < ratios[-1] < 0.53


def test_sweep_eta_matches_density():
    x = sph.uniform_positions(100)
    sweep = sph.sweep_eta(x[::-1], [0.7, 1.2])
    np.testing.assert_array_equal(sweep.x, x)
    assert sweep.smoothing_lengths == (sph.smoothing_length(x, 0.7), sph.smoothing_length(x, 1.2))
    np.testing.assert_array_equal(sweep.rho[:, 1], sph.density(x, sweep.smoothing_lengths[1]))
    row = sweep.edge_and_interior()[1]
    assert (row.eta, row.rho_edge) == (1.2, sweep.rho[0, 1])
    assert row.rho_interior == pytest.approx(100.180, abs=5e-4)


@pytest.mark.parametrize("seed", range(6))
def test_fast_equals_bruteforce_on_random_inputs(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 2000))
    x = rng.random(n) * rng.uniform(0.1, 10) - rng.uniform(0, 5)
    m = rng.random(n) if seed % 2 else rng.uniform(0.1, 3)
    h = sph.smoothing_length(x, rng.uniform(0.3, 5))
    np.testing.assert_allclose(
        sph.density(x, h, m=m), sph.density_bruteforce(x, h, m=m), rtol=1e-12, atol=1e-12 / h
    )
    at = rng.uniform(x.min() - 3 * h, x.max() + 3 * h, 300)
    np.testing.assert_allclose(
        sph.density(x, h, m=m, at=at),
        sph.density_bruteforce(x, h, m=m, at=at),
        rtol=1e-12,
        atol=1e-12 / h,
    )


def test_block_boundaries(monkeypatch):
    """Blocks of 7 particles: pairs that straddle blocks, and the switch to index lists."""
    monkeypatch.setattr(density_module, "BLOCK", 7)
    rng = np.random.default_rng(11)
    x = np.concatenate([rng.random(300), 0.5 + 1e-3 * rng.random(40)])  # a dense clump
    m = rng.random(x.size)
    h = sph.smoothing_length(x, 2.5)
    expected = sph.density_bruteforce(x, h, m=m)
    np.testing.assert_allclose(sph.density(x, h, m=m), expected, rtol=1e-12)
    np.testing.assert_allclose(sph.density(x, h, m=m, at=x), expected, rtol=1e-12)


def test_many_particles_against_the_neighbour_sum():
    """Past several blocks (N > 2**15): compare sampled particles with sum over find_neighbours."""
    rng = np.random.default_rng(5)
    x = rng.random(100_000)
    h = sph.smoothing_length(x, 1.2)
    rho = sph.density(x, h)
    for i in rng.integers(0, x.size, 200):
        j = sph.find_neighbours(x, x[i], h)
        assert rho[i] == pytest.approx(np.sum(sph.cubic_spline(x[j] - x[i], h)), rel=1e-12)


def test_density_field_conserves_mass():
    rng = np.random.default_rng(2)
    x = rng.random(200)
    m = rng.random(200)
    h = sph.smoothing_length(x, 1.5)
    grid = np.linspace(-3 * h, 1 + 3 * h, 200_001)
    field = sph.density(x, h, m=m, at=grid)
    assert np.trapezoid(field, grid) == pytest.approx(m.sum(), rel=1e-6)


def test_single_particle_and_zero_mass():
    assert sph.density([0.3], 0.1) == pytest.approx([2 / 3 / 0.1])
    rho = sph.density([0.1, 0.2], 0.1, m=0.0)
    assert np.all(rho == 0.0)


def test_density_is_never_nan_for_far_apart_particles():
    rho = sph.density([0.0, 1e6], 1e-3)
    assert np.all(np.isfinite(rho)) and np.all(rho == 2 / 3 / 1e-3)


positions = hnp.arrays(
    np.float64,
    st.integers(1, 50),
    elements=st.floats(0, 1, allow_nan=False, allow_infinity=False),
)


# masses are normal floats: a subnormal mass (5e-324, found by hypothesis) has too few bits
# for m W(0) to be compared to 1e-12, whatever the code does
@given(positions, st.floats(1e-3, 0.5), st.floats(0, 10, allow_subnormal=False))
@example(np.array([0.0]), 0.5, 1e-300)
def test_property_fast_equals_bruteforce(x, h, m):
    fast = sph.density(x, h, m=m)
    slow = sph.density_bruteforce(x, h, m=m)
    np.testing.assert_allclose(fast, slow, rtol=1e-11, atol=1e-11 * max(m, 1) / h)
    assert np.all(fast >= m * 2 / 3 / h * (1 - 1e-12))  # every particle sees itself


@given(positions, st.floats(1e-3, 0.5), st.randoms(use_true_random=False))
def test_property_permutation_invariance(x, h, rnd):
    perm = np.array(rnd.sample(range(x.size), x.size))
    np.testing.assert_allclose(sph.density(x[perm], h), sph.density(x, h)[perm], rtol=1e-12)


@given(positions, st.floats(1e-2, 0.5), st.floats(-5, 5), st.floats(0.1, 10))
def test_property_translation_and_scaling(x, h, shift, scale):
    rho = sph.density(x, h)
    moved = sph.density(x + shift, h)
    np.testing.assert_allclose(moved, rho, rtol=1e-9 * (1 + abs(shift)) / h)
    # x -> s x, h -> s h: W scales as 1/s, so rho -> rho / s
    scaled = sph.density(scale * x, scale * h)
    np.testing.assert_allclose(scaled, rho / scale, rtol=1e-9)
    # m -> s m: rho -> s rho
    np.testing.assert_allclose(sph.density(x, h, m=scale), scale * rho, rtol=1e-12)
