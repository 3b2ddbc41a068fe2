"""The lesson-10 checks: the notebook's solutions pass, the usual slips get their sentence."""

import math

import numpy as np
import pytest

import sph_lib as sph
from sph_lib.course import checks
from sph_lib.course.checks import CheckFailed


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

    with pytest.raises(CheckFailed, match=r"\(rarefaction, p <= p_K\): check which branch"):
        checks.check_pressure_function(shock_everywhere)
    with pytest.raises(
        CheckFailed, match=r"\(shock, p > p_K\).*B_K = \(gamma-1\)/\(gamma\+1\) p_K"
    ):
        checks.check_pressure_function(b_without_p)


def test_star_pressure_slips():
    def no_velocity_jump(left, right, gamma):
        return my_star_pressure((left[0], 0.0, left[2]), (right[0], 0.0, right[2]), gamma)

    def one_step(left, right, gamma):
        return 0.5 * (left[2] + right[2])

    with pytest.raises(
        CheckFailed,
        match=r"for Toro's test 2; expected p\* = 0.00189387.*"
        r"velocity jump",
    ):
        checks.check_star_pressure(no_velocity_jump)
    with pytest.raises(
        CheckFailed, match=r"returned 0.55 for Toro's test 1; expected p\* = 0.30313"
    ):
        checks.check_star_pressure(one_step)


def test_acceleration_slips():
    def no_omega(i, x, rho, p, omega, h, m):
        return my_acceleration(i, x, rho, p, np.ones_like(omega), h, m)

    def one_h(i, x, rho, p, omega, h, m):
        return my_acceleration(i, x, rho, p, omega, np.full_like(h, h[i]), m)

    def wrong_sign(i, x, rho, p, omega, h, m):
        return -my_acceleration(i, x, rho, p, omega, h, m)

    for wrong in (no_omega, one_h, wrong_sign):
        with pytest.raises(CheckFailed, match=r"missing 1/Omega, one h for both kernel gradients"):
            checks.check_acceleration(wrong)


def test_time_step_slips():
    def sound_only(x, v, c, h, courant):
        return courant * float(np.min(h / c))

    def receding_too(x, v, c, h, courant):
        vsig = c.copy()
        for a in range(x.size):
            near = np.abs(x - x[a]) < 2 * h[a]
            vsig[a] = np.max(np.maximum(c[a], c[near]) + 2 * np.abs(v[a] - v[near]))
        return courant * float(np.min(h / vsig))

    with pytest.raises(CheckFailed, match=r"for particles at rest; expected"):
        checks.check_time_step(sound_only)
    with pytest.raises(CheckFailed, match=r"for moving particles; expected .*only approaching"):
        checks.check_time_step(receding_too)
