"""Shared fixtures: where the example files live."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def examples_dir() -> Path:
    """The repository's ``examples/`` folder (the Park and Singh Sec. 5.2 system files)."""
    return ROOT / "examples"


def cli_refused_check(result: object, *needles: str) -> None:
    """A CLI refusal: exit 2, one ``error:`` line containing every needle, no traceback (shared by the
    CLI test files: ``from conftest import cli_refused_check``)."""
    stdout, stderr = result.stdout, result.stderr  # type: ignore[attr-defined]
    assert result.exit_code == 2, (stdout, stderr)  # type: ignore[attr-defined]
    assert stderr.startswith("error: "), stderr
    assert stderr.count("\n") == 1, stderr
    assert "Traceback" not in stdout + stderr
    for needle in needles:
        assert needle in stderr, stderr
