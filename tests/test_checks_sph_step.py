"""The capstone's checks (lessons 14, 15): a correct student SPH step matches the library to 1e-8,
and the usual slips (Omega left out, the viscosity's sign, drift before kick, ...) fail with
their sentence."""

import functools

import numpy as np
import pytest

import sph_lib as sph
from sph_lib.course import checks
from sph_lib.course.checks import CheckFailed

SIGMA = 2 / 3  # M4 in 1D


def student(slip=""):
    """A student's three functions, written as the exercise asks, or with one named slip."""

    def with_ghosts(x):
        return np.concatenate([x, -1.0 - x, 1.0 - x])

    def my_density(x, m, h, eta):
        xg = x if slip == "no ghosts" else with_ghosts(x)
        r = np.abs(x[:, None] - xg[None, :])
        h = np.array(h, dtype=float)
        for _ in range(0 if slip == "no iteration" else 100):
            q = r / h[:, None]
            w = sph.M4.shape(q)
            rho = m * SIGMA / h * w.sum(axis=1)
            drho_dh = -m * SIGMA / h**2 * (w + q * sph.M4.shape_derivative(q)).sum(axis=1)
            f = rho - eta * m / h
            new = np.clip(h - f / (drho_dh + eta * m / h**2), 0.8 * h, 1.2 * h)
            done = np.abs(new - h) < 1e-6 * h
            if done.all():
                break
            h = np.where(done, h, new)
        q = r / h[:, None]
        w = sph.M4.shape(q)
        rho = m * SIGMA / h * w.sum(axis=1)
        drho_dh = -m * SIGMA / h**2 * (w + q * sph.M4.shape_derivative(q)).sum(axis=1)
        omega = np.ones_like(h) if slip == "no omega" else 1 + h / rho * drho_dh
        return rho, h, omega

    def my_derivatives(x, v, u, m, h, alpha=1.0, beta=2.0, alpha_u=1.0):
        rho, h, omega = my_density(x, m, h, 1.2)
        p = 0.4 * rho * u
        c = np.sqrt(1.4 * p / rho)
        k = np.tile(np.arange(x.size), 3)  # the particle behind each ghost
        dx = x[:, None] - with_ghosts(x)[None, :]
        r, unit = np.abs(dx), np.sign(dx)
        v_b = np.concatenate([v, v, v] if slip == "ghost v" else [v, -v, -v])[None, :]
        h_a, h_b = h[:, None], h[k][None, :]
        f_a = SIGMA / h_a**2 * sph.M4.shape_derivative(r / h_a)
        f_b = SIGMA / h_b**2 * sph.M4.shape_derivative(r / h_b)
        vr = (v[:, None] - v_b) * unit
        approach = np.minimum(vr, 0.0)
        sign = -1.0 if slip == "viscosity sign" else 1.0
        q_a = -0.5 * sign * rho[:, None] * (alpha * c[:, None] + beta * np.abs(vr)) * approach
        q_b = -0.5 * sign * rho[k][None, :] * (alpha * c[k][None, :] + beta * np.abs(vr)) * approach
        g_a = (p[:, None] + q_a) * f_a / (omega[:, None] * rho[:, None] ** 2)
        g_b = (p[k][None, :] + q_b) * f_b / (omega[k][None, :] * rho[k][None, :] ** 2)
        dvdt = -m * np.sum((g_a + g_b) * unit, axis=1)
        dudt = m * np.sum(g_a * vr, axis=1)
        vsig_u = np.sqrt(
            np.abs(p[:, None] - p[k][None, :]) / (0.5 * (rho[:, None] + rho[k][None, :]))
        )
        mean_f = 0.5 * (
            f_a / (omega[:, None] * rho[:, None]) + f_b / (omega[k][None, :] * rho[k][None, :])
        )
        heat = m * alpha_u * vsig_u * (u[:, None] - u[k][None, :]) * mean_f
        dudt = dudt + (-1.0 if slip == "conductivity sign" else 1.0) * heat.sum(axis=1)
        pair = np.maximum(c[:, None], c[k][None, :]) + 2 * np.maximum(0.0, -vr)
        vsig = np.maximum(c, np.where(r <= 2 * h_a, pair, 0.0).max(axis=1))
        dt = 0.3 * float(np.min(h / vsig))
        if slip != "no force limit":
            with np.errstate(divide="ignore"):
                dt = min(dt, 0.25 * float(np.min(np.sqrt(h / np.abs(dvdt)))))
        return rho, h, dvdt, dudt, dt

    def my_run(x, v, u, m, h, t_end):
        rho, h, dvdt, dudt, dt = my_derivatives(x, v, u, m, h)
        t, steps = 0.0, 0
        while t < t_end:
            last = t + dt >= t_end * (1 - 1e-12) or t_end - (t + dt) < 1e-3 * dt
            if last:
                dt = t_end - t
            if slip == "drift first":
                x = x + dt * v
                rho, h, dvdt, dudt, dt_new = my_derivatives(x, v, u, m, h)
                v, u = v + dt * dvdt, u + dt * dudt
            else:
                v_half, u_half = v + 0.5 * dt * dvdt, u + 0.5 * dt * dudt
                x = x + dt * v_half
                if slip == "no predictor":
                    v_pred, u_pred = v_half, u_half
                else:
                    v_pred, u_pred = v_half + 0.5 * dt * dvdt, u_half + 0.5 * dt * dudt
                rho, h, dvdt, dudt, dt_new = my_derivatives(x, v_pred, u_pred, m, h)
                v, u = v_half + 0.5 * dt * dvdt, u_half + 0.5 * dt * dudt
            t = t_end if last else t + dt
            steps += 1
            dt = dt_new
        return x, v, rho, u, steps

    return my_density, my_derivatives, my_run


