"""Benchmark of the per-particle-h paths and of interpolation, as ratios to one fixed-h density.

On jittered positions (+-0.3 spacing) at eta = 1.2 and N = 10^4 .. 10^6 (``--max-exponent``),
the median time of

* ``density(x, h)`` with the exercise's one h (the baseline of every ratio),
* ``density(x, h_i)`` with one h per particle: all equal to h (the cost of the gather form
  alone), and the adaptive h (17 % larger on average here, so more neighbours),
* ``adaptive_smoothing_lengths(x, 1, eta)`` (the whole solve, and its iterations),
* ``interpolate(x, h, A, rho=rho)`` and ``gradient(x, h, A, rho=rho)`` in each form, with rho
  given (the sums alone; without it each call adds one density),

all measured in the same process, interleaved round by round so that a load on the machine
falls on every column alike. The targets (docs/speed.md): array h within 1.5x of fixed h,
the adaptive solve within 8x, interpolate and gradient within 1.5x of density on the same
input.

Usage: ``python benchmarks/bench_interpolation.py [--max-exponent 6] [--eta 1.2] [--rounds 7]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

import sph_lib as sph


def interleaved_medians(functions: dict[str, Callable[[], object]], rounds: int) -> dict:
    """Median seconds of each function, timed once per round in turn."""
    times: dict[str, list[float]] = {name: [] for name in functions}
    for _ in range(rounds):
        for name, function in functions.items():
            start = time.perf_counter()
            function()
            times[name].append(time.perf_counter() - start)
    return {name: statistics.median(values) for name, values in times.items()}


COLUMNS = [
    "density",
    "h_i = h",
    "array h",
    "adaptive",
    "interp",
    *sph.GRADIENT_FORMS,
    "interp h_i",
    "grad h_i",
]


def one_size(n: int, eta: float, rounds: int) -> tuple[int, dict[str, float]]:
    """Iterations of the adaptive solve and the median of every column, for N = n."""
    x = sph.jittered_positions(n, 0.3, seed=n)
    h = sph.smoothing_length(x, eta)
    solved = sph.adaptive_smoothing_lengths(x, m=1.0, eta=eta)
    field = np.sin(2 * np.pi * x)
    rho = sph.density(x, h)
    same = np.full(n, h)
    functions: dict[str, Callable[[], object]] = {
        "density": lambda: sph.density(x, h),
        "h_i = h": lambda: sph.density(x, same),
        "array h": lambda: sph.density(x, solved.h),
        "adaptive": lambda: sph.adaptive_smoothing_lengths(x, m=1.0, eta=eta),
        "interp": lambda: sph.interpolate(x, h, field, rho=rho),
    }
    for form in sph.GRADIENT_FORMS:
        functions[form] = lambda form=form: sph.gradient(x, h, field, rho=rho, form=form)
    functions["interp h_i"] = lambda: sph.interpolate(x, solved.h, field, rho=solved.rho)
    functions["grad h_i"] = lambda: sph.gradient(x, solved.h, field, rho=solved.rho)
    return solved.iterations, interleaved_medians(functions, rounds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-exponent", type=int, default=6, help="largest N is 10^this")
    parser.add_argument("--eta", type=float, default=1.2, help="eta for h")
    parser.add_argument("--rounds", type=int, default=7, help="timed rounds per function")
    args = parser.parse_args()
    eta = args.eta
    print(
        f"per-particle h and interpolation: jittered positions (+-0.3 spacing), eta = {eta}, "
        f"M4, medians of {args.rounds} interleaved rounds"
    )
    print(f"{'N':>9} {'iter':>4} " + " ".join(f"{c:>10}" for c in COLUMNS))
    for n in [10**k for k in range(4, args.max_exponent + 1)]:
        iterations, medians = one_size(n, eta, args.rounds)
        print(f"{n:>9} {iterations:>4} " + " ".join(f"{1e3 * medians[c]:8.2f}ms" for c in COLUMNS))
        base = medians["density"]
        print(f"{'ratio':>9} {'':>4} " + " ".join(f"{medians[c] / base:9.2f}x" for c in COLUMNS))
    print(
        "ratios to density with the exercise's one h; h_i = h: one h per particle, all equal to it;"
        " array h, interp h_i, grad h_i: the adaptive h (rho given to interp and grad)"
    )


if __name__ == "__main__":
    main()
