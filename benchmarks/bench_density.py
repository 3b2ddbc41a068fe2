"""Benchmark of sph_lib.density against a compiled per-particle loop and the brute force.

Prints, for evenly spaced and for random positions and N = 10^2 .. 10^7, the median time of

* ``sph_lib.density`` (sort once, offsets in sorted order, vectorised numpy),
* a compiled baseline: the same sort, then a C loop that walks out from each particle to 2h
  both ways (compiled here with the system C compiler at ``-O2``; skipped if there is none),
* ``sph_lib.density_bruteforce`` (O(N^2), equation 1 as written; up to N = 10^4),
* ``sph_lib.smoothing_length``,

with the ratios against the baseline and the brute force measured in the same process, the
peak memory of ``density`` (tracemalloc, which sees numpy's buffers) and a log-log plot of time
against N saved to ``benchmarks/output/bench_density.png``.

A second table times the paths beyond the exercise on jittered positions (mirror and periodic
ghosts, Shepard, one h per particle, the M6 kernel, adaptive h), as ratios to ``density``.

Usage: ``python benchmarks/bench_density.py [--max-exponent 7] [--eta 1.2]``.
"""

from __future__ import annotations

import argparse
import ctypes
import shutil
import statistics
import subprocess
import tempfile
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path

import numpy as np

import sph_lib as sph
from sph_lib.neighbours import sorted_order

OUTPUT = Path(__file__).resolve().parent / "output"

C_SOURCE = r"""
#include <stddef.h>
static inline double w(double q) {          /* M4 shape, equation (3) */
    if (q < 1.0) return 1.0 - 1.5 * q * q + 0.75 * q * q * q;
    if (q < 2.0) { double t = 2.0 - q; return 0.25 * t * t * t; }
    return 0.0;
}
void density_walk(const double *x, size_t n, double h, double *rho) {
    const double inv_h = 1.0 / h, reach = 2.0 * h, norm = (2.0 / 3.0) * inv_h;
    for (size_t i = 0; i < n; ++i) {
        double sum = 1.0;                        /* the particle itself, w(0) = 1 */
        for (size_t j = i + 1; j < n && x[j] - x[i] <= reach; ++j) sum += w((x[j] - x[i]) * inv_h);
        for (size_t j = i; j-- > 0 && x[i] - x[j] <= reach;) sum += w((x[i] - x[j]) * inv_h);
        rho[i] = norm * sum;
    }
}
"""


def compile_baseline() -> Callable[[np.ndarray, float], np.ndarray] | None:
    """Compile the C walk-out loop; return a function (x, h) -> rho, or None without a compiler."""
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        return None
    build = Path(tempfile.mkdtemp(prefix="sph_bench_"))
    (build / "walk.c").write_text(C_SOURCE)
    library = build / "walk.so"
    subprocess.run(
        [compiler, "-O2", "-shared", "-fPIC", "-o", str(library), str(build / "walk.c")], check=True
    )
    walk = ctypes.CDLL(str(library)).density_walk
    walk.restype = None
    pointer = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
    walk.argtypes = [pointer, ctypes.c_size_t, ctypes.c_double, pointer]

    def baseline(x: np.ndarray, h: float) -> np.ndarray:
        order = sorted_order(x)  # the same sort as sph_lib.density: skipped if already sorted
        xs = np.ascontiguousarray(x if order is None else x[order])
        rho = np.empty_like(xs)
        walk(xs, xs.size, h, rho)
        if order is None:
            return rho
        result = np.empty_like(rho)
        result[order] = rho
        return result

    return baseline