def student_step(my_derivatives, slip=""):
    """Lesson 15's my_step, calling the my_derivatives given, or with one named slip."""

    def my_step(x, v, u, m, h, dvdt, dudt, dt):
        if slip == "old rates":
            v_new, u_new = v + dt * dvdt, u + dt * dudt
            x = x + dt * (v + 0.5 * dt * dvdt)
            rho, h, dvdt, dudt, dt_next = my_derivatives(x, v_new, u_new, m, h, 1.0, 2.0, 1.0)
            return x, v_new, u_new, rho, h, dvdt, dudt, dt_next
        v_half, u_half = v + 0.5 * dt * dvdt, u + 0.5 * dt * dudt
        x = x + (dt * v if slip == "drift with old v" else dt * v_half)
        v_pred, u_pred = v_half + 0.5 * dt * dvdt, u_half + 0.5 * dt * dudt
        if slip == "no prediction":
            v_pred, u_pred = v_half, u_half
        rho, h, dvdt, dudt, dt_next = my_derivatives(x, v_pred, u_pred, m, h, 1.0, 2.0, 1.0)
        v, u = v_half + 0.5 * dt * dvdt, u_half + 0.5 * dt * dudt
        return x, v, u, rho, h, dvdt, dudt, dt_next

    return my_step


def sod_start():
    """The Sod tube at t = 0 as the exercise builds it: 100 + 12 particles, h = 1.2 spacings."""
    dx_l, dx_r = 0.5 / 100, 0.5 / 12
    x = np.concatenate([-0.5 + (np.arange(100) + 0.5) * dx_l, (np.arange(12) + 0.5) * dx_r])
    u = np.where(x < 0, 1.0 / (0.4 * 1.0), 0.1 / (0.4 * 0.125))
    return x, np.zeros(x.size), u, 0.005, 1.2 * np.where(x < 0, dx_l, dx_r)


@functools.cache
def correct():
    return student()


def test_a_correct_density_passes(capsys):
    checks.check_sph_density(correct()[0])
    assert capsys.readouterr().out.startswith("Correct: your density, h and Omega match")


def test_a_correct_derivatives_passes(capsys):
    checks.check_sph_derivatives(correct()[1])
    assert capsys.readouterr().out.startswith("Correct: your dv/dt, du/dt and dt match")


def test_a_correct_run_matches_the_library_to_about_1e_8(capsys):
    x0, v0, u0, m, h0 = sod_start()
    x, v, rho, u, steps = correct()[2](x0, v0, u0, m, h0, 0.2)
    run = sph.run_shock_tube(n_left=100, t_end=0.2)
    order = np.argsort(x)
    assert steps == run.steps == 146
    for mine, library in ((x, run.x), (v, run.v), (rho, run.rho), (u, run.u)):
        assert np.max(np.abs(mine[order] - library)) < 3e-8 * np.max(np.abs(library))
    checks.check_sph_run(correct()[2])
    out = capsys.readouterr().out
    assert out.startswith("Correct: your SPH run matches the library's in all 146 steps")
    errors = sph.l1_errors(run)
    assert f"rho {errors['rho']:.5f} (library {errors['rho']:.5f})" in out


