"""SPH interpolation and gradients (sph_lib.interpolation) against brute-force sums."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sph_lib as sph
from sph_lib import M4, M6


def kernel_and_gradient(x, h, kernel=M4):
    """W_ij and dW_ij/dx_i as full matrices, h one value or one per particle i (rows)."""
    h_i = np.broadcast_to(np.asarray(h, dtype=float), x.shape)[:, None]
    r = x[:, None] - x[None, :]
    q = np.abs(r) / h_i
    sigma = kernel.normalisation(1)
    return sigma / h_i * kernel.shape(q), sigma / h_i**2 * kernel.shape_derivative(q) * np.sign(r)


def brute_interpolate(x, h, A, m, rho, kernel=M4):
    W, _ = kernel_and_gradient(x, h, kernel)
    return W @ (m / rho * A)


def brute_gradient(x, h, A, m, rho, form, kernel=M4):
    _, dW = kernel_and_gradient(x, h, kernel)
    V = m / rho
    if form == "plain":
        return dW @ (V * A)
    if form == "difference":
        return (dW * (A[None, :] - A[:, None])) @ V
    if form == "symmetric":
        return rho * ((dW * (A[:, None] / rho[:, None] ** 2 + A[None, :] / rho[None, :] ** 2)) @ m)
    first_moment = (dW * (x[None, :] - x[:, None])) @ V
    return (dW * (A[None, :] - A[:, None])) @ V / first_moment


@pytest.fixture
def jittered():
    rng = np.random.default_rng(4)
    x = rng.permutation(sph.jittered_positions(400, 0.3, seed=5))  # any order
    m = rng.uniform(0.5, 1.5, x.size)
    return x, m, np.sin(2 * np.pi * x) + x**2


@pytest.mark.parametrize("per_particle", [False, True])
def test_interpolate_matches_the_brute_force(jittered, per_particle):
    x, m, A = jittered
    h = sph.smoothing_length(x, 1.2)
    if per_particle:
        h = sph.adaptive_smoothing_lengths(x, m=m, eta=1.2).h
    rho = sph.density(x, h, m=m)
    np.testing.assert_allclose(
        sph.interpolate(x, h, A, m=m), brute_interpolate(x, h, A, m, rho), rtol=1e-12, atol=1e-13
    )


@pytest.mark.parametrize("form", sph.GRADIENT_FORMS)
@pytest.mark.parametrize("per_particle", [False, True])
def test_gradient_matches_the_brute_force(jittered, form, per_particle):
    x, m, A = jittered
    h = sph.smoothing_length(x, 1.2)
    if per_particle:
        h = sph.adaptive_smoothing_lengths(x, m=m, eta=1.2).h
    rho = sph.density(x, h, m=m)
    expected = brute_gradient(x, h, A, m, rho, form)
    got = sph.gradient(x, h, A, m=m, form=form)
    np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-10 * np.abs(expected).max())


def test_given_rho_and_another_kernel_are_used(jittered):
    x, m, A = jittered
    h = sph.smoothing_length(x, sph.matched_eta("M6", 1.2))
    rho = np.full(x.size, 3.0)
    np.testing.assert_allclose(
        sph.interpolate(x, h, A, m=m, rho=rho, kernel="M6"),
        brute_interpolate(x, h, A, m, rho, M6),
        rtol=1e-12,
        atol=1e-13,
    )
    np.testing.assert_allclose(
        sph.gradient(x, h, A, m=m, rho=3.0, form="symmetric", kernel=M6),
        brute_gradient(x, h, A, m, rho, "symmetric", M6),
        rtol=1e-10,
        atol=1e-9,
    )


@pytest.mark.parametrize("boundary", ["periodic", "mirror"])
def test_ghosts_are_the_brute_force_on_an_extended_set(boundary):
    x = sph.jittered_positions(200, 0.3, seed=8)
    A = np.cos(2 * np.pi * x) + 0.3 * x
    h = sph.smoothing_length(x, 1.5)
    if boundary == "periodic":
        extended, field = np.concatenate([x - 1, x, x + 1]), np.tile(A, 3)
    else:
        extended, field = np.concatenate([-x, x, 2 - x]), np.tile(A, 3)
    rho_ext = sph.density(extended, h)
    inner = slice(x.size, 2 * x.size)
    rho = sph.density(x, h, boundary=boundary)
    np.testing.assert_allclose(rho, rho_ext[inner], rtol=1e-12)
    ones = np.ones(extended.size)
    np.testing.assert_allclose(
        sph.interpolate(x, h, A, boundary=boundary),
        brute_interpolate(extended, h, field, ones, rho_ext)[inner],
        rtol=1e-12,
        atol=1e-13,
    )
    for form in sph.GRADIENT_FORMS:
        expected = brute_gradient(extended, h, field, ones, rho_ext, form)[inner]
        np.testing.assert_allclose(
            sph.gradient(x, h, A, form=form, boundary=boundary),
            expected,
            rtol=1e-10,
            atol=1e-10 * np.abs(expected).max(),
        )


def test_interpolate_at_points_is_the_sum_there():
    x = sph.jittered_positions(300, 0.3, seed=2)
    A = np.exp(x)
    h = sph.smoothing_length(x, 1.2)
    rho = sph.density(x, h)
    points = np.linspace(0.0, 1.0, 57)
    W = M4(points[:, None] - x[None, :], h)
    np.testing.assert_allclose(
        sph.interpolate(x, h, A, at=points), W @ (A / rho), rtol=1e-12, atol=1e-14
    )
    np.testing.assert_allclose(
        sph.interpolate(x, h, A, at=points, correction="shepard"),
        (W @ (A / rho)) / (W @ (1 / rho)),
        rtol=1e-12,
    )


@pytest.mark.parametrize("layout", ["jittered", "random"])
def test_each_form_is_exact_where_it_promises(layout):
    """difference and linear: constants; linear: linear fields too, edges included."""
    x = (
        sph.jittered_positions(300, 0.3, seed=3)
        if layout == "jittered"
        else sph.random_positions(300, seed=3)
    )
    h = sph.smoothing_length(x, 1.5 if layout == "jittered" else 4.0)  # every one has neighbours
    constant, line = np.full(x.size, 2.5), 3.0 * x - 1.0
    for form in ("difference", "linear"):
        np.testing.assert_allclose(sph.gradient(x, h, constant, form=form), 0.0, atol=1e-9)
    np.testing.assert_allclose(sph.gradient(x, h, line, form="linear"), 3.0, rtol=1e-9)
    np.testing.assert_allclose(
        sph.interpolate(x, h, constant, correction="shepard"), 2.5, rtol=1e-13
    )
    np.testing.assert_allclose(sph.interpolate(x, h, line, correction="linear"), line, atol=1e-11)
    # and where they do not: the plain form and the bare sum miss at the open edge
    x = sph.jittered_positions(300, 0.3, seed=3)
    h = sph.smoothing_length(x, 1.5)
    constant, line = np.full(x.size, 2.5), 3.0 * x - 1.0
    assert abs(sph.gradient(x, h, constant, form="plain")[np.argmin(x)]) > 10
    assert abs(sph.interpolate(x, h, constant)[np.argmin(x)] - 2.5) > 0.02
    assert abs(sph.gradient(x, h, line)[np.argmin(x)] - 3.0) > 0.1


def test_lattice_numbers_of_facts():
    """FACTS.md: <A> second order at eta 1.2; the gradient error of 2.05 % (1.65 % at 1.5)."""
    errors = {}
    for eta in (1.0, 1.2, 1.5, 2.0):
        for n in (100, 200, 400):
            x = sph.uniform_positions(n)
            A = np.sin(2 * np.pi * x)
            exact = 2 * np.pi * np.cos(2 * np.pi * x)
            a = sph.interpolate(x, eta / n, A, m=1.0 / n, boundary="periodic")
            g = {
                f: sph.gradient(x, eta / n, A, m=1.0 / n, form=f, boundary="periodic")
                for f in sph.GRADIENT_FORMS
            }
            errors[eta, n] = (
                np.abs(a - A).max(),
                {f: np.abs(v - exact).max() / (2 * np.pi) for f, v in g.items()},
            )
    np.testing.assert_allclose(
        [errors[1.2, n][0] for n in (100, 200, 400)], [9.4e-4, 2.35e-4, 5.9e-5], rtol=0.01
    )
    for form in ("plain", "difference", "symmetric"):
        assert errors[1.2, 400][1][form] == pytest.approx(0.0205, abs=2e-4)
        assert errors[1.5, 400][1][form] == pytest.approx(0.0165, abs=2e-4)
        assert errors[1.2, 400][1][form] > 0.99 * errors[1.2, 100][1][form]  # does not fall
        for eta in (1.0, 2.0):  # second order at integer eta
            assert errors[eta, 100][1][form] / errors[eta, 400][1][form] == pytest.approx(
                16, rel=0.01
            )
    # the corrected gradient is second order at eta = 1.2 too
    assert errors[1.2, 100][1]["linear"] / errors[1.2, 400][1]["linear"] == pytest.approx(
        16, rel=0.02
    )


def test_invariances(jittered):
    x, m, A = jittered
    h = sph.smoothing_length(x, 1.2)
    perm = np.random.default_rng(0).permutation(x.size)
    for form in sph.GRADIENT_FORMS:
        g = sph.gradient(x, h, A, m=m, form=form)
        np.testing.assert_allclose(
            sph.gradient(x[perm], h, A[perm], m=m[perm], form=form),
            g[perm],
            rtol=1e-12,
            atol=1e-12 * np.abs(g).max(),
        )
        # reflection x -> -x flips the gradient; a shift changes nothing
        np.testing.assert_allclose(
            sph.gradient(-x, h, A, m=m, form=form), -g, rtol=1e-9, atol=1e-9 * np.abs(g).max()
        )
        np.testing.assert_allclose(
            sph.gradient(x + 7.0, h, A, m=m, form=form), g, rtol=1e-8, atol=1e-8 * np.abs(g).max()
        )
    a = sph.interpolate(x, h, A, m=m)
    np.testing.assert_allclose(sph.interpolate(x, h, 2 * A + 0 * x, m=m), 2 * a, rtol=1e-13)
    np.testing.assert_allclose(sph.interpolate(x[perm], h, A[perm], m=m[perm]), a[perm], rtol=1e-12)


def test_symmetric_form_conserves_momentum(jittered):
    """sum_i m_i (dP/dx)_i / rho_i = 0 for the symmetric form: the pair forces cancel."""
    x, m, _ = jittered
    h = sph.smoothing_length(x, 1.2)
    pressure = 1.0 + x**2
    rho = sph.density(x, h, m=m)
    total = {
        f: float(np.sum(m / rho * sph.gradient(x, h, pressure, m=m, rho=rho, form=f)))
        for f in sph.GRADIENT_FORMS
    }
    assert abs(total["symmetric"]) < 1e-9
    assert abs(total["difference"]) > 1e-3


def test_symmetric_form_does_not_conserve_momentum_with_one_h_per_particle():
    """Documented: with array h (gather, dW(r_ij, h_i)) the pair terms of (11.3) do not cancel.

    Lesson 11's set-up (Step 2: n = 200, jitter 0.3, periodic, eta = 1.2): one h gives a total
    of 0 to round-off; adaptive h gives +0.268, more than the non-conservative difference form
    (9e-3).
    """
    x = sph.jittered_positions(200, 0.3, seed=2)
    m = np.full(x.size, 1.0 / x.size)
    pressure = 1.0 + 0.5 * np.sin(2 * np.pi * x)

    def total(h, form):
        rho = sph.density(x, h, m=m, boundary="periodic")
        force = sph.gradient(x, h, pressure, m=m, rho=rho, form=form, boundary="periodic")
        return float(np.sum(m / rho * force))

    one_h = sph.smoothing_length(x, 1.2)
    per_particle = sph.adaptive_smoothing_lengths(x, m=m, eta=1.2, boundary="periodic").h
    assert abs(total(one_h, "symmetric")) < 1e-12
    assert abs(total(np.full(x.size, one_h), "symmetric")) < 1e-12  # an array of one value is fine
    assert abs(total(per_particle, "symmetric")) > 0.1
    assert abs(total(per_particle, "symmetric")) > 10 * abs(total(per_particle, "difference"))


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(0.001, 0.999), min_size=5, max_size=30, unique=True), st.floats(0.8, 3.0))
def test_property_gradient_is_the_brute_force(values, eta):
    x = np.array(values)
    if np.min(np.diff(np.sort(x))) < 1e-6:
        return
    h = sph.smoothing_length(x, eta)
    A = np.cos(3 * x)
    rho = sph.density(x, h)
    for form in sph.GRADIENT_FORMS:
        if form == "linear" and np.any(
            np.abs((kernel_and_gradient(x, h)[1] * (x[None, :] - x[:, None])) @ (1 / rho)) < 1e-8
        ):
            continue  # an isolated particle: no first moment to divide by
        expected = brute_gradient(x, h, A, np.ones(x.size), rho, form)
        np.testing.assert_allclose(
            sph.gradient(x, h, A, form=form),
            expected,
            rtol=1e-9,
            atol=1e-9 * (1 + np.abs(expected).max()),
        )


def test_equal_mass_positions_follow_the_profile():
    np.testing.assert_allclose(
        sph.equal_mass_positions(lambda x: 2.0 + 0 * x, 50), sph.uniform_positions(50), rtol=1e-13
    )
    n = 1000
    x = sph.equal_mass_positions(lambda x: 1 + 0.5 * np.sin(2 * np.pi * x), n)
    cumulative = x + (1 - np.cos(2 * np.pi * x)) / (4 * np.pi)  # M(x), M(1) = 1
    np.testing.assert_allclose(cumulative, (np.arange(n) + 0.5) / n, atol=1e-13)
    rho = sph.density(
        x,
        sph.adaptive_smoothing_lengths(x, m=1.0 / n, eta=1.2, boundary="periodic").h,
        m=1.0 / n,
        boundary="periodic",
    )
    np.testing.assert_allclose(rho, 1 + 0.5 * np.sin(2 * np.pi * x), rtol=5e-3)
    shifted = sph.equal_mass_positions(lambda x: x, 10, box=(1.0, 3.0))
    assert 1.0 < shifted[0] < shifted[-1] < 3.0 and np.all(np.diff(shifted) > 0)


def test_a_particle_without_neighbours_gets_no_nan():
    x = np.array([0.1, 0.12, 0.5, 0.9, 0.91])
    h = 0.02  # the particle at 0.5 is alone in its support
    slope = sph.gradient(x, h, 2 * x, form="linear")
    np.testing.assert_allclose(slope, [2, 2, 0, 2, 2], atol=1e-12)
    np.testing.assert_allclose(sph.interpolate(x, h, 2 * x, correction="linear"), 2 * x, atol=1e-12)


def test_bad_input_names_the_argument():
    x = sph.uniform_positions(20)
    h = 0.06
    with pytest.raises(ValueError, match=r"A must hold one value per particle \(20\), got 19"):
        sph.interpolate(x, h, np.ones(19))
    with pytest.raises(ValueError, match=r"A must be finite: 1 value\(s\) are NaN or inf"):
        sph.gradient(x, h, np.where(np.arange(20) == 4, np.nan, 1.0))
    with pytest.raises(
        ValueError,
        match=r"form must be one of plain, difference, symmetric, "
        r"linear, got 'central'",
    ):
        sph.gradient(x, h, x, form="central")
    with pytest.raises(ValueError, match=r"correction must be one of none, shepard, linear"):
        sph.interpolate(x, h, x, correction="quadratic")
    with pytest.raises(ValueError, match=r"rho must be > 0: 1 value\(s\) are not"):
        sph.interpolate(x, h, x, rho=np.where(np.arange(20) == 2, 0.0, 1.0))
    with pytest.raises(ValueError, match=r"rho must be a scalar or hold one value per particle"):
        sph.gradient(x, h, x, rho=np.ones(3))
    with pytest.raises(ValueError, match=r"h must be a single smoothing length when at= is given"):
        sph.interpolate(x, np.full(20, h), x, at=[0.5])
    with pytest.raises(ValueError, match=r'correction="linear" is computed at the particles only'):
        sph.interpolate(x, h, x, at=[0.5], correction="linear")
    with pytest.raises(ValueError, match=r"boundary must be one of"):
        sph.gradient(x, h, x, boundary="wall")
    with pytest.raises(ValueError, match=r"h must be a finite number > 0, got -1.0"):
        sph.interpolate(x, -1.0, x)
    with pytest.raises(ValueError, match=r"density_profile must be finite and > 0 in box"):
        sph.equal_mass_positions(lambda x: x - 0.5, 10)
    with pytest.raises(ValueError, match=r"density_profile must be a callable"):
        sph.equal_mass_positions(3.0, 10)
    with pytest.raises(ValueError, match=r"density_profile must return one value per point"):
        sph.equal_mass_positions(lambda x: 1.0, 10)
    with pytest.raises(ValueError, match=r"n must be an integer >= 2, got 1"):
        sph.equal_mass_positions(lambda x: 1 + x, 1)
    with pytest.raises(ValueError, match=r"density_profile must return real numbers, got dtype"):
        sph.equal_mass_positions(lambda x: (1 + x).astype(complex), 10)
    with pytest.raises(ValueError, match=r"n = 1099511627776 needs about .* of memory"):
        sph.equal_mass_positions(lambda x: 1 + x, 2**40)
    with pytest.raises(ValueError, match=r"A must hold one value per particle \(20\), got 3 \(x"):
        sph.gradient(x, h, [1.0, 2.0, 3.0])


def test_smoothed_top_hat_points_is_a_bounded_integer():
    base = sph.smoothed_top_hat([0.0, 0.01], 0.02)
    assert np.array_equal(sph.smoothed_top_hat([0.0, 0.01], 0.02, points=np.int64(4001)), base)
    for points, match in [
        (100, r"points must be an integer >= 101, got 100"),
        (10**7 + 1, r"points must be an integer <= 10000000"),
        (4001.0, r"points must be an integer >= 101, got 4001.0"),
        ("4001", r"points must be an integer >= 101, got '4001'"),
    ]:
        with pytest.raises(ValueError, match=match):
            sph.smoothed_top_hat([0.0], 0.02, points=points)
