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


@pytest.mark.parametrize("call, message", CASES, ids=[m for _, m in CASES])
def test_bad_input_raises_a_clear_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()
