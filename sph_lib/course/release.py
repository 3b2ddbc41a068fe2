"""The student release: a git repository of what students get, and nothing more (``make release``).

``python -m sph_lib.course.release [NOTEBOOKS_DIR] [--out DIR]`` (defaults ``notebooks`` and
``release``) writes, into the release repository:

* the student edition of every lesson ``NN_name.ipynb`` (:func:`.editions.student_notebook`,
  the one edition code, the same notebooks as ``make student`` and an nbgrader release), at the
  top of the release, so that a kernel started beside them imports the library next to them;
* the library ``sph_lib/``, less the instructor's tools (:data:`INSTRUCTOR_ONLY`: the edition
  and release code, which hold the solution markers);
* ``environment.txt`` and ``pyproject.toml`` (``environment.txt`` installs the library with
  ``-e .``), a student ``README.md`` (its lesson list made from the lessons' titles and
  summaries), a student ``Makefile`` (``lab``, ``update``, ``handin``) and a ``.gitignore``,
  from ``release_template/``.

The release is a git repository with a history of its own, one commit per release, so that a
JupyterHub hands it out with nbgitpuller and a student's later pull merges the new release
into the student's changed notebooks. Releasing again never rewrites that history: it updates
the working tree, stages exactly the release's files, and commits only when something changed,
with a message that names the lessons added, changed and removed. Files that are not part of
the release (an instructor's stray file) are neither committed nor deleted.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from ..io import atomic_write
from .editions import stamp_folder, student_notebook
from .reports import notebook_title_and_summary

__all__ = [
    "INSTRUCTOR_ONLY",
    "ReleaseError",
    "ReleaseResult",
    "build_release",
    "main",
    "release_files",
]

PACKAGE = Path(__file__).resolve().parents[1]
"""The library's folder, ``sph_lib/``."""
ROOT = PACKAGE.parent
"""The project's folder: ``environment.txt`` and ``pyproject.toml`` come from here."""
TEMPLATE = Path(__file__).resolve().parent / "release_template"
INSTRUCTOR_ONLY = (
    "course/editions.py",
    "course/release.py",
    "course/release_template",
    "course/plan.py",
)
"""Paths under ``sph_lib/`` that stay out of the release: the instructor's tools (the edition
and the release, which hold the solution markers, and the course plan, which reads them)."""
BRANCH = "main"
SUBJECT = "Release"
"""Every release commit's subject starts with this word (how a release repository is known)."""
LESSON_GLOB = "[0-9][0-9]_*.ipynb"
# who commits when git has no identity configured (a fresh machine, CI)
FALLBACK_IDENTITY = ("-c", "user.name=SPH course release", "-c", "user.email=release@localhost")


class ReleaseError(RuntimeError):
    """The release could not be made; the message names the argument or the folder and why."""


@dataclass
class ReleaseResult:
    """What :func:`build_release` did.

    Parameters
    ----------
    commit : str or None
        The new commit's id, or None when nothing changed.
    added, changed, removed : list of str
        Paths (relative to the release) added, changed and removed by this release.
    message : str
        The commit message (empty when nothing changed).
    """

    commit: str | None = None
    added: list[str] = field(default_factory=list)
    changed: list[str] = field(default_factory=list)
    removed: list[str] = field(default_factory=list)
    message: str = ""


def _lessons(source: Path) -> list[Path]:
    return sorted(source.glob(LESSON_GLOB))


def _library_files() -> dict[str, bytes]:
    files = {}
    for path in sorted(PACKAGE.rglob("*")):
        relative = path.relative_to(PACKAGE).as_posix()
        if (
            not path.is_file()
            or "__pycache__" in path.parts
            or path.suffix in (".pyc", ".pyo")
            or any(relative == p or relative.startswith(p + "/") for p in INSTRUCTOR_ONLY)
        ):
            continue
        files[f"sph_lib/{relative}"] = path.read_bytes()
    return files


def _lesson_table(lessons: Sequence[Path]) -> str:
    rows = ["| # | lesson | what you learn |", "|---|---|---|"]
    for path in lessons:
        title, summary = notebook_title_and_summary(nbformat.read(path, as_version=4))
        title = title.split("·", 1)[-1].strip() or path.stem
        rows.append(f"| {path.name[:2]} | [{title}]({path.name}) | {summary} |")
    return "\n".join(rows)


