"""pytest plugin: each notebook is executed once per test session, and every test reads that run.

Loaded with ``-p notebook_runs`` by the pytest options in ``pyproject.toml`` (``tests/`` is on
the ``pythonpath``), so ``python -m pytest notebooks/04_density.ipynb`` uses it too.

* **One run per notebook.** :class:`NotebookRuns` executes notebooks ``--notebook-jobs`` at a
  time (default 2, the machine's two cores), each with
  :func:`sph_lib.course.reports.report_client`: a fresh ``python3`` kernel in the notebook's
  folder, the reports' figure descriptions, widget state saved, errors kept in the outputs.
  The executed copies are written to ``<cache>/executed/``; the cache is a temporary folder
  removed at the end, or ``--notebook-cache DIR``, kept. Once collection is done, every run
  the selected tests need is queued, longest first (by the timings saved in the notebook),
  and the tests that read runs are moved to the end, so the library tests run meanwhile.
* **Strict nbval on that run.** ``--nbval`` still decides what is collected; the collector is
  swapped for :class:`ExecutedNotebook`, whose items are nbval's own :class:`IPyNbCell` with
  only the execution replaced: nbval's cell options (tags ``nbval-ignore-output``,
  ``nbval-skip``, ``raises-exception`` and the comment markers), ``--nbval-sanitize-with``,
  ``--nbval-lax``, its output comparison and its failure report are used unchanged. A cell
  that raises, a changed output, a missing or an unexpected one fails its item.
* **The student edition**, written once by ``python -m sph_lib.course.editions``; its
  exercises (:func:`exercise_slice`: answer stubs, checks, the cells using the answers and
  what they read) executed in the same pool (fixture ``executed_student_edition``), all in
  one kernel, one after another, with the namespace reset between them (``%reset -f``): a
  kernel's start costs more than most of them. Every other cell is the instructor's,
  unchanged (``tests/test_editions.py``), and reads no answer.
* **Markers.** ``notebook`` is put on every item that reads a run (the nbval items and the
  tests using ``notebook_runs``, ``executed_lessons`` or ``executed_student_edition``);
  ``browser``, ``nbgrader`` and ``hub`` are set by their modules (``pytestmark``). All are
  registered in ``pyproject.toml``.
"""

from __future__ import annotations

import ast
import copy
import datetime
import itertools
import os
import shutil
import signal
import subprocess
import symtable
import sys
import tempfile
import threading
import time
from collections.abc import Iterable, Iterator, Mapping
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

import nbformat
import pytest
from nbval.plugin import IPyNbCell, IPyNbFile, coalesce_streams

ROOT = Path(__file__).resolve().parents[1]
LESSONS = ROOT / "notebooks"
NOTEBOOK_GLOB = "[0-9][0-9]_*.ipynb"
RUN_FIXTURES = ("notebook_runs", "executed_lessons", "executed_student_edition")
RUNS_KEY = pytest.StashKey["NotebookRuns"]()


def lessons() -> list[Path]:
    """The lessons, ``notebooks/NN_name.ipynb``, found by name (new ones included)."""
    return sorted(LESSONS.glob(NOTEBOOK_GLOB))


def saved_seconds(path: Path) -> float:
    """How long the saved run of a notebook took (0 if it holds no timings)."""
    try:
        cells = nbformat.read(path, as_version=4).cells
    except (OSError, ValueError):
        return 0.0
    stamps = [
        stamp
        for cell in cells
        for stamp in (
            cell.metadata.get("execution", {}).get("iopub.execute_input"),
            cell.metadata.get("execution", {}).get("shell.execute_reply"),
        )
        if stamp
    ]
    if not stamps:
        return 0.0
    times = [datetime.datetime.fromisoformat(s.replace("Z", "+00:00")) for s in stamps]
    return (max(times) - min(times)).total_seconds()


