"""The command-line run, end to end in a temporary folder, as a user would call it."""

import errno
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

import sph_lib as sph
from sph_lib import cli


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
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch, args, message):
    status, out, err = run_here(tmp_path, capsys, monkeypatch, *args, "--out", "out")
    assert status == 2
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("sph-density: error: ") and message in lines[0]
    assert not (tmp_path / "out").exists()


def test_bad_input_from_the_shell_is_one_line_and_exit_2(tmp_path):
    """The cases above in this process; one through the real program, argv to exit status."""
    result = run("--eta", "1", "-2", "--out", "out", cwd=tmp_path)
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr == (
        "sph-density: error: argument --eta: must be a finite number > 0, got '-2' (see --help)\n"
    )
    assert not (tmp_path / "out").exists()


def test_out_that_is_a_file(tmp_path):
    (tmp_path / "taken").write_text("")
    result = run("--out", "taken", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "--out 'taken'" in result.stderr


# the command line under faults, one line on stderr and exit 2
def run_in_process(capsys, *args):
    try:
        status = cli.main([*args])
    except SystemExit as exit:  # argparse's own refusals end the program
        status = exit.code
    out, err = capsys.readouterr()
    return status, out, err


def run_here(folder, capsys, monkeypatch, *args):
    """The command line in this process, in ``folder`` (a new interpreter costs seconds)."""
    monkeypatch.chdir(folder)
    return run_in_process(capsys, *args)


def one_error_line(err):
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("sph-density: error: "), err
    return lines[0]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--eta", "1e-307"], "argument --eta: must be between 1e-100 and 1e+100, got '1e-307'"),
        (["--eta", "1e101"], "argument --eta: must be between 1e-100 and 1e+100, got '1e101'"),
        (["--eta", "1e-20"], "eta is too small for the positions in x: eta = 1e-20 times"),
        (["--n", "10" + "0" * 12], "--n = 10000000000000 needs about 2.56 PB of memory, more than"),
        (["--n", "1" + "0" * 400], "needs about 1e308+ bytes of memory"),
    ],
)
def test_extreme_arguments_are_one_line_and_exit_2(tmp_path, capsys, monkeypatch, args, message):
    status, out, err = run_here(tmp_path, capsys, monkeypatch, *args, "--out", "out")
    assert status == 2 and out == ""
    assert message in one_error_line(err)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("suffix", [".txt", ".png"])
def test_a_target_that_is_a_folder(tmp_path, suffix):
    (tmp_path / "out" / f"sph_density_n10{suffix}").mkdir(parents=True)
    result = run("--n", "10", "--out", "out", cwd=tmp_path)
    assert result.returncode == 2 and result.stdout == ""
    line = one_error_line(result.stderr)
    assert f"cannot write {Path('out') / f'sph_density_n10{suffix}'}: it is a folder" in line


@pytest.mark.parametrize(
    "code, text",
    [(errno.EACCES, "Permission denied"), (errno.EROFS, "Read-only file system")],
)
def test_an_out_folder_that_cannot_be_written(tmp_path, capsys, monkeypatch, code, text):
    """Root ignores permission bits, so the refusal is injected where the file is created."""

    def refuse(*_args, **kwargs):
        raise OSError(code, os.strerror(code), str(Path(kwargs["dir"]) / ".tmp"))

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    status, out, err = run_in_process(capsys, "--n", "10", "--out", str(tmp_path))
    assert status == 2 and out == ""
    assert f"cannot write {tmp_path / '.tmp'}: {text}" in one_error_line(err)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_out_folder_for_real(tmp_path):
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    try:
        result = run("--n", "10", "--out", "ro", cwd=tmp_path)
    finally:
        out.chmod(0o755)
    assert result.returncode == 2 and "Permission denied" in one_error_line(result.stderr)


@pytest.mark.parametrize("stage", ["txt", "png"])
def test_a_full_disk(tmp_path, capsys, monkeypatch, stage):
    """ENOSPC at the txt or at the png: one line, exit 2, no half file, no temporary."""
    (tmp_path / "sph_density_n10.txt").write_text("old\n")
    real_fsync, calls = os.fsync, []

    def fsync(fd):
        calls.append(fd)
        if stage == "txt" or len(calls) == 2:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    status, out, err = run_in_process(capsys, "--n", "10", "--out", str(tmp_path))
    assert status == 2 and out == ""
    assert "No space left on device" in one_error_line(err)
    names = sorted(p.name for p in tmp_path.iterdir())
    if stage == "txt":
        assert names == ["sph_density_n10.txt"]
        assert (tmp_path / "sph_density_n10.txt").read_text() == "old\n"
    else:
        assert names == ["sph_density_n10.txt"]  # the table is whole, the picture never half
        assert sph.read_results(tmp_path / "sph_density_n10.txt").n == 10


def test_ctrl_c_in_process_is_quiet_with_status_130(tmp_path, capsys, monkeypatch):
    def interrupted(*_args, **_kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "sweep_eta", interrupted)
    assert run_in_process(capsys, "--out", str(tmp_path)) == (130, "", "")


def test_ctrl_c_during_the_write_is_quiet_and_leaves_nothing_half(tmp_path):
    """A real SIGINT while the table of 3 10^5 rows is being written."""
    out = tmp_path / "out"
    child = subprocess.Popen(
        [sys.executable, "-m", "sph_lib", "--n", "300000", "--eta", "1.2", "--out", "out"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 100
    while not (out.is_dir() and any(p.name.endswith(".tmp") for p in out.iterdir())):
        assert child.poll() is None and time.monotonic() < deadline, "the write never started"
        time.sleep(0.01)
    child.send_signal(signal.SIGINT)
    stdout, stderr = child.communicate(timeout=60)
    assert child.returncode == 130
    assert stdout == "" and stderr == ""
    assert list(out.iterdir()) == []  # no table, no picture, no temporary
