"""Tests in a real browser: headless Chromium (Debian's) driven by Playwright.

* the HTML reports, opened from disk with the network blocked, and audited with axe-core
  (WCAG 2.1 A and AA: no critical and no serious violation);
* JupyterLab: the density notebook run, its sliders moved with the keyboard;
* the slider app (voila): the page loads without code, the sliders move the plot.

Skipped, with a one-line reason, when Chromium or Playwright is missing; ``.ci/run`` installs
Chromium so that CI always runs them.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import nbformat
import pytest

CHROMIUM = Path("/usr/bin/chromium")
if not CHROMIUM.exists():
    reason = f"no Chromium at {CHROMIUM} (apt-get install chromium)"
    if os.environ.get("SPH_REQUIRE_BROWSER"):  # set by .ci/run: CI must run these tests
        pytest.fail(reason, pytrace=False)
    pytest.skip(reason, allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api", reason="Playwright is not installed")
pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
LESSONS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
LOCAL = ("file:", "data:", "blob:", "about:")
WCAG = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa"]
PLACEHOLDER = "No description has been provided for this image"
LOADED = 120_000
"""Milliseconds a page may take to load and draw: make test's other session (a hub of nine
servers, nbgrader) runs at the same time, and a report that loads in 6 s alone took over 30."""


@pytest.fixture(scope="module")
def axe():
    """axe-core's script, fetched once with npm pack and pinned like the reports' assets."""
    from sph_lib.course.reports import AUDIT_ASSETS, fetch_assets

    return fetch_assets(assets=AUDIT_ASSETS)["axe"].read_text(encoding="utf-8")


def audit(page, axe_script: str) -> list[str]:
    """The critical and serious WCAG 2.1 A/AA violations of a page, one line each."""
    page.add_script_tag(content=axe_script)
    violations = page.evaluate(
        "async (tags) => (await axe.run(document, {runOnly: {type: 'tag', values: tags}}))"
        ".violations.map(v => ({id: v.id, impact: v.impact, nodes: v.nodes.length,"
        " first: v.nodes[0].html.slice(0, 120)}))",
        WCAG,
    )
    return [
        f"{v['id']} ({v['impact']}, {v['nodes']} nodes), e.g. {v['first']}"
        for v in violations
        if v["impact"] in ("critical", "serious")
    ]


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        yield chromium
        chromium.close()


def new_page(browser, allowed=LOCAL):
    """A page whose requests outside ``allowed`` are blocked and recorded."""
    context = browser.new_context(viewport={"width": 1400, "height": 1100})
    context.set_default_timeout(LOADED)  # a 7 MB report on a machine busy with the other session
    blocked: list[str] = []

    def route(request_route):
        url = request_route.request.url
        if url.startswith(allowed):
            request_route.continue_()
        else:
            blocked.append(url)
            request_route.abort()

    context.route("**/*", route)
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    return page, blocked, errors


# --- reports -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def reports(tmp_path_factory, executed_lessons):
    """The reports of the session's run of the lessons, by the report command (``--executed``)."""
    out = tmp_path_factory.mktemp("reports")
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "sph_lib.course.reports",
            str(executed_lessons.folder()),
            "--executed",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert f"reports written to {out}/: index.html and {len(LESSONS)} report(s)" in result.stdout
    return out


