"""The exercise checks: right answers pass, wrong ones get one plain sentence saying why."""

import math
import re

import numpy as np
import pytest

import sph_lib as sph
from sph_lib.course import checks
from sph_lib.course.checks import CheckFailed


def shape_m4(q):
    """M4's w(q), written out as lesson 02 asks (numpy only)."""
    q = np.abs(q)
    return np.where(q <= 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q <= 2, 0.25 * (2 - q) ** 3, 0))


def right_kernel(r, h):
    q = abs(r) / h
    if q <= 1:
        w = 1 - 1.5 * q**2 + 0.75 * q**3
    elif q <= 2:
        w = 0.25 * (2 - q) ** 3
    else:
        w = 0.0
    return 2 / (3 * h) * w


def right_positions(n):
    return (np.arange(n) + 0.5) / n


def loop_smoothing_length(x, eta):
    nearest = [min(abs(x[i] - x[j]) for j in range(len(x)) if j != i) for i in range(len(x))]
    return eta * sum(nearest) / len(nearest)


def sorted_smoothing_length(x, eta):
    """Lesson 01, exercise 2, by sorting a copy first: the nearest neighbour is beside it."""
    s = np.sort(x)
    gaps = np.diff(s)
    nearest = np.minimum(np.append(gaps, np.inf), np.insert(gaps, 0, np.inf))
    return eta * nearest.mean()


def array_order_smoothing_length(x, eta):
    """The slip of assuming x sorted: x[i - 1] and x[i + 1] taken as the nearest."""
    n = len(x)
    nearest = [
        min(
            abs(x[i] - x[i - 1]) if i > 0 else math.inf,
            abs(x[i + 1] - x[i]) if i < n - 1 else math.inf,
        )
        for i in range(n)
    ]
    return eta * sum(nearest) / n


def hand_density(x, h, m):
    """Lesson 04, exercise 1, with the kernel and the search of lessons 02 and 03."""
    rho = np.zeros(len(x))
    for i in range(len(x)):
        for j in sph.find_neighbours(x, x[i], h):
            rho[i] += m[j] * sph.cubic_spline(x[i] - x[j], h)
    return rho


def hand_field(x, h, at):
    return np.array([np.sum(sph.cubic_spline(point - x, h)) for point in at])


def right_normalisation(shape, support, dim):
    q = np.linspace(0.0, support, 100_001)
    measure = {1: 2.0 * np.ones_like(q), 2: 2 * np.pi * q, 3: 4 * np.pi * q**2}[dim]
    return 1.0 / np.trapezoid(shape(q) * measure, q)


def no_abs_kernel(r, h):
    s = r / h  # the slip: s = r / h, not |r| / h
    w = 1 - 1.5 * s**2 + 0.75 * s**3 if s <= 1 else 0.25 * (2 - s) ** 3 if s <= 2 else 0.0
    return 2 / (3 * h) * w


def reach(x, h):
    """2h and sph_lib's allowance for round-off (lesson 03, step 4)."""
    return 2 * h + 8 * np.finfo(float).eps * (2 * h + np.max(np.abs(x)))


def loop_neighbours(x, x0, h):
    """Exercise 1 of lesson 03, with the round-off tolerance of step 4."""
    limit = reach(x, h)
    return [j for j in range(len(x)) if abs(x[j] - x0) <= limit]


RIGHT = {
    checks.check_positions: right_positions,
    checks.check_smoothing_length: loop_smoothing_length,
    checks.check_kernel: right_kernel,
    checks.check_normalisation: right_normalisation,
    checks.check_neighbours: loop_neighbours,
    checks.check_lattice_count: lambda eta: 2 * math.floor(2 * eta) + 1,
    checks.check_density: hand_density,
    checks.check_density_field: hand_field,
}  # lessons 05 and 06: tests/test_checks_05_06.py


