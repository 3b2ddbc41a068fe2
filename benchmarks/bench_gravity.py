"""Benchmark of sph_lib.gravity: the sheets' field against one fixed-h density pass.

Prints, for N = 10^4 .. 10^6 particles (random positions in the periodic box [0, 1), and the
same positions sorted), the median time of

* ``self_gravity`` (isolated and periodic): a sort, the cumulative mass, O(N log N);
* ``gravitational_energy`` (periodic);
* ``sph_lib.density`` at one h (eta = 1.2 times the mean spacing) on the same positions, the
  same-process baseline: the field should cost at most one such density pass;

with the ratios to the density pass. A last line checks the field against the direct O(N^2)
sum at N = 2000.

Usage: ``python benchmarks/bench_gravity.py [--max-exponent 6] [--repeats 5]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import sph_lib as sph
from sph_lib.gravity import direct_self_gravity


def _median(function, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-exponent", type=int, default=6)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print("Median seconds; ratio = time / one fixed-h density pass of the same positions")
    header = (
        f"{'N':>8} {'order':>7} {'density s':>10} {'isolated s':>11} {'ratio':>6} "
        f"{'periodic s':>11} {'ratio':>6} {'energy s':>9} {'ratio':>6}"
    )
    print(header)
    for exponent in range(4, args.max_exponent + 1):
        n = 10**exponent
        x_random = rng.uniform(0.0, 1.0, n)
        for label, x in (("random", x_random), ("sorted", np.sort(x_random))):
            m, h = 1.0 / n, 1.2 / n
            base = _median(lambda x=x, h=h, m=m: sph.density(x, h, m=m), args.repeats)
            iso = _median(lambda x=x, m=m: sph.self_gravity(x, m=m), args.repeats)
            per = _median(lambda x=x, m=m: sph.self_gravity(x, m=m, box=(0.0, 1.0)), args.repeats)
            energy = _median(
                lambda x=x, m=m: sph.gravitational_energy(x, m=m, box=(0.0, 1.0)), args.repeats
            )
            print(
                f"{n:>8d} {label:>7} {base:>10.4f} {iso:>11.4f} {iso / base:>6.2f} "
                f"{per:>11.4f} {per / base:>6.2f} {energy:>9.4f} {energy / base:>6.2f}"
            )
    x = rng.uniform(0.0, 1.0, 2000)
    masses = rng.uniform(0.5, 1.5, 2000)
    for box in (None, (0.0, 1.0)):
        fast = sph.self_gravity(x, m=masses, box=box)
        direct = direct_self_gravity(x, m=masses, box=box)
        error = np.max(np.abs(fast - direct)) / np.max(np.abs(direct))
        total = abs(np.dot(masses, fast)) / np.dot(masses, np.abs(fast))
        print(
            f"N = 2000, box = {box}: max |g - direct| / max |g| = {error:.1e}, "
            f"|sum m g| / sum m |g| = {total:.1e}"
        )


if __name__ == "__main__":
    main()
