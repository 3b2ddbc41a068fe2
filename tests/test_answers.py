"""A later lesson takes a student's functions from an earlier lesson's saved notebook."""

from pathlib import Path

import nbformat
import numpy as np
import pytest

from sph_lib.course import answers
from sph_lib.course.checks.sph_step import library_density, library_derivatives

ROOT = Path(__file__).resolve().parents[1]
STEP = ROOT / "notebooks" / "14_your_sph_step.ipynb"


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
        f"my_density: yours, from {STEP.name} (the notebook as last saved)",
        f"my_derivatives: yours, from {STEP.name} (the notebook as last saved)",
    ]
    x = np.linspace(-0.45, 0.45, 40)
    h = np.full(40, 1.2 * 0.9 / 39)
    mine, library = density(x, 0.01, h, 1.2), library_density(x, 0.01, h, 1.2)
    for got, expected in zip(mine, library, strict=True):  # the h solve stops at 1e-6 h
        np.testing.assert_allclose(got, expected, rtol=1e-6)


def test_only_imports_and_defs_run(tmp_path, capsys):
    path = _notebook(
        tmp_path / "14_x.ipynb",
        "import numpy as np\n%matplotlib inline",
        "def helper(r):\n    return 2 * r\n\n\nprint('an experiment')\nraise SystemExit",
        "def my_density(x, m, h, eta):\n    return helper(x), h, np.ones_like(x)",
        "this cell does not parse (",
    )
    (density,) = answers.from_lesson(path, "my_density")
    assert "an experiment" not in capsys.readouterr().out
    np.testing.assert_array_equal(density(np.arange(3.0), 1.0, 1.0, 1.2)[0], [0.0, 2.0, 4.0])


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
        "def my_density(x, m, h, eta):\n    raise NotImplementedError",
        "def my_density(x, m, h, eta):\n    return x, h, x",
    )
    (density,) = answers.from_lesson(path, "my_density")
    assert density is not library_density
    assert "yours" in capsys.readouterr().out


def test_a_missing_notebook_and_a_failing_import_are_said(tmp_path, capsys):
    (density,) = answers.from_lesson(tmp_path / "nope.ipynb", "my_density")
    assert density is library_density
    assert "nope.ipynb is not in this folder" in capsys.readouterr().out
    path = _notebook(tmp_path / "14_x.ipynb", "import no_such_module_here")
    (density,) = answers.from_lesson(path, "my_density")
    assert density is library_density
    assert "did not run (ModuleNotFoundError" in capsys.readouterr().out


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
