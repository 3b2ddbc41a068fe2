"""The exercise checks: right answers pass, wrong ones get one plain sentence saying why."""

import math
import re

import numpy as np
import pytest

import sph_lib as sph
from sph_lib.course import checks
from sph_lib.course.checks import CheckFailed


def right_kernel(r, h):
    return float(sph.cubic_spline(r, h))


def right_normalisation(shape, support, dim):
    q = np.linspace(0.0, support, 100_001)
    measure = {1: 2.0 * np.ones_like(q), 2: 2 * np.pi * q, 3: 4 * np.pi * q**2}[dim]
    return 1.0 / np.trapezoid(shape(q) * measure, q)


def no_abs_kernel(r, h):
    s = r / h  # the slip: s = r / h, not |r| / h
    w = 1 - 1.5 * s**2 + 0.75 * s**3 if s <= 1 else 0.25 * (2 - s) ** 3 if s <= 2 else 0.0
    return 2 / (3 * h) * w


def loop_neighbours(x, x0, h):
    """Exercise 1 of lesson 03, with the round-off tolerance of step 4."""
    return [j for j in range(len(x)) if abs(x[j] - x0) <= 2 * h * (1 + 1e-12)]


RIGHT = {
    checks.check_positions: sph.uniform_positions,
    checks.check_smoothing_length: sph.smoothing_length,
    checks.check_kernel: right_kernel,
    checks.check_normalisation: right_normalisation,
    checks.check_neighbours: loop_neighbours,
    checks.check_lattice_count: lambda eta: 2 * math.floor(2 * eta) + 1,
    checks.check_density: sph.density,
    checks.check_density_field: lambda x, h, at: sph.density(x, h, at=at),
}  # lessons 05 and 06: tests/test_checks_05_06.py


@pytest.mark.parametrize("check", list(RIGHT), ids=lambda c: c.__name__)
def test_right_answers_pass(check, capsys):
    check(RIGHT[check])
    out = capsys.readouterr().out
    assert out.startswith("Correct: ") and out.count("\n") == 1


@pytest.mark.parametrize("check", list(RIGHT), ids=lambda c: c.__name__)
def test_a_stub_raises_not_implemented(check):
    def stub(*_):
        raise NotImplementedError("Exercise: replace this line with your solution")

    with pytest.raises(NotImplementedError, match="replace this line"):
        check(stub)


def test_other_errors_become_one_sentence():
    def broken(n):
        return np.arange(n) / undefined_name  # noqa: F821

    with pytest.raises(CheckFailed, match=r"broken\(2\) raised NameError: name 'undefined_name'"):
        checks.check_positions(broken)


def test_failure_renders_as_one_line_in_ipython():
    error = CheckFailed("f(1) returned 2; expected 3")
    assert error._render_traceback_() == ["Not yet: f(1) returned 2; expected 3"]
    assert isinstance(error, AssertionError)


@pytest.mark.parametrize(
    "wrong, message",
    [
        (
            lambda r, h: float(sph.cubic_spline(r, h)) * 3 / (2 * math.pi * h**2),
            r"the exercise's prefactor 1/\(pi h\^3\), the 3D constant; in 1D it is 2/\(3h\)",
        ),
        (lambda r, h: float(sph.M4.shape(np.abs(r) / h)), r"w\(q\) without the normalisation"),
        (lambda r, h: float(sph.cubic_spline(r, h)) if r >= 0 else 0.0, r"W must depend on \|r\|"),
        (lambda r, h: 2 / (3 * h) * max(0.0, 1 - abs(r) / h), r"in the piece for q <= 1"),
        (
            lambda r, h: 2 / 3 * float(sph.M4.shape(np.abs(r) / h)),
            r"returned 0.66666667; expected 6.6666667: the 1/h is missing",
        ),
        (
            lambda r, h: 2 // (3 * h) * float(sph.M4.shape(np.abs(r) / h)),
            r"returned 6; expected 6.6666667: 2//\(3\*h\) is floor division",
        ),
        (
            lambda r, h: 2 / 3 * h * float(sph.M4.shape(np.abs(r) / h)),
            r"2/3\*h is \(2/3\) h, not 2/\(3h\)",
        ),
        (
            no_abs_kernel,
            r"\(-0.025, 0.1\) returned .*W must depend on \|r\|",
        ),
        (lambda r, h: np.float32(sph.cubic_spline(r, h)), r"returned float32 values"),
        (lambda r, h: [right_kernel(r, h)] * 2, r"returned 2 values; expected one number"),
    ],
)
def test_kernel_mistakes_are_named(wrong, message):
    with pytest.raises(CheckFailed, match=message):
        checks.check_kernel(wrong)


