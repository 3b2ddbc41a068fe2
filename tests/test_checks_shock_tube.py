"""The lesson-11 checks: the notebook's solutions pass, the usual slips get their sentence."""

import math

import numpy as np
import pytest

import sph_lib as sph
from sph_lib import hydro, riemann
from sph_lib.course import checks
from sph_lib.course.checks import CheckFailed
from sph_lib.riemann import exact_riemann


def my_pressure_function(p, rho_k, p_k, gamma):
    c_k = math.sqrt(gamma * p_k / rho_k)
    if p > p_k:
        a_k = 2 / ((gamma + 1) * rho_k)
        b_k = (gamma - 1) / (gamma + 1) * p_k
        return (p - p_k) * math.sqrt(a_k / (p + b_k))
    return 2 * c_k / (gamma - 1) * ((p / p_k) ** ((gamma - 1) / (2 * gamma)) - 1)


def my_star_pressure(left, right, gamma):
    def side(p, rho_k, p_k):
        step = 1e-7 * p
        f = my_pressure_function(p, rho_k, p_k, gamma)
        df = (my_pressure_function(p + step, rho_k, p_k, gamma) - f) / step
        return f, df

    p = 0.5 * (left[2] + right[2])
    for _ in range(200):
        f_l, d_l = side(p, left[0], left[2])
        f_r, d_r = side(p, right[0], right[2])
        new = max(p - (f_l + f_r + right[1] - left[1]) / (d_l + d_r), 1e-3 * p)
        if abs(new - p) < 1e-12 * p:
            return new
        p = new
    return p


def my_acceleration(i, x, rho, p, omega, h, m):
    r = x[i] - x
    f_i = (2 / 3) / h[i] ** 2 * sph.M4.shape_derivative(np.abs(r) / h[i])
    f_j = (2 / 3) / h**2 * sph.M4.shape_derivative(np.abs(r) / h)
    terms = m * (p[i] / (omega[i] * rho[i] ** 2) * f_i + p / (omega * rho**2) * f_j)
    return -float(np.sum(terms * np.sign(r)))


def my_time_step(x, v, c, h, courant):
    vsig = c.copy()
    for a in range(x.size):
        for b in range(x.size):
            if b != a and abs(x[a] - x[b]) < 2 * h[a]:
                vr = (v[a] - v[b]) * np.sign(x[a] - x[b])
                vsig[a] = max(vsig[a], max(c[a], c[b]) + 2 * max(0.0, -vr))
    return courant * float(np.min(h / vsig))


RIGHT = [
    (checks.check_pressure_function, my_pressure_function),
    (checks.check_star_pressure, my_star_pressure),
    (checks.check_acceleration, my_acceleration),
    (checks.check_time_step, my_time_step),
]


@pytest.mark.parametrize(("check", "answer"), RIGHT, ids=lambda c: getattr(c, "__name__", ""))
def test_the_lessons_solutions_pass(check, answer, capsys):
    check(answer)
    out = capsys.readouterr().out
    assert out.startswith("Correct: ") and out.count("\n") == 1


@pytest.mark.parametrize(("check", "_"), RIGHT, ids=lambda c: getattr(c, "__name__", ""))
def test_a_stub_raises_not_implemented(check, _):
    def stub(*_):
        raise NotImplementedError("Exercise: replace this line with your solution")

    with pytest.raises(NotImplementedError):
        check(stub)


def test_pressure_function_slips():
    def shock_everywhere(p, rho_k, p_k, gamma):
        a_k, b_k = 2 / ((gamma + 1) * rho_k), (gamma - 1) / (gamma + 1) * p_k
        return (p - p_k) * math.sqrt(a_k / (p + b_k))

    def b_without_p(p, rho_k, p_k, gamma):
        if p > p_k:
            a_k, b_k = 2 / ((gamma + 1) * rho_k), (gamma - 1) / (gamma + 1)
            return (p - p_k) * math.sqrt(a_k / (p + b_k))
        return my_pressure_function(p, rho_k, p_k, gamma)

    with pytest.raises(CheckFailed, match=r"\(rarefaction, p <= p_K\): that is the other branch"):
        checks.check_pressure_function(shock_everywhere)
    with pytest.raises(
        CheckFailed, match=r"\(shock, p > p_K\).*B_K = \(gamma-1\)/\(gamma\+1\) p_K"
    ):
        checks.check_pressure_function(b_without_p)

    def flipped(p, rho_k, p_k, gamma, branch):
        value = my_pressure_function(p, rho_k, p_k, gamma)
        return -value if (p > p_k) == (branch == "shock") else value

    with pytest.raises(CheckFailed, match=r"\(shock, p > p_K\): the sign is flipped on this br"):
        checks.check_pressure_function(lambda *a: flipped(*a, "shock"))
    with pytest.raises(
        CheckFailed, match=r"\(rarefaction, p <= p_K\): the sign is flipped"
    ) as info:
        checks.check_pressure_function(lambda *a: flipped(*a, "rarefaction"))
    assert "A_K" not in str(info.value)
    with pytest.raises(CheckFailed, match=r"returned \[-2.85.*\], an array of shape \(1,\)"):
        checks.check_pressure_function(lambda *a: np.atleast_1d(my_pressure_function(*a)))


