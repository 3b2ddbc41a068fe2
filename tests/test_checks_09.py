"""The checks of lesson 09: the students' own sums pass, the common slips are named."""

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


def student_interpolate(x, h, A, m, rho):
    W, _ = pair_matrices(x, h)
    return W @ (m / rho * A)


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
    assert_passes(checks.check_interpolant, student_interpolate, capsys)
    assert_passes(checks.check_difference_gradient, student_gradient, capsys)
    assert_passes(checks.check_convergence_order, student_order, capsys)


@pytest.mark.parametrize(
    ("wrong", "hint"),
    [
        (lambda x, h, A, m, rho: pair_matrices(x, h)[0] @ (m * A), "the volume m_j / rho_j"),
        (
            lambda x, h, A, m, rho: m / rho * (pair_matrices(x, h)[0] @ A),
            "the volume is taken at i",
        ),
        (
            lambda x, h, A, m, rho: (
                (pair_matrices(x, h)[0] - np.eye(x.size) * M4(0.0, h)) @ (m / rho * A)
            ),
            "the j = i term is missing",
        ),
        (lambda x, h, A, m, rho: np.zeros(x.size - 1), "returned"),
    ],
)
def test_interpolant_slips_are_named(wrong, hint):
    with pytest.raises(CheckFailed, match=hint) as info:
        checks.check_interpolant(wrong)
    assert str(info.value).count("\n") == 0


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
        (lambda *args: student_gradient(*args)[:, None], r"shape \(\d+, 1\); expected shape"),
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


def test_a_stub_raises_its_own_error():
    def stub(*args):
        raise NotImplementedError("write the sum")

    for check in (checks.check_interpolant, checks.check_difference_gradient):
        with pytest.raises(NotImplementedError):
            check(stub)


@pytest.mark.parametrize(
    ("check", "shortcut", "named"),
    [
        (
            checks.check_interpolant,
            lambda x, h, A, m, rho: sph.interpolate(x, h, A, m, rho),
            "sph.interpolate",
        ),
        (
            checks.check_interpolant,
            lambda x, h, A, m, rho: sph.density(x, h, m * A / rho),
            "sph.density",
        ),
        (
            checks.check_difference_gradient,
            lambda x, h, A, m, rho: sph.gradient(x, h, A, m, rho, form="difference"),
            "sph.gradient",
        ),
    ],
)
def test_library_shortcuts_are_refused(check, shortcut, named):
    with pytest.raises(CheckFailed, match=rf"uses {named}.*which does the exercise for you"):
        check(shortcut)


def test_the_worst_point_is_reported_with_digits_that_differ():
    def nearly(x, h, A, m, rho):
        return student_interpolate(x, h, A, m, rho) * (1 + 3e-9)

    with pytest.raises(CheckFailed, match=r"\(the largest difference; \d+ of \d+ outside 1e-9\)"):
        checks.check_interpolant(nearly)
