"""Command-line run of the exercise: ``python -m sph_lib`` or ``sph-density``.

Places n particles, computes h and the density for each eta, writes the ``.txt`` and the
figure (the exercise's Figure 1) into a folder and prints the edge and interior densities.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from ._validation import as_count, as_positive_scalar
from .density import DensitySweep, sweep_eta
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
        return as_positive_scalar(text, "eta")
    except ValueError:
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
    for eta, h, edge, middle in sweep.edge_and_interior():
        count = int(neighbour_counts(sweep.x, h, kernel=sweep.kernel)[sweep.n // 2])
        ratio = edge / middle if middle > 0 else float("nan")
        lines.append(
            f"{eta:>6g} {h:>11.5g} {count:>11d} {edge:>11.4f} {middle:>12.4f} {ratio:>12.4f}"
        )
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status (0 on success, 2 on bad input).

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; ``sys.argv[1:]`` when omitted.

    Returns
    -------
    int
        0 when the files were written.
    """
    args = build_parser().parse_args(argv)
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        print(f"{PROG}: error: --out {str(args.out)!r}: {error.strerror}", file=sys.stderr)
        return 2
    try:
        sweep = sweep_eta(uniform_positions(args.n), args.eta)
    except ValueError as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return 2

    stem = args.out / f"sph_density_n{args.n}"
    table = write_results(stem.with_suffix(".txt"), sweep)

    from matplotlib.figure import Figure

    figure = Figure(figsize=(8, 5), layout="constrained")
    plot_density_sweep(sweep, figure.add_subplot())
    picture = stem.with_suffix(".png")
    with atomic_write(picture, "wb") as handle:
        figure.savefig(handle, format="png", dpi=120)

    print("\n".join(_summary(sweep)))
    print(f"wrote {table}")
    print(f"wrote {picture}")
    return 0
