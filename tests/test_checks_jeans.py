"""Checks of lesson 16: right answers pass, the common slips are named, shortcuts refused."""

import math

import numpy as np
import pytest

import sph_lib as sph
from sph_lib.course import checks
from sph_lib.course.checks import CheckFailed


def sheet_gravity(x, m, G, L):  # exercise 1: the cumulative mass, half of m_i included
    order = np.argsort(x)
    left = np.empty_like(x)
    left[order] = np.cumsum(m[order]) - 0.5 * m[order]
    total = m.sum()
    centre = np.dot(m, x) / total
    return -4 * np.pi * G * (left - total / L * (x - centre) - total / 2)


def growth_rate(times, x, k, window):  # exercise 2
    delta = 2 / x.shape[1] * np.cos(k * x).sum(axis=1)
    inside = (times >= window[0]) & (times <= window[1])
    return np.polyfit(times[inside], np.log(np.abs(delta[inside])), 1)[0]


def step(x, v, m, G, L, dt):  # exercise 3: kick, drift, kick
    v_half = v + 0.5 * dt * sheet_gravity(x, m, G, L)
    x = np.mod(x + dt * v_half, L)
    return x, v_half + 0.5 * dt * sheet_gravity(x, m, G, L)


def test_right_answers_pass(capsys):
    checks.check_sheet_gravity(sheet_gravity)
    checks.check_growth_fit(growth_rate)
    checks.check_gravity_step(step)
    out = capsys.readouterr().out
    assert out.count("Correct:") == 3


def _fails(check, function, words):
    with pytest.raises(CheckFailed) as caught:
        check(function)
    assert words in str(caught.value), str(caught.value)


def test_sheet_gravity_slips_are_named():
    def no_half(x, m, G, L):
        return sheet_gravity(x, m, G, L) + 2 * np.pi * G * m

    def isolated(x, m, G, L):
        order = np.argsort(x)
        left = np.empty_like(x)
        left[order] = np.cumsum(m[order]) - m[order]
        return 2 * np.pi * G * (m.sum() - left - m - left)

    def no_centre(x, m, G, L):
        return sheet_gravity(x, m, G, L) + 4 * np.pi * G * m.sum() / L * np.dot(m, x) / m.sum()

    _fails(checks.check_sheet_gravity, no_half, "m_i itself is left out")
    _fails(checks.check_sheet_gravity, isolated, "mean\ndensity".replace("\n", " "))
    _fails(checks.check_sheet_gravity, no_centre, "x_cm is left out")
    # G ignored (the G = 1 answer): named as such, not as a factor of 2 (one case has G = 0.5)
    _fails(
        checks.check_sheet_gravity, lambda x, m, G, L: sheet_gravity(x, m, 1.0, L), "G is not used"
    )
    _fails(checks.check_sheet_gravity, lambda x, m, G, L: -sheet_gravity(x, m, G, L), "sign")
    _fails(
        checks.check_sheet_gravity,
        lambda x, m, G, L: 0.5 * sheet_gravity(x, m, G, L),
        "2 pi G where 4 pi G",
    )


def test_sheet_gravity_refuses_the_library():
    def shortcut(x, m, G, L):
        return sph.self_gravity(x, m=m, G=G, box=(0.0, L))

    _fails(checks.check_sheet_gravity, shortcut, "sph.self_gravity")


def test_growth_fit_slips_are_named():
    def everywhere(times, x, k, window):
        return growth_rate(times, x, k, (times[0], times[-1]))

    def log10(times, x, k, window):
        return growth_rate(times, x, k, window) / math.log(10)

    def shortcut(times, x, k, window):
        delta = 2 / x.shape[1] * np.cos(k * x).sum(axis=1)
        return sph.hydro.fit_growth_rate(times, delta, window)

    _fails(checks.check_growth_fit, everywhere, "fit over all times")
    _fails(checks.check_growth_fit, log10, "log10")
    _fails(checks.check_growth_fit, lambda t, x, k, w: 1 / growth_rate(t, x, k, w), "1/gamma")
    _fails(checks.check_growth_fit, shortcut, "fit_growth_rate")

    def no_abs(times, x, k, window):
        delta = 2 / x.shape[1] * np.cos(k * x).sum(axis=1)
        inside = (times >= window[0]) & (times <= window[1])
        with np.errstate(invalid="ignore"):
            return np.polyfit(times[inside], np.log(delta[inside]), 1)[0]

    _fails(checks.check_growth_fit, no_abs, "its absolute value")


def test_gravity_step_slips_are_named():
    def drift_first(x, v, m, G, L, dt):
        x_half = x + 0.5 * dt * v
        v = v + dt * sheet_gravity(np.mod(x_half, L), m, G, L)
        return np.mod(x_half + 0.5 * dt * v, L), v

    def no_wrap(x, v, m, G, L, dt):
        v_half = v + 0.5 * dt * sheet_gravity(x, m, G, L)
        x = x + dt * v_half
        return x, v_half + 0.5 * dt * sheet_gravity(np.mod(x, L), m, G, L)

    def old_kick(x, v, m, G, L, dt):
        a = sheet_gravity(x, m, G, L)
        v_half = v + 0.5 * dt * a
        return np.mod(x + dt * v_half, L), v_half + 0.5 * dt * a

    _fails(checks.check_gravity_step, drift_first, "drift before kick")
    _fails(checks.check_gravity_step, no_wrap, "not wrapped")
    _fails(checks.check_gravity_step, old_kick, "old positions")


def test_gravity_step_allows_the_library_gravity(capsys):
    def with_library(x, v, m, G, L, dt):
        v_half = v + 0.5 * dt * sph.self_gravity(x, m=m, G=G, box=(0.0, L))
        x = np.mod(x + dt * v_half, L)
        return x, v_half + 0.5 * dt * sph.self_gravity(x, m=m, G=G, box=(0.0, L))

    checks.check_gravity_step(with_library)
    assert "Correct:" in capsys.readouterr().out


def test_stub_raises_not_implemented():
    def stub(x, m, G, L):
        raise NotImplementedError("write it")

    with pytest.raises(NotImplementedError, match="write stub first"):
        checks.check_sheet_gravity(stub)


def test_gravity_step_sign_and_order_are_named():
    def minus_g(x, v, m, G, L, dt):
        return step(x, v, m, -G, L, dt)

    _fails(checks.check_gravity_step, minus_g, "the kicks go the wrong way")
    _fails(checks.check_gravity_step, lambda *a: step(*a)[::-1], "returned (v, x)")
