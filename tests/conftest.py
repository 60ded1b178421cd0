"""Shared fixtures: where the example files live."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def examples_dir() -> Path:
    """The repository's ``examples/`` folder (the Park and Singh Sec. 5.2 system files)."""
    return ROOT / "examples"
