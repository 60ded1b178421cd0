"""The report with load cases and a study in a real browser (issue 15): the powertrain example with its
five load cases and a 32-variant study. Opens the page from disk with every network request refused and
checks that there are no console errors and that every declared figure (the study's histograms,
probabilities and sensitivities included) was drawn. Skips, or fails under MOUNTLAB_REQUIRE_BROWSER=1,
as tests/test_report_browser.py does."""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

from typer.testing import CliRunner

from _browser import DRAWN, browser_or_skip, open_report

STUDY = """\
system: powertrain_load_cases.yaml
method: mechanical
case: drive_1st
sampler: {kind: sobol, samples: 32, seed: 3}
parameters:
  - {field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.08}
  - {field: "body.mass", kind: scale, distribution: uniform, low: 0.97, high: 1.03}
outputs: [modes, roll_purity]
requirements:
  - {output: "roll_purity", above: 0.5}
"""


def test_cases_and_study_render_in_chromium(tmp_path: Path, examples_dir: Path) -> None:
    browser_or_skip()

    from mountlab.cli import app

    for path in examples_dir.glob("powertrain_*"):
        shutil.copy(path, tmp_path / path.name)
    (tmp_path / "study.yaml").write_text(STUDY, encoding="utf-8")
    runner = CliRunner()
    result = runner.invoke(app, ["study", str(tmp_path / "study.yaml"), "--out", str(tmp_path / "results")])
    assert result.exit_code == 0, (result.stdout, result.stderr)
    page_path = tmp_path / "report.html"
    result = runner.invoke(
        app,
        [
            "report",
            str(tmp_path / "powertrain_load_cases.yaml"),
            "--study",
            str(tmp_path / "results"),
            "-o",
            str(page_path),
            "--points",
            "100",
            "--duration",
            "0.5",
            "--dt",
            "2e-3",
        ],
    )
    assert result.exit_code == 0, (result.stdout, result.stderr)
    shots = tmp_path / "screenshots"
    shots.mkdir()
    start = time.perf_counter()
    with open_report(page_path, tmp_path / "profile") as (page, problems, fetched):
        declared = int(page.get_attribute('meta[name="mountlab-figures"]', "content") or "-1")
        drawn = page.evaluate(DRAWN)
        # system, KE map, animation, |FRF|, phase, mount forces, impulse body and forces (8), and the
        # study's histogram (one requirement), probabilities and sensitivities (3).
        assert declared == 8 + 3, declared
        assert drawn == declared, (drawn, declared)
        study_bars = page.evaluate(
            "() => document.querySelectorAll('#study .js-plotly-plot svg.main-svg g.trace.bars').length"
        )
        assert study_bars == 1 + 1 + 2, study_bars  # histogram, probabilities, one bar trace a parameter
        page.locator("#load-cases").screenshot(path=str(shots / "load-cases.png"))
        page.locator("#study").screenshot(path=str(shots / "study.png"))
    elapsed = time.perf_counter() - start
    assert not problems, problems
    assert not fetched, fetched
    print(f"browser test (load cases, study): {elapsed:.1f} s, screenshots in {shots}")
    keep = os.environ.get("MOUNTLAB_SCREENSHOTS")
    if keep:
        shutil.copytree(shots, keep, dirs_exist_ok=True)