@pytest.mark.parametrize(
    ("slip", "sentence"),
    [
        ("no iteration", "h came back as it went in"),
        ("no ghosts", "only the particles near a wall are off: add the mirror ghosts"),
        ("no omega", "Omega is 1 everywhere"),
    ],
)
def test_density_slips_are_named(slip, sentence):
    with pytest.raises(CheckFailed, match=sentence):
        checks.check_sph_density(student(slip)[0])


@pytest.mark.parametrize(
    ("slip", "sentence"),
    [
        ("no omega", r"alpha_u=0\), dvdt.*my_density does not pass .*Omega is 1 everywhere"),
        ("ghost v", "only the particles near a wall are off: every ghost carries"),
        ("viscosity sign", "the viscosity has the wrong sign"),
        ("conductivity sign", "the conductivity has the wrong sign"),
    ],
)
def test_derivative_slips_are_named(slip, sentence):
    with pytest.raises(CheckFailed, match=sentence):
        checks.check_sph_derivatives(student(slip)[1])


@pytest.mark.parametrize(
    ("slip", "sentence"),
    [
        ("drift first", "x did not move in the first step: drift with the kicked v"),
        ("no predictor", "in the first step, v and u were not predicted"),
        ("viscosity sign", "each step is: kick v and u by dt/2"),
    ],
)
def test_run_slips_fail(slip, sentence):
    with pytest.raises(CheckFailed, match=sentence):
        checks.check_sph_run(student(slip)[2])


def test_the_library_step_is_refused():
    from sph_lib import hydro

    def my_run(x, v, u, m, h, t_end):
        run = hydro.run_shock_tube(n_left=100, t_end=t_end)
        return run.x, run.v, run.rho, run.u, run.steps

    with pytest.raises(CheckFailed, match=r"uses hydro\.run_shock_tube"):
        checks.check_sph_run(my_run)


def test_a_correct_step_passes_and_names_a_stand_in(capsys):
    checks.check_sph_update(student_step(correct()[1]))
    assert capsys.readouterr().out == (
        "Correct: your kick-drift-kick step matches the library's first step of the Sod tube "
        "(x, v, u and rho to 1e-08).\n"
    )
    from sph_lib.course.checks.sph_step import library_derivatives

    checks.check_sph_update(student_step(library_derivatives))
    assert "with the library's stand-in for my_derivatives" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("slip", "sentence"),
    [
        ("drift with old v", "x did not move|drift with the kicked v|each step is"),
        ("old rates", "the last half kick takes the new"),
        ("no prediction", "v and u were not predicted"),
    ],
)
def test_step_slips_are_named(slip, sentence):
    with pytest.raises(CheckFailed, match=sentence):
        checks.check_sph_update(student_step(correct()[1], slip))


def test_a_missing_force_limit_is_named():
    with pytest.raises(CheckFailed, match=r"ten times the left pressure gave dt = .*force limit"):
        checks.check_sph_derivatives(student("no force limit")[1])


def test_a_density_iterated_past_the_stopping_rule_is_told_so():
    def my_density(x, m, h, eta):
        r = np.abs(x[:, None] - np.concatenate([x, -1 - x, 1 - x])[None, :])
        h = np.array(h, dtype=float)
        for _ in range(200):  # every particle to 1e-13, not the exercise's 1e-6 freeze
            q = r / h[:, None]
            w = sph.M4.shape(q)
            rho = m * SIGMA / h * w.sum(axis=1)
            drho_dh = -m * SIGMA / h**2 * (w + q * sph.M4.shape_derivative(q)).sum(axis=1)
            new = np.clip(h - (rho - eta * m / h) / (drho_dh + eta * m / h**2), 0.8 * h, 1.2 * h)
            if np.all(np.abs(new - h) < 1e-13 * h):
                break
            h = new
        q = r / h[:, None]
        w = sph.M4.shape(q)
        rho = m * SIGMA / h * w.sum(axis=1)
        drho_dh = -m * SIGMA / h**2 * (w + q * sph.M4.shape_derivative(q)).sum(axis=1)
        return rho, h, 1 + h / rho * drho_dh

    with pytest.raises(CheckFailed, match=r"not the same stopping point: .*\(rule 4\)"):
        checks.check_sph_density(my_density)


def test_rates_on_a_wrong_density_point_back_to_exercise_1():
    derivatives = student("no ghosts")[1]
    with pytest.raises(CheckFailed, match=r"your my_density does not pass Exercise 1's check yet"):
        checks.check_sph_derivatives(derivatives)