def release_files(source: Path) -> dict[str, bytes]:
    """Every file of the release and its content, by path relative to the release.

    Parameters
    ----------
    source : pathlib.Path
        The instructor notebooks' folder (stamped: see :func:`.editions.stamp_notebook`).

    Returns
    -------
    dict
        Relative path (``"01_name.ipynb"``, ``"sph_lib/density.py"``, ``"README.md"`` ...) to
        the file's bytes.

    Raises
    ------
    ReleaseError
        If ``source`` holds no lessons, or a lesson needs stamping.
    """
    lessons = _lessons(source)
    if not lessons:
        raise ReleaseError(f"NOTEBOOKS_DIR holds no lessons ({LESSON_GLOB}), got {str(source)!r}")
    unstamped = stamp_folder(source, check=True)
    if unstamped:
        names = ", ".join(p.name for p in unstamped)
        raise ReleaseError(f"lessons need stamping first (make stamp): {names}")
    files = {path.name: student_notebook(path).encode("utf-8") for path in lessons}
    files.update(_library_files())
    for name in ("environment.txt", "pyproject.toml"):
        files[name] = (ROOT / name).read_bytes()
    readme = (TEMPLATE / "README.md").read_text(encoding="utf-8")
    files["README.md"] = readme.replace("{lessons}", _lesson_table(lessons)).encode("utf-8")
    files["Makefile"] = (TEMPLATE / "Makefile").read_bytes()
    files[".gitignore"] = (TEMPLATE / "gitignore").read_bytes()
    return files


def _git(repo: Path, *args: str) -> str:
    command = ["git", *args]
    env = {**os.environ, "LANG": "C"}
    result = subprocess.run(command, cwd=repo, capture_output=True, text=True, env=env)
    if result.returncode != 0:
        raise ReleaseError(f"git {' '.join(args)} failed in {repo}: {result.stderr.strip()}")
    return result.stdout


def _has_identity(repo: Path) -> bool:
    found = subprocess.run(
        ["git", "config", "user.email"], cwd=repo, capture_output=True, text=True
    )
    return found.returncode == 0 and bool(found.stdout.strip())


def _inspect_repository(target: Path) -> bool:
    """Whether ``target`` holds a release already (True) or may become one (False); else raise.

    Read-only: a new or empty folder, or a git repository that was initialised but never
    committed to (a first release that was interrupted), may become a release.
    """
    if not (target / ".git").exists():
        if target.exists() and (not target.is_dir() or any(target.iterdir())):
            raise ReleaseError(
                f"--out must be a release repository, a new folder or an empty one, "
                f"got {str(target)!r}, which is not empty and not a git repository"
            )
        return False
    head = subprocess.run(
        ["git", "rev-parse", "--verify", "-q", "HEAD"], cwd=target, capture_output=True
    )
    if head.returncode != 0:
        return False
    roots = _git(target, "rev-list", "--max-parents=0", "--format=%s", "HEAD").splitlines()
    subjects = [line for line in roots if not line.startswith("commit ")]
    if not subjects or not all(s.startswith(SUBJECT) for s in subjects):
        raise ReleaseError(
            f"--out must be a release repository, got {str(target)!r}, a git repository whose "
            f"first commit is not a release ({subjects[0] if subjects else 'none'!r})"
        )
    return True


def _describe(kind: str, lessons: list[str]) -> str:
    stems = ", ".join(Path(name).stem for name in lessons)
    return f"{len(lessons)} lesson{'s' if len(lessons) != 1 else ''} {kind} ({stems})"


def _message(result: ReleaseResult, first: bool) -> str:
    def lessons(paths: list[str]) -> list[str]:
        return [p for p in paths if "/" not in p and p.endswith(".ipynb")]

    parts = []
    if first:
        parts.append(_describe("released", lessons(result.added)))
    else:
        for kind, paths in (
            ("added", result.added),
            ("changed", result.changed),
            ("removed", result.removed),
        ):
            if lessons(paths):
                parts.append(_describe(kind, lessons(paths)))
        everything = result.added + result.changed + result.removed
        other = [p for p in everything if p not in lessons(everything)]
        if other:
            library = any(p.startswith("sph_lib/") for p in other)
            rest = sorted({p for p in other if not p.startswith("sph_lib/")})
            parts.append(", ".join((["the library"] if library else []) + rest) + " changed")
    body = [
        f"{kind}: {path}"
        for kind, paths in (
            ("added", result.added),
            ("changed", result.changed),
            ("removed", result.removed),
        )
        for path in paths
    ]
    source = _source_commit()
    if source:
        body.append(f"\nfrom the course repository at {source}")
    return f"{SUBJECT}: " + "; ".join(parts) + "\n\n" + "\n".join(body) + "\n"


