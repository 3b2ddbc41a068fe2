"""Benchmark of the SPH hydro driver (sph_lib.hydro): shock tube, Jeans modes, cold collapse.

Prints four tables:

1. the default Sod run (n_left = 400, 450 particles, to t = 0.2): median wall and CPU time of
   repeated runs, steps, microseconds per particle-step;
2. the cost of one step at N = 22,500 and 112,500 particles (n_left = 20,000 and 100,000: the
   difference of a run of about 24 Courant steps and one of about 4, per step, so that the
   first density solve of the set-up is left out and shown apart) in units of one fixed-h
   density pass of the same particles (``sph_lib.density`` at h = 1.2 times the mean
   spacing), measured in the same process;
3. ``run_jeans`` at 128 particles per wavelength for k/k_J = 0.25 .. 4 and ``run_cold_collapse``
   at n = 256, as a lesson calls them: time, steps, the error against theory, conservation;
4. with ``--convergence``: the Jeans error at 32, 64, 128, 256 particles per wavelength and its
   ratio per doubling.

The CPU time of the process is printed next to the wall time: on a shared machine it is far
less noisy. Works on any version of the library with the keyword arguments used here (tables 1
and 2 run on the single-module shock tube too, for before/after).

Usage: ``python benchmarks/bench_hydro.py [--repeats 5] [--convergence] [--skip-gravity]``.
"""

from __future__ import annotations

import argparse
import itertools
import math
import statistics
import time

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


def step_cost(repeats: int) -> None:
    print()
    print("One step in fixed-h density passes of the same particles (median of repeats):")
    print("  (a step: the difference of a run of about 24 Courant steps and one of about 4, per")
    print("  step, so the set-up's first density solve is left out; it is shown apart)")
    print(
        f"{'N':>9} {'steps':>6} {'s/step':>9} {'CPU s/step':>11} {'density s':>10} "
        f"{'CPU dens s':>11} {'step/density':>13} {'CPU ratio':>10} {'first solve s':>14}"
    )
    for n_left in (20_000, 100_000):
        dx = 0.5 / n_left
        courant_step = 0.3 * 1.2 * dx / math.sqrt(1.4)
        runs = [
            _median_time(lambda n=n_left, t=t_end: run_shock_tube(*SOD, n_left=n, t_end=t), repeats)
            for t_end in (4 * courant_step, 24 * courant_step)
        ]
        (wall_a, cpu_a, run_a), (wall_b, cpu_b, run_b) = runs
        steps = run_b.steps - run_a.steps
        per_step, per_step_cpu = (wall_b - wall_a) / steps, (cpu_b - cpu_a) / steps
        first = wall_a - run_a.steps * per_step
        x, _, _, _ = shock_tube_particles(*SOD, n_left=n_left)
        h = 1.2 / x.size
        dens, dens_cpu, _ = _median_time(lambda x=x, h=h: sph.density(x, h), repeats)
        print(
            f"{x.size:>9d} {run_b.steps:>6d} {per_step:>9.4f} {per_step_cpu:>11.4f} "
            f"{dens:>10.4f} {dens_cpu:>11.4f} {per_step / dens:>13.1f} "
            f"{per_step_cpu / dens_cpu:>10.1f} {first:>14.3f}"
        )


def lesson_runs(repeats: int) -> None:
    print()
    print("Jeans modes at 128 particles per wavelength and the cold collapse at n = 256:")
    print(
        f"{'run':>22} {'wall s':>8} {'CPU s':>7} {'steps':>6} {'error':>10} "
        f"{'energy':>9} {'momentum':>9}"
    )
    total_wall = total_cpu = 0.0
    for ratio in (0.25, 0.5, 0.75, 0.9, 1.5, 2.0, 4.0):
        wall, cpu, run = _median_time(lambda r=ratio: sph.run_jeans(r, 128), repeats)
        total_wall, total_cpu = total_wall + wall, total_cpu + cpu
        kind = "growth" if run.unstable else "frequency"
        print(
            f"{f'k/kJ = {ratio} ({kind})':>22} {wall:>8.3f} {cpu:>7.3f} {run.evolution.steps:>6d} "
            f"{run.relative_error:>+10.3%} {run.energy_error:>9.1e} {run.momentum_error:>9.1e}"
        )
    wall, cpu, run = _median_time(lambda: sph.run_cold_collapse(256), repeats)
    total_wall, total_cpu = total_wall + wall, total_cpu + cpu
    crossing = run.crossing_time / run.crossing_time_theory - 1
    print(
        f"{'cold collapse n = 256':>22} {wall:>8.3f} {cpu:>7.3f} {run.evolution.steps:>6d} "
        f"{crossing:>+10.1e} {run.energy_error:>9.1e} {run.momentum_error:>9.1e}"
    )
    print(
        f"  (collapse: error = crossing time / theory - 1; positions within "
        f"{run.error_in_spacings(0.99):.1e} spacings of Zel'dovich up to 0.99 t_c)"
    )
    print(f"  all eight runs: {total_wall:.2f} s wall, {total_cpu:.2f} s CPU")


def convergence() -> None:
    print()
    print("Jeans error (measured / theory - 1) against particles per wavelength, no viscosity:")
    counts = (32, 64, 128, 256)
    print(f"{'k/kJ':>6} " + " ".join(f"{n:>10d}" for n in counts) + "   ratios per doubling")
    for ratio in (0.25, 0.5, 0.75, 0.9, 1.5, 2.0, 4.0):
        errors = [sph.run_jeans(ratio, n).relative_error for n in counts]
        ratios = [abs(a / b) for a, b in itertools.pairwise(errors)]
        print(
            f"{ratio:>6} "
            + " ".join(f"{e:>+10.4%}" for e in errors)
            + "   "
            + " ".join(f"{r:.2f}" for r in ratios)
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--convergence", action="store_true")
    parser.add_argument("--skip-gravity", action="store_true", help="tables 1 and 2 only")
    args = parser.parse_args()
    default_run(args.repeats)
    step_cost(max(1, args.repeats // 2))
    if not args.skip_gravity:
        lesson_runs(max(1, args.repeats // 2))
    if args.convergence:
        convergence()


if __name__ == "__main__":
    main()
