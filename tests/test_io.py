"""The results .txt: numpy.loadtxt reads it, the round trip is exact, writes are atomic."""

import errno
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np
import pytest

import sph_lib as sph
from sph_lib.io import atomic_write


@pytest.fixture
def sweep():
    rng = np.random.default_rng(4)
    return sph.sweep_eta(rng.random(137), [0.7, 1.2, 2.0])


def test_round_trip_is_exact(tmp_path, sweep):
    path = sph.write_results(tmp_path / "out.txt", sweep)
    back = sph.read_results(path)
    np.testing.assert_array_equal(back.x, sweep.x)
    np.testing.assert_array_equal(back.rho, sweep.rho)
    assert back.etas == sweep.etas
    assert back.smoothing_lengths == sweep.smoothing_lengths
    assert back.kernel is sph.M4 and back.mass == 1.0 and back.n == 137


def test_plain_loadtxt_reads_it_and_the_header_says_what_it_is(tmp_path, sweep):
    path = sph.write_results(tmp_path / "out.txt", sweep)
    table = np.loadtxt(path)
    assert table.shape == (137, 4)
    np.testing.assert_array_equal(table[:, 0], sweep.x)
    header = [line for line in path.read_text().splitlines() if line.startswith("#")]
    text = "\n".join(header)
    assert "# n = 137" in text
    assert "sigma_1D = 2/3 = 0.6666666666666666" in text
    assert "# eta = 0.7 1.2 2.0" in text
    assert "# h = " + " ".join(repr(h) for h in sweep.smoothing_lengths) in text
    assert "columns: x rho(eta=0.7) rho(eta=1.2) rho(eta=2.0)" in text


def test_an_interrupted_write_leaves_the_old_file(tmp_path, sweep, monkeypatch):
    path = tmp_path / "out.txt"
    path.write_text("old results\n")

    def killed(_fd):
        raise KeyboardInterrupt  # as if the run was stopped after writing, before the rename

    monkeypatch.setattr(os, "fsync", killed)
    with pytest.raises(KeyboardInterrupt):
        sph.write_results(path, sweep)
    assert path.read_text() == "old results\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]  # no temporary left


def test_atomic_write_on_error_inside_the_block(tmp_path):
    path = tmp_path / "a.bin"
    with pytest.raises(RuntimeError), atomic_write(path, "wb") as handle:
        handle.write(b"half")
        raise RuntimeError("disk full")
    assert not path.exists() and list(tmp_path.iterdir()) == []
    with atomic_write(path, "wb") as handle:
        handle.write(b"whole")
    assert path.read_bytes() == b"whole"


def test_bad_files(tmp_path):
    with pytest.raises(ValueError, match="path must be an existing results file"):
        sph.read_results(tmp_path / "missing.txt")
    other = tmp_path / "other.txt"
    other.write_text("1 2\n3 4\n")
    with pytest.raises(ValueError, match="not an sph_lib results file: no n, mass, kernel"):
        sph.read_results(other)
    with pytest.raises(ValueError, match="path must be in an existing folder"):
        sph.write_results(tmp_path / "no" / "such" / "dir.txt", sph.sweep_eta([0.1, 0.2], [1]))


def test_truncated_file_is_reported(tmp_path, sweep):
    path = sph.write_results(tmp_path / "out.txt", sweep)
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:-5]) + "\n")
    with pytest.raises(ValueError, match=r"header says n = 137 .* table has shape \(132, 4\)"):
        sph.read_results(path)


def test_written_files_get_normal_permissions(tmp_path):
    """Not mkstemp's private 0600: readable as a plain open() would make it, or as before."""
    umask = os.umask(0o022)
    try:
        path = tmp_path / "new.txt"
        with atomic_write(path) as handle:
            handle.write("x")
        assert path.stat().st_mode & 0o777 == 0o644
        path.chmod(0o640)
        with atomic_write(path) as handle:
            handle.write("y")
        assert path.stat().st_mode & 0o777 == 0o640
    finally:
        os.umask(umask)


# every bad file is one sentence naming the file and the line
def _corrupt(tmp_path, sweep, change):
    path = sph.write_results(tmp_path / "out.txt", sweep)
    data = change(path.read_bytes())
    path.write_bytes(data)
    return path


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda b: bytes(range(256)) * 8, r"out\.txt: line 2 is not UTF-8 text"),
        (lambda b: b + b"\xff\xfe 1 2 3 4\n", r"out\.txt: line 145 is not UTF-8 text"),
        (lambda b: b.replace(b"\n", b"\x00", 1), r"out\.txt: line 1 holds a NUL byte"),
        (lambda b: b[:-7], r"out\.txt: line 144 stops without an end of line: the file is trunc"),
        (lambda b: b[: b.index(b"\n", 2000)] + b" 5\n", r"out\.txt: line \d+ has 5 column\(s\)"),
        (lambda b: b.replace(b"\n0.", b"\nzz0.", 1), r"out\.txt: line 8: 'zz0\.\d+' is not a num"),
        (lambda b: b.replace(b"\n0.", b"\nnan 0.", 1)[:-1] + b"\n", r"out\.txt: line 8 has 5"),
        (lambda b: b + b"inf 1 2 3\n", r"out\.txt: line 145: 'inf' is not a finite number"),
        (lambda b: b.replace(b"# n = 137", b"# n = ten"), r"out\.txt: line 2: bad header value n"),
        (lambda b: b.replace(b"# n = 137", b"# n = -1"), r"out\.txt: line 2: bad header value n"),
        (lambda b: b.replace(b"# mass = 1.0", b"# mass = -3"), r"line 3: bad header value mass"),
        (lambda b: b.replace(b"# eta = 0.7", b"# eta = x"), r"txt: line 5: bad header value eta"),
        (lambda b: b.replace(b"# h = ", b"# h = 0 "), r"out\.txt: line 6: bad header value h"),
        (lambda b: b.replace(b"# h = ", b"# h = 0.1 "), r"line 6: header has 3 eta but 4 h"),
        (lambda b: b.replace(b"kernel = M4", b"kernel = M9"), r"line 4: bad header value kernel"),
    ],
    ids=lambda v: v if isinstance(v, str) else "",
)
def test_bad_files_name_the_file_and_the_line(tmp_path, sweep, change, message):
    path = _corrupt(tmp_path, sweep, change)
    with pytest.raises(ValueError, match=message):
        sph.read_results(path)


