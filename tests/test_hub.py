"""A class on the real course hub, end to end, on 127.0.0.1 (hub/, hub/classroom.py).

One instructor and eight students, all real local accounts. The instructor uploads lessons 01
and 06 to the course folder and generates and releases them with the formgrader; each student
logs in through the hub, starts a server, fetches the assignment with nbgrader's assignment
list, writes answers (complete, half done, untouched; one submits twice, one edits a locked
check cell), runs the lesson's import, answer and check cells in a kernel of their own server
and submits; the instructor collects with the formgrader, autogrades all the submissions with
one ``nbgrader autograde`` (run in a kernel of the instructor's server, as from its terminal)
and exports the grades. The whole class runs once, in a module fixture that ends every process
it started and removes every account before the tests read what it recorded.

Needs root and the course environment (make hub-env); otherwise skipped with one line, or
failed when SPH_REQUIRE_HUB=1 (set by .ci/run).
"""

from __future__ import annotations

import csv
import io
import json
import os
import pwd
import re
import socket
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import nbformat
import psutil
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "hub"))

import classroom  # noqa: E402

from sph_lib.course.editions import BEGIN, STUB, student_notebook  # noqa: E402

REASON = classroom.unavailable()
if REASON and os.environ.get("SPH_REQUIRE_HUB") == "1":
    raise RuntimeError(f"SPH_REQUIRE_HUB=1 but {REASON}")
pytestmark = [pytest.mark.hub, pytest.mark.skipif(REASON is not None, reason=REASON or "")]

LESSONS = [
    next(ROOT.glob("notebooks/01_*.ipynb")).name,
    next(ROOT.glob("notebooks/06_*.ipynb")).name,
]
ASSIGNMENT = "lessons"
COURSE = classroom.Classroom.course_id
EDITED_CHECK = 'print("Correct: (I edited this check cell)")'
# what each student does, and the score it must get (one point per exercise, two per lesson)
PLANS = {
    "s1": ("complete", 4),
    "s2": ("complete", 4),
    "s3": ("complete", 4),
    "s4": ("half", 2),
    "s5": ("half", 2),
    "s6": ("untouched", 0),
    "s7": ("twice", 4),  # half done first, complete second: the latest counts
    "s8": ("edited check", 2),  # half done, and the second check of lesson 01 made to pass
}


def exercise_cells(notebook: nbformat.NotebookNode) -> list[tuple[int, int]]:
    """(solution cell, check cell) of each exercise, in order, from nbgrader's metadata."""
    kinds = [c.metadata.get("nbgrader", {}) for c in notebook.cells]
    solutions = [k for k, kind in enumerate(kinds) if kind.get("solution")]
    checks = [k for k, kind in enumerate(kinds) if kind.get("grade")]
    assert len(solutions) == len(checks) == 2
    return list(zip(solutions, checks, strict=True))


def answer(release: nbformat.NotebookNode, name: str, done: int, edit_check: bool = False):
    """The release with the first ``done`` exercises solved (the instructor's answer cells)."""
    solved = nbformat.read(ROOT / "notebooks" / name, as_version=4)
    notebook = nbformat.from_dict(release)
    for rank, (solution, check) in enumerate(exercise_cells(notebook)):
        assert STUB in notebook.cells[solution].source
        if rank < done:
            assert BEGIN in solved.cells[solution].source
            notebook.cells[solution].source = solved.cells[solution].source
        elif edit_check:
            notebook.cells[check].source = EDITED_CHECK
    return notebook


def cells_a_student_runs(notebook: nbformat.NotebookNode) -> list[int]:
    """The first code cell (the imports), then each exercise's answer and check cells."""
    first = next(k for k, c in enumerate(notebook.cells) if c.cell_type == "code")
    return [first, *(k for pair in exercise_cells(notebook) for k in pair)]


def student_works(hub: classroom.Classroom, student: classroom.User, plan: str) -> dict:
    """Log in, start the server, fetch, answer, run in a kernel, save and submit."""
    student.login()
    student.start_server()
    params = {"course_id": COURSE, "assignment_id": ASSIGNMENT}
    fetched = student.api("POST", "/assignments/fetch", params=params).json()
    assert fetched["success"], fetched
    record = {"spawn": student.spawn_seconds, "kernel_outputs": {}, "fetched": {}}
    rounds = {"complete": [2], "half": [1], "untouched": [0], "twice": [1, 2], "edited check": [1]}
    with student.kernel() as kernel:
        for done in rounds[plan]:
            for name in LESSONS:
                path = f"{ASSIGNMENT}/{name}"
                release = student.read_notebook(path) if done < 2 or plan != "twice" else None
                if release is not None:
                    record["fetched"].setdefault(name, release)
                edit = plan == "edited check" and name == LESSONS[0]
                notebook = answer(record["fetched"][name], name, done, edit)
                kernel.execute("%reset -f")
                kernel.run_cells(notebook, cells_a_student_runs(notebook))
                record["kernel_outputs"][name] = [
                    notebook.cells[k].outputs for pair in exercise_cells(notebook) for k in pair[1:]
                ]
                student.write_file(path, notebook)
            submitted = student.api("POST", "/assignments/submit", params=params).json()
            assert submitted["success"], submitted
    record["processes"] = student.server_processes()
    record["listening"] = listening_addresses(record["processes"])
    return record