def _source_commit() -> str:
    """The project's commit the release is made from (``+ changes`` if its tree is dirty)."""
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
        )
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
    except OSError:
        return ""
    if commit.returncode != 0:
        return ""
    return commit.stdout.strip() + (" + uncommitted changes" if dirty.stdout.strip() else "")


def _check_target(source: Path, target: Path) -> None:
    where, project = target.resolve(), ROOT.resolve()
    if where == project or where in project.parents:
        raise ReleaseError(f"--out must not be the project folder or above it, got {str(target)!r}")
    for folder in (source.resolve(), PACKAGE.resolve()):
        if folder == where or folder in where.parents:
            raise ReleaseError(f"--out must not be inside {folder.name}/, got {str(target)!r}")


def build_release(source: Path, target: Path) -> ReleaseResult:
    """Write the release into the git repository ``target`` and commit it if it changed.

    Parameters
    ----------
    source : pathlib.Path
        The instructor notebooks' folder.
    target : pathlib.Path
        The release repository: created (``git init``, branch ``main``) if it does not exist.

    Returns
    -------
    ReleaseResult
        The commit made (None if nothing changed) and the paths added, changed and removed.

    Raises
    ------
    ReleaseError
        If ``source`` holds no lessons or one needs stamping, if ``target`` is the project
        folder, inside the notebooks or the library, or an existing folder that is not a
        release repository, or if git fails.
    """
    _check_target(source, target)
    committed = _inspect_repository(target)
    files = release_files(source)
    if not (target / ".git").exists():
        target.mkdir(parents=True, exist_ok=True)
        _git(target, "init", "-q", "-b", BRANCH)
    tracked = set(_git(target, "ls-files", "-z").split("\0")) - {""}
    old = {}
    if committed:
        listing = _git(target, "ls-tree", "-r", "-z", "--name-only", "HEAD").split("\0")
        old = dict.fromkeys(p for p in listing if p)
    result = ReleaseResult()
    for relative, content in files.items():
        path = target / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        if not path.is_file() or path.read_bytes() != content:
            with atomic_write(path, "wb") as handle:
                handle.write(content)
    gone = sorted(p for p in tracked | set(old) if p not in files)
    for relative in gone:
        (target / relative).unlink(missing_ok=True)
    if gone:
        _git(target, "rm", "-q", "--cached", "--ignore-unmatch", "--", *gone)
    _git(target, "add", "-f", "--", *sorted(files))
    status = _git(target, "diff", "--cached", "--name-status", "--no-renames", "-z")
    fields = [f for f in status.split("\0") if f]
    for kind, path in zip(fields[::2], fields[1::2], strict=True):
        {"A": result.added, "M": result.changed, "D": result.removed}.get(kind[0], []).append(path)
    if not (result.added or result.changed or result.removed):
        return result
    result.message = _message(result, first=not committed)
    _commit(target, result.message)
    result.commit = _git(target, "rev-parse", "--short", "HEAD").strip()
    return result


def _commit(target: Path, message: str) -> None:
    identity = () if _has_identity(target) else FALLBACK_IDENTITY
    command = ["git", *identity, "commit", "-q", "-F", "-"]
    done = subprocess.run(command, cwd=target, input=message, capture_output=True, text=True)
    if done.returncode != 0:
        raise ReleaseError(f"git commit failed in {target}: {done.stderr.strip()}")


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``python -m sph_lib.course.release [NOTEBOOKS_DIR] [--out DIR]``.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments; ``sys.argv[1:]`` when omitted.

    Returns
    -------
    int
        0 on success (whether or not anything changed), 2 on bad arguments or a failed release.
    """
    parser = argparse.ArgumentParser(
        prog="python -m sph_lib.course.release",
        description="Write the student release into a git repository and commit what changed.",
    )
    parser.add_argument(
        "notebooks", nargs="?", type=Path, default=Path("notebooks"), help="instructor lessons"
    )
    parser.add_argument(
        "--out", type=Path, default=Path("release"), help="the release repository (created)"
    )
    args = parser.parse_args(argv)
    if not args.notebooks.is_dir():
        shown = str(args.notebooks)
        print(f"release: error: NOTEBOOKS_DIR must be a folder, got {shown!r}", file=sys.stderr)
        return 2
    try:
        result = build_release(args.notebooks, args.out)
    except (ReleaseError, OSError, ValueError) as error:
        print(f"release: error: {error}", file=sys.stderr)
        return 2
    if result.commit is None:
        print(f"release: nothing changed in {args.out}/ since the last release; no commit")
    else:
        subject = result.message.splitlines()[0]
        print(f"release: committed {result.commit} in {args.out}/: {subject}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
