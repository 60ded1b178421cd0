"""The report in a real browser: Debian's Chromium driven by Playwright (issue 15).

Opens the page from disk (file://) with every network request refused, and checks that there are no
console errors, that every declared figure was drawn (an SVG or a WebGL canvas in each plotly div), and
that the mode animation advances when played. Screenshots go to a temporary folder (the path is printed).

Without Chromium (/usr/bin/chromium) or the playwright package the test skips, saying how to enable it;
with MOUNTLAB_REQUIRE_BROWSER=1 (set by .ci/run) it fails instead.
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

CHROMIUM = Path("/usr/bin/chromium")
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
# Generous: loading 5.5 MB and drawing two WebGL scenes in software takes ~5-12 s on this 2-core machine.
LOAD_TIMEOUT_MS = 45_000


def _browser_or_skip() -> None:
    missing = []
    if not CHROMIUM.exists():
        missing.append(f"Chromium at {CHROMIUM} (apt-get install -y chromium)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        missing.append("the playwright package (pip install -e '.[test]')")
    try:
        import plotly  # noqa: F401
    except ImportError:
        missing.append("plotly (pip install -e '.[report]')")
    if missing:
        message = (
            "browser test needs "
            + " and ".join(missing)
            + "; MOUNTLAB_REQUIRE_BROWSER=1 makes this a failure"
        )
        if os.environ.get("MOUNTLAB_REQUIRE_BROWSER") == "1":
            pytest.fail(message)
        pytest.skip(message)


def test_report_renders_in_chromium(tmp_path: Path, examples_dir: Path) -> None:
    _browser_or_skip()
    from playwright.sync_api import sync_playwright

    from mountlab.cli import app

    page_path = tmp_path / "report.html"
    result = CliRunner().invoke(
        app, ["report", str(examples_dir / "park_singh_sec52_hydraulic.yaml"), "-o", str(page_path)]
    )
    assert result.exit_code == 0, (result.stdout, result.stderr)
    shots = tmp_path / "screenshots"
    shots.mkdir()
    problems: list[str] = []
    fetched: list[str] = []
    start = time.perf_counter()
    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(tmp_path / "profile"),  # a fresh user-data-dir
            executable_path=str(CHROMIUM),
            headless=True,
            args=ARGS,
            viewport={"width": 1400, "height": 900},
        )
        try:
            context.route(
                "**/*",
                lambda route: (
                    route.continue_()
                    if route.request.url.startswith("file://")
                    else (fetched.append(route.request.url), route.abort())
                ),
            )
            page = context.new_page()
            page.on(
                "console",
                lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None,
            )
            page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
            page.goto(page_path.as_uri())
            page.wait_for_function("document.body.dataset.ready === '1'", timeout=LOAD_TIMEOUT_MS)
            declared = int(page.get_attribute('meta[name="mountlab-figures"]', "content") or "-1")
            # Drawn: SVG traces (scatter), a heat-map image, or a WebGL canvas with a drawing buffer (3-D).
            drawn = page.evaluate(
                """() => Array.from(document.querySelectorAll('.ml-figure.js-plotly-plot')).filter(d =>
                    d.querySelector('svg.main-svg g.trace, svg.main-svg .heatmaplayer image') !== null ||
                    Array.from(d.querySelectorAll('.gl-container canvas')).some(c => {
                        const gl = c.getContext('webgl') || c.getContext('webgl2');
                        return gl !== null && gl.drawingBufferWidth > 0; })).length"""
            )
            assert declared == 8, declared
            assert drawn == declared, (drawn, declared)
            page.screenshot(path=str(shots / "top.png"))
            page.locator("#fig-system").screenshot(path=str(shots / "system.png"))

            box = page.locator(".ml-animation")
            box.scroll_into_view_if_needed()
            before_frame = int(box.get_attribute("data-frame") or "0")
            before_x = page.evaluate("document.getElementById('fig-mode-animation').data[1].x.slice(0, 5)")
            page.select_option("select.ml-mode", "3")
            page.click("button.ml-play")
            page.wait_for_function(
                f"Number(document.querySelector('.ml-animation').dataset.frame) >= {before_frame + 3}",
                timeout=LOAD_TIMEOUT_MS,
            )
            after_x = page.evaluate("document.getElementById('fig-mode-animation').data[1].x.slice(0, 5)")
            assert after_x != before_x  # the body moved
            page.click("button.ml-play")  # pause
            assert box.get_attribute("data-playing") == "0"
            paused = box.get_attribute("data-frame")
            page.wait_for_timeout(300)
            assert box.get_attribute("data-frame") == paused
            page.locator(".ml-animation").screenshot(path=str(shots / "modes.png"))
            page.locator("#frf").screenshot(path=str(shots / "frf.png"))
        finally:
            context.close()
    elapsed = time.perf_counter() - start
    assert not problems, problems
    assert not fetched, fetched
    print(f"browser test: {elapsed:.1f} s, screenshots in {shots}")
    keep = os.environ.get("MOUNTLAB_SCREENSHOTS")
    if keep:
        shutil.copytree(shots, keep, dirs_exist_ok=True)
