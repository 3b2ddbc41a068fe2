"""Every bad input named in the library's contract gets a ValueError naming it and its value."""

import math

import numpy as np
import pytest

import sph_lib as sph

X = sph.uniform_positions(10)

CASES = [
    # n
    (lambda: sph.uniform_positions(1), r"n must be an integer >= 2, got 1"),
    (lambda: sph.uniform_positions(0), r"n must be an integer >= 2, got 0"),
    (lambda: sph.uniform_positions(10.0), r"n must be an integer >= 2, got 10\.0"),
    (lambda: sph.uniform_positions("10"), r"n must be an integer >= 2, got '10'"),
    (lambda: sph.uniform_positions(True), r"n must be an integer >= 2, got True"),
    # eta
    (lambda: sph.smoothing_length(X, 0), r"eta must be a finite number > 0, got 0\.0"),
    (lambda: sph.smoothing_length(X, -1.2), r"eta must be a finite number > 0, got -1\.2"),
    (lambda: sph.smoothing_length(X, math.nan), r"eta must be a finite number > 0, got nan"),
    (lambda: sph.smoothing_length(X, math.inf), r"eta must be a finite number > 0, got inf"),
    (lambda: sph.smoothing_length(X, "big"), r"eta must be a finite number > 0, got 'big'"),
    (lambda: sph.sweep_eta(X, []), r"etas must hold at least one value"),
    (lambda: sph.sweep_eta(X, [1.0, -1.0]), r"eta must be a finite number > 0, got -1\.0"),
    # x
    (
        lambda: sph.smoothing_length([0.1, math.nan, 0.3], 1),
        r"x must be finite: 1 value\(s\) .*index 1: nan",
    ),
    (lambda: sph.density([0.1, math.inf], 0.1), r"x must be finite: .*index 1: inf"),
    (lambda: sph.smoothing_length([0.5], 1), r"x must hold at least 2 position\(s\), got 1"),
    (
        lambda: sph.smoothing_length([0.5, 0.5, 0.5], 1),
        r"x must contain at least two distinct positions",
    ),
    (lambda: sph.smoothing_length([[0.1, 0.2]], 1), r"x must be one-dimensional, got .*\(1, 2\)"),
    (lambda: sph.density(["a", "b"], 0.1), r"x must be an array of real numbers, got \['a', 'b'\]"),
    (lambda: sph.density([], 0.1), r"x must hold at least 1 position\(s\), got 0"),
    (lambda: sph.find_neighbours(X, math.nan, 0.1), r"x0 must be finite"),
    (lambda: sph.find_neighbours(X, [0.1, 0.2], 0.1), r"x0 must be a single position"),
    (lambda: sph.density(X, 0.1, at=[0.5, math.nan]), r"at must be finite: .*index 1: nan"),
    # h
    (lambda: sph.density(X, 0.0), r"h must be a finite number > 0, got 0\.0"),
    (lambda: sph.density(X, -0.1), r"h must be a finite number > 0, got -0\.1"),
    (lambda: sph.density(X, math.nan), r"h must be a finite number > 0, got nan"),
    (lambda: sph.find_neighbours(X, 0.5, 0), r"h must be a finite number > 0, got 0\.0"),
    (lambda: sph.neighbour_counts(X, math.inf), r"h must be a finite number > 0, got inf"),
    (lambda: sph.cubic_spline(0.1, -1.0), r"h must be a finite number > 0, got -1\.0"),
    (lambda: sph.density_bruteforce(X, 0), r"h must be a finite number > 0, got 0\.0"),
    # m
    (
        lambda: sph.density(X, 0.1, m=np.ones(9)),
        r"m must be a scalar or hold one mass per particle \(10\), got .*\(9,\)",
    ),
    (lambda: sph.density(X, 0.1, m=-1.0), r"m must be >= 0, got -1\.0"),
    (
        lambda: sph.density(X, 0.1, m=np.r_[np.ones(9), -2.0]),
        r"m must be >= 0: 1 mass\(es\) .*index 9: -2\.0",
    ),
    (lambda: sph.density(X, 0.1, m=np.r_[np.ones(9), math.nan]), r"m must be finite"),
    (lambda: sph.density_bruteforce(X, 0.1, m=[1.0, 2.0]), r"m must be a scalar or hold one mass"),
    (lambda: sph.sweep_eta(X, [1.0], m=np.ones(10)), r"m must be a single mass for a sweep"),
    # kernel and dimension
    (
        lambda: sph.density(X, 0.1, kernel="M7"),
        r"kernel must be one of M4, M5, M6, WendlandC2, Gaussian or a Kernel, got 'M7'",
    ),
    (lambda: sph.find_neighbours(X, 0.5, 0.1, kernel=None), r"kernel must be one of .*got None"),
    (lambda: sph.cubic_spline(0.1, 1.0, dim=4), r"dim must be one of 1, 2, 3 for kernel M4, got 4"),
    (lambda: sph.M4.normalisation(0), r"dim must be one of 1, 2, 3 for kernel M4, got 0"),
    (lambda: sph.cubic_spline([0.1, math.nan], 1.0), r"r must be finite"),
]

