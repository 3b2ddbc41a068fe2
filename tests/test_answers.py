"""A later lesson takes a student's functions from an earlier lesson's saved notebook."""

from pathlib import Path

import nbformat
import numpy as np
import pytest

from sph_lib.course import answers
from sph_lib.course.checks.sph_step import library_density, library_derivatives

ROOT = Path(__file__).resolve().parents[1]
STEP = ROOT / "notebooks" / "14_your_sph_step.ipynb"


def _cell(path: Path, start: str) -> str:
    """The source of the first code cell of a notebook that starts with ``start``."""
    cells = nbformat.read(path, as_version=4).cells
    return next(c.source for c in cells if c.cell_type == "code" and c.source.startswith(start))


STEP_SOURCE = _cell(STEP, "def my_density(")


def _notebook(path: Path, *sources: str) -> Path:
    cells = [nbformat.v4.new_code_cell(source) for source in sources]
    nbformat.write(nbformat.v4.new_notebook(cells=cells), path)
    return path


def test_the_instructor_lesson_gives_its_own_functions(capsys):
    density, derivatives = answers.from_lesson(STEP, "my_density", "my_derivatives")
    assert density is not library_density and derivatives is not library_derivatives
    assert density.__module__ == "__main__"  # so the checks read it as the student's own
    out = capsys.readouterr().out.splitlines()
    assert out == [
        f"my_density: yours, from {STEP.name}, which passes its check",
        f"my_derivatives: yours, from {STEP.name}, which passes its check",
    ]
    x = np.linspace(-0.45, 0.45, 40)
    h = np.full(40, 1.2 * 0.9 / 39)
    mine, library = density(x, 0.01, h, 1.2), library_density(x, 0.01, h, 1.2)
    for got, expected in zip(mine, library, strict=True):  # the h solve stops at 1e-6 h
        np.testing.assert_allclose(got, expected, rtol=1e-6)


def test_only_imports_constants_and_defs_run(tmp_path, capsys):
    own = STEP_SOURCE.replace("np.clip(", "clip(")  # the solution, with a helper of its own
    path = _notebook(
        tmp_path / "14_x.ipynb",
        "import numpy as np\nimport sph_lib as sph\n%matplotlib inline\nLOW, HIGH = 0.8, 1.2",
        "def clip(value, low, high):\n"
        "    return np.minimum(np.maximum(value, LOW / 0.8 * low), high)\n\n\n"
        "print('an experiment')\nraise SystemExit",
        own,
        "this cell does not parse (",
        "table = np.zeros(10**9)  # a call: not run",
    )
    (density,) = answers.from_lesson(path, "my_density")
    out = capsys.readouterr().out
    assert "an experiment" not in out
    assert out.startswith("my_density: yours, from 14_x.ipynb, which passes its check")
    assert density is not library_density


def test_a_stub_or_a_missing_function_gets_the_stand_in_and_a_note(tmp_path, capsys):
    path = _notebook(
        tmp_path / "14_x.ipynb",
        "def my_density(x, m, h, eta):\n    # YOUR CODE HERE\n"
        "    raise NotImplementedError('Exercise: replace this line with your solution')",
    )
    density, derivatives = answers.from_lesson(path, "my_density", "my_derivatives")
    assert (density, derivatives) == (library_density, library_derivatives)
    first, second = capsys.readouterr().out.splitlines()
    assert "stand-in (it is still the stub in 14_x.ipynb)" in first
    assert "stand-in (14_x.ipynb has no my_derivatives)" in second
    assert "save that notebook and run this cell again" in second


def test_a_later_definition_replaces_a_stub(tmp_path, capsys):
    path = _notebook(
        tmp_path / "14_x.ipynb",
        "import numpy as np\nimport sph_lib as sph",
        "def my_density(x, m, h, eta):\n    raise NotImplementedError",
        STEP_SOURCE,
    )
    (density,) = answers.from_lesson(path, "my_density")
    assert density is not library_density
    assert "yours" in capsys.readouterr().out


def test_a_wrong_function_gets_the_stand_in_and_the_check_s_sentence(tmp_path, capsys):
    no_ghosts = STEP_SOURCE.replace("np.concatenate([x, -1 - x, 1 - x])", "x")
    path = _notebook(
        tmp_path / "14_x.ipynb", "import numpy as np\nimport sph_lib as sph", no_ghosts
    )
    (density,) = answers.from_lesson(path, "my_density")
    assert density is library_density
    out = capsys.readouterr().out
    assert out.startswith("my_density: the library's stand-in (yours does not pass its check in")
    assert "ghost" in out


def test_a_function_of_the_student_calls_the_stand_in_of_a_stub(tmp_path, capsys):
    """my_derivatives written, my_density still the stub: the student's rates use the stand-in."""
    path = _notebook(
        tmp_path / "14_x.ipynb",
        "import numpy as np\nimport sph_lib as sph",
        "def my_density(x, m, h, eta):\n    raise NotImplementedError",
        _cell(STEP, "def my_derivatives("),
    )
    density, derivatives = answers.from_lesson(path, "my_density", "my_derivatives")
    assert density is library_density and derivatives is not library_derivatives
    first, second = capsys.readouterr().out.splitlines()
    assert "stand-in (it is still the stub" in first
    assert second == (
        "my_derivatives: yours, from 14_x.ipynb, which passes its check (with the library's "
        "stand-in for my_density)"
    )


def test_a_missing_notebook_and_a_failing_import_are_said(tmp_path, capsys):
    (density,) = answers.from_lesson(tmp_path / "nope.ipynb", "my_density")
    assert density is library_density
    assert "nope.ipynb is not in this folder" in capsys.readouterr().out
    path = _notebook(tmp_path / "14_x.ipynb", "import no_such_module_here", STEP_SOURCE)
    (density,) = answers.from_lesson(path, "my_density")  # no numpy: the check says so
    assert density is library_density
    assert "NameError" in capsys.readouterr().out


def test_bad_names_are_refused():
    with pytest.raises(ValueError, match=r"names = \(\)"):
        answers.from_lesson(STEP)
    with pytest.raises(ValueError, match=r"names = \['my_run'\]"):
        answers.from_lesson(STEP, "my_run")


def test_the_stand_ins_keep_the_order_given():
    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(-0.45, 0.45, 60))
    v, u = rng.normal(0, 0.1, 60), np.full(60, 2.0)
    h = np.full(60, 1.2 * 0.9 / 59)
    order = rng.permutation(60)
    sorted_run = library_derivatives(x, v, u, 0.01, h, 1.0, 2.0, 1.0)
    shuffled = library_derivatives(x[order], v[order], u[order], 0.01, h[order], 1.0, 2.0, 1.0)
    for got, expected in zip(shuffled[:4], sorted_run[:4], strict=True):
        np.testing.assert_array_equal(got, expected[order])
    assert shuffled[4] == sorted_run[4]


def test_a_cell_that_does_not_parse_is_named(tmp_path, capsys):
    broken = "def my_density(x, m, h, eta):\n    return x h"
    path = _notebook(tmp_path / "14_x.ipynb", "import numpy as np", broken)
    (density,) = answers.from_lesson(path, "my_density")
    assert density is library_density
    out = capsys.readouterr().out
    assert "its cell in 14_x.ipynb does not run, a SyntaxError at line 2 of its cell" in out
