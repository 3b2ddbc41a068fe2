"""Beyond the exercise: other kernels, ghost boundaries, Shepard, disorder, adaptive h."""

import itertools
import math
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sph_lib as sph

KERNELS = list(sph.KERNELS.values())


def radial_integral(kernel, dim, h=0.7):
    """Integral of W over the line, plane or volume, Gauss-Legendre on each unit piece."""
    nodes, weights = np.polynomial.legendre.leggauss(20)
    edges = np.linspace(0.0, kernel.support * h, int(4 * kernel.support) + 1)
    total = 0.0
    for a, b in itertools.pairwise(edges):
        r = 0.5 * (b - a) * nodes + 0.5 * (a + b)
        measure = {1: 2.0, 2: 2 * math.pi * r, 3: 4 * math.pi * r**2}[dim]
        total += 0.5 * (b - a) * np.sum(weights * measure * kernel(r, h, dim=dim))
    return total


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.name)
def test_every_kernel_integrates_to_one_in_its_dimensions(kernel):
    for dim in kernel.normalisation_by_dim:
        tolerance = 1e-9 if kernel is sph.GAUSSIAN else 1e-13  # Gaussian: not a polynomial
        assert radial_integral(kernel, dim) == pytest.approx(1.0, abs=tolerance)


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.name)
def test_shape_support_and_derivative(kernel):
    q = np.linspace(0.0, kernel.support + 2, 4001)
    w = kernel.shape(q)
    assert np.all(w[q >= kernel.support] == 0.0) and w[0] > 0 and np.all(w >= 0)
    assert np.all(np.diff(w[q < kernel.support]) <= 1e-15)  # decreasing
    inside = np.linspace(0.01, kernel.support - 0.01, 997)
    step = 1e-6
    numeric = (kernel.shape(inside + step) - kernel.shape(inside - step)) / (2 * step)
    np.testing.assert_allclose(kernel.shape_derivative(inside), numeric, atol=1e-6)


@pytest.mark.parametrize("kernel", [sph.M5, sph.M6], ids=lambda k: k.name)
def test_splines_are_smooth_at_their_knots(kernel):
    knots = {"M5": (0.5, 1.5, 2.5), "M6": (1.0, 2.0, 3.0)}[kernel.name]
    scale = float(kernel.shape(np.zeros(1))[0])  # w(0): 14.375 for M5, 66 for M6
    for knot in knots:
        left, right = np.array(knot - 1e-9), np.array(knot + 1e-9)
        assert abs(kernel.shape(left) - kernel.shape(right)) < 1e-8 * scale
        assert abs(kernel.shape_derivative(left) - kernel.shape_derivative(right)) < 1e-8 * scale


def test_constants_and_widths():
    assert sph.M5.normalisation(1) == pytest.approx(1 / 24)
    assert sph.M6.normalisation(3) == pytest.approx(1 / (120 * math.pi))
    assert sph.WENDLAND_C2.normalisation(1) == pytest.approx(5 / 8)
    with pytest.raises(ValueError, match=r"dim must be one of 1 for kernel WendlandC2, got 2"):
        sph.WENDLAND_C2.normalisation(2)
    assert sph.kernel_width(sph.M4) == pytest.approx(1 / math.sqrt(3), rel=1e-12)
    # FACTS.md: a 1D eta matching M4 at 1.2 in kernel standard deviation
    for kernel, eta in [(sph.M5, 1.07), (sph.M6, 0.98), (sph.WENDLAND_C2, 1.12)]:
        assert sph.matched_eta(kernel) == pytest.approx(eta, abs=0.005)


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.name)
def test_neighbour_search_and_density_use_each_kernels_support(kernel):
    rng = np.random.default_rng(3)
    x = rng.random(400)
    h = sph.smoothing_length(x, 1.5)
    found = sph.find_neighbours(x, x[7], h, kernel=kernel)
    np.testing.assert_array_equal(found, np.flatnonzero(np.abs(x - x[7]) <= kernel.support * h))
    np.testing.assert_allclose(
        sph.density(x, h, kernel=kernel), sph.density_bruteforce(x, h, kernel=kernel), rtol=1e-12
    )
    lattice = sph.uniform_positions(300)
    eta = sph.matched_eta(kernel)
    rho = sph.density(lattice, sph.smoothing_length(lattice, eta), kernel=kernel)
    assert rho[150] == pytest.approx(300, rel=1e-2)  # Wendland C2 is the worst: +0.58 %


