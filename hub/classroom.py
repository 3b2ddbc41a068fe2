"""A class on a real course hub, driven over HTTP (tests/test_hub.py, benchmarks/bench_hub.py).

:class:`Classroom` creates local accounts (one prefix, so that they are recognisable and
removed), starts the hub with ``hub/start.py`` on free ports of 127.0.0.1, and ends every
process it started and every process of its accounts, by id, then removes the accounts
(``userdel -r``), also when the code inside the ``with`` block fails. Each user logs in through
the hub's API (``POST /hub/api/users/NAME/tokens`` with the account's password, checked by PAM),
starts a server and talks to it: the contents API, the kernels' websocket, nbgrader's
assignment list (students) and formgrader (instructors).

Needs root (accounts, servers under each account), the course environment (hub/build-env.sh)
and the Python packages requests, websocket-client and psutil.
"""

from __future__ import annotations

import datetime
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import nbformat
import psutil
import requests
import websocket
from requests.adapters import HTTPAdapter
from urllib3.util.retry import Retry

HERE = Path(__file__).resolve().parent
DEFAULT_ENV = "/opt/sph-course-hub"


def hub_env() -> Path:
    """The course environment the hub runs from (SPH_HUB_ENV, else /opt/sph-course-hub)."""
    return Path(os.environ.get("SPH_HUB_ENV", DEFAULT_ENV))


def unavailable() -> str | None:
    """Why a real hub cannot be run here, in one line; None if it can."""
    if os.geteuid() != 0:
        return "the course hub needs root (local accounts, a server under each)"
    env = hub_env()
    if not (env / "bin" / "jupyterhub").exists():
        return f"no course hub environment in {env} (make hub-env builds it)"
    if not (env / "proxy" / "node_modules" / ".bin" / "configurable-http-proxy").exists():
        return f"no configurable-http-proxy in {env}/proxy (make hub-env installs it)"
    return None


def free_ports(count: int) -> list[int]:
    """Ports free on 127.0.0.1 now (three consecutive are not needed: each is set)."""
    sockets = [socket.socket() for _ in range(count)]
    try:
        for s in sockets:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in sockets]
    finally:
        for s in sockets:
            s.close()


def run(*args: str, **kw: Any) -> subprocess.CompletedProcess:
    """A system command that must succeed (useradd, chpasswd, ...)."""
    return subprocess.run(args, check=True, capture_output=True, text=True, **kw)


def end_processes(processes: list[psutil.Process], grace: float = 5.0) -> None:
    """SIGTERM each process by id, then SIGKILL those still alive after ``grace`` seconds."""
    for process in processes:
        try:
            process.terminate()
        except psutil.NoSuchProcess:
            pass
    _, alive = psutil.wait_procs(processes, timeout=grace)
    for process in alive:
        try:
            process.kill()
        except psutil.NoSuchProcess:
            pass
    psutil.wait_procs(alive, timeout=grace)


def processes_of(uid: int) -> list[psutil.Process]:
    """Every process whose real user id is ``uid``."""
    found = []
    for process in psutil.process_iter(["uids"]):
        uids = process.info["uids"]
        if uids is not None and uids.real == uid:
            found.append(process)
    return found


