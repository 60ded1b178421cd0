"""Every bad system fixture, run through a command that writes files, leaves no file behind.

``frf FIXTURE --csv OUT`` must exit with code 2, print one ``error:`` line and no traceback, and leave the
output folder empty (no result, no temporary file): outputs are all or nothing.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from mountlab.cli import app

BAD = Path(__file__).parent / "fixtures" / "bad"
FIXTURES = sorted(p.name for p in BAD.iterdir() if p.suffix in {".yaml", ".json", ".toml"})


def test_there_are_at_least_sixty_fixtures() -> None:
    assert len(FIXTURES) >= 60


@pytest.mark.parametrize("fixture", FIXTURES)
def test_bad_fixture_writes_nothing(fixture: str, tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    args = ["frf", str(BAD / fixture), "--fmin", "1", "--fmax", "10", "--points", "3"]
    result = CliRunner().invoke(app, [*args, "--csv", str(out / "frf.csv"), "--forces"])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    errors = [line for line in result.output.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1, result.output
    assert list(out.iterdir()) == []