@pytest.mark.parametrize("eta", [2, 3])
def test_b_splines_are_exact_at_integer_eta_and_wendland_is_not(eta):
    x = sph.uniform_positions(300)
    h = sph.smoothing_length(x, eta)
    for kernel in (sph.M4, sph.M5, sph.M6):
        assert sph.density(x, h, kernel=kernel)[150] == pytest.approx(300, rel=1e-12)
    wendland = sph.density(x, h, kernel=sph.WENDLAND_C2)[150] / 300 - 1
    assert 1e-5 < abs(wendland) < 2e-3


# --- boundaries ----------------------------------------------------------------------------


@pytest.mark.parametrize("boundary", ["mirror", "periodic"])
@pytest.mark.parametrize("eta", [1, 2, 3])
@pytest.mark.parametrize("kernel", [sph.M4, sph.M6], ids=lambda k: k.name)
def test_ghosts_give_the_edges_the_interior_value(boundary, eta, kernel):
    n = 100
    x = sph.uniform_positions(n)
    rho = sph.density(x, sph.smoothing_length(x, eta), kernel=kernel, boundary=boundary)
    np.testing.assert_allclose(rho, rho[n // 2], rtol=1e-12)
    if kernel is sph.M4:
        np.testing.assert_allclose(rho, n, rtol=1e-12)


def test_mirror_equals_the_sum_with_explicit_reflected_copies():
    rng = np.random.default_rng(8)
    x, m = rng.random(300), rng.uniform(0.5, 2, 300)
    h = sph.smoothing_length(x, 2.0)
    everything = np.concatenate([-x, x, 2 - x])
    masses = np.concatenate([m, m, m])
    expected = sph.density_bruteforce(everything, h, m=masses)[300:600]
    np.testing.assert_allclose(sph.density(x, h, m=m, boundary="mirror"), expected, rtol=1e-12)


def test_periodic_is_invariant_under_wrapping():
    rng = np.random.default_rng(9)
    x = rng.random(500)
    h = sph.smoothing_length(x, 1.5)
    rho = sph.density(x, h, boundary="periodic")
    shifted = np.mod(x + 0.377, 1.0)
    np.testing.assert_allclose(sph.density(shifted, h, boundary="periodic"), rho, rtol=1e-9)
    assert sph.density(x, h, boundary="periodic", box=(0.0, 1.0)).shape == (500,)


def test_boundary_bad_input():
    x = sph.uniform_positions(10)
    with pytest.raises(
        ValueError, match=r"boundary must be one of open, mirror, periodic, got 'wall'"
    ):
        sph.density(x, 0.1, boundary="wall")
    with pytest.raises(ValueError, match=r"x must lie in box \[0.0, 1.0\] for boundary='mirror'"):
        sph.density(np.r_[x, 1.5], 0.1, boundary="mirror")
    with pytest.raises(ValueError, match=r"h is too large for boundary='periodic'"):
        sph.density(x, 0.8, boundary="periodic")
    with pytest.raises(ValueError, match=r"box must be two finite numbers \(a, b\) with a < b"):
        sph.density(x, 0.1, boundary="mirror", box=(1.0, 0.0))


def test_shepard_corrects_much_of_the_edge():
    n = 100
    x = sph.uniform_positions(n)
    for eta in (1.0, 1.2, 2.0):
        h = sph.smoothing_length(x, eta)
        plain, shepard = sph.density(x, h), sph.shepard_density(x, h)
        assert abs(shepard[0] - n) < abs(plain[0] - n)
        np.testing.assert_allclose(shepard[n // 2], plain[n // 2], rtol=1e-12)
        # the formula, written out: rho_i / sum_j (m_j / rho_j) W_ij
        weights = sph.cubic_spline(x[:, None] - x[None, :], h)
        expected = plain / (weights @ (1.0 / plain))
        np.testing.assert_allclose(shepard, expected, rtol=1e-12)


def test_one_pass_shepard_widens_the_edge_zone():
    # V_j = m_j / rho_j from the uncorrected sum: the edge particle improves, the next ones
    # get worse (eta = 2: open 0.906, 0.990, 1.000; one-pass Shepard 0.853, 0.934, 0.984)
    n = 100
    x = sph.uniform_positions(n)
    h = sph.smoothing_length(x, 2.0)
    plain, shepard = sph.density(x, h) / n, sph.shepard_density(x, h) / n
    np.testing.assert_allclose(plain[:4], [2 / 3, 0.906, 0.990, 1.0], atol=5e-4)
    np.testing.assert_allclose(shepard[:4], [0.776, 0.853, 0.934, 0.984], atol=5e-4)
    assert np.all(np.abs(shepard[1:4] - 1) > np.abs(plain[1:4] - 1))


def test_shepard_with_given_volumes_reproduces_a_constant():
    # m_j / V_j = n everywhere: numerator and denominator are the same sum times n
    n = 100
    x = sph.uniform_positions(n)
    for eta in (1.0, 1.2, 2.0, 3.0):
        h = sph.smoothing_length(x, eta)
        np.testing.assert_allclose(sph.shepard_density(x, h, volumes=1 / n), n, rtol=1e-12)
        np.testing.assert_allclose(
            sph.shepard_density(x, h, volumes=np.full(n, 1 / n)), n, rtol=1e-12
        )
    # given volumes, written out: sum_j m_j W_ij / sum_j V_j W_ij, particles in any order
    rng = np.random.default_rng(4)
    x = rng.permutation(rng.random(40))
    m, volumes = rng.uniform(0.5, 2.0, 40), rng.uniform(0.01, 0.05, 40)
    weights = sph.cubic_spline(x[:, None] - x[None, :], 0.07)
    np.testing.assert_allclose(
        sph.shepard_density(x, 0.07, m=m, volumes=volumes),
        (weights @ m) / (weights @ volumes),
        rtol=1e-12,
    )


def test_shepard_with_lattice_volumes_on_a_gradient_is_about_as_good_as_mirror_ghosts():
    n = 100
    x = sph.uniform_positions(n)
    h = sph.smoothing_length(x, 2.0)
    m, true = 1 + x, n * (1 + x)
    shepard = sph.shepard_density(x, h, m=m, volumes=1 / n) / true - 1
    mirror = sph.density(x, h, m=m, boundary="mirror") / true - 1
    np.testing.assert_allclose(shepard[[0, -1]], [0.00653, -0.00329], atol=5e-5)
    np.testing.assert_allclose(mirror[[0, -1]], [0.00539, -0.00272], atol=5e-5)
    np.testing.assert_allclose(shepard[10:-10], 0.0, atol=1e-12)  # a linear field inside
    one_pass = sph.shepard_density(x, h, m=m) / true - 1
    assert one_pass[0] < -0.2 and one_pass[-1] < -0.2  # keeps most of the open deficit


@pytest.mark.parametrize(
    ("volumes", "message"),
    [
        (0.0, r"volumes must be a finite number > 0, got 0.0"),
        (np.nan, r"volumes must be a finite number > 0, got nan"),
        (np.ones(3), r"volumes must be a scalar or hold one value per particle \(10\)"),
        (np.r_[np.ones(9), -1.0], r"volumes must be > 0: 1 value\(s\) are not \(first at index 9"),
    ],
)
def test_shepard_volumes_bad_input(volumes, message):
    with pytest.raises(ValueError, match=message):
        sph.shepard_density(sph.uniform_positions(10), 0.1, volumes=volumes)


# --- disorder ------------------------------------------------------------------------------


def test_jittered_and_random_positions_are_reproducible():
    a = sph.jittered_positions(1000, 0.3, seed=5)
    assert np.array_equal(a, sph.jittered_positions(1000, 0.3, seed=5))
    assert not np.array_equal(a, sph.jittered_positions(1000, 0.3, seed=6))
    assert np.all(np.abs(a - sph.uniform_positions(1000)) <= 0.3 / 1000) and np.all(np.diff(a) > 0)
    b = sph.random_positions(1000, seed=5)
    assert np.array_equal(b, sph.random_positions(1000, seed=5)) and np.all(np.diff(b) >= 0)
    assert 0 < b[0] and b[-1] <= 1
    np.testing.assert_array_equal(
        sph.jittered_positions(50, 0.0, seed=1), sph.uniform_positions(50)
    )
    with pytest.raises(ValueError, match=r"amplitude must be a number in \[0, 0.5\), got 0.5"):
        sph.jittered_positions(10, 0.5, seed=1)
    with pytest.raises(ValueError, match=r"seed must be an integer >= 0, got -1"):
        sph.random_positions(10, seed=-1)


def test_jitter_noise_falls_with_eta():
    """FACTS.md: about 15 % rms at eta = 1, 6 % at 2, 3 % at 3 for a jitter of +-0.3."""
    n = 2000
    rms = []
    for eta in (1.0, 2.0, 3.0):
        errors = []
        for seed in range(10):
            x = sph.jittered_positions(n, 0.3, seed)
            rho = sph.density(x, sph.smoothing_length(x, eta), boundary="periodic")
            errors.append(rho / n - 1)
        rms.append(float(np.sqrt(np.mean(np.concatenate(errors) ** 2))))
    assert rms[0] > rms[1] > rms[2]
    assert rms == pytest.approx([0.15, 0.06, 0.03], rel=0.25)


# --- per-particle smoothing lengths --------------------------------------------------------


def test_array_h_is_the_gather_sum():
    rng = np.random.default_rng(4)
    x = rng.random(300)
    h = sph.smoothing_length(x, 1.2) * rng.uniform(0.5, 2.0, 300)
    m = rng.uniform(0.5, 2, 300)
    np.testing.assert_allclose(
        sph.density(x, h, m=m), sph.density_bruteforce(x, h, m=m), rtol=1e-12
    )
    same = np.full(300, float(h[0]))
    np.testing.assert_allclose(sph.density(x, same), sph.density(x, float(h[0])), rtol=1e-12)
    with pytest.raises(ValueError, match=r"h must be a single smoothing length when at= is given"):
        sph.density(x, h, at=[0.5])
    with pytest.raises(
        ValueError, match=r"h must be a scalar or hold one value per particle \(300\)"
    ):
        sph.density(x, h[:10])
    with pytest.raises(ValueError, match=r"h must be > 0: 1 value\(s\) are not \(first at index 3"):
        sph.density(x, np.where(np.arange(300) == 3, 0.0, h))


@pytest.mark.parametrize("eta", [1.0, 2.0, 3.0])
def test_adaptive_h_on_a_periodic_lattice_is_the_exercises_h(eta):
    x = sph.uniform_positions(200)
    result = sph.adaptive_smoothing_lengths(x, m=1.0, eta=eta, boundary="periodic")
    np.testing.assert_allclose(result.h, sph.smoothing_length(x, eta), rtol=1e-10)
    np.testing.assert_allclose(result.rho, 200, rtol=1e-10)


@pytest.mark.parametrize("positions", ["jittered", "random"])
def test_adaptive_h_solves_both_equations(positions):
    x = (
        sph.jittered_positions(3000, 0.3, seed=2)
        if positions == "jittered"
        else sph.random_positions(3000, seed=2)
    )
    m = np.random.default_rng(1).uniform(0.5, 1.5, x.size)
    result = sph.adaptive_smoothing_lengths(x, m=m, eta=1.2)
    np.testing.assert_allclose(result.h, 1.2 * m / result.rho, rtol=1e-6)  # h = eta m / rho
    np.testing.assert_allclose(result.rho, sph.density(x, result.h, m=m), rtol=1e-12)
    assert result.iterations <= 100


def test_adaptive_h_differs_from_the_exercises_under_jitter():
    """FACTS.md: with jitter the two differ by 5-15 %."""
    x = sph.jittered_positions(2000, 0.3, seed=3)
    result = sph.adaptive_smoothing_lengths(x, m=1.0, eta=1.2, boundary="periodic")
    spread = float(np.std(result.h / sph.smoothing_length(x, 1.2) - 1))
    assert 0.05 < spread < 0.15


def test_adaptive_h_errors_name_the_particles():
    x = sph.random_positions(500, seed=1)
    pattern = (
        r"did not converge: .* for (\d+) particle\(s\) of x \(indices ([\d, ]+)"
        r"(?: and \d+ more)?\) still changed by more than tolerance=0.0001 after "
        r"max_iterations=1$"
    )
    named = {}
    for name, positions in (("ascending", np.sort(x)), ("descending", np.sort(x)[::-1])):
        with pytest.raises(RuntimeError, match=pattern) as caught:
            sph.adaptive_smoothing_lengths(positions, m=1.0, eta=1.2, max_iterations=1)
        found = re.search(pattern, str(caught.value))
        assert 8 < int(found.group(1)) <= 500
        named[name] = [int(i) for i in found.group(2).split(", ")]
    # the indices are those of x as given: the same particles, counted from the other end
    assert named["descending"] == [499 - i for i in named["ascending"]]
    with pytest.raises(ValueError, match=r"eta must exceed the kernel's self-contribution"):
        sph.adaptive_smoothing_lengths(x, m=1.0, eta=0.5)
    with pytest.raises(ValueError, match=r"m must be > 0 for adaptive smoothing lengths"):
        sph.adaptive_smoothing_lengths(x, m=0.0, eta=1.2)
    # three particles at eta = 2: sigma_1 w(0) times the total mass equals eta m, no finite h
    with pytest.raises(ValueError, match=r"x holds too few particles for eta = 2.0"):
        sph.adaptive_smoothing_lengths([0.25, 0.375, 0.5], m=1.0, eta=2.0)


@given(
    st.lists(st.floats(0.001, 0.999), min_size=10, max_size=40, unique=True),
    st.floats(0.8, 3.0),
)
def test_property_adaptive_h_is_self_consistent_and_order_free(values, eta):
    x = np.array(values)
    if np.min(np.diff(np.sort(x))) < 1e-6:
        return  # coincident particles: h of a near-pair is ill-conditioned
    result = sph.adaptive_smoothing_lengths(x, m=1.0, eta=eta)
    np.testing.assert_allclose(result.h, eta / result.rho, rtol=1e-5)
    perm = np.argsort(-x)
    again = sph.adaptive_smoothing_lengths(x[perm], m=1.0, eta=eta)
    np.testing.assert_allclose(again.h, result.h[perm], rtol=1e-8)


def test_ghost_positions_are_the_ghosts_density_uses():
    x = sph.uniform_positions(10)
    np.testing.assert_allclose(sph.ghost_positions(x, 0.24), [-0.15, -0.05, 1.05, 1.15])
    np.testing.assert_allclose(
        sph.ghost_positions(x, 0.24, boundary="periodic"), [-0.15, -0.05, 1.05, 1.15]
    )
    assert sph.ghost_positions(x, 0.24, boundary="open").size == 0
    # on a gradient of positions the two kinds differ; the mirror ones reproduce density()
    rng = np.random.default_rng(8)
    x = rng.permutation(np.sort(rng.random(30)))
    h = 0.06
    mirror = sph.ghost_positions(x, 2 * h)
    np.testing.assert_allclose(np.sort(mirror), np.sort(np.r_[-x[x < 2 * h], 2 - x[x > 1 - 2 * h]]))
    weights = sph.cubic_spline(x[:, None] - np.r_[x, mirror][None, :], h)
    np.testing.assert_allclose(weights.sum(axis=1), sph.density(x, h, boundary="mirror"))
    with pytest.raises(ValueError, match=r"reach must be a finite number > 0, got -1.0"):
        sph.ghost_positions(x, -1.0)
    with pytest.raises(ValueError, match=r"reach must be at most the box length 1.0, got 2.0"):
        sph.ghost_positions(x, 2.0)
