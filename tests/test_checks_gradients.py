"""The checks of lesson 11 (gradients and convergence): the students' own sums pass, the
common slips are named."""

import numpy as np
import pytest

import sph_lib as sph
from sph_lib import M4
from sph_lib.course import checks
from sph_lib.course.checks import CheckFailed


def pair_matrices(x, h):
    """W_ij and dW_ij/dx_i for every pair, written out as a student would."""
    r = x[:, None] - x[None, :]
    return M4(r, h), M4.normalisation(1) / h**2 * M4.shape_derivative(np.abs(r) / h) * np.sign(r)


def student_gradient(x, h, A, m, rho):
    _, dW = pair_matrices(x, h)
    return np.array([np.sum(m / rho * (A - A[i]) * dW[i]) for i in range(x.size)])


def student_order(n, errors):
    slope, _ = np.polyfit(np.log(n), np.log(errors), 1)
    return -slope


def assert_passes(check, answer, capsys):
    check(answer)
    out = capsys.readouterr().out
    assert out.startswith("Correct: ") and out.count("\n") == 1


def test_right_answers_pass(capsys):
    assert_passes(checks.check_difference_gradient, student_gradient, capsys)
    assert_passes(checks.check_convergence_order, student_order, capsys)


def test_a_stub_raises_its_own_error():
    def stub(*args):
        raise NotImplementedError("write the sum")

    for check in (checks.check_difference_gradient, checks.check_gradient_order):
        with pytest.raises(NotImplementedError):
            check(stub)


def test_the_library_gradient_is_refused():
    def shortcut(x, h, A, m, rho):
        return sph.gradient(x, h, A, m=m, rho=rho, form="difference")

    with pytest.raises(CheckFailed, match=r"uses sph\.gradient.*which does the exercise for you"):
        checks.check_difference_gradient(shortcut)


@pytest.mark.parametrize(
    ("wrong", "hint"),
    [
        (lambda *args: -student_gradient(*args), "the sign is flipped"),
        (
            lambda x, h, A, m, rho: pair_matrices(x, h)[1] @ (m / rho * A),
            "A_i is not subtracted",
        ),
        (lambda x, h, A, m, rho: h * student_gradient(x, h, A, m, rho), "a factor 1/h is missing"),
        (lambda *args: "slope", "returned the text 'slope'; return numbers, not a string"),
        (lambda *args: student_gradient(*args)[:, None], r"shape \(\d+, 1\); expected a 1-D array"),
    ],
)
def test_gradient_slips_are_named(wrong, hint):
    with pytest.raises(CheckFailed, match=hint):
        checks.check_difference_gradient(wrong)


@pytest.mark.parametrize(
    ("wrong", "hint"),
    [
        (lambda n, e: -student_order(n, e), "the order is minus the slope"),
        (
            lambda n, e: -np.log(e[-1] / e[0]) / np.log(n[-1] / n[0]),
            "uses only the first and last points",
        ),
        (lambda n, e: [2.0], r"an array of shape \(1,\); return one number"),
        (lambda n, e: np.float64(2.0), r"returned 2; expected 1.69"),
    ],
)
def test_order_slips_are_named(wrong, hint):
    with pytest.raises(CheckFailed, match=hint):
        checks.check_convergence_order(wrong)


def student_gradient_order(sizes, eta):
    """Exercise 2 as a student writes it, with the Exercise 1 gradient."""
    errors = []
    for n in sizes:
        x = (np.arange(n) + 0.5) / n
        h = eta / n
        slope = student_gradient(x, h, np.sin(2 * np.pi * x), np.full(n, 1.0 / n), np.ones(n))
        inside = (x > 2 * h) & (x < 1 - 2 * h)
        errors.append(np.abs(slope - 2 * np.pi * np.cos(2 * np.pi * x))[inside].max())
    return float(-np.polyfit(np.log(sizes), np.log(errors), 1)[0])


def test_gradient_order_passes_and_is_the_lessons_numbers(capsys):
    assert_passes(checks.check_gradient_order, student_gradient_order, capsys)
    sizes = np.array([50, 100, 200, 400])
    assert student_gradient_order(sizes, 1.0) == pytest.approx(2.0, abs=0.01)  # integer eta
    assert abs(student_gradient_order(sizes, 1.2)) < 0.1  # D - 1 = 2.24 %: no convergence


def all_particles(sizes, eta):
    errors = []
    for n in sizes:
        x = (np.arange(n) + 0.5) / n
        slope = student_gradient(x, eta / n, np.sin(2 * np.pi * x), np.full(n, 1 / n), np.ones(n))
        errors.append(np.abs(slope - 2 * np.pi * np.cos(2 * np.pi * x)).max())
    return float(-np.polyfit(np.log(sizes), np.log(errors), 1)[0])


