"""The README's Python example runs as written, and its console example is real output."""

from __future__ import annotations

import os
import re
from pathlib import Path

from typer.testing import CliRunner

from mountlab.cli import app

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_python_example_runs(monkeypatch, tmp_path) -> None:  # type: ignore[no-untyped-def]
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    assert blocks, "README has no python example"
    # As from a fresh clone: the examples at hand, an empty out/, nothing written into the repository.
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    (tmp_path / "out").mkdir()
    (tmp_path / "docs").mkdir()
    monkeypatch.chdir(tmp_path)
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})


def test_modes_console_example_is_current() -> None:
    """The modes table in the README is what the command prints now (row by row)."""
    match = re.search(r"\$ mountlab modes (\S+)\n(.*?)```", README, flags=re.S)
    assert match
    expected_rows = [line for line in match.group(2).splitlines() if line.startswith("│")]
    cwd = os.getcwd()
    try:
        os.chdir(ROOT)
        result = CliRunner().invoke(app, ["modes", match.group(1)])
    finally:
        os.chdir(cwd)
    assert result.exit_code == 0
    rows = [line for line in result.output.splitlines() if line.startswith("│")]
    assert rows == expected_rows
