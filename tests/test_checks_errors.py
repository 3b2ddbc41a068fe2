"""The checks of lesson 13's exercises: the L1 error by particles and by volume."""

import numpy as np
import pytest

import sph_lib as sph
from sph_lib.course import checks
from sph_lib.course.checks import CheckFailed


def my_particle_l1(x, values, exact_values):
    inside = np.abs(x) < 0.4
    return float(np.mean(np.abs(values[inside] - exact_values[inside])))


def my_volume_l1(x, values, exact_values, rho, m):
    inside = np.abs(x) < 0.4
    volume = m / rho[inside]
    return float(np.sum(volume * np.abs(values[inside] - exact_values[inside])) / np.sum(volume))


@pytest.mark.parametrize(
    ("check", "answer"),
    [(checks.check_particle_l1, my_particle_l1), (checks.check_volume_l1, my_volume_l1)],
)
def test_the_lessons_solutions_pass(check, answer, capsys):
    check(answer)
    assert capsys.readouterr().out.startswith("Correct: ")


def test_particle_slips_are_named():
    def no_window(x, a, e):
        return float(np.mean(np.abs(a - e)))

    def no_abs(x, a, e):
        inside = np.abs(x) < 0.4
        return float(np.mean(a[inside] - e[inside]))

    def all_n(x, a, e):
        inside = np.abs(x) < 0.4
        return float(np.sum(np.abs(a[inside] - e[inside])) / x.size)

    for slip, named in (
        (no_window, "keep only"),
        (no_abs, r"\|A_a - A\(x_a\)\| before"),
        (all_n, "not by all N"),
    ):
        with pytest.raises(CheckFailed, match=named):
            checks.check_particle_l1(slip)


def test_volume_slips_are_named():
    def particle_mean(x, a, e, rho, m):
        return my_particle_l1(x, a, e)

    def density_weights(x, a, e, rho, m):
        inside = np.abs(x) < 0.4
        w = rho[inside] / m
        return float(np.sum(w * np.abs(a[inside] - e[inside])) / np.sum(w))

    def unnormalised(x, a, e, rho, m):
        inside = np.abs(x) < 0.4
        return float(np.sum(m / rho[inside] * np.abs(a[inside] - e[inside])))

    for slip, named in (
        (particle_mean, "weight each by its volume"),
        (density_weights, "not the density"),
        (unnormalised, "total volume"),
    ):
        with pytest.raises(CheckFailed, match=named):
            checks.check_volume_l1(slip)


def test_the_library_is_refused_and_a_stub_stays_not_implemented():
    def shortcut(x, a, e):
        return sph.l1_errors(sph.run_shock_tube((1, 0, 1), (0.125, 0, 0.1), n_left=80))["rho"]

    with pytest.raises(CheckFailed, match=r"l1_errors.*which does the exercise for you"):
        checks.check_particle_l1(shortcut)

    def stub(*_):
        raise NotImplementedError("Exercise: replace this line with your solution")

    with pytest.raises(NotImplementedError):
        checks.check_volume_l1(stub)


@pytest.mark.parametrize(
    ("wrong", "sentence"),
    [
        (lambda x, a, e: float(np.max(np.abs(a - e)[np.abs(x) < 0.4])), "the largest error"),
        (
            lambda x, a, e: float(np.sqrt(np.mean(((a - e)[np.abs(x) < 0.4]) ** 2))),
            "the rms error",
        ),
        (lambda x, a, e: float(np.mean(np.abs(a - e)[x < 0.4])), r"both ends: \|x_a\| < 0\.4"),
    ],
    ids=["max", "rms", "one-sided"],
)
def test_more_particle_l1_slips_are_named(wrong, sentence):
    with pytest.raises(CheckFailed, match=sentence):
        checks.check_particle_l1(wrong)


def test_a_volume_l1_over_every_particle_s_volume_is_named():
    def over_all(x, a, e, rho, m):
        inside = np.abs(x) < 0.4
        return float(np.sum((m / rho * np.abs(a - e))[inside]) / np.sum(m / rho))

    with pytest.raises(CheckFailed, match=r"sum of V_a over the window, not over every particle"):
        checks.check_volume_l1(over_all)