def test_sorting_first_is_a_right_answer_too(capsys):
    checks.check_smoothing_length(sorted_smoothing_length)
    assert capsys.readouterr().out.startswith("Correct: ")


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
            lambda r, h: right_kernel(r, h) * 3 / (2 * math.pi * h**2),
            r"the exercise's prefactor 1/\(pi h\^3\), the 3D constant; in 1D it is 2/\(3h\)",
        ),
        (lambda r, h: float(shape_m4(r / h)), r"w\(q\) without the normalisation"),
        (lambda r, h: right_kernel(r, h) if r >= 0 else 0.0, r"W must depend on \|r\|"),
        (lambda r, h: 2 / (3 * h) * max(0.0, 1 - abs(r) / h), r"in the piece for q <= 1"),
        (
            lambda r, h: 2 / 3 * float(shape_m4(r / h)),
            r"returned 0.66666667; expected 6.6666667: the 1/h is missing",
        ),
        (
            lambda r, h: 2 // (3 * h) * float(shape_m4(r / h)),
            r"returned 6; expected 6.6666667: 2//\(3\*h\) is floor division",
        ),
        (
            lambda r, h: 2 / 3 * h * float(shape_m4(r / h)),
            r"2/3\*h is \(2/3\) h, not 2/\(3h\)",
        ),
        (
            no_abs_kernel,
            r"\(-0.025, 0.1\) returned .*W must depend on \|r\|",
        ),
        (lambda r, h: np.float32(right_kernel(r, h)), r"returned float32 values"),
        (
            lambda r, h: [right_kernel(r, h)] * 2,
            r"returned \[6.666666667, 6.666666667\] \(shape \(2,\)\); expected one number",
        ),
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
        return loop_neighbours(x, x0, h)

    with pytest.raises(CheckFailed, match=r"returned a set, which has no order"):
        checks.check_neighbours(lambda x, x0, h: set(found(x, x0, h)))
    with pytest.raises(CheckFailed, match=r"not in ascending order \(\d+ before \d+\)"):
        checks.check_neighbours(lambda x, x0, h: found(x, x0, h)[::-1])
    with pytest.raises(CheckFailed, match=r"lists particle \d+ more than once"):
        checks.check_neighbours(lambda x, x0, h: found(x, x0, h) * 2)
    with pytest.raises(CheckFailed, match=r"returned a True/False mask, one per particle"):
        checks.check_neighbours(lambda x, x0, h: np.abs(x - x0) <= reach(x, h))
    checks.check_neighbours(lambda x, x0, h: np.array(found(x, x0, h)))  # an array is fine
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
        return hand_density(x, h, m) - m * sph.cubic_spline(0.0, h)

    with pytest.raises(CheckFailed, match=r"the j = i term is missing"):
        checks.check_density(no_self)


def test_wrong_counts_and_ratios():
    with pytest.raises(CheckFailed, match=r"my_count\(0.3\) returned 3.2, not a whole number"):

        def my_count(eta):
            return 4 * eta + 2

        checks.check_lattice_count(my_count)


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


def my_m6(q):
    def plus(t):
        return np.maximum(t, 0.0)

    return plus(3 - q) ** 5 - 6 * plus(2 - q) ** 5 + 15 * plus(1 - q) ** 5


def kernel_width(kernel):
    q = np.linspace(0.0, kernel.support, 20_001)
    return np.sqrt(2 * kernel.normalisation(1) * np.trapezoid(q**2 * kernel.shape(q), q))


def my_matched_eta(name, eta):
    return eta * kernel_width(sph.M4) / kernel_width(sph.KERNELS[name])


def test_in_a_kernel_a_stub_shows_one_line_and_stays_not_implemented():
    import nbformat
    from nbclient import NotebookClient

    notebook = nbformat.v4.new_notebook(
        cells=[
            nbformat.v4.new_code_cell(
                "from sph_lib.course import checks\n"
                "def my_kernel(r, h):\n"
                "    raise NotImplementedError('Exercise: replace this line with your solution')\n"
            ),
            nbformat.v4.new_code_cell("checks.check_kernel(my_kernel)"),
        ]
    )
    NotebookClient(notebook, timeout=60, kernel_name="python3", allow_errors=True).execute()
    (error,) = notebook.cells[1].outputs
    assert error.ename == "NotImplementedError" and len(error.traceback) == 1
    assert error.traceback[0] == (
        "Not yet: write my_kernel first (it still raises NotImplementedError: Exercise: replace "
        "this line with your solution)"
    )


def test_checks_beyond_the_exercise(capsys):
    checks.check_kernel_shape(my_m6, "M6")
    checks.check_matched_eta(my_matched_eta)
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
    with pytest.raises(CheckFailed, match=r"my_deficit\(1\) returned "):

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
        r"\d+ of 701 values outside the tolerance, 1e-09 relative\)$",
    ):
        checks.check_kernel_shape(my_m6, "M6")

    def nearly(x, h, m):  # 3e-9 relative off: 8 digits would print got and expected alike
        return hand_density(x, h, m) * (1 + 3e-9)

    with pytest.raises(CheckFailed) as failure:
        checks.check_density(nearly)
    got, expected = re.search(r"is (\S+); expected (\S+),", str(failure.value)).groups()
    assert got != expected and math.isclose(float(got), float(expected), rel_tol=1e-8)
    assert "off by +1.5e-07" in str(failure.value)


