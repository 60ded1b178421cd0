"""The report of several bodies in a real browser (issue 12): Debian's Chromium driven by Playwright.

The transverse pendulum's page (powertrain, subframe, torque rod) opened from disk with every network
request refused: no console or page errors, every declared figure drawn (the 3-D view with every body,
the KE map, the responses), the per-body tables and the coupling of each body on screen, and the
animation, which draws one body only, left out with its note. Skips without Chromium or playwright
(MOUNTLAB_REQUIRE_BROWSER=1 makes that a failure), as tests/test_report_browser.py does.
"""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from _browser import DRAWN, browser_or_skip, open_report


def test_several_bodies_render_in_chromium(tmp_path: Path, examples_dir: Path) -> None:
    browser_or_skip()
    from mountlab.cli import app

    page_path = tmp_path / "report.html"
    result = CliRunner().invoke(
        app,
        ["report", str(examples_dir / "transverse_pendulum.yaml"), "-o", str(page_path), "--points", "80"],
    )
    assert result.exit_code == 0, (result.stdout, result.stderr)
    with open_report(page_path, tmp_path / "profile") as (page, problems, fetched):
        declared = int(page.get_attribute('meta[name="mountlab-figures"]', "content") or "-1")
        assert declared == 7, declared  # system view, KE map, |FRF|, phase, forces, impulse body and forces
        assert page.evaluate(DRAWN) == declared
        # The 3-D view holds the three bodies: two ellipsoids and the rod.
        names = page.evaluate("document.getElementById('fig-system').data.map(t => t.name)")
        assert "inertia ellipsoid" in names and "subframe inertia ellipsoid" in names
        assert "torque rod lower_rod" in names
        assert page.locator(".ml-animation").count() == 0
        coupling = page.locator("#coupling")
        coupling.scroll_into_view_if_needed()
        assert coupling.locator("h3").all_inner_texts() == ["powertrain", "subframe"]
        assert coupling.is_visible()
        headers = page.locator("#modes h4").all_inner_texts()
        assert headers[:3] == ["powertrain", "subframe", "lower_rod"]  # then the methods side by side
        page.locator("#coupling").screenshot(path=str(tmp_path / "coupling.png"))
    assert not problems, problems
    assert not fetched, fetched