def listening_addresses(processes: list[psutil.Process]) -> set[str]:
    """The IP addresses the processes listen on (TCP)."""
    found = set()
    for process in processes:
        try:
            for connection in process.net_connections(kind="tcp"):
                if connection.status == psutil.CONN_LISTEN:
                    found.add(connection.laddr.ip)
        except psutil.NoSuchProcess:
            pass
    return found


def instructor_runs(teacher: classroom.User, command: str) -> str:
    """A shell command in the course folder, from a kernel of the instructor's server."""
    code = (
        "import os, subprocess\n"
        f"r = subprocess.run({command!r}, shell=True, cwd=os.path.expanduser('~/{COURSE}'),"
        " capture_output=True, text=True)\n"
        "print(r.returncode)\nprint(r.stdout[-4000:] + r.stderr[-4000:])\n"
    )
    with teacher.kernel() as kernel:
        outputs = kernel.execute(code)
    text = "".join(o.get("text", "") for o in outputs)
    assert text.startswith("0\n"), f"{command}:\n{text}"
    return text


@pytest.fixture(scope="module")
def lesson_class():
    hub = classroom.Classroom(students=len(PLANS))
    record: dict = {"students": {}}
    with hub:
        try:
            teacher = hub.instructor
            teacher.login()
            teacher.start_server()
            record["teacher_spawn"] = teacher.spawn_seconds
            for name in LESSONS:
                source = nbformat.read(ROOT / "notebooks" / name, as_version=4)
                teacher.write_file(f"{COURSE}/source/{ASSIGNMENT}/{name}", source)
            for step in ("assign", "release"):
                done = teacher.api("POST", f"/formgrader/api/assignment/{ASSIGNMENT}/{step}").json()
                assert done["success"], done
            plans = dict(zip(hub.students, (plan for plan, _ in PLANS.values()), strict=True))
            with ThreadPoolExecutor(len(plans)) as pool:
                works = {s: pool.submit(student_works, hub, s, plan) for s, plan in plans.items()}
                for student, work in works.items():
                    record["students"][student.name] = work.result()
            collected = teacher.api("POST", f"/formgrader/api/assignment/{ASSIGNMENT}/collect")
            assert collected.json()["success"], collected.text
            # two autograde processes, each on half of the students (a 2-core machine); each
            # writes its own students' grades, and SQLite serialises the short writes
            runs = [
                f"(nbgrader autograde {ASSIGNMENT} --student '{hub.prefix}-s[{glob}]' "
                f"> ag{k}.log 2>&1; echo $? > ag{k}.rc) &"
                for k, glob in enumerate(["1-4", "5-9"])
            ]
            both_ok = '[ "$(cat ag0.rc ag1.rc)" = "$(printf \'0\\n0\')" ]'
            record["autograde_log"] = instructor_runs(
                teacher, " ".join(runs) + f" wait; cat ag0.log ag1.log; {both_ok}"
            )
            instructor_runs(teacher, "nbgrader export --to grades.csv")
            grades = teacher.api("GET", f"/api/contents/{COURSE}/grades.csv").json()["content"]
            record["grades"] = list(csv.DictReader(io.StringIO(grades)))
            record["autograded"] = {
                (s.name, name): teacher.read_notebook(
                    f"{COURSE}/autograded/{s.name}/{ASSIGNMENT}/{name}"
                )
                for s in hub.students
                for name in LESSONS
            }
            record["student_formgrader"] = hub.students[0].api("GET", "/formgrader/api/assignments")
            record["teacher_formgrader"] = teacher.api("GET", "/formgrader/api/assignments")
            record["student_lab"] = hub.students[0].api("GET", "/lab").text
            record["hub_processes"] = [p.cmdline() for p in hub.hub_processes()]
            record["hub_listening"] = listening_addresses(hub.hub_processes())
            record["pids"] = [p.pid for p in hub.hub_processes()]
            for student in hub.users:
                record["pids"] += [p.pid for p in student.server_processes()]
        except BaseException:
            print(hub.log_tail(60))
            raise
    record["names"] = [u.name for u in hub.users]
    record["work"] = hub.work
    return record


def test_every_student_gets_the_expected_score(lesson_class):
    scores = {row["student_id"]: row for row in lesson_class["grades"]}
    expected = {f"sphtest-{key}": points for key, (_, points) in PLANS.items()}
    assert {k: float(v["score"]) for k, v in scores.items()} == expected
    assert {float(v["max_score"]) for v in scores.values()} == {4.0}


def test_students_see_the_check_verdicts_in_their_own_kernel(lesson_class):
    """The check cells run in each student's kernel say what the autograder will."""
    for key, (plan, _) in PLANS.items():
        outputs = lesson_class["students"][f"sphtest-{key}"]["kernel_outputs"][LESSONS[1]]
        verdicts = ["Correct:" in "".join(o.get("text", "") for o in out) for out in outputs]
        expected = {"complete": [True, True], "twice": [True, True], "untouched": [False, False]}
        assert verdicts == expected.get(plan, [True, False]), (key, outputs)