# numbers at the ends of the float range, refused up front with the reason
RANGE = [
    (lambda: sph.density([0.1, 0.2], 1e-310), r"^h must be between 1e-100 and 1e\+100, got 1e-310"),
    (lambda: sph.density([0.5, 0.5], 1e-310), r"^h must be between 1e-100 and 1e\+100"),
    (lambda: sph.density(X, 1e101), r"^h must be between 1e-100 and 1e\+100, got 1e\+101"),
    (lambda: sph.density(X, np.full(10, 1e-200)), r"^h must be between .*index 0: 1e-200"),
    (lambda: sph.density(X, 0.1, m=1e308), r"^m must be 0 or a normal float up to 1e\+100"),
    (lambda: sph.density(X, 0.1, m=5e-324), r"^m must be 0 or a normal float .*subnormal"),
    (lambda: sph.density(X, 1e99, m=1e-300), r"^m is too small for h: m / h = 1e-300 / 1e\+99"),
    (lambda: sph.smoothing_length([0.0, 1.79e308], 1.2), r"^x must lie within \+-1e\+100"),
    (lambda: sph.smoothing_length(X, 5e-324), r"^eta must be between 1e-100 and 1e\+100"),
    (lambda: sph.smoothing_length([0.0, 1e-200], 1.0), r"^eta does not fit these positions"),
    (
        lambda: sph.smoothing_length([1e6, 1e6 + 1e-7], 1.0),
        r"^eta is too small for the positions in x: eta = 1\.0",
    ),
    (lambda: sph.density([1e6, 1e6 + 1e-7], 1e-7), r"^h is too small .*\|x\| = 1e\+06"),
    (lambda: sph.density(X, 1e-12, at=[1e3]), r"^h is too small for the positions in x and at"),
    (lambda: sph.density(X, 0.1, at=[1e101]), r"^at must lie within \+-1e\+100"),
    (
        lambda: sph.find_neighbours([0.0, 1e13], 0.0, 0.5),
        r"^h is too small for the positions in x and x0",
    ),
    (lambda: sph.neighbour_counts([0.0, 1e13], 0.5), r"^h is too small for the positions in x:"),
    (lambda: sph.sweep_eta(X, [1e-310]), r"^eta must be between 1e-100"),
    (lambda: sph.density(X, 0.1, boundary="mirror", box=(0, 1e101)), r"^box must lie within"),
    (lambda: sph.adaptive_smoothing_lengths(X, m=np.r_[1e-300, np.ones(9)]), r"^m \(the starting"),
]

