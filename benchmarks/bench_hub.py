"""Benchmark of the course hub (hub/): spawn time, memory per student, students per server.

On a real hub on 127.0.0.1 (hub/classroom.py: local accounts, removed afterwards), prints:

1. the time to spawn a student's server: one alone, then the others all at once (median and
   slowest), from the request to the first answer through the proxy;
2. the peak memory (RSS and PSS, sampled every 0.2 s) of one student's server plus kernel while
   the kernel runs every code cell of the shock-tube lesson (the notebook found by the glob
   ``notebooks/*sod*.ipynb``), and of the server and the kernel apart;
3. the hub's total with every student active: the hub, the proxy and the culler, plus each
   student's server and a kernel that has run the lesson's first code cell (its imports), the
   one student on the whole lesson included;
4. from them, students per 64 GB server: (64 GB - the hub's own processes) / the peak PSS of
   one active student. PSS counts shared pages once across processes, so it is what adds up.

Needs root and the course environment (make hub-env); otherwise it says why and exits 0.
Usage: ``python benchmarks/bench_hub.py [--students 8]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import nbformat
import psutil

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "hub"))

import classroom  # noqa: E402

MB = 1e6
GOAL_PSS_MB = 250


def memory(processes: list[psutil.Process]) -> tuple[float, float]:
    """Summed RSS and PSS of the processes, in MB (processes that ended are left out)."""
    rss = pss = 0
    for process in processes:
        try:
            info = process.memory_full_info()
        except psutil.NoSuchProcess:
            continue
        rss += info.rss
        pss += info.pss
    return rss / MB, pss / MB


class Peak(threading.Thread):
    """Samples the memory of a user's processes until stopped; keeps the peaks."""

    def __init__(self, user: classroom.User, server_pid: int) -> None:
        super().__init__(daemon=True)
        self.user, self.server_pid = user, server_pid
        self.stop = threading.Event()
        self.total = (0.0, 0.0)
        self.kernel = (0.0, 0.0)

    def run(self) -> None:
        while not self.stop.is_set():
            try:
                processes = self.user.server_processes()
            except KeyError:  # the account is gone: the run failed
                return
            kernels = [p for p in processes if p.pid != self.server_pid]
            total, kernel = memory(processes), memory(kernels)
            self.total = tuple(map(max, self.total, total))
            self.kernel = tuple(map(max, self.kernel, kernel))
            time.sleep(0.2)


def server_pid(user: classroom.User) -> int:
    """The pid of the user's jupyterhub-singleuser process."""
    for process in user.server_processes():
        if "jupyterhub-singleuser" in " ".join(process.cmdline()):
            return process.pid
    raise RuntimeError(f"no server process for {user.name}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--students", type=int, default=8)
    args = parser.parse_args(argv)
    reason = classroom.unavailable()
    if reason:
        print(f"bench_hub: skipped: {reason}")
        return 0
    lesson_path = next(iter(sorted(ROOT.glob("notebooks/*sod*.ipynb"))), None)
    if lesson_path is None:
        print("bench_hub: no shock-tube lesson (notebooks/*sod*.ipynb)")
        return 2
    lesson = nbformat.read(lesson_path, as_version=4)
    code = [c.source for c in lesson.cells if c.cell_type == "code"]

    with classroom.Classroom(students=args.students, prefix="sphbench") as hub:
        first, *others = hub.students
        for student in hub.students:
            student.login()
        alone = first.start_server()
        with ThreadPoolExecutor(len(others) or 1) as pool:
            together = list(pool.map(lambda s: s.start_server(), others))
        idle_server = memory([psutil.Process(server_pid(first))])

        pid = server_pid(first)
        peak = Peak(first, pid)
        peak.start()
        start = time.perf_counter()
        with first.kernel() as kernel:
            errors = []
            for source in code:
                errors += [o for o in kernel.execute(source) if o.output_type == "error"]
            lesson_seconds = time.perf_counter() - start
            peak.stop.set()
            peak.join()
            if errors:
                print(f"bench_hub: the lesson raised {errors[0].ename}: {errors[0].evalue}")
                return 1

            def imports(student: classroom.User):
                context = student.kernel()
                k = context.__enter__()
                k.execute(code[0])
                return context

            with ThreadPoolExecutor(len(others) or 1) as pool:
                contexts = list(pool.map(imports, others))
            hub_own = memory(hub.hub_processes())
            students_total = memory([p for s in hub.students for p in s.server_processes()])
            for context in contexts:
                context.__exit__(None, None, None)

    server_only = (peak.total[0] - peak.kernel[0], peak.total[1] - peak.kernel[1])
    print(f"Course hub on 127.0.0.1, {args.students} students, lesson {lesson_path.name} "
          f"({len(code)} code cells, {lesson_seconds:.1f} s in the kernel)\n")  # fmt: skip
    print("| spawn of a student's server | seconds |")
    print("|---|---|")
    print(f"| one alone | {alone:.1f} |")
    if together:
        print(f"| {len(together)} at once: median | {statistics.median(together):.1f} |")
        print(f"| {len(together)} at once: slowest | {max(together):.1f} |")
    print("\n| memory (MB) | RSS | PSS |")
    print("|---|---|---|")
    print(f"| a student's server, idle, no kernel | {idle_server[0]:.0f} | {idle_server[1]:.0f} |")
    print(f"| peak on the lesson: server + kernel | {peak.total[0]:.0f} | {peak.total[1]:.0f} |")
    print(f"|   of which the kernel (peak) | {peak.kernel[0]:.0f} | {peak.kernel[1]:.0f} |")
    print(f"|   the server then (difference) | {server_only[0]:.0f} | {server_only[1]:.0f} |")
    print(f"| hub + proxy + culler | {hub_own[0]:.0f} | {hub_own[1]:.0f} |")
    total = (hub_own[0] + students_total[0], hub_own[1] + students_total[1])
    print(f"| the hub's total, {args.students} students active | {total[0]:.0f} | {total[1]:.0f} |")
    per_student = peak.total[1]
    fits = (64e9 / MB - hub_own[1]) / per_student
    fits_rss = (64e9 / MB - hub_own[0]) / peak.total[0]
    verdict = "meets" if per_student <= GOAL_PSS_MB else "misses"
    print(
        f"\nPer active student on the lesson: {per_student:.0f} MB PSS ({verdict} the goal of "
        f"{GOAL_PSS_MB} MB); students per 64 GB server: {fits:.0f} "
        f"(by RSS, which double-counts shared pages: {fits_rss:.0f})"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
