"""The checks of lesson 10 (interpolation): the students' own sums pass, the common slips are
named."""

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


def assert_passes(check, answer, capsys):
    check(answer)
    out = capsys.readouterr().out
    assert out.startswith("Correct: ") and out.count("\n") == 1


def student_shepard(x, h, A, m, rho):
    W, _ = pair_matrices(x, h)
    weights = W * (m / rho)[None, :]
    return (weights @ A) / weights.sum(axis=1)


def test_right_answers_pass(capsys):
    assert_passes(checks.check_interpolant, student_interpolate, capsys)
    assert_passes(checks.check_shepard_interpolant, student_shepard, capsys)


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


def test_a_stub_raises_its_own_error():
    def stub(*args):
        raise NotImplementedError("write the sum")

    for check in (checks.check_interpolant, checks.check_shepard_interpolant):
        with pytest.raises(NotImplementedError):
            check(stub)


@pytest.mark.parametrize(
    ("check", "shortcut", "named"),
    [
        (
            checks.check_interpolant,
            lambda x, h, A, m, rho: sph.interpolate(x, h, A, m=m, rho=rho),
            "sph.interpolate",
        ),
        (
            checks.check_interpolant,
            lambda x, h, A, m, rho: sph.density(x, h, m=m * A / rho),
            "sph.density",
        ),
        (
            checks.check_shepard_interpolant,
            lambda x, h, A, m, rho: sph.interpolate(x, h, A, m=m, rho=rho, correction="shepard"),
            "sph.interpolate",
        ),
    ],
)
def test_library_shortcuts_are_refused(check, shortcut, named):
    with pytest.raises(CheckFailed, match=rf"uses {named}.*which does the exercise for you"):
        check(shortcut)


def test_the_worst_point_is_reported_with_digits_that_differ():
    def nearly(x, h, A, m, rho):
        return student_interpolate(x, h, A, m, rho) * (1 + 3e-9)

    with pytest.raises(CheckFailed, match=r"\d+ of \d+ values off \(tolerance 1e-9 relative\)"):
        checks.check_interpolant(nearly)


def sorted_only(x, h, A, m, rho):
    """A local loop over the index neighbours i-15..i+15: right only when x is sorted."""
    W, _ = pair_matrices(x, h)
    band = np.abs(np.subtract.outer(np.arange(x.size), np.arange(x.size))) <= 15
    return (W * band) @ (m / rho * A)


@pytest.mark.parametrize(
    ("wrong", "hint"),
    [
        (lambda x, h, A, m, rho: pair_matrices(x, h)[0] @ A, "you summed A_j W_ij"),
        (lambda x, h, A, m, rho: A * (pair_matrices(x, h)[0] @ (m / rho)), "A_i stands in"),
        (
            lambda x, h, A, m, rho: sph_periodic(x, h, A, m, rho),
            "no periodic images",
        ),
        (lambda x, h, A, m, rho: student_interpolate(x, h, A, m, rho)[:, None], r"shape \("),
        (lambda x, h, A, m, rho: 1.0, "returned one number"),
    ],
)
def test_more_interpolant_slips_are_named(wrong, hint):
    with pytest.raises(CheckFailed, match=hint) as info:
        checks.check_interpolant(wrong)
    assert str(info.value).count("\n") == 0


def sph_periodic(x, h, A, m, rho):
    """The sum with periodic images (nearest image in the box [0, 1)), written by hand."""
    r = np.subtract.outer(x, x)
    r -= np.round(r)
    q = np.abs(r) / h
    w = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    return (2 / (3 * h) * w) @ (m / rho * A)


def test_a_local_loop_is_named_when_x_is_unsorted():
    with pytest.raises(CheckFailed, match="x is not sorted here") as info:
        checks.check_interpolant(sorted_only)  # the sorted lattice passes, a shuffled set fails
    assert "your result at particle" in str(info.value)


def without_self(x, h, A, m, rho):
    W, _ = pair_matrices(x, h)
    weights = (W - np.eye(x.size) * M4(0.0, h)) * (m / rho)[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        return (weights @ A) / weights.sum(axis=1)


@pytest.mark.parametrize(
    ("wrong", "hint"),
    [
        (student_interpolate, r"that is the plain interpolant \(10\.2\)"),
        (
            lambda x, h, A, m, rho: (
                student_interpolate(x, h, A, m, rho) / (pair_matrices(x, h)[0] @ m)
            ),
            "the denominator is the density sum",
        ),
        (
            lambda x, h, A, m, rho: (
                student_interpolate(x, h, A, m, rho) / pair_matrices(x, h)[0].sum(axis=1)
            ),
            "the denominator sum_j W_ij has no volumes",
        ),
        (
            lambda x, h, A, m, rho: student_shepard(x, h, A, np.ones(x.size), np.ones(x.size)),
            "missing from both sums",
        ),
        (without_self, "the j = i term is missing"),
        (lambda x, h, A, m, rho: student_shepard(x, h, A, m, rho)[:-1], r"shape \("),
    ],
)
def test_shepard_slips_are_named(wrong, hint):
    with pytest.raises(CheckFailed, match=hint) as info:
        checks.check_shepard_interpolant(wrong)
    assert str(info.value).count("\n") == 0
