"""Shared by the browser tests: Debian's Chromium driven by Playwright, a report opened from disk with every
network request refused, console errors and page errors collected (issue 15)."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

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


def browser_or_skip() -> None:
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


# Drawn: SVG traces (scatter, bars), a heat-map image, or a WebGL canvas with a drawing buffer (3-D).
DRAWN = """() => Array.from(document.querySelectorAll('.ml-figure.js-plotly-plot')).filter(d =>
    d.querySelector('svg.main-svg g.trace, svg.main-svg .heatmaplayer image') !== null ||
    Array.from(d.querySelectorAll('.gl-container canvas')).some(c => {
        const gl = c.getContext('webgl') || c.getContext('webgl2');
        return gl !== null && gl.drawingBufferWidth > 0; })).length"""


@contextmanager
def open_report(page_path: Path, profile: Path) -> Iterator[tuple[Any, list[str], list[str]]]:
    """The report at ``page_path`` loaded in a fresh Chromium profile: (page, problems, fetched), the
    console and page errors seen and the non-file URLs the page tried to fetch (all refused)."""
    from playwright.sync_api import sync_playwright

    problems: list[str] = []
    fetched: list[str] = []
    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(profile),  # a fresh user-data-dir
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
            yield page, problems, fetched
        finally:
            context.close()
