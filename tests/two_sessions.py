"""``make test``: the whole suite as two pytest sessions side by side.

The lessons' session (tests marked ``notebook`` or ``browser``: each lesson executed once,
nbval on that run, the student edition's exercises, the reports in Chromium) and the rest
(the library, the command lines, editions, nbgrader, the hand-in, the course hub) together
select every test exactly once. In one session, most of the suite's time went to a single
busy core while the other waited (the lessons' session still runs two kernels at a time).
Each session's output is printed when it ends, with its 15 slowest tests, then one line per
session; a progress line comes every minute. The exit status is that of the first session
in ``SESSIONS`` that failed, else 0; a session that the options leave without a test is no
failure, unless both are. Options that the two cannot share are refused (``SHARED``).

    python tests/two_sessions.py [--fast] [pytest options for both sessions]

``--fast`` (``make test-fast``, the inner loop) runs only the tests not marked ``notebook``,
``browser``, ``nbgrader`` or ``hub`` (``FAST``), split by file instead (``FAST_SESSIONS``):
the editions, reports and release, which start programs, against the library, the command
lines and the checks.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LESSONS = "notebook or browser"
NOTHING = 5  # pytest's exit status when a session selects no test (options narrowed it)
SESSIONS = {
    "lessons": ["-m", LESSONS],
    "library, commands, grading, hub": ["-m", f"not ({LESSONS})"],
}
FAST = "not notebook and not browser and not nbgrader and not hub"
PROGRAMS = (
    "tests/test_editions.py",
    "tests/test_reports.py",
    "tests/test_release.py",
    "tests/test_shock_tube_cli.py",
)
"""The fast tests that start programs or export notebooks: a session of their own (about
half of the fast tests' time)."""
FAST_SESSIONS = {
    "editions, reports, release": ["-m", FAST, *PROGRAMS],
    "library, checks": ["-m", FAST, *(f"--ignore={path}" for path in PROGRAMS)],
}


def progress(log: Path) -> str:
    """How far a session is, from the last ``[ NN%]`` pytest wrote to its log."""
    found = re.findall(r"\[\s*(\d+)%\]", log.read_text(encoding="utf-8", errors="replace"))
    return f"{found[-1]} %" if found else "collecting"


SHARED = ("-m", "--notebook-cache", "--lf", "--last-failed", "--junitxml", "--junit-xml")
"""Options the two sessions cannot share: each session has its own ``-m`` (a second one
would replace it), and the two would clear the same notebook cache and write the same
last-failed cache and XML file. Use ``python -m pytest`` (one session) for them."""


def main(argv: list[str]) -> int:
    sessions = SESSIONS
    if argv[:1] == ["--fast"]:
        sessions, argv = FAST_SESSIONS, argv[1:]
    refused = [arg for arg in argv if arg.split("=")[0] in SHARED]
    if refused:
        print(
            f"two_sessions: error: {refused[0]} cannot be shared by the two sessions; "
            f"run python -m pytest {' '.join(argv)} (one session) instead",
            file=sys.stderr,
        )
        return 2
    # a CI timeout or a closed terminal ends both sessions, as Ctrl-C does
    for number in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(number, signal.default_int_handler)
    with tempfile.TemporaryDirectory(prefix="sph-make-test-") as folder:
        return run_sessions(["--durations=15", *argv], Path(folder), sessions)


def run_sessions(
    argv: list[str], folder: Path, sessions: dict[str, list[str]] | None = None
) -> int:
    sessions = SESSIONS if sessions is None else sessions
    logs, processes, started = {}, {}, time.monotonic()
    for k, (name, selection) in enumerate(sessions.items()):
        logs[name] = folder / f"session{k}.log"
        with logs[name].open("w", encoding="utf-8") as log:
            processes[name] = subprocess.Popen(
                [sys.executable, "-m", "pytest", *selection, *argv],
                cwd=ROOT,
                stdout=log,
                stderr=subprocess.STDOUT,
                start_new_session=True,  # Ctrl-C here ends each session's whole process group
            )
    print(
        f"make test: {len(sessions)} pytest sessions at once: "
        + "; ".join(f"{name} ({' '.join(selection)})" for name, selection in sessions.items()),
        flush=True,
    )
    seconds: dict[str, float] = {}
    next_report = 60.0
    try:
        while len(seconds) < len(processes):
            elapsed = time.monotonic() - started
            if elapsed >= next_report:  # a line a minute, so that a long run shows it is alive
                next_report += 60.0
                running = [name for name in processes if name not in seconds]
                print(
                    f"make test: {elapsed / 60:.0f} min: "
                    + ", ".join(f"{name} {progress(logs[name])}" for name in running),
                    flush=True,
                )
            for name, process in processes.items():
                if name not in seconds and process.poll() is not None:
                    seconds[name] = time.monotonic() - started
                    print(f"\n===== session: {name} =====", flush=True)
                    sys.stdout.write(logs[name].read_text(encoding="utf-8", errors="replace"))
                    sys.stdout.flush()
            time.sleep(0.5)
    except KeyboardInterrupt:
        for process in processes.values():
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        for name, process in processes.items():
            process.wait()
            if name not in seconds:  # what it had done before it was stopped
                print(f"\n===== session: {name} (stopped) =====", flush=True)
                sys.stdout.write(logs[name].read_text(encoding="utf-8", errors="replace"))
        return 130
    print()
    for name, process in processes.items():
        verdict = {0: "passed", NOTHING: "no test selected"}.get(
            process.returncode, f"FAILED (exit {process.returncode})"
        )
        print(f"make test: session {name}: {verdict} after {seconds[name]:.0f} s")
    codes = [process.returncode for process in processes.values()]
    if all(code == NOTHING for code in codes):
        return NOTHING
    return next((code for code in codes if code not in (0, NOTHING)), 0)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
