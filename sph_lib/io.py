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

The temporary file is named ``.<name>.<pid>.<random>.tmp`` after the target and the process
that writes it. A run killed mid-write (``kill -9``, a power cut) cannot delete its own; the
next write to the same target deletes every such file whose process no longer runs, or that
nobody has touched for an hour (a writer on another machine or in another PID namespace).
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import re
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np

from ._validation import (
    _describe,
    as_masses,
    as_path,
    as_positive_scalar,
    as_real_array,
    ndim,
)
from .density import DensitySweep
from .kernels import Kernel, get_kernel

__all__ = ["atomic_write", "read_results", "remove_stale_temporaries", "write_results"]

_TITLE = "sph_lib 1D SPH density estimate (exercise 2, equations 1-3)"
_STALE_AFTER = 3600.0
"""Seconds after which a temporary file of a process we cannot see counts as abandoned."""
_ROWS_PER_CHUNK = 1 << 14
"""Table rows formatted at a time: the text of a huge table is never all in memory."""


def _default_mode() -> int:
    """Permissions of a newly created file under the current umask (0o666 & ~umask)."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _process_is_running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # someone else's process, or a pid we cannot ask about: leave its file
    return True


def remove_stale_temporaries(target: Path) -> list[Path]:
    """Delete the abandoned temporary files of earlier writes to ``target``.

    A temporary file ``.<name>.<pid>.<random>.tmp`` is abandoned when process ``pid`` no
    longer runs, or when it has not been modified for an hour.

    Parameters
    ----------
    target : pathlib.Path
        The file whose temporaries to look for (in its folder).

    Returns
    -------
    list of pathlib.Path
        The files removed.
    """
    pattern = re.compile(rf"\.{re.escape(target.name)}\.(\d+)\.[A-Za-z0-9_]+\.tmp")
    removed = []
    try:
        entries = list(os.scandir(target.parent))
    except OSError:
        return removed
    now = time.time()
    for entry in entries:
        match = pattern.fullmatch(entry.name)
        if match is None or int(match.group(1)) == os.getpid():
            continue
        try:
            old = now - entry.stat(follow_symlinks=False).st_mtime > _STALE_AFTER
            if old or not _process_is_running(int(match.group(1))):
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:
            continue  # gone already, or not ours to delete
    return removed


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike[str], mode: str = "w") -> Iterator[IO]:
    """Open a temporary file next to ``path`` and rename it over ``path`` on success.

    The temporary file is ``.<name>.<pid>.<random>.tmp``; abandoned ones of earlier writes to
    ``path`` (their process gone, or untouched for an hour) are deleted first
    (:func:`remove_stale_temporaries`).

    Parameters
    ----------
    path : str or path-like
        Final location. Its folder must exist.
    mode : str, default "w"
        ``"w"`` for text (UTF-8), ``"wb"`` for bytes.

    Yields
    ------
    file object
        The temporary file to write to. If the block raises, it is deleted and ``path`` is
        left as it was.

    Raises
    ------
    ValueError
        If ``mode`` is neither ``"w"`` nor ``"wb"``, ``path`` is not a file name, its folder
        does not exist or it is a folder itself.
    OSError
        If the file system refuses the write (read-only, no space left): ``path`` is then
        left as it was and no temporary file stays behind.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {_describe(mode)}")
    target = as_path(path)
    if not target.parent.is_dir():
        raise ValueError(f"path must be in an existing folder, got {str(target)!r}")
    if target.is_dir():
        raise ValueError(f"path must be a file, got {str(target)!r}, which is a folder")
    remove_stale_temporaries(target)
    fd, tmp_name = tempfile.mkstemp(
        prefix=f".{target.name}.{os.getpid()}.", suffix=".tmp", dir=target.parent
    )
    try:
        with os.fdopen(fd, mode, **({"encoding": "utf-8"} if mode == "w" else {})) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        # mkstemp makes the file private (0600); give it the permissions a plain open() would,
        # or keep those of the file it replaces
        os.chmod(tmp_name, target.stat().st_mode & 0o7777 if target.exists() else _default_mode())
        os.replace(tmp_name, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp_name)
        raise


