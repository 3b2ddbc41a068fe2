"""Command-line Sod shock tube: ``python -m sph_lib.shock_tube`` or ``sph-shock-tube``.

Runs :func:`~sph_lib.hydro.run_shock_tube` for Sod's states, writes the final particles as a
``.txt`` (x, rho, v, p, u, h and the exact rho, v, p at each x) and a four-panel PNG (SPH
against exact), both atomically, and prints the L1 errors over -0.4 < x < 0.4.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

import numpy as np

from .cli import _fail, _quietly_interrupted, _write_outputs
from .hydro import ShockTubeRun, l1_errors, run_shock_tube
from .io import atomic_write
from .plotting import plot_shock_tube
from .riemann import exact_riemann

__all__ = ["SOD_LEFT", "SOD_RIGHT", "main", "write_shock_tube"]

PROG = "sph-shock-tube"
SOD_LEFT = (1.0, 0.0, 1.0)
SOD_RIGHT = (0.125, 0.0, 0.1)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``sph-shock-tube``.

    Returns
    -------
    argparse.ArgumentParser
        The parser (one-line errors, exit status 2).
    """
    parser = _Parser(
        prog=PROG,
        description="SPH Sod shock tube against the exact Riemann solution (lesson 13).",
    )
    parser.add_argument("--n-left", type=_integer, default=400, help="particles left of x = 0")
    parser.add_argument("--t-end", type=_number, default=0.2, help="end time (default 0.2)")
    parser.add_argument("--out", type=Path, default=Path("results"), help="output folder")
    return parser


def write_shock_tube(path: str | Path, run: ShockTubeRun) -> Path:
    """Write the final particles and the exact solution at their positions, atomically.

    Parameters
    ----------
    path : str or Path
        The ``.txt`` to write; its folder must exist.
    run : ShockTubeRun
        The run.

    Returns
    -------
    Path
        ``path``.
    """
    final = run.final
    exact = exact_riemann(final.x, final.t, run.left, run.right, gamma=run.gamma)
    columns = np.column_stack(
        [final.x, final.rho, final.v, final.p, final.u, final.h, exact.rho, exact.v, exact.p]
    )
    settings = ", ".join(f"{k} = {v}" for k, v in run.settings.items())
    header = "\n".join(
        [
            "sph_lib SPH shock tube (lesson 13)",
            f"left (rho, v, p) = {run.left}, right = {run.right}, gamma = {run.gamma}",
            f"t = {final.t!r}, particles = {final.x.size}, mass = {final.m!r}",
            settings,
            "columns: x rho v p u h rho_exact v_exact p_exact",
        ]
    )
    with atomic_write(path) as handle:
        np.savetxt(handle, columns, fmt="%.17g", header=header)
    return Path(path)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status (0 on success, 2 on bad input or a fault).

    Every error (bad arguments, a folder that cannot be written, a target that is a folder, a
    full disk) is one line on stderr and exit status 2; Ctrl-C ends quietly with 130.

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
        run = run_shock_tube(SOD_LEFT, SOD_RIGHT, n_left=args.n_left, t_end=args.t_end)
    except ValueError as error:
        return _fail(str(error), PROG)
    stem = args.out / f"sod_n{args.n_left}"
    table, picture = stem.with_suffix(".txt"), stem.with_suffix(".png")

    def draw(path: Path) -> None:
        from matplotlib.figure import Figure

        figure = Figure(figsize=(10, 7), layout="constrained")
        plot_shock_tube(run, np.asarray(figure.subplots(2, 2, sharex=True)))
        figure.suptitle(f"Sod shock tube: SPH ({run.x.size} particles) against exact")
        with atomic_write(path, "wb") as handle:
            figure.savefig(handle, format="png", dpi=110)

    failed = _write_outputs(
        args.out, [(table, lambda path: write_shock_tube(path, run)), (picture, draw)], PROG
    )
    if failed is not None:
        return failed

    errors = l1_errors(run)
    print(
        f"Sod shock tube: {run.x.size} particles ({args.n_left} left), t = {run.final.t:g}, "
        f"{run.steps} steps, energy conserved to {run.energy_error:.1e}"
    )
    print(f"L1 errors over -0.4 < x < 0.4 ({errors['count']} particles):")
    for name in ("rho", "v", "p", "u"):
        print(f"  {name:>3} {errors[name]:.5f}")
    print(f"wrote {table}")
    print(f"wrote {picture}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