class User:
    """One account on the hub, logged in through the hub's API, with its server."""

    def __init__(self, classroom: Classroom, name: str, password: str) -> None:
        self.classroom = classroom
        self.name = name
        self.password = password
        self.token: str | None = None
        self.http = requests.Session()
        # the proxy may close a kept-alive connection just as a request reuses it (seen once
        # with eight students at once: "Remote end closed connection without response");
        # idempotent requests (GET, PUT, DELETE) are then sent again, POSTs never
        retry = Retry(total=3, connect=3, read=3, status=0, backoff_factor=0.2)
        self.http.mount("http://", HTTPAdapter(max_retries=retry))
        self.spawn_seconds: float | None = None

    @property
    def uid(self) -> int:
        """The account's user id."""
        import pwd

        return pwd.getpwnam(self.name).pw_uid

    @property
    def server(self) -> str:
        """The URL of the user's server, through the proxy."""
        return f"{self.classroom.url}/user/{self.name}"

    def login(self) -> None:
        """Log in on the hub's login form (PAM checks the password), then ask for an API token.

        The token API alone accepts a password only from a user the hub already knows, and the
        hub learns of a PAM account at its first login.
        """
        hub = f"{self.classroom.url}/hub"
        self.http.get(f"{hub}/login", timeout=60).raise_for_status()
        xsrf = self.http.cookies.get("_xsrf")
        answer = self.http.post(
            f"{hub}/login",
            data={"username": self.name, "password": self.password, "_xsrf": xsrf},
            allow_redirects=False,
            timeout=60,
        )
        if answer.status_code != 302:
            raise RuntimeError(f"login of {self.name}: {answer.status_code}")
        xsrf = self.http.cookies.get("_xsrf")  # a new one, for the logged-in user
        answer = self.http.post(
            f"{hub}/api/users/{self.name}/tokens",
            json={"note": "classroom", "expires_in": 3600},
            headers={"X-XSRFToken": xsrf},
            timeout=60,
        )
        answer.raise_for_status()
        self.token = answer.json()["token"]
        self.http.cookies.clear()
        self.http.headers["Authorization"] = f"token {self.token}"

    def hub_api(self, method: str, path: str, **kw: Any) -> requests.Response:
        """A call to the hub's REST API as this user."""
        return self.http.request(method, f"{self.classroom.url}/hub/api{path}", timeout=60, **kw)

    def start_server(self, timeout: float = 180.0) -> float:
        """Ask the hub for the server and poll until it answers; return the seconds it took."""
        start = time.perf_counter()
        answer = self.hub_api("POST", f"/users/{self.name}/server")
        if answer.status_code not in (201, 202):
            raise RuntimeError(f"spawn of {self.name}: {answer.status_code} {answer.text}")
        while True:
            model = self.hub_api("GET", f"/users/{self.name}").json()
            server = model.get("servers", {}).get("", {})
            if server.get("ready"):
                break
            if not server.get("pending") and time.perf_counter() - start > 5:
                raise RuntimeError(f"the server of {self.name} stopped while starting: {model}")
            if time.perf_counter() - start > timeout:
                raise TimeoutError(f"the server of {self.name} not ready in {timeout:.0f} s")
            time.sleep(0.2)
        # ready in the hub's eyes; the first request through the proxy confirms it
        self.api("GET", "/api/status").raise_for_status()
        self.spawn_seconds = time.perf_counter() - start
        return self.spawn_seconds

    def api(self, method: str, path: str, **kw: Any) -> requests.Response:
        """A request to the user's own server (its REST API or an extension's handler)."""
        return self.http.request(method, f"{self.server}{path}", timeout=300, **kw)

    def read_notebook(self, path: str) -> nbformat.NotebookNode:
        """A notebook of the user's home, through the contents API."""
        answer = self.api("GET", f"/api/contents/{path}", params={"content": 1})
        answer.raise_for_status()
        return nbformat.from_dict(answer.json()["content"])

    def write_file(self, path: str, content: Any, kind: str = "notebook") -> None:
        """Save a notebook (or a text file) in the user's home, making the folders on the way."""
        parts = path.split("/")
        for depth in range(1, len(parts)):
            folder = "/".join(parts[:depth])
            if self.api("GET", f"/api/contents/{folder}", params={"content": 0}).status_code == 404:
                self.api("PUT", f"/api/contents/{folder}", json={"type": "directory"})
        if kind == "notebook":
            body = {"type": "notebook", "format": "json", "content": dict(content)}
        else:
            body = {"type": "file", "format": "text", "content": content}
        self.api("PUT", f"/api/contents/{path}", json=body).raise_for_status()

    @contextmanager
    def kernel(self) -> Iterator[Kernel]:
        """A python3 kernel on the user's server, shut down afterwards."""
        answer = self.api("POST", "/api/kernels", json={"name": "python3"})
        answer.raise_for_status()
        kernel_id = answer.json()["id"]
        url = self.server.replace("http://", "ws://") + f"/api/kernels/{kernel_id}/channels"
        connection = websocket.create_connection(
            url, header=[f"Authorization: token {self.token}"], timeout=300
        )
        try:
            yield Kernel(connection, self.name)
        finally:
            connection.close()
            self.api("DELETE", f"/api/kernels/{kernel_id}")

    def server_processes(self) -> list[psutil.Process]:
        """The user's server and its kernels."""
        return processes_of(self.uid)