def test_single_precision_is_named():
    with pytest.raises(CheckFailed, match=r"returned float32 values, which carry only about 6"):
        checks.check_density(lambda x, h, m: hand_density(x, h, m).astype(np.float32))
    with pytest.raises(CheckFailed, match=r"is a float32 used somewhere\?"):
        checks.check_density(
            lambda x, h, m: [float(v) for v in hand_density(x, h, m).astype(np.float32)]
        )
    with pytest.raises(CheckFailed, match=r"returned float32 values"):
        checks.check_density_field(
            lambda x, h, at: np.asarray(hand_field(x, h, at), dtype=np.float32)
        )


def test_a_missing_return_is_named():
    def my_kernel(r, h):
        2 / (3 * h) * shape_m4(np.array(abs(r) / h))  # computed, never returned

    with pytest.raises(CheckFailed, match=r"my_kernel\(0, 0.1\) returned None: .*return statement"):
        checks.check_kernel(my_kernel)


def test_lists_are_accepted_where_the_text_says_numpy_array(capsys):
    checks.check_positions(lambda n: [(i + 0.5) / n for i in range(n)])
    checks.check_density(lambda x, h, m: list(hand_density(x, h, m)))
    checks.check_density_field(lambda x, h, at: list(hand_field(x, h, at)))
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


# ---- the students' findings (/work/coord/checks_findings.md), lessons 01-04 and 08 ----


def shortcut_density(x, h, m):
    return sph.density(x, h, m=m)


@pytest.mark.parametrize(
    ("check", "shortcut", "named"),
    [
        (checks.check_positions, lambda n: sph.uniform_positions(n), "sph.uniform_positions"),
        (checks.check_positions, sph.uniform_positions, "uniform_positions"),
        (
            checks.check_smoothing_length,
            lambda x, eta: sph.smoothing_length(x, eta),
            "sph.smoothing_length",
        ),
        (checks.check_kernel, sph.cubic_spline, "cubic_spline"),
        (checks.check_kernel, lambda r, h: float(sph.cubic_spline(r, h)), "sph.cubic_spline"),
        (checks.check_neighbours, lambda x, x0, h: sph.find_neighbours(x, x0, h), "find_neig"),
        (
            checks.check_lattice_count,
            lambda eta: int(sph.neighbour_counts(sph.uniform_positions(400), eta / 400)[200]),
            "sph.neighbour_counts",
        ),
        (checks.check_density, shortcut_density, r"shortcut_density uses sph.density"),
        (checks.check_density_field, lambda x, h, at: sph.density(x, h, at=at), "sph.density"),
        (checks.check_kernel_shape, lambda q: sph.M6.shape(q), "sph.M6"),
        (checks.check_kernel_shape, lambda q: sph.KERNELS["M6"].shape(q), r"sph.KERNELS"),
        (checks.check_matched_eta, lambda name, eta: sph.matched_eta(name, eta), "matched_eta"),
        (
            checks.check_matched_eta,
            lambda name, eta: eta * sph.kernel_width("M4") / sph.kernel_width(name),
            "sph.kernel_width",
        ),
    ],
)
def test_library_shortcuts_are_refused(check, shortcut, named):
    args = ("M6",) if check is checks.check_kernel_shape else ()
    with pytest.raises(CheckFailed, match=rf"{named}.*which does the exercise for you") as info:
        check(shortcut, *args)
    assert "\n" not in str(info.value)


def test_a_shortcut_inside_a_helper_or_an_import_is_found():
    def helper(x, h, m):
        return sph.density(x, h, m=m)

    def my_density(x, h, m):
        return helper(x, h, m)

    with pytest.raises(CheckFailed, match=r"my_density uses sph.density \(in helper, which"):
        checks.check_density(my_density)

    def imported(x, h, m):
        from sph_lib import density

        return density(x, h, m=m)

    with pytest.raises(CheckFailed, match=r"imported uses density, which does the exercise"):
        checks.check_density(imported)