# class 2: values that are not plain floats
NOT_FLOATS = [
    (lambda: sph.density(X, 10**400), r"^h must be a finite number > 0, got 1000.*too large"),
    (lambda: sph.density([0.1, 10**400], 0.1), r"^x holds a number too large for a float"),
    (lambda: sph.uniform_positions(10**400), r"^n = 1000.* needs about 1e308\+ bytes of memory"),
    (lambda: sph.uniform_positions(2**63 - 1), r"^n = 9223372036854775807 needs about .* EB"),
    (lambda: sph.uniform_positions(2**62), r"^n = 4611686018427387904 needs about"),
    (lambda: sph.cubic_spline("a", 1.0), r"^r must be an array of real .*got 'a' \(a string\)"),
    (lambda: sph.cubic_spline(0.5 + 1j, 1.0), r"^r must be an array of real numbers.*complex"),
    (lambda: sph.cubic_spline([0.5, None], 1.0), r"^r must be an array of real numbers.*None"),
    (lambda: sph.M4.normalisation([1]), r"^dim must be one of 1, 2, 3 for kernel M4, got \[1\]"),
    (lambda: sph.M4(0.5, 1.0, dim=2.0), r"^dim must be one of 1, 2, 3 for kernel M4, got 2\.0"),
    (
        lambda: sph.density(X, 0.1, boundary=np.array(["open", "mirror"])),
        r"^boundary must be one of open, mirror, periodic, got array",
    ),
    (lambda: sph.density(X, 0.1, kernel=np.array([1, 2])), r"^kernel must be one of"),
    (lambda: sph.sweep_eta(X, "1.2"), r"^etas must be a number or a list of numbers, got '1\.2'"),
    (lambda: sph.sweep_eta(X, [[1.0]]), r"^etas must be a number or a list of numbers"),
    (lambda: sph.density(X + 1j, 0.1), r"^x must be an array of real numbers.*complex numbers"),
    (lambda: sph.density(X, 0.1 + 0j), r"^h must be a finite .*got \(0\.1\+0j\) \(complex\)"),
    (lambda: sph.density(X, np.complex128(0.1)), r"^h must be a finite number > 0.*complex"),
    (
        lambda: sph.density(np.ma.masked_array(X, mask=[1] + [0] * 9), 0.1),
        r"^x is a masked array with 1 masked value\(s\): fill or compress it first",
    ),
    (lambda: sph.density(X, "0.1"), r"^h must be a finite number > 0, got '0\.1' \(a string\)"),
    (lambda: sph.density(["0.1", "0.2"], 0.1), r"^x must be an array of real numbers.*strings"),
    (lambda: sph.density(X, 0.1, m="1"), r"^m must be an array of real numbers.*string"),
    (lambda: sph.density([True, False], 0.1), r"^x must be an array of real numbers.*booleans"),
    (lambda: sph.density(X, np.array([0.1])), r"^h must be a scalar or hold one value per"),
    (lambda: sph.density([[0.1], [0.2, 0.3]], 0.1), r"^x must be an array of real numbers"),
    (lambda: sph.jittered_positions(10, "0.1", 1), r"^amplitude must be a number in \[0, 0\.5\)"),
    (lambda: sph.density(X, 0.1, box="ab", boundary="mirror"), r"^box must be two numbers"),
]

# class 4: the argument the user typed is the one named
NAMES = [
    (lambda: sph.matched_eta("M6", 1.2, reference="M7"), r"^reference must be one of .*'M7'"),
    (lambda: sph.matched_eta("M7", 1.2), r"^kernel must be one of .*'M7'"),
    (lambda: sph.sweep_eta(X, [1e-310]), r"^eta must be"),
    (lambda: sph.density_bruteforce([-1e308, 0, 1e308], 0.12), r"^x must lie within"),
    (lambda: sph.density([-1e308, 0, 1e308], 0.12), r"^x must lie within"),
    (lambda: sph.edge_zone(X, np.ones(3)), r"^rho must hold one density per particle of x \(10\)"),
]

