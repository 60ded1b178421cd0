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

from typer.testing import CliRunner

from _browser import DRAWN, LOAD_TIMEOUT_MS, browser_or_skip, open_report


def test_report_renders_in_chromium(tmp_path: Path, examples_dir: Path) -> None:
    browser_or_skip()
    from mountlab.cli import app

    page_path = tmp_path / "report.html"
    result = CliRunner().invoke(
        app, ["report", str(examples_dir / "park_singh_sec52_hydraulic.yaml"), "-o", str(page_path)]
    )
    assert result.exit_code == 0, (result.stdout, result.stderr)
    shots = tmp_path / "screenshots"
    shots.mkdir()
    start = time.perf_counter()
    with open_report(page_path, tmp_path / "profile") as (page, problems, fetched):
        declared = int(page.get_attribute('meta[name="mountlab-figures"]', "content") or "-1")
        drawn = page.evaluate(DRAWN)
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
    elapsed = time.perf_counter() - start
    assert not problems, problems
    assert not fetched, fetched
    print(f"browser test: {elapsed:.1f} s, screenshots in {shots}")
    keep = os.environ.get("MOUNTLAB_SCREENSHOTS")
    if keep:
        shutil.copytree(shots, keep, dirs_exist_ok=True)