def test_the_allowed_helpers_are_named():
    with pytest.raises(CheckFailed, match=r"allowed here: sph.cubic_spline, sph.M4, sph.find_n"):
        checks.check_density(shortcut_density)


def test_a_stub_is_one_line_but_still_not_implemented():
    def my_density(x, h, m):
        raise NotImplementedError("Exercise: replace this line with your solution")

    with pytest.raises(NotImplementedError) as info:
        checks.check_density(my_density)
    assert info.value._render_traceback_() == [
        "Not yet: write my_density first (it still raises NotImplementedError: Exercise: "
        "replace this line with your solution)"
    ]
    assert info.value.__cause__ is None and info.value.__suppress_context__


def test_positions_in_another_order_or_as_a_column():
    with pytest.raises(CheckFailed, match=r"the right positions in another order"):
        checks.check_positions(lambda n: right_positions(n)[::-1])
    with pytest.raises(CheckFailed, match=r"an array of shape \(2, 1\); expected shape \(2,\)"):
        checks.check_positions(lambda n: right_positions(n)[:, None])


@pytest.mark.parametrize(
    ("wrong", "message"),
    [
        (lambda x, eta: eta / len(x), r"lattice spacing 1/n: compute the mean nearest-neighbour"),
        (
            lambda x, eta: loop_smoothing_length(x, 1.0),
            r"\(eta is forgotten: that is the mean nearest-neighbour distance itself; h is eta "
            r"times it\)$",
        ),
        (
            array_order_smoothing_length,
            r"\(x is not sorted here, so x\[i - 1\] and x\[i \+ 1\] are not the nearest "
            r"neighbours: sort a copy first \(np.sort\) or take the min over every j\)$",
        ),
        (
            lambda x, eta: eta * np.mean(np.abs(np.diff(x))),
            r"x is not sorted here, so x\[i \+ 1\] - x\[i\] is not the gap to a nearest",
        ),
        (
            lambda x, eta: eta * np.mean([np.min(np.abs(x - xi)) for xi in x]),
            r"returned 0; .*j = i included: the distance of a particle to itself",
        ),
        (lambda x, eta: np.float32(loop_smoothing_length(x, eta)), r"returned float32 values"),
        (
            lambda x, eta: eta * np.array([np.sort(np.abs(x - xi))[1] for xi in x]),
            r"one per particle; h is one number",
        ),
        (lambda x, eta: np.array([loop_smoothing_length(x, eta)]), r"shape \(1,\); return one"),
    ],
)
def test_smoothing_length_slips(wrong, message):
    with pytest.raises(CheckFailed, match=message):
        checks.check_smoothing_length(wrong)


@pytest.mark.parametrize(
    ("wrong", "message"),
    [
        (lambda r, h: np.array([right_kernel(r, h)]), r"an array of shape \(1,\); return one"),
        (lambda r, h: str(right_kernel(r, h)), r"returned the text '6.66"),
        (
            lambda r, h: 10 / (7 * math.pi * h**2) * float(shape_m4(r / h)),
            r"the 2D constant 10/\(7 pi h\^2\)",
        ),
        (lambda r, h: 2 / (3 * h) * float(shape_m4(2 * r / h)), r"q is \|r\|/h, not 2\|r\|/h"),
        (lambda r, h: 2 / (3 * h) * float(shape_m4(r * h)), r"q is \|r\| / h, not \|r\| \* h"),
        (no_abs_kernel, r"use q = \|r\| / h \(abs\)"),
    ],
)
def test_kernel_slips_of_the_findings(wrong, message):
    with pytest.raises(CheckFailed, match=message) as info:
        checks.check_kernel(wrong)
    assert "Traceback" not in str(info.value)


def line_only_normalisation(shape, support, dim, factor_on_line=2.0, factor_elsewhere=1.0):
    q = np.linspace(0.0, support, 100_001)
    measure = {1: factor_on_line, 2: factor_elsewhere * 2 * np.pi * q}
    measure[3] = factor_elsewhere * 4 * np.pi * q**2
    return 1.0 / np.trapezoid(shape(q) * measure[dim], q)