def test_bad_paths_and_sweeps_are_refused_before_writing(tmp_path, sweep):
    for path, message in [
        (None, r"path must be a file name \(str or path-like\), got None"),
        (3, r"path must be a file name \(str or path-like\), got 3 \(int\)"),
        (b"w.txt", r"path must be a file name as text, not bytes"),
        ("w\x00.txt", r"path must not contain a NUL byte"),
        ("", r"path must be a file name, got an empty string"),
        (tmp_path, r"path must be a file, got .* which is a folder"),
    ]:
        with pytest.raises(ValueError, match=message):
            sph.write_results(path, sweep)
        if path != tmp_path:
            with pytest.raises(ValueError, match=message.replace("a file, got", "an existing")):
                sph.read_results(path)
    with pytest.raises(ValueError, match=r"path must be an existing results file"):
        sph.read_results(tmp_path)
    bad = [
        (None, r"sweep must be a DensitySweep \(from sweep_eta or read_results\), got None"),
        (replace(sweep, smoothing_lengths=sweep.smoothing_lengths[:1]), r"one h per eta"),
        (replace(sweep, rho=sweep.rho[:, :2]), r"sweep\.rho must have shape \(n, number of eta\)"),
        (replace(sweep, rho=np.full_like(sweep.rho, np.nan)), r"sweep\.rho must be finite"),
        (replace(sweep, etas=(0.7, -1.0, 2.0)), r"sweep\.etas must be a finite number > 0"),
        (replace(sweep, mass=-1.0), r"sweep\.mass must be >= 0"),
        (replace(sweep, etas=()), r"at least one eta"),
        (replace(sweep, kernel="M4"), r"sweep\.kernel must be one of the library's kernels"),
    ]
    for wrong, message in bad:
        with pytest.raises(ValueError, match=message):
            sph.write_results(tmp_path / "w.txt", wrong)
    assert list(tmp_path.iterdir()) == []  # nothing written, no temporary left


def test_everything_written_reads_back(tmp_path):
    """Check what you write: a one-particle sweep, a single eta, an extreme mass."""
    for sweep in [
        sph.sweep_eta([0.1, 0.2], 1.0),
        sph.sweep_eta(sph.uniform_positions(50), [1.0], m=1e-300),
        sph.sweep_eta(sph.uniform_positions(50) * 1e90, [3.0], m=1e100),
    ]:
        back = sph.read_results(sph.write_results(tmp_path / "r.txt", sweep))
        np.testing.assert_array_equal(back.rho, sweep.rho)
        assert back.mass == sweep.mass and back.etas == sweep.etas


def _dead_pid():
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_stale_temporaries_are_removed_by_the_next_write(tmp_path, sweep):
    target = tmp_path / "out.txt"
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        dead = tmp_path / f".out.txt.{_dead_pid()}.abc_1234.tmp"  # a writer killed by kill -9
        alive = tmp_path / f".out.txt.{sleeper.pid}.def_5678.tmp"  # a writer still running
        old = tmp_path / f".out.txt.{sleeper.pid}.old_0000.tmp"  # alive, but untouched for 2 h
        other = tmp_path / f".other.txt.{_dead_pid()}.ghi_9012.tmp"  # another target's
        lookalike = tmp_path / f".out.txt.{_dead_pid()}.77.jkl_3456.tmp"  # of "out.txt.<pid>"
        for path in (dead, alive, old, other, lookalike):
            path.write_text("partial")
        os.utime(old, (time.time() - 7200, time.time() - 7200))
        sph.write_results(target, sweep)
        left = {p.name for p in tmp_path.iterdir()}
        assert left == {"out.txt", alive.name, other.name, lookalike.name}
    finally:
        sleeper.kill()
        sleeper.wait()


def test_a_write_killed_with_sigkill_leaves_a_temporary_the_next_write_removes(tmp_path, sweep):
    target = tmp_path / "big.txt"
    target.write_text("old results\n")
    script = (
        "import sys, time, sph_lib\n"
        "from sph_lib.io import atomic_write\n"
        "with atomic_write(sys.argv[1]) as f:\n"
        "    f.write('half a file'); f.flush(); print('writing', flush=True); time.sleep(60)\n"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", script, str(target)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert child.stdout.readline() == "writing\n"
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait()
        child.stdout.close()
    stale = [p.name for p in tmp_path.iterdir() if p.name != "big.txt"]
    assert len(stale) == 1 and stale[0].startswith(f".big.txt.{child.pid}.")
    assert target.read_text() == "old results\n"  # never half a file
    sph.write_results(target, sweep)
    assert [p.name for p in tmp_path.iterdir()] == ["big.txt"]
    assert sph.read_results(target).n == 137


def test_a_full_disk_leaves_the_old_file_and_no_temporary(tmp_path, sweep, monkeypatch):
    path = tmp_path / "out.txt"
    path.write_text("old results\n")

    def full(_fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError, match="No space left on device"):
        sph.write_results(path, sweep)
    assert path.read_text() == "old results\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]