def test_linspace_positions_are_caught():
    with pytest.raises(CheckFailed, match=r"position 0 is 0.3333333333; expected .*0.25"):
        checks.check_positions(lambda n: np.linspace(0, 1, n + 2)[1:-1])


def test_one_sided_nearest_neighbour_is_explained():
    def right_gap_only(x, eta):
        return eta * np.mean(np.diff(np.sort(x)))

    with pytest.raises(CheckFailed, match="nearest neighbour on either side"):
        checks.check_smoothing_length(right_gap_only)


def test_neighbour_round_off_at_exactly_2h():
    def with_operator(compare):
        def my_neighbours(x, x0, h):
            return [j for j in range(len(x)) if compare(abs(x[j] - x0), 2 * h)]

        return my_neighbours

    # random positions never put a particle at 2h: only the lattices catch these two
    with pytest.raises(CheckFailed, match=r"lattice neighbour at exactly 2h .*a strict < drops"):
        checks.check_neighbours(with_operator(lambda d, reach: d < reach))
    with pytest.raises(CheckFailed, match=r"at 2h up to round-off .*a plain <= drops it by chance"):
        checks.check_neighbours(with_operator(lambda d, reach: d <= reach))
    checks.check_neighbours(with_operator(lambda d, reach: d <= reach * (1 + 1e-9)))


def test_neighbours_must_be_ascending_and_each_once(capsys):
    def found(x, x0, h):
        return sph.find_neighbours(x, x0, h).tolist()

    with pytest.raises(CheckFailed, match=r"returned a set, which has no order"):
        checks.check_neighbours(lambda x, x0, h: set(found(x, x0, h)))
    with pytest.raises(CheckFailed, match=r"not in ascending order \(\d+ before \d+\)"):
        checks.check_neighbours(lambda x, x0, h: found(x, x0, h)[::-1])
    with pytest.raises(CheckFailed, match=r"lists particle \d+ more than once"):
        checks.check_neighbours(lambda x, x0, h: found(x, x0, h) * 2)
    with pytest.raises(CheckFailed, match=r"returned a True/False mask, one per particle"):
        checks.check_neighbours(lambda x, x0, h: np.abs(x - x0) <= 2 * h * (1 + 1e-12))
    checks.check_neighbours(sph.find_neighbours)  # a numpy array is as good as a list
    checks.check_neighbours(lambda x, x0, h: tuple(found(x, x0, h)))
    assert capsys.readouterr().out.count("Correct: ") == 2


def test_neighbour_mistakes():
    strict = lambda x, x0, h: np.flatnonzero(np.abs(x - x0) < h)  # noqa: E731
    with pytest.raises(CheckFailed, match=r"misses particle \d+ at \|r\| = .* <= 2h"):
        checks.check_neighbours(strict)
    greedy = lambda x, x0, h: np.flatnonzero(np.abs(x - x0) <= 3 * h)  # noqa: E731
    with pytest.raises(CheckFailed, match=r"includes particle \d+ at \|r\| = .* > 2h"):
        checks.check_neighbours(greedy)


def test_missing_self_term_is_explained():
    def no_self(x, h, m):
        return sph.density(x, h, m) - m * sph.cubic_spline(0.0, h)

    with pytest.raises(CheckFailed, match=r"the j = i term is missing"):
        checks.check_density(no_self)


def test_wrong_counts_and_ratios():
    with pytest.raises(CheckFailed, match=r"returned 3.8; a lattice particle has 3 neighbours"):
        checks.check_lattice_count(lambda eta: 4 * eta + 1 if eta != 0.3 else 1)


def test_in_a_kernel_a_wrong_answer_shows_one_sentence_not_a_traceback():
    import nbformat
    from nbclient import NotebookClient

    notebook = nbformat.v4.new_notebook(
        cells=[
            nbformat.v4.new_code_cell(
                "import math\nfrom sph_lib.course import checks\n"
                "def my_kernel(r, h):\n    return 1 / (math.pi * h**3)\n"
            ),
            nbformat.v4.new_code_cell("checks.check_kernel(my_kernel)"),
        ]
    )
    NotebookClient(notebook, timeout=60, kernel_name="python3", allow_errors=True).execute()
    (error,) = notebook.cells[1].outputs
    assert error.output_type == "error" and error.ename == "CheckFailed"
    assert len(error.traceback) == 1
    assert error.traceback[0].startswith("Not yet: my_kernel(0, 0.1) returned 318.30989; expected")


def test_checks_beyond_the_exercise(capsys):
    checks.check_kernel_shape(sph.M6.shape, "M6")
    checks.check_matched_eta(sph.matched_eta)
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 2 and all(line.startswith("Correct: ") for line in out)

    with pytest.raises(CheckFailed, match=r"at q = 0 got 1; expected 66"):
        checks.check_kernel_shape(lambda q: np.maximum(1 - q / 3, 0), "M6")
    with pytest.raises(CheckFailed, match=r"returned 1.2; expected 1.0733"):
        checks.check_matched_eta(lambda name, eta: eta)


