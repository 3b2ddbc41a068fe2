"""The shock-tube command line, end to end in a temporary folder."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sph_lib.shock_tube import main


def run(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "sph_lib.shock_tube", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_module_form_writes_table_and_figure_and_prints_l1(tmp_path):
    result = run("--n-left", "200", "--t-end", "0.2", "--out", "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    table, picture = tmp_path / "out" / "sod_n200.txt", tmp_path / "out" / "sod_n200.png"
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and picture.stat().st_size > 30_000
    data = np.loadtxt(table)
    assert data.shape == (225, 9)  # x rho v p u h and the exact rho v p
    x, rho, rho_exact = data[:, 0], data[:, 1], data[:, 6]
    assert np.all(np.diff(x) > 0)
    inside = np.abs(x) < 0.4
    l1 = np.mean(np.abs(rho[inside] - rho_exact[inside]))
    line = next(s for s in result.stdout.splitlines() if s.split()[:1] == ["rho"])
    assert float(line.split()[1]) == pytest.approx(l1, abs=1e-5)
    assert "L1 errors over -0.4 < x < 0.4 (180 particles)" in result.stdout
    assert f"wrote {Path('out') / 'sod_n200.txt'}" in result.stdout
    assert not [p for p in (tmp_path / "out").iterdir() if p.name.startswith(".")]


def test_console_script_is_installed(tmp_path):
    script = shutil.which("sph-shock-tube", path=str(Path(sys.executable).parent))
    assert script is not None
    result = subprocess.run(
        [script, "--help"], capture_output=True, text=True, timeout=60, cwd=tmp_path
    )
    assert result.returncode == 0 and "--n-left" in result.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--n-left", "3"], "sph-shock-tube: error: n_left must be an integer >= 10, got 3"),
        (["--n-left", "x"], "sph-shock-tube: error: argument --n-left: must be an integer"),
        (["--t-end", "0"], "sph-shock-tube: error: t_end must be a finite number > 0, got 0.0"),
        (["--t-end", "nan"], "sph-shock-tube: error: t_end must be a finite number > 0, got nan"),
        (["--t-end", "1e101"], "sph-shock-tube: error: t_end must be at most 1e+100, got 1e+101"),
        (
            ["--t-end", "1e50"],
            "sph-shock-tube: error: max_steps = 1000000 is too few for t_end = 1e+50: the first",
        ),
        (["--n-left", str(10**30)], f"sph-shock-tube: error: n_left = {10**30} needs about"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, message, capsys):
    try:
        status = main([*args, "--out", str(tmp_path / "out")])
    except SystemExit as stop:  # argparse's own errors exit from inside parse_args
        status = stop.code
    assert status == 2
    err = capsys.readouterr().err
    assert err.strip() == message or err.startswith(message), err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_unwritable_out_is_one_line(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["--n-left", "80", "--t-end", "0.01", "--out", str(blocker / "sub")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("sph-shock-tube: error: --out") and len(err.splitlines()) == 1


def test_python_m_sph_lib_still_runs_the_density_exercise(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "sph_lib", "--out", "out"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0 and "SPH density" in result.stdout
    assert (tmp_path / "out" / "sph_density_n100.txt").exists()


def _in_process(capsys, *args):
    status = main(list(args))
    out, err = capsys.readouterr()
    return status, out, err


def test_a_target_that_is_a_folder_is_one_line(tmp_path, capsys):
    (tmp_path / "sod_n80.png").mkdir()
    status, out, err = _in_process(
        capsys, "--n-left", "80", "--t-end", "0.01", "--out", str(tmp_path)
    )
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and "it is a folder" in err and err.startswith("sph-shock-tube:")


def test_a_full_disk_is_one_line_and_leaves_no_half_file(tmp_path, capsys, monkeypatch):
    import errno
    import os

    def fsync(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", fsync)
    status, out, err = _in_process(
        capsys, "--n-left", "80", "--t-end", "0.01", "--out", str(tmp_path)
    )
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and "No space left on device" in err
    assert list(tmp_path.iterdir()) == []  # neither a half table nor a temporary


def test_ctrl_c_is_quiet_with_status_130(tmp_path, capsys, monkeypatch):
    import sph_lib.shock_tube as shock_tube

    def interrupted(*_args, **_kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(shock_tube, "run_shock_tube", interrupted)
    assert _in_process(capsys, "--out", str(tmp_path)) == (130, "", "")
