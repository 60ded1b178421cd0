"""Shared check of a bad-input fixture through the CLI (imported by the test files of the fixture groups).

``mountlab validate FIXTURE`` must exit with code 2, print exactly one ``error:`` line that names the
reported file, its line and the field, whose text matches a pattern, and no traceback.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from mountlab.cli import app

BAD = Path(__file__).parent / "fixtures" / "bad"


def error_line(output: str) -> str:
    lines = [line for line in output.splitlines() if line.startswith("error: ")]
    assert len(lines) == 1, f"expected exactly one 'error: ' line, got:\n{output}"
    return lines[0]


def check_bad_fixture(fixture: str, reported: str, line: int | None, field: str | None, pattern: str) -> str:
    """Run ``validate`` on ``fixture`` and check the one error line; returns the message text."""
    path = BAD / fixture
    result = CliRunner().invoke(app, ["validate", str(path)])
    output = result.output
    assert result.exit_code == 2, output
    assert "Traceback" not in output
    message = error_line(output)
    where = reported if line is None else f"{reported}:{line}"
    if field is not None:
        where += f": {field}"
    location = re.search(rf"{re.escape(where)}(\[\d+\])?: ", message)
    assert location is not None, f"expected '{where}: ' in:\n{message}"
    what = message[location.end() :]
    assert re.search(pattern, what, flags=re.IGNORECASE), f"expected /{pattern}/ in: {what}"
    return what


def fixtures_with_prefixes(*prefixes: str) -> set[str]:
    """Names of the system-file fixtures in bad/ whose names start with one of ``prefixes``."""
    return {
        p.name
        for p in BAD.iterdir()
        if p.suffix in {".yaml", ".json", ".toml"} and p.name.startswith(prefixes)
    }


def fixture_tests(prefix: str, table: list[tuple[str, str, int | None, str | None, str]]) -> tuple[Any, Any]:
    """The two tests of a fixture group: every ``prefix`` fixture is in ``table``, and each fails right.

    Assign them to module-level ``test_`` names so that pytest collects them.
    """

    def test_table_is_complete() -> None:
        assert fixtures_with_prefixes(prefix) == {row[0] for row in table}

    @pytest.mark.parametrize(
        ("fixture", "reported", "line", "field", "pattern"), table, ids=[r[0] for r in table]
    )
    def test_fixture(fixture: str, reported: str, line: int | None, field: str | None, pattern: str) -> None:
        what = check_bad_fixture(fixture, reported, line, field, pattern)
        assert len(what) < 400  # no echo of the offending content

    return test_table_is_complete, test_fixture
