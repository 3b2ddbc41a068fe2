"""The M4 kernel of equations (2) and (3): values, smoothness, support, normalisation."""

import math

import numpy as np
import pytest

import sph_lib as sph


def exercise_shape(q):
    """Equation (3) of the exercise, written out piece by piece."""
    q = np.asarray(q, dtype=float)
    return np.where(
        q <= 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q <= 2, 0.25 * (2 - q) ** 3, 0.0)
    )


Q = np.linspace(0.0, 3.0, 3001)


@pytest.mark.parametrize("dim, sigma", [(1, 2 / 3), (2, 10 / (7 * math.pi)), (3, 1 / math.pi)])
@pytest.mark.parametrize("h", [0.01, 0.37, 1.0, 5.0])
def test_piecewise_values_match_equation_3(dim, sigma, h):
    r = Q * h
    expected = sigma / h**dim * exercise_shape(np.abs(r) / h)
    peak = sigma / h**dim
    np.testing.assert_allclose(
        sph.cubic_spline(r, h, dim=dim), expected, rtol=1e-13, atol=1e-15 * peak
    )
    np.testing.assert_allclose(sph.M4(-r, h, dim=dim), expected, rtol=1e-13, atol=1e-15 * peak)


def test_named_values():
    h = 1.0
    assert sph.cubic_spline(0.0, h) == pytest.approx(2 / 3)
    assert sph.cubic_spline(1.0, h) == pytest.approx(2 / 3 * 0.25)
    assert sph.cubic_spline(1.5, h) == pytest.approx(2 / 3 * 0.25 * 0.5**3)
    assert sph.cubic_spline(2.0, h) == 0.0


@pytest.mark.parametrize("q0", [1.0, 2.0])
def test_w_and_its_derivative_are_continuous(q0):
    eps = 1e-7
    left, right = q0 - eps, q0 + eps
    w, dw = sph.M4.shape, sph.M4.shape_derivative
    assert abs(w(np.array(left)) - w(np.array(right))) < 1e-6
    assert abs(dw(np.array(left)) - dw(np.array(right))) < 1e-6
    # second derivative jumps (a cubic spline is C2 only in the B-spline sense: w'' is continuous,
    # w''' is not); check w'' by differences of w' on both sides
    d2_left = (dw(np.array(left)) - dw(np.array(left - 1e-4))) / 1e-4
    d2_right = (dw(np.array(right + 1e-4)) - dw(np.array(right))) / 1e-4
    assert abs(d2_left - d2_right) < 1e-3


def test_shape_derivative_is_the_derivative():
    q = np.linspace(0.01, 2.5, 500)
    step = 1e-6
    numeric = (sph.M4.shape(q + step) - sph.M4.shape(q - step)) / (2 * step)
    np.testing.assert_allclose(sph.M4.shape_derivative(q), numeric, atol=1e-8)
    # the exercise's pieces, differentiated by hand: -3q + 9/4 q^2 and -3/4 (2-q)^2
    inner, outer = q[q < 1], q[(q > 1) & (q < 2)]
    np.testing.assert_allclose(sph.M4.shape_derivative(inner), -3 * inner + 2.25 * inner**2)
    np.testing.assert_allclose(sph.M4.shape_derivative(outer), -0.75 * (2 - outer) ** 2)


def test_zero_beyond_the_support():
    q = np.linspace(2.0, 1e3, 10_001)
    assert np.all(sph.M4.shape(q) == 0.0)
    assert np.all(sph.M4.shape_derivative(q) == 0.0)
    assert sph.M4.support == 2.0


def _radial_integral(dim, h):
    """Integral of W over the line, plane or volume, exact for piecewise polynomials."""
    nodes, weights = np.polynomial.legendre.leggauss(8)
    total = 0.0
    for a, b in [(0.0, h), (h, 2 * h)]:  # the two polynomial pieces
        r = 0.5 * (b - a) * nodes + 0.5 * (a + b)
        measure = {1: 2.0, 2: 2 * math.pi * r, 3: 4 * math.pi * r**2}[dim]
        total += 0.5 * (b - a) * np.sum(weights * measure * sph.cubic_spline(r, h, dim=dim))
    return total


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("h", [1e-3, 0.05, 1.0, 7.5])
def test_kernel_integrates_to_one(dim, h):
    assert _radial_integral(dim, h) == pytest.approx(1.0, abs=1e-13)


def test_normalisation_constants():
    assert sph.M4.normalisation(1) == 2 / 3
    assert sph.M4.normalisation(2) == pytest.approx(10 / (7 * math.pi), rel=1e-15)
    assert sph.M4.normalisation(3) == pytest.approx(1 / math.pi, rel=1e-15)
    assert sph.M4.normalisation_text == {1: "2/3", 2: "10/(7 pi)", 3: "1/pi"}


def test_exercise_prefactor_is_the_3d_constant():
    """The exercise prints 1/(pi h^3): with it a 1D density is ~3.3e3 times too large."""
    x = sph.uniform_positions(100)
    h = sph.smoothing_length(x, 1.2)
    rho = sph.density(x, h)
    wrong = rho * (1 / (math.pi * h**3)) / (2 / (3 * h))
    assert wrong[50] / 100 == pytest.approx(3.3e3, rel=0.01)
    assert rho[50] == pytest.approx(100.0, rel=0.005)


def test_get_kernel():
    assert sph.get_kernel("m4") is sph.M4
    assert sph.get_kernel(sph.M4) is sph.M4
    with pytest.raises(ValueError, match=r"kernel must be one of M4.*'gauss'"):
        sph.get_kernel("gauss")
