"""The exact Riemann solver against Toro's published star states and the jump relations."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sph_lib.riemann import exact_riemann, pressure_function, star_state

GAMMA = 1.4

# Toro (2009), Tables 4.1 and 4.3: the five standard tests, (p*, u*, rho*_L, rho*_R)
TORO_TESTS = [
    ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), ("0.30313", "0.92745", "0.42632", "0.26557")),
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), ("0.00189", "0.00000", "0.02185", "0.02185")),
    ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), ("460.894", "19.5975", "0.57506", "5.99924")),
    ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0), ("46.0950", "-6.19633", "5.99242", "0.57511")),
    (
        (5.99924, 19.5975, 460.894),
        (5.99242, -6.19633, 46.0950),
        ("1691.64", "8.68975", "14.2823", "31.0426"),
    ),
]


@pytest.mark.parametrize(("left", "right", "expected"), TORO_TESTS)
def test_star_states_match_toro(left, right, expected):
    sol = exact_riemann([0.0], 0.1, left, right, gamma=GAMMA)
    got = (sol.p_star, sol.v_star, sol.rho_star_left, sol.rho_star_right)
    for value, printed in zip(got, expected, strict=True):
        # agree with Toro's table to the last digit it prints (test 5's inputs are themselves
        # rounded to 6 figures, which moves u* by 2.4 units of its last digit: allow 3 there)
        unit = 10.0 ** -len(printed.split(".")[1])
        allowed = 3 * unit if left[0] > 5 else 0.5 * unit
        assert abs(value - float(printed)) <= allowed


def _rankine_hugoniot(rho_a, v_a, p_a, rho_b, v_b, p_b, s):
    """Mass, momentum and energy fluxes across a discontinuity moving at s: all zero."""

    def flux(rho, v, p):
        e = p / (GAMMA - 1) + 0.5 * rho * v * v
        return np.array([rho * (v - s), rho * v * (v - s) + p, e * (v - s) + p * v])

    return flux(rho_a, v_a, p_a) - flux(rho_b, v_b, p_b)


@pytest.mark.parametrize(("left", "right", "_"), TORO_TESTS)
def test_shocks_satisfy_rankine_hugoniot_and_rarefactions_are_isentropic(left, right, _):
    sol = exact_riemann([0.0], 1.0, left, right, gamma=GAMMA)
    for side, state, rho_star, wave in (
        ("left", left, sol.rho_star_left, sol.left_wave),
        ("right", right, sol.rho_star_right, sol.right_wave),
    ):
        rho, v, p = state
        if wave == "shock":
            s = sol.speeds[f"{side}_head"]
            jump = _rankine_hugoniot(rho, v, p, rho_star, sol.v_star, sol.p_star, s)
            scale = np.abs(_rankine_hugoniot(rho, v, p, 0, 0, 0, s)) + 1.0
            assert np.all(np.abs(jump) < 1e-10 * scale)
        else:
            # the entropy p / rho^gamma is unchanged through a rarefaction
            assert sol.p_star / rho_star**GAMMA == pytest.approx(p / rho**GAMMA, rel=1e-12)
            # and the Riemann invariant v +- 2c/(gamma-1) carried across it
            sign = 1.0 if side == "left" else -1.0
            c, c_star = math.sqrt(GAMMA * p / rho), math.sqrt(GAMMA * sol.p_star / rho_star)
            assert sol.v_star + sign * 2 * c_star / (GAMMA - 1) == pytest.approx(
                v + sign * 2 * c / (GAMMA - 1), rel=1e-12, abs=1e-12
            )


def test_sod_profile_is_continuous_through_the_fan_and_has_the_right_plateaus():
    x = np.linspace(-0.5, 0.5, 20001)
    sol = exact_riemann(x, 0.2, (1.0, 0.0, 1.0), (0.125, 0.0, 0.1), gamma=GAMMA)
    fan = (x > sol.speeds["left_head"] * 0.2) & (x < sol.speeds["left_tail"] * 0.2)
    assert fan.sum() > 1000
    # inside the fan everything is continuous (steps of one grid spacing are tiny)
    assert np.max(np.abs(np.diff(sol.rho[fan]))) < 1e-3
    # the fan joins the star state at its tail and the left state at its head
    assert sol.rho[fan][0] == pytest.approx(1.0, abs=2e-3)
    assert sol.rho[fan][-1] == pytest.approx(sol.rho_star_left, abs=2e-3)
    # pressure and velocity are continuous across the contact, density is not
    contact = np.searchsorted(x, sol.v_star * 0.2)
    assert sol.p[contact - 2] == pytest.approx(sol.p[contact + 2]) == pytest.approx(sol.p_star)
    assert sol.rho[contact - 2] - sol.rho[contact + 2] == pytest.approx(0.42632 - 0.26557, abs=1e-5)
    assert sol.left_wave == "rarefaction" and sol.right_wave == "shock"
    # the shock speed of Sod: 1.75216 (Toro)
    assert sol.speeds["right_head"] == pytest.approx(1.75216, abs=1e-5)


def test_time_zero_gives_the_initial_states_and_mirror_symmetry_holds():
    sol = exact_riemann([-0.1, 0.1], 0.0, (1.0, 0.0, 1.0), (0.125, 0.0, 0.1))
    assert sol.rho.tolist() == [1.0, 0.125] and sol.p.tolist() == [1.0, 0.1]
    x = np.linspace(-0.4, 0.4, 81)
    a = exact_riemann(x, 0.2, (1.0, 0.3, 1.0), (0.125, -0.1, 0.1))
    b = exact_riemann(-x, 0.2, (0.125, 0.1, 0.1), (1.0, -0.3, 1.0))
    assert np.allclose(a.rho, b.rho) and np.allclose(a.p, b.p) and np.allclose(a.v, -b.v)


def test_newton_derivative_matches_a_finite_difference():
    for p in (0.05, 0.3, 2.0):
        _, df = pressure_function(p, (1.0, 0.0, 1.0))
        step = 1e-6 * p
        numeric = (
            pressure_function(p + step, (1.0, 0.0, 1.0))[0]
            - pressure_function(p - step, (1.0, 0.0, 1.0))[0]
        ) / (2 * step)
        assert df == pytest.approx(numeric, rel=1e-6)


def test_near_vacuum_is_solved_and_vacuum_is_a_clear_error():
    # strong double rarefaction: the middle is almost empty but not quite
    star = star_state((1.0, -3.5, 0.4), (1.0, 3.5, 0.4))
    assert 0 < star.p_star < 1e-5 and star.v_star == pytest.approx(0.0, abs=1e-12)
    p, v, iterations = star  # unpacks too
    assert (p, v) == (star.p_star, star.v_star) and iterations >= 1
    sol = exact_riemann(np.linspace(-1, 1, 101), 0.1, (1.0, -3.5, 0.4), (1.0, 3.5, 0.4))
    assert np.all(np.isfinite(sol.rho)) and np.all(sol.rho > 0)
    # 2 (c_L + c_R) / (gamma - 1) = 7.48 < v_R - v_L = 10: vacuum
    with pytest.raises(ValueError, match=r"left, right: these states generate vacuum"):
        exact_riemann([0.0], 0.1, (1.0, -5.0, 0.4), (1.0, 5.0, 0.4))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(left=(0.0, 0.0, 1.0)), r"left density must be a finite number > 0, got rho = 0.0"),
        (
            dict(right=(0.125, 0.0, -0.1)),
            r"right pressure must be a finite number > 0, got p = -0.1",
        ),
        (dict(left=(1.0, math.nan, 1.0)), r"left velocity must be finite"),
        (dict(left=(1.0, 1.0)), r"left must be three numbers"),
        (dict(gamma=1.0), r"gamma must be > 1 for an ideal gas, got 1.0"),
        (dict(gamma=-2), r"gamma must be a finite number > 0"),
        (dict(t=-0.1), r"t must be a finite number >= 0, got -0.1"),
        (dict(x=[0.0, math.inf]), r"x must be finite"),
    ],
)
def test_bad_input_names_the_argument(kwargs, match):
    args = dict(x=[0.0], t=0.1, left=(1.0, 0.0, 1.0), right=(0.125, 0.0, 0.1), gamma=1.4)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        exact_riemann(**args)


def _state(log_rho, speed, log_p):
    return (10.0**log_rho, speed, 10.0**log_p)


_LOG = st.floats(-30.0, 30.0)
_SPEED = st.one_of(
    st.floats(-10.0, 10.0),
    st.builds(lambda s, e: s * 10.0**e, st.sampled_from([-1.0, 1.0]), st.floats(-30.0, 30.0)),
)


@settings(deadline=None)
@given(
    left=st.tuples(_LOG, _SPEED, _LOG),
    right=st.tuples(_LOG, _SPEED, _LOG),
    gamma=st.one_of(st.floats(1.0 + 2e-6, 10.0), st.sampled_from([1.0 + 2e-6, 5 / 3, 10.0])),
    t=st.floats(0.0, 10.0),
)
def test_every_accepted_state_gives_a_finite_positive_solution(left, right, gamma, t):
    """Over the whole accepted range (README, "Bad input and faults"): a finite, positive
    solution whose star pressure is a root of f, or the vacuum refusal naming left, right."""
    left, right = _state(*left), _state(*right)
    try:
        with np.errstate(over="raise", divide="raise", invalid="raise"):
            sol = exact_riemann(np.linspace(-1.0, 1.0, 41), t, left, right, gamma=gamma)
    except ValueError as error:
        assert str(error).startswith("left, right: these states"), str(error)
        return
    for field in (sol.rho, sol.v, sol.p):
        assert np.all(np.isfinite(field))
    assert np.all(sol.rho > 0) and np.all(sol.p > 0) and sol.p_star > 0
    f_l, df_l = pressure_function(sol.p_star, left, gamma=gamma)
    f_r, df_r = pressure_function(sol.p_star, right, gamma=gamma)
    # f(p*) = 0 to within what a relative change of 1e-9 in p* makes (or round-off of the terms)
    residual = abs(f_l + f_r + right[1] - left[1])
    rounding = 1e-12 * (abs(f_l) + abs(f_r) + abs(right[1]) + abs(left[1]))
    assert residual <= 1e-9 * (df_l + df_r) * sol.p_star + rounding


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(left=(1e31, 0.0, 1.0)), r"left density must be between 1e-30 and 1e\+30"),
        (dict(right=(0.125, 0.0, 1e-31)), r"right pressure must be between 1e-30 and 1e\+30"),
        (dict(left=(1.0, 2e30, 1.0)), r"left velocity must be within \+-1e\+30"),
        (dict(left=np.ma.masked_array([1.0, 0.0, 1.0], mask=[0, 1, 0])), r"left is a masked"),
        (dict(right=(0.125, 0.0, 0.1 + 0j)), r"right must be three numbers"),
        (dict(gamma=1.0 + 1e-9), r"gamma must be between 1 \+ 1e-06 and 10"),
        (dict(gamma=11.0), r"gamma must be between 1 \+ 1e-06 and 10"),
        (dict(t=1e101), r"t must be at most 1e\+100"),
        (dict(x0=1e101), r"x0 must be at most 1e\+100"),
        (dict(x=["a"]), r"x must be an array of real numbers"),
    ],
)
def test_states_outside_the_accepted_range_are_refused_by_name(kwargs, match):
    args = dict(x=[0.0], t=0.1, left=(1.0, 0.0, 1.0), right=(0.125, 0.0, 0.1), gamma=1.4)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        exact_riemann(**args)


def test_a_tiny_time_samples_the_initial_states_and_the_diaphragm():
    sol = exact_riemann([-0.1, 0.0, 0.1], 5e-324, (1.0, 0.0, 1.0), (0.125, 0.0, 0.1))
    assert sol.rho[0] == 1.0 and sol.rho[2] == 0.125 and np.all(np.isfinite(sol.v))


def test_options_after_the_states_are_keyword_only():
    with pytest.raises(TypeError):
        exact_riemann([0.0], 0.1, (1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 1.4)
    with pytest.raises(TypeError):
        star_state((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 1.4)
    with pytest.raises(TypeError):
        pressure_function(0.3, (1.0, 0.0, 1.0), 1.4)
