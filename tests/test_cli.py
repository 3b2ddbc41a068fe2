"""The command-line run, end to end in a temporary folder, as a user would call it."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sph_lib as sph


def run(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "sph_lib", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_defaults_reproduce_figure_1(tmp_path):
    result = run("--out", "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    table = tmp_path / "out" / "sph_density_n100.txt"
    picture = tmp_path / "out" / "sph_density_n100.png"
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and picture.stat().st_size > 20_000
    data = np.loadtxt(table)
    assert data.shape == (100, 5)
    sweep = sph.read_results(table)
    assert sweep.etas == (0.7, 1.2, 2.0, 3.0)
    out = result.stdout
    assert "n = 100 particles" in out
    # the eta = 1.2 row: edge 77.8678, middle 100.1800 (FACTS.md reference numbers)
    row = next(line.split() for line in out.splitlines() if line.split()[:1] == ["1.2"])
    assert row[2:] == ["5", "77.8678", "100.1800", "0.7773"]
    assert f"wrote {Path('out') / 'sph_density_n100.txt'}" in out
    assert f"wrote {Path('out') / 'sph_density_n100.png'}" in out


def test_options(tmp_path):
    result = run("--n", "40", "--eta", "1", "2.5", "--out", str(tmp_path), cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    sweep = sph.read_results(tmp_path / "sph_density_n40.txt")
    assert sweep.n == 40 and sweep.etas == (1.0, 2.5)


def test_console_script(tmp_path):
    script = shutil.which("sph-density", path=str(Path(sys.executable).parent))
    assert script, "the console script sph-density is not installed in this environment"
    result = subprocess.run(
        [script, "--n", "10", "--eta", "2", "--out", "o"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "o" / "sph_density_n10.txt").is_file()


def test_help_explains_each_option(tmp_path):
    result = run("--help", cwd=tmp_path)
    assert result.returncode == 0
    for option in ("--n N", "--eta ETA", "--out DIR"):
        assert option in result.stdout
    assert "(default: 100)" in result.stdout and "0.7, 1.2, 2.0, 3.0" in result.stdout


@pytest.mark.parametrize(
    "args, message",
    [
        (["--n", "1"], "argument --n: must be an integer >= 2, got 1"),
        (["--n", "2.5"], "argument --n: must be an integer >= 2, got '2.5'"),
        (["--n", "many"], "argument --n: must be an integer >= 2, got 'many'"),
        (["--eta", "0"], "argument --eta: must be a finite number > 0, got '0'"),
        (["--eta", "1", "-2"], "argument --eta: must be a finite number > 0, got '-2'"),
        (["--eta", "nan"], "argument --eta: must be a finite number > 0, got 'nan'"),
        (["--eta", "inf"], "argument --eta: must be a finite number > 0, got 'inf'"),
        (["--eta"], "argument --eta: expected at least one argument"),
        (["--frobnicate"], "unrecognized arguments: --frobnicate"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, message):
    result = run(*args, "--out", "out", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("sph-density: error: ") and message in lines[0]
    assert not (tmp_path / "out").exists()


def test_out_that_is_a_file(tmp_path):
    (tmp_path / "taken").write_text("")
    result = run("--out", "taken", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "--out 'taken'" in result.stderr
