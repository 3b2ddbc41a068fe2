"""Checks of lessons 05 and 06: right answers pass, the common slips are named."""

import math
import re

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


def open_sum(x, h, m=None):
    """Equation (1) by hand, unit masses unless m is given."""
    m = np.ones(len(x)) if m is None else m
    return sph.cubic_spline(x[:, None] - x[None, :], h) @ m


def loop_mirror_density(x, h):
    ghosts = [-xi for xi in x if xi < 2 * h] + [2 - xi for xi in x if xi > 1 - 2 * h]
    sources = list(x) + ghosts
    return [sum(float(sph.cubic_spline(xi - xj, h)) for xj in sources) for xi in x]


def loop_shepard(x, h, volumes):
    rho = []
    for i in range(len(x)):
        top = sum(float(sph.cubic_spline(x[i] - x[j], h)) for j in range(len(x)))
        bottom = sum(volumes[j] * float(sph.cubic_spline(x[i] - x[j], h)) for j in range(len(x)))
        rho.append(top / bottom)
    return np.array(rho)


RIGHT = [
    (checks.check_edge_deficit, edge_deficit),
    (checks.check_edge_deficit, lambda eta: 1 - (0.5 + 1 / (3 * eta))),  # via the ratio
    (checks.check_affected_count, affected_count),
    (checks.check_mirror_density, mirror_density),
    (checks.check_mirror_density, lambda x, h: list(mirror_density(x, h))),
    (checks.check_mirror_density, lambda x, h: loop_mirror_density(x, h)),
    (checks.check_shepard, shepard),
    (checks.check_shepard, loop_shepard),
    (checks.check_affected_count, lambda eta: np.int64(max(0, math.ceil(2 * eta - 1)))),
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
        (lambda eta: 0.5, r"returned 0.5; .* 0.16666667 .*the edge particle keeps its own term"),
        (
            lambda eta: 0.5 - 2 / (3 * eta),
            r"the whole self term Delta W\(0\) is taken off, but the edge particle keeps its own "
            r"term: only the terms k <= -1 are missing$",
        ),
        (
            lambda eta: 1 - 2 / (3 * eta),
            r"returned 0.33333333; .*: that takes off the neighbours on both sides, leaving the "
            r"self term alone; at the edge only one side, the terms k <= -1, is missing$",
        ),
        (lambda eta: 0.5 + 1 / (3 * eta), r"that is the ratio rho_0 / rho_mid, not the deficit"),
        (lambda eta: 0.5 - 1 / (2 * eta), r"the 2/3 is missing"),
        (lambda eta: 0.5 - 1 / (3 * eta) + 1 / (24 * eta**3), r"my_deficit\(1\) returned 0.208"),
        (lambda eta: "one sixth", r"returned the text 'one sixth'; return one number"),
        (lambda eta: -(0.5 - 1 / (3 * eta)), r"the sign is flipped: the deficit"),
        (lambda eta: 100 * (0.5 - 1 / (3 * eta)), r"that is in percent"),
        (lambda eta: np.array([0.5 - 1 / (3 * eta)]), r"shape \(1,\); return one number"),
    ],
)
def test_edge_deficit_slips(wrong, message):
    def my_deficit(eta):
        return wrong(eta)

    with pytest.raises(CheckFailed, match=message) as info:
        checks.check_edge_deficit(my_deficit)
    assert not ANSWERS.search(str(info.value)), "a slip's message gives the exercise's answer"


# the closed forms of 05's two exercises, as a message or a docstring could write them
ANSWERS = re.compile(
    r"1 ?/ ?2 - 1 ?/ ?\(? ?3 ?\*? ?eta|0\.5 - 1 ?/ ?\(3|\(1 - Delta W\(0\)\) ?/ ?2|"
    r"ceil\(2 ?\*? ?eta - 1\)|i \+ 1 < 2 ?eta"
)


def test_no_message_or_docstring_gives_the_answer_of_05():
    for check in (checks.check_edge_deficit, checks.check_affected_count):
        assert not ANSWERS.search(check.__doc__), check.__name__
    assert ANSWERS.search("0.5 - 1 / (3 * eta)") and ANSWERS.search("ceil(2 eta - 1)")


@pytest.mark.parametrize(
    ("wrong", "message"),
    [
        (lambda eta: math.ceil(2 * eta), r"my_count\(0.5\) returned 1; .* exactly 2h away"),
        (lambda eta: math.floor(2 * eta), r"my_count\(0.5\) returned 1; .*\(one too many"),
        (
            lambda eta: max(0, math.floor(2 * eta - 1)),
            r"my_count\(0.7\) .*\(one too few, rounded down: every particle whose nearest "
            r"missing site is closer than 2h feels the edge\)$",
        ),
        (lambda eta: 2 * eta - 1, r"my_count\(0.5\) returned 0.0, a float; .* return an int"),
        (lambda eta: max(0.0, np.ceil(2 * eta - 1)), r"returned 0.0, a float"),
        (lambda eta: None, r"returned None: the function needs a return statement"),
        (
            lambda eta: math.ceil(eta) - 1,
            r"that rule measures the reach in h: the kernel reaches 2h",
        ),
    ],
)
def test_affected_count_slips(wrong, message):
    def my_count(eta):
        return wrong(eta)

    with pytest.raises(CheckFailed, match=message) as info:
        checks.check_affected_count(my_count)
    assert not ANSWERS.search(str(info.value)), "a slip's message gives the exercise's answer"