# class 8: newton_update and edge_zone check their input
CHECKED = [
    (lambda: sph.newton_update(0.0, 10.0, -50.0, eta=1.2), r"^h must be > 0 .*index 0: 0\.0"),
    (lambda: sph.newton_update(-1.0, 10.0, -50.0, eta=1.2), r"^h must be > 0 .*index 0: -1\.0"),
    (lambda: sph.newton_update(1.0, math.nan, -50.0, eta=1.2), r"^rho must be finite"),
    (lambda: sph.newton_update(1.0, -1.0, -50.0, eta=1.2), r"^rho must be >= 0"),
    (lambda: sph.newton_update(1.0, 1.0, math.inf, eta=1.2), r"^drho_dh must be finite"),
    (lambda: sph.newton_update(1.0, 1.0, -1.0, eta=0.0), r"^eta must be a finite number > 0"),
    (lambda: sph.newton_update(1.0, 1.0, -1.0, eta=1.2, m=-1.0), r"^m must be >= 0"),
    (
        lambda: sph.newton_update(np.ones(3), np.ones(2), -1.0, eta=1.2),
        r"^h, rho, drho_dh and m must",
    ),
    (lambda: sph.edge_zone(X, np.full(10, math.nan)), r"^rho must be finite"),
    (lambda: sph.edge_zone(X, -np.ones(10)), r"^rho must be >= 0"),
    (lambda: sph.edge_zone(X, np.r_[1e300, np.full(9, 1e-320)]), r"^rho spans too wide a range"),
    (lambda: sph.edge_zone(X, np.ones(10), tolerance=-1), r"^tolerance must be a finite"),
]

CASES += RANGE + NOT_FLOATS + NAMES + CHECKED


@pytest.mark.parametrize("call, message", CASES, ids=[m for _, m in CASES])
def test_bad_input_raises_a_clear_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_accepted_on_purpose():
    """The inputs the README accepts on purpose give finite, right answers."""
    rho = sph.density(X, 0.1)
    # a single eta is one eta; integer and unmasked masked-array positions are numbers
    assert sph.sweep_eta(X, 1.2).etas == (1.2,)
    assert sph.sweep_eta(X, np.float32(2.0)).etas == (2.0,)
    np.testing.assert_array_equal(sph.density(np.ma.masked_array(X), 0.1), rho)
    np.testing.assert_array_equal(sph.density(np.arange(10), 1.0), sph.density(X * 10, 1.0) / 1)
    # any finite separation: far beyond the support W is exactly 0, never NaN
    for kernel in sph.KERNELS.values():
        assert kernel(np.array([-1.79e308, 1e308]), 0.7).tolist() == [0.0, 0.0]
    # the ends of the accepted ranges still give finite densities: h = 1e-100 and 1e100
    tiny = sph.density(X * 1e-99, 1e-100)
    np.testing.assert_allclose(tiny, rho * 1e99, rtol=1e-12)
    huge = sph.density(X * 1e99, 1e98, m=1e100)
    np.testing.assert_allclose(huge, rho * 10, rtol=1e-12)
    assert (
        np.isfinite(sph.cubic_spline(0.0, 1e-100, dim=3)) and sph.cubic_spline(0, 1e100, dim=3) > 0
    )
    assert np.isfinite(sph.density(X * 1e-90, 1e-100 * np.ones(10), m=1e100)).all()
    # a subnormal position is a position; a zero mass is a mass
    assert np.isfinite(sph.density([5e-324, 0.5], 0.1)).all()
    assert np.all(sph.density(X, 0.1, m=0.0) == 0.0)


def test_one_far_outlier_within_range_gives_finite_wendland_densities():
    x = np.r_[X, 1e10]  # 1e11 h away: inside the resolution limit of 1e12 h
    rho = sph.density(x, 0.1, kernel="WendlandC2")
    assert np.isfinite(rho).all()
    np.testing.assert_allclose(rho[:10], sph.density(X, 0.1, kernel="WendlandC2"), rtol=1e-12)
