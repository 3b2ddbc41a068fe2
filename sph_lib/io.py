"""Writing and reading the results file: the exercise's ".txt" of positions and densities.

The file is plain text that ``numpy.loadtxt`` reads as it is: ``#`` header lines that say what
was computed, then one row per particle with the position x and one density per eta::

    # sph_lib 1D SPH density estimate (exercise 2, equations 1-3)
    # n = 100
    # mass = 1.0
    # kernel = M4, support = 2.0 h, sigma_1D = 2/3 = 0.6666666666666666
    # eta = 0.7 1.2 2.0 3.0
    # h = 0.007 0.012 0.02 0.03
    # columns: x rho(eta=0.7) rho(eta=1.2) rho(eta=2.0) rho(eta=3.0)
    0.005 95.2... 77.8... 66.6... 61.1...

Numbers are written as Python's shortest round-trip repr, so reading gives back the same
floats bit for bit. Files are written atomically: to a temporary file in the same folder, then
renamed over the target, so an interrupted run leaves the old file or the new one, never half.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

import numpy as np

from .density import DensitySweep
from .kernels import get_kernel

__all__ = ["atomic_write", "read_results", "write_results"]

_TITLE = "sph_lib 1D SPH density estimate (exercise 2, equations 1-3)"


def _default_mode() -> int:
    """Permissions of a newly created file under the current umask (0o666 & ~umask)."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike[str], mode: str = "w") -> Iterator[IO]:
    """Open a temporary file next to ``path`` and rename it over ``path`` on success.

    Parameters
    ----------
    path : str or path-like
        Final location. Its folder must exist.
    mode : str, default "w"
        ``"w"`` for text, ``"wb"`` for bytes.

    Yields
    ------
    file object
        The temporary file to write to. If the block raises, it is deleted and ``path`` is
        left as it was.

    Raises
    ------
    ValueError
        If ``mode`` is neither ``"w"`` nor ``"wb"`` or the folder of ``path`` does not exist.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    target = Path(path)
    if not target.parent.is_dir():
        raise ValueError(f"path must be in an existing folder, got {str(path)!r}")
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, mode) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        # mkstemp makes the file private (0600); give it the permissions a plain open() would,
        # or keep those of the file it replaces
        os.chmod(tmp_name, target.stat().st_mode & 0o7777 if target.exists() else _default_mode())
        os.replace(tmp_name, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp_name)
        raise


def write_results(path: str | os.PathLike[str], sweep: DensitySweep) -> Path:
    """Write positions and densities to a ``.txt`` (the exercise's output step).

    Parameters
    ----------
    path : str or path-like
        File to write; replaced atomically if it exists.
    sweep : DensitySweep
        Positions, eta, h and densities, as made by :func:`~sph_lib.sweep_eta`.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        If the folder of ``path`` does not exist or ``sweep`` is inconsistent.
    """
    if sweep.rho.shape != (sweep.n, len(sweep.etas)):
        raise ValueError(
            f"sweep.rho must have shape (n, number of eta) = ({sweep.n}, {len(sweep.etas)}), "
            f"got {sweep.rho.shape}"
        )
    kernel = sweep.kernel
    header = [
        _TITLE,
        f"n = {sweep.n}",
        f"mass = {sweep.mass!r}",
        f"kernel = {kernel.name}, support = {kernel.support!r} h, "
        f"sigma_1D = {kernel.normalisation_text[1]} = {kernel.normalisation(1)!r}",
        "eta = " + " ".join(repr(float(e)) for e in sweep.etas),
        "h = " + " ".join(repr(float(h)) for h in sweep.smoothing_lengths),
        "columns: x " + " ".join(f"rho(eta={float(e)!r})" for e in sweep.etas),
    ]
    table = np.column_stack([sweep.x, sweep.rho])
    with atomic_write(path) as handle:
        handle.writelines(f"# {line}\n" for line in header)
        handle.writelines(" ".join(map(repr, row)) + "\n" for row in table.tolist())
    return Path(path)


def read_results(path: str | os.PathLike[str]) -> DensitySweep:
    """Read a file written by :func:`write_results` back into a :class:`~sph_lib.DensitySweep`.

    Parameters
    ----------
    path : str or path-like
        The ``.txt`` file.

    Returns
    -------
    DensitySweep
        The same positions, eta, h and densities, float for float.

    Raises
    ------
    ValueError
        If the file is missing, has no sph_lib header, or its columns do not match its header.
    """
    source = Path(path)
    if not source.is_file():
        raise ValueError(f"path must be an existing results file, got {str(path)!r}")
    fields: dict[str, str] = {}
    with source.open() as handle:
        for line in handle:
            if not line.startswith("#"):
                break
            key, sep, value = line[1:].strip().partition(" = ")
            if sep:
                fields[key] = value
    missing = [key for key in ("n", "mass", "kernel", "eta", "h") if key not in fields]
    if missing:
        raise ValueError(
            f"{source} is not an sph_lib results file: no {', '.join(missing)} in header"
        )
    etas = tuple(float(v) for v in fields["eta"].split())
    hs = tuple(float(v) for v in fields["h"].split())
    table = np.loadtxt(source, ndmin=2)
    n = int(fields["n"])
    if table.shape != (n, 1 + len(etas)) or len(hs) != len(etas):
        raise ValueError(
            f"{source}: header says n = {n} and {len(etas)} eta value(s), "
            f"but the table has shape {table.shape}"
        )
    return DensitySweep(
        x=table[:, 0].copy(),
        etas=etas,
        smoothing_lengths=hs,
        rho=table[:, 1:].copy(),
        kernel=get_kernel(fields["kernel"].split(",")[0]),
        mass=float(fields["mass"]),
    )