def decode(frame: str | bytes) -> dict:
    """A kernel message from the websocket: JSON text, or binary (a widget's buffers).

    A binary frame is the count of parts and their offsets (big-endian uint32), then the parts;
    the first part is the message's JSON.
    """
    if isinstance(frame, str):
        return json.loads(frame)
    count = int.from_bytes(frame[:4], "big")
    offsets = [int.from_bytes(frame[4 + 4 * k : 8 + 4 * k], "big") for k in range(count)]
    end = offsets[1] if count > 1 else len(frame)
    return json.loads(frame[offsets[0] : end])


class Kernel:
    """Runs code in a kernel over its websocket, as JupyterLab does, collecting the outputs."""

    def __init__(self, connection: websocket.WebSocket, username: str) -> None:
        self.connection = connection
        self.session = uuid.uuid4().hex
        self.username = username

    def execute(self, code: str) -> list[nbformat.NotebookNode]:
        """Run ``code``; return its outputs as notebook outputs (streams, results, errors)."""
        msg_id = uuid.uuid4().hex
        header = {
            "msg_id": msg_id,
            "username": self.username,
            "session": self.session,
            "msg_type": "execute_request",
            "version": "5.3",
            "date": datetime.datetime.now(datetime.timezone.utc).isoformat(),
        }
        content = {
            "code": code,
            "silent": False,
            "store_history": True,
            "user_expressions": {},
            "allow_stdin": False,
            "stop_on_error": False,
        }
        message = {"header": header, "parent_header": {}, "metadata": {}, "content": content}
        self.connection.send(json.dumps({**message, "channel": "shell", "buffers": []}))
        outputs = []
        while True:
            reply = decode(self.connection.recv())
            if reply.get("parent_header", {}).get("msg_id") != msg_id:
                continue
            kind = reply["msg_type"]
            if kind in ("stream", "display_data", "execute_result", "error"):
                outputs.append(nbformat.v4.output_from_msg(reply))
            elif kind == "status" and reply["content"]["execution_state"] == "idle":
                return outputs

    def run_cells(self, notebook: nbformat.NotebookNode, indices: list[int]) -> None:
        """Run the given code cells of ``notebook`` in order, storing outputs in the cells."""
        for count, index in enumerate(indices, start=1):
            cell = notebook.cells[index]
            cell.outputs = self.execute(cell.source)
            cell.execution_count = count


