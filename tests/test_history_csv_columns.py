"""Load and base histories: every header cell must name an input column; a misspelt one (``a_z``) would
otherwise be read as a missing component, i.e. a silent zero."""

from __future__ import annotations

import shutil
from pathlib import Path

from typer.testing import CliRunner

from conftest import cli_refused_check
from mountlab.cli import app

runner = CliRunner()


def test_misspelt_load_column_is_refused(tmp_path: Path, examples_dir: Path) -> None:
    shutil.copy(examples_dir / "park_singh_sec52_hydraulic.yaml", tmp_path / "s.yaml")
    (tmp_path / "load.csv").write_text("t [s],tz [N*m],t_x [N*m]\n0,0,0\n0.01,1,1\n0.02,0,0\n")
    result = runner.invoke(
        app, ["transient", str(tmp_path / "s.yaml"), "--input", str(tmp_path / "load.csv")]
    )
    cli_refused_check(result, "load.csv:1", "t_x", "unknown column", "did you mean 'tx'")


def test_misspelt_base_column_is_refused(tmp_path: Path, examples_dir: Path) -> None:
    shutil.copy(examples_dir / "engine_shake.yaml", tmp_path / "s.yaml")
    (tmp_path / "base.csv").write_text("t [s],az [m/s^2],a_y [m/s^2]\n0,0,0\n0.01,1,1\n0.02,0,0\n")
    result = runner.invoke(
        app, ["transient", str(tmp_path / "s.yaml"), "--base-input", str(tmp_path / "base.csv")]
    )
    cli_refused_check(result, "base.csv:1", "a_y", "unknown column", "did you mean 'ay'")


def test_the_bundled_road_step_still_reads(examples_dir: Path) -> None:
    result = runner.invoke(
        app,
        [
            "transient",
            str(examples_dir / "engine_shake.yaml"),
            "--base-input",
            str(examples_dir / "engine_shake_road_step.csv"),
        ],
    )
    assert result.exit_code == 0, result.output