@pytest.mark.parametrize(
    ("wrong", "message"),
    [
        (
            lambda w, R, d: line_only_normalisation(w, R, d, factor_on_line=1.0),
            r"returned 1\.33333\d*; expected sigma_1 = 0\.666666\d*: the factor 2 on the line is "
            r"missing, the line has q of both signs: integrate 2 w\(q\) dq from 0 to the support$",
        ),
        (
            lambda w, R, d: line_only_normalisation(w, R, d, factor_elsewhere=2.0),
            r"M4.shape, 2, 2\).*: the factor 2 is the line's alone; "
            r"in 2D the measure is 2 pi q dq$",
        ),
        (
            lambda w, R, d: (
                1 / np.trapezoid(w(np.linspace(-R, R, 10_001)), np.linspace(-R, R, 10_001))
                if d == 1
                else right_normalisation(w, R, d)
            ),
            r"shape\(q\) is for q >= 0 \(not 0 below\): integrate from 0 and double it",
        ),
    ],
)
def test_normalisation_names_the_factor_2_of_the_line(wrong, message):
    with pytest.raises(CheckFailed, match=message):
        checks.check_normalisation(wrong)


def test_normalisation_failure_names_the_shape_not_its_repr():
    def my_normalisation(shape, support, dim):
        raise ValueError("oops")

    with pytest.raises(CheckFailed, match=r"my_normalisation\(M4.shape, 2, 1\) raised ValueErr"):
        checks.check_normalisation(my_normalisation)


def test_neighbour_tolerances_and_indices():
    def loose(tolerance):
        return lambda x, x0, h: [j for j in range(len(x)) if abs(x[j] - x0) <= 2 * h * tolerance]

    with pytest.raises(CheckFailed, match=r"beyond 2h: a round-off tolerance must be tiny"):
        checks.check_neighbours(loose(1 + 1e-3))
    with pytest.raises(CheckFailed, match=r"beyond 2h"):
        checks.check_neighbours(lambda x, x0, h: np.flatnonzero(np.abs(x - x0) <= 2 * h + 1e-6))
    with pytest.raises(CheckFailed, match=r"returned positions \(.*\), not indices"):
        checks.check_neighbours(lambda x, x0, h: [x[j] for j in loop_neighbours(x, x0, h)])
    with pytest.raises(CheckFailed, match=r"returned 1-based indices"):
        checks.check_neighbours(lambda x, x0, h: [j + 1 for j in loop_neighbours(x, x0, h)])
    # vectorised numpy is as good as the loop the text asks for
    checks.check_neighbours(lambda x, x0, h: np.flatnonzero(np.abs(x - x0) <= reach(x, h)))
    # a tolerance relative to 2h alone misses the neighbour at 2h of a 200 000-particle lattice,
    # where the round-off of x_j - x0 is eps |x|, several 1e-12 of 2h
    with pytest.raises(CheckFailed, match=r"<200000 positions>.*too small on a large lattice"):
        checks.check_neighbours(loose(1 + 1e-12))


def test_lattice_count_floats_grammar_and_no_answer_given():
    with pytest.raises(CheckFailed, match=r"returned 1.0, a float; .* return an int"):
        checks.check_lattice_count(lambda eta: float(2 * math.floor(2 * eta) + 1))
    with pytest.raises(CheckFailed, match=r"one short: the particle itself") as info:
        checks.check_lattice_count(lambda eta: 2 * math.floor(2 * eta))
    assert "neighbours within 2h at eta" not in str(info.value)
    with pytest.raises(CheckFailed, match=r"the two particles at exactly 2h"):
        checks.check_lattice_count(lambda eta: 2 * math.ceil(2 * eta) - 1)
    checks.check_lattice_count(lambda eta: np.int64(2 * np.floor(2 * eta) + 1))


@pytest.mark.parametrize(
    ("wrong", "message"),
    [
        (lambda x, h, m: hand_density(x, h, m)[:, None], r"shape \(50, 1\); expected shape \(50"),
        (
            lambda x, h, m: hand_density(np.sort(x), h, m[np.argsort(x)]),
            r"in sorted order: return them in the order of x",
        ),
        (lambda x, h, m: m * hand_density(x, h, np.ones_like(m)), r"the mass in the sum is m_j"),
        (lambda x, h, m: hand_density(x, h, np.ones_like(m)), r"the masses are missing"),
        (
            lambda x, h, m: hand_density(x, h, m) * 3 / (2 * math.pi * h**2),
            r"the 3D prefactor 1/\(pi h\^3\)",
        ),
        (
            lambda x, h, m: hand_density(x, 2 * h, m),
            r": that is the sum with W\(r, 2h\): pass h itself to the kernel, which reaches 2h "
            r"by its own q = \|r\|/h <= 2$",
        ),
        (
            lambda x, h, m: np.array(
                [
                    sum(
                        m[j] * sph.cubic_spline(xi - x[j], h)
                        for j in range(len(x))
                        if abs(xi - x[j]) <= h
                    )
                    for xi in x
                ]
            ),
            r": that is the sum over the particles within h only: the kernel reaches 2h",
        ),
    ],
)
def test_density_slips(wrong, message):
    with pytest.raises(CheckFailed, match=message):
        checks.check_density(wrong)


