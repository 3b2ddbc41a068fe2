"""Benchmark of the slider explorers' callbacks, and of the notebooks' run times.

For each explorer of ``sph_lib.course.widgets`` and several slider positions (n up to 10^4 for the
density explorer) it prints the median time of one callback, split into the computation and
the redraw to PNG, against a baseline in the same process: the same update followed by a full
``Figure.savefig`` (the naive way: redraw everything, axes, ticks and text included; a lower
bound, since it skips the animated data artists). The
target is a callback under 100 ms, browser excluded.

Then it executes every notebook of ``notebooks/`` once in a fresh kernel and prints its wall
time (the target: under 20 s each).

Usage: ``python benchmarks/bench_widgets.py [--repeats 15] [--skip-notebooks]``.
"""

from __future__ import annotations

import argparse
import io
import statistics
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

from sph_lib.course import widgets

ROOT = Path(__file__).resolve().parents[1]

CASES = [
    ("particles", lambda: widgets.particles_explorer(), [{"n": 10}, {"n": 60, "eta": 3.0}]),
    (
        "neighbours",
        lambda: widgets.particles_explorer(show_neighbours=True),
        [{"n": 60, "eta": 3.0, "particle": 30}],
    ),
    ("kernel", lambda: widgets.kernel_explorer(), [{"h": 0.25}, {"h": 2.0}]),
    (
        "density",
        lambda: widgets.density_explorer(),
        [{"n": 100}, {"n": 1000}, {"n": 10_000}, {"n": 10_000, "eta": 3.0}],
    ),
    (
        "density+",  # lessons 06-08: every optional control, the heaviest settings
        lambda: widgets.density_explorer(treatment="open", kernel="M4", jitter=0.0),
        [
            {"n": 10_000, "treatment": "shepard", "kernel": "M6", "jitter": 0.3},
            {"n": 10_000, "treatment": "mirror", "kernel": "Gaussian", "eta": 3.0},
        ],
    ),
]


def callback_times(explorer: widgets.Explorer, repeats: int) -> tuple[float, float, float]:
    """Median (compute, render, naive full redraw) seconds of one callback at the current values."""
    compute, render, naive = [], [], []
    for _ in range(repeats):
        explorer.refresh()
        compute.append(explorer.last_compute_seconds)
        render.append(explorer.last_render_seconds)
        start = time.perf_counter()
        explorer._update(**explorer.values())
        explorer.figure.savefig(io.BytesIO(), format="png", dpi=explorer.dpi)
        naive.append(time.perf_counter() - start)
    return statistics.median(compute), statistics.median(render), statistics.median(naive)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--skip-notebooks", action="store_true")
    args = parser.parse_args()

    print("slider callbacks: median ms over", args.repeats, "calls (browser excluded)")
    print(
        f"{'explorer':>11} {'values':>26} {'compute':>8} {'redraw':>8} {'total':>8} "
        f"{'naive savefig':>14} {'naive/ours':>10}"
    )
    for name, make, settings in CASES:
        explorer = make()
        for values in settings:
            explorer.set(**values)
            compute, render, naive = callback_times(explorer, args.repeats)
            total = compute + render
            shown = ", ".join(f"{k}={v}" for k, v in values.items())
            print(
                f"{name:>11} {shown:>26} {1e3 * compute:8.2f} {1e3 * render:8.2f} "
                f"{1e3 * total:8.2f} {1e3 * naive:14.2f} {naive / total:10.1f}"
            )

    if args.skip_notebooks:
        return
    print("\nnotebooks: wall time of one top-to-bottom run in a fresh python3 kernel")
    for path in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        notebook = nbformat.read(path, as_version=4)
        start = time.perf_counter()
        NotebookClient(
            notebook,
            timeout=300,
            kernel_name="python3",
            resources={"metadata": {"path": str(path.parent)}},
        ).execute()
        print(f"{path.name:>42} {time.perf_counter() - start:6.1f} s")


if __name__ == "__main__":
    main()
