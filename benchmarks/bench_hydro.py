"""Benchmark of the SPH shock tube (sph_lib.hydro).

Prints two tables:

1. the default Sod run (n_left = 400, 450 particles, to t = 0.2): median wall time of repeated
   runs, steps, and microseconds per particle-step;
2. microseconds per particle-step for N = 10^3 .. 10^6 particles, each run for a few steps
   (t_end = a few Courant steps of the left state), with the ratio to the N = 10^3 row measured
   in the same process, and the time of one ``sph_lib.density`` call on the same positions as a
   same-process baseline (one density sum against one full SPH step: the density iteration,
   forces, viscosity, conductivity and the leapfrog).

The cost counted per step is the run's wall time over the number of force evaluations
(steps + 1: the run evaluates the forces once before the first step). The CPU time of the
process is printed next to it: on a shared machine it is far less noisy than the wall time.

Usage: ``python benchmarks/bench_hydro.py [--max-exponent 6] [--repeats 5]``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

import sph_lib as sph
from sph_lib.hydro import run_shock_tube, shock_tube_particles

SOD = ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1))


def _median_time(function, repeats: int) -> tuple[float, float, object]:
    """Median wall time, median CPU time of this process, and the last result."""
    walls, cpus, result = [], [], None
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = function()
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - start_cpu)
    return statistics.median(walls), statistics.median(cpus), result


def default_run(repeats: int) -> None:
    seconds, cpu, run = _median_time(lambda: run_shock_tube(*SOD), repeats)
    per = seconds / ((run.steps + 1) * run.x.size) * 1e6
    print(f"Default Sod run (n_left = 400, {run.x.size} particles, t = 0.2), median of {repeats}:")
    print(f"{'wall s':>9} {'CPU s':>7} {'steps':>6} {'us/particle-step':>17} {'energy error':>13}")
    print(f"{seconds:>9.3f} {cpu:>7.3f} {run.steps:>6d} {per:>17.2f} {run.energy_error:>13.1e}")


def scaling(max_exponent: int, repeats: int) -> None:
    print()
    print("Cost per particle-step against N (a few steps each; median of repeats):")
    header = (
        f"{'N':>9} {'steps':>6} {'wall s':>9} {'us/particle-step':>17} {'CPU us/p-s':>11} "
        f"{'ratio to 1e3':>13} {'CPU ratio':>10} {'density() s':>12} {'step/density':>13}"
    )
    print(header)
    reference = reference_cpu = None
    for exponent in range(3, max_exponent + 1):
        n_total = 10**exponent
        n_left = round(n_total * 8 / 9)
        dx = 0.5 / n_left
        t_end = 4 * 0.3 * 1.2 * dx / math.sqrt(1.4)  # about four Courant steps
        count = repeats if exponent < 6 else max(1, repeats // 2)
        seconds, cpu, run = _median_time(
            lambda n=n_left, t=t_end: run_shock_tube(*SOD, n, t), count
        )
        per = seconds / ((run.steps + 1) * run.x.size) * 1e6
        per_cpu = cpu / ((run.steps + 1) * run.x.size) * 1e6
        reference = reference or per
        reference_cpu = reference_cpu or per_cpu
        x, _, _, _ = shock_tube_particles(*SOD, n_left)
        h = 1.2 * np.where(x < 0, dx, 8 * dx)
        density_seconds, _, _ = _median_time(lambda x=x, h=h: sph.density(x, h), count)
        print(
            f"{run.x.size:>9d} {run.steps:>6d} {seconds:>9.3f} {per:>17.2f} {per_cpu:>11.2f} "
            f"{per / reference:>13.2f} {per_cpu / reference_cpu:>10.2f} {density_seconds:>12.4f} "
            f"{seconds / (run.steps + 1) / density_seconds:>13.1f}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-exponent", type=int, default=6)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    default_run(args.repeats)
    scaling(args.max_exponent, args.repeats)


if __name__ == "__main__":
    main()