def _names(code: str, bound: set[str], read: set[str]) -> None:
    """Add what one simple statement (or expression) binds and reads from outside it."""
    table = symtable.symtable(code, "<cell>", "exec")
    names = table.get_symbols()
    reads = {s.get_name() for s in names if s.is_referenced()}
    binds = {s.get_name() for s in names if s.is_assigned() or s.is_imported()}
    scopes = list(table.get_children())
    while scopes:  # a function's own arguments and locals are not the notebook's names
        scope = scopes.pop()
        scopes.extend(scope.get_children())
        names = scope.get_symbols()
        reads |= {s.get_name() for s in names if s.is_referenced() and s.is_global()}
        binds |= {s.get_name() for s in names if s.is_declared_global()}
    tree = ast.parse(code)
    for node in ast.walk(tree):
        if isinstance(node, ast.AugAssign) and isinstance(node.target, ast.Name):
            reads.add(node.target.id)  # x += 1 reads x (symtable calls it assigned only)
        magic = (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr in ("run_line_magic", "run_cell_magic")
            and node.args
            and isinstance(node.args[-1], ast.Constant)
            and isinstance(node.args[-1].value, str)
        )
        if magic:  # the Python a magic runs: %timeit f(x), %%time
            try:
                _statements(ast.parse(node.args[-1].value).body, binds, reads)
            except SyntaxError:  # not Python (%matplotlib inline, %%bash)
                pass
    read |= reads - bound
    bound |= binds


def _statements(body: list[ast.stmt], bound: set[str], read: set[str]) -> None:
    """Walk statements in order; a loop's or a with's target is bound before its body."""
    for statement in body:
        if isinstance(statement, ast.For | ast.AsyncFor):
            _names(ast.unparse(statement.iter), bound, read)
            _names(f"{ast.unparse(statement.target)} = None", bound, read)
            _statements(statement.body + statement.orelse, bound, read)
        elif isinstance(statement, ast.While | ast.If):
            _names(ast.unparse(statement.test), bound, read)
            _statements(statement.body + statement.orelse, bound, read)
        elif isinstance(statement, ast.With | ast.AsyncWith):
            for item in statement.items:
                _names(ast.unparse(item.context_expr), bound, read)
                if item.optional_vars is not None:
                    _names(f"{ast.unparse(item.optional_vars)} = None", bound, read)
            _statements(statement.body, bound, read)
        elif isinstance(statement, ast.Try):
            _statements(statement.body, bound, read)
            for handler in statement.handlers:
                if handler.type is not None:
                    _names(ast.unparse(handler.type), bound, read)
                if handler.name:
                    bound.add(handler.name)
                _statements(handler.body, bound, read)
            _statements(statement.orelse + statement.finalbody, bound, read)
        else:
            _names(ast.unparse(statement), bound, read)


def bound_and_read(source: str) -> tuple[set[str], set[str]]:
    """The global names a code cell binds, and those it reads from earlier cells.

    Statement by statement, in the order they run, from Python's own scopes
    (:mod:`symtable`): a name is read from earlier cells unless the cell bound it before
    (``x = x[mask]`` and ``x += 1`` read x; ``for x in xs:`` binds x for its body); inside a
    function, class, lambda or comprehension only the names that resolve to the notebook's
    globals are reads. IPython turns magics into calls first, and the Python a line or cell
    magic runs (``%timeit f(x)``) counts too.
    """
    from IPython.core.inputtransformer2 import TransformerManager

    bound: set[str] = set()
    read: set[str] = set()
    _statements(ast.parse(TransformerManager().transform_cell(source)).body, bound, read)
    return bound, read


def _exercise_kind(cell: nbformat.NotebookNode) -> str:
    """'answer', 'check' or '' (from nbgrader's metadata, stamped from the markers)."""
    meta = cell.metadata.get("nbgrader", {})
    return "answer" if meta.get("solution") else "check" if meta.get("grade") else ""