def test_star_pressure_slips():
    def no_velocity_jump(left, right, gamma):
        return my_star_pressure((left[0], 0.0, left[2]), (right[0], 0.0, right[2]), gamma)

    def one_step(left, right, gamma):
        return 0.5 * (left[2] + right[2])

    def minus_jump(left, right, gamma):
        return my_star_pressure(
            (left[0], -left[1], left[2]), (right[0], -right[1], right[2]), gamma
        )

    def single_step(left, right, gamma):
        p = 0.5 * (left[2] + right[2])
        step = 1e-7 * p

        def f(q):
            return (
                my_pressure_function(q, left[0], left[2], gamma)
                + my_pressure_function(q, right[0], right[2], gamma)
                + right[1]
                - left[1]
            )

        return max(p - f(p) / ((f(p + step) - f(p)) / step), 1e-3 * p)

    with pytest.raises(
        CheckFailed, match=r"Toro's test 2; .*the velocity jump v_R - v_L is missing"
    ):
        checks.check_star_pressure(no_velocity_jump)
    with pytest.raises(CheckFailed, match=r"returned 0.55 for Toro's test 1; .*starting guess"):
        checks.check_star_pressure(one_step)
    with pytest.raises(CheckFailed, match=r"the velocity jump has the wrong sign"):
        checks.check_star_pressure(minus_jump)
    with pytest.raises(CheckFailed, match=r"that is p after one Newton step"):
        checks.check_star_pressure(single_step)


def newton_without_floor(left, right, gamma, kernel=my_pressure_function):
    """The lesson's Newton loop with p let go to 0 or below (no max(..., 1e-3 p))."""

    def f(q):
        return (
            kernel(q, left[0], left[2], gamma)
            + kernel(q, right[0], right[2], gamma)
            + (right[1] - left[1])
        )

    p = 0.5 * (left[2] + right[2])
    for _ in range(200):
        new = p - f(p) / ((f(p + 1e-7 * p) - f(p)) / (1e-7 * p))
        if abs(new - p) < 1e-12 * abs(p):
            return new
        p = new
    return p


def numpy_pressure_function(p, rho_k, p_k, gamma):
    """Exercise 1 in numpy: a negative p gives NaN (numpy's power), not a complex number."""
    p = np.float64(p)
    if p > p_k:
        a_k, b_k = 2 / ((gamma + 1) * rho_k), (gamma - 1) / (gamma + 1) * p_k
        return (p - p_k) * np.sqrt(a_k / (p + b_k))
    return 2 * np.sqrt(gamma * p_k / rho_k) / (gamma - 1) * ((p / p_k) ** (0.2 / 1.4) - 1)


@pytest.mark.parametrize(
    ("kernel", "shown"),
    [
        (my_pressure_function, r"raised TypeError: .*"),  # Python: (-p) ** 0.14 is complex
        (numpy_pressure_function, r"returned nan; expected p\* = 0\.00189387\d*"),
    ],
)
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_star_pressure_let_go_negative_is_told_to_keep_p_positive(kernel, shown):
    with pytest.raises(
        CheckFailed,
        match=shown + r": a Newton step takes p below 0 in Toro's "
        r"test 2 \(p\* = 0\.0019 is small\): keep p > 0",
    ) as info:
        checks.check_star_pressure(
            lambda left, right, g: newton_without_floor(left, right, g, kernel)
        )
    assert "\n" not in str(info.value)


def acceleration(i, x, rho, p, omega, h, m, slip=""):
    r = x[i] - x
    power = 1 if slip == "1/h" else 2
    h_j = np.full_like(h, h[i]) if slip == "one h" else h
    f_i = (2 / 3) / h[i] ** power * sph.M4.shape_derivative(np.abs(r) / h[i])
    f_j = (2 / 3) / h_j**power * sph.M4.shape_derivative(np.abs(r) / h_j)
    om = np.ones_like(omega) if slip == "omega" else omega
    k = 1 if slip == "rho" else 2
    mass = 1.0 if slip == "mass" else m
    terms = mass * (p[i] / (om[i] * rho[i] ** k) * f_i + p / (om * rho**k) * f_j)
    if slip == "pairs":
        return -terms * np.sign(r)
    value = -float(np.sum(terms * np.sign(r)))
    return -value if slip == "sign" else value


