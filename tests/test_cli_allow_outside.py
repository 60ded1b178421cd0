"""`--allow-outside`: a system file's data files must lie in its folder tree unless the CLI allows it."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from mountlab.cli import app

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture
def outside(tmp_path: Path) -> Path:
    sub = tmp_path / "sub"
    sub.mkdir()
    shutil.copy(EXAMPLES / "measured_hydromount.csv", tmp_path)
    text = (EXAMPLES / "park_singh_sec52_measured.yaml").read_text(encoding="utf-8")
    assert "file: measured_hydromount.csv" in text
    target = sub / "system.yaml"
    target.write_text(text.replace("file: measured_hydromount.csv", "file: ../measured_hydromount.csv"))
    return target


@pytest.mark.parametrize("command", [["validate"], ["modes"], ["static"], ["coupling"]])
def test_outside_data_file_is_refused_without_the_flag(outside: Path, command: list[str]) -> None:
    result = CliRunner().invoke(app, [*command, str(outside)])
    assert result.exit_code == 2
    lines = [line for line in result.output.splitlines() if line.startswith("error:")]
    assert len(lines) == 1 and "outside" in lines[0] and "--allow-outside" in lines[0]
    assert "Traceback" not in result.output


@pytest.mark.parametrize("command", [["validate"], ["modes", "--json"]])
def test_the_flag_allows_it(outside: Path, command: list[str]) -> None:
    result = CliRunner().invoke(app, [*command, str(outside), "--allow-outside"])
    assert result.exit_code == 0, result.output