def median_time(function: Callable[[], object], budget: float = 1.5, max_repeats: int = 9) -> float:
    """Median wall time of ``function`` over up to ``max_repeats`` calls within ``budget`` s."""
    times = []
    start = time.perf_counter()
    while len(times) < 3 or (len(times) < max_repeats and time.perf_counter() - start < budget):
        t0 = time.perf_counter()
        function()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def peak_memory_mib(function: Callable[[], object]) -> float:
    """Peak memory that ``function`` allocates beyond what exists before it, in MiB."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    function()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return (peak - base) / 2**20


def positions(layout: str, n: int) -> np.ndarray:
    """Evenly spaced (the exercise) or uniformly random positions in (0, 1)."""
    if layout == "even":
        return sph.uniform_positions(n)
    return np.random.default_rng(n).random(n)


def fmt(seconds: float | None) -> str:
    return "-" if seconds is None else f"{1e3 * seconds:10.3f}"


def beyond(eta: float, max_exponent: int) -> None:
    """The paths beyond the exercise, each against the open-boundary density (same positions)."""
    print(f"\nbeyond the exercise: jittered positions (+-0.3 spacing), eta = {eta}, median ms")
    print(
        f"{'N':>10} {'open':>9} {'mirror':>9} {'periodic':>9} {'shepard':>9} {'array h':>9} "
        f"{'M6':>9} {'adaptive h':>11} {'(iter)':>6}   ratios to open"
    )
    for n in [10**k for k in range(4, max_exponent + 1)]:
        x = sph.jittered_positions(n, 0.3, seed=n)
        h = sph.smoothing_length(x, eta)
        per_particle = sph.adaptive_smoothing_lengths(x, m=1.0, eta=eta).h
        iterations = sph.adaptive_smoothing_lengths(x, m=1.0, eta=eta).iterations
        times = {
            "open": median_time(lambda x=x, h=h: sph.density(x, h)),
            "mirror": median_time(lambda x=x, h=h: sph.density(x, h, boundary="mirror")),
            "periodic": median_time(lambda x=x, h=h: sph.density(x, h, boundary="periodic")),
            "shepard": median_time(lambda x=x, h=h: sph.shepard_density(x, h)),
            "array h": median_time(lambda x=x, h=per_particle: sph.density(x, h)),
            "M6": median_time(  # at the eta that matches M4's width
                lambda x=x: sph.density(
                    x, sph.smoothing_length(x, sph.matched_eta("M6", eta)), kernel="M6"
                )
            ),
            "adaptive": median_time(
                lambda x=x: sph.adaptive_smoothing_lengths(x, m=1.0, eta=eta), max_repeats=3
            ),
        }
        ratios = " ".join(f"{times[k] / times['open']:.1f}" for k in times if k != "open")
        print(
            f"{n:>10} "
            + " ".join(f"{1e3 * times[k]:9.2f}" for k in list(times)[:-1])
            + f" {1e3 * times['adaptive']:11.2f} {iterations:>6}   {ratios}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-exponent", type=int, default=7, help="largest N is 10^this")
    parser.add_argument("--eta", type=float, default=1.2, help="eta for h")
    args = parser.parse_args()

    baseline = compile_baseline()
    if baseline is None:
        print("no C compiler found: the compiled baseline column is skipped")
    sizes = [10**k for k in range(2, args.max_exponent + 1)]
    rows: dict[str, list[tuple]] = {}
    print(f"sph_lib.density benchmark, eta = {args.eta}, M4 kernel, times are medians in ms")
    for layout in ("even", "random"):
        print(f"\n{layout} positions")
        print(
            f"{'N':>10} {'density':>10} {'C walk':>10} {'ratio':>7} {'brute':>10} "
            f"{'brute/dens':>10} {'h':>10} {'peak MiB':>9}"
        )
        rows[layout] = []
        for n in sizes:
            x = positions(layout, n)
            h = sph.smoothing_length(x, args.eta)
            t_fast = median_time(lambda x=x, h=h: sph.density(x, h))
            t_base = None if baseline is None else median_time(lambda x=x, h=h: baseline(x, h))
            if baseline is not None and n <= 10**5:
                np.testing.assert_allclose(baseline(x, h), sph.density(x, h), rtol=1e-12)
            t_brute = (
                median_time(lambda x=x, h=h: sph.density_bruteforce(x, h), max_repeats=3)
                if n <= 10**4
                else None
            )
            t_h = median_time(lambda x=x: sph.smoothing_length(x, args.eta))
            peak = peak_memory_mib(lambda x=x, h=h: sph.density(x, h))
            ratio = "-" if t_base is None else f"{t_fast / t_base:7.2f}"
            speedup = "-" if t_brute is None else f"{t_brute / t_fast:10.0f}"
            print(
                f"{n:>10} {fmt(t_fast)} {fmt(t_base)} {ratio:>7} {fmt(t_brute)} {speedup:>10} "
                f"{fmt(t_h)} {peak:9.1f}"
            )
            rows[layout].append((n, t_fast, t_base, t_brute, t_h))

    beyond(args.eta, min(args.max_exponent, 6))

    OUTPUT.mkdir(exist_ok=True)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True, layout="constrained")
    styles = [
        ("sph_lib.density", 1, sph.OKABE_ITO[0], "o-"),
        ("compiled walk-out loop (C, -O2)", 2, sph.OKABE_ITO[1], "s--"),
        ("density_bruteforce, O(N$^2$)", 3, sph.OKABE_ITO[2], "^-."),
        ("smoothing_length", 4, sph.OKABE_ITO[3], "D:"),
    ]
    for ax, layout in zip(axes, ("even", "random"), strict=True):
        for label, column, colour, style in styles:
            points = [(r[0], r[column]) for r in rows[layout] if r[column] is not None]
            if points:
                ns, ts = zip(*points, strict=True)
                ax.loglog(ns, ts, style, color=colour, label=label, lw=1.8, ms=6)
        ax.set_title(f"{layout} positions, eta = {args.eta}", fontsize=12)
        ax.set_xlabel("number of particles N", fontsize=11)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("median time per call (s)", fontsize=11)
    axes[0].legend(fontsize=9)
    fig.suptitle("1D SPH density: time against N (2-core machine)", fontsize=13)
    out = OUTPUT / "bench_density.png"
    fig.savefig(out, dpi=110)
    print(f"\nplot saved to {out}")


if __name__ == "__main__":
    main()
