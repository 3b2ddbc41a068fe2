"""The results .txt: numpy.loadtxt reads it, the round trip is exact, writes are atomic."""

import os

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
