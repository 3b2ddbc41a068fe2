"""Checks of lessons 05 and 06: right answers pass, the common slips are named."""

import math

import numpy as np
import pytest

import sph_lib as sph
from sph_lib.course import checks
from sph_lib.course.checks import CheckFailed


def edge_deficit(eta):  # 05, exercise 1: half the kernel minus half the self term's share
    return 0.5 - 1 / (3 * eta)


def affected_count(eta):  # 05, exercise 2
    return max(0, math.ceil(2 * eta - 1))


def mirror_density(x, h):  # 06, exercise 1: the ghosts fed into a hand-written sum
    x = np.asarray(x, dtype=float)
    ghosts = np.r_[-x[x < 2 * h], 2 - x[x > 1 - 2 * h]]
    sources = np.r_[x, ghosts]
    return np.array([np.sum(sph.cubic_spline(xi - sources, h)) for xi in x])


def shepard(x, h, volumes):  # 06, exercise 2, by hand
    weights = sph.cubic_spline(np.subtract.outer(x, x), h)
    return weights.sum(axis=1) / (weights @ volumes)


RIGHT = [
    (checks.check_edge_deficit, edge_deficit),
    (checks.check_edge_deficit, lambda eta: 1 - (0.5 + 1 / (3 * eta))),  # via the ratio
    (checks.check_affected_count, affected_count),
    (checks.check_mirror_density, mirror_density),
    (checks.check_mirror_density, lambda x, h: list(sph.density(x, h, boundary="mirror"))),
    (checks.check_shepard, shepard),
    (checks.check_shepard, lambda x, h, v: sph.shepard_density(x, h, volumes=v)),
]


@pytest.mark.parametrize(("check", "answer"), RIGHT)
def test_right_answers_pass(check, answer, capsys):
    check(answer)
    out = capsys.readouterr().out
    assert out.startswith("Correct: ") and out.count("\n") == 1


@pytest.mark.parametrize(
    "check",
    [
        checks.check_edge_deficit,
        checks.check_affected_count,
        checks.check_mirror_density,
        checks.check_shepard,
    ],
)
def test_a_stub_raises_not_implemented(check):
    def stub(*_):
        raise NotImplementedError("Exercise: replace this line with your solution")

    with pytest.raises(NotImplementedError, match="replace this line"):
        check(stub)


@pytest.mark.parametrize(
    ("wrong", "message"),
    [
        (lambda eta: 0.5, r"returned 0.5; .* 0.1666666667 .*the edge particle's own term W\(0\)"),
        (lambda eta: 0.5 - 2 / (3 * eta), r"you subtracted the whole self term"),
        (lambda eta: 0.5 + 1 / (3 * eta), r"that is the ratio rho_0 / rho_mid, not the deficit"),
        (lambda eta: 0.5 - 1 / (2 * eta), r"the 2/3 is missing"),
        (lambda eta: 0.5 - 1 / (3 * eta) + 1 / (24 * eta**3), r"my_deficit\(1\) returned 0.208"),
        (lambda eta: "one sixth", r"returned 'one sixth'; the measured deficit at eta = 1"),
    ],
)
def test_edge_deficit_slips(wrong, message):
    def my_deficit(eta):
        return wrong(eta)

    with pytest.raises(CheckFailed, match=message):
        checks.check_edge_deficit(my_deficit)


@pytest.mark.parametrize(
    ("wrong", "message"),
    [
        (lambda eta: math.ceil(2 * eta), r"my_count\(0.5\) returned 1; .* exactly 2h away"),
        (lambda eta: math.floor(2 * eta), r"my_count\(0.5\) returned 1; .*\(one too many"),
        (lambda eta: max(0, math.floor(2 * eta - 1)), r"my_count\(0.7\) .*\(rounded down"),
        (lambda eta: 2 * eta - 1, r"my_count\(0.7\) returned 0.4; at eta = 0.7, 1 particle"),
    ],
)
def test_affected_count_slips(wrong, message):
    def my_count(eta):
        return wrong(eta)

    with pytest.raises(CheckFailed, match=message):
        checks.check_affected_count(my_count)


def _sum_with(x, h, ghosts):
    sources = np.r_[x, ghosts]
    return np.sum(sph.cubic_spline(x[:, None] - sources[None, :], h), axis=1)


@pytest.mark.parametrize(
    ("wrong", "message"),
    [
        (lambda x, h: sph.density(x, h), r"no ghosts were added: that is the open sum"),
        (lambda x, h: _sum_with(x, h, -x[x < 2 * h]), r"ghosts only at x = 0"),
        (lambda x, h: _sum_with(x, h, 2 - x[x > 1 - 2 * h]), r"ghosts only at x = 1"),
        (
            lambda x, h: _sum_with(x, h, np.r_[-x[x < h], 2 - x[x > 1 - h]]),
            r"ghosts only for particles within h of a wall; the kernel reaches 2h",
        ),
        (
            lambda x, h: sph.density(x, h, boundary="periodic"),
            r"my_mirror\(<\d+ positions>, .*\): those are periodic copies",
        ),
        (
            lambda x, h: np.r_[
                sph.density(x, h, boundary="mirror"), np.zeros(np.count_nonzero(x < 2 * h))
            ],
            r"returned \d+ densities; expected 50, one per real particle",
        ),
        (  # a mirror at x = 1 written as 1 - x_i: none of the named slips, the value is shown
            lambda x, h: _sum_with(x, h, np.r_[-x[x < 2 * h], 1 - x[x > 1 - 2 * h]]),
            r"my_mirror\(<50 positions>, 0.024\): .*expected",
        ),
    ],
)
def test_mirror_density_slips(wrong, message):
    def my_mirror(x, h):
        return wrong(np.asarray(x), h)

    with pytest.raises(CheckFailed, match=message):
        checks.check_mirror_density(my_mirror)


@pytest.mark.parametrize(
    ("wrong", "message"),
    [
        (lambda x, h, v: sph.density(x, h) / sph.density(x, h), r"the denominator needs the"),
        (lambda x, h, v: sph.density(x, h, v) / sph.density(x, h), r"the fraction is upside down"),
        (lambda x, h, v: sph.density(x, h), r"that is the plain density of equation \(1\)"),
        (lambda x, h, v: sph.shepard_density(x, h), r"the volumes argument was ignored"),
        (lambda x, h, v: 2 * sph.shepard_density(x, h, volumes=v), r"my_shepard\(<50 positions>"),
    ],
)
def test_shepard_slips(wrong, message):
    def my_shepard(x, h, volumes):
        return wrong(np.asarray(x), h, np.asarray(volumes))

    with pytest.raises(CheckFailed, match=message):
        checks.check_shepard(my_shepard)
