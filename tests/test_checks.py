"""The exercise checks: right answers pass, wrong ones get one plain sentence saying why."""

import math

import numpy as np
import pytest

import sph_lib as sph
from sph_lib.course import checks
from sph_lib.course.checks import CheckFailed


def right_kernel(r, h):
    return float(sph.cubic_spline(r, h))


RIGHT = {
    checks.check_positions: sph.uniform_positions,
    checks.check_smoothing_length: sph.smoothing_length,
    checks.check_kernel: right_kernel,
    checks.check_normalisation: sph.M4.normalisation,
    checks.check_neighbours: sph.find_neighbours,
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
        (lambda r, h: 2 / (3 * h) * max(0.0, 1 - abs(r) / h), r"expected"),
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