def test_density_field_slips():
    def skips_the_particle_on_the_point(x, h, at):
        return np.array([sum(sph.cubic_spline(p - xj, h) for xj in x if xj != p) for p in at])

    with pytest.raises(CheckFailed, match=r"a particle on the evaluation point counts too"):
        checks.check_density_field(skips_the_particle_on_the_point)
    with pytest.raises(CheckFailed, match=r"shape \(40, 1\); expected shape \(40,\)"):
        checks.check_density_field(lambda x, h, at: hand_field(x, h, at)[:, None])
    with pytest.raises(CheckFailed, match=r"off at 40 points: that is the sum with W\(r, 2h\)"):
        checks.check_density_field(lambda x, h, at: hand_field(x, 2 * h, at))
    # sorting the points inside the function gives the right values in the wrong order
    with pytest.raises(CheckFailed, match=r"at is not sorted here: return one value per point"):
        checks.check_density_field(lambda x, h, at: hand_field(x, h, np.sort(at)))


def test_matched_eta_needs_the_widths_of_any_kernel():
    table = {k: sph.matched_eta(k, 1.2) for k in ("M5", "M6", "WendlandC2", "Gaussian")}

    def typed_in(name, eta):  # the lesson's numbers scaled by eta / 1.2
        return table[name] * eta / 1.2

    with pytest.raises(CheckFailed, match=r"made-up kernel, 'Trial'"):
        checks.check_matched_eta(typed_in)

    def supports(name, eta):
        return eta * sph.M4.support / sph.KERNELS[name].support

    with pytest.raises(CheckFailed, match=r"that is the ratio of the supports"):
        checks.check_matched_eta(supports)

    def twice_normalised(name, eta):
        def width(kernel):
            q = np.linspace(0.0, kernel.support, 20_001)
            w = kernel(q, 1.0) * kernel.normalisation(1)
            return np.sqrt(2 * np.trapezoid(q**2 * w, q))

        return eta * width(sph.M4) / width(sph.KERNELS[name])

    with pytest.raises(CheckFailed, match=r"the normalisation is counted twice"):
        checks.check_matched_eta(twice_normalised)
    with pytest.raises(CheckFailed, match=r"shape \(1,\); return one number"):
        checks.check_matched_eta(lambda name, eta: np.atleast_1d(my_matched_eta(name, eta)))
    assert "Trial" not in sph.KERNELS  # the made-up kernel is gone after the check


@pytest.mark.parametrize(
    ("factor", "sentence"),
    [
        (lambda h: 1 / h, r"same factor .* at every q \(1/h too many"),
        (lambda h: 2.0, r"same factor 2 at every q \(a stray factor 2\)"),
        (lambda h: 1.5, r"same factor 1\.5 at every q: the pieces w\(q\) are right"),
    ],
    ids=["1/h", "2", "1.5"],
)
def test_a_wrong_kernel_prefactor_is_named_not_blamed_on_a_piece(factor, sentence):
    with pytest.raises(CheckFailed, match=sentence):
        checks.check_kernel(lambda r, h: factor(h) * right_kernel(r, h))


def test_a_lattice_count_within_h_is_named():
    with pytest.raises(CheckFailed, match=r"counts the sites within h, not 2h"):
        checks.check_lattice_count(lambda eta: 2 * math.floor(eta) + 1)


def test_density_slips_of_the_h_given_and_of_n():
    with pytest.raises(CheckFailed, match=r"h is computed again inside the function"):
        checks.check_density(lambda x, h, m: hand_density(x, sph.smoothing_length(x, 1.2), m))
    with pytest.raises(CheckFailed, match=r"that is rho / n"):
        checks.check_density(lambda x, h, m: hand_density(x, h, m) / x.size)


def test_indices_into_a_sorted_copy_are_named():
    def sorted_copy(x, x0, h):
        return loop_neighbours(np.sort(x), x0, h)

    with pytest.raises(CheckFailed, match=r"indices into a sorted copy of x"):
        checks.check_neighbours(sorted_copy)