def density_volumes(sizes, eta):
    errors = []
    for n in sizes:
        x = (np.arange(n) + 0.5) / n
        h = eta / n
        rho = pair_matrices(x, h)[0] @ np.full(n, 1 / n)
        slope = student_gradient(x, h, np.sin(2 * np.pi * x), np.full(n, 1 / n), rho)
        inside = (x > 2 * h) & (x < 1 - 2 * h)
        errors.append(np.abs(slope - 2 * np.pi * np.cos(2 * np.pi * x))[inside].max())
    return float(-np.polyfit(np.log(sizes), np.log(errors), 1)[0])


@pytest.mark.parametrize(
    ("wrong", "hint"),
    [
        (lambda s, eta: -student_gradient_order(s, eta), "the order is minus it"),
        (all_particles, "within 2h of a wall are included"),
        (density_volumes, "not m / rho from a density sum"),
        (lambda s, eta: np.array([student_gradient_order(s, eta)]), "return one number, a float"),
        (
            lambda s, eta: student_gradient_order(s, eta) + 1e-3,
            r"expected -?\d\.\d{6} \(to 1e-6\)$",
        ),
    ],
)
def test_gradient_order_slips_are_named(wrong, hint):
    with pytest.raises(CheckFailed, match=hint) as info:
        checks.check_gradient_order(wrong)
    assert str(info.value).count("\n") == 0


def no_sign(x, h, A, m, rho):
    r = x[:, None] - x[None, :]
    dW = M4.normalisation(1) / h**2 * M4.shape_derivative(np.abs(r) / h)
    return np.sum((m / rho)[None, :] * (A[None, :] - A[:, None]) * dW, axis=1)


def nan_self_term(x, h, A, m, rho):
    r = x[:, None] - x[None, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        dW = M4.normalisation(1) / h**2 * M4.shape_derivative(np.abs(r) / h) * r / np.abs(r)
    return np.sum((m / rho)[None, :] * (A[None, :] - A[:, None]) * dW, axis=1)


def finite_difference_kernel(x, h, A, m, rho):
    r = x[:, None] - x[None, :]
    eps = 1e-4 * h
    dW = (M4(r + eps, h) - M4(r - eps, h)) / (2 * eps)
    return np.sum((m / rho)[None, :] * (A[None, :] - A[:, None]) * dW, axis=1)


@pytest.mark.parametrize(
    ("wrong", "hint"),
    [
        (no_sign, r"sign\(x_i - x_j\) is missing"),
        (nan_self_term, "0/0 on the j = i term"),
        (finite_difference_kernel, "finite difference"),
        (
            lambda x, h, A, m, rho: student_gradient(x, h, A, m, rho) / M4.normalisation(1),
            "sigma = 2/3 is missing",
        ),
        (lambda x, h, A, m, rho: student_gradient(x, h, A, m, rho) * h**2, "the 1/h"),
        (lambda x, h, A, m, rho: student_gradient(x, h, A, m, rho) / h, "not / h"),
        (
            lambda x, h, A, m, rho: m / rho * student_gradient(x, h, A, 1.0, 1.0),
            "the volume is taken at i",
        ),
        (lambda x, h, A, m, rho: np.gradient(A, x), "np.gradient"),
    ],
)
def test_more_gradient_slips_are_named(wrong, hint):
    with pytest.raises(CheckFailed, match=hint) as info:
        checks.check_difference_gradient(wrong)
    assert str(info.value).count("\n") == 0


def test_the_order_study_refuses_the_library_gradient():
    """Found in the final student pass: sph.gradient inside my_order passed."""

    def my_order(sizes, eta):
        errors = []
        for n in sizes:
            x = sph.uniform_positions(int(n))
            g = sph.gradient(x, eta / n, np.sin(2 * np.pi * x), m=np.full(n, 1 / n), rho=np.ones(n))
            inside = (x > 2 * eta / n) & (x < 1 - 2 * eta / n)
            errors.append(np.abs(g - 2 * np.pi * np.cos(2 * np.pi * x))[inside].max())
        return -np.polyfit(np.log(sizes), np.log(errors), 1)[0]

    with pytest.raises(CheckFailed, match=r"my_order uses sph\.gradient.*your own my_gradient"):
        checks.check_gradient_order(my_order)


def my_gradient(x, h, A, m, rho):  # Exercise 1 with a slip: 1/h where 1/h^2 belongs
    return student_gradient(x, h, A, m, rho) * h


def my_order_with_my_gradient(sizes, eta):
    errors = []
    for n in sizes:
        x = (np.arange(n) + 0.5) / n
        slope = my_gradient(x, eta / n, np.sin(2 * np.pi * x), np.full(n, 1 / n), np.ones(n))
        inside = (x > 2 * eta / n) & (x < 1 - 2 * eta / n)
        errors.append(np.abs(slope - 2 * np.pi * np.cos(2 * np.pi * x))[inside].max())
    return float(-np.polyfit(np.log(sizes), np.log(errors), 1)[0])


def test_an_order_study_on_a_wrong_gradient_points_back_to_exercise_1():
    with pytest.raises(CheckFailed, match=r"your my_gradient does not pass Exercise 1's check yet"):
        checks.check_gradient_order(my_order_with_my_gradient)
