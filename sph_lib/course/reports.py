"""HTML reports of the notebooks that work offline (``make report``).

Command line: ``python -m sph_lib.course.reports``.

Each notebook is executed top to bottom in a fresh ``python3`` kernel (widget state saved,
:func:`execute_notebook`) and exported with nbconvert's HTML exporter through the template in
``report_template/``; notebooks executed that way before (the test suite's single run of each
lesson) are exported as they are with ``--executed``, without a kernel. That
template inlines the three scripts a report needs, so that a report is one file with no
reference to any remote URL:

* require.js 2.3.8 (npm ``requirejs``), which the widget renderer needs;
* the widget renderer, npm ``@jupyter-widgets/html-manager`` 1.0.15 (``dist/embed-amd.js``),
  which draws the widgets in their saved state;
* MathJax 3.2.2 (npm ``mathjax``, ``es5/tex-svg-full.js``: every TeX extension and the fonts in
  one file), which typesets the equations.

They are fetched once with ``npm pack`` (checked against the sha512 integrities below) and
cached outside the repository, in ``$SPH_ASSET_CACHE`` or ``~/.cache/sph-course/assets``.
Nothing third-party is committed. Links between notebooks are rewritten to the reports.
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import html
import os
import re
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError
from nbconvert import HTMLExporter

from ..io import atomic_write

__all__ = [
    "ASSETS",
    "AUDIT_ASSETS",
    "CDN",
    "Asset",
    "asset_cache",
    "build_reports",
    "execute_notebook",
    "failing_exercises",
    "fetch_assets",
    "main",
    "prepare_for_report",
    "report_client",
]

TEMPLATE_DIR = Path(__file__).resolve().parent / "report_template"


@dataclass(frozen=True)
class Asset:
    """One third-party script of the reports, taken from an npm package.

    Parameters
    ----------
    package : str
        The npm package's name.
    version : str
        Exact version.
    member : str
        Path of the script inside the package tarball.
    integrity : str
        The tarball's npm ``sha512-...`` integrity, checked after download.
    """

    package: str
    version: str
    member: str
    integrity: str

    @property
    def filename(self) -> str:
        """Name of the cached file."""
        safe = self.package.replace("@", "").replace("/", "-")
        return f"{safe}-{self.version}-{Path(self.member).name}"


ASSETS = {
    "require": Asset(
        "requirejs",
        "2.3.8",
        "package/require.js",
        "sha512-7/cTSLOdYkNBNJcDMWf+luFvMriVm7eYxp4BcFCsAX0wF421Vyce5SXP17c+Jd5otXKGNehIonFlyQXSowL6Mw==",
    ),
    "widgets": Asset(
        "@jupyter-widgets/html-manager",
        "1.0.15",
        "package/dist/embed-amd.js",
        "sha512-5thBIV6ymNgmPVOHvzx+gGy8ZSKmSazhtGw4/c4xJDVzRhG9PTeQsRjF3FUTopvFi//SABeNz1yp47bCrJ3CQA==",
    ),
    "mathjax": Asset(
        "mathjax",
        "3.2.2",
        "package/es5/tex-svg-full.js",
        "sha512-Bt+SSVU8eBG27zChVewOicYs7Xsdt40qm4+UpHyX7k0/O9NliPc+x77k1/FEsPsjKPZGJvtRZM1vO+geW0OhGw==",
    ),
}
"""The scripts every report inlines, pinned by version and tarball integrity."""

AUDIT_ASSETS = {
    "axe": Asset(
        "axe-core",
        "4.14.1",
        "package/axe.min.js",
        "sha512-FHfa+lmNjQZfJz1q8wKqIDwC6DExcHt/pkjNQb09a3NPjCKg2rhu5qb2S4r76ASyFNNtuFooJpZe37OgudVGtQ==",
    ),
}
"""The accessibility audit of the browser tests (never put into a report), pinned the same way."""


class ReportError(RuntimeError):
    """A report could not be built; the message says which notebook and why."""


def asset_cache() -> Path:
    """Return the folder where the report assets are cached (outside the repository).

    Returns
    -------
    pathlib.Path
        ``$SPH_ASSET_CACHE`` if set, else ``$XDG_CACHE_HOME/sph-course/assets`` (default
        ``~/.cache/sph-course/assets``).
    """
    if os.environ.get("SPH_ASSET_CACHE"):
        return Path(os.environ["SPH_ASSET_CACHE"])
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return base / "sph-course" / "assets"


def _integrity(path: Path) -> str:
    digest = hashlib.sha512(path.read_bytes()).digest()
    return "sha512-" + base64.b64encode(digest).decode()


def fetch_assets(
    cache: Path | None = None, assets: dict[str, Asset] | None = None
) -> dict[str, Path]:
    """Make sure every asset is in the cache, fetching it with ``npm pack`` the first time.

    Parameters
    ----------
    cache : pathlib.Path, optional
        Cache folder; :func:`asset_cache` by default.
    assets : dict, optional
        The assets to fetch; :data:`ASSETS` (the reports' scripts) by default.

    Returns
    -------
    dict
        Asset name to the path of its cached file.

    Raises
    ------
    ReportError
        If npm is missing, the download fails, or a tarball's integrity does not match.
    """
    cache = asset_cache() if cache is None else cache
    cache.mkdir(parents=True, exist_ok=True)
    paths = {}
    for name, asset in (ASSETS if assets is None else assets).items():
        target = cache / asset.filename
        if not target.is_file():
            print(f"fetching {asset.package}@{asset.version} (once, into {cache})", flush=True)
            with tempfile.TemporaryDirectory() as scratch:
                try:
                    result = subprocess.run(
                        [
                            "npm",
                            "pack",
                            f"{asset.package}@{asset.version}",
                            "--silent",
                            "--pack-destination",
                            scratch,
                        ],
                        capture_output=True,
                        text=True,
                        timeout=300,
                    )
                except FileNotFoundError:
                    raise ReportError(
                        "npm is needed once to fetch the report assets (apt-get install npm)"
                    ) from None
                if result.returncode != 0:
                    raise ReportError(
                        f"npm pack {asset.package}@{asset.version} failed: {result.stderr.strip()}"
                    )
                tarball = Path(scratch) / result.stdout.strip().splitlines()[-1]
                if _integrity(tarball) != asset.integrity:
                    raise ReportError(f"{tarball.name}: integrity does not match the pinned one")
                with tarfile.open(tarball) as archive:
                    member = archive.extractfile(asset.member)
                    if member is None:
                        raise ReportError(f"{tarball.name} has no {asset.member}")
                    with atomic_write(target, "wb") as handle:
                        handle.write(member.read())
        paths[name] = target
    return paths


CDN = re.compile(
    r"https?://(?:[a-z0-9-]+\.)*(?:jsdelivr\.net|unpkg\.com|cdnjs\.cloudflare\.com"
    r"|googleapis\.com|gstatic\.com|cdn\.[a-z0-9.-]+)/?",
    re.IGNORECASE,
)
"""A CDN address: the inlined scripts keep none, so a report can never ask one for anything."""


def _inline_script(path: Path) -> str:
    """A script's text, safe to put between <script> tags, with no CDN address left in it.

    The widget renderer's default CDN (for widget modules it does not bundle) and MathJax's
    speech-rule-engine, mathmaps and XPath URLs become empty prefixes, that is addresses
    relative to the report's own folder: the page cannot reach a CDN even on a path that
    the course never takes.
    """
    text = path.read_text(encoding="utf-8").replace("</script", "<\\/script")
    return CDN.sub("", text)


def notebook_title_and_summary(notebook: nbformat.NotebookNode) -> tuple[str, str]:
    """The first heading of a notebook and its one-line summary (``metadata.summary``).

    Parameters
    ----------
    notebook : nbformat.NotebookNode
        The notebook.

    Returns
    -------
    tuple of str
        Title and summary (empty if the notebook has none).
    """
    title = ""
    for cell in notebook.cells:
        if cell.cell_type == "markdown":
            match = re.search(r"^#\s+(.+)$", cell.source, flags=re.MULTILINE)
            if match:
                title = match.group(1).strip()
                break
    return title, str(notebook.metadata.get("summary", ""))


ALT_TEXT_STARTUP = "import sph_lib.course.alt_text as _alt; _alt.install(); del _alt"
"""Run in each report kernel at start: every figure's PNG carries a description as alt text."""


def prepare_for_report(notebook: nbformat.NotebookNode) -> None:
    """Get an executed notebook ready for export, in place.

    The cells tagged ``report-only`` (the players, collapsed in JupyterLab) are expanded, and
    a cell's ``metadata.caption``, where a lesson gives one, becomes the alt text of its
    figures in place of the one made from the figure itself.

    Parameters
    ----------
    notebook : nbformat.NotebookNode
        The executed notebook.
    """
    for cell in notebook.cells:
        if "report-only" in cell.metadata.get("tags", []):
            jupyter = cell.metadata.get("jupyter", {})
            jupyter.pop("source_hidden", None)
            jupyter.pop("outputs_hidden", None)
        caption = cell.metadata.get("caption")
        if not caption or cell.cell_type != "code":
            continue
        images = [o for o in cell.outputs if "image/png" in o.get("data", {})]
        for k, output in enumerate(images, start=1):
            text = caption if len(images) == 1 else f"{caption} (figure {k} of {len(images)})"
            output.setdefault("metadata", {}).setdefault("image/png", {})["alt"] = text


def failing_exercises(notebook: nbformat.NotebookNode) -> list[tuple[str, str]]:
    """Every place an executed notebook failed, by the title of the exercise it belongs to.

    Parameters
    ----------
    notebook : nbformat.NotebookNode
        A notebook executed with errors allowed.

    Returns
    -------
    list of (str, str)
        For each exercise (or section) with an error: the last heading above the failing
        cell (``"Exercise 1: equation (1)"``) and its first error (``"NotImplementedError:
        ..."``), in notebook order, each title once.
    """
    heading, found = "", {}
    for cell in notebook.cells:
        if cell.cell_type == "markdown":
            titles = re.findall(r"^#{1,6}\s+(.+?)\s*$", cell.source, flags=re.MULTILINE)
            heading = titles[-1] if titles else heading
            continue
        for output in cell.get("outputs", []):
            if output.output_type == "error" and heading not in found:
                found[heading] = f"{output.ename}: {output.evalue}"
    return [(title or "(before the first heading)", error) for title, error in found.items()]


def _failed_cell(notebook: nbformat.NotebookNode) -> tuple[int, str, str]:
    """Index, first source line and error of the first code cell with an error output."""
    code_index = 0
    for cell in notebook.cells:
        if cell.cell_type != "code":
            continue
        code_index += 1
        for output in cell.get("outputs", []):
            if output.output_type == "error":
                first = cell.source.strip().splitlines()[0] if cell.source.strip() else ""
                return code_index, first, f"{output.ename}: {output.evalue}"
    return 0, "", ""


def report_client(
    notebook: nbformat.NotebookNode, folder: Path, *, allow_errors: bool = False
) -> NotebookClient:
    """The client that executes a notebook for a report, not started yet.

    A fresh ``python3`` kernel started in ``folder``, with :data:`ALT_TEXT_STARTUP` run first
    (every figure describes itself), widget state saved, 300 s per cell.

    Parameters
    ----------
    notebook : nbformat.NotebookNode
        The notebook, executed in place by ``client.execute()``.
    folder : pathlib.Path
        The kernel's working directory (the notebook's own folder).
    allow_errors : bool, default False
        Keep going past cells that raise, the errors kept in their outputs.

    Returns
    -------
    nbclient.NotebookClient
        The client; its ``km`` is the kernel's manager once started.
    """
    return NotebookClient(
        notebook,
        timeout=300,
        kernel_name="python3",
        allow_errors=allow_errors,
        resources={"metadata": {"path": str(folder)}},
        extra_arguments=[f"--IPKernelApp.exec_lines={ALT_TEXT_STARTUP}"],
    )


def execute_notebook(path: Path, *, allow_errors: bool = False) -> nbformat.NotebookNode:
    """Execute a notebook top to bottom for a report (see :func:`report_client`).

    Parameters
    ----------
    path : pathlib.Path
        The notebook; its kernel runs in the notebook's folder. The file is not changed.
    allow_errors : bool, default False
        Keep going past cells that raise, the errors kept in their outputs.

    Returns
    -------
    nbformat.NotebookNode
        The executed notebook.

    Raises
    ------
    ReportError
        If a cell raises (without ``allow_errors``): names the notebook, the code cell and the
        error.
    """
    notebook = nbformat.read(path, as_version=4)
    try:
        # the kernel's own stderr (a start-up warning about TCP) would break a progress line
        report_client(notebook, path.parent, allow_errors=allow_errors).execute(
            stderr=subprocess.DEVNULL
        )
    except CellExecutionError as error:
        message = _stopped(path, notebook) or f"report stopped: {path.name}: {error}"
        raise ReportError(message) from None
    return notebook


def _stopped(path: Path, notebook: nbformat.NotebookNode) -> str:
    """The one-line reason a report stops at an executed notebook's first error, or ''."""
    index, first, message = _failed_cell(notebook)
    if not index:
        return ""
    return (
        f"report stopped: {path.name} failed in code cell {index} ({first!r}): "
        f"{message.splitlines()[0]}"
    )


def _read_executed(path: Path, *, allow_errors: bool) -> nbformat.NotebookNode:
    """A notebook executed before, checked to be executed (and, unless allowed, without errors)."""
    notebook = nbformat.read(path, as_version=4)
    code = [c for c in notebook.cells if c.cell_type == "code" and c.source.strip()]
    unrun = next((k for k, c in enumerate(code, start=1) if c.execution_count is None), None)
    if unrun is not None:
        raise ReportError(
            f"report stopped: {path.name} is not executed (code cell {unrun} has no execution "
            "count): execute it first, or leave out --executed"
        )
    if not allow_errors and _stopped(path, notebook):
        raise ReportError(_stopped(path, notebook))
    return notebook


def build_reports(
    notebooks: Sequence[Path], out: Path, *, allow_errors: bool = False, executed: bool = False
) -> list[Path]:
    """Execute each notebook and write ``out/NN_name.html`` and ``out/index.html``.

    Parameters
    ----------
    notebooks : sequence of pathlib.Path
        The notebooks, in order.
    out : pathlib.Path
        Folder for the reports (created).
    allow_errors : bool, default False
        Keep going past cells that raise (for a student's unfinished edition); the errors are
        shown in the report and listed at the end.
    executed : bool, default False
        The notebooks were executed before by :func:`execute_notebook` (the figures' alt text
        comes from its kernel): export them as they are, without a kernel.

    Returns
    -------
    list of pathlib.Path
        The reports written, index last.

    Raises
    ------
    ReportError
        If a notebook fails (without ``allow_errors``), or with ``executed`` is not executed
        or holds an error: names the notebook and the cell. Reports written before it stay.
    """
    assets = fetch_assets()
    scripts = {name: _inline_script(path) for name, path in assets.items()}
    out.mkdir(parents=True, exist_ok=True)
    exporter = HTMLExporter(template_name="sph_report", extra_template_basedirs=[str(TEMPLATE_DIR)])
    written: list[Path] = []
    entries = []
    names = {path.name for path in notebooks}
    start_all = time.perf_counter()
    for number, path in enumerate(notebooks, start=1):
        prefix = f"[{number}/{len(notebooks)}] {path.name}"
        verb = "exporting (executed before)" if executed else "executing"
        print(f"{prefix}: {verb} ...", end=" ", flush=True)
        start = time.perf_counter()
        try:
            if executed:
                notebook = _read_executed(path, allow_errors=allow_errors)
            else:
                notebook = execute_notebook(path, allow_errors=allow_errors)
        except ReportError:
            print("failed")
            raise
        seconds = time.perf_counter() - start  # the execution
        prepare_for_report(notebook)
        body, _ = exporter.from_notebook_node(
            notebook, resources={"sph_scripts": scripts, "metadata": {"name": path.stem}}
        )
        for other in names:  # links between lessons go to the reports
            body = body.replace(f'href="{other}', f'href="{Path(other).stem}.html')
        target = out / f"{path.stem}.html"
        with atomic_write(target) as handle:
            handle.write(body)
        written.append(target)
        title, summary = notebook_title_and_summary(notebook)
        failures = failing_exercises(notebook)
        entries.append((target.name, title or path.stem, summary, failures))
        size = target.stat().st_size / 2**20
        note = (
            f", errors kept in {len(failures)} place(s): {failures[0][1].splitlines()[0]}"
            if failures
            else ""
        )
        if executed:  # nothing ran: the export's time
            seconds = time.perf_counter() - start
        print(f"done in {seconds:.1f} s; {target} ({size:.1f} MB){note}", flush=True)
    index = _write_index(out, entries)
    written.append(index)
    total = sum(p.stat().st_size for p in written) / 2**20
    print(
        f"reports written to {out}/: {index.name} and {len(entries)} report(s), "
        f"{total:.1f} MB, in {time.perf_counter() - start_all:.1f} s",
        flush=True,
    )
    return written


def _failures_html(failures: list[tuple[str, str]]) -> str:
    if not failures:
        return ""
    items = "".join(
        f"<li><strong>{html.escape(title)}</strong>: {html.escape(error.splitlines()[0])}</li>"
        for title, error in failures
    )
    return f'<p class="error">Ran with errors in {len(failures)} place(s):</p><ul>{items}</ul>'


def _write_index(out: Path, entries: list[tuple[str, str, str, list[tuple[str, str]]]]) -> Path:
    items = "\n".join(
        f'<li><a href="{html.escape(name)}">{html.escape(title)}</a>'
        f"<p>{html.escape(summary)}</p>{_failures_html(failures)}</li>"
        for name, title, summary, failures in entries
    )
    page = f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1.0">
<title>SPH density estimation in 1D: reports</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 46rem; margin: 2rem auto; padding: 0 1rem;
       color: #1a1a1a; background: #ffffff; line-height: 1.5; }}
h1 {{ font-size: 1.6rem; }}
ol {{ padding-left: 1.4rem; }}
li {{ margin-bottom: 1rem; }}
li a {{ font-size: 1.15rem; font-weight: 600; color: #005a8c; text-decoration: underline; }}
li p {{ margin: 0.2rem 0 0; }}
.error {{ color: #a33b00; }}
</style>
</head>
<body>
<header>
<h1>SPH density estimation in 1D</h1>
</header>
<main>
<p>Reports of the course notebooks, executed and exported for reading without Python. Each
report is one self-contained file: equations, figures and widgets work offline. Sliders show
their saved state; the precomputed sweeps below them play without Python.</p>
<nav aria-label="Lessons">
<ol>
{items}
</ol>
</nav>
</main>
</body>
</html>
"""
    target = out / "index.html"
    with atomic_write(target) as handle:
        handle.write(page)
    return target


def _collect(arguments: Sequence[str]) -> list[Path]:
    paths: list[Path] = []
    for argument in arguments:
        path = Path(argument)
        if path.is_dir():
            paths.extend(sorted(path.glob("[0-9][0-9]_*.ipynb")))
        elif path.suffix == ".ipynb" and path.is_file():
            paths.append(path)
        else:
            raise ReportError(f"not a notebook or a folder of notebooks: {argument!r}")
    if not paths:
        raise ReportError(f"no notebooks (NN_name.ipynb) found in {' '.join(arguments)}")
    return paths


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``python -m sph_lib.course.reports [NOTEBOOK_OR_DIR ...] --out DIR``.

    ``--allow-errors`` keeps cells that raise; ``--executed`` exports notebooks executed before
    by :func:`execute_notebook` without running them again.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments; ``sys.argv[1:]`` when omitted.

    Returns
    -------
    int
        0 on success, 1 when a notebook fails, 2 on bad arguments.
    """
    parser = argparse.ArgumentParser(
        prog="python -m sph_lib.course.reports",
        description="Execute notebooks and export offline HTML reports plus an index.",
    )
    parser.add_argument(
        "notebooks",
        nargs="*",
        default=["notebooks"],
        help="notebooks or folders of NN_name.ipynb (default: notebooks)",
    )
    parser.add_argument("--out", type=Path, default=Path("reports"), help="output folder")
    parser.add_argument(
        "--allow-errors",
        action="store_true",
        help="keep cells that raise (a student's unfinished work) in the report",
    )
    parser.add_argument(
        "--executed",
        action="store_true",
        help="the notebooks were executed for a report before (the test suite's copies): "
        "export them as they are, no kernel",
    )
    args = parser.parse_args(argv)
    try:
        notebooks = _collect(args.notebooks)
    except ReportError as error:
        print(f"report: error: {error}", file=sys.stderr)
        return 2
    try:
        build_reports(notebooks, args.out, allow_errors=args.allow_errors, executed=args.executed)
    except ReportError as error:
        print(f"\n{error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