@pytest.mark.parametrize("lesson", LESSONS, ids=lambda p: p.stem)
def test_report_renders_offline(browser, reports, lesson, axe):
    from sph_lib.course.reports import CDN

    notebook = nbformat.read(lesson, as_version=4)
    report = reports / f"{lesson.stem}.html"
    assert report.stat().st_size < 10 * 2**20, "a report must stay under 10 MB"
    # not only the DOM: the file's text holds no CDN address a script could ever ask
    found = CDN.search(report.read_text(encoding="utf-8"))
    assert found is None, f"a CDN address in the report: {found}"
    page, blocked, errors = new_page(browser)
    page.goto(report.as_uri())
    page.wait_for_load_state("load")
    # a lesson that shows a widget (a kernel may hold widget state it never displayed)
    has_widgets = any(
        "application/vnd.jupyter.widget-view+json" in output.get("data", {})
        for cell in notebook.cells
        for output in cell.get("outputs", [])
    )
    if has_widgets:
        page.wait_for_selector(".widget-slider", timeout=LOADED)
    page.wait_for_function("window.MathJax && MathJax.startup && MathJax.startup.promise")
    page.evaluate("MathJax.startup.promise")
    page.wait_for_function(
        "Array.from(document.images).every(i => i.complete && i.naturalWidth > 0)", timeout=LOADED
    )

    assert blocked == [], f"requests outside the file system: {blocked[:3]}"
    assert errors == [], f"page errors: {errors[:3]}"
    # equations typeset: MathJax output present, no raw TeX left in the rendered markdown
    assert page.locator("mjx-container").count() > 10
    text = " ".join(page.locator(".jp-MarkdownOutput").all_inner_texts())
    for raw in ("$$", "\\frac", "\\eta", "\\rho", "\\sum", "\\begin"):
        assert raw not in text, f"raw TeX {raw!r} left in the markdown"
    # no element refers to anything remote
    remote = page.evaluate(
        "Array.from(document.querySelectorAll('[src],[href]')).map(e => e.src || e.href)"
        ".filter(u => /^https?:/.test(u))"
    )
    assert remote == [], f"remote references: {remote[:3]}"
    # every figure loaded
    images = page.evaluate("Array.from(document.images).map(i => i.naturalWidth)")
    assert images and min(images) > 0
    # widgets drawn in their saved state, and the precomputed sweeps play without Python
    sweeps = page.locator(".animation")
    if has_widgets:
        assert page.locator(".widget-slider").count() >= 1
        assert page.locator(".widget-image img, img.widget-image").count() >= 1
        assert sweeps.count() >= 1
    # every picture says what it shows: figures, the explorers' pictures, the players' frames
    alts = page.evaluate("Array.from(document.images).map(i => i.getAttribute('alt') || '')")
    assert all(len(alt) > 20 and alt != PLACEHOLDER for alt in alts), alts
    assert page.locator(".sph-player-caption").count() == sweeps.count()
    assert audit(page, axe) == []
    for k in range(sweeps.count()):
        player = sweeps.nth(k)
        frame = player.locator("img").first
        before = frame.get_attribute("src")
        slider = player.locator("input[type=range]").first
        slider.fill(slider.get_attribute("max"))
        slider.dispatch_event("input")
        assert frame.get_attribute("src") != before, "the sweep's frame did not change"


def test_report_index_lists_the_lessons_in_order(browser, reports, axe):
    page, blocked, _ = new_page(browser)
    page.goto((reports / "index.html").as_uri())
    assert audit(page, axe) == []
    assert page.locator("main").count() == 1 and page.locator("nav li a").count() == len(LESSONS)
    links = page.locator("li a")
    assert links.count() == len(LESSONS)
    for k, lesson in enumerate(LESSONS):
        assert links.nth(k).get_attribute("href") == f"{lesson.stem}.html"
        title = links.nth(k).inner_text()
        assert title.startswith(lesson.stem[:2] + " · ") and "$" not in title and "\\" not in title
        assert (reports / f"{lesson.stem}.html").is_file()
    assert blocked == []
    # the lessons link to each other's reports, not to the notebooks
    page.goto((reports / f"{LESSONS[0].stem}.html").as_uri())
    assert page.locator(f'a[href="{LESSONS[1].stem}.html"]').count() >= 1
    assert page.locator('a[href$=".ipynb"]').count() == 0


# --- JupyterLab and voila ------------------------------------------------------------------


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def wait_for_http(url: str, process: subprocess.Popen, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"server exited with {process.returncode}")
        try:
            with urllib.request.urlopen(url, timeout=2) as response:
                if response.status == 200:
                    return
        except OSError:
            time.sleep(0.3)
    raise TimeoutError(f"no answer from {url} in {timeout} s")


def stop(process: subprocess.Popen) -> None:
    process.terminate()
    try:
        process.wait(timeout=15)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


def root_flag() -> list[str]:
    return ["--allow-root"] if hasattr(os, "geteuid") and os.geteuid() == 0 else []


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """JupyterLab from the project's environment, on 127.0.0.1 with a token, on a copy."""
    work = tmp_path_factory.mktemp("lab")
    shutil.copytree(ROOT / "notebooks", work / "notebooks")
    settings = work / "settings"
    # every cell in the DOM (not only those scrolled into view), and no news pop-up
    (settings / "@jupyterlab" / "notebook-extension").mkdir(parents=True)
    (settings / "@jupyterlab" / "notebook-extension" / "tracker.jupyterlab-settings").write_text(
        '{"windowingMode": "none"}'
    )
    (settings / "@jupyterlab" / "apputils-extension").mkdir(parents=True)
    (
        settings / "@jupyterlab" / "apputils-extension" / "notification.jupyterlab-settings"
    ).write_text('{"fetchNews": "false", "checkForUpdates": false}')
    port, token = free_port(), "course-test-token"
    process = subprocess.Popen(
        [
            str(BIN / "jupyter"),
            "lab",
            "--no-browser",
            *root_flag(),
            "--ip=127.0.0.1",
            f"--port={port}",
            f"--IdentityProvider.token={token}",
            f"--ServerApp.root_dir={work / 'notebooks'}",
            f"--LabApp.user_settings_dir={settings}",
            f"--LabApp.workspaces_dir={work / 'workspaces'}",
        ],
        stdout=subprocess.DEVNULL,
        stderr=(work / "lab.log").open("w"),
    )
    try:
        wait_for_http(f"http://127.0.0.1:{port}/api/status?token={token}", process)
        yield f"http://127.0.0.1:{port}", token, work
    finally:
        stop(process)