def _checked_sweep(sweep: Any) -> DensitySweep:
    """``sweep`` if :func:`read_results` could read back what it holds; else a ValueError."""
    if not isinstance(sweep, DensitySweep):
        raise ValueError(
            f"sweep must be a DensitySweep (from sweep_eta or read_results), got "
            f"{_describe(sweep)} ({type(sweep).__name__})"
        )
    x = as_real_array(sweep.x, "sweep.x")
    rho = as_real_array(sweep.rho, "sweep.rho")
    if x.ndim != 1 or x.size < 1:
        raise ValueError(f"sweep.x must be a 1D array of positions, got shape {x.shape}")
    etas = _positive_values(sweep.etas, "sweep.etas")
    hs = _positive_values(sweep.smoothing_lengths, "sweep.smoothing_lengths")
    if not etas or len(hs) != len(etas):
        raise ValueError(
            f"sweep must hold one h per eta and at least one eta, got {len(etas)} eta and "
            f"{len(hs)} h"
        )
    if rho.shape != (x.size, len(etas)):
        raise ValueError(
            f"sweep.rho must have shape (n, number of eta) = ({x.size}, {len(etas)}), "
            f"got {rho.shape}"
        )
    if ndim(sweep.mass) != 0:
        raise ValueError(f"sweep.mass must be a single mass, got {_describe(sweep.mass)}")
    as_masses(sweep.mass, x.size, "sweep.mass")
    if not isinstance(sweep.kernel, Kernel) or sweep.kernel.name not in _known_kernels():
        raise ValueError(
            f"sweep.kernel must be one of the library's kernels, got {_describe(sweep.kernel)}"
        )
    return sweep


def _positive_values(values: Any, name: str) -> list[float]:
    if not isinstance(values, tuple | list | np.ndarray) or ndim(values) != 1:
        raise ValueError(f"{name} must be a sequence of numbers, got {_describe(values)}")
    return [as_positive_scalar(v, name) for v in values]