@pytest.mark.parametrize(
    "call",
    [
        lambda stub: checks.check_kernel_shape(stub, "M5"),
        lambda stub: checks.check_matched_eta(stub),
    ],
)
def test_new_checks_let_the_stub_through(call):
    def stub(*_):
        raise NotImplementedError("Exercise: replace this line with your solution")

    with pytest.raises(NotImplementedError):
        call(stub)


@pytest.mark.parametrize("answer", ["about 0.8", None, [0.8, 0.8], True])
def test_a_non_number_answer_gets_a_sentence_not_a_traceback(answer):
    with pytest.raises(CheckFailed, match=r"my_deficit\(1\) returned .*; the measured deficit"):

        def my_deficit(eta):
            return answer

        checks.check_edge_deficit(my_deficit)


def test_a_failed_comparison_reports_the_largest_difference_with_digits_that_differ():
    def my_m6(q):  # the last term left untruncated: wrong only beyond q = 1
        plus = lambda t: np.maximum(t, 0.0)  # noqa: E731
        return plus(3 - q) ** 5 - 6 * plus(2 - q) ** 5 + 15 * (1 - q) ** 5

    with pytest.raises(
        CheckFailed,
        match=r"at q = 4 got -3645; expected 0, off by -3.64e\+03 \(the largest difference; "
        r"\d+ of 701 value\(s\) are outside the tolerance, 1e-09 relative\)$",
    ):
        checks.check_kernel_shape(my_m6, "M6")

    def nearly(x, h, m):  # 3e-9 relative off: 8 digits would print got and expected alike
        return sph.density(x, h, m) * (1 + 3e-9)

    with pytest.raises(CheckFailed) as failure:
        checks.check_density(nearly)
    got, expected = re.search(r"is (\S+); expected (\S+),", str(failure.value)).groups()
    assert got != expected and math.isclose(float(got), float(expected), rel_tol=1e-8)
    assert "off by +1.5e-07" in str(failure.value)


def test_single_precision_is_named():
    with pytest.raises(CheckFailed, match=r"returned float32 values, which carry only about 6"):
        checks.check_density(lambda x, h, m: sph.density(x, h, m).astype(np.float32))
    with pytest.raises(CheckFailed, match=r"is a float32 used somewhere\?"):
        checks.check_density(
            lambda x, h, m: [float(v) for v in sph.density(x, h, m).astype(np.float32)]
        )
    with pytest.raises(CheckFailed, match=r"returned float32 values"):
        checks.check_density_field(
            lambda x, h, at: np.asarray(sph.density(x, h, at=at), dtype=np.float32)
        )


def test_a_missing_return_is_named():
    def my_kernel(r, h):
        2 / (3 * h) * sph.M4.shape(np.array(abs(r) / h))  # computed, never returned

    with pytest.raises(CheckFailed, match=r"my_kernel\(0, 0.1\) returned None: .*return statement"):
        checks.check_kernel(my_kernel)


def test_lists_are_accepted_where_the_text_says_numpy_array(capsys):
    checks.check_positions(lambda n: [(i + 0.5) / n for i in range(n)])
    checks.check_density(lambda x, h, m: list(sph.density(x, h, m)))
    checks.check_density_field(lambda x, h, at: list(sph.density(x, h, at=at)))
    assert capsys.readouterr().out.count("Correct: ") == 3


def test_typed_in_normalisation_constants_are_caught():
    def typed(shape, support, dim):
        return {1: 2 / 3, 2: 10 / (7 * math.pi), 3: 1 / math.pi}[dim]

    with pytest.raises(CheckFailed, match=r"typed\(M6.shape, 3, 1\) .*that is M4's constant"):
        checks.check_normalisation(typed)

    def not_inverted(shape, support, dim):
        return 1 / right_normalisation(shape, support, dim)

    with pytest.raises(CheckFailed, match=r"that is the integral itself; sigma is one over it"):
        checks.check_normalisation(not_inverted)

    def line_measure_only(shape, support, dim):
        return right_normalisation(shape, support, 1)

    with pytest.raises(CheckFailed, match=r"\(M4.shape, 2, 2\) .*in 2D the measure is 2 pi q dq"):
        checks.check_normalisation(line_measure_only)

    def fixed_range(shape, support, dim):  # integrates to q = 2 whatever the support
        return right_normalisation(shape, 2.0, dim)

    with pytest.raises(CheckFailed, match=r"fixed_range\(M6.shape, 3, 1\) returned"):
        checks.check_normalisation(fixed_range)