def test_the_fetched_release_is_the_student_edition(lesson_class):
    for name in LESSONS:
        fetched = lesson_class["students"]["sphtest-s1"]["fetched"][name].cells
        edition = nbformat.reads(student_notebook(ROOT / "notebooks" / name), 4).cells
        assert [(c.cell_type, c.source) for c in fetched] == [
            (c.cell_type, c.source) for c in edition
        ]
        assert [c.metadata.get("nbgrader") for c in fetched] == [
            c.metadata.get("nbgrader") for c in edition
        ]


def test_an_edited_locked_check_cell_is_restored_by_autograde(lesson_class):
    graded = lesson_class["autograded"][("sphtest-s8", LESSONS[0])]
    source = nbformat.read(ROOT / "notebooks" / LESSONS[0], as_version=4)
    check = exercise_cells(graded)[1][1]
    assert graded.cells[check].source == source.cells[check].source != EDITED_CHECK
    assert any(o.output_type == "error" for o in graded.cells[check].outputs)
    assert "has changed" in lesson_class["autograde_log"]  # nbgrader's warning, then restore


def test_the_feedback_shows_the_check_sentences(lesson_class):
    def checks(student):
        notebook = lesson_class["autograded"][(student, LESSONS[0])]
        return [notebook.cells[k].outputs for _, k in exercise_cells(notebook)]

    for outputs in checks("sphtest-s1"):
        assert [o.output_type for o in outputs] == ["stream"]
        assert outputs[0].text.startswith("Correct:")
    for outputs in checks("sphtest-s6"):
        errors = [o for o in outputs if o.output_type == "error"]
        assert [e.ename for e in errors] == ["NotImplementedError"]
        assert "replace this line with your solution" in errors[0].evalue


def test_only_the_instructor_gets_the_formgrader(lesson_class):
    assert lesson_class["teacher_formgrader"].status_code == 200
    assert lesson_class["student_formgrader"].status_code == 404
    page = lesson_class["student_lab"]
    data = re.search(r'id="jupyter-config-data"[^>]*>(.*?)</script>', page, re.DOTALL)
    disabled = json.loads(data.group(1))["disabledExtensions"]
    assert "@jupyter/nbgrader:formgrader" in disabled
    assert "@jupyter/nbgrader:assignment-list" not in disabled


def test_servers_and_hub_listen_on_127_0_0_1_only(lesson_class):
    addresses = set(lesson_class["hub_listening"])
    for record in lesson_class["students"].values():
        addresses |= record["listening"]
    assert addresses == {"127.0.0.1"}
    assert any("jupyterhub_idle_culler" in " ".join(c) for c in lesson_class["hub_processes"])
    assert any("configurable-http-proxy" in " ".join(c) for c in lesson_class["hub_processes"])


def test_nothing_is_left_after_the_class(lesson_class):
    assert not [pid for pid in lesson_class["pids"] if psutil.pid_exists(pid)]
    for name in lesson_class["names"]:
        with pytest.raises(KeyError):
            pwd.getpwnam(name)
        assert not Path("/home", name).exists()
    assert not lesson_class["work"].exists()


# starting the hub wrong: one line, exit status 2 ------------------------------------------


def start(**settings: str) -> subprocess.CompletedProcess:
    env = {
        "PATH": "/usr/bin:/bin",
        "SPH_HUB_ENV": str(classroom.hub_env()),
        "SPH_HUB_STUDENTS": "root",
        "SPH_HUB_INSTRUCTORS": "root",
        **settings,
    }
    command = [sys.executable, str(ROOT / "hub" / "start.py")]
    return subprocess.run(command, env=env, capture_output=True, text=True, timeout=60)


def test_a_taken_port_is_one_line():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        ports = classroom.free_ports(2)
        result = start(
            SPH_HUB_PORT=str(port), SPH_HUB_API_PORT=str(ports[0]),
            SPH_HUB_INTERNAL_PORT=str(ports[1]), SPH_HUB_EXCHANGE=tempfile.mkdtemp(),
        )  # fmt: skip
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.count("\n") == 1
    assert f"port {port} on 127.0.0.1" in result.stderr and "taken" in result.stderr


@pytest.mark.parametrize("case", ["not writable by all", "cannot be created"])
def test_an_exchange_students_cannot_write_is_one_line(case, tmp_path):
    if case == "not writable by all":
        exchange = tmp_path / "exchange"
        exchange.mkdir(mode=0o755)
        exchange.chmod(0o755)
        expected = "is not writable by every account (mode 0755)"
    else:
        (tmp_path / "a-file").write_text("")
        exchange = tmp_path / "a-file" / "exchange"
        expected = "cannot be created"
    ports = classroom.free_ports(3)
    result = start(
        SPH_HUB_PORT=str(ports[0]), SPH_HUB_API_PORT=str(ports[1]),
        SPH_HUB_INTERNAL_PORT=str(ports[2]), SPH_HUB_EXCHANGE=str(exchange),
    )  # fmt: skip
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert str(exchange) in result.stderr and expected in result.stderr
