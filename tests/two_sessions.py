"""``make test``: the whole suite as two pytest sessions at once, one per core.

The lessons' session (tests marked ``notebook`` or ``browser``: each lesson executed once,
nbval on that run, the student edition's exercises, the reports in Chromium) and the rest
(the library, the command lines, editions, nbgrader, the hand-in, the course hub) together
select every test exactly once. Run one after the other, most of the suite's time went to
a single busy core while the other waited. Each session's output is printed when it ends,
then one line per session; the exit status is the first failing session's, else 0 (a
session that options leave without a test is no failure, unless both are).

    python tests/two_sessions.py [pytest options for both sessions]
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
    "lessons": LESSONS,
    "library, commands, grading, hub": f"not ({LESSONS})",
}


def progress(log: Path) -> str:
    """How far a session is, from the last ``[ NN%]`` pytest wrote to its log."""
    found = re.findall(r"\[\s*(\d+)%\]", log.read_text(encoding="utf-8", errors="replace"))
    return f"{found[-1]} %" if found else "collecting"


def main(argv: list[str]) -> int:
    with tempfile.TemporaryDirectory(prefix="sph-make-test-") as folder:
        return run_sessions(argv, Path(folder))


def run_sessions(argv: list[str], folder: Path) -> int:
    logs, processes, started = {}, {}, time.monotonic()
    for k, (name, markers) in enumerate(SESSIONS.items()):
        logs[name] = folder / f"session{k}.log"
        with logs[name].open("w", encoding="utf-8") as log:
            processes[name] = subprocess.Popen(
                [sys.executable, "-m", "pytest", "-m", markers, *argv],
                cwd=ROOT,
                stdout=log,
                stderr=subprocess.STDOUT,
                start_new_session=True,  # Ctrl-C here ends each session's whole process group
            )
    print(
        f"make test: {len(SESSIONS)} pytest sessions at once: "
        + "; ".join(f"{name} (-m {markers!r})" for name, markers in SESSIONS.items()),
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
        for process in processes.values():
            process.wait()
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