def move_sliders(page, container, image, presses: int = 3) -> list[bool]:
    """Focus each slider handle, press the right arrow; report whether the picture changed."""
    changed = []
    handles = container.locator(".widget-slider .noUi-handle")
    for k in range(handles.count()):
        before = image.get_attribute("src")
        handles.nth(k).focus()
        for _ in range(presses):
            page.keyboard.press("ArrowRight")
            time.sleep(0.2)
        page.wait_for_function(
            "([img, old]) => img.src !== old", arg=[image.element_handle(), before], timeout=20_000
        )
        changed.append(image.get_attribute("src") != before)
    return changed


def test_lab_runs_the_density_notebook_and_its_sliders_redraw(browser, lab):
    base, token, work = lab
    page, blocked, _ = new_page(browser, allowed=(*LOCAL, base))
    page.goto(f"{base}/lab/tree/04_density.ipynb?reset&token={token}")
    panel = page.locator(".jp-NotebookPanel:not(.lm-mod-hidden)")
    panel.locator(".jp-Cell").first.wait_for(timeout=60_000)
    # wait for a kernel to be connected: before that the execution indicator already says
    # idle, and "Run All Cells" without a kernel only clears the outputs
    page.wait_for_function(
        "(document.querySelector('#jp-main-statusbar') || {innerText: ''})"
        ".innerText.includes('| Idle')",
        timeout=90_000,
    )
    page.locator('.lm-MenuBar-itemLabel:text-is("Run")').click()
    page.locator('.lm-Menu-itemLabel:text-is("Run All Cells")').click()
    cell = panel.locator(".jp-CodeCell", has_text="widgets.density_explorer(").first
    try:
        cell.locator(".widget-slider").first.wait_for(timeout=90_000)
        page.wait_for_selector(
            '.jp-Notebook-ExecutionIndicator[data-status="idle"]', timeout=90_000
        )
    except sync_api.TimeoutError:
        page.screenshot(path=str(work / "lab-timeout.png"))
        raise
    assert panel.locator(".jp-OutputArea-output[data-mime-type*='stderr']").count() == 0
    assert panel.locator(".jp-OutputArea-output[data-mime-type*='error']").count() == 0
    cell.scroll_into_view_if_needed()
    image = cell.locator(".widget-image").first
    readouts = cell.locator(".widget-readout")
    assert readouts.all_inner_texts() == ["100", "1.20"]
    assert move_sliders(page, cell, image) == [True, True]  # n, then eta
    # the last key press may still be on its way to the kernel: wait for the caption
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        caption = cell.locator(".widget-html").first.inner_text()
        if readouts.all_inner_texts() == ["1000", "1.35"] and "n = 1000, η = 1.35" in caption:
            break
        time.sleep(0.2)
    assert readouts.all_inner_texts() == ["1000", "1.35"]
    assert "n = 1000, η = 1.35" in cell.locator(".widget-html").first.inner_text()
    assert [u for u in blocked if "127.0.0.1" not in u] == []


def test_app_shows_the_explorer_without_code_and_its_sliders_work(browser, tmp_path):
    port = free_port()
    process = subprocess.Popen(
        [
            str(BIN / "voila"),
            str(ROOT / "app" / "density_app.ipynb"),
            "--template=sph_app",  # voila's lab page without CDN stylesheets (app/jupyter)
            "--no-browser",
            f"--port={port}",
            "--Voila.ip=127.0.0.1",
        ],
        stdout=subprocess.DEVNULL,
        stderr=(tmp_path / "voila.log").open("w"),
        cwd=ROOT,
        env={**os.environ, "JUPYTER_PATH": str(ROOT / "app" / "jupyter")},
    )
    base = f"http://127.0.0.1:{port}"
    try:
        wait_for_http(f"{base}/", process, timeout=90)
        page, blocked, errors = new_page(browser, allowed=(*LOCAL, base))
        page.goto(f"{base}/")
        page.wait_for_selector(".widget-slider", timeout=90_000)
        assert page.locator("h1", has_text="SPH density in 1D: explorer").count() == 1
        # no code: neither editors nor the cell's source anywhere on the page
        assert page.locator(".CodeMirror, .cm-editor, .jp-CodeCell .jp-InputArea").count() == 0
        assert "density_explorer(" not in page.locator("body").inner_text()
        page.screenshot(path=str(tmp_path / "app.png"))
        image = page.locator(".widget-image").first
        image.wait_for()
        assert move_sliders(page, page.locator("body"), image) == [True, True]
        assert page.locator(".widget-readout").all_inner_texts() == ["1000", "1.35"]
        assert blocked == [], f"the app asked for something outside this machine: {blocked[:3]}"
        assert errors == [], f"page errors: {errors[:3]}"
    finally:
        stop(process)