def _sum_with(x, h, ghosts):
    sources = np.r_[x, ghosts]
    return np.sum(sph.cubic_spline(x[:, None] - sources[None, :], h), axis=1)


@pytest.mark.parametrize(
    ("wrong", "message"),
    [
        (lambda x, h: open_sum(x, h), r"no ghosts were added: that is the open sum"),
        (lambda x, h: _sum_with(x, h, -x[x < 2 * h]), r"ghosts only at x = 0"),
        (lambda x, h: _sum_with(x, h, 2 - x[x > 1 - 2 * h]), r"ghosts only at x = 1"),
        (
            lambda x, h: _sum_with(x, h, np.r_[-x[x < h], 2 - x[x > 1 - h]]),
            r"ghosts only for particles within h of a wall; the kernel reaches 2h",
        ),
        (
            lambda x, h: _sum_with(x, h, np.r_[x - 1, x + 1]),
            r"my_mirror\(<\d+ positions>, .*\): those are periodic copies",
        ),
        (
            lambda x, h: np.r_[mirror_density(x, h), np.zeros(np.count_nonzero(x < 2 * h))],
            r"returned an array of shape \(\d+,\); expected shape \(50,\).*one density per real",
        ),
        (
            lambda x, h: _sum_with(x, h, np.r_[-x[x < 2 * h], 1 - x[x > 1 - 2 * h]]),
            r"the ghosts at the wall x = 1 are at 1 - x_i; the image of x_i in x = 1 is 2 - x_i",
        ),
        (lambda x, h: _sum_with(x, h, 1 - x), r"ghosts at 1 - x_i reflect x_i in the middle"),
        (
            lambda x, h: mirror_density(np.sort(x), h),
            r"my_mirror\(<\d+ positions>.*in sorted order: return them in the order of x",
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
        (lambda x, h, v: open_sum(x, h) / open_sum(x, h), r"the denominator needs the"),
        (lambda x, h, v: open_sum(x, h, v) / open_sum(x, h), r"the fraction is upside down"),
        (lambda x, h, v: open_sum(x, h), r"that is the plain density of equation \(1\)"),
        (
            lambda x, h, v: shepard(x, h, 1 / open_sum(x, h)),
            r"the volumes argument was ignored",
        ),
        (lambda x, h, v: 2 * shepard(x, h, v), r"my_shepard\(<50 positions>"),
        (
            lambda x, h, v: open_sum(x, h) / (v * open_sum(x, h)),
            r"the volume is taken at i: the denominator is sum_j V_j W_ij",
        ),
        (lambda x, h, v: shepard(x, h, np.full_like(v, v.mean())), r"one mean volume"),
        (
            lambda x, h, v: (
                (open_sum(x, h) - sph.cubic_spline(0.0, h))
                / (open_sum(x, h, v) - v * sph.cubic_spline(0.0, h))
            ),
            r"the j = i term is missing from both sums",
        ),
        (lambda x, h, v: shepard(np.sort(x), h, v[np.argsort(x)]), r"in the order of x"),
    ],
)
def test_shepard_slips(wrong, message):
    def my_shepard(x, h, volumes):
        return wrong(np.asarray(x), h, np.asarray(volumes))

    with pytest.raises(CheckFailed, match=message):
        checks.check_shepard(my_shepard)


@pytest.mark.parametrize(
    ("check", "shortcut", "named"),
    [
        (
            checks.check_edge_deficit,
            lambda eta: (
                sph.edge_zone(
                    sph.uniform_positions(400),
                    sph.density(sph.uniform_positions(400), eta / 400),
                ).depth
            ),
            r"sph.edge_zone",
        ),
        (
            checks.check_affected_count,
            lambda eta: (
                sph.edge_zone(
                    sph.uniform_positions(200),
                    sph.density(sph.uniform_positions(200), eta / 200),
                ).affected
            ),
            r"sph.edge_zone",
        ),
        (
            checks.check_mirror_density,
            lambda x, h: sph.density(x, h, boundary="mirror"),
            r"sph.density",
        ),
        (
            checks.check_mirror_density,
            lambda x, h: open_sum(np.r_[x, sph.ghost_positions(x, 2 * h)], h)[: len(x)],
            r"sph.ghost_positions",
        ),
        (
            checks.check_shepard,
            lambda x, h, v: sph.shepard_density(x, h, volumes=v),
            r"sph.shepard_density",
        ),
    ],
)
def test_library_shortcuts_are_refused(check, shortcut, named):
    with pytest.raises(CheckFailed, match=rf"uses {named}.*which does the exercise for you"):
        check(shortcut)


def test_floor_division_is_named():
    def my_deficit(eta):
        return 0.5 - 1 // (3 * eta)

    with pytest.raises(CheckFailed, match=r"1//\(3\*eta\) is floor division"):
        checks.check_edge_deficit(my_deficit)
    with pytest.raises(CheckFailed, match=r"the edge particle keeps its own term"):
        checks.check_edge_deficit(lambda eta: 0.5)
