"""Start the course hub (``make hub``): check what would make it fail, then run JupyterHub.

Settings are environment variables (``make hub`` passes its HUB_* variables as these):

==========================  =========================  ==========================================
variable                    default                    what
==========================  =========================  ==========================================
SPH_HUB_ENV                 /opt/sph-course-hub        the course environment (hub/build-env.sh)
SPH_HUB_PORT                8000                       the hub's address: http://127.0.0.1:PORT
SPH_HUB_API_PORT            PORT + 1                   the proxy's API (127.0.0.1)
SPH_HUB_INTERNAL_PORT       PORT + 2                   the hub itself, behind the proxy
SPH_HUB_STATE               /var/lib/sph-course-hub    the hub's database and cookie secret
SPH_HUB_EXCHANGE            /srv/nbgrader/exchange     nbgrader's exchange, shared by all
SPH_HUB_COURSE_ID           sph-density                nbgrader's course id
SPH_HUB_STUDENTS            sph-students               the group of the students' accounts
SPH_HUB_INSTRUCTORS         sph-instructors            the group of the instructors' accounts
SPH_HUB_CULL_TIMEOUT        3600                       seconds before an idle server is stopped
==========================  =========================  ==========================================

Each failure it can see coming is one line on stderr and exit status 2: not root, no course
environment, a port taken, a missing group, an exchange folder that is not writable by every
account. Only the standard library is used, so any Python 3 can run it.
"""

from __future__ import annotations

import errno
import grp
import os
import signal
import socket
import stat
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULTS = {
    "SPH_HUB_ENV": "/opt/sph-course-hub",
    "SPH_HUB_PORT": "8000",
    "SPH_HUB_STATE": "/var/lib/sph-course-hub",
    "SPH_HUB_EXCHANGE": "/srv/nbgrader/exchange",
    "SPH_HUB_COURSE_ID": "sph-density",
    "SPH_HUB_STUDENTS": "sph-students",
    "SPH_HUB_INSTRUCTORS": "sph-instructors",
    "SPH_HUB_CULL_TIMEOUT": "3600",
}


class HubError(Exception):
    """A reason the hub cannot start, said in one line."""


def settings(environ: dict[str, str]) -> dict[str, str]:
    """The hub's settings: the environment's SPH_HUB_* over the defaults, ports checked."""
    found = {**DEFAULTS, **{k: v for k, v in environ.items() if k.startswith("SPH_HUB_")}}
    names = ("SPH_HUB_PORT", "SPH_HUB_API_PORT", "SPH_HUB_INTERNAL_PORT")
    for offset, name in enumerate(names):
        base = found["SPH_HUB_PORT"]
        value = found.setdefault(name, str(int(base) + offset) if base.isdigit() else base)
        if not value.isdigit() or not 0 < int(value) < 65536:
            raise HubError(f"{name}={value!r} is not a port number (1-65535)")
    if len({found[n] for n in names}) < len(names):
        raise HubError("SPH_HUB_PORT, SPH_HUB_API_PORT and SPH_HUB_INTERNAL_PORT must differ")
    return found


def check_port(port: int, what: str) -> None:
    """Fail if something already listens on 127.0.0.1:port."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        try:
            probe.bind(("127.0.0.1", port))
        except OSError as error:
            if error.errno != errno.EADDRINUSE:
                raise
            raise HubError(
                f"port {port} on 127.0.0.1 ({what}) is taken by another program: stop it, or "
                f"choose other ports (make hub HUB_PORT=N uses N, N+1 and N+2)"
            ) from None


def check_exchange(folder: Path) -> None:
    """Create the exchange (mode 1777) if missing; fail if every account cannot write it."""
    try:
        if not folder.exists():
            folder.mkdir(parents=True)
            folder.chmod(0o1777)
        mode = folder.stat().st_mode
    except OSError as error:
        raise HubError(
            f"the exchange folder {folder} cannot be created ({error.strerror}): "
            f"set SPH_HUB_EXCHANGE (make hub HUB_EXCHANGE=DIR) to a folder on a writable disk"
        ) from None
    if not stat.S_ISDIR(mode):
        raise HubError(f"the exchange folder {folder} is not a folder: set SPH_HUB_EXCHANGE")
    if mode & 0o003 != 0o003:
        raise HubError(
            f"the exchange folder {folder} is not writable by every account "
            f"(mode {stat.S_IMODE(mode):04o}): students could not submit; chmod 1777 {folder}"
        )


def check(found: dict[str, str]) -> None:
    """Everything that would make the hub fail to start or to serve the class."""
    if os.geteuid() != 0:
        raise HubError("the hub must run as root: it starts each server under its owner's account")
    env = Path(found["SPH_HUB_ENV"])
    if not (env / "bin" / "jupyterhub").exists():
        raise HubError(f"no course environment in {env}: run make hub-env first")
    if not (env / "proxy" / "node_modules" / ".bin" / "configurable-http-proxy").exists():
        raise HubError(f"no configurable-http-proxy in {env}/proxy: run make hub-env first")
    for name in ("SPH_HUB_STUDENTS", "SPH_HUB_INSTRUCTORS"):
        try:
            grp.getgrnam(found[name])
        except KeyError:
            raise HubError(
                f"group {found[name]!r} ({name}) does not exist: groupadd {found[name]}, then "
                f"add accounts with useradd -m -G {found[name]} NAME"
            ) from None
    check_port(int(found["SPH_HUB_PORT"]), "the hub's address")
    check_port(int(found["SPH_HUB_API_PORT"]), "the proxy's API")
    check_port(int(found["SPH_HUB_INTERNAL_PORT"]), "the hub behind the proxy")
    check_exchange(Path(found["SPH_HUB_EXCHANGE"]))


def main() -> int:
    """Check, then replace this process by JupyterHub (SIGINT restored, so Ctrl-C stops it)."""
    try:
        found = settings(dict(os.environ))
        check(found)
    except HubError as error:
        print(f"sph-hub: {error}", file=sys.stderr)
        return 2
    state = Path(found["SPH_HUB_STATE"])
    state.mkdir(parents=True, exist_ok=True, mode=0o700)
    os.environ.update(found)
    print(f"sph-hub: http://127.0.0.1:{found['SPH_HUB_PORT']}/ (Ctrl-C to stop)", flush=True)
    # a hub started in the background inherits an ignored SIGINT, and its shutdown then waits
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    os.chdir(state)
    hub = str(Path(found["SPH_HUB_ENV"]) / "bin" / "jupyterhub")
    os.execv(hub, [hub, "-f", str(HERE / "jupyterhub_config.py")])
    return 0  # not reached


if __name__ == "__main__":
    sys.exit(main())
