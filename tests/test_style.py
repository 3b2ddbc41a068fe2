"""Code standards in the suite: ruff clean, numpydoc docstrings citing the exercise, type hints."""

import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest
from numpydoc.validate import validate

import sph_lib
from sph_lib import adaptive, cli, gravity, hydro, index, io, riemann, shock_tube
from sph_lib.course import alt_text, checks, editions, handin, plan, release, reports, widgets

ROOT = Path(__file__).resolve().parents[1]


def _defined_in(obj, module):
    """Whether obj is defined in module or, for a package (the checks), in one of its modules."""
    home = obj.__module__
    return home == module.__name__ or home.startswith(f"{module.__name__}.")


PUBLIC = [
    getattr(sph_lib, name)
    for name in sph_lib.__all__
    if inspect.isfunction(getattr(sph_lib, name)) or inspect.isclass(getattr(sph_lib, name))
]
# the modules the notebooks, the reports and the command line use, beside the top-level names
NOTEBOOK_MODULES = [widgets, checks, editions, reports, alt_text, adaptive, cli, io, hydro]
NOTEBOOK_MODULES += [riemann, shock_tube, release, handin, plan, gravity, index]
PUBLIC += [
    getattr(module, name)
    for module in NOTEBOOK_MODULES
    for name in module.__all__
    if inspect.isclass(getattr(module, name))
    and getattr(module, name) not in PUBLIC
    and _defined_in(getattr(module, name), module)
]
MODULE_FUNCTIONS = [
    getattr(module, name)
    for module in NOTEBOOK_MODULES
    for name in module.__all__
    if inspect.isfunction(getattr(module, name)) and _defined_in(getattr(module, name), module)
]

PUBLIC_FUNCTIONS = [
    *[f for f in PUBLIC if inspect.isfunction(f)],
    sph_lib.Kernel.normalisation,
    sph_lib.Kernel.__call__,
    sph_lib.DensitySweep.edge_and_interior,
    *[f for f in MODULE_FUNCTIONS if f not in PUBLIC],
    widgets.Explorer.refresh,
    widgets.Explorer.render,
    widgets.Explorer.set,
    widgets.Explorer.values,
]

# numpydoc checks that must pass: docstring present, a summary, every parameter documented
# and no unknown ones, types and descriptions given, a Returns section for what returns.
ENFORCED = {
    "GL08",
    "SS01",
    "SS02",
    "SS03",
    "PR01",
    "PR02",
    "PR03",
    "PR04",
    "PR06",
    "PR07",
    "PR08",
    "PR09",
    "PR10",
    "RT01",
    "RT02",
    "RT03",
    "RT04",
    "RT05",
    "YD01",
    "SA03",
}


def test_ruff_is_clean():
    result = subprocess.run(
        [sys.executable, "-m", "ruff", "check", "--no-cache", "."],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stdout + result.stderr


@pytest.mark.parametrize("obj", PUBLIC_FUNCTIONS + PUBLIC, ids=lambda o: o.__qualname__)
def test_numpydoc_docstrings(obj):
    errors = validate(f"{obj.__module__}.{obj.__qualname__}")["errors"]
    bad = [f"{code}: {message}" for code, message in errors if code in ENFORCED]
    assert not bad, "\n".join(bad)


EXERCISE_STEPS = {
    "uniform_positions": r"section 1",
    "smoothing_length": r"section 1",
    "find_neighbours": r"section 1|equation \(1\)",
    "cubic_spline": r"equations 2 and 3",
    "density": r"equation 1",
    "density_bruteforce": r"equation \(1\)",
    "sweep_eta": r"equation \(1\)",
}


@pytest.mark.parametrize("name, citation", EXERCISE_STEPS.items())
def test_docstrings_cite_the_exercise(name, citation):
    assert re.search(citation, getattr(sph_lib, name).__doc__, flags=re.IGNORECASE)


@pytest.mark.parametrize("function", PUBLIC_FUNCTIONS, ids=lambda f: f.__qualname__)
def test_type_hints(function):
    signature = inspect.signature(function)
    missing = [
        p
        for p in signature.parameters
        if p != "self" and signature.parameters[p].annotation is inspect.Parameter.empty
    ]
    assert not missing, f"{function.__qualname__}: parameters without a type hint: {missing}"
    assert signature.return_annotation is not inspect.Signature.empty


def test_physics_imports_nothing_of_the_course():
    """The SPH library (kernels, particles, ... cli) never imports ``sph_lib.course``."""
    course_import = re.compile(
        r"^\s*(from|import)\s+(sph_lib\.course|\.course|\.\s+import\s+course)"
    )
    offenders = [
        path.name
        for path in sorted((ROOT / "sph_lib").glob("*.py"))
        if any(course_import.match(line) for line in path.read_text().splitlines())
    ]
    assert offenders == [], f"physics modules importing the course machinery: {offenders}"


def test_the_install_carries_every_subpackage():
    """An installed copy (the hub's) has each package of sph_lib: pyproject's find rule sees all."""
    import setuptools
    import tomllib

    rule = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    found = set(setuptools.find_packages(where=ROOT, **rule["packages"]["find"]))
    inits = (ROOT / "sph_lib").rglob("__init__.py")
    on_disk = {".".join(init.parent.relative_to(ROOT).parts) for init in inits}
    assert on_disk and on_disk <= found, sorted(on_disk - found)


def test_the_hub_roles_settings_are_in_the_repository():
    """Each role the hub's spawner names has its settings here (a clean clone has them too)."""
    import json

    roles = ROOT / "hub" / "singleuser"
    assert {"common", "instructor", "student"} <= {p.name for p in roles.iterdir()}
    student = json.loads((roles / "student" / "jupyter_server_config.json").read_text())
    extensions = student["ServerApp"]["jpserver_extensions"]
    assert extensions["nbgrader.server_extensions.formgrader"] is False
    tracked = subprocess.run(
        ["git", "ls-files", "hub/singleuser"], cwd=ROOT, capture_output=True, text=True
    ).stdout.split()
    if tracked:  # a git checkout: the files are committed, not only on this disk
        assert "hub/singleuser/student/jupyter_server_config.json" in tracked