class Classroom:
    """A course hub with an instructor and students, all real local accounts.

    Parameters
    ----------
    students : int
        How many student accounts to create.
    prefix : str
        The accounts' prefix; left-over accounts with it (from a killed run) are removed first.
    """

    course_id = "sph-density"

    def __init__(self, students: int, prefix: str = "sphtest") -> None:
        self.prefix = prefix
        self.groups = {"students": f"{prefix}-students", "instructors": f"{prefix}-instructors"}
        self.instructor = User(self, f"{prefix}-teacher", secrets.token_urlsafe(12))
        self.students = [
            User(self, f"{prefix}-s{k}", secrets.token_urlsafe(12)) for k in range(1, students + 1)
        ]
        self.work = Path(tempfile.mkdtemp(prefix=f"{prefix}-hub-"))
        self.work.chmod(0o755)
        self.exchange = self.work / "exchange"
        self.state = self.work / "state"
        self.ports = free_ports(3)
        self.url = f"http://127.0.0.1:{self.ports[0]}"
        self.hub: subprocess.Popen | None = None
        self.log = self.work / "hub.log"

    @property
    def users(self) -> list[User]:
        """The instructor, then the students."""
        return [self.instructor, *self.students]

    def environ(self) -> dict[str, str]:
        """The environment of ``hub/start.py`` for this classroom."""
        return {
            "PATH": "/usr/local/bin:/usr/bin:/bin",
            "LANG": "C.UTF-8",
            "SPH_HUB_ENV": str(hub_env()),
            "SPH_HUB_PORT": str(self.ports[0]),
            "SPH_HUB_API_PORT": str(self.ports[1]),
            "SPH_HUB_INTERNAL_PORT": str(self.ports[2]),
            "SPH_HUB_STATE": str(self.state),
            "SPH_HUB_EXCHANGE": str(self.exchange),
            "SPH_HUB_COURSE_ID": self.course_id,
            "SPH_HUB_STUDENTS": self.groups["students"],
            "SPH_HUB_INSTRUCTORS": self.groups["instructors"],
        }

    def start_command(self) -> list[str]:
        """The command that starts the hub (any Python 3 runs hub/start.py)."""
        return [str(hub_env() / "bin" / "python"), str(HERE / "start.py")]

    # accounts -------------------------------------------------------------------------------

    def remove_leftovers(self) -> None:
        """Accounts and groups with this prefix, from a run that could not clean up."""
        import grp
        import pwd

        for entry in pwd.getpwall():
            if entry.pw_name.startswith(f"{self.prefix}-"):
                end_processes(processes_of(entry.pw_uid))
                subprocess.run(["userdel", "-r", entry.pw_name], capture_output=True)
        for entry in grp.getgrall():
            if entry.gr_name in self.groups.values():
                subprocess.run(["groupdel", entry.gr_name], capture_output=True)

    def create_accounts(self) -> None:
        """The groups, then each account with a home folder and a password."""
        for group in self.groups.values():
            run("groupadd", group)
        run("useradd", "-m", "-s", "/bin/bash", "-G", self.groups["instructors"],
            self.instructor.name)  # fmt: skip
        for student in self.students:
            run("useradd", "-m", "-s", "/bin/bash", "-G", self.groups["students"], student.name)
        lines = "".join(f"{u.name}:{u.password}\n" for u in self.users)
        run("chpasswd", input=lines)

    def remove_accounts(self) -> None:
        """End each account's processes by id (kernels outlive their server), then userdel -r."""
        import pwd

        for user in self.users:
            try:
                uid = pwd.getpwnam(user.name).pw_uid
            except KeyError:
                continue
            end_processes(processes_of(uid))
            subprocess.run(["userdel", "-r", user.name], capture_output=True)
        for group in self.groups.values():
            subprocess.run(["groupdel", group], capture_output=True)

    # the hub --------------------------------------------------------------------------------

    def start_hub(self, timeout: float = 180.0) -> None:
        """Run hub/start.py and poll the hub's API until it answers."""
        with self.log.open("w") as log:
            self.hub = subprocess.Popen(
                self.start_command(),
                env=self.environ(),
                stdout=log,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                cwd=self.work,
                preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
            )
        start = time.perf_counter()
        while True:
            if self.hub.poll() is not None:
                raise RuntimeError(f"the hub exited ({self.hub.returncode}):\n{self.log_tail()}")
            try:
                if requests.get(f"{self.url}/hub/api/", timeout=5).ok:
                    return
            except requests.ConnectionError:
                pass
            if time.perf_counter() - start > timeout:
                raise TimeoutError(f"the hub did not answer in {timeout:.0f} s:\n{self.log_tail()}")
            time.sleep(0.3)

    def log_tail(self, lines: int = 40) -> str:
        """The end of the hub's log."""
        if not self.log.exists():
            return ""
        return "\n".join(self.log.read_text(errors="replace").splitlines()[-lines:])

    def hub_processes(self) -> list[psutil.Process]:
        """The hub, the proxy and the culler (the hub's descendants not owned by an account)."""
        if self.hub is None:
            return []
        try:
            hub = psutil.Process(self.hub.pid)
            return [hub, *(p for p in hub.children(recursive=True) if p.uids().real == 0)]
        except psutil.NoSuchProcess:
            return []

    def stop_hub(self) -> None:
        """SIGTERM the hub (it stops the servers and the proxy), then end what is left by id."""
        if self.hub is None:
            return
        try:
            tree = [psutil.Process(self.hub.pid)]
            tree += tree[0].children(recursive=True)
        except psutil.NoSuchProcess:
            tree = []
        end_processes(tree[:1], grace=30.0)
        end_processes(tree[1:])
        self.hub.wait()

    def __enter__(self) -> Classroom:
        self.remove_leftovers()
        try:
            self.create_accounts()
            self.start_hub()
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        try:
            self.stop_hub()
        finally:
            self.remove_accounts()
            shutil.rmtree(self.work, ignore_errors=True)