def exercise_slice(notebook: nbformat.NotebookNode) -> tuple[list[int], set[str]]:
    """The code cells a student's exercises touch, with what they need; the answers' names.

    The answer cells (nbgrader ``solution``), the check cells (``grade``), the cells that
    use an answer (they read a name an answer cell binds, or one a cell using an answer
    binds, and so on down the notebook), and, back to front, the last earlier cell that binds
    each global name one of those reads (the imports, a set-up). Every other code cell is the
    instructor edition's, unchanged, and reads nothing that comes from an answer: the
    session's run of the lesson executes it. Not seen: a cell that changes state without a
    name (``np.random.seed``, ``os.chdir``) or binds through ``from m import *``.
    """
    cells = notebook.cells
    scopes = {k: bound_and_read(c.source) for k, c in enumerate(cells) if c.cell_type == "code"}
    exercises = {k for k in scopes if _exercise_kind(cells[k])}
    answers = {
        name for k in exercises if _exercise_kind(cells[k]) == "answer" for name in scopes[k][0]
    }
    derived, needed = set(answers), set(exercises)
    for k, (bound, read) in sorted(scopes.items()):  # in order: what an answer reaches
        if k in exercises or read & derived:
            needed.add(k)
            derived |= bound if _exercise_kind(cells[k]) != "check" else set()
        else:
            derived -= bound  # bound again from the instructor's code alone
    todo = sorted(needed)
    while todo:
        k = todo.pop()
        for name in scopes[k][1]:
            binder = max((j for j in scopes if j < k and name in scopes[j][0]), default=None)
            if binder is not None and binder not in needed:
                needed.add(binder)
                todo.append(binder)
    return sorted(needed), answers


def write_exercise_slices(student: Path, target: Path) -> list[Path]:
    """Each student notebook cut to its :func:`exercise_slice`, in order, into ``target``.

    A kept cell carries its index in the whole notebook (``metadata.sph_cell``).
    """
    target.mkdir(parents=True, exist_ok=True)
    written = []
    for path in sorted(student.glob(NOTEBOOK_GLOB)):
        notebook = nbformat.read(path, as_version=4)
        needed, _ = exercise_slice(notebook)
        for k in needed:
            notebook.cells[k].metadata["sph_cell"] = k
        notebook.cells = [notebook.cells[k] for k in needed]
        nbformat.write(notebook, target / path.name)
        written.append(target / path.name)
    return written


RESET = "import matplotlib.pyplot as _plt\n_plt.close('all')\n%reset -f"
"""The cell between two notebooks run in one kernel: figures closed, every name unbound."""


class _Part:
    """One notebook's result of a run of several (:meth:`NotebookRuns.submit_together`)."""

    def __init__(self, together: Future, path: Path) -> None:
        self._together, self._path = together, path

    def result(self) -> nbformat.NotebookNode:
        return self._together.result()[self._path]

    def cancel(self) -> bool:
        return self._together.cancel()