def _known_kernels() -> tuple[str, ...]:
    from .kernels import KERNELS

    return tuple(KERNELS)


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
        If ``path`` is not a file name in an existing folder, or ``sweep`` holds anything
        :func:`read_results` would refuse (checked before anything is written).
    OSError
        If the file system refuses the write; the old file, if any, is then left as it was.
    """
    target = as_path(path)
    sweep = _checked_sweep(sweep)
    kernel = sweep.kernel
    header = [
        _TITLE,
        f"n = {sweep.n}",
        f"mass = {float(sweep.mass)!r}",
        f"kernel = {kernel.name}, support = {kernel.support!r} h, "
        f"sigma_1D = {kernel.normalisation_text[1]} = {kernel.normalisation(1)!r}",
        "eta = " + " ".join(repr(float(e)) for e in sweep.etas),
        "h = " + " ".join(repr(float(h)) for h in sweep.smoothing_lengths),
        "columns: x " + " ".join(f"rho(eta={float(e)!r})" for e in sweep.etas),
    ]
    table = np.column_stack([np.asarray(sweep.x, dtype=float), np.asarray(sweep.rho, float)])
    with atomic_write(target) as handle:
        handle.writelines(f"# {line}\n" for line in header)
        for start in range(0, table.shape[0], _ROWS_PER_CHUNK):
            rows = table[start : start + _ROWS_PER_CHUNK].tolist()
            handle.writelines(" ".join(map(repr, row)) + "\n" for row in rows)
    return target


def _header_value(source: Path, fields: dict[str, tuple[int, str]], key: str, parse: Any) -> Any:
    number, text = fields[key]
    try:
        return parse(text)
    except ValueError as error:
        raise ValueError(
            f"{source}: line {number}: bad header value {key} = {text!r} ({error})"
        ) from None


def _positive_numbers(text: str) -> tuple[float, ...]:
    values = tuple(float(v) for v in text.split())
    if not values:
        raise ValueError("no numbers")
    for v in values:
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{v!r} is not a finite number > 0")
    return values


def _count(text: str) -> int:
    n = int(text)
    if n < 1:
        raise ValueError("must be >= 1")
    return n


def _mass(text: str) -> float:
    mass = float(text)
    if not (math.isfinite(mass) and mass >= 0):
        raise ValueError("must be a finite number >= 0")
    return mass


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
        If ``path`` is not a file name or not an existing file, or the file is not UTF-8
        text, has no sph_lib header, a bad header value, a cell that is not a finite number,
        a row of the wrong length, or a table that does not match its header. The message
        names the file and, where there is one, the line.
    """
    source = as_path(path)
    if not source.is_file():
        raise ValueError(f"path must be an existing results file, got {str(source)!r}")
    try:
        text = source.read_bytes().decode("utf-8")
    except UnicodeDecodeError as error:
        line = source.read_bytes()[: error.start].count(b"\n") + 1
        raise ValueError(f"{source}: line {line} is not UTF-8 text: not a results file") from None
    except OSError as error:
        raise ValueError(f"{source}: cannot be read: {error.strerror}") from None
    if "\x00" in text:
        line = text[: text.index("\x00")].count("\n") + 1
        raise ValueError(f"{source}: line {line} holds a NUL byte: not a results file")
    lines = text.splitlines()
    if text and not text.endswith("\n"):
        raise ValueError(
            f"{source}: line {len(lines)} stops without an end of line: the file is truncated"
        )
    fields: dict[str, tuple[int, str]] = {}
    body = len(lines)
    for number, line in enumerate(lines, start=1):
        if not line.startswith("#"):
            body = number - 1
            break
        key, sep, value = line[1:].strip().partition(" = ")
        if sep:
            fields[key] = (number, value)
    missing = [key for key in ("n", "mass", "kernel", "eta", "h") if key not in fields]
    if missing:
        raise ValueError(
            f"{source} is not an sph_lib results file: no {', '.join(missing)} in header"
        )
    n = _header_value(source, fields, "n", _count)
    mass = _header_value(source, fields, "mass", _mass)
    etas = _header_value(source, fields, "eta", _positive_numbers)
    hs = _header_value(source, fields, "h", _positive_numbers)
    kernel = _header_value(source, fields, "kernel", lambda t: get_kernel(t.split(",")[0].strip()))
    if len(hs) != len(etas):
        raise ValueError(
            f"{source}: line {fields['h'][0]}: header has {len(etas)} eta but {len(hs)} h"
        )
    width = 1 + len(etas)
    table = np.empty((0, width))
    start = 0  # offset of the first table line in text
    for _ in range(body):
        start = text.index("\n", start) + 1
    rows = text[start:]
    if rows.strip():
        try:
            table = np.loadtxt(io.StringIO(rows), ndmin=2, comments="#")
            good = table.shape[1] == width and bool(np.isfinite(table).all())
        except ValueError:
            good = False
        if not good:
            _raise_for_first_bad_row(source, lines, body, width)
    if table.shape[0] != n:
        raise ValueError(
            f"{source}: header says n = {n} and {len(etas)} eta value(s), "
            f"but the table has shape {table.shape}"
        )
    return DensitySweep(
        x=table[:, 0].copy(),
        etas=etas,
        smoothing_lengths=hs,
        rho=table[:, 1:].copy(),
        kernel=kernel,
        mass=mass,
    )


def _raise_for_first_bad_row(source: Path, lines: list[str], body: int, width: int) -> None:
    """Find the first row numpy refused and say why, with the file and the line."""
    for number in range(body + 1, len(lines) + 1):
        cells = lines[number - 1].split("#")[0].split()
        if not cells:
            continue
        if len(cells) != width:
            raise ValueError(
                f"{source}: line {number} has {len(cells)} column(s), expected {width} "
                f"(x and one density per eta): truncated or not a results file"
            )
        for cell in cells:
            try:
                value = float(cell)
            except ValueError:
                raise ValueError(
                    f"{source}: line {number}: {_describe(cell)} is not a number"
                ) from None
            if not math.isfinite(value):
                raise ValueError(f"{source}: line {number}: {cell!r} is not a finite number")
    raise ValueError(f"{source}: the table cannot be read as numbers")
