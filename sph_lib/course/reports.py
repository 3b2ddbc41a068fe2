"""HTML reports of the notebooks that work offline (``make report``).

Command line: ``python -m sph_lib.course.reports``.

Each notebook is executed top to bottom in a fresh ``python3`` kernel (widget state saved) and
exported with nbconvert's HTML exporter through the template in ``report_template/``. That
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

__all__ = ["ASSETS", "Asset", "asset_cache", "build_reports", "fetch_assets", "main"]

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


def fetch_assets(cache: Path | None = None) -> dict[str, Path]:
    """Make sure every asset is in the cache, fetching it with ``npm pack`` the first time.

    Parameters
    ----------
    cache : pathlib.Path, optional
        Cache folder; :func:`asset_cache` by default.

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
    for name, asset in ASSETS.items():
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


def _inline_script(path: Path) -> str:
    """A script's text, safe to put between <script> tags."""
    return path.read_text(encoding="utf-8").replace("</script", "<\\/script")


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


def build_reports(
    notebooks: Sequence[Path], out: Path, *, allow_errors: bool = False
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

    Returns
    -------
    list of pathlib.Path
        The reports written, index last.

    Raises
    ------
    ReportError
        If a notebook fails (without ``allow_errors``): names the notebook and the cell.
        Reports written before it stay.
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
        print(f"{prefix}: executing ...", end=" ", flush=True)
        start = time.perf_counter()
        notebook = nbformat.read(path, as_version=4)
        client = NotebookClient(
            notebook,
            timeout=300,
            kernel_name="python3",
            allow_errors=allow_errors,
            resources={"metadata": {"path": str(path.parent)}},
        )
        try:
            # the kernel's own stderr (a start-up warning about TCP) would break the progress line
            client.execute(stderr=subprocess.DEVNULL)
        except CellExecutionError as error:
            index, first, message = _failed_cell(notebook)
            print("failed")
            raise ReportError(
                f"report stopped: {path.name} failed in code cell {index} ({first!r}): "
                f"{message.splitlines()[0] if message else error}"
            ) from None
        executed = time.perf_counter() - start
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
        error_text = _failed_cell(notebook)[2]
        entries.append((target.name, title or path.stem, summary, error_text))
        size = target.stat().st_size / 2**20
        note = f", errors kept: {error_text.splitlines()[0]}" if error_text else ""
        print(f"done in {executed:.1f} s; {target} ({size:.1f} MB){note}", flush=True)
    index = _write_index(out, entries)
    written.append(index)
    total = sum(p.stat().st_size for p in written) / 2**20
    print(
        f"reports written to {out}/: {index.name} and {len(entries)} report(s), "
        f"{total:.1f} MB, in {time.perf_counter() - start_all:.1f} s",
        flush=True,
    )
    return written


def _write_index(out: Path, entries: list[tuple[str, str, str, str]]) -> Path:
    items = "\n".join(
        f'<li><a href="{html.escape(name)}">{html.escape(title)}</a>'
        f"<p>{html.escape(summary)}</p>"
        + (f'<p class="error">Ran with errors: {html.escape(error)}</p>' if error else "")
        + "</li>"
        for name, title, summary, error in entries
    )
    page = f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1.0">
<title>SPH density estimation in 1D: reports</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 46rem; margin: 2rem auto; padding: 0 1rem;
       color: #1a1a1a; line-height: 1.5; }}
h1 {{ font-size: 1.6rem; }}
ol {{ padding-left: 1.4rem; }}
li {{ margin-bottom: 1rem; }}
li a {{ font-size: 1.15rem; font-weight: 600; color: #0072B2; }}
li p {{ margin: 0.2rem 0 0; }}
.error {{ color: #D55E00; }}
</style>
</head>
<body>
<h1>SPH density estimation in 1D</h1>
<p>Reports of the course notebooks, executed and exported for reading without Python. Each
report is one self-contained file: equations, figures and widgets work offline. Sliders show
their saved state; the precomputed sweeps below them play without Python.</p>
<ol>
{items}
</ol>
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
    args = parser.parse_args(argv)
    try:
        notebooks = _collect(args.notebooks)
    except ReportError as error:
        print(f"report: error: {error}", file=sys.stderr)
        return 2
    try:
        build_reports(notebooks, args.out, allow_errors=args.allow_errors)
    except ReportError as error:
        print(f"\n{error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
