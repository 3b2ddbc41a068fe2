"""``make test``: the whole suite as two pytest sessions at once, one per core.

The lessons' session (tests marked ``notebook`` or ``browser``: each lesson executed once,
nbval on that run, the student edition's exercises, the reports in Chromium) and the rest
(the library, the command lines, editions, nbgrader, the hand-in, the course hub) together
select every test exactly once. Run one after the other, most of the suite's time went to
a single busy core while the other waited. Each session's output is printed when it ends,
then one line per session; the exit status is the first failing session's, else 0.

    python tests/two_sessions.py [pytest options for both sessions]
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LESSONS = "notebook or browser"
SESSIONS = {
    "lessons": LESSONS,
    "library, commands, grading, hub": f"not ({LESSONS})",
}


def main(argv: list[str]) -> int:
    logs, processes, started = {}, {}, time.monotonic()
    for name, markers in SESSIONS.items():
        logs[name] = tempfile.TemporaryFile(mode="w+", encoding="utf-8")
        processes[name] = subprocess.Popen(
            [sys.executable, "-m", "pytest", "-m", markers, *argv],
            cwd=ROOT,
            stdout=logs[name],
            stderr=subprocess.STDOUT,
            start_new_session=True,  # Ctrl-C here ends each session's whole process group
        )
    print(
        f"make test: {len(SESSIONS)} pytest sessions at once: "
        + "; ".join(f"{name} (-m {markers!r})" for name, markers in SESSIONS.items()),
        flush=True,
    )
    seconds: dict[str, float] = {}
    try:
        while len(seconds) < len(processes):
            for name, process in processes.items():
                if name not in seconds and process.poll() is not None:
                    seconds[name] = time.monotonic() - started
                    logs[name].seek(0)
                    print(f"\n===== session: {name} =====", flush=True)
                    sys.stdout.write(logs[name].read())
                    sys.stdout.flush()
            time.sleep(0.5)
    except KeyboardInterrupt:
        for process in processes.values():
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        for process in processes.values():
            process.wait()
        return 130
    status = 0
    print()
    for name, process in processes.items():
        verdict = "passed" if process.returncode == 0 else f"FAILED (exit {process.returncode})"
        print(f"make test: session {name}: {verdict} after {seconds[name]:.0f} s")
        status = status or process.returncode
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
