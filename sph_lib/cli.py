"""Command-line run of the exercise: ``python -m sph_lib`` or ``sph-density``.

Places n particles, computes h and the density for each eta, writes the ``.txt`` and the
figure (the exercise's Figure 1) into a folder and prints the edge and interior densities.
"""

from __future__ import annotations

import argparse
import errno
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NoReturn

from ._validation import SCALE_MAX, SCALE_MIN, as_count, as_positive_scalar, check_allocation
from .density import DensitySweep, sweep_eta
from .index import ParticleIndex
from .io import atomic_write, write_results
from .neighbours import neighbour_counts
from .particles import uniform_positions
from .plotting import plot_density_sweep

__all__ = ["DEFAULT_ETAS", "DEFAULT_N", "main"]

DEFAULT_N = 100
DEFAULT_ETAS = (0.7, 1.2, 2.0, 3.0)
"""Figure 1's four eta: 0.7 is below the ~0.8 breakdown (interior 4 % high); 1.2 is the usual
choice; 2 and 3 show the edge zone widening while the interior stays exact."""

PROG = "sph-density"

BASE_BYTES = 100e6
"""Memory of the interpreter with numpy and matplotlib (measured peak: 75 MB)."""
BYTES_PER_PARTICLE = 64
"""Peak memory per particle before the eta columns (measured: 44 bytes)."""
BYTES_PER_PARTICLE_AND_ETA = 48
"""Peak memory per particle and eta: a density column, the table, the plot (measured: 46 bytes).

Measured as peak resident memory for n = 1e6 with 1, 4 and 8 eta (166, 300, 487 MB) and
n = 3e6 with 4 eta (691 MB); the estimate is a little above every one of them."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``sph-density: error: ...``) and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _count(text: str) -> int:
    try:
        number = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 2, got {text!r}") from None
    try:
        return as_count(number, "n", minimum=2)
    except ValueError as error:
        raise argparse.ArgumentTypeError(f"must be an integer >= 2, got {number}") from error


def _eta(text: str) -> float:
    try:
        number = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}") from None
    try:
        return as_positive_scalar(number, "eta")
    except ValueError:
        if number > 0 and number != float("inf"):
            raise argparse.ArgumentTypeError(
                f"must be between {SCALE_MIN:g} and {SCALE_MAX:g}, got {text!r}"
            ) from None
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}") from None


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``sph-density``.

    Returns
    -------
    argparse.ArgumentParser
        The parser, with ``--n``, ``--eta`` and ``--out``.
    """
    parser = _Parser(
        prog=PROG,
        description=(
            "1D SPH density of n evenly spaced particles of mass 1 in (0, 1), for several "
            "eta (exercise 2, equations 1-3, M4 kernel). Writes a .txt table and a PNG "
            "figure (the exercise's Figure 1) and prints the edge and interior densities."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument(
        "--n",
        type=_count,
        default=DEFAULT_N,
        metavar="N",
        help="number of particles, at positions x_i = (i + 1/2)/n; the interior density is n",
    )
    parser.add_argument(
        "--eta",
        type=_eta,
        nargs="+",
        default=list(DEFAULT_ETAS),
        metavar="ETA",
        help="one or more values of eta in h = eta * mean nearest-neighbour distance",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("results"),
        metavar="DIR",
        help="folder for the .txt and the .png (created if missing)",
    )
    return parser


def _summary(sweep: DensitySweep) -> list[str]:
    lines = [
        f"SPH density: n = {sweep.n} particles of mass {sweep.mass:g}, {sweep.kernel.name} kernel "
        f"(1D normalisation {sweep.kernel.normalisation_text[1]}), expected interior rho = "
        f"{sweep.n * sweep.mass:g}",
        f"{'eta':>6} {'h':>11} {'neighbours':>11} {'rho(edge)':>11} {'rho(middle)':>12} "
        f"{'edge/middle':>12}",
    ]
    index = ParticleIndex(sweep.x)  # sorted once for every eta's count
    for row in sweep.edge_and_interior():
        count = int(neighbour_counts(index, row.h, kernel=sweep.kernel)[sweep.n // 2])
        edge, middle = row.rho_edge, row.rho_interior
        ratio = edge / middle if middle > 0 else float("nan")
        lines.append(
            f"{row.eta:>6g} {row.h:>11.5g} {count:>11d} {edge:>11.4f} {middle:>12.4f} "
            f"{ratio:>12.4f}"
        )
    return lines


def _bytes_needed(n: int, etas: int) -> int:
    """Estimated peak memory of a run (positions, sweep, table, text, figure) in bytes."""
    return int(BASE_BYTES) + n * (BYTES_PER_PARTICLE + BYTES_PER_PARTICLE_AND_ETA * etas)


def _fail(message: str, prog: str = PROG) -> int:
    print(f"{prog}: error: {message}", file=sys.stderr)
    return 2


def _write_outputs(
    out: Path, writers: Sequence[tuple[Path, Callable[[Path], object]]], prog: str = PROG
) -> int | None:
    """Make ``out`` and write each target with its writer; a fault is one line and status 2.

    Shared by the command lines (``sph-density``, ``sph-shock-tube``): a folder that cannot be
    made or written, a target that is a folder, a full disk. None when every file was written.
    """
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        return _fail(f"--out {str(out)!r}: {_why(error)}", prog)
    for target, _ in writers:
        if target.is_dir():
            return _fail(f"cannot write {target}: it is a folder", prog)
    try:
        for target, write in writers:
            write(target)
    except OSError as error:
        name = error.filename if isinstance(error.filename, str) else None
        where = f" {name}" if name else f" in {out}"
        return _fail(f"cannot write{where}: {_why(error)}", prog)
    except (ValueError, MemoryError) as error:
        return _fail(f"cannot write in {out}: {error}", prog)
    return None


def _quietly_interrupted(run: Callable[[], int]) -> int:
    """``run()``, with Ctrl-C ending quietly with status 130 (no traceback)."""
    try:
        return run()
    except KeyboardInterrupt:
        return 130


def _why(error: OSError) -> str:
    return error.strerror or errno.errorcode.get(error.errno or 0, "") or str(error)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status (0 on success, 2 on bad input or a fault).

    Every error (bad arguments, a folder that cannot be written, a full disk, a run too large
    for the memory) is one line on stderr and exit status 2; Ctrl-C ends quietly with 130.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; ``sys.argv[1:]`` when omitted.

    Returns
    -------
    int
        0 when the files were written, 2 on an error, 130 when interrupted.
    """
    return _quietly_interrupted(lambda: _run(argv))


def _run(argv: Sequence[str] | None) -> int:
    args = build_parser().parse_args(argv)
    try:
        check_allocation(_bytes_needed(args.n, len(args.eta)), "--n", args.n)
    except ValueError as error:
        return _fail(str(error))
    try:
        sweep = sweep_eta(uniform_positions(args.n), args.eta)
    except ValueError as error:
        return _fail(str(error))
    stem = args.out / f"sph_density_n{args.n}"
    table, picture = stem.with_suffix(".txt"), stem.with_suffix(".png")

    def draw(path: Path) -> None:
        from matplotlib.figure import Figure

        figure = Figure(figsize=(8, 5), layout="constrained")
        plot_density_sweep(sweep, figure.add_subplot())
        with atomic_write(path, "wb") as handle:
            figure.savefig(handle, format="png", dpi=120)

    failed = _write_outputs(
        args.out, [(table, lambda path: write_results(path, sweep)), (picture, draw)]
    )
    if failed is not None:
        return failed

    print("\n".join(_summary(sweep)))
    print(f"wrote {table}")
    print(f"wrote {picture}")
    return 0
