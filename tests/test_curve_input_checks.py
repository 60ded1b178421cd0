"""Load-deflection curve input: the field named beside a tagged element, rows wider than the header and
slopes beyond the stiffness bound are refused with one line naming the file, line and field."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from conftest import cli_refused_check
from mountlab.cli import app

runner = CliRunner()
EXAMPLE = "powertrain_load_cases.yaml"
CURVE = "powertrain_engine_w.csv"


@pytest.fixture
def folder(tmp_path: Path, examples_dir: Path) -> Path:
    for name in (EXAMPLE, CURVE, "powertrain_trans_w.csv"):
        shutil.copy(examples_dir / name, tmp_path)
    return tmp_path


def _line_of(path: Path, text: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if text in line)


def _validate(path: Path):  # type: ignore[no-untyped-def]
    return runner.invoke(app, ["validate", str(path)])


def test_unknown_key_in_a_curve_beside_a_hydraulic_element_names_the_curve(folder: Path) -> None:
    path = folder / EXAMPLE
    path.write_text(
        path.read_text().replace(f"curve: {{file: {CURVE}}}", f"curve: {{file: {CURVE}, colour: red}}")
    )
    line = _line_of(path, "colour: red")
    cli_refused_check(
        _validate(path), f"{EXAMPLE}:{line}:", "mounts[0].w.curve.colour", "unknown key 'colour'"
    )


def test_unknown_key_inside_the_hydraulic_element_still_names_it(folder: Path) -> None:
    path = folder / EXAMPLE
    path.write_text(path.read_text().replace("hydraulic: {k_r: 215 N/mm", "hydraulic: {k_rr: 215 N/mm"))
    line = _line_of(path, "k_rr")
    cli_refused_check(
        _validate(path), f"{EXAMPLE}:{line}:", "mounts[0].w.hydraulic.k_rr", "did you mean 'k_r'"
    )


def test_a_curve_row_wider_than_its_header_is_refused(folder: Path) -> None:
    csv = folder / CURVE
    lines = csv.read_text().splitlines()
    row = next(i for i, line in enumerate(lines) if line and line[0] in "-0123456789")
    lines[row] += ",99"
    csv.write_text("\n".join(lines) + "\n")
    cli_refused_check(_validate(folder / EXAMPLE), f"{CURVE}:{row + 1}:", "3 fields", "header names 2")


def test_a_trailing_empty_field_is_accepted(folder: Path) -> None:
    csv = folder / CURVE
    lines = csv.read_text().splitlines()
    lines = [line + "," if line and line[0] in "-0123456789" else line for line in lines]
    csv.write_text("\n".join(lines) + "\n")
    result = _validate(folder / EXAMPLE)
    assert result.exit_code == 0, result.stderr


def test_a_curve_steeper_than_the_stiffness_bound_is_refused(folder: Path) -> None:
    # 1 N over 1 nm is 1e9 N/m; 1 kN over 1e-10 m (points written in m) is 1e13 N/m > 1e12 N/m.
    path = folder / EXAMPLE
    text = path.read_text().replace(
        f"curve: {{file: {CURVE}}}", "curve: {points: [[0 mm, 0 N], [1e-7 mm, 1 kN], [5 mm, 2 kN]]}"
    )
    path.write_text(text)
    line = _line_of(path, "1e-7 mm")
    cli_refused_check(_validate(path), f"{EXAMPLE}:{line}:", "slope", "1e+12 N/m", "check the units")