@pytest.mark.parametrize(
    ("slip", "message"),
    [
        ("omega", r"the 1/Omega of the grad-h terms is missing"),
        ("one h", r"one h for both kernel gradients"),
        ("1/h", r"a 1/h is missing \(1/h instead of 1/h\^2\)"),
        ("sign", r"the sign is flipped"),
        ("rho", r"P/rho appears where P/rho\^2 belongs"),
        ("mass", r"the mass m_j is missing"),
        ("pairs", r"returned an array of shape \(\d+,\) \(shape .*\); expected one number"),
    ],
)
def test_acceleration_slips(slip, message):
    def my_acceleration(i, x, rho, p, omega, h, m):
        return acceleration(i, x, rho, p, omega, h, m, slip)

    with pytest.raises(CheckFailed, match=message) as info:
        checks.check_acceleration(my_acceleration)
    assert len(str(info.value)) < 400  # no 120 numbers dumped into the sentence


def test_the_by_hand_acceleration_passes(capsys):
    checks.check_acceleration(acceleration)
    assert capsys.readouterr().out.startswith("Correct: ")


def test_time_step_slips():
    def sound_only(x, v, c, h, courant):
        return courant * float(np.min(h / c))

    def receding_too(x, v, c, h, courant):
        vsig = c.copy()
        for a in range(x.size):
            near = np.abs(x - x[a]) < 2 * h[a]
            vsig[a] = np.max(np.maximum(c[a], c[near]) + 2 * np.abs(v[a] - v[near]))
        return courant * float(np.min(h / vsig))

    with pytest.raises(CheckFailed, match=r"for particles at rest; expected .*C min h_a / c_a"):
        checks.check_time_step(sound_only)
    with pytest.raises(CheckFailed, match=r"for moving particles; expected .*only approaching"):
        checks.check_time_step(receding_too)


def time_step(x, v, c, h, courant, slip=""):
    vsig = c.copy()
    reach = 1.0 if slip == "reach h" else 2.0
    for a in range(x.size):
        for b in range(x.size):
            if b != a and abs(x[a] - x[b]) < reach * h[a]:
                approach = (v[a] - v[b]) * np.sign(x[a] - x[b])
                term = {"abs": 2 * abs(approach), "beta 1": max(0.0, -approach), "none": 0.0}.get(
                    slip, 2 * max(0.0, -approach)
                )
                sound = c[a] if slip == "c_a only" else max(c[a], c[b])
                vsig[a] = max(vsig[a], sound + term)
    if slip == "global":
        return courant * float(np.min(h) / np.max(vsig))
    return (1.0 if slip == "no C" else courant) * float(np.min(h / vsig))


@pytest.mark.parametrize(
    ("slip", "message"),
    [
        ("none", r"the approach term 2 max\(0, -v_ab.r_ab\) is missing"),
        ("c_a only", r"at rest; .*also takes the neighbours' sound speeds"),  # at rest: c_a
        ("abs", r"counts receding pairs too"),
        ("beta 1", r"the factor beta = 2"),
        ("reach h", r"within 2 h_a, the kernel's support, not h_a"),
        ("global", r"that is C min\(h\) / max\(v_sig\)"),
        ("no C", r"the Courant factor C is missing"),
    ],
)
def test_time_step_slips_are_named_one_by_one(slip, message):
    def my_time_step(x, v, c, h, courant):
        return time_step(x, v, c, h, courant, slip)

    with pytest.raises(CheckFailed, match=message):
        checks.check_time_step(my_time_step)


@pytest.mark.parametrize(
    ("check", "shortcut", "named"),
    [
        (
            checks.check_pressure_function,
            lambda p, rho_k, p_k, gamma: riemann.pressure_function(p, (rho_k, 0.0, p_k), gamma)[0],
            "riemann.pressure_function",
        ),
        (
            checks.check_star_pressure,
            lambda left, right, gamma: exact_riemann([0.0], 1.0, left, right, gamma=gamma).p_star,
            "exact_riemann",
        ),
        (
            checks.check_star_pressure,
            lambda left, right, gamma: riemann.star_state(left, right, gamma=gamma).p_star,
            "riemann.star_state",
        ),
        (
            checks.check_time_step,
            lambda x, v, c, h, courant: hydro.courant_time_step(x, v, c, h, courant),
            "hydro.courant_time_step",
        ),
    ],
)
def test_library_shortcuts_are_refused(check, shortcut, named):
    with pytest.raises(CheckFailed, match=rf"uses {named}.*which does the exercise for you"):
        check(shortcut)