class NotebookRuns:
    """Executes each notebook once, ``jobs`` at a time, and hands out the executed notebook.

    Parameters
    ----------
    cache : pathlib.Path
        Folder of the executed copies (``executed/``) and the student edition (``student/``).
    jobs : int
        Notebooks executed at the same time.
    """

    def __init__(self, cache: Path, jobs: int) -> None:
        self.cache = cache
        self._pool = ThreadPoolExecutor(max_workers=jobs, thread_name_prefix="notebook-run")
        self._futures: dict[Path, Future] = {}
        self._clients: dict[Path, object] = {}
        self._lock = threading.Lock()
        self._student: tuple[Path, subprocess.CompletedProcess] | None = None
        self.seconds: dict[Path, float] = {}
        self.executions = 0  # kernels started
        self.notebooks = 0  # notebooks executed in them
        self._numbers = itertools.count(1)

    def executed_path(self, path: Path) -> Path:
        """Where the executed copy of ``path`` is written."""
        path = path.resolve()
        try:
            folder = path.parent.relative_to(ROOT)
        except ValueError:
            folder = Path(path.parent.name)
        return self.cache / "executed" / folder / path.name

    def submit(self, paths: Iterable[Path]) -> None:
        """Queue the notebooks not queued yet, longest first."""
        with self._lock:
            new = [p.resolve() for p in paths if p.resolve() not in self._futures]
            for path in sorted(dict.fromkeys(new), key=saved_seconds, reverse=True):
                self._futures[path] = self._pool.submit(self._run, path)

    def _run(self, path: Path) -> nbformat.NotebookNode:
        start = time.perf_counter()
        self.executions += 1
        self.notebooks += 1
        notebook = nbformat.read(path, as_version=4)
        client = self._client(notebook, path.parent)
        self._clients[path] = client
        try:
            client.execute(stderr=subprocess.DEVNULL)
        finally:
            self._clients.pop(path, None)
        target = self.executed_path(path)
        target.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(notebook, target)
        self.seconds[path] = time.perf_counter() - start
        return notebook

    def submit_together(self, paths: Iterable[Path]) -> None:
        """Queue notebooks to run one after another in one kernel, as one job.

        Each starts with the kernel's namespace reset (``%reset -f``, figures closed), so a
        notebook sees nothing another one bound, and each gets its own executed copy. For
        notebooks that are short beside a kernel's start (the student edition's exercises:
        one kernel for 16, about 1.5 s each saved).
        """
        with self._lock:
            new = [p.resolve() for p in paths if p.resolve() not in self._futures]
            if new:
                together = self._pool.submit(self._run_together, new)
                for path in new:
                    self._futures[path] = _Part(together, path)

    def _client(self, notebook: nbformat.NotebookNode, folder: Path):
        from sph_lib.course.reports import report_client

        number = next(self._numbers)  # names this run's kernel sockets (atomic: no lock)
        client = report_client(notebook, folder, allow_errors=True)
        # the kernel talks over Unix sockets of its own: with many processes starting kernels
        # at once (the two sessions of make test, a hub's servers), TCP ports picked free can
        # be taken before the kernel binds them, and the kernel dies at start-up
        sockets = self.cache / "kernels" / f"k{number}"
        sockets.parent.mkdir(parents=True, exist_ok=True)
        client.config.KernelManager.transport = "ipc"
        client.config.KernelManager.ip = str(sockets)
        return client

    def _run_together(self, paths: list[Path]) -> dict[Path, nbformat.NotebookNode]:
        start = time.perf_counter()
        self.executions += 1
        self.notebooks += len(paths)
        combined = nbformat.v4.new_notebook()
        parts = []
        for path in paths:
            notebook = nbformat.read(path, as_version=4)
            combined.cells.append(nbformat.v4.new_code_cell(RESET))
            parts.append((path, notebook, len(combined.cells)))
            combined.cells.extend(notebook.cells)  # the same cells: executed in place
        combined.metadata = copy.deepcopy(parts[0][1].metadata)
        client = self._client(combined, paths[0].parent)
        self._clients[paths[0]] = client
        try:
            client.execute(stderr=subprocess.DEVNULL)
        finally:
            self._clients.pop(paths[0], None)
        for cell in combined.cells:
            if cell.source == RESET:
                errors = [o for o in cell.outputs if o.output_type == "error"]
                assert not errors, f"the reset between notebooks failed: {errors[0].evalue}"
        results = {}
        for path, notebook, _ in parts:
            target = self.executed_path(path)
            target.parent.mkdir(parents=True, exist_ok=True)
            nbformat.write(notebook, target)
            results[path] = notebook
        self.seconds[paths[0].parent / f"{len(paths)} notebooks in one kernel"] = (
            time.perf_counter() - start
        )
        return results

    def result(self, path: Path) -> nbformat.NotebookNode:
        """The executed notebook (queued now if it was not), once its run is done.

        A copy: a test may change it. Raises what the run raised (a dead kernel, a timeout).
        """
        self.submit([path])
        return copy.deepcopy(self._futures[path.resolve()].result())

    def student_edition(self) -> tuple[Path, subprocess.CompletedProcess]:
        """The student edition of the lessons, written once by the editions command line."""
        with self._lock:
            if self._student is None:
                target = self.cache / "student"
                result = subprocess.run(
                    [sys.executable, "-m", "sph_lib.course.editions", str(LESSONS), str(target)],
                    capture_output=True,
                    text=True,
                    timeout=300,
                )
                if result.returncode == 0:
                    write_exercise_slices(target, self.cache / "student-exercises")
                self._student = (target, result)
        return self._student

    def close(self) -> None:
        """Drop the queued runs and stop the kernels still running (by their process id)."""
        for future in self._futures.values():
            future.cancel()
        for client in list(self._clients.values()):
            provisioner = getattr(getattr(client, "km", None), "provisioner", None)
            pid = getattr(provisioner, "pid", None)
            if pid:
                try:
                    os.kill(pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    pass
        self._pool.shutdown(wait=True, cancel_futures=True)


class ExecutedFolder(Mapping):
    """The runs of the notebooks of one folder: ``name -> executed notebook`` (waits for it).

    Parameters
    ----------
    runs : NotebookRuns
        The session's runs.
    paths : list of pathlib.Path
        The notebooks (queued already).
    """

    def __init__(self, runs: NotebookRuns, paths: list[Path]) -> None:
        self._runs = runs
        self._paths = {path.name: path for path in paths}

    def __getitem__(self, name: str) -> nbformat.NotebookNode:
        return self._runs.result(self._paths[name])

    def __iter__(self) -> Iterator[str]:
        return iter(self._paths)

    def __len__(self) -> int:
        return len(self._paths)

    def folder(self) -> Path:
        """The folder of the executed copies, once every run is done (raises if one failed)."""
        for name in self:
            self._runs.result(self._paths[name])
        return self._runs.executed_path(next(iter(self._paths.values()))).parent


# --- nbval on the session's run --------------------------------------------------------------


class ExecutedNotebook(IPyNbFile):
    """nbval's notebook collector, reading the session's run instead of starting a kernel."""

    executed: nbformat.NotebookNode | None = None

    def collect(self):
        for item in super().collect():
            yield ExecutedCell.from_parent(
                self, name=item.name, cell_num=item.cell_num, cell=item.cell, options=item.options
            )

    def setup(self):
        self.setup_sanitize_files()
        self.executed = self.config.stash[RUNS_KEY].result(self.path)
        self.ran = [cell for cell in self.executed.cells if cell.cell_type == "code"]

    def teardown(self):
        self.executed = None


class ExecutedCell(IPyNbCell):
    """nbval's cell item: the outputs come from the session's run, the checks are nbval's."""

    def runtest(self):
        if self.options["skip"]:
            pytest.skip()
        ran = self.parent.ran[self.cell_num]
        if ran.source != self.cell.source:
            self.raise_cell_error("the executed copy does not match the notebook (changed?)")
        outs = [nbformat.from_dict(copy.deepcopy(dict(output))) for output in ran.outputs]
        self.test_outputs = outs
        errors = [output for output in outs if output.output_type == "error"]
        if errors and not self.options["check_exception"]:
            self.raise_cell_error(
                "Cell execution caused an exception", "\n" + "\n".join(errors[0].traceback)
            )
        outs[:] = coalesce_streams(outs)
        # from here on as nbval's IPyNbCell.runtest
        unrun = self.cell.execution_count is None
        if unrun and self.cell.outputs:
            self.raise_cell_error("Unrun reference cell has outputs")
        if (
            self.options["check"]
            and not unrun
            and not self.compare_outputs(outs, coalesce_streams(self.cell.outputs))
        ):
            self.raise_cell_error("Cell outputs differ", "\n".join(self.comparison_traceback))


# --- hooks -----------------------------------------------------------------------------------


def pytest_addoption(parser):
    group = parser.getgroup("notebook runs", "each notebook executed once per session")
    group.addoption(
        "--notebook-jobs",
        type=int,
        default=2,
        help="notebooks executed at the same time (default 2)",
    )
    group.addoption(
        "--notebook-cache",
        default=None,
        help="keep the executed notebooks and the student edition in this folder "
        "(default: a temporary folder, removed at the end)",
    )


def pytest_configure(config):
    folder = config.getoption("notebook_cache")
    if folder:
        cache, remove = Path(folder).resolve(), False
        if cache.exists():
            shutil.rmtree(cache)
        cache.mkdir(parents=True)
    else:
        cache, remove = Path(tempfile.mkdtemp(prefix="sph-notebook-runs-")), True
    config.stash[RUNS_KEY] = NotebookRuns(cache, max(1, config.getoption("notebook_jobs")))

    def close():
        config.stash[RUNS_KEY].close()
        if remove:
            shutil.rmtree(cache, ignore_errors=True)

    config.add_cleanup(close)


@pytest.hookimpl(wrapper=True)
def pytest_collect_file(file_path, parent):
    collected = yield
    return [
        ExecutedNotebook.from_parent(parent, path=file_path) if type(node) is IPyNbFile else node
        for node in collected
    ]


def reads_runs(item: pytest.Item) -> bool:
    """Whether a test item reads a notebook run."""
    return isinstance(item, ExecutedCell) or any(
        name in getattr(item, "fixturenames", ()) for name in RUN_FIXTURES
    )


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Mark the items that read runs ``notebook`` (before ``-m`` selects), and run them last.

    A whole test file moves, so that its module fixtures are set up once.
    """
    files = set()
    for item in items:
        if reads_runs(item):
            item.add_marker(pytest.mark.notebook)
            files.add(item.path)
    items[:] = sorted(items, key=lambda item: item.path in files)  # stable: order kept


@pytest.hookimpl(tryfirst=True)
def pytest_runtestloop(session):
    """Queue, before the first test, every run the selected tests read."""
    if session.config.option.collectonly:
        return
    runs = session.config.stash[RUNS_KEY]
    fixtures = {name for item in session.items for name in getattr(item, "fixturenames", ())}
    if "executed_student_edition" in fixtures:  # first: one job, the longest
        _, result = runs.student_edition()
        if result.returncode == 0:
            runs.submit_together(sorted((runs.cache / "student-exercises").glob(NOTEBOOK_GLOB)))
    if "executed_lessons" in fixtures:
        runs.submit(lessons())
    runs.submit(item.parent.path for item in session.items if isinstance(item, ExecutedCell))


def pytest_terminal_summary(terminalreporter, config):
    runs = config.stash[RUNS_KEY]
    if runs.seconds:
        total = sum(runs.seconds.values())
        slowest = max(runs.seconds, key=runs.seconds.get)
        terminalreporter.write_line(
            f"notebook runs: {runs.notebooks} notebook(s) in {runs.executions} kernel(s), "
            f"{total:.0f} s in all (slowest {slowest.name}, "
            f"{runs.seconds[slowest]:.0f} s), {config.getoption('notebook_jobs')} at a time"
        )


# --- fixtures --------------------------------------------------------------------------------


@pytest.fixture(scope="session")
def notebook_runs(request) -> NotebookRuns:
    """The session's runs: ``notebook_runs.result(path)`` is a notebook executed once."""
    return request.config.stash[RUNS_KEY]


@pytest.fixture(scope="session")
def executed_lessons(notebook_runs) -> ExecutedFolder:
    """Every lesson's run, by file name; ``.folder()``: the executed copies' folder."""
    paths = lessons()
    notebook_runs.submit(paths)
    return ExecutedFolder(notebook_runs, paths)


@pytest.fixture(scope="session")
def student_edition(request) -> tuple[Path, subprocess.CompletedProcess]:
    """The student edition of the lessons (folder, and the editions command's result)."""
    return request.config.stash[RUNS_KEY].student_edition()  # writing it executes nothing


@pytest.fixture(scope="session")
def executed_student_edition(notebook_runs, student_edition) -> ExecutedFolder:
    """Every student notebook's exercises run, by file name: all in one ``python3`` kernel,
    one after another, the namespace reset between them (:meth:`NotebookRuns.submit_together`).

    The cells of :func:`exercise_slice`, in order: the answer cells as students get them, the
    checks, the cells that use the answers, and what those read. The rest of each lesson is
    the instructor's code, which the lesson's own run executes; running it twice would double
    the suite's time.
    """
    _, result = student_edition
    assert result.returncode == 0, result.stderr
    paths = sorted((notebook_runs.cache / "student-exercises").glob(NOTEBOOK_GLOB))
    notebook_runs.submit_together(paths)
    return ExecutedFolder(notebook_runs, paths)
